#!/usr/bin/env bash
# Side-by-side benchmark of bondlab and its peers on the same scenes, the
# programs alternated run by run; prints each ratio with its spread
# (docs/performance.md has the table and the method).
#
#   scripts/bench_peers.sh [--quick] [--rounds N] [--out DIR] [--groups dense,bonded,replay_lammps,replay_yade]
#
# --quick: fewer steps and two rounds (a few minutes; CI or a reader can run
# it). Needs a release build (made here) and the peers where they are to be
# compared (scripts/crosscheck/install_peers.sh installs them as .ci/run
# does; a peer that is not installed is left out). Outputs and logs go to
# target/bench_peers/ by default, the figures to its results.json.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
export LMP_PREFIX=${LMP_PREFIX:-$PWD/target/peers/lammps}
exec python3 scripts/peer_bench/bench_peers.py "$@"
