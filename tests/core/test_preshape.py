"""preshape: which items are approached low with pre-shaped fingers, and why the others are not."""

from __future__ import annotations

from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.item_size import ItemSize
from vfgrasp_bt.core.preshape import Preshape, why_not_low


def size(width_mm: float, height_mm: float) -> ItemSize:
    return ItemSize(width_mm, 40.0, height_mm, 0.0, 0.0, 100)


def rules(**given) -> dict[str, float]:
    return {"low_below_mm": 30.0, "flat_below": 0.6, "preshape_gap_mm": 58.0, "clearance_mm": 5.0, **given}


def test_a_low_flat_item_that_fits_is_taken_low():
    assert why_not_low(size(40.0, 15.0), **rules()) == ""


def test_the_others_say_why():
    assert why_not_low(size(40.0, 15.0), **rules(low_below_mm=0.0)) == "low approaches are off (low_below_mm 0)"
    assert why_not_low(size(40.0, 35.0), **rules()) == "the item is 35 mm high (low ones are under 30 mm)"
    assert why_not_low(size(30.0, 25.0), **rules()) == ("the item is not flat (25 mm high, 30 mm wide: low ones "
                                                        "flatter than 0.6 are taken low)")
    assert why_not_low(size(50.0, 15.0), **rules()) == ("the item is 50 mm wide: too wide for the pre-shaped "
                                                        "fingers (58 mm less 5 mm per side)")


def test_the_default_is_the_grasp_pose_and_the_key_holds_a_preshape():
    assert Preshape() == Preshape(low=False, closure=0.0, dz_mm=0.0, set_down_speed_per_s=0.0)
    assert K.SCHEMA[K.GRASP_PRESHAPE].resolve_type() is Preshape
