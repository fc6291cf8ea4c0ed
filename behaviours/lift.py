"""`lift`: carry the object along the recipe's path while the drop and rotation guards watch."""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import closures, start_leg
from behaviours._guard import GUARD_PARAMS, StrainFollow, react, watch_settings
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.lift_paths import Waypoint, plan_lift
from vfgrasp_bt.core.perception.grip_watch import GripWatch
from vfgrasp_bt.core.perception.item_position import RiseTracker, item_top_mm
from vfgrasp_bt.core.types import Pose

PATH_PARAMS: tuple[Param, ...] = (
    Param("to", Pose, None, doc="where the path ends {x_mm, y_mm, z_mm, r_deg} (unset: straight above "
                                "the grasp by lift_mm)"),
    Param("lift_mm", float, 50.0, "mm", (1.0, 400.0), "straight lift before any disturbance"),
    Param("lift_off_mm", float, 0.0, "mm", (0.0, 100.0),
          "the first mm of the lift go slowly (0: no slow start): an item that slips at lift-off then "
          "slides at the lift-off speed while still on the table, so the drop guard sees it and "
          "tightens before it is carried, instead of after it has fallen"),
    Param("lift_off_speed_mm_s", float, 5.0, "mm/s", (1.0, 1000.0), "speed of the slow start"),
    Param("reseat", bool, True, doc="a tightening in the slow start stops the arm and lowers the item back onto "
          "the table before the slow start begins again with the tighter grip: an item still sliding at the end "
          "of the slow start would be carried on the pads' last millimetres, or left behind at the fast lift"),
    Param("disturbance", str, "none", doc="none: one move; fast: at the top speed and acceleration; "
          "shake: lift, quick strokes, on; paper: fast lift, sideways and vertical shakes, on",
          choices=("none", "fast", "shake", "paper")),
    Param("speed_mm_s", float, 100.0, "mm/s", (1.0, 1000.0), "speed of the ordinary legs"),
    Param("accel_mm_s2", float, 1000.0, "mm/s^2", (1.0, 20000.0), "acceleration of the ordinary legs"),
    Param("max_speed_mm_s", float, 300.0, "mm/s", (1.0, 1000.0), "speed of the disturbing legs"),
    Param("max_accel_mm_s2", float, 10000.0, "mm/s^2", (1.0, 20000.0), "acceleration of the disturbing legs"),
    Param("amplitude_mm", float, 15.0, "mm", (1.0, 100.0), "shake stroke"),
    Param("cycles", int, 2, "1", (1, 20), "shake strokes back and forth"),
    Param("axis", str, "y", doc="shake direction", choices=("x", "y", "z")),
    Param("timeout_s", float, 30.0, "s", (0.1, 600.0), "fail when the path is not done by then"),
)


class Lift(AsyncAction):
    """Move the arm along a path (a preset with the paper's kind of disturbances, or waypoints)
    while the drop guard (object-to-fingers distance change) and the rotation guard (principal
    axis turn) run every frame. On a detection the `on_detection` policy reacts: `tighten` closes
    the fingers one step (the guards re-baseline), a bounded number of times; `fail` stops; `ignore`
    only records. The rotation guard ignores a nearly round region (`min_elongation`), whose axis
    flips when it is squashed. Fails when the object is lost from view or leaves the fingers.
    With the cell's camera mount it also follows how far the item's top rises in the world (arm
    height plus the top of its depth points in the hand frame): an item that never rose was left on
    the table by fingers sliding up over it, not dropped (`regrasp` can tell the two apart).
    A tightening during the slow start (`lift_off_mm`) re-seats the item (`reseat`): the arm stops,
    goes back down to where the lift began with the guards paused (only the lost checks run: the
    pads slide down the resting item), and the slow start begins again, each time with the tighter
    grip, until the item follows the hand or the tightenings run out. A slip there while a force
    servo beside the lift holds at its ceiling (`/force/at_ceiling`) ends the lift with a regrasp
    request: re-seating would only try the same grip again."""

    tag = "lift"
    params = (*PATH_PARAMS, *GUARD_PARAMS)
    reads = (K.OBSERVATION, K.HAND_STATE, K.ARM_STATE, K.CAMERA_FRAME)
    optional_reads = (K.GRASP_DECISION, K.HOLD_AT_CEILING)
    writes = (K.GUARD_EVENTS, K.REGRASP_REQUEST, K.HELD_GRIP, K.ITEM_DROPPED, K.ITEM_RISE_MM)
    uses = ("arm", "hand", "camera")

    def start(self) -> Status | None:
        cell = self.require_cell()
        obs = self.read(K.OBSERVATION)
        if obs is None or obs.obj is None or obs.hand.mean_centroid_px is None:
            return self.fail("the object and both fingers must be seen before the lift")
        fingers = tuple(cell.hand.fingers)
        decision = self.read(K.GRASP_DECISION)
        present = closures(self.read(K.HAND_STATE), fingers)
        # the grip to keep: the squeeze's decision, else what the hand was last told (a force servo's or
        # a probe's last command: a loaded finger lags it, so its present closure would loosen the grip)
        held = (decision.closure if decision is not None else None) or getattr(cell.hand, "commanded", None) \
            or present
        self.strain = StrainFollow(decision)
        self.watch = GripWatch(watch_settings(self.p), obs, {f: float(held.get(f, present[f])) for f in fingers},
                               "lift", self.strain.max_strain)
        self.write(K.GUARD_EVENTS, self.watch.detections)
        self.write(K.HELD_GRIP, self.watch.grip)
        self.last_index = None
        self.mount = camera_in_hand_of(cell.config)
        self.rise = RiseTracker()
        arm = self.read(K.ARM_STATE)
        start_pose: Pose = arm.pose if arm is not None else cell.arm.pose()
        p = self.p
        self.waypoints: list[Waypoint] = plan_lift(
            start_pose, p.to, None if p.disturbance == "none" else p.disturbance, lift_mm=p.lift_mm,
            lift_off_mm=p.lift_off_mm, lift_off_speed_mm_s=p.lift_off_speed_mm_s, speed_mm_s=p.speed_mm_s,
            accel_mm_s2=p.accel_mm_s2, max_speed_mm_s=p.max_speed_mm_s, max_accel_mm_s2=p.max_accel_mm_s2,
            amplitude_mm=p.amplitude_mm, cycles=p.cycles, axis=p.axis)
        self.start_pose = start_pose
        self.lift_off_leg = 0 if p.lift_off_mm > 0 else None
        self.returning = False
        self.reseats = 0
        self.leg = -1
        self.motion = None
        self._next_leg()
        return None

    def _reseat(self) -> None:
        """Stop the slow start, go back down to where the lift began, then start it again."""
        assert self.lift_off_leg is not None
        if self.motion is not None:
            self.motion.cancel()
        self.require_cell().arm.stop()
        off = self.waypoints[self.lift_off_leg]
        back = Waypoint(self.start_pose, off.speed_mm_s, off.accel_mm_s2)
        self.waypoints.insert(self.leg, back)
        self.lift_off_leg = self.leg + 1
        self.reseats += 1
        self.returning = True
        self.leg -= 1
        self._next_leg()
        self.emit("reseat", f"slipping in the slow start: back down to re-seat the item ({self.reseats})",
                  reseats=self.reseats)

    def _next_leg(self) -> bool:
        self.leg += 1
        self.motion = start_leg(self, self.waypoints, self.leg)
        if self.motion is None:
            return False
        w = self.waypoints[self.leg]
        self.feedback_message = f"leg {self.leg + 1}/{len(self.waypoints)} to {w.pose}"
        return True

    def poll(self) -> Status:
        obs = self.read(K.OBSERVATION)
        frame = self.read(K.CAMERA_FRAME)
        self.require_cell().hand.command(self.watch.grip)
        if frame is not None and frame.index != self.last_index and obs is not None:
            self.last_index = frame.index
            self._follow_rise(frame, obs)
            verdict = self.watch.update(obs, self.now(), self.leg + 1, watch_guards=not self.returning,
                                        strain=self.strain.update(frame, obs))
            status = react(self, self.watch, verdict)
            if status is not None:
                return status
            if verdict.tightened and self.p.reseat and self.leg == self.lift_off_leg:
                if self.read(K.HOLD_AT_CEILING):
                    # a re-seat would try the same grip again: a regrasp probes the item afresh
                    why = "the item slips in the slow start with the force servo's hold at its ceiling"
                    self.write(K.REGRASP_REQUEST, why)
                    return self.fail(why)
                self._reseat()
        if self.motion is not None:
            if self.motion.error is not None:
                return self.fail(f"arm move failed: {self.motion.error}")
            if self.motion.done():
                self.returning = False
                if not self._next_leg():
                    tightens = self.watch.tightens
                    self.emit("lifted", f"path done, {len(self.watch.detections)} guard detection(s), "
                              f"{tightens} tightening(s), {self.reseats} re-seat(s)", tightens=tightens,
                              reseats=self.reseats)
                    return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"path not finished within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def _follow_rise(self, frame, obs) -> None:
        """The item top's world height now against the lift's first frame; the largest rise so far."""
        arm = self.read(K.ARM_STATE)
        if self.mount is None or arm is None or obs.obj is None:
            return
        top = item_top_mm(frame, obs.obj, self.mount)
        if top is not None:
            self.write(K.ITEM_RISE_MM, round(self.rise.update(arm.pose.z_mm, top), 2))

    def cancel(self) -> None:
        if self.motion is not None:
            self.motion.cancel()
        self.require_cell().arm.stop()
