"""The types a user's checker sees: the extension's stubs (ntnsim/_ntnsim.pyi) match the compiled
module (mypy's stubtest: every class, function, parameter and default), and the package and its
examples pass ``mypy --strict`` against them (the settings in pyproject.toml)."""

from __future__ import annotations

import pathlib
import subprocess
import sys

PYTHON = pathlib.Path(__file__).resolve().parents[1]


def _mypy(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", *args], cwd=PYTHON, capture_output=True, text=True, timeout=600
    )


def test_stubs_match_the_extension() -> None:
    out = _mypy("mypy.stubtest", "ntnsim._ntnsim")
    assert out.returncode == 0, out.stdout + out.stderr


def test_package_and_examples_pass_mypy_strict() -> None:
    out = _mypy("mypy", "ntnsim", "examples")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Success" in out.stdout
