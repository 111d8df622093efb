#!/usr/bin/env bash
# Alternate two builds on the two benchmark scenes, run by run, so that a
# shared machine's load falls on both alike; prints particle-steps/s.
#   scripts/bench_alternate.sh REF_BINARY [NEW_BINARY]   (NEW: target/release/bondlab)
set -eu
cd "$(dirname "$0")/.."
REF=${1:?the reference binary}
NEW=${2:-target/release/bondlab}
for scene in fixtures/bench_dense_pack_linear.toml fixtures/bench_bonded_lattice_dz.toml; do
  for i in 1 2 3; do
    for tag in ref new; do
      if [ $tag = ref ]; then bin=$REF; else bin=$NEW; fi
      out=target/bench_alternate/$tag/$(basename $scene .toml)/$i
      $bin run $scene --out $out --quiet >/dev/null
      python3 -c "import json;r=json.load(open('$out/run.json'));print('$tag $(basename $scene .toml) $i', '%.4g'%r['particle_steps_per_second'])"
    done
  done
done
