"""`perceive`: hand always, object and contact once the colour model is known; settings shared."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.capture_background import CaptureBackground
from behaviours.detect_object import DetectObject
from behaviours.perceive import Perceive
from behaviours.wait_for_object import WaitForObject
from tests.behaviours.conftest import make_bench
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.perception.settings import PerceptionSettings


def test_hand_only_until_the_object_model_exists():
    bench = make_bench([CaptureBackground(name="bg", frames=2, settle_frames=0)])
    bench.tick()
    perceive = bench.root.children[1]
    assert perceive.status == Status.SUCCESS
    hand = bench.get(K.HAND_OBS)
    assert hand.all_visible, "both fingers are seen in the synthetic scene"
    assert bench.get(K.OBJECT_OBS) is None
    assert bench.get(K.CONTACT) is None
    obs = bench.get(K.OBSERVATION)
    assert obs.hand is hand and obs.obj is None


def test_object_and_contact_after_detection():
    bench = make_bench([CaptureBackground(name="bg", frames=2, settle_frames=0), WaitForObject(name="wait"),
                        DetectObject(name="detect")])
    assert bench.run(60) == Status.SUCCESS
    bench.tick()
    obj = bench.get(K.OBJECT_OBS)
    assert obj is not None and obj.area_px > 1000
    contact = bench.get(K.CONTACT)
    assert contact is not None and not contact.any, "open fingers do not touch the object"


def test_settings_from_the_recipe_mapping_reach_the_blackboard():
    p = Perceive(name="perceive", settings={"contact_threshold_px": 20.0})
    assert p.settings == PerceptionSettings(contact_threshold_px=20.0)
    bench = make_bench([CaptureBackground(name="bg", frames=1, settle_frames=0)])
    bench.root.children[1] = p  # the runner passes the recipe's perception section like this
    p.parent = bench.root
    p.setup(cell=bench.cell)
    bench.tick()
    assert bench.get(K.PERCEPTION_SETTINGS).contact_threshold_px == 20.0
