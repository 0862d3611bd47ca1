"""Studies: thousands of random encounters under a parameter grid, their rows and rates.

    python -m bumpsurf_rs study studies/safety.toml --out runs/safety [--limit N]
        [--workers W] [--ray | --address ADDR]

A spec (:mod:`~bumpsurf_rs.study.spec`) names the random worlds, the movers of each trial
and the swept scenario fields; every trial is fully determined by its id. Trials run in
chunks on a local process pool or on Ray (:mod:`~bumpsurf_rs.study.backends`), each chunk
one call into the core; the rows go to ``DIR/trials.parquet`` (a part per finished chunk
first, so a killed study resumes) and the rates with 95% Wilson bounds to
``DIR/summary.md``. The long form is docs/studies.md. Needs the ``study`` extra (pyarrow,
tqdm); Ray needs the ``ray`` extra.
"""

from bumpsurf_rs.study.encounters import (
    MOVER_KINDS,
    WORLD_KINDS,
    Judged,
    PlacementFailed,
    add_movers,
    base_world,
    judge,
    random_world,
)
from bumpsurf_rs.study.run import RUN_HEADING, StudyRun, run_study
from bumpsurf_rs.study.spec import SpecError, StudySpec, Trial, load_spec
from bumpsurf_rs.study.stats import wilson
from bumpsurf_rs.study.summary import summarize
from bumpsurf_rs.study.table import TIMING, columns
from bumpsurf_rs.study.trials import run_trials

__all__ = [
    "MOVER_KINDS",
    "RUN_HEADING",
    "TIMING",
    "WORLD_KINDS",
    "Judged",
    "PlacementFailed",
    "SpecError",
    "StudyRun",
    "StudySpec",
    "Trial",
    "add_movers",
    "base_world",
    "columns",
    "judge",
    "load_spec",
    "random_world",
    "run_study",
    "run_trials",
    "summarize",
    "wilson",
]
