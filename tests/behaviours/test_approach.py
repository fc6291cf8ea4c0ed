"""`approach`: measures the detected item against the empty scene, then keeps the grasp pose or
pre-shapes the fingers and descends for a low, flat item that fits between them."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from behaviours.approach import Approach
from behaviours.capture_background import CaptureBackground
from behaviours.detect_object import DetectObject
from behaviours.wait_for_object import WaitForObject
from tests.behaviours.conftest import make_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.errors import ParameterError
from vfgrasp_bt.core.preshape import Preshape

# a camera looking straight down the hand's -z, like the synthetic scene's eye-in-hand view
DOWN_MOUNT = {"camera_in_hand": {"position_mm": [0.0, 0.0, 130.0], "look_at_mm": [0.0, 0.0, 0.0]}}
# the synthetic item as this mount measures it: ~38 mm wide, ~70 mm above the table


def _bench(approach: Approach, config: dict | None = DOWN_MOUNT):
    stages = [CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
              DetectObject(name="detect"), approach]
    return make_bench(stages, config=config)


def test_a_tall_item_is_taken_at_the_grasp_pose_and_its_size_kept():
    approach = Approach(name="approach", low_below_mm=30)
    bench = _bench(approach)
    start = bench.rig.arm.pose()
    assert bench.run(200) == Status.SUCCESS
    size = bench.get(K.ITEM_SIZE)
    assert size.width_mm == pytest.approx(40, abs=5) and size.height_mm == pytest.approx(70, abs=3)
    assert bench.get(K.GRASP_PRESHAPE) == Preshape(low=False, closure=0.0, dz_mm=0.0, set_down_speed_per_s=0.0)
    (event,) = bench.events("approach")
    assert event.message == "at the grasp pose: the item is 70 mm high (low ones are under 30 mm)"
    assert bench.rig.arm.pose() == start and bench.rig.hand.closure == {"left": 0.0, "right": 0.0}


def test_a_low_flat_item_that_fits_is_approached_low_with_pre_shaped_fingers():
    approach = Approach(name="approach", low_below_mm=80, flat_below=2.0, preshape_closure=0.15, dz_mm=-5)
    bench = _bench(approach)
    start = bench.rig.arm.pose()
    assert bench.run(400) == Status.SUCCESS
    assert bench.get(K.GRASP_PRESHAPE) == Preshape(low=True, closure=0.15, dz_mm=-5.0, set_down_speed_per_s=0.05)
    (event,) = bench.events("approach")
    assert event.message.startswith("low: the item is 70 mm high (under 80 mm) and ")
    assert event.message.endswith("fingers pre-shaped to 0.15, 5 mm lower")
    assert bench.rig.arm.pose().z_mm == pytest.approx(start.z_mm - 5.0)
    assert all(c == pytest.approx(0.15, abs=0.03) for c in bench.rig.hand.closure.values())
    # the fingers were pre-shaped before the hand went down (the fingertips lift clear first)
    first_down = next(i for i, (_, cmd) in enumerate(bench.rig.hand.commands) if cmd.get("left") == 0.15)
    assert first_down < len(bench.rig.hand.commands) - 1


@pytest.mark.parametrize(("params", "why"), [
    ({"preshape_gap_mm": 45.0}, "wide: too wide for the pre-shaped fingers (45 mm less 5 mm per side)"),
    ({"flat_below": 1.0}, "the item is not flat (70 mm high, "),
    ({"low_below_mm": 0.0}, "low approaches are off (low_below_mm 0)"),
])
def test_an_item_that_does_not_qualify_stays_at_the_grasp_pose_and_says_why(params, why):
    approach = Approach(name="approach", **{"low_below_mm": 80.0, "flat_below": 2.0, **params})
    bench = _bench(approach)
    start = bench.rig.arm.pose()
    assert bench.run(200) == Status.SUCCESS
    (event,) = bench.events("approach")
    assert why in event.message
    assert bench.get(K.GRASP_PRESHAPE).low is False
    assert bench.rig.arm.pose() == start


def test_without_a_camera_mount_the_item_is_not_measured_and_the_hand_stays():
    approach = Approach(name="approach", low_below_mm=80, flat_below=2.0)
    bench = _bench(approach, config=None)
    assert bench.run(200) == Status.SUCCESS
    (event,) = bench.events("approach")
    assert event.message == ("at the grasp pose: the item is not measured (the cell config has no "
                             "camera_in_hand mount)")
    assert bench.get(K.ITEM_SIZE) is None and bench.get(K.GRASP_PRESHAPE).closure == 0.0


def test_parameters():
    with pytest.raises(ParameterError) as e:
        Approach(dz_mm=3)
    assert str(e.value) == "dz_mm: 3 mm is above the maximum 0 mm"
    with pytest.raises(ParameterError) as e:
        Approach(preshape_closure=0.9)
    assert str(e.value) == "preshape_closure: 0.9 is above the maximum 0.6"
