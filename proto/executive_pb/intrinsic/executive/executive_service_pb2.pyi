from executive_pb.intrinsic.assets import id_pb2 as _id_pb2
from executive_pb.intrinsic.executive import behavior_tree_pb2 as _behavior_tree_pb2
from executive_pb.intrinsic.executive import executive_execution_mode_pb2 as _executive_execution_mode_pb2
from executive_pb.intrinsic.executive import run_metadata_pb2 as _run_metadata_pb2
from google.longrunning import operations_pb2 as _operations_pb2
from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import empty_pb2 as _empty_pb2
from google.protobuf import field_mask_pb2 as _field_mask_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class CreateBreakpointRequest(_message.Message):
    __slots__ = ("name", "breakpoint")
    NAME_FIELD_NUMBER: _ClassVar[int]
    BREAKPOINT_FIELD_NUMBER: _ClassVar[int]
    name: str
    breakpoint: _behavior_tree_pb2.BehaviorTree.Breakpoint
    def __init__(self, name: _Optional[str] = ..., breakpoint: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Breakpoint, _Mapping]] = ...) -> None: ...

class CreateOperationRequest(_message.Message):
    __slots__ = ("behavior_tree", "process_id")
    BEHAVIOR_TREE_FIELD_NUMBER: _ClassVar[int]
    PROCESS_ID_FIELD_NUMBER: _ClassVar[int]
    behavior_tree: _behavior_tree_pb2.BehaviorTree
    process_id: _id_pb2.Id
    def __init__(self, behavior_tree: _Optional[_Union[_behavior_tree_pb2.BehaviorTree, _Mapping]] = ..., process_id: _Optional[_Union[_id_pb2.Id, _Mapping]] = ...) -> None: ...

class DeleteAllBreakpointsRequest(_message.Message):
    __slots__ = ("name",)
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class DeleteBreakpointRequest(_message.Message):
    __slots__ = ("name", "breakpoint")
    NAME_FIELD_NUMBER: _ClassVar[int]
    BREAKPOINT_FIELD_NUMBER: _ClassVar[int]
    name: str
    breakpoint: _behavior_tree_pb2.BehaviorTree.Breakpoint
    def __init__(self, name: _Optional[str] = ..., breakpoint: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Breakpoint, _Mapping]] = ...) -> None: ...

class ForceAbandonOperationRequest(_message.Message):
    __slots__ = ("name",)
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class GetOperationMetadataRequest(_message.Message):
    __slots__ = ("name",)
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class GetOperationViewRequest(_message.Message):
    __slots__ = ("name", "metadata_fieldmask", "view")
    class View(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        VIEW_DEFAULT: _ClassVar[GetOperationViewRequest.View]
        VIEW_STATE_ONLY: _ClassVar[GetOperationViewRequest.View]
    VIEW_DEFAULT: GetOperationViewRequest.View
    VIEW_STATE_ONLY: GetOperationViewRequest.View
    NAME_FIELD_NUMBER: _ClassVar[int]
    METADATA_FIELDMASK_FIELD_NUMBER: _ClassVar[int]
    VIEW_FIELD_NUMBER: _ClassVar[int]
    name: str
    metadata_fieldmask: _field_mask_pb2.FieldMask
    view: GetOperationViewRequest.View
    def __init__(self, name: _Optional[str] = ..., metadata_fieldmask: _Optional[_Union[_field_mask_pb2.FieldMask, _Mapping]] = ..., view: _Optional[_Union[GetOperationViewRequest.View, str]] = ...) -> None: ...

class ListBreakpointsRequest(_message.Message):
    __slots__ = ("name",)
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class ListBreakpointsResponse(_message.Message):
    __slots__ = ("breakpoints",)
    BREAKPOINTS_FIELD_NUMBER: _ClassVar[int]
    breakpoints: _containers.RepeatedCompositeFieldContainer[_behavior_tree_pb2.BehaviorTree.Breakpoint]
    def __init__(self, breakpoints: _Optional[_Iterable[_Union[_behavior_tree_pb2.BehaviorTree.Breakpoint, _Mapping]]] = ...) -> None: ...

class ResetOperationRequest(_message.Message):
    __slots__ = ("name", "keep_blackboard")
    NAME_FIELD_NUMBER: _ClassVar[int]
    KEEP_BLACKBOARD_FIELD_NUMBER: _ClassVar[int]
    name: str
    keep_blackboard: bool
    def __init__(self, name: _Optional[str] = ..., keep_blackboard: _Optional[bool] = ...) -> None: ...

class ResumeOperationRequest(_message.Message):
    __slots__ = ("name", "mode")
    class ResumeMode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        RESUME_MODE_UNSPECIFIED: _ClassVar[ResumeOperationRequest.ResumeMode]
        CONTINUE: _ClassVar[ResumeOperationRequest.ResumeMode]
        STEP: _ClassVar[ResumeOperationRequest.ResumeMode]
        NEXT: _ClassVar[ResumeOperationRequest.ResumeMode]
    RESUME_MODE_UNSPECIFIED: ResumeOperationRequest.ResumeMode
    CONTINUE: ResumeOperationRequest.ResumeMode
    STEP: ResumeOperationRequest.ResumeMode
    NEXT: ResumeOperationRequest.ResumeMode
    NAME_FIELD_NUMBER: _ClassVar[int]
    MODE_FIELD_NUMBER: _ClassVar[int]
    name: str
    mode: ResumeOperationRequest.ResumeMode
    def __init__(self, name: _Optional[str] = ..., mode: _Optional[_Union[ResumeOperationRequest.ResumeMode, str]] = ...) -> None: ...

class SetNodeExecutionSettingsRequest(_message.Message):
    __slots__ = ("name", "tree_id", "node_id", "execution_settings")
    NAME_FIELD_NUMBER: _ClassVar[int]
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    EXECUTION_SETTINGS_FIELD_NUMBER: _ClassVar[int]
    name: str
    tree_id: str
    node_id: int
    execution_settings: _behavior_tree_pb2.BehaviorTree.Node.ExecutionSettings
    def __init__(self, name: _Optional[str] = ..., tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., execution_settings: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Node.ExecutionSettings, _Mapping]] = ...) -> None: ...

class SetNodeExecutionSettingsResponse(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class StartOperationRequest(_message.Message):
    __slots__ = ("name", "execution_mode", "simulation_mode", "skill_trace_handling", "start_tree_id", "start_node_id", "parameters", "resources", "scene_id", "recovery_nodes")
    class ResourcesEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    NAME_FIELD_NUMBER: _ClassVar[int]
    EXECUTION_MODE_FIELD_NUMBER: _ClassVar[int]
    SIMULATION_MODE_FIELD_NUMBER: _ClassVar[int]
    SKILL_TRACE_HANDLING_FIELD_NUMBER: _ClassVar[int]
    START_TREE_ID_FIELD_NUMBER: _ClassVar[int]
    START_NODE_ID_FIELD_NUMBER: _ClassVar[int]
    PARAMETERS_FIELD_NUMBER: _ClassVar[int]
    RESOURCES_FIELD_NUMBER: _ClassVar[int]
    SCENE_ID_FIELD_NUMBER: _ClassVar[int]
    RECOVERY_NODES_FIELD_NUMBER: _ClassVar[int]
    name: str
    execution_mode: _executive_execution_mode_pb2.ExecutionMode
    simulation_mode: _executive_execution_mode_pb2.SimulationMode
    skill_trace_handling: _run_metadata_pb2.RunMetadata.TracingInfo.SkillTraceHandling
    start_tree_id: str
    start_node_id: int
    parameters: _any_pb2.Any
    resources: _containers.ScalarMap[str, str]
    scene_id: str
    recovery_nodes: _containers.RepeatedCompositeFieldContainer[_behavior_tree_pb2.BehaviorTree.NodeIdentifier]
    def __init__(self, name: _Optional[str] = ..., execution_mode: _Optional[_Union[_executive_execution_mode_pb2.ExecutionMode, str]] = ..., simulation_mode: _Optional[_Union[_executive_execution_mode_pb2.SimulationMode, str]] = ..., skill_trace_handling: _Optional[_Union[_run_metadata_pb2.RunMetadata.TracingInfo.SkillTraceHandling, str]] = ..., start_tree_id: _Optional[str] = ..., start_node_id: _Optional[int] = ..., parameters: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., resources: _Optional[_Mapping[str, str]] = ..., scene_id: _Optional[str] = ..., recovery_nodes: _Optional[_Iterable[_Union[_behavior_tree_pb2.BehaviorTree.NodeIdentifier, _Mapping]]] = ...) -> None: ...

class SuspendOperationRequest(_message.Message):
    __slots__ = ("name",)
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...
