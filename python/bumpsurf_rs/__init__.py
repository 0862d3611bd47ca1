"""bumpsurf: Bump-Surface path planning and TTC collision avoidance for car-like robots.

A Rust core (the compiled module ``bumpsurf_rs._bumpsurf_rs``) with this thin typed
Python shell. The method is Xidias (2021), "A Decision Algorithm for Motion Planning of
Car-Like Robots in Dynamic Environments", Cybernetics and Systems.
"""

from bumpsurf_rs import io
from bumpsurf_rs._bumpsurf_rs import (
    DEMO_SEED,
    ArgumentError,
    Assessment,
    BSplineCurve,
    BSplineSurface,
    BumpSurface,
    BumpsurfError,
    FileError,
    FormatError,
    InternalError,
    PathEvaluation,
    PlanResult,
    Scenario,
    ScenarioError,
    SimResult,
    World,
    __version__,
    assess,
    assess_many,
    evaluate_path,
    paper_experiment,
    place_mover,
    plan,
    random_kinds,
    random_scenario,
    scenario_schema,
    simulate,
)

__all__ = [
    "DEMO_SEED",
    "ArgumentError",
    "Assessment",
    "BSplineCurve",
    "BSplineSurface",
    "BumpSurface",
    "BumpsurfError",
    "FileError",
    "FormatError",
    "InternalError",
    "PathEvaluation",
    "PlanResult",
    "Scenario",
    "ScenarioError",
    "SimResult",
    "World",
    "__version__",
    "assess",
    "assess_many",
    "evaluate_path",
    "paper_experiment",
    "place_mover",
    "plan",
    "random_kinds",
    "random_scenario",
    "scenario_schema",
    "io",
    "simulate",
]
