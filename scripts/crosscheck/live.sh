#!/usr/bin/env bash
# The live cross-check: run every case of fixtures/cases/ in each peer it
# lists, afresh (scripts/crosscheck/run.py, with the mirror check), replay
# it through bondlab against those fresh outputs (`bondlab crosscheck`),
# and write the report with PNG overlays.
#
#   scripts/crosscheck/live.sh [OUT] [CASE ...]     (OUT default out/live)
#
# Writes OUT/reference/<peer>/<case>.* (the fresh peer outputs, same form
# as the committed reference/), OUT/report/report.{md,csv},
# OUT/report/histories/ and OUT/report/plots/<peer>/<case>.png.
# Exits non-zero if a peer fails, a mirror disagrees with its peer, or
# bondlab disagrees with a peer beyond the case's tolerance. Also compares
# the fresh outputs with the committed references: a peer whose output
# moved (a new version, a changed generator) is named.
# Needs the peers (scripts/crosscheck/install_peers.sh) and a release build.
set -uo pipefail
cd "$(dirname "$0")/../.."
export LMP_PREFIX=${LMP_PREFIX:-$PWD/target/peers/lammps}
OUT=${1:-out/live}
shift || true
PY="$LMP_PREFIX/bin/python"
[ -x "$PY" ] || PY=python3
start=$(date +%s)
rm -rf "$OUT/reference" "$OUT/report"
mkdir -p "$OUT/reference" "$OUT/logs"
if [ $# -gt 0 ]; then cases=("$@"); else
    cases=(); for f in fixtures/cases/*.toml; do cases+=("$(basename "$f" .toml)"); done
fi
# case/peer jobs, two at a time (two cores here)
jobs_file="$OUT/logs/jobs.txt"
: > "$jobs_file"
for c in "${cases[@]}"; do
    peers=$(python3 -c "
import sys; sys.path.insert(0, 'scripts/crosscheck')
from bondlab_xc import caseio
print(' '.join(caseio.load(caseio.find_case('$c', '.')).peers))") || { echo "$c: bad case file" >&2; exit 1; }
    for p in $peers; do echo "$c $p" >> "$jobs_file"; done
done
export OUT
xargs -P 2 -L 1 sh -c 'python3 scripts/crosscheck/run.py "$0" "$1" --out "$OUT/reference" > "$OUT/logs/$0.$1.log" 2>&1 || echo "$0/$1" >> "$OUT/logs/failed.txt"' < "$jobs_file"
peer_end=$(date +%s)
status=0
if [ -s "$OUT/logs/failed.txt" ]; then
    echo "peer runs FAILED: $(tr '\n' ' ' < "$OUT/logs/failed.txt") (logs in $OUT/logs/)" >&2
    status=1
fi
echo "ran $(wc -l < "$jobs_file") peer jobs in $((peer_end - start)) s"
# fresh against committed: does a peer still compute what it computed?
"$PY" scripts/crosscheck/drift.py reference "$OUT/reference" || status=1
cargo build --release --quiet || exit 1
names=()
[ $# -gt 0 ] && names=("${cases[@]}")
./target/release/bondlab crosscheck "${names[@]}" --strict --reference "$OUT/reference" --out "$OUT/report" || status=1
"$PY" scripts/crosscheck/plot.py "$OUT/report" || status=1
echo "live cross-check done in $(( $(date +%s) - start )) s; report: $OUT/report/report.md"
exit $status
