"""The Python package against the command line: the same numbers as its
CSV files, its error locations, the documented dtypes and units, and
Ctrl-C during a long run."""

from __future__ import annotations

import io
import math
import os
import re
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest

import cosim

from conftest import SCENARIOS


def read_csv(path_or_text) -> pd.DataFrame:
    """A CSV of cosim's as pandas reads it: an empty cell is NaN, nothing
    else is (a patch may be named "NA"). pandas >= 3 parses numbers exactly
    (round trip), which the exact comparisons below rely on."""
    src = io.StringIO(path_or_text) if isinstance(path_or_text, str) else path_or_text
    return pd.read_csv(src, keep_default_na=False, na_values=[""])


@pytest.fixture(scope="module")
def mine_turn() -> cosim.Run:
    return cosim.run(SCENARIOS / "mine_turn.ron")


# --- cosim.run equals `cosim run` -------------------------------------------


def test_trace_equals_the_cli_trace_csv(mine_turn, mine_turn_cli):
    """Every column of trace.csv, in order, with the same values: both are
    the cells of the crate's trace_csv table (1e-9 in the column's unit)."""
    cli = read_csv(mine_turn_cli / "trace.csv")
    py = mine_turn.trace
    assert list(py.columns) == list(cli.columns)
    assert len(py) == len(cli) == 3001
    for name in cli.columns:
        if name.endswith("_surface"):
            assert list(py[name]) == list(cli[name]), name
        else:
            a, b = py[name].to_numpy(), cli[name].to_numpy(dtype=np.float64)
            assert np.array_equal(a, b, equal_nan=True), name


def test_summary_equals_the_cli_summary_csv(mine_turn, mine_turn_cli):
    cli = read_csv(mine_turn_cli / "summary.csv").iloc[0].to_dict()
    assert list(mine_turn.summary) == list(cli)
    for key, value in cli.items():
        got = mine_turn.summary[key]
        if isinstance(got, str):
            assert got == value, key
        elif isinstance(got, bool):
            assert got == bool(value), key
        elif got is None:
            assert isinstance(value, float) and math.isnan(value), key
        else:
            assert got == value, key


def test_trace_dtypes_and_units(mine_turn):
    t = mine_turn.trace
    surface = [c for c in t.columns if c.endswith("_surface")]
    assert surface == ["fl_surface", "fr_surface", "rl_surface", "rr_surface"]
    for c in t.columns:
        if c in surface:
            assert set(t[c]) <= {"ground", "gravel", "mud"}, c
        else:
            assert t[c].dtype == np.float64, c
    # seconds: one row per output_interval_s = 0.02 s, from 0 to 60 s
    assert np.allclose(np.diff(t["t_s"]), 0.02) and t["t_s"].iloc[-1] == 60.0
    # metres: the R = 15 m circle about the origin
    r = np.hypot(t["x_m"], t["y_m"])
    assert 14.0 < r.min() and r.max() < 16.0
    # m/s: 4 m/s commanded; degrees: γ ≈ 13.8° steady, headings in (-180, 180]
    assert abs(t["v_mps"].iloc[-1] - 4.0) < 0.01
    assert 13.0 < t["gamma_deg"].iloc[-1] < 14.5
    assert t["theta_deg"].abs().max() <= 180.0
    # newtons: the wheel loads of a 46 t vehicle
    total_fz = t[["fl_fz_n", "fr_fz_n", "rl_fz_n", "rr_fz_n"]].sum(axis=1)
    assert np.allclose(total_fz, 46000 * 9.81, rtol=1e-3)


def test_summary_types(mine_turn):
    s = mine_turn.summary
    assert (s["scenario"], s["geometry"], s["tyre"]) == ("mine_turn", "articulated", "fiala")
    assert s["k_fitted"] is True
    assert isinstance(s["per_measured"], float) and abs(s["per_measured"]) < 0.1
    assert s["duration_s"] == 60.0


def test_without_pandas_tables_are_dicts_of_numpy_arrays(monkeypatch):
    monkeypatch.setattr(cosim, "_pandas", lambda: None)
    scenario = cosim.load_scenario(SCENARIOS / "paper_turn_ackermann.ron")
    scenario["duration_s"] = 1.0
    r = cosim.run(scenario)
    assert isinstance(r.trace, dict)
    assert r.trace["t_s"].dtype == np.float64 and r.trace["t_s"].shape == (101,)
    assert r.trace["fl_surface"].dtype.kind == "U" and r.trace["fl_surface"][0] == "ground"


def test_a_dict_runs_like_its_file():
    path = SCENARIOS / "paper_turn_explicit.ron"
    scenario = cosim.load_scenario(path)
    assert scenario["vehicle"]["geometry"] == {"Explicit": {"wheelbase_m": 2.0}}
    assert scenario["output_interval_s"] == 0.01  # a default, filled in
    assert cosim.run(scenario).summary == cosim.run(path).summary


def test_report_dir_is_the_cli_folder(tmp_path, mine_turn_cli):
    r = cosim.run(SCENARIOS / "mine_turn.ron", report_dir=tmp_path)
    assert r.report_dir == str(tmp_path / "mine_turn")
    for f in ("trace.csv", "summary.csv"):
        assert (tmp_path / "mine_turn" / f).read_bytes() == (mine_turn_cli / f).read_bytes(), f
    for f in ("report.md", "paths.svg", "slip.svg", "errors.svg", "k.svg"):
        assert (tmp_path / "mine_turn" / f).is_file(), f


# --- errors ------------------------------------------------------------------


def bad_copy(tmp_path, old: str, new: str):
    text = (SCENARIOS / "mine_turn.ron").read_text()
    assert old in text
    path = tmp_path / "bad.ron"
    path.write_text(text.replace(old, new, 1))
    return path


def line_of(text: str) -> int:
    """The 1-based line of mine_turn.ron on which `text` first stands."""
    whole = (SCENARIOS / "mine_turn.ron").read_text()
    return whole[: whole.index(text)].count("\n") + 1


def cli_location(cli, path):
    """FILE, LINE, COL, message of `cosim check` (exit 2)."""
    p = cli("check", path, check=False)
    assert p.returncode == 2, p.stderr
    m = re.search(r"(\S+):(\d+):(\d+): (.*)", p.stderr)
    return m.group(1), int(m.group(2)), int(m.group(3)), m.group(4)


def test_check_raises_a_located_scenario_error(tmp_path, cli):
    path = bad_copy(tmp_path, "mu: 0.2,", "mu: 0.0,")
    with pytest.raises(cosim.ScenarioError) as info:
        cosim.check(path)
    e = info.value
    assert isinstance(e, ValueError)
    assert (e.file, e.line, e.col, e.message) == cli_location(cli, path)
    assert (e.line, e.col) == (line_of("mu: 0.2,"), 27)
    assert e.field == "terrain.patches[1].mu"
    assert e.valid_range == "(0, 2]"
    assert str(e) == f"{path}:{e.line}:27: terrain.patches[1].mu = 0 is outside its valid range (0, 2]"


def test_valid_range_with_its_unit(tmp_path, cli):
    path = bad_copy(tmp_path, "mass_kg: 20000.0", "mass_kg: -1.0")
    with pytest.raises(cosim.ScenarioError) as info:
        cosim.run(path)
    e = info.value
    assert (e.file, e.line, e.col, e.message) == cli_location(cli, path)
    assert e.field == "vehicle.rear_frame.mass_kg"
    assert e.valid_range == "(0, 1000000] kg"


def test_a_syntax_error_has_a_line_and_column_but_no_field(tmp_path, cli):
    path = bad_copy(tmp_path, "track_m: 2.4,", "track_m: 2.4.5,")
    with pytest.raises(cosim.ScenarioError) as info:
        cosim.check(path)
    e = info.value
    assert (e.file, e.line, e.col, e.message) == cli_location(cli, path)
    assert e.line == line_of("track_m: 2.4,") and e.field is None and e.valid_range is None


def test_a_bad_dict_names_the_field():
    scenario = cosim.load_scenario(SCENARIOS / "mine_turn.ron")
    scenario["terrain"]["patches"][1]["mu"] = 5.0
    with pytest.raises(cosim.ScenarioError) as info:
        cosim.run(scenario)
    e = info.value
    assert (e.file, e.line, e.col) == ("<scenario dict>", None, None)
    assert (e.field, e.valid_range) == ("terrain.patches[1].mu", "(0, 2]")
    scenario["terrain"]["patches"][1]["mu"] = float("nan")
    with pytest.raises(cosim.ScenarioError, match="finite"):
        cosim.run(scenario)
    del scenario["terrain"]["patches"][1]["mu"]
    scenario["vehicle"]["axles"] = 6
    with pytest.raises(cosim.ScenarioError, match="unknown field `axles`"):
        cosim.run(scenario)


# --- per ---------------------------------------------------------------------


def cli_per(cli, *args) -> pd.DataFrame:
    return read_csv(cli("per", *args).stdout)


@pytest.mark.parametrize("geometry", ["ackermann", "articulated", "explicit"])
def test_per_equals_cosim_per(cli, geometry):
    t = cli_per(cli, "--geometry", geometry, "--radius", "2:20:0.5", "--length", "2",
                "--k-alpha", "0.6619", "--k-beta", "0.1662")
    got = cosim.per(geometry, radius_m=t["radius_m"].to_numpy(), length_m=2.0,
                    k_alpha=0.6619, k_beta=0.1662)
    assert got.dtype == np.float64 and got.shape == (37,)
    # the CLI prints to 1e-9
    assert np.allclose(got, t["per"], rtol=0, atol=5.01e-10, equal_nan=True)
    assert np.array_equal(np.isnan(got), t["per"].isna().to_numpy())


def test_per_from_steering_angle_and_length_ratio(cli):
    t = cli_per(cli, "--geometry", "articulated", "--steering-deg", "0,5,10,20", "--length", "2",
                "--length-ratio", "0.5", "--k-alpha", "0.3", "--k-beta", "0.1")
    got = cosim.per("RS", steering_deg=[0, 5, 10, 20], length_ratio=0.5, k_alpha=0.3, k_beta=0.1)
    assert np.isnan(got[0]) and t["per"].isna()[0]  # γ = 0: undefined, as the CLI's empty cell
    assert np.allclose(got[1:], t["per"][1:], rtol=0, atol=5.01e-10)


def test_per_broadcasts():
    radius = np.linspace(3, 30, 10)[:, None]
    k_alpha = np.array([0.1, 0.3, 0.6619])[None, :]
    grid = cosim.per("explicit", radius_m=radius, length_m=2, k_alpha=k_alpha, k_beta=0.1662)
    assert grid.shape == (10, 3)
    one = cosim.per("explicit", radius_m=radius[4, 0], length_m=2, k_alpha=0.3, k_beta=0.1662)
    assert one.shape == () and one == grid[4, 1]
    assert math.isnan(cosim.per("ackermann", radius_m=5.0, k_alpha=0.0, k_beta=1.0))


def test_per_bad_input():
    with pytest.raises(cosim.InputError, match="unknown geometry"):
        cosim.per("tank", radius_m=5.0, k_alpha=0.1, k_beta=0.1)
    with pytest.raises(cosim.InputError):
        cosim.per("explicit", k_alpha=0.1, k_beta=0.1)


# --- sweep -------------------------------------------------------------------


def test_sweep_returns_the_runs_csv_rows(cli, small_sweep, tmp_path):
    cli("sweep", small_sweep, "-o", tmp_path / "cli", "-j", "2")
    expected = read_csv(tmp_path / "cli" / "small" / "runs.csv")
    got = cosim.sweep(small_sweep, jobs=2)
    assert list(got.columns) == list(expected.columns)
    assert len(got) == 12 and got["run"].dtype == np.int64
    assert list(got["status"]) == ["ok"] * 12
    for name in expected.columns:
        a, b = got[name], expected[name]
        if a.dtype == np.float64:
            assert np.array_equal(a.to_numpy(), b.to_numpy(dtype=np.float64), equal_nan=True), name
        else:
            assert list(a) == list(b), name
    # written where asked, byte for byte the CLI's file
    cosim.sweep(small_sweep, jobs=1, out_dir=tmp_path / "py")
    assert (tmp_path / "py/small/runs.csv").read_bytes() == (tmp_path / "cli/small/runs.csv").read_bytes()


def test_a_bad_sweep_is_a_scenario_error(tmp_path):
    path = tmp_path / "bad.ron"
    path.write_text('Sweep(name: "x", base: "missing.ron", axes: [])')
    with pytest.raises(cosim.ScenarioError) as info:
        cosim.sweep(path)
    assert info.value.field == "base" and info.value.line == 1


# --- the GIL and Ctrl-C ------------------------------------------------------


def test_ctrl_c_stops_a_long_run_and_the_gil_is_released(tmp_path):
    """A 20-minute mine turn (about 15 s of work here) runs with the GIL
    released: another thread keeps running; SIGINT then stops it at once
    with KeyboardInterrupt and nothing written."""
    scenario = cosim.load_scenario(SCENARIOS / "mine_turn.ron")
    scenario["duration_s"] = 1200.0
    ticks = []

    def other_thread():
        t0 = time.monotonic()
        while time.monotonic() - t0 < 0.5:
            ticks.append(1)
            time.sleep(0.005)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=other_thread, daemon=True).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        cosim.run(scenario, report_dir=tmp_path)
    elapsed = time.monotonic() - t0
    assert elapsed < 3.0, f"stopped after {elapsed:.1f} s"
    assert len(ticks) > 20, "the other thread did not run: the GIL was held"
    assert list(tmp_path.iterdir()) == []


# --- rank and log ------------------------------------------------------------


def test_rank_equals_the_cli_ranking_csv(cli, tmp_path):
    scenario = SCENARIOS / "paper_turn_ackermann.ron"
    cli("rank", scenario, "--radius", "0.5,10", "--speed", "2", "-o", tmp_path / "cli", "-q")
    cli_file = tmp_path / "cli" / "rank_paper_turn_ackermann" / "ranking.csv"
    expected = read_csv(cli_file)
    got = cosim.rank(scenario, radius_m=[0.5, 10.0], speed_mps=2.0, out_dir=tmp_path / "py")
    assert list(got.columns) == list(expected.columns)
    assert list(got["geometry"]) == ["ackermann", "articulated", "explicit"] * 2
    assert got["per"].dtype == np.float64 and math.isnan(got["per"][0])  # 0.5 m: beyond the lock
    assert "beyond the steering lock" in got["note"][0]
    for name in ["radius_m", "speed_mps", "alpha_deg", "beta_deg", "per", "dead_reckoning_error_per_100m_m"]:
        assert np.array_equal(got[name].to_numpy(), expected[name].to_numpy(dtype=np.float64), equal_nan=True), name
    assert (tmp_path / "py/rank_paper_turn_ackermann/ranking.csv").read_bytes() == cli_file.read_bytes()
    with pytest.raises(cosim.InputError):
        cosim.rank(scenario, radius_m=0.0, speed_mps=2.0)


def test_log_equals_the_cli_log_summary(cli, tmp_path):
    data = SCENARIOS.parent / "data" / "hunter_se"
    spec = SCENARIOS / "logs" / "hunter_se.ron"
    logs = [data / "skidpad_ccw_t_0_2_s_0_1047.csv", data / "skidpad_ccw_t_0_6_s_0_3142.csv"]
    cli("log", *logs, "--spec", spec, "-o", tmp_path / "cli")
    expected = read_csv(tmp_path / "cli" / "log_summary.csv")
    got = cosim.log(logs, spec=spec, out_dir=tmp_path / "py")
    assert list(got.columns) == list(expected.columns)
    assert len(got) == 2 and got["k_beta"].dtype == np.float64
    assert (tmp_path / "py/log_summary.csv").read_bytes() == (tmp_path / "cli/log_summary.csv").read_bytes()


def test_calibrate_refuses_a_bad_calibration_file_with_its_location(tmp_path):
    spec = SCENARIOS / "logs" / "hunter_se.ron"
    bad = tmp_path / "bad.ron"
    bad.write_text((SCENARIOS / "logs" / "hunter_se_calibrate.ron").read_text().replace("free:", "frea:", 1))
    with pytest.raises(cosim.ScenarioError) as info:
        cosim.calibrate(bad, logs=[], spec=spec, out_dir=tmp_path / "out")
    assert info.value.line is not None and "frea" in str(info.value)


def test_an_estimator_run_equals_the_cli(cli, tmp_path):
    """With an ``estimator`` section cosim.run carries the estimator's
    summary and trace columns, equal to `cosim run`'s: the in-memory and
    the streamed run drive the same filter with the same samples (an
    identity, not a tolerance)."""
    text = (
        (SCENARIOS / "mine_turn.ron")
        .read_text()
        .replace("duration_s: 60.0", "duration_s: 12.0")
        .replace(
            "analysis: (steady_after_s: 10.0),",
            "analysis: (steady_after_s: 10.0),\n    estimator: (pose_fix: (offset_m: -1.0)),",
        )
    )
    path = tmp_path / "est.ron"
    path.write_text(text)
    cli("run", path, "-o", tmp_path / "out")
    run = cosim.run(path)
    summary = read_csv(tmp_path / "out" / "mine_turn" / "summary.csv").iloc[0].to_dict()
    assert list(run.summary) == list(summary)
    for key in ("k_alpha_estimated", "k_beta_estimated", "nees_mean", "nis_mean"):
        assert run.summary[key] == summary[key], key
    assert run.summary["k_alpha_estimated"] > 0.3  # the 1 m fix offset: +0.28
    trace = read_csv(tmp_path / "out" / "mine_turn" / "trace.csv")
    assert list(run.trace.columns) == list(trace.columns)
    for name in [c for c in trace.columns if c.startswith("est_")]:
        a, b = run.trace[name].to_numpy(), trace[name].to_numpy(dtype=np.float64)
        assert np.array_equal(a, b, equal_nan=True), name
