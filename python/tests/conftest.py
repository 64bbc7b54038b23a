"""Fixtures: the command-line tool to compare with, and a few short simulated drives.

The CLI is ``$DEADRECKON_CLI`` when set; else the repository's ``target/release`` or
``target/debug`` build (``cargo test`` leaves one there); else it is built with
``cargo build --release --bin deadreckon``.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

import deadreckon

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden"


def _cli_path() -> Path:
    env = os.environ.get("DEADRECKON_CLI")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "deadreckon"
        if p.exists():
            return p
    subprocess.run(
        ["cargo", "build", "--release", "--bin", "deadreckon"], cwd=REPO, check=True
    )
    return REPO / "target" / "release" / "deadreckon"


class Cli:
    """Runs the CLI: ``(exit status, stdout, stderr)``."""

    def __init__(self, path: Path):
        self.path = path

    def __call__(self, *args: str, check: bool = True):
        p = subprocess.run(
            [str(self.path), *map(str, args)], capture_output=True, text=True
        )
        if check and p.returncode != 0:
            raise AssertionError(f"deadreckon {' '.join(map(str, args))}: {p.stderr}")
        return p.returncode, p.stdout, p.stderr

    def message(self, *args: str) -> tuple[int, str]:
        """The exit status and the error message (the last stderr line, without the
        program's name)."""
        rc, _, err = self(*args, check=False)
        line = err.strip().splitlines()[-1]
        assert line.startswith("deadreckon: "), err
        return rc, line[len("deadreckon: "):]


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(_cli_path())


@pytest.fixture(scope="session")
def drives(tmp_path_factory) -> list[str]:
    """Three 6-minute city drives (two 30 s and two 60 s outages fit in each)."""
    d = tmp_path_factory.mktemp("drives")
    return [
        deadreckon.simulate("city", minutes=6, seed=s, out=d / f"city-{s}.log")
        for s in (5, 6, 7)
    ]


@pytest.fixture(scope="session")
def golden() -> Path:
    return GOLDEN
