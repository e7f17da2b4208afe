"""cosim from Python: the kinematic slip model of Gutiérrez, Apostolopoulos &
Gordillo (Autonomous Robots 23, 2007) against rapier2d rigid-body physics.

A thin layer over the cosim Rust crate, the same code as the ``cosim``
command line: every number here is the number the command line writes to
its CSV files (rounded, as there, to 1e-9 in the column's unit). Units are
in the column names: ``_m``, ``_deg``, ``_mps``, ``_n``, ``_s``.

    >>> import cosim
    >>> r = cosim.run("scenarios/mine_turn.ron")
    >>> r.trace[["t_s", "x_m", "y_m", "alpha_deg"]]      # trace.csv
    >>> r.summary["per_measured"]                        # summary.csv
    >>> cosim.per("explicit", radius_m=np.arange(2, 20, 0.5), length_m=2,
    ...           k_alpha=0.6619, k_beta=0.1662)

Long calls (``run``, ``sweep``) release the GIL, and Ctrl-C (a notebook's
"interrupt kernel") stops them within about 50 ms of simulated work —
``sweep`` after the chunk of runs in progress — raising ``KeyboardInterrupt``
with nothing written.

Tables are pandas DataFrames when pandas is installed, else dicts of numpy
arrays (column name → array): numbers are float64 (``run`` in runs.csv is
int64), the wheel ``*_surface`` columns and the text columns of runs.csv
are ``str``; an empty CSV cell is NaN.
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from . import _native
from ._errors import CosimError, InputError, RunError, ScenarioError

__all__ = [
    "rank",
    "log",
    "calibrate",
    "run",
    "Run",
    "check",
    "load_scenario",
    "per",
    "sweep",
    "CosimError",
    "ScenarioError",
    "InputError",
    "RunError",
    "__version__",
]

__version__: str = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]
#: A table: a pandas DataFrame, or a dict of numpy arrays without pandas.
Table = Any


def _pandas():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def _table(columns) -> Table:
    """A DataFrame (or dict of numpy arrays) of ``[(name, values)]`` from
    the extension: numbers arrive as numpy arrays, text as lists. A repeated
    name gets ``.1``, ``.2``, … as ``pandas.read_csv`` gives it (runs.csv
    has a ``tyre`` axis and the summary's ``tyre``, say)."""
    seen: Dict[str, int] = {}
    named = {}
    for name, values in columns:
        n = seen.get(name, 0)
        seen[name] = n + 1
        named[name if n == 0 else f"{name}.{n}"] = values
    pd = _pandas()
    if pd is not None:
        return pd.DataFrame(named)
    return {
        name: values if isinstance(values, np.ndarray) else np.asarray(values, dtype=str)
        for name, values in named.items()
    }


def _json_default(x: Any) -> Any:
    # numpy scalars and arrays inside a scenario dict
    if hasattr(x, "tolist"):
        return x.tolist()
    raise TypeError(f"{type(x).__name__} is not a scenario value")


class Run:
    """A simulated and analysed scenario: what ``cosim run`` writes.

    Attributes:
        trace: trace.csv, one row per output sample: ``t_s`` (s), ``x_m``,
            ``y_m`` (m, rear-axle midpoint), ``theta_deg``, ``theta1_deg``,
            ``v_mps`` (m/s), ``gamma_deg``, ``gamma_rate_degps``,
            ``alpha_deg``, ``beta_deg``, ``yaw_rate_degps``, ``radius_m``,
            ``curvature_1pm`` (1/m), ``lat_accel_mps2`` (m/s²),
            ``drive_force_n`` (N), ``mu_front``, ``mu_rear``; per wheel
            (``fl, fr, rl, rr``) ``_slip_deg, _steer_deg, _fz_n, _mu, _fy_n,
            _fx_n, _surface`` (patch name, str); per model (``replay``,
            ``ideal``, ``percentage``) ``_x_m, _y_m, _theta_deg, _error_m``.
            A DataFrame, or a dict of numpy arrays without pandas.
        summary: summary.csv as a dict: ``scenario``, ``geometry``,
            ``tyre`` (str), ``k_fitted`` (bool), every other value a float in
            its column's unit (``per_*`` are fractions), ``None`` where the
            CSV cell is empty (a PER that is undefined, say).
        report_dir: the result folder written (trace.csv, summary.csv,
            report.md, SVG plots), or ``None`` if none was asked for.
    """

    __slots__ = ("trace", "summary", "report_dir")

    def __init__(self, trace: Table, summary: Dict[str, Any], report_dir: Optional[str]):
        self.trace = trace
        self.summary = summary
        self.report_dir = report_dir

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<cosim.Run {s['scenario']}: {s['geometry']}, {s['duration_s']} s, "
            f"{len(self.trace['t_s'])} samples, per_measured={s['per_measured']}>"
        )


def run(scenario: Union[PathLike, Mapping[str, Any]], *, report_dir: Optional[PathLike] = None) -> Run:
    """Simulates a scenario, replays its measured slip through the paper's
    model and compares, as ``cosim run`` does.

    Args:
        scenario: a RON scenario file, or a scenario as a dict with the
            file's fields (``load_scenario`` gives one to edit; enum values
            as ``{"Radius": 15.0}``, ``{"Articulated": {"l1_m": 1.8,
            "l2_m": 1.8}}``, ``"All"``).
        report_dir: if given, also writes the result folder
            ``report_dir/<name>/`` (trace.csv, summary.csv, report.md, plots).

    Raises:
        ScenarioError: the scenario is malformed or out of range.
        RunError: the physics diverged, or the model is singular on the trace.
        KeyboardInterrupt: Ctrl-C during the run; nothing is written.
    """
    report = None if report_dir is None else os.fspath(report_dir)
    if isinstance(scenario, Mapping):
        try:
            text = json.dumps(scenario, allow_nan=False, default=_json_default)
        except (ValueError, TypeError) as e:
            raise ScenarioError(
                f"not a scenario value: {e} (numbers must be finite)", "<scenario dict>"
            ) from None
        columns, summary, folder = _native.run(scenario_json=text, report_dir=report)
    else:
        columns, summary, folder = _native.run(path=os.fspath(scenario), report_dir=report)
    return Run(_table(columns), dict(summary), folder)


def check(path: PathLike) -> None:
    """Parses and range-checks a scenario file, as ``cosim check`` does.

    Raises:
        ScenarioError: with ``.file``, ``.line``, ``.col``, ``.field`` and
            ``.valid_range`` of the first violation.
    """
    _native.check(os.fspath(path))


def load_scenario(path: PathLike) -> Dict[str, Any]:
    """A checked scenario file as a dict of its fields (defaults filled in,
    in the file's units: metres, seconds, degrees), to edit and pass to
    :func:`run`."""
    return json.loads(_native.scenario_json(os.fspath(path)))


def per(
    geometry: str,
    *,
    radius_m: Any = None,
    steering_deg: Any = None,
    length_m: Any = 2.0,
    k_alpha: Any,
    k_beta: Any,
    length_ratio: Any = 1.0,
) -> np.ndarray:
    """The paper's analytic Positioning Error Ratio, eq. (7)–(9),
    PER = 1 − R_slip / R_ideal with α = k_α γ and β = k_β γ, as ``cosim per``.

    Every numeric argument is a number or an array; they are broadcast
    together (numpy rules) and the result has the broadcast shape.

    Args:
        geometry: ``"ackermann"``, ``"articulated"`` or ``"explicit"``
            (or ``"AS"``, ``"RS"``, ``"ES"``).
        radius_m: ideal turning radius of the rear-axle midpoint (m); or
        steering_deg: the steering angle γ (deg) instead.
        length_m: vehicle length L, front axle to rear axle (m), default 2.
        k_alpha: k_α = α/γ, a fraction (0.6619 for 66.19 %).
        k_beta: k_β = β/γ, a fraction.
        length_ratio: r = l₁/l₂ of the articulated vehicle, default 1.

    Returns:
        PER (a fraction; float64), NaN where it is undefined (γ = 0, a
        straight slip path, an unreachable radius).

    Raises:
        InputError: an unknown geometry, or neither or both of
            ``radius_m`` and ``steering_deg``.
    """
    if (radius_m is None) == (steering_deg is None):
        raise InputError("per: give radius_m or steering_deg (one of them)")
    x = radius_m if radius_m is not None else steering_deg
    arrays = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (x, length_m, length_ratio, k_alpha, k_beta))
    )
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a.ravel()) for a in arrays]
    out = _native.per(geometry, flat[0], radius_m is not None, *flat[1:])
    return out.reshape(shape)


def rank(
    path: PathLike,
    *,
    radius_m: Any,
    speed_mps: Any,
    drive: str = "same",
    jobs: int = 0,
    out_dir: Optional[PathLike] = None,
) -> Table:
    """Ranks the three steering geometries for the scenario's vehicle, as
    ``cosim rank``: the vehicle rebuilt as AS, RS and ES by one matching
    rule (same mass, yaw inertia, CG fraction, tyres, track, wheelbase;
    terrain patches dropped) and driven on steady turns over every radius ×
    speed. Returns ranking.csv: ``geometry`` (str), ``radius_m`` (m),
    ``speed_mps`` (m/s), ``lat_accel_mps2`` (m/s²), ``alpha_deg``,
    ``beta_deg`` (deg), ``per``, ``dead_reckoning_error_per_100m_m`` (m per
    100 m travelled), ``steering_deg`` (deg), ``note`` (str: why a run
    could not be made, e.g. a radius beyond the steering lock); float64
    columns with NaN for an empty cell.

    Args:
        path: the scenario file (RON) whose vehicle and ground are ranked.
        radius_m: path radii (m), positive; a number or a sequence.
        speed_mps: speeds (m/s), positive; a number or a sequence.
        drive: ``"same"`` (the scenario's drive layout for all three) or
            ``"usual"`` (AS rear, RS and ES all-wheel).
        jobs: worker threads, 0 for all cores.
        out_dir: where ``rank_<name>/`` (ranking.csv, report.md) is
            written; default a temporary folder, removed afterwards.
    """
    if drive not in ("same", "usual"):
        raise InputError(f"rank: drive must be 'same' or 'usual', got {drive!r}")
    radii = [float(x) for x in np.atleast_1d(np.asarray(radius_m, dtype=np.float64))]
    speeds = [float(x) for x in np.atleast_1d(np.asarray(speed_mps, dtype=np.float64))]
    if out_dir is not None:
        columns, _dir = _native.rank(os.fspath(path), radii, speeds, drive == "usual", jobs, os.fspath(out_dir))
        return _table(columns)
    with tempfile.TemporaryDirectory(prefix="cosim-rank-") as tmp:
        columns, _dir = _native.rank(os.fspath(path), radii, speeds, drive == "usual", jobs, tmp)
        return _table(columns)


def log(logs, *, spec: PathLike, out_dir: Optional[PathLike] = None) -> Table:
    """Measured logs through the same analysis as a simulated run, as
    ``cosim log``: V, γ, α, β estimated from each log's pose, the steady
    part detected. Returns log_summary.csv, one row per log (``log`` and
    ``geometry`` str, the rest float64 in the units their names give).

    Args:
        logs: a log file (CSV) or a sequence of them.
        spec: the log spec (RON): columns, units, time format, vehicle.
        out_dir: where each log's folder and log_summary.csv are written;
            default a temporary folder, removed afterwards.

    Raises:
        ScenarioError: the spec is bad (with its line and column).
        CosimError: a log is bad (its message names the file and row).
    """
    paths = [os.fspath(logs)] if isinstance(logs, (str, os.PathLike)) else [os.fspath(p) for p in logs]
    if out_dir is not None:
        return _table(_native.log(paths, os.fspath(spec), os.fspath(out_dir)))
    with tempfile.TemporaryDirectory(prefix="cosim-log-") as tmp:
        return _table(_native.log(paths, os.fspath(spec), tmp))


def calibrate(calibration: PathLike, *, logs, spec: PathLike, out_dir: PathLike) -> Dict[str, Table]:
    """Fits the free fields of a calibration file to measured logs, as
    ``cosim calibrate`` (Nelder–Mead over runs of the scenario driven by each
    log's commands; uncertainties from the Jacobian). Writes ``out_dir``
    (calibrated.ron, calibrated_spec.ron, fit.csv, parameters.csv,
    report.md) and returns ``{"parameters": …, "fit": …}``: parameters.csv
    (``field`` str, ``value``, ``std_error``, ``min``, ``max`` in the
    field's own unit) and fit.csv (one row per log). A fit runs the
    simulator many times: minutes, not seconds.
    """
    paths = [os.fspath(logs)] if isinstance(logs, (str, os.PathLike)) else [os.fspath(p) for p in logs]
    parameters, fit = _native.calibrate(os.fspath(calibration), paths, os.fspath(spec), os.fspath(out_dir))
    return {"parameters": _table(parameters), "fit": _table(fit)}


def sweep(
    path: PathLike,
    *,
    jobs: int = 0,
    out_dir: Optional[PathLike] = None,
    shard: Optional[str] = None,
    traces: bool = False,
) -> Table:
    """Runs a parameter sweep, as ``cosim sweep``, and returns its runs.csv:
    one row per run, ``run`` (int64), the axis values, ``status`` (``ok``,
    ``invalid: …``, ``diverged: …``), then the summary.csv columns. Each
    column is typed as ``pandas.read_csv`` types it (int64, float64 with NaN
    for an empty cell, bool, else str), and a name used twice (an axis named
    like a summary column) is ``name.1`` the second time.

    Args:
        path: the sweep file (RON).
        jobs: worker threads, 0 for all cores.
        out_dir: folder for ``<sweep>/runs.csv`` (and ``runs/`` with
            ``traces``); default a temporary folder, removed afterwards.
        shard: ``"I/N"`` to run one shard only.
        traces: also write each run's result folder (needs ``out_dir``).

    Raises:
        ScenarioError: the sweep file or its base scenario is bad.
        KeyboardInterrupt: Ctrl-C; the sweep stops after the chunk of runs
            in progress (threads × 32 runs) and writes no runs.csv.
    """
    if out_dir is not None:
        columns, _file = _native.sweep(os.fspath(path), os.fspath(out_dir), jobs, shard, traces)
        return _table(columns)
    if traces:
        raise InputError("sweep: traces=True needs an out_dir to write the runs' folders into")
    with tempfile.TemporaryDirectory(prefix="cosim-sweep-") as tmp:
        columns, _file = _native.sweep(os.fspath(path), tmp, jobs, shard, False)
        return _table(columns)
