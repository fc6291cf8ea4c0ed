"""The MJCF is built from parameters: it compiles, and carries the hand colour, the D405
intrinsics, the pad touch sensors, tendons and flex bodies where the catalogue says so."""

from __future__ import annotations

import mujoco
import pytest

from drivers.sim.catalogue import load_object
from drivers.sim.model import HandGeometry, SceneParams, build_mjcf
from drivers.sim.world import d405_intrinsics
from vfgrasp_bt.core.types import HAND_APPEARANCE


def scene(width=424, height=240, hand=None) -> SceneParams:
    i = d405_intrinsics(width, height)
    return SceneParams(i, 0.002, hand or HandGeometry())


def test_empty_table_compiles_with_camera_sensors_and_tendons():
    xml = build_mjcf(scene(), None)
    m = mujoco.MjModel.from_xml_string(xml)
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SENSOR, i) for i in range(m.nsensor)}
    assert any("left" in n for n in names) and any("right" in n for n in names), names
    assert m.ntendon >= 2 and m.ncam >= 1
    assert m.cam_resolution[0].tolist() == [424, 240]
    b, _g, r = HAND_APPEARANCE.color_bgr
    assert f"{r / 255:.3g}" in xml and f"{b / 255:.3g}" in xml, "fingers painted the known hand colour"


@pytest.mark.parametrize("name, soft", [("toy_cake", False), ("tofu", True)])
def test_rigid_and_soft_objects(name, soft):
    m = mujoco.MjModel.from_xml_string(build_mjcf(scene(), load_object(name)))
    assert (m.nflex > 0) is soft


def test_resolution_and_geometry_are_parameters():
    xml = build_mjcf(scene(848, 480, HandGeometry(open_gap_m=0.09)), None)
    m = mujoco.MjModel.from_xml_string(xml)
    assert m.cam_resolution[0].tolist() == [848, 480]
    assert xml != build_mjcf(scene(848, 480), None), "the hand geometry changes the model"


def test_flex_vertex_counts_follow_the_size_within_the_minimum_and_8():
    from drivers.sim.model import flex_counts

    strawberry, hamburger = load_object("strawberry"), load_object("hamburger_steak")
    assert flex_counts(strawberry) == (4, 4, 4)
    assert flex_counts(strawberry, 6) == (6, 6, 6)
    assert max(flex_counts(hamburger)) == 8 and min(flex_counts(hamburger, 6)) == 6
    import dataclasses

    xml = build_mjcf(dataclasses.replace(scene(), flex_min_vertices=6), strawberry)
    assert 'count="6 6 6"' in xml
