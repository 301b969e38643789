"""A world's state (`sim.state.CellState`) to and from `executive.v1.WorldSnapshot`, and poses to
and from their messages. Doubles travel as doubles and free-body quaternions raw (not
renormalised), so a restore reproduces the state bit for bit."""

from __future__ import annotations

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from sim.errors import SnapshotMismatch
from sim.grasping import Grasp
from sim.state import CellState, ObjectState
from sim.station import Mode
from sim.trajectory import JointPath


def pose_to_proto(X: RigidTransform) -> sim_pb2.Pose:
    p, q = X.translation(), X.rotation().ToQuaternion()
    return sim_pb2.Pose(
        position=sim_pb2.Vector3(x=p[0], y=p[1], z=p[2]),
        orientation=sim_pb2.Quaternion(w=q.w(), x=q.x(), y=q.y(), z=q.z()),
    )


def pose_from_proto(msg: sim_pb2.Pose) -> RigidTransform:
    o, p = msg.orientation, msg.position
    q = Quaternion(w=o.w, x=o.x, y=o.y, z=o.z)
    return RigidTransform(q, [p.x, p.y, p.z])


def _vector(values: np.ndarray) -> sim_pb2.Vector3:
    return sim_pb2.Vector3(x=values[0], y=values[1], z=values[2])


def _array(v: sim_pb2.Vector3) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


def _quaternion(q: sim_pb2.Quaternion) -> np.ndarray:
    return np.array([q.w, q.x, q.y, q.z])


def state_to_proto(state: CellState) -> sim_pb2.WorldSnapshot:
    snap = sim_pb2.WorldSnapshot(
        scene=state.scene,
        mode=int(state.mode),
        tick=state.tick,
        tick_seconds=state.tick_seconds,
        arm_positions=state.arm_positions.tolist(),
        arm_velocities=state.arm_velocities.tolist(),
        finger_positions=state.finger_positions.tolist(),
        finger_velocities=state.finger_velocities.tolist(),
        arm_command=state.arm_command.to_proto(),
        gripper_command=state.gripper_command.to_proto(),
    )
    for obj in state.objects:
        w, x, y, z = obj.orientation
        snap.objects.add(
            name=obj.name,
            pose=sim_pb2.Pose(
                position=_vector(obj.position),
                orientation=sim_pb2.Quaternion(w=w, x=x, y=y, z=z),
            ),
            angular_velocity=_vector(obj.angular_velocity),
            linear_velocity=_vector(obj.linear_velocity),
        )
    if state.grasp is not None:
        snap.grasp.object = state.grasp.name
        snap.grasp.object_in_gripper.CopyFrom(pose_to_proto(state.grasp.X_GO))
        snap.grasp.exact_object_in_gripper.extend(state.grasp.X_GO.GetAsMatrix34().ravel())
    return snap


def state_from_proto(snap: sim_pb2.WorldSnapshot) -> CellState:
    """The state a snapshot holds; SnapshotMismatch if it names no simulation mode."""
    try:
        mode = Mode(snap.mode)
    except ValueError:
        raise SnapshotMismatch("snapshot has no simulation mode", f"mode {snap.mode}") from None
    grasp = None
    if snap.grasp.object:
        matrix = np.array(snap.grasp.exact_object_in_gripper).reshape(3, 4)
        X_GO = RigidTransform(RotationMatrix(matrix[:, :3]), matrix[:, 3])
        grasp = Grasp(snap.grasp.object, X_GO)
    objects = tuple(
        ObjectState(
            name=obj.name,
            position=_array(obj.pose.position),
            orientation=_quaternion(obj.pose.orientation),
            angular_velocity=_array(obj.angular_velocity),
            linear_velocity=_array(obj.linear_velocity),
        )
        for obj in snap.objects
    )
    return CellState(
        scene=snap.scene,
        mode=mode,
        tick=snap.tick,
        tick_seconds=snap.tick_seconds,
        arm_positions=np.array(snap.arm_positions),
        arm_velocities=np.array(snap.arm_velocities),
        finger_positions=np.array(snap.finger_positions),
        finger_velocities=np.array(snap.finger_velocities),
        objects=objects,
        arm_command=JointPath.from_proto(snap.arm_command),
        gripper_command=JointPath.from_proto(snap.gripper_command),
        grasp=grasp,
    )
