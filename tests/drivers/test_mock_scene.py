"""The 2D fake world over the synthetic scene: the object appears on request, blocks the fingers
where the image shows full compression, squashes past contact, rides with a grip, drops
without one, and reports ground truth."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from drivers.mock import MockRig, make_rig
from drivers.mock_scene import MockObject, SyntheticWorld, attach_synthetic_scene
from vfgrasp_bt.core.perception.synthetic import ObjectState

FINGERS = ("left", "right")


@pytest.fixture
def rig_world() -> tuple[MockRig, SyntheticWorld]:
    rig = make_rig()
    world = attach_synthetic_scene(rig, seed=3)
    rig.camera.start()
    return rig, world


def frames(rig: MockRig, n: int) -> None:
    for _ in range(n):
        rig.camera.read(0.1)


def close_to(rig: MockRig, closure: float, n: int = 60) -> None:
    rig.hand.command(dict.fromkeys(FINGERS, closure))
    rig.hand.flush()
    frames(rig, n)


def contact(world: SyntheticWorld, squash: float = 0.0) -> float:
    return world.scene.contact_closure(replace(world.obj.start, squash=squash))


def lift(rig: MockRig, dz_mm: float, n: int = 60) -> None:
    p = rig.arm.pose()
    rig.arm.move_to(replace(p, z_mm=p.z_mm + dz_mm), 100.0)
    frames(rig, n)


def test_attaches_itself_to_the_rig(rig_world):
    rig, world = rig_world
    assert rig.extras["world"] is world
    assert rig.camera.intrinsics == world.scene.intrinsics


def test_nothing_until_the_feeder_is_asked(rig_world):
    rig, world = rig_world
    frames(rig, 2)
    assert world.state is None
    assert rig.hand.block_at == {"left": None, "right": None}
    assert world.ground_truth() == {"object_present": False, "lifted": False, "dropped": False,
                                    "max_squash": 0.0, "damaged": False}
    empty = rig.camera.read(0.1).color_bgr
    rig.feeder.request_object()
    assert world.state == world.obj.start
    seen = rig.camera.read(0.1).color_bgr
    assert world.ground_truth()["object_present"] is True
    assert np.abs(seen.astype(int) - empty.astype(int)).mean() > 1.0  # the object shows in the image


def test_fingers_are_blocked_where_the_image_shows_full_compression(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    frames(rig, 1)
    c0, c_full = contact(world), contact(world, world.obj.max_squash)
    assert 0.0 < c0 < c_full < 1.0
    assert rig.hand.block_at == dict.fromkeys(FINGERS, c_full)
    close_to(rig, 1.0)
    assert rig.hand.closure == pytest.approx(dict.fromkeys(FINGERS, c_full))


def test_no_squash_before_contact(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    close_to(rig, contact(world) - 0.05)
    assert world.state.squash == 0.0 and not world.gripped
    assert world.ground_truth()["max_squash"] == 0.0


def test_squash_grows_past_contact_so_the_image_contact_matches_the_fingers(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    c0, c_full = contact(world), contact(world, world.obj.max_squash)
    squashes = []
    for closure in np.linspace(c0 + 0.02, c_full - 0.02, 4):
        close_to(rig, float(closure))
        s = world.state.squash
        squashes.append(s)
        assert world.scene.contact_closure(replace(world.obj.start, squash=s)) == pytest.approx(closure, abs=1e-4)
    assert squashes == sorted(squashes) and squashes[0] > 0.0
    assert world.gripped
    assert world.ground_truth()["max_squash"] == pytest.approx(squashes[-1], abs=1e-4)


def test_damage_is_squash_beyond_the_limit_and_max_squash_is_kept(rig_world):
    rig, world = rig_world
    world.obj = MockObject(damage_squash=0.2)
    rig.feeder.request_object()
    close_to(rig, 1.0)
    assert world.ground_truth()["damaged"] is True
    assert world.ground_truth()["max_squash"] == pytest.approx(world.obj.max_squash, abs=1e-4)
    close_to(rig, 0.0)
    assert world.state.squash == 0.0
    assert world.ground_truth()["max_squash"] == pytest.approx(world.obj.max_squash, abs=1e-4)


def test_grip_rides_with_the_arm(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    close_to(rig, contact(world) + 0.05)
    start = world.state
    lift(rig, 30.0)
    assert rig.arm.pose().z_mm == pytest.approx(150.0)
    assert world.lifted and not world.dropped
    assert (world.state.x_m, world.state.y_m) == (start.x_m, start.y_m)
    assert world.ground_truth()["lifted"] is True


def test_lifting_without_a_grip_drops_the_object(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    close_to(rig, contact(world) - 0.1)
    lift(rig, 30.0)
    assert world.dropped and not world.lifted
    assert world.state.y_m == pytest.approx(world.obj.start.y_m + 0.2)
    assert rig.hand.block_at == {"left": None, "right": None}
    truth = world.ground_truth()
    assert truth["dropped"] is True and truth["lifted"] is False
    close_to(rig, 1.0)
    assert rig.hand.closure["left"] > contact(world, world.obj.max_squash)  # nothing in the way now


def test_a_small_arm_jitter_is_not_a_lift(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    lift(rig, 1.5)
    assert not world.dropped and not world.lifted


def test_remove_clears_the_object_and_the_blocks(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    frames(rig, 1)
    rig.feeder.remove_object()
    assert world.state is None and rig.hand.block_at == {"left": None, "right": None}
    frames(rig, 1)
    assert world.ground_truth()["object_present"] is False


def test_a_new_item_after_a_drop_starts_fresh(rig_world):
    rig, world = rig_world
    rig.feeder.request_object()
    lift(rig, 30.0)
    assert world.dropped
    rig.feeder.request_object()
    assert world.state == world.obj.start and not world.dropped
    assert world.pick_z_mm == pytest.approx(rig.arm.pose().z_mm)
    frames(rig, 2)
    assert not world.dropped


def test_the_start_state_and_seed_are_used():
    a, b = make_rig(), make_rig()
    start = ObjectState(x_m=0.004)
    wa = attach_synthetic_scene(a, MockObject(start=start), seed=1)
    attach_synthetic_scene(b, MockObject(start=start), seed=1)
    for rig in (a, b):
        rig.camera.start()
        rig.feeder.request_object()
    assert wa.state.x_m == 0.004
    assert np.array_equal(a.camera.read(0.1).color_bgr, b.camera.read(0.1).color_bgr)
