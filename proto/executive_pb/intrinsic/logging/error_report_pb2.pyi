from google.protobuf import any_pb2 as _any_pb2
from google.rpc import status_pb2 as _status_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class ErrorReport(_message.Message):
    __slots__ = ("description", "instructions", "data")
    class Data(_message.Message):
        __slots__ = ("items",)
        class Item(_message.Message):
            __slots__ = ("data", "status")
            DATA_FIELD_NUMBER: _ClassVar[int]
            STATUS_FIELD_NUMBER: _ClassVar[int]
            data: _any_pb2.Any
            status: _status_pb2.Status
            def __init__(self, data: _Optional[_Union[_any_pb2.Any, _Mapping]] = ..., status: _Optional[_Union[_status_pb2.Status, _Mapping]] = ...) -> None: ...
        ITEMS_FIELD_NUMBER: _ClassVar[int]
        items: _containers.RepeatedCompositeFieldContainer[ErrorReport.Data.Item]
        def __init__(self, items: _Optional[_Iterable[_Union[ErrorReport.Data.Item, _Mapping]]] = ...) -> None: ...
    class Description(_message.Message):
        __slots__ = ("human_readable_summary", "category", "status")
        class Category(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
            __slots__ = ()
            UNKNOWN: _ClassVar[ErrorReport.Description.Category]
            CATEGORY_CRITICAL: _ClassVar[ErrorReport.Description.Category]
            CATEGORY_HUMAN_INTERVENTION_REQUIRED: _ClassVar[ErrorReport.Description.Category]
            CATEGORY_AUTOMATICALLY_RECOVERABLE: _ClassVar[ErrorReport.Description.Category]
        UNKNOWN: ErrorReport.Description.Category
        CATEGORY_CRITICAL: ErrorReport.Description.Category
        CATEGORY_HUMAN_INTERVENTION_REQUIRED: ErrorReport.Description.Category
        CATEGORY_AUTOMATICALLY_RECOVERABLE: ErrorReport.Description.Category
        HUMAN_READABLE_SUMMARY_FIELD_NUMBER: _ClassVar[int]
        CATEGORY_FIELD_NUMBER: _ClassVar[int]
        STATUS_FIELD_NUMBER: _ClassVar[int]
        human_readable_summary: str
        category: ErrorReport.Description.Category
        status: _status_pb2.Status
        def __init__(self, human_readable_summary: _Optional[str] = ..., category: _Optional[_Union[ErrorReport.Description.Category, str]] = ..., status: _Optional[_Union[_status_pb2.Status, _Mapping]] = ...) -> None: ...
    class RecoveryInstructions(_message.Message):
        __slots__ = ("items",)
        class Item(_message.Message):
            __slots__ = ("human_readable",)
            HUMAN_READABLE_FIELD_NUMBER: _ClassVar[int]
            human_readable: str
            def __init__(self, human_readable: _Optional[str] = ...) -> None: ...
        ITEMS_FIELD_NUMBER: _ClassVar[int]
        items: _containers.RepeatedCompositeFieldContainer[ErrorReport.RecoveryInstructions.Item]
        def __init__(self, items: _Optional[_Iterable[_Union[ErrorReport.RecoveryInstructions.Item, _Mapping]]] = ...) -> None: ...
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    INSTRUCTIONS_FIELD_NUMBER: _ClassVar[int]
    DATA_FIELD_NUMBER: _ClassVar[int]
    description: ErrorReport.Description
    instructions: ErrorReport.RecoveryInstructions
    data: ErrorReport.Data
    def __init__(self, description: _Optional[_Union[ErrorReport.Description, _Mapping]] = ..., instructions: _Optional[_Union[ErrorReport.RecoveryInstructions, _Mapping]] = ..., data: _Optional[_Union[ErrorReport.Data, _Mapping]] = ...) -> None: ...

class ErrorReports(_message.Message):
    __slots__ = ("error_reports",)
    ERROR_REPORTS_FIELD_NUMBER: _ClassVar[int]
    error_reports: _containers.RepeatedCompositeFieldContainer[ErrorReport]
    def __init__(self, error_reports: _Optional[_Iterable[_Union[ErrorReport, _Mapping]]] = ...) -> None: ...
