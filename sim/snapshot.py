"""World state to and from `executive.v1.WorldSnapshot`. Doubles travel as doubles and free-body
quaternions raw (not renormalised), so a restore reproduces the state bit for bit."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from sim.errors import SnapshotMismatch
from sim.grasping import Grasp
from sim.trajectory import JointPath

if TYPE_CHECKING:
    from sim.world import World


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


def take_snapshot(world: World) -> sim_pb2.WorldSnapshot:
    st = world.station
    plant, ctx = st.plant, st.plant_context
    q, v = plant.GetPositions(ctx), plant.GetVelocities(ctx)
    arm, fingers = st.arm_q_slice(), st.gripper_q_slice()
    snap = sim_pb2.WorldSnapshot(
        scene=world.scene.name,
        mode=int(world.mode),
        tick=world.tick,
        tick_seconds=world.tick_seconds,
        arm_positions=q[arm].tolist(),
        arm_velocities=v[arm].tolist(),
        finger_positions=q[fingers].tolist(),
        finger_velocities=v[fingers].tolist(),
        arm_command=world.commands[0].to_proto(),
        gripper_command=world.commands[1].to_proto(),
    )
    for name, body in st.bodies.items():
        raw = plant.GetPositions(ctx, body.model_instance())  # qw qx qy qz x y z
        vel = plant.GetVelocities(ctx, body.model_instance())  # wx wy wz vx vy vz
        snap.objects.add(
            name=name,
            pose=sim_pb2.Pose(
                position=_vector(raw[4:]),
                orientation=sim_pb2.Quaternion(w=raw[0], x=raw[1], y=raw[2], z=raw[3]),
            ),
            angular_velocity=_vector(vel[:3]),
            linear_velocity=_vector(vel[3:]),
        )
    if world.grasp is not None:
        snap.grasp.object = world.grasp.name
        snap.grasp.object_in_gripper.CopyFrom(pose_to_proto(world.grasp.X_GO))
        snap.grasp.exact_object_in_gripper.extend(world.grasp.X_GO.GetAsMatrix34().ravel())
    return snap


def restore_snapshot(world: World, snap: sim_pb2.WorldSnapshot) -> None:
    if snap.scene != world.scene.name or snap.mode != int(world.mode):
        raise SnapshotMismatch(
            "snapshot does not fit this world",
            f"snapshot of {snap.scene!r} in mode {snap.mode}, world {world.scene.name!r} "
            f"in mode {int(world.mode)}",
        )
    if snap.tick_seconds != world.tick_seconds:
        raise SnapshotMismatch("snapshot has another tick size", f"{snap.tick_seconds} s")
    names = sorted(o.name for o in snap.objects)
    if names != sorted(world.object_names()):
        raise SnapshotMismatch("snapshot has other objects", ", ".join(names))
    st = world.station
    plant, ctx = st.plant, st.plant_context
    q, v = plant.GetPositions(ctx), plant.GetVelocities(ctx)
    arm, fingers = st.arm_q_slice(), st.gripper_q_slice()
    q[arm], v[arm] = snap.arm_positions, snap.arm_velocities
    q[fingers], v[fingers] = snap.finger_positions, snap.finger_velocities
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, v)
    for obj in snap.objects:
        instance = st.bodies[obj.name].model_instance()
        o, p = obj.pose.orientation, obj.pose.position
        plant.SetPositions(ctx, instance, [o.w, o.x, o.y, o.z, p.x, p.y, p.z])
        w, lin = obj.angular_velocity, obj.linear_velocity
        plant.SetVelocities(ctx, instance, [w.x, w.y, w.z, lin.x, lin.y, lin.z])
    grasp = None
    if snap.grasp.object:
        matrix = np.array(snap.grasp.exact_object_in_gripper).reshape(3, 4)
        X_GO = RigidTransform(RotationMatrix(matrix[:, :3]), matrix[:, 3])
        grasp = Grasp(snap.grasp.object, X_GO)
    world._resume_at(
        snap.tick,
        JointPath.from_proto(snap.arm_command),
        JointPath.from_proto(snap.gripper_command),
        grasp,
    )
