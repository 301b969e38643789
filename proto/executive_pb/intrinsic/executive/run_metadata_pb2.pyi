import datetime

from executive_pb.intrinsic.executive import behavior_tree_pb2 as _behavior_tree_pb2
from executive_pb.intrinsic.executive import executive_execution_mode_pb2 as _executive_execution_mode_pb2
from executive_pb.intrinsic.logging import context_pb2 as _context_pb2
from executive_pb.intrinsic.status import extended_status_pb2 as _extended_status_pb2
from google.protobuf import duration_pb2 as _duration_pb2
from google.protobuf import timestamp_pb2 as _timestamp_pb2
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class RunMetadata(_message.Message):
    __slots__ = ("behavior_tree", "behavior_tree_state", "world_id", "execution_mode", "simulation_mode", "tracing_info", "log_context", "start_tree_id", "start_node_id", "start_time", "execution_time", "diagnostics", "scene_id", "operation_state")
    class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        UNSPECIFIED: _ClassVar[RunMetadata.State]
        ACCEPTED: _ClassVar[RunMetadata.State]
        PREPARING: _ClassVar[RunMetadata.State]
        RUNNING: _ClassVar[RunMetadata.State]
        SUSPENDING: _ClassVar[RunMetadata.State]
        SUSPENDED: _ClassVar[RunMetadata.State]
        CANCELING: _ClassVar[RunMetadata.State]
        SUCCEEDED: _ClassVar[RunMetadata.State]
        FAILED: _ClassVar[RunMetadata.State]
        CANCELED: _ClassVar[RunMetadata.State]
    UNSPECIFIED: RunMetadata.State
    ACCEPTED: RunMetadata.State
    PREPARING: RunMetadata.State
    RUNNING: RunMetadata.State
    SUSPENDING: RunMetadata.State
    SUSPENDED: RunMetadata.State
    CANCELING: RunMetadata.State
    SUCCEEDED: RunMetadata.State
    FAILED: RunMetadata.State
    CANCELED: RunMetadata.State
    class TracingInfo(_message.Message):
        __slots__ = ("trace_id", "trace_url", "skill_trace_handling")
        class SkillTraceHandling(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            SKILL_TRACES_UNSPECIFIED: _ClassVar[RunMetadata.TracingInfo.SkillTraceHandling]
            SKILL_TRACES_LINK: _ClassVar[RunMetadata.TracingInfo.SkillTraceHandling]
            SKILL_TRACES_EMBED: _ClassVar[RunMetadata.TracingInfo.SkillTraceHandling]
        SKILL_TRACES_UNSPECIFIED: RunMetadata.TracingInfo.SkillTraceHandling
        SKILL_TRACES_LINK: RunMetadata.TracingInfo.SkillTraceHandling
        SKILL_TRACES_EMBED: RunMetadata.TracingInfo.SkillTraceHandling
        TRACE_ID_FIELD_NUMBER: _ClassVar[int]
        TRACE_URL_FIELD_NUMBER: _ClassVar[int]
        SKILL_TRACE_HANDLING_FIELD_NUMBER: _ClassVar[int]
        trace_id: str
        trace_url: str
        skill_trace_handling: RunMetadata.TracingInfo.SkillTraceHandling
        def __init__(self, trace_id: _Optional[str] = ..., trace_url: _Optional[str] = ..., skill_trace_handling: _Optional[_Union[RunMetadata.TracingInfo.SkillTraceHandling, str]] = ...) -> None: ...
    BEHAVIOR_TREE_FIELD_NUMBER: _ClassVar[int]
    BEHAVIOR_TREE_STATE_FIELD_NUMBER: _ClassVar[int]
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    EXECUTION_MODE_FIELD_NUMBER: _ClassVar[int]
    SIMULATION_MODE_FIELD_NUMBER: _ClassVar[int]
    TRACING_INFO_FIELD_NUMBER: _ClassVar[int]
    LOG_CONTEXT_FIELD_NUMBER: _ClassVar[int]
    START_TREE_ID_FIELD_NUMBER: _ClassVar[int]
    START_NODE_ID_FIELD_NUMBER: _ClassVar[int]
    START_TIME_FIELD_NUMBER: _ClassVar[int]
    EXECUTION_TIME_FIELD_NUMBER: _ClassVar[int]
    DIAGNOSTICS_FIELD_NUMBER: _ClassVar[int]
    SCENE_ID_FIELD_NUMBER: _ClassVar[int]
    OPERATION_STATE_FIELD_NUMBER: _ClassVar[int]
    behavior_tree: _behavior_tree_pb2.BehaviorTree
    behavior_tree_state: _behavior_tree_pb2.BehaviorTree.State
    world_id: str
    execution_mode: _executive_execution_mode_pb2.ExecutionMode
    simulation_mode: _executive_execution_mode_pb2.SimulationMode
    tracing_info: RunMetadata.TracingInfo
    log_context: _context_pb2.Context
    start_tree_id: str
    start_node_id: int
    start_time: _timestamp_pb2.Timestamp
    execution_time: _duration_pb2.Duration
    diagnostics: _extended_status_pb2.ExtendedStatus
    scene_id: str
    operation_state: RunMetadata.State
    def __init__(self, behavior_tree: _Optional[_Union[_behavior_tree_pb2.BehaviorTree, _Mapping]] = ..., behavior_tree_state: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.State, str]] = ..., world_id: _Optional[str] = ..., execution_mode: _Optional[_Union[_executive_execution_mode_pb2.ExecutionMode, str]] = ..., simulation_mode: _Optional[_Union[_executive_execution_mode_pb2.SimulationMode, str]] = ..., tracing_info: _Optional[_Union[RunMetadata.TracingInfo, _Mapping]] = ..., log_context: _Optional[_Union[_context_pb2.Context, _Mapping]] = ..., start_tree_id: _Optional[str] = ..., start_node_id: _Optional[int] = ..., start_time: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., execution_time: _Optional[_Union[datetime.timedelta, _duration_pb2.Duration, _Mapping]] = ..., diagnostics: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ..., scene_id: _Optional[str] = ..., operation_state: _Optional[_Union[RunMetadata.State, str]] = ...) -> None: ...
