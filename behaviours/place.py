"""`place`: carry the object above its place pose and lower it there, still watching the grip."""

from __future__ import annotations

from py_trees.common import Status

from behaviours._common import closures, preshape_closure, start_leg
from behaviours._guard import GUARD_PARAMS, StrainFollow, react, watch_settings
from behaviours.base import AsyncAction, Param
from vfgrasp_bt.core import keys as K
from vfgrasp_bt.core.camera_mount import camera_in_hand_of
from vfgrasp_bt.core.lift_paths import Waypoint
from vfgrasp_bt.core.perception.grip_watch import GripWatch
from vfgrasp_bt.core.perception.place_check import ItemSpot, item_spot, to_world
from vfgrasp_bt.core.preshape import Preshape
from vfgrasp_bt.core.ramp import ClosureRamp
from vfgrasp_bt.core.types import Pose

# an item on the table rises into the descending hand as far as the hand goes down, one held firmly
# not at all, one creeping in the grip a few per cent of it: half tells them apart
TOUCHDOWN_SHARE = 0.5
# an item sinking onto the table with the slowly opening pads goes down 1-2 mm a frame; one falling
# from them 5 mm in the first 1/30 s frame and 22 mm in two
SINK_MM_PER_FRAME = 3.0


class Place(AsyncAction):
    """Move above the place pose, then lower slowly onto it (the hand keeps its grip; `release`
    opens it). The drop guard keeps watching on the way there (a slip tightens the grip like
    in `lift`); on the final descent the table pushes the item, so only a lost item counts. Fails
    when the object is dropped or lost, on an arm error or a timeout: a drop during the place is
    a failed run, never a success.

    With `set_down_speed_per_s` the place ends by opening the fingers slowly to
    `set_down_closure` at the place pose: an item carried above the fingertips' level (pushed up
    between converging pads) then sinks with the widening pads onto the table instead of falling
    from where the hand let go of it.

    After a low `approach` (`/grasp/preshape`) the item is set down at the height it was picked
    from (the place pose lowered by the approach's descent), opening slowly (the approach's
    set-down speed unless one is given) to no wider than the pre-shape.

    With `touchdown_mm` the final descent ends where the item meets the table rather than at the
    place pose: the eye-in-hand depth sees the item stay where it is in the world while the hand
    goes on down (over the last `touchdown_mm` of the descent it rose into the hand by at least
    half as much). An item held firmly moves with the hand and one creeping in the grip rises a
    few per cent of the descent; neither reads as a touchdown. Not after a low approach: the item
    is set down at its pick height by the slow opening there."""

    tag = "place"
    params = (
        Param("to", Pose, doc="where the object is set down {x_mm, y_mm, z_mm, r_deg} (z: grasp height)"),
        Param("above_mm", float, 30.0, "mm", (0.0, 300.0), "approach from this far above the place pose"),
        Param("speed_mm_s", float, 120.0, "mm/s", (1.0, 1000.0), "speed to the approach point"),
        Param("lower_speed_mm_s", float, 40.0, "mm/s", (1.0, 500.0), "speed of the final descent"),
        Param("slow_last_mm", float, 0.0, "mm", (0.0, 100.0),
              "the descent's last mm go at slow_speed_mm_s (0: all at lower_speed_mm_s): a rigid item held firmly "
              "meets the table with an impact that grows with the speed, and a fragile one breaks from it"),
        Param("slow_speed_mm_s", float, 10.0, "mm/s", (1.0, 500.0), "speed of the descent's last mm"),
        Param("accel_mm_s2", float, 0.0, "mm/s^2", (0.0, 20000.0), "acceleration (0: the arm's default)"),
        Param("timeout_s", float, 30.0, "s", (0.1, 600.0), "fail when not placed by then"),
        Param("watch", bool, True, doc="watch the grip (drop guard, lost object) while placing"),
        Param("set_down_speed_per_s", float, 0.0, "1/s", (0.0, 2.0),
              "after the descent, open the fingers at this closure speed to set the item down "
              "(0: keep the grip; `release` opens it)"),
        Param("set_down_closure", float, 0.0, "1", (0.0, 1.0), "closure the slow set-down opens to"),
        Param("touchdown_mm", float, 0.0, "mm", (0.0, 50.0),
              "on the final descent, an item that rose into the hand by at least half of the hand's last "
              "touchdown_mm of descent (seen in depth) has met the table: the arm stops there and the item is "
              "set down (0: descend to the place pose whatever it meets). An item that slid down in the grip "
              "meets the table early; driven on, the fingers are dragged down it under load"),
        Param("touchdown_force_n", float, 0.0, "N", (0.0, 100.0),
              "on the final descent, a finger's force reading this far above what it read as the descent began: "
              "the item is pressed against the table (a flat item that met it tilted wedges into one pad), the "
              "arm stops there and the item is set down (0: off)"),
        *(p for p in GUARD_PARAMS if p.name != "rotation_deg"),
    )
    reads = (K.HAND_STATE,)
    optional_reads = (K.OBSERVATION, K.CAMERA_FRAME, K.HELD_GRIP, K.GRASP_DECISION, K.GRASP_PRESHAPE, K.ARM_STATE,
                      K.FORCE_N, K.ITEM_SIZE)
    writes = (K.GUARD_EVENTS, K.REGRASP_REQUEST, K.HELD_GRIP, K.ITEM_DROPPED, K.PLACE_HELD_AT, K.PLACE_LET_GO_AT,
              K.PLACE_LYING_TOP, K.SETTING_DOWN)
    uses = ("arm", "hand", "camera")

    def start(self) -> Status | None:
        self.write(K.SETTING_DOWN, False)
        self.write(K.PLACE_LET_GO_AT, None)
        # the item measured at the grasp pose before the pick: its table lay table_z_mm below the hand
        # there; the place pose is the grasp height over the place's table
        size = self.read(K.ITEM_SIZE)
        self.write(K.PLACE_LYING_TOP, None if size is None else self.p.to.z_mm + size.table_z_mm + size.height_mm)
        choice = self.read(K.GRASP_PRESHAPE) or Preshape()
        self.to = to = self.p.to.offset(dz_mm=choice.dz_mm)
        self.set_down_closure = max(self.p.set_down_closure, preshape_closure(choice))
        self.set_down_speed = self.p.set_down_speed_per_s or choice.set_down_speed_per_s
        p = self.p
        # above the place pose, down at lower_speed_mm_s, the last slow_last_mm at slow_speed_mm_s
        self.legs = [Waypoint(to.offset(dz_mm=p.above_mm), p.speed_mm_s, p.accel_mm_s2)] if p.above_mm > 0 else []
        self.descent_leg = len(self.legs)   # the legs from here on lower the item onto the table
        slow_mm = min(p.slow_last_mm, p.above_mm)
        if slow_mm > 0:
            self.legs += [Waypoint(to.offset(dz_mm=slow_mm), p.lower_speed_mm_s, p.accel_mm_s2),
                          Waypoint(to, p.slow_speed_mm_s, p.accel_mm_s2)]
        else:
            self.legs.append(Waypoint(to, p.lower_speed_mm_s, p.accel_mm_s2))
        self.watch: GripWatch | None = None
        self.motion = None
        self.last_index = None
        # the descent so far, per frame with the item measured in depth: (arm z, item top in the hand frame)
        self.descent: list[tuple[float, float]] = []
        self.descent_force: dict[str, float] | None = None   # the force reading as the descent began
        self.let_go: ItemSpot | None = None   # where the item was as the fingers began to let it go (world)
        self.sinking = False
        self.mount = camera_in_hand_of(self.require_cell().config)
        # a low-approached item is set down at its pick height by the slow opening
        self.low = choice.low
        self._note_held_at()
        if self.p.watch:
            obs = self.read(K.OBSERVATION)
            if obs is None or obs.obj is None or obs.hand.mean_centroid_px is None:
                return self.fail("the object is not seen in the hand at the start of the place")
            fingers = tuple(self.require_cell().hand.fingers)
            present = closures(self.read(K.HAND_STATE), fingers)
            decision = self.read(K.GRASP_DECISION)
            held = self.read(K.HELD_GRIP) or (decision.closure if decision is not None else None) or present
            grip = {f: float(held.get(f, present[f])) for f in fingers}
            # an item turning on the way down is harmless: no rotation guard
            self.strain = StrainFollow(decision)
            self.watch = GripWatch(watch_settings(self.p, rotation_deg=0.0), obs, grip, "place", self.strain.max_strain)
        self.leg = -1
        self.motion = None
        self.opening: ClosureRamp | None = None
        self._next()
        return None

    def _note_held_at(self) -> None:
        """Where the carried item sits in the hand now: where it should stand once set down
        (`verify_place` looks there); None without the camera mount or the item's depth."""
        self.write(K.PLACE_HELD_AT, self._spot(self.read(K.CAMERA_FRAME), self.read(K.OBSERVATION)))

    def _spot(self, frame, obs) -> ItemSpot | None:
        """The carried item's spot in the hand frame in this frame (None: no mount, not seen or no depth)."""
        if self.mount is None or frame is None or obs is None or obs.obj is None:
            return None
        return item_spot(frame, obs.obj, self.mount)

    def _next(self) -> bool:
        self.leg += 1
        self.motion = start_leg(self, self.legs, self.leg)
        if self.motion is None:
            return False
        self.feedback_message = "placing: " + ("above the place" if self.leg < self.descent_leg else "down")
        return True

    def poll(self) -> Status:
        if self.opening is not None:
            return self._set_down()
        assert self.motion is not None
        if self.watch is not None:
            self.require_cell().hand.command(self.watch.grip)
            frame, obs = self.read(K.CAMERA_FRAME), self.read(K.OBSERVATION)
            if frame is not None and obs is not None and frame.index != self.last_index:
                self.last_index = frame.index
                descending = self.leg >= self.descent_leg
                verdict = self.watch.update(obs, self.now(), self.leg + 1, watch_guards=not descending,
                                            strain=self.strain.update(frame, obs))
                status = react(self, self.watch, verdict)
                if status is not None:
                    return status
                if descending and (self._touched_down(frame, obs) or self._pressed()):
                    return self._descended()
        if self.motion.error is not None:
            return self.fail(f"arm move failed: {self.motion.error}")
        if self.motion.done() and not self._next():
            return self._descended()
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"not placed within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def _touched_down(self, frame, obs) -> bool:
        """On the final descent: does the item stay in the world while the hand goes down (it rose
        into the hand by at least half of the last `touchdown_mm` of descent)? Stops the arm when it
        does."""
        if self.p.touchdown_mm <= 0 or self.low:
            return False
        arm, spot = self.read(K.ARM_STATE), self._spot(frame, obs)
        if arm is None or spot is None:
            return False
        z, top = arm.pose.z_mm, spot.top_mm
        self.descent.append((z, top))
        back = next(((z0, top0) for z0, top0 in reversed(self.descent[:-1]) if z0 - z >= self.p.touchdown_mm), None)
        if back is None:
            return False
        travel, rose = back[0] - z, top - back[1]
        if rose < TOUCHDOWN_SHARE * travel:
            return False
        above = self._stop_descent()
        self.emit("touchdown", f"the item met the table {above:.1f} mm above the place pose: it rose {rose:.1f} mm "
                               f"into the hand over the last {travel:.1f} mm of the descent",
                  rose_mm=round(rose, 2), travel_mm=round(travel, 2), above_mm=round(above, 2))
        return True

    def _stop_descent(self) -> float:
        """Stop the arm where it is (the item met the table); how far above the place pose that is (mm)."""
        assert self.motion is not None
        self.motion.cancel()
        self.require_cell().arm.stop()
        arm = self.read(K.ARM_STATE)
        return arm.pose.z_mm - self.to.z_mm if arm is not None else float("nan")

    def _pressed(self) -> bool:
        """On the final descent: has a finger's force reading risen `touchdown_force_n` above what it
        read as the descent began (the item pressed against the table)? Stops the arm when it has."""
        forces = self.read(K.FORCE_N)
        if self.p.touchdown_force_n <= 0 or forces is None:
            return False
        now = {f: float(v) for f, v in forces.items()}
        if self.descent_force is None:
            self.descent_force = now
            return False
        finger, rise = max(((f, now[f] - self.descent_force.get(f, now[f])) for f in now), key=lambda x: x[1])
        if rise < self.p.touchdown_force_n:
            return False
        above = self._stop_descent()
        self.emit("touchdown", f"the item pressed against the table {above:.1f} mm above the place pose: the "
                               f"{finger} finger's force reading rose {rise:.2f} N",
                  finger=finger, force_rise_n=round(rise, 3), above_mm=round(above, 2))
        return True

    def _descended(self) -> Status:
        """The descent is over (at the place pose, or where the item met the table): note where the
        item is (`verify_place` compares it with where it stands after the release), set it down."""
        self.let_go = self._world_spot()
        self.sinking = True
        self.write(K.PLACE_LET_GO_AT, self.let_go)
        if self.set_down_speed > 0:
            return self._set_down()
        self.emit("placed", f"set down at {self.to}")
        return Status.SUCCESS

    def _world_spot(self) -> ItemSpot | None:
        spot, arm = self._spot(self.read(K.CAMERA_FRAME), self.read(K.OBSERVATION)), self.read(K.ARM_STATE)
        return to_world(spot, arm.pose) if spot is not None and arm is not None else None

    def _follow_sinking(self) -> None:
        """While the fingers open onto the table, the note of where the item was let go follows it
        down as long as it sinks with the pads; once it drops faster it fell, and the note stays
        where the fall began."""
        frame = self.read(K.CAMERA_FRAME)
        if not self.sinking or self.let_go is None or frame is None or frame.index == self.last_index:
            return
        self.last_index = frame.index
        now = self._world_spot()
        if now is None:
            return
        if self.let_go.top_mm - now.top_mm > SINK_MM_PER_FRAME:
            self.sinking = False
            return
        self.let_go = now
        self.write(K.PLACE_LET_GO_AT, now)

    def _set_down(self) -> Status:
        """Open the fingers step by step from the held grip to `set_down_closure` (guards off:
        the item is meant to leave the fingers here, onto the table)."""
        hand = self.require_cell().hand
        fingers = tuple(hand.fingers)
        now = self.now()
        target = self.set_down_closure
        if self.opening is None:
            self.write(K.SETTING_DOWN, True)  # a force servo beside the place stops commanding the hand
            held = self.watch.grip if self.watch is not None else closures(self.read(K.HAND_STATE), fingers)
            self.opening = ClosureRamp(held, dict.fromkeys(held, target), self.set_down_speed, now, closing=False)
            self.feedback_message = "placing: setting down"
        hand.command(self.opening.advance(now))
        self._follow_sinking()
        present = closures(self.read(K.HAND_STATE), fingers)
        if self.opening.at_limit and all(present[f] <= target + 0.03 for f in fingers):
            self.emit("placed", f"set down at {self.to} (fingers opened to {target:g} at "
                      f"{self.set_down_speed:g}/s)")
            return Status.SUCCESS
        if self.elapsed_s() > self.p.timeout_s:
            return self.fail(f"not placed within {self.p.timeout_s:g} s")
        return Status.RUNNING

    def cancel(self) -> None:
        if getattr(self, "motion", None) is not None:
            self.motion.cancel()
        self.write(K.SETTING_DOWN, False)  # a retry's force servo must hold again before its own place

