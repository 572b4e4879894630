"""The uplink NOMA rates of one slot in vectorised numpy: the reference `ntnsim bench noma
--reference numpy` times in the same invocation as ntnsim's solver.

It reads the grid `bench noma` built (JSON on standard input: every link's UAV, subchannel,
user, power and gains, and its gains to every other UAV), lays it out once as padded arrays
`[subchannel, uav, k]` (not timed), and then times `--calls` solves, each the whole rate
computation of MODEL.md's "Uplink NOMA" over every cell at once:

- the inter-cell interference each UAV receives on a subchannel, `sum p * G_cross`;
- each cell's SIC order (ascending estimated gain, ties to the lower user id);
- the intra-cell interference of the users decoded later, a reversed cumulative sum;
- the planned and true SINR, the rate `B log2(1 + SINR_plan)`, the outage flags.

It prints one JSON object: the median seconds per call and every link's rate, SINRs and
outage in the order the links were given, which ntnsim compares with its own (the same
work, not a different problem).
"""

import argparse
import json
import sys
import time

import numpy as np


def layout(grid):
    """The grid's links as padded arrays `[subchannel, uav, k]`; padding has zero power and
    gains and sorts last. Returns the arrays and each link's flat slot."""
    uavs, subchannels, cap = grid["uavs"], grid["subchannels"], grid["cap"]
    shape = (subchannels, uavs, cap)
    power = np.zeros(shape)
    # Estimated, planned and true gain to the serving UAV; the SIC order's keys.
    gains = np.zeros((3,) + shape)
    sort_gain = np.full(shape, np.inf)
    user = np.full(shape, np.iinfo(np.int64).max, dtype=np.int64)
    # Estimated and true gain to every UAV.
    cross = np.zeros((2,) + shape + (uavs,))
    counts = np.zeros((subchannels, uavs), dtype=np.int64)
    slots = []
    for link in grid["links"]:
        n, u = link["subchannel"], link["uav"]
        k = counts[n, u]
        counts[n, u] += 1
        slots.append((n * uavs + u) * cap + k)
        power[n, u, k] = link["power_w"]
        gains[:, n, u, k] = link["gain_est"], link["gain_plan"], link["gain_true"]
        sort_gain[n, u, k] = link["gain_est"]
        user[n, u, k] = link["user"]
        cross[:, n, u, k] = link["cross_est"], link["cross_true"]
    arrays = {
        "power_w": power,
        "gains": gains,
        "sort_gain": sort_gain,
        "user": user,
        "cross": cross,
        # Where each cell starts in the flat layout: a sorted position plus it is a slot.
        "cell_start": (np.arange(subchannels * uavs) * cap).reshape(subchannels, uavs, 1),
    }
    return arrays, np.array(slots, dtype=np.int64)


def solve(a, bandwidth_hz, inter_cell):
    """Every cell's rates at once: the rate, planned and true SINR by flat slot."""
    p = a["power_w"]
    shape = p.shape
    if inter_cell:
        # What UAV v receives on subchannel n from the users other UAVs serve there
        # (estimated and true); a user's gain to its own UAV is zero here.
        inter = np.einsum("cnukv,nuk->cnv", a["cross"], p)
    else:
        inter = np.zeros((2,) + shape[:2])
    order = np.lexsort((a["user"], a["sort_gain"]), axis=-1)
    flat = (order + a["cell_start"]).ravel()
    g = a["gains"].reshape(3, -1)[:, flat].reshape((3,) + shape)
    p_s = p.reshape(-1)[flat].reshape(shape)
    # What the users decoded after position i add (estimated, true), summed from the last one
    # back as ntnsim adds.
    sent = g[0::2] * p_s
    rev = np.cumsum(sent[..., ::-1], axis=-1)[..., ::-1]
    later = np.zeros_like(sent)
    later[..., :-1] = rev[..., 1:]
    sinr = g[1:] * p_s / ((later + inter[..., None]) + 1.0)
    out = np.empty((3, flat.size))
    out[0, flat] = (bandwidth_hz * np.log2(1.0 + sinr[0])).ravel()
    out[1:, flat] = sinr.reshape(2, -1)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, required=True)
    parser.add_argument("--runs", type=int, required=True)
    args = parser.parse_args()
    grid = json.load(sys.stdin)
    if grid.get("order", "ascending_gain") != "ascending_gain":
        sys.exit("only the paper's ascending-gain SIC order is written here")
    arrays, index = layout(grid)
    bandwidth, inter = grid["subchannel_bandwidth_hz"], grid["inter_cell_interference"]
    solve(arrays, bandwidth, inter)
    seconds = []
    for _ in range(args.runs):
        start = time.perf_counter()
        for _ in range(args.calls):
            result = solve(arrays, bandwidth, inter)
        seconds.append((time.perf_counter() - start) / args.calls)
    rate, sinr_plan, sinr_true = result[:, index]
    json.dump(
        {
            "numpy": np.__version__,
            "seconds_per_call": float(np.median(seconds)),
            "run_seconds_per_call": seconds,
            "rate_bps": rate.tolist(),
            "sinr_plan": sinr_plan.tolist(),
            "sinr_true": sinr_true.tolist(),
            "outage": (sinr_true < sinr_plan).tolist(),
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main()
