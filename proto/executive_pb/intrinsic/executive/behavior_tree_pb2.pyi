from executive_pb.intrinsic.executive import any_list_pb2 as _any_list_pb2
from executive_pb.intrinsic.executive import behavior_call_pb2 as _behavior_call_pb2
from executive_pb.cel.expr import syntax_pb2 as _syntax_pb2
from executive_pb.intrinsic.skills import skills_pb2 as _skills_pb2
from executive_pb.intrinsic.status import extended_status_pb2 as _extended_status_pb2
from google.protobuf import any_pb2 as _any_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class BehaviorTree(_message.Message):
    __slots__ = ("name", "root", "user_data", "description", "return_value_expression", "state", "blackboard_scope", "tree_id")
    class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        UNSPECIFIED: _ClassVar[BehaviorTree.State]
        ACCEPTED: _ClassVar[BehaviorTree.State]
        RUNNING: _ClassVar[BehaviorTree.State]
        SUSPENDING: _ClassVar[BehaviorTree.State]
        SUSPENDED: _ClassVar[BehaviorTree.State]
        CANCELING: _ClassVar[BehaviorTree.State]
        SUCCEEDED: _ClassVar[BehaviorTree.State]
        FAILED: _ClassVar[BehaviorTree.State]
        CANCELED: _ClassVar[BehaviorTree.State]
    UNSPECIFIED: BehaviorTree.State
    ACCEPTED: BehaviorTree.State
    RUNNING: BehaviorTree.State
    SUSPENDING: BehaviorTree.State
    SUSPENDED: BehaviorTree.State
    CANCELING: BehaviorTree.State
    SUCCEEDED: BehaviorTree.State
    FAILED: BehaviorTree.State
    CANCELED: BehaviorTree.State
    class BranchNode(_message.Message):
        __slots__ = ("then",)
        IF_FIELD_NUMBER: _ClassVar[int]
        THEN_FIELD_NUMBER: _ClassVar[int]
        ELSE_FIELD_NUMBER: _ClassVar[int]
        then: BehaviorTree.Node
        def __init__(self, then: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ..., **kwargs) -> None: ...
    class Breakpoint(_message.Message):
        __slots__ = ("tree_id", "node_id", "type")
        class Type(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            TYPE_UNSPECIFIED: _ClassVar[BehaviorTree.Breakpoint.Type]
            BEFORE: _ClassVar[BehaviorTree.Breakpoint.Type]
            AFTER: _ClassVar[BehaviorTree.Breakpoint.Type]
        TYPE_UNSPECIFIED: BehaviorTree.Breakpoint.Type
        BEFORE: BehaviorTree.Breakpoint.Type
        AFTER: BehaviorTree.Breakpoint.Type
        TREE_ID_FIELD_NUMBER: _ClassVar[int]
        NODE_ID_FIELD_NUMBER: _ClassVar[int]
        TYPE_FIELD_NUMBER: _ClassVar[int]
        tree_id: str
        node_id: int
        type: BehaviorTree.Breakpoint.Type
        def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., type: _Optional[_Union[BehaviorTree.Breakpoint.Type, str]] = ...) -> None: ...
    class Condition(_message.Message):
        __slots__ = ("blackboard", "all_of", "any_of", "behavior_tree", "status_match", "state", "satisfied")
        class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            UNSPECIFIED: _ClassVar[BehaviorTree.Condition.State]
            ACCEPTED: _ClassVar[BehaviorTree.Condition.State]
            EVALUATING: _ClassVar[BehaviorTree.Condition.State]
            SUSPENDING: _ClassVar[BehaviorTree.Condition.State]
            SUSPENDED: _ClassVar[BehaviorTree.Condition.State]
            CLEANUP: _ClassVar[BehaviorTree.Condition.State]
            FINISHED: _ClassVar[BehaviorTree.Condition.State]
            ERROR: _ClassVar[BehaviorTree.Condition.State]
            CANCELED: _ClassVar[BehaviorTree.Condition.State]
            CANCELING: _ClassVar[BehaviorTree.Condition.State]
        UNSPECIFIED: BehaviorTree.Condition.State
        ACCEPTED: BehaviorTree.Condition.State
        EVALUATING: BehaviorTree.Condition.State
        SUSPENDING: BehaviorTree.Condition.State
        SUSPENDED: BehaviorTree.Condition.State
        CLEANUP: BehaviorTree.Condition.State
        FINISHED: BehaviorTree.Condition.State
        ERROR: BehaviorTree.Condition.State
        CANCELED: BehaviorTree.Condition.State
        CANCELING: BehaviorTree.Condition.State
        class BlackboardExpression(_message.Message):
            __slots__ = ("cel_expression", "cel_expression_proto")
            CEL_EXPRESSION_FIELD_NUMBER: _ClassVar[int]
            CEL_EXPRESSION_PROTO_FIELD_NUMBER: _ClassVar[int]
            cel_expression: str
            cel_expression_proto: _syntax_pb2.Expr
            def __init__(self, cel_expression: _Optional[str] = ..., cel_expression_proto: _Optional[_Union[_syntax_pb2.Expr, _Mapping]] = ...) -> None: ...
        class ExtendedStatusMatch(_message.Message):
            __slots__ = ("blackboard_key", "status_code")
            BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
            STATUS_CODE_FIELD_NUMBER: _ClassVar[int]
            blackboard_key: str
            status_code: _extended_status_pb2.StatusCode
            def __init__(self, blackboard_key: _Optional[str] = ..., status_code: _Optional[_Union[_extended_status_pb2.StatusCode, _Mapping]] = ...) -> None: ...
        class LogicalCompound(_message.Message):
            __slots__ = ("conditions",)
            CONDITIONS_FIELD_NUMBER: _ClassVar[int]
            conditions: _containers.RepeatedCompositeFieldContainer[BehaviorTree.Condition]
            def __init__(self, conditions: _Optional[_Iterable[_Union[BehaviorTree.Condition, _Mapping]]] = ...) -> None: ...
        BLACKBOARD_FIELD_NUMBER: _ClassVar[int]
        ALL_OF_FIELD_NUMBER: _ClassVar[int]
        ANY_OF_FIELD_NUMBER: _ClassVar[int]
        NOT_FIELD_NUMBER: _ClassVar[int]
        BEHAVIOR_TREE_FIELD_NUMBER: _ClassVar[int]
        STATUS_MATCH_FIELD_NUMBER: _ClassVar[int]
        STATE_FIELD_NUMBER: _ClassVar[int]
        SATISFIED_FIELD_NUMBER: _ClassVar[int]
        blackboard: BehaviorTree.Condition.BlackboardExpression
        all_of: BehaviorTree.Condition.LogicalCompound
        any_of: BehaviorTree.Condition.LogicalCompound
        behavior_tree: BehaviorTree
        status_match: BehaviorTree.Condition.ExtendedStatusMatch
        state: BehaviorTree.Condition.State
        satisfied: bool
        def __init__(self, blackboard: _Optional[_Union[BehaviorTree.Condition.BlackboardExpression, _Mapping]] = ..., all_of: _Optional[_Union[BehaviorTree.Condition.LogicalCompound, _Mapping]] = ..., any_of: _Optional[_Union[BehaviorTree.Condition.LogicalCompound, _Mapping]] = ..., behavior_tree: _Optional[_Union[BehaviorTree, _Mapping]] = ..., status_match: _Optional[_Union[BehaviorTree.Condition.ExtendedStatusMatch, _Mapping]] = ..., state: _Optional[_Union[BehaviorTree.Condition.State, str]] = ..., satisfied: _Optional[bool] = ..., **kwargs) -> None: ...
    class DataNode(_message.Message):
        __slots__ = ("create_or_update", "remove")
        class CreateOrUpdate(_message.Message):
            __slots__ = ("blackboard_key", "cel_expression", "proto", "protos")
            BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
            CEL_EXPRESSION_FIELD_NUMBER: _ClassVar[int]
            PROTO_FIELD_NUMBER: _ClassVar[int]
            PROTOS_FIELD_NUMBER: _ClassVar[int]
            blackboard_key: str
            cel_expression: str
            proto: _any_pb2.Any
            protos: _any_list_pb2.AnyList
            def __init__(self, blackboard_key: _Optional[str] = ..., cel_expression: _Optional[str] = ..., proto: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., protos: _Optional[_Union[_any_list_pb2.AnyList, _Mapping]] = ...) -> None: ...
        class Remove(_message.Message):
            __slots__ = ("blackboard_key",)
            BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
            blackboard_key: str
            def __init__(self, blackboard_key: _Optional[str] = ...) -> None: ...
        CREATE_OR_UPDATE_FIELD_NUMBER: _ClassVar[int]
        REMOVE_FIELD_NUMBER: _ClassVar[int]
        create_or_update: BehaviorTree.DataNode.CreateOrUpdate
        remove: BehaviorTree.DataNode.Remove
        def __init__(self, create_or_update: _Optional[_Union[BehaviorTree.DataNode.CreateOrUpdate, _Mapping]] = ..., remove: _Optional[_Union[BehaviorTree.DataNode.Remove, _Mapping]] = ...) -> None: ...
    class DebugNode(_message.Message):
        __slots__ = ("suspend",)
        class Suspend(_message.Message):
            __slots__ = ("fail_on_resume",)
            FAIL_ON_RESUME_FIELD_NUMBER: _ClassVar[int]
            fail_on_resume: bool
            def __init__(self, fail_on_resume: _Optional[bool] = ...) -> None: ...
        SUSPEND_FIELD_NUMBER: _ClassVar[int]
        suspend: BehaviorTree.DebugNode.Suspend
        def __init__(self, suspend: _Optional[_Union[BehaviorTree.DebugNode.Suspend, _Mapping]] = ...) -> None: ...
    class FailNode(_message.Message):
        __slots__ = ()
        def __init__(self) -> None: ...
    class FallbackNode(_message.Message):
        __slots__ = ("children", "tries")
        class Try(_message.Message):
            __slots__ = ("condition", "node")
            CONDITION_FIELD_NUMBER: _ClassVar[int]
            NODE_FIELD_NUMBER: _ClassVar[int]
            condition: BehaviorTree.Condition
            node: BehaviorTree.Node
            def __init__(self, condition: _Optional[_Union[BehaviorTree.Condition, _Mapping]] = ..., node: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ...) -> None: ...
        CHILDREN_FIELD_NUMBER: _ClassVar[int]
        TRIES_FIELD_NUMBER: _ClassVar[int]
        children: _containers.RepeatedCompositeFieldContainer[BehaviorTree.Node]
        tries: _containers.RepeatedCompositeFieldContainer[BehaviorTree.FallbackNode.Try]
        def __init__(self, children: _Optional[_Iterable[_Union[BehaviorTree.Node, _Mapping]]] = ..., tries: _Optional[_Iterable[_Union[BehaviorTree.FallbackNode.Try, _Mapping]]] = ...) -> None: ...
    class LoopNode(_message.Message):
        __slots__ = ("for_each", "do", "max_times", "num_times", "loop_counter_blackboard_key")
        class ForEach(_message.Message):
            __slots__ = ("protos", "generator_cel_expression", "value_blackboard_key")
            PROTOS_FIELD_NUMBER: _ClassVar[int]
            GENERATOR_CEL_EXPRESSION_FIELD_NUMBER: _ClassVar[int]
            VALUE_BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
            protos: _any_list_pb2.AnyList
            generator_cel_expression: str
            value_blackboard_key: str
            def __init__(self, protos: _Optional[_Union[_any_list_pb2.AnyList, _Mapping]] = ..., generator_cel_expression: _Optional[str] = ..., value_blackboard_key: _Optional[str] = ...) -> None: ...
        WHILE_FIELD_NUMBER: _ClassVar[int]
        FOR_EACH_FIELD_NUMBER: _ClassVar[int]
        DO_FIELD_NUMBER: _ClassVar[int]
        MAX_TIMES_FIELD_NUMBER: _ClassVar[int]
        NUM_TIMES_FIELD_NUMBER: _ClassVar[int]
        LOOP_COUNTER_BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
        for_each: BehaviorTree.LoopNode.ForEach
        do: BehaviorTree.Node
        max_times: int
        num_times: int
        loop_counter_blackboard_key: str
        def __init__(self, for_each: _Optional[_Union[BehaviorTree.LoopNode.ForEach, _Mapping]] = ..., do: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ..., max_times: _Optional[int] = ..., num_times: _Optional[int] = ..., loop_counter_blackboard_key: _Optional[str] = ..., **kwargs) -> None: ...
    class Node(_message.Message):
        __slots__ = ("sequence", "parallel", "task", "fail", "selector", "fallback", "branch", "loop", "retry", "sub_tree", "data", "debug", "decorators", "state", "failure_reason", "name", "id", "description", "user_data", "recovered")
        class FailureReason(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            UNKNOWN_FAILURE: _ClassVar[BehaviorTree.Node.FailureReason]
            FAILED_CONDITION: _ClassVar[BehaviorTree.Node.FailureReason]
            FAILED_EXECUTION: _ClassVar[BehaviorTree.Node.FailureReason]
        UNKNOWN_FAILURE: BehaviorTree.Node.FailureReason
        FAILED_CONDITION: BehaviorTree.Node.FailureReason
        FAILED_EXECUTION: BehaviorTree.Node.FailureReason
        class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            UNSPECIFIED: _ClassVar[BehaviorTree.Node.State]
            ACCEPTED: _ClassVar[BehaviorTree.Node.State]
            SELECTED: _ClassVar[BehaviorTree.Node.State]
            EVALUATING_CONDITION: _ClassVar[BehaviorTree.Node.State]
            READY: _ClassVar[BehaviorTree.Node.State]
            RUNNING: _ClassVar[BehaviorTree.Node.State]
            CANCELING: _ClassVar[BehaviorTree.Node.State]
            CANCELED: _ClassVar[BehaviorTree.Node.State]
            SUCCEEDED: _ClassVar[BehaviorTree.Node.State]
            FAILED: _ClassVar[BehaviorTree.Node.State]
            SUSPENDED: _ClassVar[BehaviorTree.Node.State]
        UNSPECIFIED: BehaviorTree.Node.State
        ACCEPTED: BehaviorTree.Node.State
        SELECTED: BehaviorTree.Node.State
        EVALUATING_CONDITION: BehaviorTree.Node.State
        READY: BehaviorTree.Node.State
        RUNNING: BehaviorTree.Node.State
        CANCELING: BehaviorTree.Node.State
        CANCELED: BehaviorTree.Node.State
        SUCCEEDED: BehaviorTree.Node.State
        FAILED: BehaviorTree.Node.State
        SUSPENDED: BehaviorTree.Node.State
        class Decorators(_message.Message):
            __slots__ = ("condition", "breakpoint", "execution_settings", "on_failure")
            class FailureSettings(_message.Message):
                __slots__ = ("emit_extended_status",)
                class ExtendedStatusSettings(_message.Message):
                    __slots__ = ("to_blackboard_key", "extended_status")
                    TO_BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
                    EXTENDED_STATUS_FIELD_NUMBER: _ClassVar[int]
                    to_blackboard_key: str
                    extended_status: _extended_status_pb2.ExtendedStatus
                    def __init__(self, to_blackboard_key: _Optional[str] = ..., extended_status: _Optional[_Union[_extended_status_pb2.ExtendedStatus, _Mapping]] = ...) -> None: ...
                EMIT_EXTENDED_STATUS_FIELD_NUMBER: _ClassVar[int]
                emit_extended_status: BehaviorTree.Node.Decorators.FailureSettings.ExtendedStatusSettings
                def __init__(self, emit_extended_status: _Optional[_Union[BehaviorTree.Node.Decorators.FailureSettings.ExtendedStatusSettings, _Mapping]] = ...) -> None: ...
            CONDITION_FIELD_NUMBER: _ClassVar[int]
            BREAKPOINT_FIELD_NUMBER: _ClassVar[int]
            EXECUTION_SETTINGS_FIELD_NUMBER: _ClassVar[int]
            ON_FAILURE_FIELD_NUMBER: _ClassVar[int]
            condition: BehaviorTree.Condition
            breakpoint: BehaviorTree.Breakpoint.Type
            execution_settings: BehaviorTree.Node.ExecutionSettings
            on_failure: BehaviorTree.Node.Decorators.FailureSettings
            def __init__(self, condition: _Optional[_Union[BehaviorTree.Condition, _Mapping]] = ..., breakpoint: _Optional[_Union[BehaviorTree.Breakpoint.Type, str]] = ..., execution_settings: _Optional[_Union[BehaviorTree.Node.ExecutionSettings, _Mapping]] = ..., on_failure: _Optional[_Union[BehaviorTree.Node.Decorators.FailureSettings, _Mapping]] = ...) -> None: ...
        class ExecutionSettings(_message.Message):
            __slots__ = ("mode", "disabled_result_state")
            class DisabledResultState(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
                __slots__ = ()
                DISABLED_RESULT_STATE_UNSPECIFIED: _ClassVar[BehaviorTree.Node.ExecutionSettings.DisabledResultState]
                SUCCEEDED: _ClassVar[BehaviorTree.Node.ExecutionSettings.DisabledResultState]
                FAILED: _ClassVar[BehaviorTree.Node.ExecutionSettings.DisabledResultState]
            DISABLED_RESULT_STATE_UNSPECIFIED: BehaviorTree.Node.ExecutionSettings.DisabledResultState
            SUCCEEDED: BehaviorTree.Node.ExecutionSettings.DisabledResultState
            FAILED: BehaviorTree.Node.ExecutionSettings.DisabledResultState
            class Mode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
                __slots__ = ()
                UNSPECIFIED: _ClassVar[BehaviorTree.Node.ExecutionSettings.Mode]
                NORMAL: _ClassVar[BehaviorTree.Node.ExecutionSettings.Mode]
                DISABLED: _ClassVar[BehaviorTree.Node.ExecutionSettings.Mode]
            UNSPECIFIED: BehaviorTree.Node.ExecutionSettings.Mode
            NORMAL: BehaviorTree.Node.ExecutionSettings.Mode
            DISABLED: BehaviorTree.Node.ExecutionSettings.Mode
            MODE_FIELD_NUMBER: _ClassVar[int]
            DISABLED_RESULT_STATE_FIELD_NUMBER: _ClassVar[int]
            mode: BehaviorTree.Node.ExecutionSettings.Mode
            disabled_result_state: BehaviorTree.Node.ExecutionSettings.DisabledResultState
            def __init__(self, mode: _Optional[_Union[BehaviorTree.Node.ExecutionSettings.Mode, str]] = ..., disabled_result_state: _Optional[_Union[BehaviorTree.Node.ExecutionSettings.DisabledResultState, str]] = ...) -> None: ...
        SEQUENCE_FIELD_NUMBER: _ClassVar[int]
        PARALLEL_FIELD_NUMBER: _ClassVar[int]
        TASK_FIELD_NUMBER: _ClassVar[int]
        FAIL_FIELD_NUMBER: _ClassVar[int]
        SELECTOR_FIELD_NUMBER: _ClassVar[int]
        FALLBACK_FIELD_NUMBER: _ClassVar[int]
        BRANCH_FIELD_NUMBER: _ClassVar[int]
        LOOP_FIELD_NUMBER: _ClassVar[int]
        RETRY_FIELD_NUMBER: _ClassVar[int]
        SUB_TREE_FIELD_NUMBER: _ClassVar[int]
        DATA_FIELD_NUMBER: _ClassVar[int]
        DEBUG_FIELD_NUMBER: _ClassVar[int]
        DECORATORS_FIELD_NUMBER: _ClassVar[int]
        STATE_FIELD_NUMBER: _ClassVar[int]
        FAILURE_REASON_FIELD_NUMBER: _ClassVar[int]
        NAME_FIELD_NUMBER: _ClassVar[int]
        ID_FIELD_NUMBER: _ClassVar[int]
        DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
        USER_DATA_FIELD_NUMBER: _ClassVar[int]
        RECOVERED_FIELD_NUMBER: _ClassVar[int]
        sequence: BehaviorTree.SequenceNode
        parallel: BehaviorTree.ParallelNode
        task: BehaviorTree.TaskNode
        fail: BehaviorTree.FailNode
        selector: BehaviorTree.SelectorNode
        fallback: BehaviorTree.FallbackNode
        branch: BehaviorTree.BranchNode
        loop: BehaviorTree.LoopNode
        retry: BehaviorTree.RetryNode
        sub_tree: BehaviorTree.SubtreeNode
        data: BehaviorTree.DataNode
        debug: BehaviorTree.DebugNode
        decorators: BehaviorTree.Node.Decorators
        state: BehaviorTree.Node.State
        failure_reason: BehaviorTree.Node.FailureReason
        name: str
        id: int
        description: str
        user_data: BehaviorTree.UserData
        recovered: bool
        def __init__(self, sequence: _Optional[_Union[BehaviorTree.SequenceNode, _Mapping]] = ..., parallel: _Optional[_Union[BehaviorTree.ParallelNode, _Mapping]] = ..., task: _Optional[_Union[BehaviorTree.TaskNode, _Mapping]] = ..., fail: _Optional[_Union[BehaviorTree.FailNode, _Mapping]] = ..., selector: _Optional[_Union[BehaviorTree.SelectorNode, _Mapping]] = ..., fallback: _Optional[_Union[BehaviorTree.FallbackNode, _Mapping]] = ..., branch: _Optional[_Union[BehaviorTree.BranchNode, _Mapping]] = ..., loop: _Optional[_Union[BehaviorTree.LoopNode, _Mapping]] = ..., retry: _Optional[_Union[BehaviorTree.RetryNode, _Mapping]] = ..., sub_tree: _Optional[_Union[BehaviorTree.SubtreeNode, _Mapping]] = ..., data: _Optional[_Union[BehaviorTree.DataNode, _Mapping]] = ..., debug: _Optional[_Union[BehaviorTree.DebugNode, _Mapping]] = ..., decorators: _Optional[_Union[BehaviorTree.Node.Decorators, _Mapping]] = ..., state: _Optional[_Union[BehaviorTree.Node.State, str]] = ..., failure_reason: _Optional[_Union[BehaviorTree.Node.FailureReason, str]] = ..., name: _Optional[str] = ..., id: _Optional[int] = ..., description: _Optional[str] = ..., user_data: _Optional[_Union[BehaviorTree.UserData, _Mapping]] = ..., recovered: _Optional[bool] = ...) -> None: ...
    class NodeIdentifier(_message.Message):
        __slots__ = ("tree_id", "node_id", "node_within_task_node")
        TREE_ID_FIELD_NUMBER: _ClassVar[int]
        NODE_ID_FIELD_NUMBER: _ClassVar[int]
        NODE_WITHIN_TASK_NODE_FIELD_NUMBER: _ClassVar[int]
        tree_id: str
        node_id: int
        node_within_task_node: BehaviorTree.NodeIdentifier
        def __init__(self, tree_id: _Optional[str] = ..., node_id: _Optional[int] = ..., node_within_task_node: _Optional[_Union[BehaviorTree.NodeIdentifier, _Mapping]] = ...) -> None: ...
    class ParallelNode(_message.Message):
        __slots__ = ("children",)
        CHILDREN_FIELD_NUMBER: _ClassVar[int]
        children: _containers.RepeatedCompositeFieldContainer[BehaviorTree.Node]
        def __init__(self, children: _Optional[_Iterable[_Union[BehaviorTree.Node, _Mapping]]] = ...) -> None: ...
    class RetryNode(_message.Message):
        __slots__ = ("child", "max_tries", "num_tries", "retry_counter_blackboard_key", "recovery")
        CHILD_FIELD_NUMBER: _ClassVar[int]
        MAX_TRIES_FIELD_NUMBER: _ClassVar[int]
        NUM_TRIES_FIELD_NUMBER: _ClassVar[int]
        RETRY_COUNTER_BLACKBOARD_KEY_FIELD_NUMBER: _ClassVar[int]
        RECOVERY_FIELD_NUMBER: _ClassVar[int]
        child: BehaviorTree.Node
        max_tries: int
        num_tries: int
        retry_counter_blackboard_key: str
        recovery: BehaviorTree.Node
        def __init__(self, child: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ..., max_tries: _Optional[int] = ..., num_tries: _Optional[int] = ..., retry_counter_blackboard_key: _Optional[str] = ..., recovery: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ...) -> None: ...
    class SelectorNode(_message.Message):
        __slots__ = ("children", "branches")
        class Branch(_message.Message):
            __slots__ = ("condition", "node")
            CONDITION_FIELD_NUMBER: _ClassVar[int]
            NODE_FIELD_NUMBER: _ClassVar[int]
            condition: BehaviorTree.Condition
            node: BehaviorTree.Node
            def __init__(self, condition: _Optional[_Union[BehaviorTree.Condition, _Mapping]] = ..., node: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ...) -> None: ...
        CHILDREN_FIELD_NUMBER: _ClassVar[int]
        BRANCHES_FIELD_NUMBER: _ClassVar[int]
        children: _containers.RepeatedCompositeFieldContainer[BehaviorTree.Node]
        branches: _containers.RepeatedCompositeFieldContainer[BehaviorTree.SelectorNode.Branch]
        def __init__(self, children: _Optional[_Iterable[_Union[BehaviorTree.Node, _Mapping]]] = ..., branches: _Optional[_Iterable[_Union[BehaviorTree.SelectorNode.Branch, _Mapping]]] = ...) -> None: ...
    class SequenceNode(_message.Message):
        __slots__ = ("children",)
        CHILDREN_FIELD_NUMBER: _ClassVar[int]
        children: _containers.RepeatedCompositeFieldContainer[BehaviorTree.Node]
        def __init__(self, children: _Optional[_Iterable[_Union[BehaviorTree.Node, _Mapping]]] = ...) -> None: ...
    class SubtreeNode(_message.Message):
        __slots__ = ("tree",)
        TREE_FIELD_NUMBER: _ClassVar[int]
        tree: BehaviorTree
        def __init__(self, tree: _Optional[_Union[BehaviorTree, _Mapping]] = ...) -> None: ...
    class TaskNode(_message.Message):
        __slots__ = ("state", "call_behavior", "called_tree_state")
        class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            ACCEPTED: _ClassVar[BehaviorTree.TaskNode.State]
            SELECTED: _ClassVar[BehaviorTree.TaskNode.State]
            PROJECTING: _ClassVar[BehaviorTree.TaskNode.State]
            PROJECTED: _ClassVar[BehaviorTree.TaskNode.State]
            CHECKING_FOOTPRINT: _ClassVar[BehaviorTree.TaskNode.State]
            READY: _ClassVar[BehaviorTree.TaskNode.State]
            PENDING: _ClassVar[BehaviorTree.TaskNode.State]
            RUNNING: _ClassVar[BehaviorTree.TaskNode.State]
            CANCELING: _ClassVar[BehaviorTree.TaskNode.State]
            CANCELING_EXECUTION_TIMEOUT: _ClassVar[BehaviorTree.TaskNode.State]
            CANCELED: _ClassVar[BehaviorTree.TaskNode.State]
            SUCCEEDED: _ClassVar[BehaviorTree.TaskNode.State]
            FAILED: _ClassVar[BehaviorTree.TaskNode.State]
            FOOTPRINT_CONFLICT_WAITING: _ClassVar[BehaviorTree.TaskNode.State]
        ACCEPTED: BehaviorTree.TaskNode.State
        SELECTED: BehaviorTree.TaskNode.State
        PROJECTING: BehaviorTree.TaskNode.State
        PROJECTED: BehaviorTree.TaskNode.State
        CHECKING_FOOTPRINT: BehaviorTree.TaskNode.State
        READY: BehaviorTree.TaskNode.State
        PENDING: BehaviorTree.TaskNode.State
        RUNNING: BehaviorTree.TaskNode.State
        CANCELING: BehaviorTree.TaskNode.State
        CANCELING_EXECUTION_TIMEOUT: BehaviorTree.TaskNode.State
        CANCELED: BehaviorTree.TaskNode.State
        SUCCEEDED: BehaviorTree.TaskNode.State
        FAILED: BehaviorTree.TaskNode.State
        FOOTPRINT_CONFLICT_WAITING: BehaviorTree.TaskNode.State
        STATE_FIELD_NUMBER: _ClassVar[int]
        CALL_BEHAVIOR_FIELD_NUMBER: _ClassVar[int]
        CALLED_TREE_STATE_FIELD_NUMBER: _ClassVar[int]
        state: BehaviorTree.TaskNode.State
        call_behavior: _behavior_call_pb2.BehaviorCall
        called_tree_state: BehaviorTree
        def __init__(self, state: _Optional[_Union[BehaviorTree.TaskNode.State, str]] = ..., call_behavior: _Optional[_Union[_behavior_call_pb2.BehaviorCall, _Mapping]] = ..., called_tree_state: _Optional[_Union[BehaviorTree, _Mapping]] = ...) -> None: ...
    class UserData(_message.Message):
        __slots__ = ("data_bytes", "data_any")
        class DataBytesEntry(_message.Message):
            __slots__ = ("key", "value")
            KEY_FIELD_NUMBER: _ClassVar[int]
            VALUE_FIELD_NUMBER: _ClassVar[int]
            key: str
            value: bytes
            def __init__(self, key: _Optional[str] = ..., value: _Optional[bytes] = ...) -> None: ...
        class DataAnyEntry(_message.Message):
            __slots__ = ("key", "value")
            KEY_FIELD_NUMBER: _ClassVar[int]
            VALUE_FIELD_NUMBER: _ClassVar[int]
            key: str
            value: _any_pb2.Any
            def __init__(self, key: _Optional[str] = ..., value: _Optional[_Union[_any_pb2.Any, _Mapping]] = ...) -> None: ...
        DATA_BYTES_FIELD_NUMBER: _ClassVar[int]
        DATA_ANY_FIELD_NUMBER: _ClassVar[int]
        data_bytes: _containers.ScalarMap[str, bytes]
        data_any: _containers.MessageMap[str, _any_pb2.Any]
        def __init__(self, data_bytes: _Optional[_Mapping[str, bytes]] = ..., data_any: _Optional[_Mapping[str, _any_pb2.Any]] = ...) -> None: ...
    NAME_FIELD_NUMBER: _ClassVar[int]
    ROOT_FIELD_NUMBER: _ClassVar[int]
    USER_DATA_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    RETURN_VALUE_EXPRESSION_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    BLACKBOARD_SCOPE_FIELD_NUMBER: _ClassVar[int]
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    name: str
    root: BehaviorTree.Node
    user_data: BehaviorTree.UserData
    description: _skills_pb2.Skill
    return_value_expression: str
    state: BehaviorTree.State
    blackboard_scope: str
    tree_id: str
    def __init__(self, name: _Optional[str] = ..., root: _Optional[_Union[BehaviorTree.Node, _Mapping]] = ..., user_data: _Optional[_Union[BehaviorTree.UserData, _Mapping]] = ..., description: _Optional[_Union[_skills_pb2.Skill, _Mapping]] = ..., return_value_expression: _Optional[str] = ..., state: _Optional[_Union[BehaviorTree.State, str]] = ..., blackboard_scope: _Optional[str] = ..., tree_id: _Optional[str] = ...) -> None: ...
