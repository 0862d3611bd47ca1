"""A study's spec: which random encounters, under which parameter sets.

A study is a scenario spec (world kinds, obstacle counts, seeds, the mix of movers and how
many trials each world gets) crossed with a parameter grid: any scenario field, named by
its dotted path (``planner.population``, ``decision.mode``, ``decision.ttc_critical``),
with a list of values. The file is TOML or JSON; docs/studies.md describes every field.

Every trial is fully determined by its id (:meth:`StudySpec.trial`): the ids run over
world index (slowest), world kind, grid point, trial of that world (fastest), so the first
``N`` trials cover the first worlds of every kind under every parameter set.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import bumpsurf_rs as bs
from bumpsurf_rs.study.encounters import (
    BEHAVIOURS,
    MOVER_KINDS,
    Behaviour,
    MoverKind,
    placement_seed,
)

__all__ = ["Fleets", "Movers", "SpecError", "StudySpec", "Trial", "Worlds", "load_spec"]

#: trial seeds are ``1000 * world_seed + trial``: at most this many trials per world
MAX_TRIALS_PER_WORLD = 1000
#: the most movers one trial may ask for
MAX_MOVERS = 20
#: the most parameter sets a grid may hold: every one is merged into a world and checked
#: when the spec is read (a fraction of a millisecond each), so that no combination of
#: values is refused in the middle of a run
MAX_GRID_POINTS = 100_000
#: the largest seed the study derives (world, trial and placement seeds): they are stored
#: in int64 columns and given to the core as unsigned 64-bit seeds
MAX_SEED = 2**63 - 1
#: the grid's one field that is not the scenario's: how every mover of a trial moves
BEHAVIOUR_PATH = "movers.behaviour"
#: the most robots one trial of a fleet study may ask for
MAX_FLEET_ROBOTS = 30


class SpecError(bs.ScenarioError):
    """A study spec's field is wrong; the message starts with the field's path in the spec
    (``grid.planner.population[1]``) and names the value."""


@dataclass(frozen=True)
class Worlds:
    """The random worlds: ``count`` of each kind; world ``w`` of the ``k``-th kind has the
    seed ``seed + kind_stride * k + w``."""

    kinds: tuple[str, ...]
    count: int
    seed: int = 0
    kind_stride: int = 1000
    #: static obstacles per world; None: the kind's own number
    static_count: int | None = None


@dataclass(frozen=True)
class Movers:
    """The movers of each trial: a number drawn from ``count`` (inclusive), each of a kind
    drawn from ``kinds`` (a kind listed twice is drawn twice as often), every one moving by
    ``behaviour`` (or, where the grid sweeps ``movers.behaviour``, by its value)."""

    count: tuple[int, int] = (2, 4)
    kinds: tuple[MoverKind, ...] = MOVER_KINDS
    behaviour: Behaviour = "replay"


@dataclass(frozen=True)
class Fleets:
    """A fleet study's fleets: each trial a random fleet (docs/fleet.md) of a number of
    robots drawn from ``robots`` (inclusive), the study's robot grown by a factor drawn
    from ``scales``, every robot deciding alone; its movers, as many as ``movers.count``
    draws, placed as the random scenarios place them."""

    robots: tuple[int, int] = (2, 8)
    scales: tuple[float, ...] = (1.0,)


@dataclass(frozen=True)
class Trial:
    """One trial: where it is in the study and the seeds that make it."""

    trial_id: int
    world_kind: str
    world_index: int
    world_seed: int
    grid_index: int
    params: Mapping[str, Any]
    trial_index: int
    trial_seed: int


@dataclass(frozen=True)
class StudySpec:
    """A parsed and checked study spec (:func:`load_spec`, :meth:`from_dict`)."""

    name: str
    trials_per_world: int
    worlds: Worlds
    movers: Movers = Movers()
    #: changes merged into every world (nested sections, as ``Scenario.replace`` takes)
    scenario: Mapping[str, Any] = field(default_factory=dict)
    #: the swept fields, in the order given, each with its values
    grid: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    description: str = ""
    #: a fleet study's fleets; None for a study of one robot among movers
    fleet: Fleets | None = None

    @property
    def grid_points(self) -> int:
        """How many parameter sets the grid holds (1 without a grid)."""
        return math.prod(len(values) for _, values in self.grid)

    @property
    def total(self) -> int:
        """How many trials the study holds."""
        w = self.worlds
        return w.count * len(w.kinds) * self.grid_points * self.trials_per_world

    def params(self, grid_index: int) -> dict[str, Any]:
        """The parameter set ``grid_index`` (row-major: the last field changes fastest)."""
        point: dict[str, Any] = {}
        for path, values in reversed(self.grid):
            grid_index, i = divmod(grid_index, len(values))
            point[path] = values[i]
        return {path: point[path] for path, _ in self.grid}

    def trial(self, trial_id: int) -> Trial:
        """Trial ``trial_id`` of the documented order (world index, kind, grid point, trial)."""
        if not 0 <= trial_id < self.total:
            raise bs.ArgumentError(f"trial_id: must be in [0, {self.total}), got {trial_id}")
        rest, t = divmod(trial_id, self.trials_per_world)
        rest, g = divmod(rest, self.grid_points)
        w, k = divmod(rest, len(self.worlds.kinds))
        world_seed = self.worlds.seed + self.worlds.kind_stride * k + w
        return Trial(
            trial_id=trial_id,
            world_kind=self.worlds.kinds[k],
            world_index=w,
            world_seed=world_seed,
            grid_index=g,
            params=self.params(g),
            trial_index=t,
            trial_seed=MAX_TRIALS_PER_WORLD * world_seed + t,
        )

    def changes(self, grid_index: int) -> list[dict[str, Any]]:
        """What a trial of parameter set ``grid_index`` merges into its random world: one
        planner thread, then the spec's ``[scenario]``, then the grid point (its scenario
        fields).

        A trial is one core's work (a worker process each, or a Ray task of one CPU), so
        its plans run on one thread unless the spec says otherwise: a second thread per
        worker would only contend with the other workers. A plan does not depend on its
        thread count, so neither does a row."""
        return [
            {"planner": {"threads": 1}},
            dict(self.scenario),
            nest(_scenario_params(self.params(grid_index))),
        ]

    def behaviour(self, grid_index: int) -> Behaviour:
        """How the movers of a trial of parameter set ``grid_index`` move."""
        swept = self.params(grid_index).get(BEHAVIOUR_PATH)
        return cast(Behaviour, swept) if swept is not None else self.movers.behaviour

    def to_dict(self) -> dict[str, Any]:
        """The spec as plain values (what :meth:`from_dict` reads back, and what a study's
        folder keeps in ``spec.json`` to tell whether a restart is the same study)."""
        return {
            "name": self.name,
            "description": self.description,
            "trials_per_world": self.trials_per_world,
            "worlds": {
                "kinds": list(self.worlds.kinds),
                "count": self.worlds.count,
                "seed": self.worlds.seed,
                "kind_stride": self.worlds.kind_stride,
                "static_count": self.worlds.static_count,
            },
            "movers": {
                "count": list(self.movers.count),
                # a fleet study's movers are the random scenarios'
                **({"kinds": list(self.movers.kinds)} if self.fleet is None else {}),
                # where the grid sweeps it, the grid says it
                **(
                    {}
                    if any(path == BEHAVIOUR_PATH for path, _ in self.grid)
                    else {"behaviour": self.movers.behaviour}
                ),
            },
            "scenario": json.loads(json.dumps(self.scenario)),
            "grid": {path: list(values) for path, values in self.grid},
            **(
                {}
                if self.fleet is None
                else {
                    "fleet": {
                        "robots": list(self.fleet.robots),
                        "scales": list(self.fleet.scales),
                    }
                }
            ),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> StudySpec:
        """Reads and checks a spec; a bad field raises :class:`SpecError` naming it."""
        return _parse(data)


def load_spec(path: str | Path) -> StudySpec:
    """Reads a study spec from a TOML (``.toml``) or JSON file."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise bs.FileError(f"{path}: cannot read the study spec: {e.strerror or e}") from e
    try:
        if path.suffix == ".json":
            data = json.loads(raw)
        else:
            data = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as e:
        raise SpecError(
            f"{path}: not a valid {'JSON' if path.suffix == '.json' else 'TOML'} file: {e}"
        ) from e
    if not isinstance(data, Mapping):
        raise SpecError(f"{path}: a study spec is a table of fields, got {type(data).__name__}")
    spec = _parse(data)
    if "name" not in data:
        spec = dataclasses.replace(spec, name=path.stem)
    return spec


def nest(flat: Mapping[str, Any]) -> dict[str, Any]:
    """``{"planner.population": 80}`` as ``{"planner": {"population": 80}}``."""
    out: dict[str, Any] = {}
    for path, value in flat.items():
        *sections, key = path.split(".")
        node = out
        for s in sections:
            node = node.setdefault(s, {})
        node[key] = value
    return out


def _flatten(table: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    """The dotted paths of a (possibly nested) table and their values: a value that is not
    a table ends a path (``{"planner": {"population": 80}}`` and ``{"planner.population":
    80}`` give the same)."""
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from _flatten(value, f"{path}.")
        else:
            yield path, value


def _paths(where: str, table: Mapping[str, Any]) -> list[tuple[str, Any]]:
    """:func:`_flatten`, refusing a field given twice (once dotted, once nested)."""
    paths = list(_flatten(table))
    seen: set[str] = set()
    for path, _ in paths:
        if path in seen:
            raise SpecError(f"{where}.{path}: given twice (dotted and nested)")
        seen.add(path)
    return paths


def _fields(where: str, data: Any, allowed: Sequence[str]) -> Mapping[str, Any]:
    if not isinstance(data, Mapping):
        raise SpecError(f"{where}: must be a table, got {data!r}")
    for key in data:
        if key not in allowed:
            raise SpecError(
                f"{where + '.' if where else ''}{key}: unknown field "
                f"(expected one of {', '.join(allowed)})"
            )
    return cast(Mapping[str, Any], data)


def _int(path: str, value: Any, lo: int, hi: int | None = None) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, int)
        or value < lo
        or (hi is not None and value > hi)
    ):
        bound = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
        raise SpecError(f"{path}: must be an integer {bound}, got {value!r}")
    return value


def _names(path: str, value: Any, allowed: Sequence[str]) -> tuple[str, ...]:
    if not isinstance(value, list) or not value:
        raise SpecError(f"{path}: must be a non-empty list of names, got {value!r}")
    for i, name in enumerate(value):
        if name not in allowed:
            raise SpecError(
                f"{path}[{i}]: unknown kind {name!r} (expected one of {', '.join(allowed)})"
            )
    return tuple(value)


def _column_type(path: str, values: list[Any]) -> None:
    """Every value of a swept field is of one type: a table column each."""
    for i, v in enumerate(values):
        if not isinstance(v, bool | int | float | str):
            raise SpecError(
                f"{path}[{i}]: a swept value must be a number, a string or a boolean, got {v!r}"
            )
    kinds = {
        "bool" if isinstance(v, bool) else "str" if isinstance(v, str) else "number" for v in values
    }
    if len(kinds) > 1:
        raise SpecError(f"{path}: the values must all be of one type, got {values!r}")
    if len(set(map(repr, values))) != len(values):
        raise SpecError(f"{path}: a value is listed twice in {values!r}")


def _parse(data: Mapping[str, Any]) -> StudySpec:
    top = _fields(
        "",
        data,
        (
            "name",
            "description",
            "trials_per_world",
            "worlds",
            "movers",
            "scenario",
            "grid",
            "fleet",
        ),
    )
    name = top.get("name", "study")
    if not isinstance(name, str) or not name:
        raise SpecError(f"name: must be a non-empty string, got {name!r}")
    description = top.get("description", "")
    if not isinstance(description, str):
        raise SpecError(f"description: must be a string, got {description!r}")
    if "trials_per_world" not in top:
        raise SpecError("trials_per_world: missing (how many trials each world gets)")
    trials = _int("trials_per_world", top["trials_per_world"], 1, MAX_TRIALS_PER_WORLD)

    if "worlds" not in top:
        raise SpecError("worlds: missing (the table of world kinds, count and seeds)")
    w = _fields("worlds", top["worlds"], ("kinds", "count", "seed", "kind_stride", "static_count"))
    if "kinds" not in w or "count" not in w:
        raise SpecError("worlds: needs `kinds` (a list of world kinds) and `count` (per kind)")
    kinds = _names("worlds.kinds", w["kinds"], bs.random_kinds())
    if len(set(kinds)) != len(kinds):
        raise SpecError(f"worlds.kinds: a kind is listed twice in {list(kinds)!r}")
    stride = _int("worlds.kind_stride", w.get("kind_stride", 1000), 1)
    count = _int("worlds.count", w["count"], 1, stride)
    seed = _int("worlds.seed", w.get("seed", 0), 0)
    static_count = w.get("static_count")
    if static_count is not None:
        static_count = _int("worlds.static_count", static_count, 0, 10_000)
    worlds = Worlds(kinds, count, seed, stride, static_count)

    m = _fields("movers", top.get("movers", {}), ("count", "kinds", "behaviour"))
    raw_count = m.get("count", [2, 4])
    if isinstance(raw_count, int) and not isinstance(raw_count, bool):
        raw_count = [raw_count, raw_count]
    if not isinstance(raw_count, list) or len(raw_count) != 2:
        raise SpecError(f"movers.count: must be a number or [least, most], got {raw_count!r}")
    lo = _int("movers.count[0]", raw_count[0], 0, MAX_MOVERS)
    hi = _int("movers.count[1]", raw_count[1], lo, MAX_MOVERS)
    mover_kinds = _names("movers.kinds", m.get("kinds", list(MOVER_KINDS)), MOVER_KINDS)
    behaviour = m.get("behaviour", "replay")
    if behaviour not in BEHAVIOURS:
        raise SpecError(
            f"movers.behaviour: must be one of {', '.join(BEHAVIOURS)}, got {behaviour!r}"
        )
    movers = Movers((lo, hi), cast(tuple[MoverKind, ...], mover_kinds), behaviour)
    _check_seeds(worlds, trials, movers)
    fleet = _fleet(top["fleet"], m) if "fleet" in top else None

    raw_scenario = top.get("scenario", {})
    if not isinstance(raw_scenario, Mapping):
        raise SpecError(f"scenario: must be a table of scenario fields, got {raw_scenario!r}")
    scenario_fields = dict(_paths("scenario", raw_scenario))
    raw_grid = top.get("grid", {})
    if not isinstance(raw_grid, Mapping):
        raise SpecError(f"grid: must be a table of fields and their values, got {raw_grid!r}")
    grid: list[tuple[str, tuple[Any, ...]]] = []
    for path, values in _paths("grid", raw_grid):
        if not isinstance(values, list) or not values:
            raise SpecError(f"grid.{path}: must be a non-empty list of values, got {values!r}")
        _column_type(f"grid.{path}", values)
        if path == BEHAVIOUR_PATH:
            if "behaviour" in m:
                raise SpecError(f"grid.{path}: is also set in [movers]; set it in one place")
            for i, v in enumerate(values):
                if v not in BEHAVIOURS:
                    raise SpecError(
                        f"grid.{path}[{i}]: must be one of {', '.join(BEHAVIOURS)}, got {v!r}"
                    )
        if path in scenario_fields:
            raise SpecError(f"grid.{path}: is also set in [scenario]; set it in one place")
        grid.append((path, tuple(values)))
    points = math.prod(len(values) for _, values in grid)
    if points > MAX_GRID_POINTS:
        sizes = " x ".join(str(len(values)) for _, values in grid)
        raise SpecError(
            f"grid: must hold at most {MAX_GRID_POINTS} parameter sets (each is checked when "
            f"the spec is read), got {sizes} = {points}"
        )
    spec = StudySpec(
        name=name,
        description=description,
        trials_per_world=trials,
        worlds=worlds,
        movers=movers,
        scenario=nest(scenario_fields),
        grid=tuple(grid),
        fleet=fleet,
    )
    _check_fields(spec, scenario_fields)
    return spec


def _fleet(data: Any, movers: Mapping[str, Any]) -> Fleets:
    """The ``[fleet]`` table; its movers are the random scenarios', so ``movers.kinds``
    (the encounters of a study of one robot) is refused beside it."""
    f = _fields("fleet", data, ("robots", "scales"))
    if "kinds" in movers:
        raise SpecError(
            "movers.kinds: a fleet study places its movers as the random scenarios do "
            "(give movers.count only)"
        )
    raw = f.get("robots", [2, 8])
    if isinstance(raw, int) and not isinstance(raw, bool):
        raw = [raw, raw]
    if not isinstance(raw, list) or len(raw) != 2:
        raise SpecError(f"fleet.robots: must be a number or [least, most], got {raw!r}")
    lo = _int("fleet.robots[0]", raw[0], 1, MAX_FLEET_ROBOTS)
    hi = _int("fleet.robots[1]", raw[1], lo, MAX_FLEET_ROBOTS)
    scales = f.get("scales", [1.0])
    if not isinstance(scales, list) or not scales:
        raise SpecError(f"fleet.scales: must be a non-empty list of numbers, got {scales!r}")
    for i, v in enumerate(scales):
        if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v <= 10:
            raise SpecError(f"fleet.scales[{i}]: must be a number in (0, 10], got {v!r}")
    return Fleets((lo, hi), tuple(float(v) for v in scales))


def _scenario_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """A grid point's scenario fields: all but ``movers.behaviour``."""
    return {k: v for k, v in params.items() if k != BEHAVIOUR_PATH}


def _check_seeds(worlds: Worlds, trials: int, movers: Movers) -> None:
    """Every seed the study derives fits :data:`MAX_SEED`: the largest world seed
    (``seed + kind_stride * (kinds - 1) + count - 1``), its largest trial seed and the
    largest placement seed of that trial (:func:`bumpsurf_rs.study.encounters.placement_seed`).
    Each field may be in range while their combination is not; the spec is refused here,
    naming ``worlds.seed`` (or ``worlds.kind_stride`` when no seed would do)."""

    def largest(seed: int) -> int:
        world = seed + worlds.kind_stride * (len(worlds.kinds) - 1) + worlds.count - 1
        trial = MAX_TRIALS_PER_WORLD * world + trials - 1
        return placement_seed(trial, max(movers.count[1] - 1, 0), len(movers.kinds) - 1)

    if largest(worlds.seed) <= MAX_SEED:
        return
    # placement seeds grow by 10^6 per world seed: the largest seed that keeps them in range
    room = (MAX_SEED - largest(0)) // (MAX_TRIALS_PER_WORLD * MAX_TRIALS_PER_WORLD)
    if room < 0:
        raise SpecError(
            f"worlds.kind_stride: {worlds.kind_stride} with {len(worlds.kinds)} kinds makes "
            f"world seeds whose trial and placement seeds exceed {MAX_SEED} (2^63 - 1)"
        )
    raise SpecError(
        f"worlds.seed: must be at most {room} with this kind_stride, kinds, count, "
        f"trials_per_world and movers (every derived trial and placement seed fits in a "
        f"signed 64-bit integer), got {worlds.seed}"
    )


def _message(e: Exception, path: str) -> str:
    """The core's message without its leading field path when that is ``path``."""
    text = str(e)
    return text[len(path) + 2 :] if text.startswith(f"{path}: ") else text


def _check_fields(spec: StudySpec, scenario_fields: Mapping[str, Any]) -> None:
    """Merges the spec's scenario fields and grid values into one of its worlds, so that a
    field the scenario format does not have, or a value it refuses, is named now rather
    than in the middle of a run."""
    template = bs.random_scenario(spec.worlds.kinds[0], spec.worlds.seed, spec.worlds.static_count)
    for path, value in scenario_fields.items():
        try:
            template.replace(nest({path: value}))
        except bs.BumpsurfError as e:
            raise SpecError(f"scenario.{path} = {value!r}: {_message(e, path)}") from e
    try:
        template = template.replace(spec.scenario)
    except bs.BumpsurfError as e:
        raise SpecError(f"scenario: {e}") from e
    for path, values in spec.grid:
        if path == BEHAVIOUR_PATH:
            continue  # not a scenario field: checked when read
        for i, value in enumerate(values):
            try:
                template.replace(nest({path: value}))
            except bs.BumpsurfError as e:
                raise SpecError(f"grid.{path}[{i}] = {value!r}: {_message(e, path)}") from e
    # rules that involve several fields (elitism < population, speed <= max_speed, ...):
    # every parameter set, with the [scenario] fields merged in
    for g in range(spec.grid_points):
        try:
            template.replace(nest(_scenario_params(spec.params(g))))
        except bs.BumpsurfError as e:
            raise SpecError(f"grid: the parameter set {spec.params(g)}: {e}") from e
