"""The suite's own setting: a developer's recipe search path must not change what the tests find,
property tests draw the same examples on every machine and every run (hypothesis derandomised, no
example database), and `write` makes files under a test's folder. The fixtures (blackboard isolation, cells,
emulators) come from vfgrasp_bt.app.pytest_plugin, which the package installs as a pytest plugin."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import settings

from vfgrasp_bt.app.recipe.paths import ENV_VAR

settings.register_profile("deterministic", derandomize=True, database=None)
settings.load_profile("deterministic")


@pytest.fixture(autouse=True)
def no_user_search_path(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)


@pytest.fixture
def write(tmp_path: Path):
    """write('trees/x.yaml', text) -> the path, folders created."""
    def _write(rel: str, text: str) -> Path:
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
        return p
    return _write
