"""The benches' shared command-line options."""

from __future__ import annotations

from pathlib import Path

import pytest

from vfgrasp_bt.app.bench._args import add_catalogue_options, sim_bench_parser


def test_the_shared_options_and_their_defaults():
    p = sim_bench_parser("demo", "Demo bench.\nMore.", seeds=3, timeout_s=20.0)
    add_catalogue_options(p, "sim_848", "", "demo.yaml")
    args = p.parse_args([])
    assert (args.json, args.seeds, args.timeout_s, args.keep, args.objects, args.cell, args.recipe, args.root) == \
        (False, 3, 20.0, None, None, "sim_848", None, [])
    args = p.parse_args(["--json", "--seeds", "2", "--keep", "out", "--objects", "tofu,egg", "--recipe", "r.yaml",
                         "--root", "mine", "--root", "lab"])
    assert (args.json, args.seeds, args.keep, args.objects, args.recipe, args.root) == \
        (True, 2, Path("out"), "tofu,egg", "r.yaml", ["mine", "lab"])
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


def _item_parser():
    from vfgrasp_bt.app.bench._args import add_item_options

    p = sim_bench_parser("demo", "Demo bench.", seeds=3, timeout_s=20.0)
    add_catalogue_options(p, "sim", "", "demo.yaml")
    add_item_options(p)
    return p


def test_item_options_and_their_defaults():
    from vfgrasp_bt.app.bench._args import chosen_items

    p = _item_parser()
    args = p.parse_args([])
    assert (args.objects_dir, args.family, args.count, args.family_seed, args.randomise) == (None, None, None, None,
                                                                                             True)
    assert chosen_items(p, args) is None, "no choice: the bench's own items"
    assert p.parse_args(["--no-randomise"]).randomise is False


def test_a_family_draws_its_items_on_the_fly():
    from drivers.sim.family import family_names
    from vfgrasp_bt.app.bench._args import DEFAULT_FAMILY_COUNT, chosen_items

    p = _item_parser()
    items = chosen_items(p, p.parse_args(["--family", "fried_greasy", "--count", "3", "--family-seed", "2"]))
    assert [s.name for s in items] == ["fried_greasy_s2_0", "fried_greasy_s2_1", "fried_greasy_s2_2"]
    again = chosen_items(p, p.parse_args(["--family", "fried_greasy", "--count", "3", "--family-seed", "2"]))
    assert items == again
    assert len(chosen_items(p, p.parse_args(["--family", "soft_gels"]))) == DEFAULT_FAMILY_COUNT
    every = chosen_items(p, p.parse_args(["--family", "all", "--count", "1"]))
    assert [s.name for s in every] == [f"{f}_s0_0" for f in family_names()]
    # without --family-seed the items are drawn with the first placement seed: held-out seeds, unseen items
    held_out = chosen_items(p, p.parse_args(["--family", "fried_greasy", "--count", "2", "--first-seed", "1000"]))
    assert [s.name for s in held_out] == ["fried_greasy_s1000_0", "fried_greasy_s1000_1"]
    both = p.parse_args(["--family", "fried_greasy", "--count", "1", "--first-seed", "1000", "--family-seed", "3"])
    assert [s.name for s in chosen_items(p, both)] == ["fried_greasy_s3_0"]


def test_an_objects_dir_gives_every_file_and_a_broken_one_its_line(tmp_path):
    from vfgrasp_bt.app.bench._args import chosen_items
    from vfgrasp_bt.app.cli import main
    from vfgrasp_bt.core.errors import ObjectFileError

    assert main(["sim", "generate", "meat_portions", "--count", "2", "--out", str(tmp_path)]) == 0
    p = _item_parser()
    items = chosen_items(p, p.parse_args(["--objects-dir", str(tmp_path)]))
    assert [s.name for s in items] == ["meat_portions_s0_0", "meat_portions_s0_1"]
    (tmp_path / "bad.yaml").write_text("name: bad\nshape: box\nfriction: lots\n")
    with pytest.raises(ObjectFileError, match=rf"{tmp_path / 'bad.yaml'}:3:11 'friction' must be a number"):
        chosen_items(p, p.parse_args(["--objects-dir", str(tmp_path)]))


def test_item_mistakes_are_one_line_and_exit_1(capsys):
    from vfgrasp_bt.app.bench._args import chosen_items
    from vfgrasp_bt.core.errors import ObjectFileError

    p = _item_parser()
    for argv, why in ((["--objects", "tofu", "--family", "soft_gels"], "choose one of --objects, --family"),
                      (["--count", "3"], "--count needs --family")):
        with pytest.raises(SystemExit) as e:
            chosen_items(p, p.parse_args(argv))
        assert e.value.code == 1
        assert capsys.readouterr().err.splitlines()[-1] == f"vfgrasp bench demo: error: {why}"
    with pytest.raises(SystemExit) as e:
        p.parse_args(["--family", "soft_gels", "--count", "zero"])
    assert e.value.code == 1 and "argument --count: expected a whole number, got 'zero'" in capsys.readouterr().err
    with pytest.raises(ObjectFileError, match=r"--family soft_gel: no such product family \(did you mean 'soft_gels'"):
        chosen_items(p, p.parse_args(["--family", "soft_gel"]))


def test_the_benches_take_the_item_options(capsys):
    from vfgrasp_bt.app.cli import main

    for bench in ("adaptive", "recipes"):
        assert main(["bench", bench, "--family", "soft_gel"]) == 1
        assert "error: --family soft_gel: no such product family (did you mean 'soft_gels'?)" in capsys.readouterr().err
        with pytest.raises(SystemExit) as e:
            main(["bench", bench, "--family", "soft_gels", "--count", "0"])
        assert e.value.code == 1
        assert f"vfgrasp bench {bench}: error: argument --count: expected a whole number >= 1, got 0" in \
            capsys.readouterr().err
