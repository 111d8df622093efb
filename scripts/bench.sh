#!/usr/bin/env bash
# The speed baseline of docs/performance.md: builds the release binary and
# runs the two benchmark scenes RUNS times each (default 3), printing
# particle-steps per second, wall time, contacts, bonds and neighbour
# rebuilds from each run.json, then the median and spread per scene.
#
#   scripts/bench.sh [RUNS] [OUTDIR]
#
# Outputs go to OUTDIR (default target/bench). Timings need a quiet
# machine (the engine runs on every core): before each run the script waits,
# up to two minutes, for a second in which the CPUs are at least 90% idle,
# and prints the idle share it saw and the load average.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
outdir=${2:-target/bench}
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/bondlab
scenes=(fixtures/bench_dense_pack_linear.toml fixtures/bench_bonded_lattice_dz.toml)
# Percentage of CPU time idle over the next second, from /proc/stat.
idle_pct() {
    local a b
    read -r -a a < /proc/stat
    sleep 1
    read -r -a b < /proc/stat
    local total=0 k
    for k in 1 2 3 4 5 6 7 8; do total=$((total + b[k] - a[k])); done
    echo $((100 * (b[4] + b[5] - a[4] - a[5]) / (total > 0 ? total : 1)))
}
wait_quiet() {
    local i idle
    for i in $(seq 1 120); do
        idle=$(idle_pct)
        [ "$idle" -ge 90 ] && break
    done
    echo "$idle"
}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
for scene in "${scenes[@]}"; do
    name=$(basename "$scene" .toml)
    for i in $(seq 1 "$runs"); do
        out="$outdir/$name/run$i"
        idle=$(wait_quiet)
        echo "idle ${idle}%, load average $(cut -d' ' -f1-3 /proc/loadavg): $bin run $scene --out $out --quiet"
        "$bin" run "$scene" --out "$out" --quiet > /dev/null
        python3 - "$out/run.json" "$name" "$i" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"  {sys.argv[2]} run {sys.argv[3]}: {r['particle_steps_per_second']:.4g} particle-steps/s, "
      f"{r['wall_time_s']:.2f} s wall, {r['particles']} particles, {r['steps_done']} steps, "
      f"contacts {r['contacts_at_end']}, bonds {r['bonds']} ({r['bonds_broken']} broken), "
      f"rebuilds {r['neighbor_rebuilds']}")
PY
    done
    python3 - "$outdir/$name" "$runs" "$name" <<'PY'
import json, statistics, sys
v = sorted(json.load(open(f"{sys.argv[1]}/run{i}/run.json"))["particle_steps_per_second"]
           for i in range(1, int(sys.argv[2]) + 1))
m = statistics.median(v)
print(f"{sys.argv[3]}: median {m:.4g} particle-steps/s over {len(v)} runs, "
      f"spread {v[0]:.4g} to {v[-1]:.4g} ({100 * (v[-1] - v[0]) / m:.1f}% of the median)")
PY
done
