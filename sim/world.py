"""The simulated cell: a `World` built from a Scene, stepped in fixed ticks.

Time is an integer tick counter (simulated time = tick * scene.settings.tick, never a running
float sum), commands are plain data (`JointPath`) started at a tick, and every random choice is
seeded, so the same scene, mode and commands give a bit-identical final state, and a snapshot
(`snapshot()` / `restore()`) taken at any tick continues exactly like the uninterrupted run.

Modes: REALITY steps a discrete MultibodyPlant with contact (the grasp holds by friction);
PREVIEW and FAST_PREVIEW never step the plant but write the commanded positions of the tick
into its context, fingers stop at the object between them and a grasped object follows the
gripper. That state is a function of the tick's time, so without a view a motion's end is
computed at once (`step_motion`).

The whole state is plain data (`state()` / `set_state()`, a `sim.state.CellState`);
`snapshot()` / `restore()` carry it as an `executive.v1.WorldSnapshot` (`sim.snapshot`).

Motions are started with `begin_*` (which returns a `Motion`) and then stepped by the caller,
one short synchronous `step()` per tick, until `finished(motion)`; `sim.driver.run_motion` does
that from asyncio. A world is used by one motion at a time; `step()` and the readers take a lock,
so stepping may happen in a worker thread while another thread reads.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from pathlib import Path

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.tree import Body
from pydrake.systems.analysis import InitializeParams

from sim.errors import (
    GraspMissed,
    NotHolding,
    ObjectDropped,
    SimError,
    SnapshotMismatch,
    UnknownObject,
    UnknownPlace,
)
from sim.grasping import Grasp, cube_between_fingers, squared
from sim.models.generate import FINGER_EFFORT, FINGER_TRAVEL
from sim.planning import ArmPlan, ArmPlanner
from sim.scene import Place, Scene, SceneObject, load_scene
from sim.snapshot import state_from_proto, state_to_proto
from sim.state import CellState, ObjectState
from sim.station import N_ARM, Mode, Station, build_station
from sim.trajectory import JointPath, Sampler

MIN_ARM_DURATION = 0.6  # s: even a short move takes this long
DEFAULT_SPEED = 0.25  # m/s of the grasp frame
DEFAULT_JOINT_SPEED = 1.0  # rad/s of the fastest joint
GRIPPER_DURATION = 0.4  # s to open or close
GRIPPER_SETTLE = 0.25  # s after that before the outcome is judged
ARM_TOLERANCE = 0.01  # rad: a move has arrived when every joint is this close
ARM_TIMEOUT = 1.0  # s after the command ends before a move that has not arrived fails
DROP_TOLERANCE = 0.02  # m the held object may shift in the gripper before it counts as dropped
MISSED_OPENING = 0.005  # m: fingers this close together closed on nothing
GRIP_FRICTION = 1.0  # mu of finger and object (sim/models): holds mass * g < 2 * mu * effort
GRAVITY = 9.81


@dataclasses.dataclass(frozen=True)
class Motion:
    """A started command: done from `end_tick` on (once arrived), failed at `deadline_tick`."""

    kind: str  # "arm" or "gripper"
    end_tick: int
    deadline_tick: int
    goal: np.ndarray


class World:
    """A cell in one simulation mode. Build it once per run; it starts in the scene's state."""

    def __init__(
        self,
        scene: Scene,
        mode: Mode = Mode.REALITY,
        *,
        meshcat: Meshcat | None = None,
        run_in_thread: bool = False,
        realtime_rate: float = 0.0,
    ) -> None:
        """`meshcat`: show the world live there (not in FAST_PREVIEW; create, step and drop such
        a world on the thread that created the Meshcat). `run_in_thread`: the
        driver steps in a worker thread. `realtime_rate` > 0: the driver paces simulated time
        at that multiple of wall time (for watching PREVIEW); it never changes the result."""
        if meshcat is not None and mode is Mode.FAST_PREVIEW:
            raise ValueError("FAST_PREVIEW has no view; use PREVIEW to watch")
        if meshcat is not None and run_in_thread:
            # Meshcat aborts the process when used (or destroyed) off the thread that made it.
            raise ValueError("a world with a Meshcat view must be stepped on Meshcat's thread")
        self.scene = scene.validate()
        self.mode = Mode(mode)
        self.run_in_thread = run_in_thread
        self.realtime_rate = realtime_rate
        self._meshcat = meshcat
        self._station: Station = build_station(scene, self.mode, meshcat)
        self._planner = ArmPlanner()
        self._lock = threading.RLock()
        s = scene.settings
        self.tick_seconds = s.tick
        self._tick = 0
        self._objects = {o.name: o for o in scene.objects}
        plant, ctx = self._station.plant, self._station.plant_context
        self._arm_slice = self._station.arm_q_slice()
        self._finger_slice = self._station.gripper_q_slice()
        self._grasp_frame = plant.GetFrameByName("grasp_frame", self._station.gripper)
        q = plant.GetPositions(ctx)
        self._arm_command = JointPath.constant(q[self._arm_slice], 0.0)
        self._gripper_command = JointPath.constant(q[self._finger_slice], 0.0)
        self._arm = Sampler(self._arm_command)
        self._gripper = Sampler(self._gripper_command)
        self._grasp: Grasp | None = None
        self._initial = self.state()
        if self._station.visualizer is not None:
            # A Meshcat may outlive the world it showed (a served cell builds one per run):
            # clear what an earlier world left there, then draw this one.
            self._station.visualizer.Delete()
            self._publish_view()

    @classmethod
    def from_scene(cls, name_or_path: str | Path, mode: Mode = Mode.REALITY, **options) -> World:
        """A world for `sim/scenes/<name>.yaml` or a scene file."""
        return cls(load_scene(name_or_path), mode, **options)

    # --- reading the state ----------------------------------------------------------------

    @property
    def tick(self) -> int:
        return self._tick

    @property
    def time(self) -> float:
        return self._tick * self.tick_seconds

    @property
    def station(self) -> Station:
        return self._station

    def object_names(self) -> list[str]:
        return list(self._objects)

    def object(self, name: str) -> SceneObject:
        try:
            return self._objects[name]
        except KeyError:
            raise UnknownObject(name, self.object_names()) from None

    def place(self, name: str) -> Place:
        try:
            return self.scene.places[name]
        except KeyError:
            raise UnknownPlace(name, sorted(self.scene.places)) from None

    def object_pose(self, name: str) -> RigidTransform:
        body = self._body(name)
        with self._lock:
            return self._station.plant.EvalBodyPoseInWorld(self._station.plant_context, body)

    def arm_positions(self) -> np.ndarray:
        with self._lock:
            return self._positions()[self._arm_slice].copy()

    def arm_velocities(self) -> np.ndarray:
        with self._lock:
            return self._velocities()[self._arm_slice].copy()

    def finger_positions(self) -> np.ndarray:
        with self._lock:
            return self._positions()[self._finger_slice].copy()

    def opening(self) -> float:
        """Distance between the finger faces."""
        return float(self.finger_positions().sum())

    def gripper_pose(self) -> RigidTransform:
        with self._lock:
            return self._grasp_frame.CalcPoseInWorld(self._station.plant_context)

    @property
    def holding(self) -> str | None:
        return self._grasp.name if self._grasp else None

    @property
    def grasp(self) -> Grasp | None:
        return self._grasp

    def current_scene(self, name: str) -> Scene:
        """The scene with every object where it lies now (upright, its yaw kept): for saving
        the cell as it is."""
        objects = []
        for obj in self.scene.objects:
            X = self.object_pose(obj.name)
            objects.append(
                dataclasses.replace(
                    obj,
                    position=X.translation().tolist(),
                    yaw=RollPitchYaw(X.rotation()).yaw_angle(),
                )
            )
        return dataclasses.replace(self.scene, name=name, objects=objects)

    def state_vector(self) -> np.ndarray:
        """Every position and velocity of the plant, for comparing runs bit for bit."""
        with self._lock:
            plant, ctx = self._station.plant, self._station.plant_context
            return np.concatenate([plant.GetPositions(ctx), plant.GetVelocities(ctx)])

    # --- starting motions -----------------------------------------------------------------

    def plan_to_pose(
        self, X_WG: RigidTransform, alternatives: list[RigidTransform] | None = None
    ) -> ArmPlan:
        """A straight-line plan from the arm's position now to `X_WG` or one of the
        `alternatives` (default: turned by pi about the approach axis); UnreachablePose."""
        return self._planner.plan_line(self.arm_positions(), X_WG, alternatives or ())

    def check_reachable(
        self, X_WG: RigidTransform, alternatives: list[RigidTransform] | None = None
    ) -> None:
        """Raise UnreachablePose unless IK finds joints for `X_WG` (or an alternative); cheaper
        than a plan, for failing before the first motion of a sequence."""
        self._planner.check_reachable(self.arm_positions(), X_WG, alternatives or ())

    def begin_plan(self, plan: ArmPlan, speed: float = DEFAULT_SPEED) -> Motion:
        """Start an arm plan now; its duration follows from the Cartesian and joint speeds."""
        joint_travel = float(np.abs(plan.knots[-1] - plan.knots[0]).max())
        duration = max(MIN_ARM_DURATION, plan.distance / speed, joint_travel / DEFAULT_JOINT_SPEED)
        return self._begin_arm(plan.knots, duration)

    def begin_joints(self, q_goal: np.ndarray, speed: float = DEFAULT_JOINT_SPEED) -> Motion:
        """Start a joint-space move to `q_goal` now."""
        q_goal = np.asarray(q_goal, dtype=float)
        if q_goal.shape != (N_ARM,):
            raise SimError(f"a joint move needs {N_ARM} positions, got {q_goal.size}")
        plant = self._station.plant
        lower = plant.GetPositionLowerLimits()[self._arm_slice]
        upper = plant.GetPositionUpperLimits()[self._arm_slice]
        if np.any(q_goal < lower) or np.any(q_goal > upper):
            raise SimError("joint positions outside the arm's limits", f"limits {lower} .. {upper}")
        q_now = self.arm_positions()
        duration = max(MIN_ARM_DURATION, float(np.abs(q_goal - q_now).max()) / speed)
        return self._begin_arm(np.vstack([q_now, (q_now + q_goal) / 2, q_goal]), duration)

    def begin_gripper(self, close: bool) -> Motion:
        """Start opening or closing the fingers now. Closing is force limited: the fingers stop
        on whatever is between them. Opening releases the grasp."""
        with self._lock:
            if not close and self._grasp is not None:
                self._release()
            q_now = self._positions()[self._finger_slice]
            target = np.zeros(2) if close else np.full(2, FINGER_TRAVEL)
            t0 = self.time
            path = JointPath.through(
                np.array([t0, t0 + GRIPPER_DURATION]), np.vstack([q_now, target])
            )
            self._set_gripper_command(path)
            end = self._tick + _ticks(GRIPPER_DURATION + GRIPPER_SETTLE, self.tick_seconds)
            return Motion("gripper", end, end, target)

    def _begin_arm(self, knots: np.ndarray, duration: float) -> Motion:
        with self._lock:
            t0 = self.time
            times = t0 + duration * np.linspace(0.0, 1.0, len(knots))
            self._set_arm_command(JointPath.through(times, knots))
            end = self._tick + _ticks(duration, self.tick_seconds)
            deadline = end + _ticks(ARM_TIMEOUT, self.tick_seconds)
            return Motion("arm", end, deadline, knots[-1].copy())

    def finished(self, motion: Motion) -> bool:
        """Whether `motion` is done; raises SimError if the arm did not arrive in time."""
        if self._tick < motion.end_tick:
            return False
        if motion.kind == "gripper" or self.mode.kinematic:
            return True
        if float(np.abs(self.arm_positions() - motion.goal).max()) < ARM_TOLERANCE:
            return True
        if self._tick >= motion.deadline_tick:
            raise SimError(
                "the arm did not reach its goal",
                f"still off by more than "
                f"{ARM_TOLERANCE} rad {ARM_TIMEOUT} s after the motion ended",
            )
        return False

    def halt(self) -> None:
        """Hold the arm and fingers where they are from this tick on (a stop)."""
        with self._lock:
            q = self._positions()
            self._set_arm_command(JointPath.constant(q[self._arm_slice], self.time))
            if self._grasp is None:
                self._set_gripper_command(JointPath.constant(q[self._finger_slice], self.time))

    # --- grasping ---------------------------------------------------------------------------

    def finish_close(self) -> Grasp:
        """After a close: what the fingers hold. Raises GraspMissed if they closed on nothing."""
        with self._lock:
            name = self._object_between_fingers()
            opening = float(self._positions()[self._finger_slice].sum())
            if name is None or opening < MISSED_OPENING:
                raise GraspMissed(
                    "grasp missed: the gripper closed on nothing",
                    f"finger opening {opening * 1000:.1f} mm at "
                    f"{_fmt(self._grasp_frame.CalcPoseInWorld(self._station.plant_context))}",
                )
            X_GO = self._X_GO(name)
            if self.mode.kinematic:
                X_GO = squared(X_GO)  # the closing fingers centre and square the cube
            self._grasp = Grasp(name, X_GO)
            self._update_kinematic_objects()
            return self._grasp

    def check_grasp(self) -> None:
        """Raise ObjectDropped (after halting) if the held object has left its grasp."""
        grasp = self._grasp
        if grasp is None:
            return
        with self._lock:
            X_GO = self._X_GO(grasp.name)
        shift = float(np.linalg.norm(X_GO.translation() - grasp.X_GO.translation()))
        if shift > DROP_TOLERANCE:
            self._grasp = None
            self.halt()
            raise ObjectDropped(
                f"object dropped: {grasp.name!r} slipped out of the gripper",
                f"it moved {shift * 1000:.0f} mm in the grasp frame",
            )

    def require_holding(self, name: str) -> Grasp:
        self.object(name)
        if self._grasp is None or self._grasp.name != name:
            held = f"holds {self._grasp.name!r}" if self._grasp else "holds nothing"
            raise NotHolding(f"not holding {name!r}", f"the gripper {held}")
        return self._grasp

    def can_hold(self, name: str) -> bool:
        """Whether the fingers' squeeze can carry the object against gravity."""
        return self.object(name).mass * GRAVITY < 2 * GRIP_FRICTION * FINGER_EFFORT

    # --- stepping ---------------------------------------------------------------------------

    def step(self, ticks: int = 1) -> None:
        """Advance `ticks` ticks, synchronously (about a millisecond per tick in REALITY). A
        kinematic world computes only the last of them: its state is a function of the time
        (see `step_motion` for when that holds)."""
        with self._lock:
            if self._station.simulator is None:
                self._tick += ticks
                self._kinematic_step()
                return
            for _ in range(ticks):
                self._tick += 1
                self._station.simulator.AdvanceTo(self.time, interruptible=False)

    def step_motion(self, motion: Motion) -> None:
        """Advance `motion`: one tick, or, where no tick between now and its end can matter,
        straight to its end. That is a kinematic world with no view and no pacing whose held
        object (if any) follows the gripper: each tick's state is then a function of that
        tick's time alone (the commands in force, the grasp, the objects at rest), so the end
        state is the one tick-by-tick stepping reaches, bit for bit, for a fraction of the
        cost. A held object too heavy to carry stays behind tick by tick (ObjectDropped is
        raised at the tick it leaves the grasp), so then the world steps each tick."""
        grasp = self._grasp
        jump = (
            self.mode.kinematic
            and self._station.visualizer is None
            and self.realtime_rate <= 0
            and (grasp is None or self.can_hold(grasp.name))
        )
        self.step(max(motion.end_tick - self._tick, 1) if jump else 1)

    def reset(self) -> None:
        """Back to the scene's initial state, as if freshly built (a served cell reuses its
        world for the next run of the same scene rather than building the diagram again)."""
        self.set_state(self._initial)

    def _kinematic_step(self) -> None:
        st = self._station
        t = self.time
        st.context.SetTime(t)
        q = st.plant.GetPositions(st.plant_context)
        v = np.zeros(st.plant.num_velocities())
        q[self._arm_slice] = self._arm.position(t)
        v[self._arm_slice] = self._arm.velocity(t)
        q[self._finger_slice] = self._gripper.position(t)
        v[self._finger_slice] = self._gripper.velocity(t)
        st.plant.SetPositions(st.plant_context, q)
        # Fingers cannot pass through the cube between them.
        blocked = self._finger_stop()
        if blocked is not None and np.any(q[self._finger_slice] < blocked):
            q[self._finger_slice] = np.maximum(q[self._finger_slice], blocked)
            v[self._finger_slice] = 0.0
            st.plant.SetPositions(st.plant_context, q)
        st.plant.SetVelocities(st.plant_context, v)
        self._update_kinematic_objects()
        self._publish_view()

    def _update_kinematic_objects(self) -> None:
        """A held object follows the grasp frame, unless it is too heavy to carry."""
        grasp = self._grasp
        if not self.mode.kinematic or grasp is None or not self.can_hold(grasp.name):
            return
        st = self._station
        X_WG = self._grasp_frame.CalcPoseInWorld(st.plant_context)
        st.plant.SetFreeBodyPose(st.plant_context, self._body(grasp.name), X_WG @ grasp.X_GO)

    def _release(self) -> None:
        grasp, self._grasp = self._grasp, None
        if grasp is None or not self.mode.kinematic:
            return
        # Kinematically the released cube comes to rest upright on what is below it.
        st = self._station
        X = st.plant.EvalBodyPoseInWorld(st.plant_context, self._body(grasp.name))
        yaw = RollPitchYaw(X.rotation()).yaw_angle()
        p = X.translation()
        size = self._objects[grasp.name].size
        z = self._support_height(grasp.name, p) + size / 2
        resting = RigidTransform(RollPitchYaw(0.0, 0.0, yaw), [p[0], p[1], z])
        st.plant.SetFreeBodyPose(st.plant_context, self._body(grasp.name), resting)

    def _support_height(self, name: str, p: np.ndarray) -> float:
        size = self._objects[name].size
        bottom = p[2] - size / 2
        height = 0.0  # the table top
        for other, obj in self._objects.items():
            if other == name:
                continue
            q = self.object_pose(other).translation()
            reach = (size + obj.size) / 2
            top = q[2] + obj.size / 2
            if abs(q[0] - p[0]) < reach and abs(q[1] - p[1]) < reach and top <= bottom + 1e-3:
                height = max(height, top)
        return height

    # --- geometry of the fingers ------------------------------------------------------------

    def _X_GO(self, name: str) -> RigidTransform:
        st = self._station
        X_WG = self._grasp_frame.CalcPoseInWorld(st.plant_context)
        X_WO = st.plant.EvalBodyPoseInWorld(st.plant_context, self._body(name))
        return X_WG.inverse() @ X_WO

    def _between(self, name: str) -> tuple[float, float] | None:
        """(distance to the grasp frame, half extent along the finger axis) of a cube lying
        between the fingers, or None."""
        return cube_between_fingers(self._X_GO(name), self._objects[name].size)

    def _object_between_fingers(self) -> str | None:
        if self._grasp is not None:
            return self._grasp.name
        found = [(hit[0], name) for name in self._objects if (hit := self._between(name))]
        return min(found)[1] if found else None

    def _finger_stop(self) -> np.ndarray | None:
        """Kinematic modes: how far the fingers can close before they touch the cube."""
        name = self._object_between_fingers()
        if name is None:
            return None
        if self._grasp is not None:
            hit = (0.0, self._objects[name].size / 2)  # squared in the grasp
        else:
            hit = self._between(name)
        return None if hit is None else np.full(2, hit[1])

    # --- commands ---------------------------------------------------------------------------

    def _set_arm_command(self, path: JointPath) -> None:
        self._arm_command, self._arm = path, Sampler(path)
        self._push_command(self._station.arm_source, path)

    def _set_gripper_command(self, path: JointPath) -> None:
        self._gripper_command, self._gripper = path, Sampler(path)
        self._push_command(self._station.gripper_source, path)

    def _push_command(self, source, path: JointPath) -> None:
        if source is None:
            return
        source.UpdateTrajectory(path.polynomial())
        # The trajectory lives in the system, not the context: drop outputs cached at this time.
        ctx = self._station.context
        ctx.SetTime(ctx.get_time())

    # --- snapshots, recordings --------------------------------------------------------------

    def state(self) -> CellState:
        """The whole state as plain data (`set_state` puts it back, bit for bit)."""
        with self._lock:
            plant, ctx = self._station.plant, self._station.plant_context
            q, v = plant.GetPositions(ctx), plant.GetVelocities(ctx)
            objects = []
            for name, body in self._station.bodies.items():
                raw_q = plant.GetPositions(ctx, body.model_instance())  # qw qx qy qz x y z
                raw_v = plant.GetVelocities(ctx, body.model_instance())  # wx wy wz vx vy vz
                objects.append(ObjectState(name, raw_q[4:], raw_q[:4], raw_v[:3], raw_v[3:]))
            return CellState(
                scene=self.scene.name,
                mode=self.mode,
                tick=self._tick,
                tick_seconds=self.tick_seconds,
                arm_positions=q[self._arm_slice],
                arm_velocities=v[self._arm_slice],
                finger_positions=q[self._finger_slice],
                finger_velocities=v[self._finger_slice],
                objects=tuple(objects),
                arm_command=self._arm_command,
                gripper_command=self._gripper_command,
                grasp=self._grasp,
            )

    def set_state(self, state: CellState) -> None:
        """Put the world into `state` (taken from a world of the same scene, mode and tick
        size); stepping on then equals the run it was taken from, bit for bit."""
        if state.scene != self.scene.name or state.mode != self.mode:
            raise SnapshotMismatch(
                "snapshot does not fit this world",
                f"snapshot of {state.scene!r} in mode {int(state.mode)}, world "
                f"{self.scene.name!r} in mode {int(self.mode)}",
            )
        if state.tick_seconds != self.tick_seconds:
            raise SnapshotMismatch("snapshot has another tick size", f"{state.tick_seconds} s")
        names = sorted(obj.name for obj in state.objects)
        if names != sorted(self.object_names()):
            raise SnapshotMismatch("snapshot has other objects", ", ".join(names))
        with self._lock:
            st = self._station
            plant, ctx = st.plant, st.plant_context
            q, v = plant.GetPositions(ctx), plant.GetVelocities(ctx)
            q[self._arm_slice], v[self._arm_slice] = state.arm_positions, state.arm_velocities
            q[self._finger_slice] = state.finger_positions
            v[self._finger_slice] = state.finger_velocities
            plant.SetPositions(ctx, q)
            plant.SetVelocities(ctx, v)
            for obj in state.objects:
                instance = st.bodies[obj.name].model_instance()
                plant.SetPositions(ctx, instance, np.concatenate([obj.orientation, obj.position]))
                plant.SetVelocities(
                    ctx, instance, np.concatenate([obj.angular_velocity, obj.linear_velocity])
                )
            self._tick = state.tick
            st.context.SetTime(self.time)
            self._set_arm_command(state.arm_command)
            self._set_gripper_command(state.gripper_command)
            self._grasp = state.grasp
            if st.simulator is not None:
                # A restore continues a run; it does not start one. Initialization events would
                # also make the Meshcat visualizer delete the cell from its view.
                st.simulator.Initialize(InitializeParams(suppress_initialization_events=True))
            self._publish_view()

    def snapshot(self) -> sim_pb2.WorldSnapshot:
        """The whole state as an `executive.v1.WorldSnapshot`."""
        return state_to_proto(self.state())

    def restore(self, snapshot: sim_pb2.WorldSnapshot) -> None:
        """`set_state` from an `executive.v1.WorldSnapshot`."""
        self.set_state(state_from_proto(snapshot))

    def start_recording(self) -> None:
        visualizer = self._require_view()
        visualizer.StartRecording()

    def recording_html(self) -> str:
        """Stop recording and return a self-contained HTML page that plays it offline."""
        visualizer = self._require_view()
        self._publish_view()  # the last frame, and the geometry if a restore replaced it
        visualizer.StopRecording()
        visualizer.PublishRecording()
        assert self._meshcat is not None
        return self._meshcat.StaticHtml()

    def _publish_view(self) -> None:
        """Draw the world as it is now in its Meshcat (the geometry too, when it is missing)."""
        if self._station.visualizer is not None:
            self._station.diagram.ForcedPublish(self._station.context)

    def _require_view(self):
        if self._station.visualizer is None:
            raise SimError("this world has no Meshcat view (build it with meshcat=...)")
        return self._station.visualizer

    @property
    def commands(self) -> tuple[JointPath, JointPath]:
        """The arm and gripper commands in force."""
        return self._arm_command, self._gripper_command

    # --- internals ----------------------------------------------------------------------------

    def _body(self, name: str) -> Body:
        self.object(name)
        return self._station.bodies[name]

    def _positions(self) -> np.ndarray:
        return self._station.plant.GetPositions(self._station.plant_context)

    def _velocities(self) -> np.ndarray:
        return self._station.plant.GetVelocities(self._station.plant_context)


def _ticks(seconds: float, tick: float) -> int:
    return math.ceil(seconds / tick - 1e-9)


def _fmt(X: RigidTransform) -> str:
    p = X.translation()
    return f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})"
