"""The random encounters of several movers at once and their judging, for the tests and
benches: the generator lives in the package, ``bumpsurf_rs.study.encounters``."""

from bumpsurf_rs.study.encounters import (
    MOVER_KINDS,
    STANDING,
    WORLD_KINDS,
    Judged,
    add_movers,
    base_world,
    judge,
)

__all__ = ["MOVER_KINDS", "STANDING", "WORLD_KINDS", "Judged", "add_movers", "base_world", "judge"]
