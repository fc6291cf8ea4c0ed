"""Synthetic scenes of known geometry for the perception tests (small frames keep them fast)."""

from __future__ import annotations

import pytest

from vfgrasp_bt.core.perception.background import Background, BackgroundBuilder, detect_object
from vfgrasp_bt.core.perception.colour_model import ObjectModel
from vfgrasp_bt.core.perception.settings import PerceptionSettings
from vfgrasp_bt.core.perception.synthetic import ObjectSpec, ObjectState, SyntheticScene

TWO_COLOURS = ((40, 140, 230), (60, 190, 70))  # orange and green (BGR)


def build_background(scene: SyntheticScene, closure: float = 0.0, frames: int = 4) -> Background:
    builder = BackgroundBuilder()
    for i in range(frames):
        builder.add(scene.render(closure, None, index=i))
    return builder.build()


def learn_model(scene: SyntheticScene, state: ObjectState, closure: float = 0.0,
                settings: PerceptionSettings | None = None) -> ObjectModel:
    settings = settings or PerceptionSettings()
    detection = detect_object(build_background(scene, closure), scene.render(closure, state, index=10),
                              settings)
    assert detection is not None
    return detection.model


@pytest.fixture
def settings() -> PerceptionSettings:
    return PerceptionSettings()


@pytest.fixture
def scene() -> SyntheticScene:
    return SyntheticScene(424, 240, seed=3, obj=ObjectSpec(colors_bgr=TWO_COLOURS))


@pytest.fixture
def box_scene() -> SyntheticScene:
    """A flat textured box (straight edges: areas and overlaps are analytic), no sensor noise."""
    return SyntheticScene(424, 240, seed=5, color_noise=0, depth_noise_units=0,
                          obj=ObjectSpec(shape="box", colors_bgr=TWO_COLOURS, half_width_m=0.015,
                                         half_height_m=0.012))
