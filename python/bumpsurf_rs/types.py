"""Typed views of the scenario file's sections (what ``Scenario`` getters return).

These are ``TypedDict`` declarations only: no behaviour lives here.
"""

from typing import Literal, NotRequired, TypeAlias, TypedDict

import numpy as np
import numpy.typing as npt

__all__ = [
    "Action",
    "AssessmentArrays",
    "AssessmentColumns",
    "AttemptDict",
    "DecisionDict",
    "Encounter",
    "EventDict",
    "FloatArray",
    "MovingObstacleDict",
    "PlannerDict",
    "PoseDict",
    "RobotDict",
    "ScenarioDict",
    "SimDict",
    "StaticObstacleDict",
    "TrackColumns",
    "TrajectoryPointDict",
    "TrajectoryColumns",
    "WorldDict",
]

FloatArray: TypeAlias = npt.NDArray[np.float64]
"""What every array-returning function returns: float64 arrays."""


class WorldDict(TypedDict):
    xmin: float
    ymin: float
    xmax: float
    ymax: float


class RobotDict(TypedDict):
    length: float
    width: float
    wheelbase: float
    rear_overhang: float
    max_steer: float
    speed: float
    max_speed: float
    max_accel: float
    max_decel: float
    sensor_range: float


class PoseDict(TypedDict):
    x: float
    y: float
    theta: float


class StaticObstacleDict(TypedDict):
    polygon: list[list[float]]


class TrajectoryPointDict(TypedDict):
    t: float
    x: float
    y: float
    theta: float
    speed: NotRequired[float]


class MovingObstacleDict(TypedDict):
    """A constant-velocity mover has ``x, y, theta, speed, t0``; a recorded one has
    ``trajectory`` instead."""

    x: NotRequired[float]
    y: NotRequired[float]
    theta: NotRequired[float]
    speed: NotRequired[float]
    t0: NotRequired[float]
    trajectory: NotRequired[list[TrajectoryPointDict]]
    max_accel: NotRequired[float]
    length: float | None
    width: float | None
    rear_overhang: float | None


class PlannerDict(TypedDict):
    population: int
    generations: int
    crossover_rate: float
    mutation_rate: float
    control_points: int
    samples: int | None
    grid: int
    d_safe: float
    seed: int
    threads: int
    fill_narrow_passages: bool
    init: Literal["random", "seeded"]
    mode: Literal["extended", "paper"]
    max_control_points: int
    elitism: int
    stall_generations: int | None
    time_limit: float | None


class AttemptDict(TypedDict):
    """One GA run of a plan (``PlanResult.attempts``)."""

    control_points: int
    seed: int
    generations: int
    evaluations: int
    status: Literal["exact", "approximate", "invalid_start", "invalid_goal", "timeout"]


class DecisionDict(TypedDict):
    ttc_warning: float
    ttc_critical: float
    delta: float
    mode: Literal["paper", "path_aware"]
    safety_margin: float
    detour_control_points: int
    detour_population: int
    detour_generations: int


class SimDict(TypedDict):
    dt: float
    t_max: float | None


class ScenarioDict(TypedDict, total=False):
    name: str
    description: str
    world: WorldDict
    robot: RobotDict
    start: PoseDict
    goal: PoseDict
    static_obstacles: list[StaticObstacleDict]
    moving_obstacles: list[MovingObstacleDict]
    planner: PlannerDict
    decision: DecisionDict
    sim: SimDict


Action: TypeAlias = Literal["none", "accelerate", "decelerate", "replan", "emergency_brake"]
Encounter: TypeAlias = Literal["separating", "no_conflict", "crossing", "head_on", "following"]


class AssessmentArrays(TypedDict):
    closing_speed: FloatArray
    ct_robot: FloatArray
    ct_obstacle: FloatArray
    ttc: FloatArray
    probability: FloatArray
    collision_area: FloatArray
    action: list[Action]
    encounter: list[Encounter]


class TrajectoryColumns(TypedDict):
    t: FloatArray
    x: FloatArray
    y: FloatArray
    theta: FloatArray
    v: FloatArray
    steer: FloatArray


class TrackColumns(TypedDict):
    t: FloatArray
    x: FloatArray
    y: FloatArray
    theta: FloatArray


class AssessmentColumns(TypedDict):
    t: FloatArray
    ttc: FloatArray
    probability: FloatArray
    action: list[Action]


class EventDict(TypedDict):
    t: float
    obstacle: int | None
    kind: str
    ttc: float | None
    probability: float | None
    detail: str
