"""The benches' shared command-line options."""

from __future__ import annotations

from pathlib import Path

import pytest

from vfgrasp_bt.app.bench._args import add_catalogue_options, sim_bench_parser


def test_the_shared_options_and_their_defaults():
    p = sim_bench_parser("demo", "Demo bench.\nMore.", seeds=3, timeout_s=20.0)
    add_catalogue_options(p, "sim_848", "", "demo.yaml")
    args = p.parse_args([])
    assert (args.json, args.seeds, args.timeout_s, args.keep, args.objects, args.cell, args.recipe) == \
        (False, 3, 20.0, None, None, "sim_848", None)
    args = p.parse_args(["--json", "--seeds", "2", "--keep", "out", "--objects", "tofu,egg", "--recipe", "r.yaml"])
    assert (args.json, args.seeds, args.keep, args.objects, args.recipe) == \
        (True, 2, Path("out"), "tofu,egg", Path("r.yaml"))
    assert p.prog == "vfgrasp bench demo" and p.description == "Demo bench."


def test_a_bad_number_is_refused(capsys):
    p = sim_bench_parser("demo", "Demo bench.", seeds=3, timeout_s=20.0)
    with pytest.raises(SystemExit):
        p.parse_args(["--seeds", "many"])
    assert "argument --seeds: expected a whole number, got 'many'" in capsys.readouterr().err
    for bad, why in ((["--seeds", "0"], "--seeds: expected a whole number >= 1, got 0"),
                     (["--first-seed", "-1"], "--first-seed: expected a whole number >= 0, got -1")):
        with pytest.raises(SystemExit):
            p.parse_args(bad)
        assert why in capsys.readouterr().err


def test_first_seed_shifts_the_seed_range():
    from vfgrasp_bt.app.bench._args import seed_range

    p = sim_bench_parser("demo", "Demo bench.", seeds=3, timeout_s=20.0)
    assert list(seed_range(p.parse_args([]))) == [0, 1, 2]
    assert list(seed_range(p.parse_args(["--seeds", "10", "--first-seed", "10"]))) == list(range(10, 20))


def test_catalogue_names_are_the_given_ones_or_the_whole_catalogue():
    from drivers.sim.catalogue import object_names
    from vfgrasp_bt.app.bench._args import catalogue_names

    p = sim_bench_parser("demo", "Demo bench.", seeds=3, timeout_s=20.0)
    add_catalogue_options(p, "sim", "", "demo.yaml")
    assert catalogue_names(p.parse_args(["--objects", "tofu,egg"])) == ["tofu", "egg"]
    assert catalogue_names(p.parse_args([])) == sorted(object_names()) and "potato_chip" in object_names()
