#!/usr/bin/env bash
# This tree against an earlier revision, back to back on the same machine:
#
#     bash benches/compare_revisions.sh REV [RUNS] [SCENARIO]
#     bash benches/compare_revisions.sh REV batch [WORLDS]
#
# builds `bumpsurf` at REV in a temporary git worktree (its own target folder). The first
# form runs `bumpsurf plan SCENARIO` with each binary in turn, RUNS times (default 9), and
# prints the median wall time each reports and their ratio; SCENARIO defaults to
# scenarios/paper_like.json (the paper's configuration, 2 threads). The second plans the
# random batch of the tests (WORLDS seeded worlds of every kind, default 50, population
# 100 x 150 generations) with both and prints how many each solves and the lengths.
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
  median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
  echo
  echo "feasible: $rev $solved_old/$worlds, this tree $solved_new/$worlds"
  echo "length ratio this tree / $rev over worlds both solve: median $(median "${ratios[@]}"), \
min $(printf '%s\n' "${ratios[@]}" | sort -g | head -1), max $(printf '%s\n' "${ratios[@]}" | sort -g | tail -1)"
  exit 0
fi
seconds() { "$1" plan "$scenario" 2>/dev/null | grep -o 'in [0-9.]* s' | grep -o '[0-9.]*'; }
old_times=() new_times=()
for _ in $(seq "$runs"); do
  old_times+=("$(seconds "$old")")
  new_times+=("$(seconds "$new")")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
m_old=$(median "${old_times[@]}")
m_new=$(median "${new_times[@]}")
echo "plan $scenario, $runs runs each, alternating"
echo "  $rev: median ${m_old} s (${old_times[*]})"
echo "  this tree: median ${m_new} s (${new_times[*]})"
awk -v a="$m_old" -v b="$m_new" 'BEGIN {printf "  ratio: %.2fx faster\n", a / b}'
