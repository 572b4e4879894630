"""What ships inside the package: the repository's scenarios and trained policies, compiled
into the extension, so an installed wheel builds the paper's env by name from any folder."""

from __future__ import annotations

from typing import Dict, List

from . import _ntnsim


def scenarios() -> List[str]:
    """The shipped scenarios' names: ``parallel_env(name)``, ``run(name)``, ``ntnsim run NAME``."""
    return list(_ntnsim.shipped_scenarios())


def policies() -> List[str]:
    """The shipped policies' names: ``policy="paper-shared"`` wherever a policy is taken."""
    return list(_ntnsim.shipped_policies())


def action_interfaces() -> Dict[str, str]:
    """The action interfaces an env takes (``actions=``), each with what its values are:
    ``paper`` (the raw action), ``ranked``, ``optimiser_priority``, ``optimiser``
    (docs/python.md, "Action interfaces")."""
    return dict(_ntnsim.action_interfaces())


def scenario_text(name: str) -> str:
    """The RON text of the shipped scenario ``name`` (to read, or to edit and pass back)."""
    return str(_ntnsim.shipped_scenario_text(name))
