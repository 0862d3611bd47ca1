#!/usr/bin/env bash
# Plan time of this tree against an earlier revision, back to back on the same machine:
#
#     bash benches/compare_revisions.sh REV [RUNS] [SCENARIO]
#
# builds `bumpsurf` at REV in a temporary git worktree (its own target folder), then runs
# `bumpsurf plan SCENARIO` with each binary in turn, RUNS times (default 9), and prints the
# median wall time each reports and their ratio. SCENARIO defaults to
# scenarios/paper_like.json (the paper's configuration, 2 threads).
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
