#!/usr/bin/env bash
# Side-by-side speed of two commits: builds the criterion benches of BASE (in
# a worktree) and of the working tree, runs the two binaries alternately for
# ROUNDS rounds (the same benchmark names in both), and prints each
# benchmark's median over the rounds for both and their ratio.
#
#   benches/ab.sh BASE [ROUNDS] [REGEX]
#   benches/ab.sh 6234611 4 '^(ik_catenary_pose|fk_catenary_pose_default_guess)$'
#   BENCH=dynamics benches/ab.sh 6234611 3 'lumped_40'
#
# BENCH names the criterion target (default: solvers).
set -euo pipefail
base=${1:?usage: benches/ab.sh BASE [ROUNDS] [REGEX]}
rounds=${2:-3}
filter=${3:-'^(catenary_solve_fast_cable|ik_catenary_pose|ik_line_pose|fk_catenary_pose_default_guess|fk_catenary_pose_trajectory_guess|fk_line_pose)$'}
top=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
trap 'git -C "$top" worktree remove --force "$work/base" >/dev/null 2>&1 || true' EXIT
git -C "$top" worktree add -q --detach "$work/base" "$base"
bench_binary() { # the criterion binary cargo builds in $1
  (cd "$1" && CARGO_TARGET_DIR="$1/target" cargo bench -p fastcable-benches --no-run --message-format=json 2>/dev/null) |
    python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] and m.get("executable"):
        print(m["executable"])' "${BENCH:-solvers}"
}
a=$(bench_binary "$work/base")
b=$(bench_binary "$top")
for r in $(seq "$rounds"); do
  for side in base head; do
    bin=$a; [ "$side" = head ] && bin=$b
    home="$work/$side"; mkdir -p "$home"
    (cd "$home" && CRITERION_HOME="$home/criterion" "$bin" --bench "$filter" --measurement-time 3 --warm-up-time 1 --noplot >/dev/null 2>&1)
    # A benchmark's estimates sit at criterion/NAME/new or, in a group,
    # criterion/GROUP/NAME/new.
    (cd "$home/criterion" && find . -path '*/new/estimates.json') | while read -r f; do
      python3 -c "import json,sys; print('$side', sys.argv[1], json.load(open(sys.argv[2]))['median']['point_estimate'])" \
        "$(dirname "$(dirname "${f#./}")")" "$home/criterion/$f"
    done
  done
done > "$work/medians.txt"
cat > "$work/summary.py" <<'PY'
import collections
import statistics
import sys

d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    side, name, value = line.split()
    d[(side, name)].append(float(value))
print("%-40s %12s %12s %10s" % ("benchmark", "base (ns)", "head (ns)", "head/base"))
for name in sorted({n for _, n in d}):
    if not (d[("base", name)] and d[("head", name)]):
        side = "head" if d[("head", name)] else "base"
        print("%-40s %35s" % (name, f"(only in {side})"))
        continue
    a, b = statistics.median(d[("base", name)]), statistics.median(d[("head", name)])
    print("%-40s %12.1f %12.1f %10.3f" % (name, a, b, b / a))
PY
python3 "$work/summary.py" "$work/medians.txt"
