#!/usr/bin/env bash
# Regenerate every reference: each case of fixtures/cases/ in each peer its
# [case].peers lists, written to reference/<peer>/<case>.{contacts,particles}.csv
# and .provenance.json, each checked against the peer's Python mirror
# (assemblies, which have no mirror: by their balance and integration checks).
#
#   scripts/crosscheck/regenerate.sh [CASE ...]      (default: all cases)
#
# Needs yade, liggghts and LAMMPS in $LMP_PREFIX (default target/peers/lammps). Runs
# the cases one after the other (2 cores here; YADE needs ~1.5 s to start).
# Removes references whose case file is gone. Exits non-zero, listing them,
# if any case failed (peer failure, missing output, unmet [expect], or a
# mirror disagreement beyond what docs/peers/*.md promise).
set -u
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
start=$(date +%s)
if [ $# -gt 0 ]; then
    cases=("$@")
else
    cases=()
    for f in fixtures/cases/*.toml; do cases+=("$(basename "$f" .toml)"); done
    # stale references: no case file any more
    for d in reference/yade reference/liggghts reference/lammps; do
        [ -d "$d" ] || continue
        for f in "$d"/*.provenance.json; do
            [ -e "$f" ] || continue
            c=$(basename "$f" .provenance.json)
            if [ ! -e "fixtures/cases/$c.toml" ]; then
                echo "removing stale reference $d/$c.*"
                rm -f "$d/$c".contacts.csv "$d/$c".particles.csv "$d/$c".provenance.json
            fi
        done
    done
fi
failed=()
n=0
for c in "${cases[@]}"; do
    peers=$(python3 -c "
import sys; sys.path.insert(0, 'scripts/crosscheck')
from bondlab_xc import caseio
print(' '.join(caseio.load(caseio.find_case('$c', '$ROOT')).peers))") || { failed+=("$c (case file)"); continue; }
    for p in $peers; do
        n=$((n + 1))
        if ! python3 scripts/crosscheck/run.py "$c" "$p"; then
            failed+=("$c/$p")
        fi
    done
done
end=$(date +%s)
echo "regenerated $n references in $((end - start)) s"
python3 scripts/crosscheck/summary.py > reference/SUMMARY.md && echo "wrote reference/SUMMARY.md"
if [ ${#failed[@]} -gt 0 ]; then
    echo "FAILED (${#failed[@]}): ${failed[*]}" >&2
    exit 1
fi
