"""Fixtures: the repository, the cosim command line, and its outputs for
the scenarios the tests compare against."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"


def _cosim_bin() -> Path:
    """The cosim binary: $COSIM_BIN (./test.sh sets it), else the one that
    `cargo test` or `cargo build --release` left in target/."""
    env = os.environ.get("COSIM_BIN")
    if env:
        return Path(env)
    for profile in ("debug", "release"):
        p = REPO / "target" / profile / "cosim"
        if p.is_file():
            return p
    pytest.fail("no cosim binary: set COSIM_BIN or run `cargo build` first", pytrace=False)


@pytest.fixture(scope="session")
def cli():
    """Runs the cosim command line; returns the finished process."""
    binary = _cosim_bin()

    def call(*args, check: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [str(binary), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        if check and p.returncode != 0:
            raise AssertionError(f"cosim {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
        return p

    return call


@pytest.fixture(scope="session")
def mine_turn_cli(cli, tmp_path_factory) -> Path:
    """`cosim run scenarios/mine_turn.ron`: its result folder."""
    out = tmp_path_factory.mktemp("cli")
    cli("run", SCENARIOS / "mine_turn.ron", "-o", out)
    return out / "mine_turn"


@pytest.fixture
def small_sweep(tmp_path) -> Path:
    """A 12-run sweep of 2 s runs over speed, μ and tyre model (the one of
    tests/sweep.rs), next to a copy of the §5.2 Ackermann scenario."""
    shutil.copy(SCENARIOS / "paper_turn_ackermann.ron", tmp_path / "base.ron")
    path = tmp_path / "small.ron"
    path.write_text(
        """Sweep(
    name: "small",
    base: "base.ron",
    axes: [
        (name: "speed_mps", field: "driver.speed", template: "Constant({})", values: Range(0.5, 1.5, 0.5)),
        (name: "mu", field: "terrain.default_mu", values: List([0.3, 0.8])),
        (name: "tyre", field: "vehicle.rear_tyre", values: Text(["Linear(cornering_stiffness_n_per_rad: 7850.0)", "Fiala(cornering_stiffness_n_per_rad: 7850.0)"])),
        (name: "duration_s", field: "duration_s", values: List([2.0])),
    ],
)"""
    )
    return path
