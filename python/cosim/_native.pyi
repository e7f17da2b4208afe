"""Type stubs of the extension module cosim._native (python/src/lib.rs).

The public API is cosim/__init__.py; these are its building blocks. Tables
arrive as lists of (column name, values): numpy arrays for numbers, lists of
str for text.
"""

from typing import List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Values = Union[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.bool_], List[str]]
_Columns = List[Tuple[str, _Values]]
_Record = List[Tuple[str, Union[float, str, bool, None]]]

def check(path: str) -> None: ...
def scenario_json(path: str) -> str: ...
def run(
    path: Optional[str] = None,
    scenario_json: Optional[str] = None,
    report_dir: Optional[str] = None,
) -> Tuple[_Columns, _Record, Optional[str]]: ...
def per(
    geometry: str,
    x: npt.NDArray[np.float64],
    x_is_radius: bool,
    length_m: npt.NDArray[np.float64],
    length_ratio: npt.NDArray[np.float64],
    k_alpha: npt.NDArray[np.float64],
    k_beta: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]: ...
def sweep(
    path: str,
    out_dir: str,
    jobs: int = 0,
    shard: Optional[str] = None,
    traces: bool = False,
) -> Tuple[_Columns, str]: ...

def rank(
    path: str,
    radii_m: List[float],
    speeds_mps: List[float],
    usual_drive: bool,
    jobs: int,
    out_dir: str,
) -> Tuple[_Columns, str]: ...
def log(logs: List[str], spec: str, out_dir: str) -> _Columns: ...
def calibrate(calibration: str, logs: List[str], spec: str, out_dir: str) -> Tuple[_Columns, _Columns]: ...
