import datetime

from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import duration_pb2 as _duration_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class BehaviorCall(_message.Message):
    __slots__ = ("skill_id", "instance_name", "parameters", "assignments", "resources", "return_value_name", "skill_execution_options", "resources_current")
    class ParameterAssignment(_message.Message):
        __slots__ = ("parameter_path", "cel_expression")
        PARAMETER_PATH_FIELD_NUMBER: _ClassVar[int]
        CEL_EXPRESSION_FIELD_NUMBER: _ClassVar[int]
        parameter_path: str
        cel_expression: str
        def __init__(self, parameter_path: _Optional[str] = ..., cel_expression: _Optional[str] = ...) -> None: ...
    class ResourceSpecification(_message.Message):
        __slots__ = ("handle", "reference")
        HANDLE_FIELD_NUMBER: _ClassVar[int]
        REFERENCE_FIELD_NUMBER: _ClassVar[int]
        handle: str
        reference: str
        def __init__(self, handle: _Optional[str] = ..., reference: _Optional[str] = ...) -> None: ...
    class SkillExecutionOptions(_message.Message):
        __slots__ = ("project_timeout", "execute_timeout", "conflict_handling_mode")
        class ConflictHandlingMode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            CONFLICT_HANDLING_MODE_UNSPECIFIED: _ClassVar[BehaviorCall.SkillExecutionOptions.ConflictHandlingMode]
            FAIL: _ClassVar[BehaviorCall.SkillExecutionOptions.ConflictHandlingMode]
            WAIT: _ClassVar[BehaviorCall.SkillExecutionOptions.ConflictHandlingMode]
        CONFLICT_HANDLING_MODE_UNSPECIFIED: BehaviorCall.SkillExecutionOptions.ConflictHandlingMode
        FAIL: BehaviorCall.SkillExecutionOptions.ConflictHandlingMode
        WAIT: BehaviorCall.SkillExecutionOptions.ConflictHandlingMode
        PROJECT_TIMEOUT_FIELD_NUMBER: _ClassVar[int]
        EXECUTE_TIMEOUT_FIELD_NUMBER: _ClassVar[int]
        CONFLICT_HANDLING_MODE_FIELD_NUMBER: _ClassVar[int]
        project_timeout: _duration_pb2.Duration
        execute_timeout: _duration_pb2.Duration
        conflict_handling_mode: BehaviorCall.SkillExecutionOptions.ConflictHandlingMode
        def __init__(self, project_timeout: _Optional[_Union[datetime.timedelta, _duration_pb2.Duration, _Mapping]] = ..., execute_timeout: _Optional[_Union[datetime.timedelta, _duration_pb2.Duration, _Mapping]] = ..., conflict_handling_mode: _Optional[_Union[BehaviorCall.SkillExecutionOptions.ConflictHandlingMode, str]] = ...) -> None: ...
    class ResourcesEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: BehaviorCall.ResourceSpecification
        def __init__(self, key: _Optional[str] = ..., value: _Optional[_Union[BehaviorCall.ResourceSpecification, _Mapping]] = ...) -> None: ...
    class ResourcesCurrentEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    SKILL_ID_FIELD_NUMBER: _ClassVar[int]
    INSTANCE_NAME_FIELD_NUMBER: _ClassVar[int]
    PARAMETERS_FIELD_NUMBER: _ClassVar[int]
    ASSIGNMENTS_FIELD_NUMBER: _ClassVar[int]
    RESOURCES_FIELD_NUMBER: _ClassVar[int]
    RETURN_VALUE_NAME_FIELD_NUMBER: _ClassVar[int]
    SKILL_EXECUTION_OPTIONS_FIELD_NUMBER: _ClassVar[int]
    RESOURCES_CURRENT_FIELD_NUMBER: _ClassVar[int]
    skill_id: str
    instance_name: str
    parameters: _any_pb2.Any
    assignments: _containers.RepeatedCompositeFieldContainer[BehaviorCall.ParameterAssignment]
    resources: _containers.MessageMap[str, BehaviorCall.ResourceSpecification]
    return_value_name: str
    skill_execution_options: BehaviorCall.SkillExecutionOptions
    resources_current: _containers.ScalarMap[str, str]
    def __init__(self, skill_id: _Optional[str] = ..., instance_name: _Optional[str] = ..., parameters: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., assignments: _Optional[_Iterable[_Union[BehaviorCall.ParameterAssignment, _Mapping]]] = ..., resources: _Optional[_Mapping[str, BehaviorCall.ResourceSpecification]] = ..., return_value_name: _Optional[str] = ..., skill_execution_options: _Optional[_Union[BehaviorCall.SkillExecutionOptions, _Mapping]] = ..., resources_current: _Optional[_Mapping[str, str]] = ...) -> None: ...
