"""The suite's own setting: a developer's recipe search path must not change what the tests find.
The fixtures (blackboard isolation, cells, emulators) come from vfgrasp_bt.app.pytest_plugin,
which the package installs as a pytest plugin."""

from __future__ import annotations

import pytest

from vfgrasp_bt.app.recipe.paths import ENV_VAR


@pytest.fixture(autouse=True)
def no_user_search_path(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
