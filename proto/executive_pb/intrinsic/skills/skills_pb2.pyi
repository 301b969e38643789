from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import descriptor_pb2 as _descriptor_pb2
from executive_pb.intrinsic.resources import resource_handle_pb2 as _resource_handle_pb2
from executive_pb.intrinsic.skills import equipment_pb2 as _equipment_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class BehaviorTreeDescription(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ExecutionOptions(_message.Message):
    __slots__ = ("supports_cancellation",)
    SUPPORTS_CANCELLATION_FIELD_NUMBER: _ClassVar[int]
    supports_cancellation: bool
    def __init__(self, supports_cancellation: _Optional[bool] = ...) -> None: ...

class ParameterDescription(_message.Message):
    __slots__ = ("default_value", "parameter_descriptor_fileset", "parameter_message_full_name", "parameter_field_comments")
    class ParameterFieldCommentsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    DEFAULT_VALUE_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_DESCRIPTOR_FILESET_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_MESSAGE_FULL_NAME_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_FIELD_COMMENTS_FIELD_NUMBER: _ClassVar[int]
    default_value: _any_pb2.Any
    parameter_descriptor_fileset: _descriptor_pb2.FileDescriptorSet
    parameter_message_full_name: str
    parameter_field_comments: _containers.ScalarMap[str, str]
    def __init__(self, default_value: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., parameter_descriptor_fileset: _Optional[_Union[_descriptor_pb2.FileDescriptorSet, _Mapping]] = ..., parameter_message_full_name: _Optional[str] = ..., parameter_field_comments: _Optional[_Mapping[str, str]] = ...) -> None: ...

class ReturnValueDescription(_message.Message):
    __slots__ = ("descriptor_fileset", "return_value_message_full_name", "return_value_field_comments")
    class ReturnValueFieldCommentsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    DESCRIPTOR_FILESET_FIELD_NUMBER: _ClassVar[int]
    RETURN_VALUE_MESSAGE_FULL_NAME_FIELD_NUMBER: _ClassVar[int]
    RETURN_VALUE_FIELD_COMMENTS_FIELD_NUMBER: _ClassVar[int]
    descriptor_fileset: _descriptor_pb2.FileDescriptorSet
    return_value_message_full_name: str
    return_value_field_comments: _containers.ScalarMap[str, str]
    def __init__(self, descriptor_fileset: _Optional[_Union[_descriptor_pb2.FileDescriptorSet, _Mapping]] = ..., return_value_message_full_name: _Optional[str] = ..., return_value_field_comments: _Optional[_Mapping[str, str]] = ...) -> None: ...

class Skill(_message.Message):
    __slots__ = ("skill_name", "resource_selectors", "description", "parameter_description", "return_value_description", "package_name", "id", "id_version", "behavior_tree_description", "execution_options", "display_name", "sideloaded")
    class ResourceSelectorsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: _equipment_pb2.ResourceSelector
        def __init__(self, key: _Optional[str] = ..., value: _Optional[_Union[_equipment_pb2.ResourceSelector, _Mapping]] = ...) -> None: ...
    SKILL_NAME_FIELD_NUMBER: _ClassVar[int]
    RESOURCE_SELECTORS_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    RETURN_VALUE_DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    PACKAGE_NAME_FIELD_NUMBER: _ClassVar[int]
    ID_FIELD_NUMBER: _ClassVar[int]
    ID_VERSION_FIELD_NUMBER: _ClassVar[int]
    BEHAVIOR_TREE_DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    EXECUTION_OPTIONS_FIELD_NUMBER: _ClassVar[int]
    DISPLAY_NAME_FIELD_NUMBER: _ClassVar[int]
    SIDELOADED_FIELD_NUMBER: _ClassVar[int]
    skill_name: str
    resource_selectors: _containers.MessageMap[str, _equipment_pb2.ResourceSelector]
    description: str
    parameter_description: ParameterDescription
    return_value_description: ReturnValueDescription
    package_name: str
    id: str
    id_version: str
    behavior_tree_description: BehaviorTreeDescription
    execution_options: ExecutionOptions
    display_name: str
    sideloaded: bool
    def __init__(self, skill_name: _Optional[str] = ..., resource_selectors: _Optional[_Mapping[str, _equipment_pb2.ResourceSelector]] = ..., description: _Optional[str] = ..., parameter_description: _Optional[_Union[ParameterDescription, _Mapping]] = ..., return_value_description: _Optional[_Union[ReturnValueDescription, _Mapping]] = ..., package_name: _Optional[str] = ..., id: _Optional[str] = ..., id_version: _Optional[str] = ..., behavior_tree_description: _Optional[_Union[BehaviorTreeDescription, _Mapping]] = ..., execution_options: _Optional[_Union[ExecutionOptions, _Mapping]] = ..., display_name: _Optional[str] = ..., sideloaded: _Optional[bool] = ...) -> None: ...

class SkillHandle(_message.Message):
    __slots__ = ("grpc_target",)
    GRPC_TARGET_FIELD_NUMBER: _ClassVar[int]
    grpc_target: str
    def __init__(self, grpc_target: _Optional[str] = ...) -> None: ...

class SkillInstance(_message.Message):
    __slots__ = ("instance_name", "project_handle", "execute_handle", "resource_handles", "id_version")
    class ResourceHandlesEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: _resource_handle_pb2.ResourceHandle
        def __init__(self, key: _Optional[str] = ..., value: _Optional[_Union[_resource_handle_pb2.ResourceHandle, _Mapping]] = ...) -> None: ...
    INSTANCE_NAME_FIELD_NUMBER: _ClassVar[int]
    PROJECT_HANDLE_FIELD_NUMBER: _ClassVar[int]
    EXECUTE_HANDLE_FIELD_NUMBER: _ClassVar[int]
    RESOURCE_HANDLES_FIELD_NUMBER: _ClassVar[int]
    ID_VERSION_FIELD_NUMBER: _ClassVar[int]
    instance_name: str
    project_handle: SkillHandle
    execute_handle: SkillHandle
    resource_handles: _containers.MessageMap[str, _resource_handle_pb2.ResourceHandle]
    id_version: str
    def __init__(self, instance_name: _Optional[str] = ..., project_handle: _Optional[_Union[SkillHandle, _Mapping]] = ..., execute_handle: _Optional[_Union[SkillHandle, _Mapping]] = ..., resource_handles: _Optional[_Mapping[str, _resource_handle_pb2.ResourceHandle]] = ..., id_version: _Optional[str] = ...) -> None: ...
