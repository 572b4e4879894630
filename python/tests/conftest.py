"""What the Python tests share: the repository's files, and the command-line binary that the
parity tests compare with (``NTNSIM_BIN``, else ``target/debug/ntnsim`` or
``target/release/ntnsim``, which ``cargo test`` / ``cargo build`` leave)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def scenario(name: str) -> str:
    return str(ROOT / "scenarios" / name)


@pytest.fixture
def smoke() -> str:
    return scenario("smoke.ron")


@pytest.fixture
def paper() -> str:
    return scenario("paper.ron")


def binary() -> pathlib.Path:
    if "NTNSIM_BIN" in os.environ:
        return pathlib.Path(os.environ["NTNSIM_BIN"])
    for profile in ("debug", "release"):
        path = ROOT / "target" / profile / "ntnsim"
        if path.is_file():
            return path
    raise FileNotFoundError("no ntnsim binary: run `cargo build` first or set NTNSIM_BIN")


def cli_summary(tmp_path: pathlib.Path, *args: str) -> dict:
    """`ntnsim run ARGS --out TMP` and its summary.json."""
    out = tmp_path / "run"
    subprocess.run([str(binary()), "run", *args, "--out", str(out), "--quiet"], check=True, cwd=ROOT)
    return json.loads((out / "summary.json").read_text())
