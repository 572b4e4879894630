"""ntnsim from Python: the paper's NOMA NTN environment on the Rust core.

>>> import ntnsim
>>> env = ntnsim.parallel_env("paper", seed=1)          # a shipped scenario, a file, RON or a dict
>>> observations, infos = env.reset()

* :func:`parallel_env` — a PettingZoo ``ParallelEnv`` (agents ``uav_0``, ``uav_1``, …, ``hap``);
  :func:`env` its AEC form.
* :class:`VectorEnv` — many worlds stepped in one call, in Rust, on all cores.
* :mod:`ntnsim.gym` — Gymnasium's ``Env`` and ``VectorEnv`` (``gymnasium.make("ntnsim/Ntn-v0")``).
* :func:`run` — a whole run with a built-in or shipped policy, as ``ntnsim run`` does.
* :func:`scenarios`, :func:`policies` — what ships inside the package, usable by name;
  :func:`action_interfaces` — the action interfaces an env takes (``actions=``).
* :func:`policy` — a built-in policy as a callable for a :class:`ParallelEnv`.
* :func:`load_actors` — a checkpoint's actors as NumPy arrays.
* :mod:`ntnsim.evaluation` — a Python policy scored on held-out seeds beside the trivial
  baselines and the schedulers; :mod:`ntnsim.sb3` — the vector as a Stable-Baselines3 ``VecEnv``.
* :func:`compare`, :func:`bound`, :func:`sweep` — the studies of ``ntnsim compare``, ``bound``
  and ``sweep``, as pandas DataFrames when pandas is installed.
"""

import os as _os

# candle (the learned policies' tensors) re-reads /proc/cpuinfo before every matrix product
# unless RAYON_NUM_THREADS is set; the CLI sets it the same way (its main). Rayon's
# default is this count already, and no result depends on it.
_os.environ.setdefault("RAYON_NUM_THREADS", str(_os.cpu_count() or 1))

from . import gym  # noqa: E402  (registers ntnsim/Ntn-v0)
from ._ntnsim import __version__, episode_seed, world_seed  # noqa: E402
from .env import ParallelEnv, env, parallel_env, policy  # noqa: E402
from .layout import Layout  # noqa: E402
from .runs import load_actors, run  # noqa: E402
from .shipped import action_interfaces, policies, scenario_text, scenarios  # noqa: E402
from .studies import bound, compare, sweep  # noqa: E402
from .vector import VectorEnv  # noqa: E402

__all__ = [
    "Layout",
    "ParallelEnv",
    "VectorEnv",
    "__version__",
    "action_interfaces",
    "bound",
    "compare",
    "env",
    "episode_seed",
    "gym",
    "load_actors",
    "parallel_env",
    "policies",
    "policy",
    "run",
    "scenario_text",
    "scenarios",
    "sweep",
    "world_seed",
]
