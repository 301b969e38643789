"""Joint commands as plain data (breaks and knots), so a snapshot can carry the command in
flight and rebuild the identical spline on restore."""

from __future__ import annotations

import dataclasses

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from pydrake.trajectories import PiecewisePolynomial


@dataclasses.dataclass(frozen=True)
class JointPath:
    """A spline through `knots` (one row per break) at absolute times `breaks`, holding its last
    value afterwards; or, with `hold`, the constant first knot."""

    breaks: tuple[float, ...]
    knots: np.ndarray  # shape (len(breaks), dimension)
    hold: bool = False

    @staticmethod
    def constant(q: np.ndarray, t: float) -> JointPath:
        row = np.asarray(q, dtype=float).reshape(1, -1)
        return JointPath((t, t + 1.0), np.vstack([row, row]), hold=True)

    @staticmethod
    def through(times: np.ndarray, knots: np.ndarray) -> JointPath:
        return JointPath(tuple(float(t) for t in times), np.asarray(knots, dtype=float))

    @property
    def dimension(self) -> int:
        return int(self.knots.shape[1])

    @property
    def end_time(self) -> float:
        return self.breaks[0] if self.hold else self.breaks[-1]

    @property
    def final(self) -> np.ndarray:
        return self.knots[0] if self.hold else self.knots[-1]

    def polynomial(self) -> PiecewisePolynomial:
        if self.hold:
            return PiecewisePolynomial.ZeroOrderHold(list(self.breaks), self.knots.T)
        zero = np.zeros((self.dimension, 1))
        return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
            list(self.breaks), self.knots.T, zero, zero
        )

    def to_proto(self) -> sim_pb2.JointTrajectory:
        return sim_pb2.JointTrajectory(
            breaks=self.breaks,
            dimension=self.dimension,
            knots=self.knots.ravel().tolist(),
            zero_order_hold=self.hold,
        )

    @staticmethod
    def from_proto(msg: sim_pb2.JointTrajectory) -> JointPath:
        knots = np.array(msg.knots, dtype=float).reshape(len(msg.breaks), msg.dimension)
        return JointPath(tuple(msg.breaks), knots, hold=msg.zero_order_hold)


class Sampler:
    """Evaluates a JointPath (position and velocity) at given times; built once per command."""

    def __init__(self, path: JointPath) -> None:
        self.path = path
        self._q = path.polynomial()
        self._v = self._q.derivative(1)

    def position(self, t: float) -> np.ndarray:
        return self._q.value(t).ravel()

    def velocity(self, t: float) -> np.ndarray:
        if self.path.hold or t >= self.path.end_time:
            return np.zeros(self.path.dimension)
        return self._v.value(t).ravel()
