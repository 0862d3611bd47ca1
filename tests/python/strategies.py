"""Hypothesis strategies for the robustness properties: mutated scenarios, arrays of any
shape and value, integers of any size. Shared by ``test_properties.py`` and the fuzz driver
``tests/fuzz/fuzz_faces.py``.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

ROOT = Path(__file__).resolve().parents[2]
PAPER_LIKE: dict[str, Any] = json.loads((ROOT / "scenarios" / "paper_like.json").read_text())

#: Numbers at and past every limit a field may have.
SPECIAL_NUMBERS: list[Any] = [
    0,
    -1,
    1,
    2,
    -0.0,
    0.5,
    5e-324,
    1e-308,
    1e308,
    -1e308,
    math.inf,
    -math.inf,
    math.nan,
    2**31,
    2**32,
    2**53 + 1,
    2**63 - 1,
    2**63,
    2**64,
    -(2**63) - 1,
    10**400,
    -(10**400),
]

#: Strings a careless writer might put where a number goes.
SPECIAL_STRINGS = ["NaN", "nan", "inf", "-Infinity", "1", "1e400", "", "0x10"]

leaves = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from(SPECIAL_NUMBERS),
    st.integers(),
    st.integers(min_value=-(2**80), max_value=2**80),
    st.floats(),
    st.floats(min_value=-1e3, max_value=1e3),
    st.sampled_from(SPECIAL_STRINGS),
    st.text(max_size=8),
)

#: Any JSON-like Python value: leaves, lists and dicts nested a few levels.
json_like = st.recursive(
    leaves,
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(st.text(max_size=6), children, max_size=4),
    ),
    max_leaves=12,
)


@st.composite
def mutated_scenario(draw: st.DrawFn, base: dict[str, Any] = PAPER_LIKE) -> dict[str, Any]:
    """``base`` with one to three fields (at any depth) removed or replaced by anything."""
    data = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        node: Any = data
        while True:
            keys: list[Any] = sorted(node) if isinstance(node, dict) else list(range(len(node)))
            if not keys:
                break
            key = draw(st.sampled_from(keys))
            child = node[key]
            if isinstance(child, dict | list) and child and draw(st.booleans()):
                node = child
                continue
            if draw(st.integers(0, 4)) == 0:
                del node[key]
            else:
                node[key] = draw(json_like)
            break
    return data


#: Integers of every size: small ones near the limits, and huge ones.
any_int = st.one_of(
    st.integers(-3, 12),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([2**31, 2**32, 2**63 - 1, 2**63, 2**64, -(2**63) - 1, 10**30]),
)

#: Numeric dtypes numpy converts to float64 (with or without loss).
NUMERIC_DTYPES = [np.float64, np.float32, np.float16, np.int64, np.int32, np.uint64, np.bool_]


def arrays(
    min_dims: int, max_dims: int, max_side: int = 12, low: float = -20.0, high: float = 20.0
) -> st.SearchStrategy[np.ndarray]:
    """Numeric arrays of ``min_dims``..``max_dims`` dimensions (sides 0..``max_side``): any
    value of any numeric dtype (NaN, infinities, extremes), or floats in [low, high]."""
    shapes = hnp.array_shapes(min_dims=min_dims, max_dims=max_dims, min_side=0, max_side=max_side)
    return st.one_of(
        hnp.arrays(dtype=st.sampled_from(NUMERIC_DTYPES), shape=shapes),
        hnp.arrays(
            dtype=np.float64,
            shape=shapes,
            elements=st.floats(min_value=low, max_value=high),
        ),
    )


def columns(n: int, max_rows: int = 12, low: float = -20.0, high: float = 20.0) -> Any:
    """``(N, n)`` numeric arrays, any values (see ``arrays``)."""
    rows = st.integers(0, max_rows)
    return st.one_of(
        rows.flatmap(lambda r: hnp.arrays(dtype=st.sampled_from(NUMERIC_DTYPES), shape=(r, n))),
        rows.flatmap(
            lambda r: hnp.arrays(
                dtype=np.float64, shape=(r, n), elements=st.floats(min_value=low, max_value=high)
            )
        ),
    )


@st.composite
def paths_between(draw: st.DrawFn, start: tuple[float, float], goal: tuple[float, float]) -> Any:
    """Control polygons from ``start`` to ``goal``: 1..14 interior points anywhere near the
    world (and sometimes far outside it)."""
    interior = draw(columns(2, max_rows=14, low=-15.0, high=25.0).filter(lambda a: len(a) > 0))
    return np.vstack([np.array([start]), interior.astype(np.float64), np.array([goal])])


#: Array-likes that are not numeric arrays of one shape: ragged lists, strings, objects.
ragged = st.one_of(
    st.lists(st.lists(st.floats(), max_size=3), min_size=2, max_size=4).filter(
        lambda rows: len({len(r) for r in rows}) > 1
    ),
    st.lists(st.lists(st.text(max_size=3), min_size=1, max_size=3), min_size=1, max_size=3),
    st.text(max_size=5),
)
