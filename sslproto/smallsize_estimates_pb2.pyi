from sslproto import ssl_gc_common_pb2 as _ssl_gc_common_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class RobotHeadingEstimate(_message.Message):
    __slots__ = ("robot_id", "true_heading", "believed_heading", "estimator")
    ROBOT_ID_FIELD_NUMBER: _ClassVar[int]
    TRUE_HEADING_FIELD_NUMBER: _ClassVar[int]
    BELIEVED_HEADING_FIELD_NUMBER: _ClassVar[int]
    ESTIMATOR_FIELD_NUMBER: _ClassVar[int]
    robot_id: _ssl_gc_common_pb2.RobotId
    true_heading: float
    believed_heading: float
    estimator: str
    def __init__(self, robot_id: _Optional[_Union[_ssl_gc_common_pb2.RobotId, _Mapping]] = ..., true_heading: _Optional[float] = ..., believed_heading: _Optional[float] = ..., estimator: _Optional[str] = ...) -> None: ...

class HeadingEstimates(_message.Message):
    __slots__ = ("frame_number", "t_capture", "robots")
    FRAME_NUMBER_FIELD_NUMBER: _ClassVar[int]
    T_CAPTURE_FIELD_NUMBER: _ClassVar[int]
    ROBOTS_FIELD_NUMBER: _ClassVar[int]
    frame_number: int
    t_capture: float
    robots: _containers.RepeatedCompositeFieldContainer[RobotHeadingEstimate]
    def __init__(self, frame_number: _Optional[int] = ..., t_capture: _Optional[float] = ..., robots: _Optional[_Iterable[_Union[RobotHeadingEstimate, _Mapping]]] = ...) -> None: ...
