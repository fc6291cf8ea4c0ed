"""errors: message formats, sorting of problems, the two families, did_you_mean."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core.errors import (
    CellConfigError,
    ConnectionLost,
    DeviceError,
    DeviceFault,
    DeviceTimeout,
    FileProblem,
    Location,
    ParameterError,
    Problem,
    RecipeError,
    VfgraspError,
    did_you_mean,
)


def test_location_formats():
    assert str(Location("trees/a.yaml", 14, 9)) == "trees/a.yaml:14:9"
    assert str(Location("trees/a.yaml", 3)) == "trees/a.yaml:3:1"
    assert str(Location("trees/a.yaml")) == "trees/a.yaml"


def test_problem_message_with_node_path():
    p = Problem(Location("trees/sausage.yaml", 14, 9), "unknown parameter 'ifg5' (did you mean 'ifg4'?)",
                node_path="pick/squeeze", key="ifg5")
    assert str(p) == "trees/sausage.yaml:14:9 pick/squeeze: unknown parameter 'ifg5' (did you mean 'ifg4'?)"
    assert p.key == "ifg5"


def test_problem_message_without_node_path():
    assert str(Problem(Location("cell.yaml", 2, 3), "bad")) == "cell.yaml:2:3 bad"
    assert str(Problem(Location("cell.yaml"), "file not found")) == "cell.yaml file not found"


def test_file_problem_sorts_by_file_line_column_and_joins_lines():
    problems = [
        Problem(Location("b.yaml", 1, 1), "third"),
        Problem(Location("a.yaml", 7, 2), "second"),
        Problem(Location("a.yaml", 7, 1), "first"),
        Problem(Location("a.yaml", 2, 5), "zeroth"),
    ]
    e = RecipeError(problems)
    assert [p.message for p in e.problems] == ["zeroth", "first", "second", "third"]
    assert str(e).splitlines() == ["a.yaml:2:5 zeroth", "a.yaml:7:1 first", "a.yaml:7:2 second",
                                   "b.yaml:1:1 third"]


def test_file_problem_from_a_single_problem_and_at():
    e = FileProblem(Problem(Location("x.yaml", 1, 2), "m"))
    assert len(e.problems) == 1
    e2 = CellConfigError.at("lab.yaml", "'kind' must be one of mock, sim", 3, 7, node_path="", key="kind")
    assert isinstance(e2, CellConfigError) and isinstance(e2, FileProblem)
    assert str(e2) == "lab.yaml:3:7 'kind' must be one of mock, sim"
    assert e2.problems[0].key == "kind"
    assert e2.problems[0].location == Location("lab.yaml", 3, 7)


def test_families_are_separate():
    assert issubclass(FileProblem, VfgraspError) and issubclass(DeviceError, VfgraspError)
    assert not issubclass(DeviceError, FileProblem)
    assert not issubclass(FileProblem, DeviceError)
    for cls in (DeviceTimeout, DeviceFault, ConnectionLost):
        assert issubclass(cls, DeviceError)


def test_device_error_message():
    e = DeviceTimeout("camera", "no frame within 1 s")
    assert str(e) == "camera: no frame within 1 s"
    assert (e.device, e.message) == ("camera", "no frame within 1 s")


def test_parameter_error_message():
    assert str(ParameterError("timeout_s", "expected a number")) == "timeout_s: expected a number"
    assert str(ParameterError("", "expected a number")) == "expected a number"
    assert ParameterError("k", "m").key == "k"


@pytest.mark.parametrize(("word", "choices", "expected"), [
    ("ifg5", ["ifg4", "speed_mm_s"], " (did you mean 'ifg4'?)"),
    ("sped_mm_s", ["speed_mm_s", "timeout_s"], " (did you mean 'speed_mm_s'?)"),
    ("zzz", ["speed_mm_s", "timeout_s"], ""),
    ("anything", [], ""),
])
def test_did_you_mean(word, choices, expected):
    assert did_you_mean(word, choices) == expected


def test_did_you_mean_accepts_any_iterable():
    assert did_you_mean("mokc", (n for n in ("mock", "sim"))) == " (did you mean 'mock'?)"
    assert did_you_mean("sim2", {"sim": 1, "mock": 2}) == " (did you mean 'sim'?)"


def test_errors_survive_pickling_across_processes():
    import pickle

    from vfgrasp_bt.core.errors import DeviceTimeout, ParameterError, RecipeError

    e = RecipeError.at("r.yaml", "unknown behaviour 'wiat'", 4, 3, "tree/wiat", "wiat")
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is RecipeError and str(back) == str(e) and back.problems == e.problems
    d = pickle.loads(pickle.dumps(DeviceTimeout("camera", "no frame within 1 s")))
    assert type(d) is DeviceTimeout and d.device == "camera" and str(d) == "camera: no frame within 1 s"
    p = pickle.loads(pickle.dumps(ParameterError("speed", "below the minimum")))
    assert (p.key, p.message) == ("speed", "below the minimum")


def test_a_file_problem_lists_fifty_and_counts_the_rest_in_a_located_line():
    e = RecipeError([Problem(Location("a.yaml", i + 1, 1), f"mistake {i}") for i in range(120)])
    assert len(e.problems) == 51
    assert e.problems[49].message == "mistake 49"
    assert str(e.problems[50]) == ("a.yaml:51:1 ... and 70 more problems from here on, not shown "
                                   "(fix the 50 above first)")
    assert len(RecipeError([Problem(Location("a.yaml", 1), "m")] * 50).problems) == 50


def test_a_capped_file_problem_survives_pickling_unchanged():
    import pickle

    e = RecipeError([Problem(Location("a.yaml", i + 1, 1), f"mistake {i}") for i in range(60)])
    back = pickle.loads(pickle.dumps(e))
    assert back.problems == e.problems and str(back) == str(e)
    assert (e.total, back.total) == (60, 60)


def test_a_message_stays_on_one_line_whatever_it_quotes():
    p = Problem(Location("a.yaml", 2, 1), "unknown key 'x\ny\rz\x00'")
    assert str(p) == "a.yaml:2:1 unknown key 'x\\ny\\rz\\x00'"
    assert "\n" not in str(RecipeError(p))


def test_an_argument_error_blames_the_option_and_is_a_parameter_error():
    from vfgrasp_bt.core.errors import ArgumentError

    e = ArgumentError("--seed -1", "must be >= 0")
    assert str(e) == "--seed -1: must be >= 0" and isinstance(e, ParameterError)
