"""The Python the README and docs/python.md show runs as shown: each ```python block, executed
from the repository's root (the blocks that need Stable-Baselines3 run in python/tests_sb3)."""

from __future__ import annotations

import os
import pathlib
import re
from typing import List, Tuple

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
NEEDS_SB3 = ("stable_baselines3", "supersuit")


def python_blocks(page: str) -> List[Tuple[str, str]]:
    """``(origin, code)`` of every ```python block of ``page`` (relative to the root)."""
    text = (ROOT / page).read_text()
    out = []
    for match in re.finditer(r"```python\n(.*?)```", text, re.S):
        line = text[: match.start()].count("\n") + 1
        out.append((f"{page}:{line}", match.group(1)))
    return out


BLOCKS = [
    (origin, code)
    for page in ("README.md", "docs/python.md")
    for origin, code in python_blocks(page)
    if not any(name in code for name in NEEDS_SB3)  # python/tests_sb3/test_sb3.py runs those
]


def test_both_pages_show_python() -> None:
    assert {origin.split(":")[0] for origin, _ in BLOCKS} == {"README.md", "docs/python.md"}


@pytest.mark.parametrize(("origin", "code"), BLOCKS, ids=[o for o, _ in BLOCKS])
def test_a_block_runs(origin: str, code: str) -> None:
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile("import ntnsim\n" + code, origin, "exec"), {})
    finally:
        os.chdir(here)
