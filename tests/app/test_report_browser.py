"""report.html in a real browser: a run's page, loaded by headless Chromium (Debian's package, which
./dev installs), shows every picture (none broken), logs no console error, links each picture to
its full-size file, and is saved as a screenshot beside it in the run folder."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from drivers.cell import load_cell_config, make_cell
from tests.app.browser import Browser, chromium
from vfgrasp_bt.app.recipe.loader import load_recipe
from vfgrasp_bt.app.recipe.paths import trees_root
from vfgrasp_bt.app.report_html import write_html
from vfgrasp_bt.app.runner import RunOptions, run_recipe

EXE = chromium()
pytestmark = pytest.mark.skipif(EXE is None, reason="headless Chromium is not installed: ./dev installs Debian's "
                                                    "'chromium' (apt-get install -y chromium)")

IMAGES = """[...document.images].map(i => ({src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0,
    width: i.naturalWidth, shown: i.getBoundingClientRect().width,
    link: i.parentElement.tagName === 'A' ? i.parentElement.getAttribute('href') : null}))"""


def cycle_timing(cycles: int, period_ms: float) -> dict:
    """A summary's cycle timing as the runner reports it (per step and per cycle, in ms)."""
    series = {"read": [4.0 + (i % 7) * 0.3 for i in range(cycles)], "perceive": [6.0 + (i % 5) for i in range(cycles)],
              "tick": [1.0 + (i % 11) * 0.2 for i in range(cycles)], "act": [0.2] * cycles}
    series["total"] = [sum(v[i] for v in series.values()) for i in range(cycles)]
    series["total"][3] = 40.0  # one overrun
    steps = {k: {"p50": sorted(v)[len(v) // 2], "p95": sorted(v)[int(0.95 * len(v))], "max": max(v)}
             for k, v in series.items()}
    return {"period_ms": period_ms, "cycles": cycles, "overruns": 1, "steps_ms": steps, "series_ms": series}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A grasp on the mock cell's synthetic scene: overlays, the IfG and force plots, the tree."""
    out = tmp_path_factory.mktemp("report") / "run"
    config = load_cell_config("mock")
    config["camera"] = {**config["camera"], "scene": "synthetic"}
    recipe = load_recipe(trees_root() / "examples/04_grasp.yaml")
    result = run_recipe(recipe, make_cell(config), RunOptions(run_dir=out, quiet=True, handle_signals=False))
    assert result.outcome == "success", result.reason
    summary = json.loads((out / "summary.json").read_text())
    summary["cycle_timing"] = cycle_timing(summary["ticks"], 1000.0 / 30.0)
    (out / "summary.json").write_text(json.dumps(summary))
    write_html(out)
    return out


def test_the_report_loads_without_broken_pictures_or_console_errors(run_dir, tmp_path):
    browser = Browser(EXE, tmp_path / "profile")
    try:
        browser.open(run_dir / "report.html")
        images = browser.evaluate(IMAGES)
        title = browser.evaluate("document.title")
        errors = browser.console_errors()
        shot = browser.screenshot(run_dir / "report.png")
    finally:
        browser.close()
    assert title == "example-grasp: success"
    assert [i["src"] for i in images if not i["ok"]] == []
    srcs = {i["src"] for i in images}
    assert {"images/tree.svg", "images/ifg.png", "images/force.png", "images/timing.png"} <= srcs
    thumbs = [i for i in images if i["src"][7:10].isdigit()]  # images/000_..., the timeline's overlays
    assert len(thumbs) >= 4 and all(i["shown"] > 212 for i in thumbs), "larger thumbnails"
    assert all(i["link"] == i["src"] for i in images), "every picture opens full size"
    assert errors == []
    assert shot.stat().st_size > 50_000 and shot.read_bytes()[:4] == b"\x89PNG"


def test_a_broken_picture_and_a_console_error_are_caught(run_dir, tmp_path):
    """The checks above can fail: a page with a missing picture and a script error."""
    page = run_dir / "broken.html"
    page.write_text("<!doctype html><link rel='icon' href='data:,'><img src='images/missing.png'>"
                    "<script>console.error('boom')</script>")
    browser = Browser(EXE, tmp_path / "profile")
    try:
        browser.open(page)
        images = browser.evaluate(IMAGES)
        errors = browser.console_errors()
    finally:
        browser.close()
        page.unlink()
    assert [i["ok"] for i in images] == [False]
    assert "boom" in errors and any("ERR_FILE_NOT_FOUND" in e for e in errors)
