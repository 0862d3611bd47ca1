#!/usr/bin/env bash
# This tree against an earlier revision, back to back on the same machine:
#
#     bash benches/compare_revisions.sh REV [RUNS] [SCENARIO]
#     bash benches/compare_revisions.sh REV batch [WORLDS]
#     bash benches/compare_revisions.sh REV streets [PER_MAP]
#     bash benches/compare_revisions.sh REV study [TRIALS]
#     bash benches/compare_revisions.sh REV all
#     bash benches/compare_revisions.sh REV instructions [SCENARIO]
#
# builds `bumpsurf` at REV in a temporary git worktree (its own target folder). The first
# form runs `bumpsurf plan SCENARIO` with each binary in turn, RUNS times (default 9), and
# prints the median wall time each reports and their ratio; SCENARIO defaults to
# scenarios/paper_like.json (the paper's configuration, 2 threads); ISLANDS=N in the
# environment plans it in this tree with N islands too (planner.islands, docs/method.md).
# `batch` plans the random batch of the tests (WORLDS seeded worlds of every kind, default
# 50, population 100 x 150 generations) with both and prints how many each solves and the
# lengths. `streets` plans the street-map sample of benches/real_data.py (PER_MAP problems
# of each map, default 100) with both (benches/compare_streets.py). `study` builds the
# Python package at both (maturin, each in a virtual environment of its own) and runs
# the first TRIALS trials (default 400) of studies/safety.toml with each, one worker a
# core (WORKERS=N in the environment to choose; every core busy, so that a build whose
# trials plan on two threads is not given a second core for free), and prints the trials
# per second per core of each (the trials over the wall time and the workers), their
# ratio, and whether the rows are the same (every column but the timings). `all` runs the paper's configuration, the streets and
# the study, one after the other: the three ratios in one run. `instructions` counts the
# instructions each binary executes planning SCENARIO on one thread (valgrind's callgrind,
# Debian's `valgrind` package): a count, unlike a time, does not move with what else runs
# on the machine; it also says whether both binaries give the same result (the JSON of
# `bumpsurf plan -o`, its elapsed time left out).
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:?usage: compare_revisions.sh REV [RUNS] [SCENARIO]}
runs=${2:-9}
scenario=${3:-scenarios/paper_like.json}
work=$(mktemp -d)
trap 'git worktree remove --force "$work/tree" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
git worktree add --detach "$work/tree" "$rev" >/dev/null 2>&1
(cd "$work/tree" && cargo build --release --quiet --bin bumpsurf)
cargo build --release --quiet --bin bumpsurf
old="$work/tree/target/release/bumpsurf"
new="target/release/bumpsurf"
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

# the paper's configuration (or SCENARIO), RUNS times with each binary, alternating
paper() {
  local old_times=() new_times=() island_times=()
  seconds() { "$@" 2>/dev/null | grep -o 'in [0-9.]* s' | grep -o '[0-9.]*'; }
  for _ in $(seq "$runs"); do
    old_times+=("$(seconds "$old" plan "$scenario")")
    new_times+=("$(seconds "$new" plan "$scenario")")
    if [ -n "${ISLANDS:-}" ]; then
      island_times+=("$(seconds "$new" plan "$scenario" --islands "$ISLANDS")")
    fi
  done
  local m_old m_new
  m_old=$(median "${old_times[@]}")
  m_new=$(median "${new_times[@]}")
  echo "plan $scenario, $runs runs each, alternating"
  echo "  $rev: median ${m_old} s (${old_times[*]})"
  echo "  this tree: median ${m_new} s (${new_times[*]})"
  awk -v a="$m_old" -v b="$m_new" 'BEGIN {printf "  ratio: %.2fx faster\n", a / b}'
  if [ -n "${ISLANDS:-}" ]; then
    local m_isl
    m_isl=$(median "${island_times[@]}")
    echo "  this tree, $ISLANDS islands: median ${m_isl} s (${island_times[*]})"
    awk -v a="$m_old" -v b="$m_isl" 'BEGIN {printf "  ratio: %.2fx faster\n", a / b}'
  fi
}

# the Python package of a tree in a virtual environment of its own, with the study's needs
venv_of() {
  local tree=$1 venv=$2
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q maturin
  (cd "$tree" && "$venv/bin/maturin" build --release -q -o "$venv/wheels" >/dev/null)
  "$venv/bin/pip" install -q "$venv"/wheels/*.whl pyarrow tqdm shapely
}

# the first TRIALS trials of the safety study with each build, one worker
study() {
  local trials=$1 workers=${WORKERS:-$(nproc)}
  venv_of "$work/tree" "$work/venv_old"
  venv_of "$PWD" "$work/venv_new"
  local build
  for build in old new; do
    local started ended
    started=$(date +%s.%N)
    (cd "$work" && "$work/venv_$build/bin/python" -m bumpsurf_rs study "$OLDPWD/studies/safety.toml" \
      --out "$work/study_$build" --limit "$trials" --workers "$workers" --quiet)
    ended=$(date +%s.%N)
    echo "$build $(awk -v a="$started" -v b="$ended" 'BEGIN {print b - a}')" >>"$work/study_times"
  done
  "$work/venv_new/bin/python" - "$work" "$trials" "$rev" "$workers" <<'EOF'
import sys
import pyarrow.parquet as pq
work, trials, rev, workers = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
seconds = dict(line.split() for line in open(f"{work}/study_times"))
timing = {"plan_time_s", "wall_time_s"}
tables = {b: pq.read_table(f"{work}/study_{b}/trials.parquet") for b in ("old", "new")}
# the columns both builds write, but the timings
keep = [c for c in tables["new"].column_names if c in tables["old"].column_names and c not in timing]
rows = {b: sorted(t.select(keep).to_pylist(), key=str) for b, t in tables.items()}
rate = {b: trials / float(s) / workers for b, s in seconds.items()}
print(f"safety study, first {trials} trials, {workers} worker(s): trials per second per core")
print(f"  {rev}: {rate['old']:.2f} trials/s per core ({float(seconds['old']):.1f} s)")
print(f"  this tree: {rate['new']:.2f} trials/s per core ({float(seconds['new']):.1f} s)")
print(f"  ratio: {rate['new'] / rate['old']:.2f}x the trials per second")
same = rows["old"] == rows["new"]
differ = sum(a != b for a, b in zip(rows["old"], rows["new"]))
print("  rows: the same" if same else f"  rows: {differ} of {len(rows['new'])} differ", f"({len(keep)} columns)")
EOF
}
if [ "${2:-}" = batch ]; then
  worlds=${3:-50}
  kinds=(sparse cluttered nonconvex wall_gap slalom nonsquare)
  printf '| seed | kind | %s length | this tree length |\n|---|---|---|---|\n' "$rev"
  solved_old=0 solved_new=0 ratios=()
  for seed in $(seq 0 $((worlds - 1))); do
    kind=${kinds[$((seed % ${#kinds[@]}))]}
    "$new" scenario random --seed "$seed" --kind "$kind" -o "$work/world.json" >/dev/null
    row=()
    for bin in "$old" "$new"; do
      line=$("$bin" plan "$work/world.json" --population 100 --generations 150 --quiet 2>/dev/null || true)
      if [[ $line == exact* ]]; then
        row+=("$(echo "$line" | grep -o 'length [0-9.]*' | head -1 | grep -o '[0-9.]*')")
      else
        row+=("-")
      fi
    done
    [ "${row[0]}" != - ] && solved_old=$((solved_old + 1))
    [ "${row[1]}" != - ] && solved_new=$((solved_new + 1))
    if [ "${row[0]}" != - ] && [ "${row[1]}" != - ]; then
      ratios+=("$(awk -v a="${row[1]}" -v b="${row[0]}" 'BEGIN {print a / b}')")
    fi
    echo "| $seed | $kind | ${row[0]} | ${row[1]} |"
  done
  echo
  echo "feasible: $rev $solved_old/$worlds, this tree $solved_new/$worlds"
  echo "length ratio this tree / $rev over worlds both solve: median $(median "${ratios[@]}"), \
min $(printf '%s\n' "${ratios[@]}" | sort -g | head -1), max $(printf '%s\n' "${ratios[@]}" | sort -g | tail -1)"
  exit 0
fi
# the instructions of one plan on one thread with each binary, and whether the plans agree
instructions() {
  local scenario=$1 build counts=()
  for build in old new; do
    local bin=$old
    [ "$build" = new ] && bin=$new
    valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.$build" \
      "$bin" plan "$scenario" --threads 1 --quiet -o "$work/plan_$build.json" \
      >/dev/null 2>"$work/valgrind.$build"
    counts+=("$(grep -o 'refs: *[0-9,]*' "$work/valgrind.$build" | tr -dc '0-9')")
  done
  echo "plan $scenario on one thread, instructions (callgrind)"
  echo "  $rev: ${counts[0]}"
  echo "  this tree: ${counts[1]}"
  awk -v a="${counts[0]}" -v b="${counts[1]}" 'BEGIN {printf "  ratio: %.3f of the instructions\n", b / a}'
  python3 - "$work/plan_old.json" "$work/plan_new.json" <<'EOF'
import json, sys
old, new = (json.load(open(p)) for p in sys.argv[1:])
for d in (old, new):
    d.pop("elapsed_s", None)
if old == new:
    print("  plans: the same")
else:
    counts = [d.pop("evaluations", None) for d in (old, new)]
    same = old == new
    print(f"  plans: the same but the count of scores ({counts[0]} / {counts[1]})" if same else "  plans: differ")
EOF
}
case "${2:-}" in
  instructions) instructions "${3:-scenarios/paper_like.json}" ;;
  streets) python3 benches/compare_streets.py "$old" "$new" --streets "${3:-100}" ;;
  study) study "${3:-400}" ;;
  all)
    runs=9
    scenario=scenarios/paper_like.json
    ISLANDS=${ISLANDS:-4} paper
    python3 benches/compare_streets.py "$old" "$new"
    study 400
    ;;
  *) paper ;;
esac
