"""Summary: rates per grid value, per quarter of a random range and per item; the table and the plot."""

from __future__ import annotations

from vfgrasp_bt.app.sweep.cases import cases
from vfgrasp_bt.app.sweep.summary import plot_summary, rates, summary, summary_text

from .study_fixture import fake_run, make_study


def test_rates_count_success_damage_and_drop():
    rows = [{"success": True, "damaged": False, "dropped": False}, {"success": False, "damaged": True,
                                                                    "dropped": True}]
    assert rates(rows) == {"runs": 2, "success": 0.5, "damage": 0.5, "drop": 0.5}
    assert rates([]) == {"runs": 0, "success": None, "damage": None, "drop": None}


def test_summary_groups_by_value_by_range_quarter_and_by_item():
    study = make_study(seeds=2, samples=8)
    rows = [fake_run(c) for c in cases(study)]
    s = summary(study, rows)
    ifg3 = s["params"]["squeeze_thresholds.ifg3"]
    assert ifg3["unit"] == "mm"
    assert [(v["value"], v["runs"], v["damage"]) for v in ifg3["values"]] == [("0.3", 32, 1.0), ("0.6", 32, 0.0)]
    speed = s["params"]["squeeze_speed"]["values"]
    assert [v["value"] for v in speed] == ["0.02..0.03", "0.03..0.04", "0.04..0.05", "0.05..0.06"]
    assert sum(v["runs"] for v in speed) == 64
    # the fake succeeds below 0.04 1/s: the two lower quarters always, the two upper never
    assert [v["success"] for v in speed if v["runs"]] == [1.0] * sum(1 for v in speed[:2] if v["runs"]) + \
        [0.0] * sum(1 for v in speed[2:] if v["runs"])
    assert [(i["item"], i["runs"]) for i in s["items"]] == [("cream_puff", 32), ("tofu", 32)]
    assert s["all"]["runs"] == 64


def test_summary_text_and_plot(tmp_path):
    study = make_study(seeds=1, samples=2)
    s = summary(study, [fake_run(c) for c in cases(study)])
    text = summary_text(s)
    lines = text.splitlines()
    assert lines[0].split() == ["runs", "success", "damage", "drop"]
    assert "squeeze_thresholds.ifg3 (mm)" in lines
    assert any(line.split()[:2] == ["0.3", "4"] and line.split()[-4:-2] == ["100", "%"] for line in lines)
    assert lines[-1].split()[:2] == ["all", "8"]
    out = plot_summary(s, tmp_path / "rates.png", "test")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
