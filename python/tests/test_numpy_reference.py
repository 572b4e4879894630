"""The numpy reference of ``ntnsim bench noma --reference numpy`` (bench/reference/numpy_noma.py):
its rates on a cell worked by hand, and, run by the binary under this suite's numpy, ntnsim's
rates, SINRs and outages on the benchmark's grid to rounding — the two time the same work."""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
from types import ModuleType
from typing import Any, Dict, List

from conftest import ROOT, binary


def reference() -> ModuleType:
    path = ROOT / "bench" / "reference" / "numpy_noma.py"
    spec = importlib.util.spec_from_file_location("numpy_noma", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def link(uav: int, subchannel: int, user: int, gain: float, cross: List[float]) -> Dict[str, Any]:
    return {
        "uav": uav,
        "subchannel": subchannel,
        "user": user,
        "power_w": 1.0,
        "gain_est": gain,
        "gain_plan": gain,
        "gain_true": gain,
        "cross_est": cross,
        "cross_true": cross,
    }


def test_one_cell_and_a_neighbour_worked_by_hand() -> None:
    # UAV 0's subchannel 0 carries user 0 (G = 1) and user 1 (G = 3), both at 1 W; UAV 1 on
    # the same subchannel serves user 2 (G = 2), whose gain to UAV 0 is 0.5 (and user 0's
    # and 1's to UAV 1 are 0.25 each). Ascending order: user 0 is decoded first and hears
    # user 1 and the neighbour: SINR 1 / (3 + 0.5 + 1) = 2/9; user 1 hears the neighbour
    # alone: 3 / (0.5 + 1) = 2; user 2 hears users 0 and 1 at UAV 1: 2 / (0.25 + 0.25 + 1)
    # = 4/3. Rates at B = 1 Hz: log2(11/9), log2(3), log2(7/3).
    np_ref = reference()
    grid = {
        "uavs": 2,
        "subchannels": 1,
        "cap": 4,
        "links": [
            link(0, 0, 0, 1.0, [0.0, 0.25]),
            link(0, 0, 1, 3.0, [0.0, 0.25]),
            link(1, 0, 2, 2.0, [0.5, 0.0]),
        ],
    }
    arrays, index = np_ref.layout(grid)
    rate, sinr_plan, sinr_true = np_ref.solve(arrays, 1.0, True)[:, index]
    for got, want in zip(sinr_plan, [2 / 9, 2.0, 4 / 3]):
        assert math.isclose(got, want, rel_tol=1e-15), (got, want)
    assert list(sinr_true) == list(sinr_plan)
    for got, want in zip(rate, [math.log2(11 / 9), math.log2(3.0), math.log2(7 / 3)]):
        assert math.isclose(got, want, rel_tol=1e-15), (got, want)
    # Without inter-cell interference user 0 hears user 1 alone: 1 / (3 + 1).
    _, alone, _ = np_ref.solve(arrays, 1.0, False)[:, index]
    assert math.isclose(alone[0], 0.25, rel_tol=1e-15)


def test_the_binary_checks_the_reference_against_its_own_rates() -> None:
    env = dict(os.environ, NTNSIM_NUMPY_PYTHON=sys.executable)
    args = ["bench", "noma", "--users", "40", "--uavs", "2", "--subchannels", "8"]
    args += ["--calls", "200", "--runs", "1", "--reference", "numpy", "--reference-calls", "20", "--json"]
    out = subprocess.run([str(binary()), *args], check=True, cwd=ROOT, capture_output=True, text=True, env=env)
    report = json.loads(out.stdout)
    assert report["links"] == 64
    numpy = report["reference"]["measured"]
    assert numpy["max_relative_difference"] <= 1e-12, numpy
    assert numpy["outages_differ"] == 0, numpy
    assert numpy["calls"] == 20 and numpy["calls_per_sec"] > 0 and numpy["speedup"] > 0
