from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class SkillErrorInfo(_message.Message):
    __slots__ = ("error_type",)
    class ErrorType(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        ERROR_TYPE_UNKNOWN: _ClassVar[SkillErrorInfo.ErrorType]
        ERROR_TYPE_GRPC: _ClassVar[SkillErrorInfo.ErrorType]
        ERROR_TYPE_SKILL: _ClassVar[SkillErrorInfo.ErrorType]
    ERROR_TYPE_UNKNOWN: SkillErrorInfo.ErrorType
    ERROR_TYPE_GRPC: SkillErrorInfo.ErrorType
    ERROR_TYPE_SKILL: SkillErrorInfo.ErrorType
    ERROR_TYPE_FIELD_NUMBER: _ClassVar[int]
    error_type: SkillErrorInfo.ErrorType
    def __init__(self, error_type: _Optional[_Union[SkillErrorInfo.ErrorType, str]] = ...) -> None: ...
