# Type stubs for gltf_retime (the keywords of each function are documented in its docstring).
import os
from typing import Any, Iterable, Literal, Optional, Sequence, Tuple, Union

_Path = Union[str, os.PathLike[str]]
_Rate = Union[int, float, str]
_Trim = Union[str, Tuple[Optional[float], Optional[float]]]
_Animations = Union[str, int, Sequence[Union[str, int]]]
_Distance = Union[float, str]  # scene units, or "0.5%" of the skin's size
_Bytes = Union[int, str]  # a byte count, or with K, M or G: "512M"

__version__: str

class Error(Exception):
    code: int  # the CLI's exit code: 2 usage, 3 gate, 4 input, 5 output, 1 otherwise
    path: str  # the file the problem is about; may be empty

class UsageError(Error): ...
class GateFailed(Error):
    report: Report
class InputError(Error): ...
class OutputError(Error): ...

class Report:
    @property
    def written(self) -> bool: ...
    @property
    def input(self) -> str: ...
    @property
    def output(self) -> str: ...
    @property
    def max_rotation_deviation_degrees(self) -> Optional[float]: ...
    @property
    def max_vertex_deviation(self) -> Optional[float]: ...
    @property
    def max_node_displacement(self) -> Optional[float]: ...
    @property
    def max_weight_deviation(self) -> Optional[float]: ...
    @property
    def keys_in(self) -> int: ...
    @property
    def keys_out(self) -> int: ...
    @property
    def animation_bytes_in(self) -> int: ...
    @property
    def animation_bytes_out(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...

def resample(src: _Path, dst: _Path, fps: Optional[_Rate] = None, speed: Optional[float] = None,
             duration: Optional[float] = None, trim: Optional[_Trim] = None, animations: Optional[_Animations] = None,
             max_error: Optional[float] = None, max_vertex_error: Optional[_Distance] = None, reduce: bool = False,
             quantize_rotations: Optional[Literal[16, 8]] = None, compress: Optional[Literal["meshopt", "none"]] = None,
             repair: bool = False, threads: int = 0, *, rotation_tolerance: Optional[float] = ...,
             translation_tolerance: Optional[float] = ..., scale_tolerance: Optional[float] = ...,
             weights_tolerance: Optional[float] = ..., vertex_tolerance: Optional[_Distance] = ...,
             drop_rest_channels: bool = ..., keep_trim_times: bool = ..., measure: bool = ..., max_keys: int = ...,
             allow_roots: Iterable[_Path] = ..., max_resource_bytes: _Bytes = ...,
             max_memory: _Bytes = ..., max_work: float = ..., max_weight_error: Optional[float] = ...,
             repair_times: Optional[_Rate] = ..., strict: bool = ..., in_place: bool = ...) -> Report: ...

def convert(src: _Path, dst: _Path, animations: Optional[_Animations] = None, max_error: Optional[float] = None,
            max_vertex_error: Optional[_Distance] = None, reduce: bool = False,
            quantize_rotations: Optional[Literal[16, 8]] = None, compress: Optional[Literal["meshopt", "none"]] = None,
            repair: bool = False, threads: int = 0, *, rotation_tolerance: Optional[float] = ...,
            translation_tolerance: Optional[float] = ..., scale_tolerance: Optional[float] = ...,
            weights_tolerance: Optional[float] = ..., vertex_tolerance: Optional[_Distance] = ...,
            drop_rest_channels: bool = ..., measure: bool = ..., max_keys: int = ...,
            allow_roots: Iterable[_Path] = ..., max_resource_bytes: _Bytes = ...,
            max_memory: _Bytes = ..., max_work: float = ..., max_weight_error: Optional[float] = ...,
            repair_times: Optional[_Rate] = ..., strict: bool = ..., in_place: bool = ...) -> Report: ...

def resample_bytes(data: Union[bytes, bytearray, memoryview], fps: Optional[_Rate] = None, speed: Optional[float] = None,
                   duration: Optional[float] = None, trim: Optional[_Trim] = None,
                   animations: Optional[_Animations] = None, max_error: Optional[float] = None,
                   max_vertex_error: Optional[_Distance] = None, reduce: bool = False,
                   quantize_rotations: Optional[Literal[16, 8]] = None,
                   compress: Optional[Literal["meshopt", "none"]] = None, repair: bool = False, threads: int = 0,
                   *, rotation_tolerance: Optional[float] = ..., translation_tolerance: Optional[float] = ...,
                   scale_tolerance: Optional[float] = ..., weights_tolerance: Optional[float] = ...,
                   vertex_tolerance: Optional[_Distance] = ..., drop_rest_channels: bool = ...,
                   keep_trim_times: bool = ..., measure: bool = ..., max_keys: int = ...,
                   allow_roots: Iterable[_Path] = ..., max_resource_bytes: _Bytes = ...,
                   max_memory: _Bytes = ..., max_work: float = ..., max_weight_error: Optional[float] = ...,
                   repair_times: Optional[_Rate] = ..., strict: bool = ...) -> Tuple[bytes, Report]: ...

def inspect(path: _Path, channels: bool = False, allow_roots: Optional[Iterable[_Path]] = None,
            max_resource_bytes: Optional[_Bytes] = None) -> dict[str, Any]: ...
