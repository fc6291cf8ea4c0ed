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


def test_write_html_reads_the_summary_from_the_folder(tmp_path):
    import json

    (tmp_path / "summary.json").write_text(json.dumps(SUMMARY))
    path = write_html(tmp_path)
    assert path == tmp_path / "report.html" and "FAILURE" in path.read_text()
