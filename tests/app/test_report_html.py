"""report.html: the outcome, ground truth, stages, the timeline with pictures; text is escaped."""

from __future__ import annotations

from html.parser import HTMLParser

from vfgrasp_bt.app.report_html import render_html, write_html

SUMMARY = {
    "recipe": "sausage", "cell": "sim", "outcome": "failure", "failure_reason": "lift: object <lost>",
    "recipe_path": "trees/sausage.yaml", "recipe_sha256": "ab" * 32, "cell_time_s": 3.5, "wall_time_s": 1.25,
    "ticks": 105, "ground_truth": {"lifted": True, "dropped": True, "peak_pad_force_n": {"left": 4.5, "right": 4.25}},
    "plots": ["images/ifg.png"],
    "stages": [{"path": "sequence[1]/retry/sequence[0]/grasp/sequence[2]/squeeze", "tag": "squeeze",
                "first_running_s": 1.0, "ended_s": 1.5, "status": "success", "runs": 1, "message": "done"},
               {"path": "sequence[2]/release", "tag": "release", "first_running_s": None, "ended_s": None,
                "status": "not run", "runs": 0, "message": ""}],
    "decisions": [{"time_s": 1.5, "stage": "sequence[1]/retry/sequence[0]/grasp/sequence[2]/squeeze",
                   "kind": "grasp_complete", "message": "IFG3 = 0.9", "values": {"index": "ifg3"},
                   "image": "images/004_squeeze_grasp_complete.png"}],
    "failures": [{"time_s": 3.4, "stage": "sequence[1]/retry/sequence[1]/transport/sequence[0]/lift",
                  "kind": "failure", "message": "object <lost>", "values": {}}],
    "limit_clamps": {"hand": {"max_closure": 2}, "arm": {}},
    "safe_state": {"applied": True, "problems": [], "hand": "hold", "current_ma": 150.0},
    "interrupted_behaviours": [],
}


def test_the_page_shows_what_happened():
    page = render_html(SUMMARY)
    HTMLParser().feed(page)  # well-formed enough to parse
    assert "sausage on sim: <span class='bad'>FAILURE</span>" in page
    assert "lift: object &lt;lost&gt;" in page and "<lost>" not in page, "user text is escaped"
    assert "<td>retry/grasp/squeeze</td>" in page, "readable stage names"
    assert "release" not in page.split("<h2>Stages</h2>")[1].split("</table>")[0], "stages not run are left out"
    assert "src='images/004_squeeze_grasp_complete.png'" in page and "src='images/ifg.png'" in page
    assert page.index("grasp_complete") < page.index(">failure<"), "timeline in time order"
    assert "max_closure: 2" in page and "hold at 150.0 mA" in page
    assert "dropped" in page and "peak_pad_force_n" in page


def test_an_event_picture_that_was_never_written_is_left_out():
    # pictures are written after the event that names them; a full disk can stop one being written
    written = render_html({**SUMMARY, "images": ["images/004_squeeze_grasp_complete.png"]})
    unwritten = render_html({**SUMMARY, "images": []})
    assert "src='images/004_squeeze_grasp_complete.png'" in written
    assert "004_squeeze_grasp_complete" not in unwritten and "IFG3 = 0.9" in unwritten


def test_write_html_reads_the_summary_from_the_folder(tmp_path):
    import json

    (tmp_path / "summary.json").write_text(json.dumps(SUMMARY))
    path = write_html(tmp_path)
    assert path == tmp_path / "report.html" and "FAILURE" in path.read_text()


def test_pictures_open_full_size_and_thumbnails_are_larger():
    page = render_html(SUMMARY)
    assert ("<a href='images/004_squeeze_grasp_complete.png'><img class='thumb' "
            "src='images/004_squeeze_grasp_complete.png'") in page
    assert "<a href='images/ifg.png'><img class='plot' src='images/ifg.png'" in page
    assert "img.thumb{width:360px" in page


def test_the_tree_the_timing_and_notes_have_their_sections():
    timing = {"period_ms": 33.3, "cycles": 3, "overruns": 0, "series_ms": {"total": [1.0, 2.0, 3.0]},
              "steps_ms": {"read": {"p50": 4.5, "p95": 6.25, "max": 9.0}}}
    page = render_html({**SUMMARY, "cycle_timing": timing}, "images/tree.svg", "images/timing.png",
                       ("No tree picture: it broke",))
    assert page.index("<h2>Tree</h2>") < page.index("<h2>Plots</h2>") < page.index("<h3>Cycle timing</h3>")
    assert "<a href='images/tree.svg'><img class='tree' src='images/tree.svg'" in page
    assert "src='images/timing.png'" in page and "<tr><td>read</td><td>4.5</td><td>6.25</td><td>9</td></tr>" in page
    assert "No tree picture: it broke" in page
    plain = render_html(SUMMARY)
    assert "<h2>Tree</h2>" not in plain and "Cycle timing" not in plain


def test_write_html_draws_the_tree_and_the_timing(tmp_path):
    import json
    import shutil

    from vfgrasp_bt.app.recipe.loader import load_recipe
    from vfgrasp_bt.app.recipe.paths import trees_root

    recipe = load_recipe(trees_root() / "sausage.yaml")
    (tmp_path / "recipe.resolved.yaml").write_text(recipe.resolved_yaml())
    timing = {"period_ms": 33.3, "cycles": 3, "series_ms": {"read": [1.0, 2.0, 3.0], "total": [1.0, 2.0, 3.0]}}
    summary = {**SUMMARY, "recipe_path": str(recipe.path), "recipe_sha256": recipe.sha256, "cycle_timing": timing}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    page = write_html(tmp_path).read_text()
    if shutil.which("dot"):
        svg = (tmp_path / "images/tree.svg").read_text()
        assert "<svg" in svg and ">prepare</text>" in svg, "from the recipe file: the subtree keeps its name"
        assert "src='images/tree.svg'" in page
    assert (tmp_path / "images/timing.png").is_file() and "src='images/timing.png'" in page
    summary["recipe_sha256"] = "0" * 64  # the file changed since the run: drawn from the resolved recipe
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    write_html(tmp_path)
    if shutil.which("dot"):
        assert ">prepare</text>" not in (tmp_path / "images/tree.svg").read_text()


def test_a_tree_that_cannot_be_drawn_is_a_note(tmp_path):
    import shutil

    import pytest

    if not shutil.which("dot"):
        pytest.skip("Graphviz 'dot' is not installed")
    (tmp_path / "recipe.resolved.yaml").write_text("recipe: broken\ntree: {no_such_stage: {}}\n")
    page = write_html(tmp_path, dict(SUMMARY)).read_text()
    assert "No tree picture: RecipeError:" in page and "unknown behaviour &#x27;no_such_stage&#x27;" in page
