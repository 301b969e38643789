from google.longrunning import operations_pb2 as _operations_pb2
from google.protobuf import any_pb2 as _any_pb2
from google.protobuf import empty_pb2 as _empty_pb2
from executive_pb.intrinsic.logging import context_pb2 as _context_pb2
from executive_pb.intrinsic.skills import footprint_pb2 as _footprint_pb2
from executive_pb.intrinsic.skills import skills_pb2 as _skills_pb2
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class ExecuteRequest(_message.Message):
    __slots__ = ("footprint", "internal_data", "instance", "context", "world_id", "parameters")
    FOOTPRINT_FIELD_NUMBER: _ClassVar[int]
    INTERNAL_DATA_FIELD_NUMBER: _ClassVar[int]
    INSTANCE_FIELD_NUMBER: _ClassVar[int]
    CONTEXT_FIELD_NUMBER: _ClassVar[int]
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    PARAMETERS_FIELD_NUMBER: _ClassVar[int]
    footprint: _footprint_pb2.Footprint
    internal_data: bytes
    instance: _skills_pb2.SkillInstance
    context: _context_pb2.Context
    world_id: str
    parameters: _any_pb2.Any
    def __init__(self, footprint: _Optional[_Union[_footprint_pb2.Footprint, _Mapping]] = ..., internal_data: _Optional[bytes] = ..., instance: _Optional[_Union[_skills_pb2.SkillInstance, _Mapping]] = ..., context: _Optional[_Union[_context_pb2.Context, _Mapping]] = ..., world_id: _Optional[str] = ..., parameters: _Optional[_Union[_any_pb2.Any, _Mapping]] = ...) -> None: ...

class ExecuteResult(_message.Message):
    __slots__ = ("result",)
    RESULT_FIELD_NUMBER: _ClassVar[int]
    result: _any_pb2.Any
    def __init__(self, result: _Optional[_Union[_any_pb2.Any, _Mapping]] = ...) -> None: ...

class PreviewRequest(_message.Message):
    __slots__ = ("parameters", "footprint", "internal_data", "world_id", "instance", "context")
    PARAMETERS_FIELD_NUMBER: _ClassVar[int]
    FOOTPRINT_FIELD_NUMBER: _ClassVar[int]
    INTERNAL_DATA_FIELD_NUMBER: _ClassVar[int]
    WORLD_ID_FIELD_NUMBER: _ClassVar[int]
    INSTANCE_FIELD_NUMBER: _ClassVar[int]
    CONTEXT_FIELD_NUMBER: _ClassVar[int]
    parameters: _any_pb2.Any
    footprint: _footprint_pb2.Footprint
    internal_data: bytes
    world_id: str
    instance: _skills_pb2.SkillInstance
    context: _context_pb2.Context
    def __init__(self, parameters: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., footprint: _Optional[_Union[_footprint_pb2.Footprint, _Mapping]] = ..., internal_data: _Optional[bytes] = ..., world_id: _Optional[str] = ..., instance: _Optional[_Union[_skills_pb2.SkillInstance, _Mapping]] = ..., context: _Optional[_Union[_context_pb2.Context, _Mapping]] = ...) -> None: ...

class PreviewResult(_message.Message):
    __slots__ = ("result",)
    RESULT_FIELD_NUMBER: _ClassVar[int]
    result: _any_pb2.Any
    def __init__(self, result: _Optional[_Union[_any_pb2.Any, _Mapping]] = ...) -> None: ...

class SkillInformationResult(_message.Message):
    __slots__ = ("skill",)
    SKILL_FIELD_NUMBER: _ClassVar[int]
    skill: _skills_pb2.Skill
    def __init__(self, skill: _Optional[_Union[_skills_pb2.Skill, _Mapping]] = ...) -> None: ...
