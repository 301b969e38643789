import datetime

from executive_pb.intrinsic.executive import behavior_tree_pb2 as _behavior_tree_pb2
from executive_pb.intrinsic.executive import executive_execution_mode_pb2 as _executive_execution_mode_pb2
from executive_pb.intrinsic.executive import run_metadata_pb2 as _run_metadata_pb2
from executive_pb.executive.v1 import sim_pb2 as _sim_pb2
from executive_pb.intrinsic.status import extended_status_pb2 as _extended_status_pb2
from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import timestamp_pb2 as _timestamp_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class Actor(_message.Message):
    __slots__ = ("peer", "metadata")
    class MetadataEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    PEER_FIELD_NUMBER: _ClassVar[int]
    METADATA_FIELD_NUMBER: _ClassVar[int]
    peer: str
    metadata: _containers.ScalarMap[str, str]
    def __init__(self, peer: _Optional[str] = ..., metadata: _Optional[_Mapping[str, str]] = ...) -> None: ...

class CommandRecorded(_message.Message):
    __slots__ = ("command", "request", "actor", "at", "accepted", "code", "reason", "operation_name")
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    REQUEST_FIELD_NUMBER: _ClassVar[int]
    ACTOR_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    ACCEPTED_FIELD_NUMBER: _ClassVar[int]
    CODE_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    command: str
    request: _any_pb2.Any
    actor: Actor
    at: _timestamp_pb2.Timestamp
    accepted: bool
    code: int
    reason: str
    operation_name: str
    def __init__(self, command: _Optional[str] = ..., request: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., actor: _Optional[_Union[Actor, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., accepted: _Optional[bool] = ..., code: _Optional[int] = ..., reason: _Optional[str] = ..., operation_name: _Optional[str] = ...) -> None: ...

class OperationCreated(_message.Message):
    __slots__ = ("name", "behavior_tree", "diagnostics", "at")
    NAME_FIELD_NUMBER: _ClassVar[int]
    BEHAVIOR_TREE_FIELD_NUMBER: _ClassVar[int]
    DIAGNOSTICS_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    name: str
    behavior_tree: _behavior_tree_pb2.BehaviorTree
    diagnostics: _extended_status_pb2.ExtendedStatus
    at: _timestamp_pb2.Timestamp
    def __init__(self, name: _Optional[str] = ..., behavior_tree: _Optional[_Union[_behavior_tree_pb2.BehaviorTree, _Mapping]] = ..., diagnostics: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class OperationStarted(_message.Message):
    __slots__ = ("execution_mode", "simulation_mode", "tracing_info", "start_tree_id", "start_node_id", "scene_id", "resources", "at", "recovery_nodes", "plan_id", "parameters")
    class ResourcesEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    EXECUTION_MODE_FIELD_NUMBER: _ClassVar[int]
    SIMULATION_MODE_FIELD_NUMBER: _ClassVar[int]
    TRACING_INFO_FIELD_NUMBER: _ClassVar[int]
    START_TREE_ID_FIELD_NUMBER: _ClassVar[int]
    START_NODE_ID_FIELD_NUMBER: _ClassVar[int]
    SCENE_ID_FIELD_NUMBER: _ClassVar[int]
    RESOURCES_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    RECOVERY_NODES_FIELD_NUMBER: _ClassVar[int]
    PLAN_ID_FIELD_NUMBER: _ClassVar[int]
    PARAMETERS_FIELD_NUMBER: _ClassVar[int]
    execution_mode: _executive_execution_mode_pb2.ExecutionMode
    simulation_mode: _executive_execution_mode_pb2.SimulationMode
    tracing_info: _run_metadata_pb2.RunMetadata.TracingInfo
    start_tree_id: str
    start_node_id: int
    scene_id: str
    resources: _containers.ScalarMap[str, str]
    at: _timestamp_pb2.Timestamp
    recovery_nodes: _containers.RepeatedCompositeFieldContainer[_behavior_tree_pb2.BehaviorTree.NodeIdentifier]
    plan_id: int
    parameters: _any_pb2.Any
    def __init__(self, execution_mode: _Optional[_Union[_executive_execution_mode_pb2.ExecutionMode, str]] = ..., simulation_mode: _Optional[_Union[_executive_execution_mode_pb2.SimulationMode, str]] = ..., tracing_info: _Optional[_Union[_run_metadata_pb2.RunMetadata.TracingInfo, _Mapping]] = ..., start_tree_id: _Optional[str] = ..., start_node_id: _Optional[int] = ..., scene_id: _Optional[str] = ..., resources: _Optional[_Mapping[str, str]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., recovery_nodes: _Optional[_Iterable[_Union[_behavior_tree_pb2.BehaviorTree.NodeIdentifier, _Mapping]]] = ..., plan_id: _Optional[int] = ..., parameters: _Optional[_Union[_any_pb2.Any, _Mapping]] = ...) -> None: ...

class OperationStateChanged(_message.Message):
    __slots__ = ("from_state", "to_state", "at", "reason", "error", "result", "error_code")
    FROM_STATE_FIELD_NUMBER: _ClassVar[int]
    TO_STATE_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    ERROR_FIELD_NUMBER: _ClassVar[int]
    RESULT_FIELD_NUMBER: _ClassVar[int]
    ERROR_CODE_FIELD_NUMBER: _ClassVar[int]
    from_state: _run_metadata_pb2.RunMetadata.State
    to_state: _run_metadata_pb2.RunMetadata.State
    at: _timestamp_pb2.Timestamp
    reason: str
    error: _extended_status_pb2.ExtendedStatus
    result: _any_pb2.Any
    error_code: int
    def __init__(self, from_state: _Optional[_Union[_run_metadata_pb2.RunMetadata.State, str]] = ..., to_state: _Optional[_Union[_run_metadata_pb2.RunMetadata.State, str]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., reason: _Optional[str] = ..., error: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ..., result: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., error_code: _Optional[int] = ...) -> None: ...

class OperationResumed(_message.Message):
    __slots__ = ("execution_mode", "at", "step_over_tree_id", "step_over_node_id", "step_over")
    EXECUTION_MODE_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    STEP_OVER_TREE_ID_FIELD_NUMBER: _ClassVar[int]
    STEP_OVER_NODE_ID_FIELD_NUMBER: _ClassVar[int]
    STEP_OVER_FIELD_NUMBER: _ClassVar[int]
    execution_mode: _executive_execution_mode_pb2.ExecutionMode
    at: _timestamp_pb2.Timestamp
    step_over_tree_id: str
    step_over_node_id: int
    step_over: bool
    def __init__(self, execution_mode: _Optional[_Union[_executive_execution_mode_pb2.ExecutionMode, str]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., step_over_tree_id: _Optional[str] = ..., step_over_node_id: _Optional[int] = ..., step_over: _Optional[bool] = ...) -> None: ...

class OperationReset(_message.Message):
    __slots__ = ("keep_blackboard", "at")
    KEEP_BLACKBOARD_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    keep_blackboard: bool
    at: _timestamp_pb2.Timestamp
    def __init__(self, keep_blackboard: _Optional[bool] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class OperationDeleted(_message.Message):
    __slots__ = ("at",)
    AT_FIELD_NUMBER: _ClassVar[int]
    at: _timestamp_pb2.Timestamp
    def __init__(self, at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class OperationAtRest(_message.Message):
    __slots__ = ("name", "version", "metadata", "error", "error_code", "result", "has_result", "plan_id")
    NAME_FIELD_NUMBER: _ClassVar[int]
    VERSION_FIELD_NUMBER: _ClassVar[int]
    METADATA_FIELD_NUMBER: _ClassVar[int]
    ERROR_FIELD_NUMBER: _ClassVar[int]
    ERROR_CODE_FIELD_NUMBER: _ClassVar[int]
    RESULT_FIELD_NUMBER: _ClassVar[int]
    HAS_RESULT_FIELD_NUMBER: _ClassVar[int]
    PLAN_ID_FIELD_NUMBER: _ClassVar[int]
    name: str
    version: int
    metadata: _run_metadata_pb2.RunMetadata
    error: _extended_status_pb2.ExtendedStatus
    error_code: int
    result: _any_pb2.Any
    has_result: bool
    plan_id: int
    def __init__(self, name: _Optional[str] = ..., version: _Optional[int] = ..., metadata: _Optional[_Union[_run_metadata_pb2.RunMetadata, _Mapping]] = ..., error: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ..., error_code: _Optional[int] = ..., result: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., has_result: _Optional[bool] = ..., plan_id: _Optional[int] = ...) -> None: ...

class OperationStreamClosed(_message.Message):
    __slots__ = ("name", "stream", "version")
    NAME_FIELD_NUMBER: _ClassVar[int]
    STREAM_FIELD_NUMBER: _ClassVar[int]
    VERSION_FIELD_NUMBER: _ClassVar[int]
    name: str
    stream: str
    version: int
    def __init__(self, name: _Optional[str] = ..., stream: _Optional[str] = ..., version: _Optional[int] = ...) -> None: ...

class NodeStateChanged(_message.Message):
    __slots__ = ("tree_id", "node_id", "from_state", "to_state", "failure_reason", "status", "at", "recovered")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    FROM_STATE_FIELD_NUMBER: _ClassVar[int]
    TO_STATE_FIELD_NUMBER: _ClassVar[int]
    FAILURE_REASON_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    RECOVERED_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    from_state: _behavior_tree_pb2.BehaviorTree.Node.State
    to_state: _behavior_tree_pb2.BehaviorTree.Node.State
    failure_reason: _behavior_tree_pb2.BehaviorTree.Node.FailureReason
    status: _extended_status_pb2.ExtendedStatus
    at: _timestamp_pb2.Timestamp
    recovered: bool
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., from_state: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Node.State, str]] = ..., to_state: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Node.State, str]] = ..., failure_reason: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Node.FailureReason, str]] = ..., status: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., recovered: _Optional[bool] = ...) -> None: ...

class NodeCounterChanged(_message.Message):
    __slots__ = ("tree_id", "node_id", "value")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    VALUE_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    value: int
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., value: _Optional[int] = ...) -> None: ...

class NodeChildrenReset(_message.Message):
    __slots__ = ("tree_id", "node_id")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ...) -> None: ...

class ConditionEvaluated(_message.Message):
    __slots__ = ("tree_id", "node_id", "path", "state", "satisfied", "error")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    SATISFIED_FIELD_NUMBER: _ClassVar[int]
    ERROR_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    path: str
    state: _behavior_tree_pb2.BehaviorTree.Condition.State
    satisfied: bool
    error: _extended_status_pb2.ExtendedStatus
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., path: _Optional[str] = ..., state: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Condition.State, str]] = ..., satisfied: _Optional[bool] = ..., error: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ...) -> None: ...

class BlackboardValueSet(_message.Message):
    __slots__ = ("scope", "key", "value")
    SCOPE_FIELD_NUMBER: _ClassVar[int]
    KEY_FIELD_NUMBER: _ClassVar[int]
    VALUE_FIELD_NUMBER: _ClassVar[int]
    scope: str
    key: str
    value: _any_pb2.Any
    def __init__(self, scope: _Optional[str] = ..., key: _Optional[str] = ..., value: _Optional[_Union[_any_pb2.Any, _Mapping]] = ...) -> None: ...

class BlackboardValueDeleted(_message.Message):
    __slots__ = ("scope", "key")
    SCOPE_FIELD_NUMBER: _ClassVar[int]
    KEY_FIELD_NUMBER: _ClassVar[int]
    scope: str
    key: str
    def __init__(self, scope: _Optional[str] = ..., key: _Optional[str] = ...) -> None: ...

class SkillCallStarted(_message.Message):
    __slots__ = ("call_id", "tree_id", "node_id", "skill_id", "parameters", "at")
    CALL_ID_FIELD_NUMBER: _ClassVar[int]
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    SKILL_ID_FIELD_NUMBER: _ClassVar[int]
    PARAMETERS_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    call_id: str
    tree_id: str
    node_id: int
    skill_id: str
    parameters: _any_pb2.Any
    at: _timestamp_pb2.Timestamp
    def __init__(self, call_id: _Optional[str] = ..., tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., skill_id: _Optional[str] = ..., parameters: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class SkillCallCancelRequested(_message.Message):
    __slots__ = ("call_id", "at")
    CALL_ID_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    call_id: str
    at: _timestamp_pb2.Timestamp
    def __init__(self, call_id: _Optional[str] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class SkillCallFinished(_message.Message):
    __slots__ = ("call_id", "outcome", "result", "status", "at", "timed_out")
    class Outcome(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        OUTCOME_UNSPECIFIED: _ClassVar[SkillCallFinished.Outcome]
        OUTCOME_SUCCEEDED: _ClassVar[SkillCallFinished.Outcome]
        OUTCOME_FAILED: _ClassVar[SkillCallFinished.Outcome]
        OUTCOME_CANCELED: _ClassVar[SkillCallFinished.Outcome]
        OUTCOME_ABANDONED: _ClassVar[SkillCallFinished.Outcome]
    OUTCOME_UNSPECIFIED: SkillCallFinished.Outcome
    OUTCOME_SUCCEEDED: SkillCallFinished.Outcome
    OUTCOME_FAILED: SkillCallFinished.Outcome
    OUTCOME_CANCELED: SkillCallFinished.Outcome
    OUTCOME_ABANDONED: SkillCallFinished.Outcome
    CALL_ID_FIELD_NUMBER: _ClassVar[int]
    OUTCOME_FIELD_NUMBER: _ClassVar[int]
    RESULT_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    TIMED_OUT_FIELD_NUMBER: _ClassVar[int]
    call_id: str
    outcome: SkillCallFinished.Outcome
    result: _any_pb2.Any
    status: _extended_status_pb2.ExtendedStatus
    at: _timestamp_pb2.Timestamp
    timed_out: bool
    def __init__(self, call_id: _Optional[str] = ..., outcome: _Optional[_Union[SkillCallFinished.Outcome, str]] = ..., result: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., status: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., timed_out: _Optional[bool] = ...) -> None: ...

class SkillCallRetried(_message.Message):
    __slots__ = ("call_id", "attempt", "reason", "at")
    CALL_ID_FIELD_NUMBER: _ClassVar[int]
    ATTEMPT_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    call_id: str
    attempt: int
    reason: str
    at: _timestamp_pb2.Timestamp
    def __init__(self, call_id: _Optional[str] = ..., attempt: _Optional[int] = ..., reason: _Optional[str] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class StoreOutageEnded(_message.Message):
    __slots__ = ("error", "began", "at", "failed_writes")
    ERROR_FIELD_NUMBER: _ClassVar[int]
    BEGAN_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    FAILED_WRITES_FIELD_NUMBER: _ClassVar[int]
    error: str
    began: _timestamp_pb2.Timestamp
    at: _timestamp_pb2.Timestamp
    failed_writes: int
    def __init__(self, error: _Optional[str] = ..., began: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., failed_writes: _Optional[int] = ...) -> None: ...

class NodeDecoratorsChanged(_message.Message):
    __slots__ = ("tree_id", "node_id", "decorators")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    DECORATORS_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    decorators: _behavior_tree_pb2.BehaviorTree.Node.Decorators
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., decorators: _Optional[_Union[_behavior_tree_pb2.BehaviorTree.Node.Decorators, _Mapping]] = ...) -> None: ...

class BlackboardSnapshotCreated(_message.Message):
    __slots__ = ("handle", "display_name", "operation_name", "snapshot_source", "values", "at")
    HANDLE_FIELD_NUMBER: _ClassVar[int]
    DISPLAY_NAME_FIELD_NUMBER: _ClassVar[int]
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    SNAPSHOT_SOURCE_FIELD_NUMBER: _ClassVar[int]
    VALUES_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    handle: str
    display_name: str
    operation_name: str
    snapshot_source: int
    values: _containers.RepeatedCompositeFieldContainer[BlackboardValueSet]
    at: _timestamp_pb2.Timestamp
    def __init__(self, handle: _Optional[str] = ..., display_name: _Optional[str] = ..., operation_name: _Optional[str] = ..., snapshot_source: _Optional[int] = ..., values: _Optional[_Iterable[_Union[BlackboardValueSet, _Mapping]]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class BlackboardSnapshotDeleted(_message.Message):
    __slots__ = ("handle",)
    HANDLE_FIELD_NUMBER: _ClassVar[int]
    handle: str
    def __init__(self, handle: _Optional[str] = ...) -> None: ...

class SuspendRequested(_message.Message):
    __slots__ = ("tree_id", "node_id", "reason", "kind")
    class Kind(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        KIND_UNSPECIFIED: _ClassVar[SuspendRequested.Kind]
        KIND_DEBUG_NODE: _ClassVar[SuspendRequested.Kind]
        KIND_BREAKPOINT_BEFORE: _ClassVar[SuspendRequested.Kind]
        KIND_BREAKPOINT_AFTER: _ClassVar[SuspendRequested.Kind]
        KIND_STEP: _ClassVar[SuspendRequested.Kind]
    KIND_UNSPECIFIED: SuspendRequested.Kind
    KIND_DEBUG_NODE: SuspendRequested.Kind
    KIND_BREAKPOINT_BEFORE: SuspendRequested.Kind
    KIND_BREAKPOINT_AFTER: SuspendRequested.Kind
    KIND_STEP: SuspendRequested.Kind
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    KIND_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    reason: str
    kind: SuspendRequested.Kind
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., reason: _Optional[str] = ..., kind: _Optional[_Union[SuspendRequested.Kind, str]] = ...) -> None: ...

class OperationRecovered(_message.Message):
    __slots__ = ("from_state", "interrupted", "policy", "reason", "at")
    class InterruptedCall(_message.Message):
        __slots__ = ("call_id", "tree_id", "node_id", "skill_id", "repeatable")
        CALL_ID_FIELD_NUMBER: _ClassVar[int]
        TREE_ID_FIELD_NUMBER: _ClassVar[int]
        NODE_ID_FIELD_NUMBER: _ClassVar[int]
        SKILL_ID_FIELD_NUMBER: _ClassVar[int]
        REPEATABLE_FIELD_NUMBER: _ClassVar[int]
        call_id: str
        tree_id: str
        node_id: int
        skill_id: str
        repeatable: bool
        def __init__(self, call_id: _Optional[str] = ..., tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., skill_id: _Optional[str] = ..., repeatable: _Optional[bool] = ...) -> None: ...
    FROM_STATE_FIELD_NUMBER: _ClassVar[int]
    INTERRUPTED_FIELD_NUMBER: _ClassVar[int]
    POLICY_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    from_state: _run_metadata_pb2.RunMetadata.State
    interrupted: _containers.RepeatedCompositeFieldContainer[OperationRecovered.InterruptedCall]
    policy: str
    reason: str
    at: _timestamp_pb2.Timestamp
    def __init__(self, from_state: _Optional[_Union[_run_metadata_pb2.RunMetadata.State, str]] = ..., interrupted: _Optional[_Iterable[_Union[OperationRecovered.InterruptedCall, _Mapping]]] = ..., policy: _Optional[str] = ..., reason: _Optional[str] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class WorldCheckpointed(_message.Message):
    __slots__ = ("reason", "call_id", "snapshot", "at")
    class Reason(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        REASON_UNSPECIFIED: _ClassVar[WorldCheckpointed.Reason]
        REASON_START: _ClassVar[WorldCheckpointed.Reason]
        REASON_SKILL_FINISHED: _ClassVar[WorldCheckpointed.Reason]
        REASON_SUSPENDED: _ClassVar[WorldCheckpointed.Reason]
        REASON_RESTORED: _ClassVar[WorldCheckpointed.Reason]
    REASON_UNSPECIFIED: WorldCheckpointed.Reason
    REASON_START: WorldCheckpointed.Reason
    REASON_SKILL_FINISHED: WorldCheckpointed.Reason
    REASON_SUSPENDED: WorldCheckpointed.Reason
    REASON_RESTORED: WorldCheckpointed.Reason
    REASON_FIELD_NUMBER: _ClassVar[int]
    CALL_ID_FIELD_NUMBER: _ClassVar[int]
    SNAPSHOT_FIELD_NUMBER: _ClassVar[int]
    AT_FIELD_NUMBER: _ClassVar[int]
    reason: WorldCheckpointed.Reason
    call_id: str
    snapshot: _sim_pb2.WorldSnapshot
    at: _timestamp_pb2.Timestamp
    def __init__(self, reason: _Optional[_Union[WorldCheckpointed.Reason, str]] = ..., call_id: _Optional[str] = ..., snapshot: _Optional[_Union[_sim_pb2.WorldSnapshot, _Mapping]] = ..., at: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class StepOverStarted(_message.Message):
    __slots__ = ("tree_id", "node_id")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ...) -> None: ...

class LoopItemsGenerated(_message.Message):
    __slots__ = ("tree_id", "node_id", "items")
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    NODE_ID_FIELD_NUMBER: _ClassVar[int]
    ITEMS_FIELD_NUMBER: _ClassVar[int]
    tree_id: str
    node_id: int
    items: _containers.RepeatedCompositeFieldContainer[_any_pb2.Any]
    def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., items: _Optional[_Iterable[_Union[_any_pb2.Any, _Mapping]]] = ...) -> None: ...
