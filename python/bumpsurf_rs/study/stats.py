"""Rates with confidence bounds for a study's summary."""

from __future__ import annotations

import math

import bumpsurf_rs as bs

__all__ = ["Z95", "wilson"]

#: the standard normal quantile of 0.975: a two-sided 95% interval
Z95 = 1.959963984540054


def wilson(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (Wilson 1927): unlike the normal
    approximation it stays inside [0, 1] and is not empty at 0 or ``trials`` successes,
    which a safety rate often is. ``(0, 1)`` when there are no trials."""
    if trials < 0 or not 0 <= successes <= trials:
        raise bs.ArgumentError(f"successes: must be in [0, trials = {trials}], got {successes}")
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    z2 = z * z
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = z / (1 + z2 / trials) * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials))
    return max(0.0, centre - half), min(1.0, centre + half)
