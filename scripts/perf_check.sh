#!/usr/bin/env bash
# Bit-identity check for performance work: runs small, fully recorded
# versions of the benchmark scenes (scripts/perf_check_scenes.py) and the
# embedded demo with the release binary, into DIR; with a second argument
# REF (an earlier DIR), compares every output file but run.json with cmp.
#
#   scripts/perf_check.sh out/check_before
#   ... change the engine ...
#   scripts/perf_check.sh out/check_after out/check_before
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?usage: perf_check.sh DIR [REF]}
ref=${2:-}
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/bondlab
python3 scripts/perf_check_scenes.py "$dir/scenes"
for s in dense bonded bonded_pull dense_midstep bonded_midstep bonded_pull_midstep; do
    "$bin" run "$dir/scenes/$s.toml" --out "$dir/$s" --quiet > /dev/null
done
"$bin" demo --out "$dir/demo" --quiet > /dev/null
if [ -n "$ref" ]; then
    status=0
    for s in dense bonded bonded_pull dense_midstep bonded_midstep bonded_pull_midstep demo; do
        for f in "$ref/$s"/*; do
            name=$(basename "$f")
            [ "$name" = run.json ] && continue
            if ! cmp -s "$f" "$dir/$s/$name"; then
                echo "DIFFERS: $s/$name"
                status=1
            fi
        done
    done
    [ $status = 0 ] && echo "bit-identical to $ref"
    exit $status
fi
