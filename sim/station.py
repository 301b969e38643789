"""The one factory that builds a cell's Drake diagram from a `Scene`.

REALITY gets a discrete MultibodyPlant (lagged SAP, hydroelastic with fallback) driven by the
plant's implicit joint PD controllers, whose desired states come from two `TrajectorySource`s
(arm, gripper). No Python system runs inside the simulation loop, so `AdvanceTo(...,
interruptible=False)` never takes the GIL. The kinematic modes build the same plant and scene
graph but never step it: the world writes positions into the context tick by tick.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    Body,
    JointActuator,
    ModelInstanceIndex,
    PdControllerGains,
    SpatialInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sim.models import MODELS_DIR
from sim.models.generate import FINGER_TRAVEL
from sim.scene import Scene

PACKAGE = "executive_sim"  # package://executive_sim/... resolves to sim/models/
ARM_GAINS = PdControllerGains(p=4000.0, d=300.0)
FINGER_GAINS = PdControllerGains(p=2000.0, d=50.0)
N_ARM = 7


class Mode(enum.IntEnum):
    """How the world moves; values match intrinsic_proto.executive.SimulationMode."""

    REALITY = 1  # full contact physics
    PREVIEW = 2  # kinematic, optionally shown live in Meshcat
    FAST_PREVIEW = 3  # kinematic, no view, as fast as possible

    @property
    def kinematic(self) -> bool:
        return self is not Mode.REALITY


def make_parser(plant: MultibodyPlant) -> Parser:
    """A parser that can never download: the remote `drake_models` package is removed, so a
    stray `package://drake_models/...` fails at once with "unknown package"."""
    parser = Parser(plant)
    parser.package_map().Remove("drake_models")
    parser.package_map().Add(PACKAGE, str(MODELS_DIR))
    parser.SetStrictParsing()
    return parser


def add_robot(plant: MultibodyPlant, parser: Parser) -> tuple[ModelInstanceIndex, ...]:
    """Load the arm and weld it to the world, and the gripper to its tool flange."""
    (arm,) = parser.AddModels(url=f"package://{PACKAGE}/arm.sdf")
    (gripper,) = parser.AddModels(url=f"package://{PACKAGE}/gripper.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("link0", arm))
    plant.WeldFrames(
        plant.GetFrameByName("tool_flange", arm), plant.GetFrameByName("body", gripper)
    )
    return arm, gripper


@dataclasses.dataclass
class Station:
    """A built cell: the diagram, its plant, and the handles the world needs."""

    scene: Scene
    mode: Mode
    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: ModelInstanceIndex
    gripper: ModelInstanceIndex
    bodies: dict[str, Body]  # object name -> its free body
    context: Context
    plant_context: Context
    arm_source: TrajectorySource | None  # REALITY only
    gripper_source: TrajectorySource | None
    simulator: Simulator | None
    visualizer: MeshcatVisualizer | None

    def arm_q_slice(self) -> slice:
        return _slice(self.plant, self.arm)

    def gripper_q_slice(self) -> slice:
        return _slice(self.plant, self.gripper)


def _slice(plant: MultibodyPlant, instance: ModelInstanceIndex) -> slice:
    """Where an instance's joints sit in q (its joints are contiguous in the tree)."""
    starts = [plant.get_joint(j).position_start() for j in plant.GetJointIndices(instance)]
    starts = [
        s
        for s, j in zip(starts, plant.GetJointIndices(instance), strict=True)
        if plant.get_joint(j).num_positions() == 1
    ]
    lo = min(starts)
    assert sorted(starts) == list(range(lo, lo + len(starts))), "joints not contiguous in q"
    return slice(lo, lo + len(starts))


def hold(q: np.ndarray, t: float) -> PiecewisePolynomial:
    """A command that holds `q` from time `t` on."""
    column = np.asarray(q, dtype=float).reshape(-1, 1)
    return PiecewisePolynomial.ZeroOrderHold([t, t + 1.0], np.hstack([column, column]))


def build_station(scene: Scene, mode: Mode, meshcat: Meshcat | None = None) -> Station:
    """Build the diagram for `scene` in `mode`, in its initial state (arm at home, gripper
    open, objects at their scene poses); with `meshcat`, add a visualizer publishing to it."""
    s = scene.settings
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=s.time_step,
        discrete_contact_approximation=s.discrete_contact_approximation,
        contact_model=s.contact_model,
        # Sampled output ports keep an abstract copy of the last step's results in the state;
        # without them the plant's whole state is q and v, which is what a snapshot holds.
        use_sampled_output_ports=False,
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = make_parser(plant)
    arm, gripper = add_robot(plant, parser)
    parser.AddModels(url=f"package://{PACKAGE}/table.sdf")
    parser.SetAutoRenaming(True)  # the same cube file may be loaded for several objects
    bodies: dict[str, Body] = {}
    for obj in scene.objects:
        (instance,) = parser.AddModels(str(obj.model_file))
        plant.RenameModelInstance(instance, obj.name)
        bodies[obj.name] = plant.GetBodyByName("body", instance)
    # The robot's own controller compensates gravity.
    plant.set_gravity_enabled(arm, False)
    plant.set_gravity_enabled(gripper, False)
    plant.Finalize()
    for instance, gains in ((arm, ARM_GAINS), (gripper, FINGER_GAINS)):
        for index in plant.GetJointActuatorIndices(instance):
            actuator: JointActuator = plant.get_mutable_joint_actuator(index)
            actuator.set_controller_gains(gains)

    q_arm0 = np.array(scene.arm_home, dtype=float)
    q_grip0 = np.full(2, FINGER_TRAVEL)
    arm_source = gripper_source = None
    if mode is Mode.REALITY:
        arm_source = builder.AddSystem(TrajectorySource(hold(q_arm0, 0.0), 1))
        gripper_source = builder.AddSystem(TrajectorySource(hold(q_grip0, 0.0), 1))
        builder.Connect(arm_source.get_output_port(), plant.get_desired_state_input_port(arm))
        builder.Connect(
            gripper_source.get_output_port(), plant.get_desired_state_input_port(gripper)
        )
    visualizer = None
    if meshcat is not None:
        params = MeshcatVisualizerParams(role=Role.kIllustration)
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    diagram = builder.Build()

    simulator = Simulator(diagram) if mode is Mode.REALITY else None
    context = simulator.get_mutable_context() if simulator else diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    station = Station(
        scene,
        mode,
        diagram,
        plant,
        scene_graph,
        arm,
        gripper,
        bodies,
        context,
        plant_context,
        arm_source,
        gripper_source,
        simulator,
        visualizer,
    )
    q = plant.GetPositions(plant_context)
    q[station.arm_q_slice()] = q_arm0
    q[station.gripper_q_slice()] = q_grip0
    plant.SetPositions(plant_context, q)
    for obj in scene.objects:
        body = bodies[obj.name]
        s_ = obj.size
        body.SetSpatialInertiaInBodyFrame(
            plant_context, SpatialInertia.SolidBoxWithMass(obj.mass, s_, s_, s_)
        )
        X_WO = RigidTransform(RollPitchYaw(0.0, 0.0, obj.yaw), obj.position)
        plant.SetFreeBodyPose(plant_context, body, X_WO)
    if simulator is not None:
        simulator.Initialize()
    return station
