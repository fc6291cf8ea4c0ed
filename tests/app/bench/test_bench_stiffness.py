"""The stiffness bench's table and ranking (no simulation: rows as the probe writes them)."""

from __future__ import annotations

import json
import math

from vfgrasp_bt.app.bench.stiffness import probe_result, ranking, summarise, true_moduli


def row(obj, true_e, e=None, bound=False, refused=None, k=1.0, klass="soft"):
    r = {"object": obj, "seed": 0, "true_modulus_pa": true_e}
    if e is not None:
        r.update(modulus_pa=e, stiffness_n_per_mm=k, bound=bound, klass=klass)
    if refused:
        r["refused"] = refused
    return r


def test_the_table_takes_medians_spreads_and_refusals():
    rows = [row("puff", 8e3, 1.0e4), row("puff", 8e3, 1.1e4), row("puff", 8e3, refused="poor fit")]
    (t,) = summarise(rows)
    assert (t["runs"], t["classified"], t["modulus_pa"], t["bound"]) == (3, 2, 1.1e4, False)
    assert math.isclose(t["modulus_spread"], 0.1) and t["refused"] == ["poor fit"]


def test_ranking_in_order_and_out_of_order():
    table = summarise([row("puff", 8e3, 1e4), row("patty", 6e4, 5e4), row("cake", math.inf, 2e6, bound=True)])
    assert ranking(table) == {"pairs": 3, "in_order": 3, "out_of_order": []}
    table = summarise([row("puff", 8e3, 6e4), row("patty", 6e4, 5e4), row("egg", math.inf)])
    order = ranking(table)
    assert order["pairs"] == 3 and order["in_order"] == 0
    assert order["out_of_order"] == ["puff (6e+04 Pa) < patty (5e+04 Pa)", "puff < egg: not estimated",
                                     "patty < egg: not estimated"]


def test_a_lower_bound_for_the_softer_item_leaves_the_order_unknown():
    table = summarise([row("berry", 3e5, 5e4, bound=True), row("cake", math.inf, 6e4, bound=True)])
    assert ranking(table)["out_of_order"] == ["berry (at least 5e+04 Pa) < cake (at least 6e+04 Pa)"]


def test_two_rigid_items_are_not_a_pair():
    table = summarise([row("cake", math.inf, 2e6, bound=True), row("egg", math.inf, 1e6, bound=True)])
    assert ranking(table) == {"pairs": 0, "in_order": 0, "out_of_order": []}


def test_probe_result_reads_the_run_folder(tmp_path):
    assert probe_result(tmp_path) == {}
    (tmp_path / "summary.json").write_text(json.dumps({"decisions": [
        {"kind": "stiffness", "message": "", "values": {"modulus_pa": 1e4}},
        {"kind": "stiffness_refused", "message": "poor fit", "values": {}}]}))
    assert probe_result(tmp_path) == {"refused": "poor fit"}


def test_true_moduli_from_the_catalogue():
    moduli = true_moduli(["tofu", "egg"])
    assert moduli["tofu"] == 15000.0 and math.isinf(moduli["egg"])


def test_the_plot_draws_estimates_bounds_refusals_and_rigid_items(tmp_path):
    import cv2

    from vfgrasp_bt.app.report import plot_stiffness_bench

    rows = [row("cream_puff", 8e3, 1.1e4), row("cream_puff", 8e3, 1.3e4), row("sausage", 2e5, None),
            row("toy_cupcake", math.inf, 1.4e6, bound=True, klass="hard")]
    out = plot_stiffness_bench(rows, 0.15, tmp_path / "sub" / "bench.png")
    img = cv2.imread(str(out))
    assert img is not None and img.shape[1] >= 500 and img.shape[0] >= 300
