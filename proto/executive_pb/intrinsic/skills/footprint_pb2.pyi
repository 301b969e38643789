from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class Footprint(_message.Message):
    __slots__ = ("lock_the_universe", "skip_missing_permissions", "resource_reservation")
    LOCK_THE_UNIVERSE_FIELD_NUMBER: _ClassVar[int]
    SKIP_MISSING_PERMISSIONS_FIELD_NUMBER: _ClassVar[int]
    RESOURCE_RESERVATION_FIELD_NUMBER: _ClassVar[int]
    lock_the_universe: bool
    skip_missing_permissions: bool
    resource_reservation: _containers.RepeatedCompositeFieldContainer[ResourceReservation]
    def __init__(self, lock_the_universe: _Optional[bool] = ..., skip_missing_permissions: _Optional[bool] = ..., resource_reservation: _Optional[_Iterable[_Union[ResourceReservation, _Mapping]]] = ...) -> None: ...

class ResourceReservation(_message.Message):
    __slots__ = ("type", "name")
    class SharingType(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        UNSPECIFIED: _ClassVar[ResourceReservation.SharingType]
        WRITE: _ClassVar[ResourceReservation.SharingType]
        READ: _ClassVar[ResourceReservation.SharingType]
        WRITE_EXCLUSIVE_READ_NONEXCLUSIVE: _ClassVar[ResourceReservation.SharingType]
        WRITE_NONEXCLUSIVE: _ClassVar[ResourceReservation.SharingType]
    UNSPECIFIED: ResourceReservation.SharingType
    WRITE: ResourceReservation.SharingType
    READ: ResourceReservation.SharingType
    WRITE_EXCLUSIVE_READ_NONEXCLUSIVE: ResourceReservation.SharingType
    WRITE_NONEXCLUSIVE: ResourceReservation.SharingType
    TYPE_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    type: ResourceReservation.SharingType
    name: str
    def __init__(self, type: _Optional[_Union[ResourceReservation.SharingType, str]] = ..., name: _Optional[str] = ...) -> None: ...
