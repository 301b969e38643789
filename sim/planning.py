"""Arm motion planning: inverse kinematics on an arm-only plant and Cartesian straight lines.

The IK plant holds the arm and gripper (no table, no objects), solved with SNOPT: the grasp
frame within 1 mm and 0.01 rad of the goal, finger joints locked, a quadratic cost toward the
seed. Two retries keep plans both feasible and deterministic:

* yaw symmetry: the parallel gripper looks the same turned by pi about its approach axis, so a
  goal is also solved in that variant, and the plan with less joint motion wins (otherwise
  joint 7 runs into its limit on some placements);
* seeded perturbation: a failed solve is retried from seeds perturbed by a fixed-seed RNG.

A solve is a pure function of its inputs (the goal, the seed, the initial guess; the robot
model is the same for every planner), so its answers are remembered process-wide: a preview run
again from the same scene plans in microseconds, with bit-identical knots.
"""

from __future__ import annotations

import dataclasses
import threading
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import SnoptSolver
from pydrake.trajectories import PiecewiseQuaternionSlerp

from sim.errors import UnreachablePose
from sim.station import N_ARM, add_robot, make_parser

POSITION_TOLERANCE = 1e-3
ORIENTATION_TOLERANCE = 1e-2
PERTURBED_RETRIES = 4
FLIP = RotationMatrix.MakeZRotation(np.pi)
SOLVED_KEPT = 4096  # IK answers remembered (about 200 bytes each)
_SOLVED: OrderedDict[tuple[bytes, bytes, bytes], np.ndarray | None] = OrderedDict()
_SOLVED_LOCK = threading.Lock()


def forget_solutions() -> None:
    """Drop the remembered IK answers (for measuring planning from scratch)."""
    with _SOLVED_LOCK:
        _SOLVED.clear()


def top_down(yaw: float) -> RotationMatrix:
    """The gripper pointing straight down, its fingers along world y turned by `yaw`."""
    return RotationMatrix(RollPitchYaw(0.0, 0.0, yaw)) @ RotationMatrix(RollPitchYaw(np.pi, 0, 0))


@dataclasses.dataclass(frozen=True)
class ArmPlan:
    """Joint knots from the current arm position (first row) to the goal (last row), and the
    Cartesian length of the path the grasp frame follows."""

    knots: np.ndarray
    distance: float


class ArmPlanner:
    """IK for the grasp frame on an arm-only plant; stateless apart from a reused context."""

    def __init__(self) -> None:
        plant = MultibodyPlant(0.0)
        add_robot(plant, make_parser(plant))
        plant.Finalize()
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._grasp = plant.GetFrameByName("grasp_frame")
        self._lower = plant.GetPositionLowerLimits()
        self._upper = plant.GetPositionUpperLimits()
        self._solver = SnoptSolver()
        assert plant.num_positions() == N_ARM + 2, "arm joints first, then the two fingers"

    def gripper_pose(self, q_arm: np.ndarray) -> RigidTransform:
        """Forward kinematics: the grasp frame in the world for arm joints `q_arm`."""
        self._plant.SetPositions(self._context, self._full(q_arm))
        return self._grasp.CalcPoseInWorld(self._context)

    def solve(self, X_WG: RigidTransform, q_seed: np.ndarray) -> np.ndarray | None:
        """Arm joints putting the grasp frame at `X_WG`, near `q_seed`; None if none found."""
        rng = None
        for attempt in range(PERTURBED_RETRIES + 1):
            guess = q_seed.copy()
            if attempt:
                rng = rng or np.random.default_rng(0)  # fixed seed: retries stay deterministic
                guess += rng.normal(scale=0.2 * attempt, size=N_ARM)
            q = self._remembered_solve(X_WG, q_seed, guess)
            if q is not None:
                return q
        return None

    def plan_line(
        self,
        q_now: np.ndarray,
        X_goal: RigidTransform,
        alternatives: Sequence[RigidTransform] = (),
        waypoints: int = 5,
    ) -> ArmPlan:
        """Knots moving the grasp frame on a straight line (position lerp, orientation slerp)
        from where `q_now` puts it to `X_goal` or one of the equally good `alternatives`
        (default: `X_goal` turned by pi about its approach axis), whichever moves less."""
        q_now = self._clip(q_now)
        X_start = self.gripper_pose(q_now)
        # Solve both goal variants first (an unreachable goal fails fast), then the line only
        # for the one that moves less, falling back to the other if its line has no solution.
        goals = []
        if not alternatives:
            alternatives = [RigidTransform(X_goal.rotation() @ FLIP, X_goal.translation())]
        for X in (X_goal, *alternatives):
            q_goal = self.solve(X, q_now)
            if q_goal is not None:
                goals.append((float(np.abs(q_goal - q_now).sum()), X, q_goal))
        for _, X, q_goal in sorted(goals, key=lambda g: g[0]):
            knots = self._line(q_now, q_goal, X_start, X, waypoints)
            if knots is not None:
                distance = float(np.linalg.norm(X.translation() - X_start.translation()))
                return ArmPlan(knots, distance)
        raise _unreachable(X_goal)

    def check_reachable(
        self, q_now: np.ndarray, X_goal: RigidTransform, alternatives: Sequence[RigidTransform]
    ) -> None:
        if not alternatives:
            alternatives = [RigidTransform(X_goal.rotation() @ FLIP, X_goal.translation())]
        q_now = self._clip(q_now)
        if any(self.solve(X, q_now) is not None for X in (X_goal, *alternatives)):
            return
        raise _unreachable(X_goal)

    def _line(
        self,
        q_now: np.ndarray,
        q_goal: np.ndarray,
        X0: RigidTransform,
        X1: RigidTransform,
        waypoints: int,
    ) -> np.ndarray | None:
        slerp = PiecewiseQuaternionSlerp(
            [0.0, 1.0], [X0.rotation().ToQuaternion(), X1.rotation().ToQuaternion()]
        )
        knots, seed = [q_now], q_now
        for s in np.linspace(0.0, 1.0, waypoints + 1)[1:-1]:
            p = (1 - s) * X0.translation() + s * X1.translation()
            q = self.solve(RigidTransform(RotationMatrix(slerp.orientation(s)), p), seed)
            if q is None:
                return None
            knots.append(q)
            seed = q
        knots.append(q_goal)
        return np.array(knots)

    def _remembered_solve(
        self, X_WG: RigidTransform, q_seed: np.ndarray, guess: np.ndarray
    ) -> np.ndarray | None:
        key = (X_WG.GetAsMatrix34().tobytes(), q_seed.tobytes(), guess.tobytes())
        with _SOLVED_LOCK:
            if key in _SOLVED:
                _SOLVED.move_to_end(key)
                q = _SOLVED[key]
                return None if q is None else q.copy()
        q = self._solve_once(X_WG, q_seed, guess)
        with _SOLVED_LOCK:
            _SOLVED[key] = None if q is None else q.copy()
            while len(_SOLVED) > SOLVED_KEPT:
                _SOLVED.popitem(last=False)
        return q

    def _solve_once(
        self, X_WG: RigidTransform, q_seed: np.ndarray, guess: np.ndarray
    ) -> np.ndarray | None:
        plant = self._plant
        ik = InverseKinematics(plant, self._context, with_joint_limits=True)
        q = ik.q()
        p = X_WG.translation()
        ik.AddPositionConstraint(
            self._grasp,
            np.zeros(3),
            plant.world_frame(),
            p - POSITION_TOLERANCE,
            p + POSITION_TOLERANCE,
        )
        ik.AddOrientationConstraint(
            plant.world_frame(),
            X_WG.rotation(),
            self._grasp,
            RotationMatrix(),
            ORIENTATION_TOLERANCE,
        )
        prog = ik.get_mutable_prog()
        prog.AddQuadraticErrorCost(np.eye(N_ARM), q_seed, q[:N_ARM])
        fingers = np.zeros(2)
        prog.AddBoundingBoxConstraint(fingers, fingers, q[N_ARM:])
        prog.SetInitialGuess(q, self._full(self._clip(guess)))
        result = self._solver.Solve(prog)
        if not result.is_success():
            return None
        return np.asarray(result.GetSolution(q)[:N_ARM])

    def _clip(self, q_arm: np.ndarray) -> np.ndarray:
        # PD overshoot can leave measured joints a hair outside their limits; IK then fails.
        return np.clip(q_arm, self._lower[:N_ARM], self._upper[:N_ARM])

    @staticmethod
    def _full(q_arm: np.ndarray) -> np.ndarray:
        return np.concatenate([q_arm, np.zeros(2)])


def _unreachable(X_goal: RigidTransform) -> UnreachablePose:
    p = X_goal.translation()
    return UnreachablePose(
        f"unreachable pose: no arm configuration puts the gripper at "
        f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})",
        "inverse kinematics found no solution (also with the gripper turned by pi)",
    )
