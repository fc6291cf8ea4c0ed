"""The four sim drivers pass the team's conformance checks."""

from __future__ import annotations

from drivers.testing.conformance import check_arm, check_camera, check_cell, check_force, check_hand
from tests.drivers.sim.conftest import new_cell, run_frames


def test_check_cell_passes_on_the_sim_cell():
    cell = new_cell("toy_cake")
    try:
        check_cell(cell)
    finally:
        cell.close()


def test_each_driver_passes_with_an_item_in_the_hand():
    cell = new_cell("tofu")
    try:
        check_camera(cell.camera)
        cell.camera.start()
        cell.feeder.request_object()

        def advance() -> None:
            cell.camera.read(1.0)
            cell.act()

        check_hand(cell.hand, advance)
        check_arm(cell.arm, advance)
        check_force(cell.force, tuple(cell.hand.fingers))
        run_frames(cell, 1)
    finally:
        cell.close()


def test_behaviours_never_see_ground_truth():
    cell = new_cell("egg")
    try:
        assert cell.truth is not None
        assert cell.for_behaviours().truth is None
    finally:
        cell.close()
