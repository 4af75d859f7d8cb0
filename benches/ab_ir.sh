#!/usr/bin/env bash
# Side-by-side instruction counts of two commits: the FAST single-pose paths
# of benches/src/bin/ir_paths.rs, built against BASE's fastcable-core (in a
# worktree) and against the working tree's, each run N and 2N times under
# valgrind's callgrind; per call = (Ir(2N) - Ir(N)) / N, so start-up cancels.
# Counts are exact and repeatable where wall-clock medians on a shared
# machine move by tens of percent; they count work, not cache misses.
#
#   benches/ab_ir.sh BASE [N]
#   benches/ab_ir.sh 3250613
set -euo pipefail
base=${1:?usage: benches/ab_ir.sh BASE [N]}
n=${2:-200}
command -v valgrind >/dev/null || { echo "needs valgrind (apt install valgrind)" >&2; exit 1; }
top=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
trap 'git -C "$top" worktree remove --force "$work/base-src" >/dev/null 2>&1 || true' EXIT
git -C "$top" worktree add -q --detach "$work/base-src" "$base"
build() { # $1 side, $2 source tree: a crate of ir_paths.rs on that tree's core
  local crate="$work/$1"
  mkdir -p "$crate/src"
  cp "$top/benches/src/bin/ir_paths.rs" "$crate/src/main.rs"
  cp "$2/Cargo.lock" "$crate/"
  cat >"$crate/Cargo.toml" <<TOML
[package]
name = "ir_paths"
version = "0.0.0"
edition = "2021"
publish = false
[dependencies]
fastcable-core = { path = "$2/crates/fastcable-core" }
[profile.release]
lto = "thin"
codegen-units = 1
[workspace]
TOML
  (cd "$crate" && CARGO_TARGET_DIR="$crate/target" cargo build --release -q)
  echo "$crate/target/release/ir_paths"
}
a=$(build base "$work/base-src")
b=$(build head "$top")
count() { # $1 binary, $2 path, $3 calls: instructions of the whole run
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$1" "$2" "$3" 2>&1 |
    awk '/Collected/ {print $4}'
}
printf '%-16s %14s %14s %10s\n' path "base Ir/call" "head Ir/call" head/base
for path in catenary_solve ik_catenary ik_line fk_default fk_trajectory fk_line; do
  k=$n
  [ "$path" = catenary_solve ] || [ "$path" = ik_line ] && k=$((10 * n))
  per=()
  for bin in "$a" "$b"; do
    one=$(count "$bin" "$path" "$k")
    two=$(count "$bin" "$path" $((2 * k)))
    per+=("$(python3 -c "print(($two - $one) / $k)")")
  done
  python3 -c "import sys; a, b = map(float, sys.argv[2:]); print(f'{sys.argv[1]:16s} {a:14.1f} {b:14.1f} {b / a:10.4f}')" "$path" "${per[@]}"
done
