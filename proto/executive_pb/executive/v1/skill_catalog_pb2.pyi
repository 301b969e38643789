from executive_pb.intrinsic.skills import skills_pb2 as _skills_pb2
from google.protobuf import descriptor_pb2 as _descriptor_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class SkillDescription(_message.Message):
    __slots__ = ("id", "description", "parameter_type", "return_type", "safely_repeatable", "descriptors")
    ID_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_TYPE_FIELD_NUMBER: _ClassVar[int]
    RETURN_TYPE_FIELD_NUMBER: _ClassVar[int]
    SAFELY_REPEATABLE_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTORS_FIELD_NUMBER: _ClassVar[int]
    id: str
    description: str
    parameter_type: str
    return_type: str
    safely_repeatable: bool
    descriptors: _descriptor_pb2.FileDescriptorSet
    def __init__(self, id: _Optional[str] = ..., description: _Optional[str] = ..., parameter_type: _Optional[str] = ..., return_type: _Optional[str] = ..., safely_repeatable: _Optional[bool] = ..., descriptors: _Optional[_Union[_descriptor_pb2.FileDescriptorSet, _Mapping]] = ...) -> None: ...

class ListSkillsRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ListSkillsResponse(_message.Message):
    __slots__ = ("skills", "trees")
    SKILLS_FIELD_NUMBER: _ClassVar[int]
    TREES_FIELD_NUMBER: _ClassVar[int]
    skills: _containers.RepeatedCompositeFieldContainer[SkillDescription]
    trees: _containers.RepeatedCompositeFieldContainer[ParameterisedTree]
    def __init__(self, skills: _Optional[_Iterable[_Union[SkillDescription, _Mapping]]] = ..., trees: _Optional[_Iterable[_Union[ParameterisedTree, _Mapping]]] = ...) -> None: ...

class ParameterisedTree(_message.Message):
    __slots__ = ("operation_name", "tree_id", "description", "parameter_type", "return_type", "resource_slots")
    OPERATION_NAME_FIELD_NUMBER: _ClassVar[int]
    TREE_ID_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_TYPE_FIELD_NUMBER: _ClassVar[int]
    RETURN_TYPE_FIELD_NUMBER: _ClassVar[int]
    RESOURCE_SLOTS_FIELD_NUMBER: _ClassVar[int]
    operation_name: str
    tree_id: str
    description: _skills_pb2.Skill
    parameter_type: str
    return_type: str
    resource_slots: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, operation_name: _Optional[str] = ..., tree_id: _Optional[str] = ..., description: _Optional[_Union[_skills_pb2.Skill, _Mapping]] = ..., parameter_type: _Optional[str] = ..., return_type: _Optional[str] = ..., resource_slots: _Optional[_Iterable[str]] = ...) -> None: ...

class GetSkillRequest(_message.Message):
    __slots__ = ("id",)
    ID_FIELD_NUMBER: _ClassVar[int]
    id: str
    def __init__(self, id: _Optional[str] = ...) -> None: ...
