"""ntnsim from Python: the paper's NOMA NTN environment on the Rust core.

>>> import ntnsim
>>> env = ntnsim.parallel_env("scenarios/paper.ron", seed=1)
>>> observations, infos = env.reset()

* :func:`parallel_env` — a PettingZoo ``ParallelEnv`` (agents ``uav_0``, ``uav_1``, …, ``hap``).
* :class:`VectorEnv` — many worlds stepped in one call, in Rust, on all cores.
* :func:`run` — a whole run with a built-in or shipped policy, as ``ntnsim run`` does.
* :func:`policy` — a built-in policy as a callable for a :class:`ParallelEnv`.
* :func:`load_actors` — a checkpoint's actors as NumPy arrays.
"""

import os as _os

# candle (the learned policies' tensors) re-reads /proc/cpuinfo before every matrix product
# unless RAYON_NUM_THREADS is set; the CLI sets it the same way (its main). Rayon's
# default is this count already, and no result depends on it.
_os.environ.setdefault("RAYON_NUM_THREADS", str(_os.cpu_count() or 1))

from ._ntnsim import __version__, episode_seed, world_seed  # noqa: E402
from .env import ParallelEnv, parallel_env, policy  # noqa: E402
from .runs import load_actors, run  # noqa: E402
from .vector import VectorEnv  # noqa: E402

__all__ = [
    "ParallelEnv",
    "VectorEnv",
    "__version__",
    "episode_seed",
    "load_actors",
    "parallel_env",
    "policy",
    "run",
    "world_seed",
]
