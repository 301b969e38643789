from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class WorldMode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    WORLD_MODE_UNSPECIFIED: _ClassVar[WorldMode]
    WORLD_MODE_REALITY: _ClassVar[WorldMode]
    WORLD_MODE_PREVIEW: _ClassVar[WorldMode]
    WORLD_MODE_FAST_PREVIEW: _ClassVar[WorldMode]
WORLD_MODE_UNSPECIFIED: WorldMode
WORLD_MODE_REALITY: WorldMode
WORLD_MODE_PREVIEW: WorldMode
WORLD_MODE_FAST_PREVIEW: WorldMode

class Vector3(_message.Message):
    __slots__ = ("x", "y", "z")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    z: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class Quaternion(_message.Message):
    __slots__ = ("w", "x", "y", "z")
    W_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    w: float
    x: float
    y: float
    z: float
    def __init__(self, w: _Optional[float] = ..., x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class Pose(_message.Message):
    __slots__ = ("position", "orientation")
    POSITION_FIELD_NUMBER: _ClassVar[int]
    ORIENTATION_FIELD_NUMBER: _ClassVar[int]
    position: Vector3
    orientation: Quaternion
    def __init__(self, position: _Optional[_Union[Vector3, _Mapping]] = ..., orientation: _Optional[_Union[Quaternion, _Mapping]] = ...) -> None: ...

class JointTrajectory(_message.Message):
    __slots__ = ("breaks", "dimension", "knots", "zero_order_hold")
    BREAKS_FIELD_NUMBER: _ClassVar[int]
    DIMENSION_FIELD_NUMBER: _ClassVar[int]
    KNOTS_FIELD_NUMBER: _ClassVar[int]
    ZERO_ORDER_HOLD_FIELD_NUMBER: _ClassVar[int]
    breaks: _containers.RepeatedScalarFieldContainer[float]
    dimension: int
    knots: _containers.RepeatedScalarFieldContainer[float]
    zero_order_hold: bool
    def __init__(self, breaks: _Optional[_Iterable[float]] = ..., dimension: _Optional[int] = ..., knots: _Optional[_Iterable[float]] = ..., zero_order_hold: _Optional[bool] = ...) -> None: ...

class ObjectState(_message.Message):
    __slots__ = ("name", "pose", "linear_velocity", "angular_velocity")
    NAME_FIELD_NUMBER: _ClassVar[int]
    POSE_FIELD_NUMBER: _ClassVar[int]
    LINEAR_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    ANGULAR_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    name: str
    pose: Pose
    linear_velocity: Vector3
    angular_velocity: Vector3
    def __init__(self, name: _Optional[str] = ..., pose: _Optional[_Union[Pose, _Mapping]] = ..., linear_velocity: _Optional[_Union[Vector3, _Mapping]] = ..., angular_velocity: _Optional[_Union[Vector3, _Mapping]] = ...) -> None: ...

class GraspState(_message.Message):
    __slots__ = ("object", "object_in_gripper", "exact_object_in_gripper")
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    OBJECT_IN_GRIPPER_FIELD_NUMBER: _ClassVar[int]
    EXACT_OBJECT_IN_GRIPPER_FIELD_NUMBER: _ClassVar[int]
    object: str
    object_in_gripper: Pose
    exact_object_in_gripper: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, object: _Optional[str] = ..., object_in_gripper: _Optional[_Union[Pose, _Mapping]] = ..., exact_object_in_gripper: _Optional[_Iterable[float]] = ...) -> None: ...

class WorldSnapshot(_message.Message):
    __slots__ = ("scene", "mode", "tick", "tick_seconds", "arm_positions", "arm_velocities", "finger_positions", "finger_velocities", "objects", "grasp", "arm_command", "gripper_command")
    SCENE_FIELD_NUMBER: _ClassVar[int]
    MODE_FIELD_NUMBER: _ClassVar[int]
    TICK_FIELD_NUMBER: _ClassVar[int]
    TICK_SECONDS_FIELD_NUMBER: _ClassVar[int]
    ARM_POSITIONS_FIELD_NUMBER: _ClassVar[int]
    ARM_VELOCITIES_FIELD_NUMBER: _ClassVar[int]
    FINGER_POSITIONS_FIELD_NUMBER: _ClassVar[int]
    FINGER_VELOCITIES_FIELD_NUMBER: _ClassVar[int]
    OBJECTS_FIELD_NUMBER: _ClassVar[int]
    GRASP_FIELD_NUMBER: _ClassVar[int]
    ARM_COMMAND_FIELD_NUMBER: _ClassVar[int]
    GRIPPER_COMMAND_FIELD_NUMBER: _ClassVar[int]
    scene: str
    mode: WorldMode
    tick: int
    tick_seconds: float
    arm_positions: _containers.RepeatedScalarFieldContainer[float]
    arm_velocities: _containers.RepeatedScalarFieldContainer[float]
    finger_positions: _containers.RepeatedScalarFieldContainer[float]
    finger_velocities: _containers.RepeatedScalarFieldContainer[float]
    objects: _containers.RepeatedCompositeFieldContainer[ObjectState]
    grasp: GraspState
    arm_command: JointTrajectory
    gripper_command: JointTrajectory
    def __init__(self, scene: _Optional[str] = ..., mode: _Optional[_Union[WorldMode, str]] = ..., tick: _Optional[int] = ..., tick_seconds: _Optional[float] = ..., arm_positions: _Optional[_Iterable[float]] = ..., arm_velocities: _Optional[_Iterable[float]] = ..., finger_positions: _Optional[_Iterable[float]] = ..., finger_velocities: _Optional[_Iterable[float]] = ..., objects: _Optional[_Iterable[_Union[ObjectState, _Mapping]]] = ..., grasp: _Optional[_Union[GraspState, _Mapping]] = ..., arm_command: _Optional[_Union[JointTrajectory, _Mapping]] = ..., gripper_command: _Optional[_Union[JointTrajectory, _Mapping]] = ...) -> None: ...

class MoveToPoseParams(_message.Message):
    __slots__ = ("target", "approach_offset", "speed")
    TARGET_FIELD_NUMBER: _ClassVar[int]
    APPROACH_OFFSET_FIELD_NUMBER: _ClassVar[int]
    SPEED_FIELD_NUMBER: _ClassVar[int]
    target: Pose
    approach_offset: float
    speed: float
    def __init__(self, target: _Optional[_Union[Pose, _Mapping]] = ..., approach_offset: _Optional[float] = ..., speed: _Optional[float] = ...) -> None: ...

class MoveJointsParams(_message.Message):
    __slots__ = ("positions", "speed")
    POSITIONS_FIELD_NUMBER: _ClassVar[int]
    SPEED_FIELD_NUMBER: _ClassVar[int]
    positions: _containers.RepeatedScalarFieldContainer[float]
    speed: float
    def __init__(self, positions: _Optional[_Iterable[float]] = ..., speed: _Optional[float] = ...) -> None: ...

class MoveResult(_message.Message):
    __slots__ = ("joint_positions", "gripper_pose", "duration")
    JOINT_POSITIONS_FIELD_NUMBER: _ClassVar[int]
    GRIPPER_POSE_FIELD_NUMBER: _ClassVar[int]
    DURATION_FIELD_NUMBER: _ClassVar[int]
    joint_positions: _containers.RepeatedScalarFieldContainer[float]
    gripper_pose: Pose
    duration: float
    def __init__(self, joint_positions: _Optional[_Iterable[float]] = ..., gripper_pose: _Optional[_Union[Pose, _Mapping]] = ..., duration: _Optional[float] = ...) -> None: ...

class OpenGripperParams(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class CloseGripperParams(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class GripperResult(_message.Message):
    __slots__ = ("opening", "holding")
    OPENING_FIELD_NUMBER: _ClassVar[int]
    HOLDING_FIELD_NUMBER: _ClassVar[int]
    opening: float
    holding: str
    def __init__(self, opening: _Optional[float] = ..., holding: _Optional[str] = ...) -> None: ...

class LocateParams(_message.Message):
    __slots__ = ("object",)
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    object: str
    def __init__(self, object: _Optional[str] = ...) -> None: ...

class LocateResult(_message.Message):
    __slots__ = ("object", "pose", "yaw", "size", "held")
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    POSE_FIELD_NUMBER: _ClassVar[int]
    YAW_FIELD_NUMBER: _ClassVar[int]
    SIZE_FIELD_NUMBER: _ClassVar[int]
    HELD_FIELD_NUMBER: _ClassVar[int]
    object: str
    pose: Pose
    yaw: float
    size: float
    held: bool
    def __init__(self, object: _Optional[str] = ..., pose: _Optional[_Union[Pose, _Mapping]] = ..., yaw: _Optional[float] = ..., size: _Optional[float] = ..., held: _Optional[bool] = ...) -> None: ...

class PickParams(_message.Message):
    __slots__ = ("object", "approach_height", "lift_height")
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    APPROACH_HEIGHT_FIELD_NUMBER: _ClassVar[int]
    LIFT_HEIGHT_FIELD_NUMBER: _ClassVar[int]
    object: str
    approach_height: float
    lift_height: float
    def __init__(self, object: _Optional[str] = ..., approach_height: _Optional[float] = ..., lift_height: _Optional[float] = ...) -> None: ...

class PickResult(_message.Message):
    __slots__ = ("object", "object_pose", "opening")
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    OBJECT_POSE_FIELD_NUMBER: _ClassVar[int]
    OPENING_FIELD_NUMBER: _ClassVar[int]
    object: str
    object_pose: Pose
    opening: float
    def __init__(self, object: _Optional[str] = ..., object_pose: _Optional[_Union[Pose, _Mapping]] = ..., opening: _Optional[float] = ...) -> None: ...

class PlaceTarget(_message.Message):
    __slots__ = ("position", "yaw")
    POSITION_FIELD_NUMBER: _ClassVar[int]
    YAW_FIELD_NUMBER: _ClassVar[int]
    position: Vector3
    yaw: float
    def __init__(self, position: _Optional[_Union[Vector3, _Mapping]] = ..., yaw: _Optional[float] = ...) -> None: ...

class PlaceParams(_message.Message):
    __slots__ = ("object", "at", "place", "approach_height")
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    PLACE_FIELD_NUMBER: _ClassVar[int]
    APPROACH_HEIGHT_FIELD_NUMBER: _ClassVar[int]
    object: str
    at: PlaceTarget
    place: str
    approach_height: float
    def __init__(self, object: _Optional[str] = ..., at: _Optional[_Union[PlaceTarget, _Mapping]] = ..., place: _Optional[str] = ..., approach_height: _Optional[float] = ...) -> None: ...

class PlaceResult(_message.Message):
    __slots__ = ("object", "object_pose", "position_error")
    OBJECT_FIELD_NUMBER: _ClassVar[int]
    OBJECT_POSE_FIELD_NUMBER: _ClassVar[int]
    POSITION_ERROR_FIELD_NUMBER: _ClassVar[int]
    object: str
    object_pose: Pose
    position_error: float
    def __init__(self, object: _Optional[str] = ..., object_pose: _Optional[_Union[Pose, _Mapping]] = ..., position_error: _Optional[float] = ...) -> None: ...

class WorldObject(_message.Message):
    __slots__ = ("name", "pose", "yaw", "size", "mass", "held")
    NAME_FIELD_NUMBER: _ClassVar[int]
    POSE_FIELD_NUMBER: _ClassVar[int]
    YAW_FIELD_NUMBER: _ClassVar[int]
    SIZE_FIELD_NUMBER: _ClassVar[int]
    MASS_FIELD_NUMBER: _ClassVar[int]
    HELD_FIELD_NUMBER: _ClassVar[int]
    name: str
    pose: Pose
    yaw: float
    size: float
    mass: float
    held: bool
    def __init__(self, name: _Optional[str] = ..., pose: _Optional[_Union[Pose, _Mapping]] = ..., yaw: _Optional[float] = ..., size: _Optional[float] = ..., mass: _Optional[float] = ..., held: _Optional[bool] = ...) -> None: ...

class WorldState(_message.Message):
    __slots__ = ("scene", "mode", "tick", "time", "arm_positions", "gripper_pose", "gripper_opening", "holding", "objects", "places")
    SCENE_FIELD_NUMBER: _ClassVar[int]
    MODE_FIELD_NUMBER: _ClassVar[int]
    TICK_FIELD_NUMBER: _ClassVar[int]
    TIME_FIELD_NUMBER: _ClassVar[int]
    ARM_POSITIONS_FIELD_NUMBER: _ClassVar[int]
    GRIPPER_POSE_FIELD_NUMBER: _ClassVar[int]
    GRIPPER_OPENING_FIELD_NUMBER: _ClassVar[int]
    HOLDING_FIELD_NUMBER: _ClassVar[int]
    OBJECTS_FIELD_NUMBER: _ClassVar[int]
    PLACES_FIELD_NUMBER: _ClassVar[int]
    scene: str
    mode: WorldMode
    tick: int
    time: float
    arm_positions: _containers.RepeatedScalarFieldContainer[float]
    gripper_pose: Pose
    gripper_opening: float
    holding: str
    objects: _containers.RepeatedCompositeFieldContainer[WorldObject]
    places: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, scene: _Optional[str] = ..., mode: _Optional[_Union[WorldMode, str]] = ..., tick: _Optional[int] = ..., time: _Optional[float] = ..., arm_positions: _Optional[_Iterable[float]] = ..., gripper_pose: _Optional[_Union[Pose, _Mapping]] = ..., gripper_opening: _Optional[float] = ..., holding: _Optional[str] = ..., objects: _Optional[_Iterable[_Union[WorldObject, _Mapping]]] = ..., places: _Optional[_Iterable[str]] = ...) -> None: ...

class SceneInfo(_message.Message):
    __slots__ = ("name", "objects", "places")
    NAME_FIELD_NUMBER: _ClassVar[int]
    OBJECTS_FIELD_NUMBER: _ClassVar[int]
    PLACES_FIELD_NUMBER: _ClassVar[int]
    name: str
    objects: _containers.RepeatedScalarFieldContainer[str]
    places: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, name: _Optional[str] = ..., objects: _Optional[_Iterable[str]] = ..., places: _Optional[_Iterable[str]] = ...) -> None: ...

class GetWorldRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class GetWorldSnapshotRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ListScenesRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ListScenesResponse(_message.Message):
    __slots__ = ("scenes",)
    SCENES_FIELD_NUMBER: _ClassVar[int]
    scenes: _containers.RepeatedCompositeFieldContainer[SceneInfo]
    def __init__(self, scenes: _Optional[_Iterable[_Union[SceneInfo, _Mapping]]] = ...) -> None: ...

class SaveSceneRequest(_message.Message):
    __slots__ = ("name", "overwrite")
    NAME_FIELD_NUMBER: _ClassVar[int]
    OVERWRITE_FIELD_NUMBER: _ClassVar[int]
    name: str
    overwrite: bool
    def __init__(self, name: _Optional[str] = ..., overwrite: _Optional[bool] = ...) -> None: ...

class SaveSceneResponse(_message.Message):
    __slots__ = ("scene", "path")
    SCENE_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    scene: SceneInfo
    path: str
    def __init__(self, scene: _Optional[_Union[SceneInfo, _Mapping]] = ..., path: _Optional[str] = ...) -> None: ...

class ListResourcesRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class CellResource(_message.Message):
    __slots__ = ("name", "description")
    NAME_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    name: str
    description: str
    def __init__(self, name: _Optional[str] = ..., description: _Optional[str] = ...) -> None: ...

class ListResourcesResponse(_message.Message):
    __slots__ = ("resources",)
    RESOURCES_FIELD_NUMBER: _ClassVar[int]
    resources: _containers.RepeatedCompositeFieldContainer[CellResource]
    def __init__(self, resources: _Optional[_Iterable[_Union[CellResource, _Mapping]]] = ...) -> None: ...
