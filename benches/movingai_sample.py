"""The MovingAI problems the real-map benchmarks draw (``benches/real_data.py``, and
``benches/compare_streets.py`` which plans the same sample with two builds): the first
``den`` of ``den312d`` in a seeded shuffle, and on each street map ``streets`` problems
spread over its buckets. Reads the ``.scen`` files alone (no ``bumpsurf_rs``), so that an
older build's binary can be given the same problems.
"""

from __future__ import annotations

import random
from pathlib import Path

DATA = Path(__file__).resolve().parent.parent / "data" / "movingai"
DEN = "den312d"
STREETS = ["Berlin_0_256", "Boston_0_256", "Paris_1_256"]


def scen_buckets(scen: Path) -> list[int]:
    """The bucket of every problem of a ``.scen`` file, in file order."""
    lines = scen.read_text().splitlines()
    return [int(line.split()[0]) for line in lines[1:] if line.strip()]


def sample(buckets: list[int], count: int, rng: random.Random) -> list[int]:
    """``count`` problem indices spread over the buckets: a round-robin over the buckets
    in a shuffled order (so a sample smaller than the number of buckets still reaches
    long problems), each bucket's problems shuffled."""
    by_bucket: dict[int, list[int]] = {}
    for i, bucket in enumerate(buckets):
        by_bucket.setdefault(bucket, []).append(i)
    for v in by_bucket.values():
        rng.shuffle(v)
    order = sorted(by_bucket)
    rng.shuffle(order)
    picked: list[int] = []
    while len(picked) < min(count, len(buckets)):
        for b in order:
            if by_bucket[b] and len(picked) < count:
                picked.append(by_bucket[b].pop())
    return sorted(picked)


def problems(seed: int, den: int, streets: int) -> dict[str, list[int]]:
    """Every map's sampled problem indices (den312d first, then the street maps, from one
    generator seeded by ``seed``)."""
    rng = random.Random(seed)
    order = list(range(len(scen_buckets(DATA / f"{DEN}.map.scen"))))
    rng.shuffle(order)
    picked = {DEN: sorted(order[:den])}
    for name in STREETS:
        picked[name] = sample(scen_buckets(DATA / f"{name}.map.scen"), streets, rng)
    return picked
