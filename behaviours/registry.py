"""Behaviour registry by tag: the built-ins in this package plus any installed package that
declares entry points in the group `vfgrasp_bt.behaviours` (each pointing at a VfBehaviour
subclass or a module holding some), so users add stages without touching this repository.
"""

from __future__ import annotations

import importlib
import inspect
import logging
import pkgutil
from importlib.metadata import entry_points
from types import ModuleType

from behaviours.base import VfBehaviour, check_declarations

log = logging.getLogger(__name__)

ENTRY_POINT_GROUP = "vfgrasp_bt.behaviours"

_NOT_STAGES = {"base", "registry"}


class Registry:
    def __init__(self) -> None:
        self.classes: dict[str, type[VfBehaviour]] = {}
        self.origins: dict[str, str] = {}
        self.problems: list[str] = []  # plugins that could not join, for messages and `behaviours`

    def add(self, cls: type[VfBehaviour], origin: str = "") -> None:
        problems = check_declarations(cls)
        if problems:
            raise TypeError("; ".join(problems))
        old = self.classes.get(cls.tag)
        if old is not None and old is not cls:
            raise TypeError(f"behaviour tag '{cls.tag}' from {origin} is already taken by "
                            f"{old.__module__}.{old.__name__}")
        self.classes[cls.tag] = cls
        self.origins[cls.tag] = origin or cls.__module__

    def add_module(self, module: ModuleType, origin: str = "") -> None:
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if issubclass(obj, VfBehaviour) and obj.tag and obj.__module__ == module.__name__:
                self.add(obj, origin or module.__name__)

    def get(self, tag: str) -> type[VfBehaviour] | None:
        return self.classes.get(tag)

    def tags(self) -> list[str]:
        return sorted(self.classes)


def _load_builtins(reg: Registry) -> None:
    import behaviours

    for info in pkgutil.iter_modules(behaviours.__path__):
        if info.name in _NOT_STAGES or info.name.startswith("_"):
            continue
        reg.add_module(importlib.import_module(f"behaviours.{info.name}"))


def _load_plugins(reg: Registry) -> None:
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            obj = ep.load()
        except Exception as e:  # noqa: BLE001 - a broken plugin must not hide the others
            _plugin_problem(reg, f"behaviour plugin {ep.name} ({ep.value}) failed to load: {e}")
            continue
        origin = f"plugin {ep.name} ({ep.value})"
        try:
            if inspect.isclass(obj) and issubclass(obj, VfBehaviour):
                reg.add(obj, origin)
            elif inspect.ismodule(obj):
                reg.add_module(obj, origin)
            else:
                _plugin_problem(reg, f"behaviour plugin {ep.name} ({ep.value}) is neither a VfBehaviour "
                                     "class nor a module")
        except TypeError as e:  # bad declarations or a taken tag: report, keep the others
            _plugin_problem(reg, f"behaviour plugin {ep.name} ({ep.value}) refused: {e}")


def _plugin_problem(reg: Registry, message: str) -> None:
    log.warning("%s", message)
    reg.problems.append(message)


_default: Registry | None = None


def default_registry(reload: bool = False) -> Registry:
    """Built-ins plus plugins, loaded once per process (reload=True to rescan entry points)."""
    global _default
    if _default is None or reload:
        reg = Registry()
        _load_builtins(reg)
        _load_plugins(reg)
        _default = reg
    return _default
