#!/usr/bin/env bash
# Measurements of docs/lab-tests.md: the scatter of UCS and T over genesis
# seeds, and the convergence of their means with the particle count.
#
#   scripts/lab/study.sh seeds [N_SEEDS] [COUNT]   # default 5 seeds of 2,000 grains
#   scripts/lab/study.sh sizes [COUNT...]          # default 2000 5000 10000 20000
#   scripts/lab/study.sh table                     # the markdown tables of what ran
#
# Each specimen is the default cylinder (50 x 100 mm, uniform radii 1.66,
# 0.1 MPa locked-in stress, packing modulus 30 GPa) with the given count and
# seed; each test uses the embedded Ding & Zhang law and default options, with
# the bond strengths drawn with the same seed. Outputs under out/study/.
# Release build; one test at a time.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=${BONDLAB_BIN:-target/release/bondlab}  # a copy keeps a long study on one build
root=out/study
run_one() { # DIR COUNT SEED
    local dir=$1 count=$2 seed=$3
    mkdir -p "$dir"
    if [ ! -f "$dir/specimen.json" ]; then
        sed -e "s/^count = .*/count = $count/" -e "s/^seed = .*/seed = $seed/" \
            fixtures/lab/specimen_ucs_2k.toml > "$dir/specimen.toml"
        /usr/bin/time -f "%e" -o "$dir/genesis_time.txt" \
            "$bin" genesis "$dir/specimen.toml" --out "$dir/specimen.json" > "$dir/genesis.log"
    fi
    for t in ucs tension; do
        [ -f "$dir/$t/summary.json" ] && grep -q '"completed"' "$dir/$t/summary.json" && continue
        "$bin" test "$t" "$dir/specimen.json" --bond-seed "$seed" --out "$dir/$t" --quiet > "$dir/$t.log"
    done
}
case "${1:-}" in
    seeds)
        n=${2:-5}; count=${3:-2000}
        for s in $(seq 1 "$n"); do run_one "$root/seeds_$count/seed_$s" "$count" "$s"; done ;;
    sizes)
        shift; counts=${*:-2000 5000 10000 20000}
        for c in $counts; do run_one "$root/sizes/n_$c" "$c" 1; done ;;
    table)
        python3 scripts/lab/summarize.py "$root" ;;
    *) echo "usage: $0 seeds [N [COUNT]] | sizes [COUNT...] | table" >&2; exit 2 ;;
esac
