#!/usr/bin/env bash
# The 10,000-grain figures of docs/lab-tests.md: one genesis per shape
# (cylinder 50 x 100 mm, disc 50 x 25 mm, prism 40 x 40 x 80 mm), then each
# test on it with the embedded Ding & Zhang law. Outputs in out/ten_k/.
#   scripts/lab/ten_k.sh            # all
#   scripts/lab/ten_k.sh table      # the markdown table of what ran
set -euo pipefail
cd "$(dirname "$0")/../.."
root=out/ten_k
if [ "${1:-}" = table ]; then
    python3 - "$root" <<'PY'
import json, sys
from pathlib import Path
root = Path(sys.argv[1])
print("| test | specimen | grains | bonds | genesis (s) | strength (MPa) | E (GPa) | nu | cracks (tension/shear) | rate (1/s) | steps | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for test, shape in (("ucs", "cylinder"), ("tension", "cylinder"), ("brazilian", "disc"), ("triaxial", "prism")):
    f = root / test / "summary.json"
    if not f.exists():
        continue
    s = json.loads(f.read_text())
    sp = json.loads((root / f"{shape}.json").read_text())["report"]
    gt = (root / f"{shape}_genesis_time.txt").read_text().split()[-1]
    m = s.get("moduli") or {}
    e = f"{m['young_modulus']/1e9:.2f}" if m else "-"
    nu = f"{m['poisson_ratio']:.3f}" if m else "-"
    name = test + (f" ({s['confinement']/1e6:g} MPa)" if s.get("confinement") else "")
    print(f"| {name} | {shape} | {sp['particles']} | {sp['bonds']} | {float(gt):.0f} | {s['peak_stress']/1e6:.2f} | {e} | {nu} "
          f"| {s['cracks']['total']} ({s['cracks']['tension']}/{s['cracks']['shear']}) | {s['options']['strain_rate']} "
          f"| {s['steps']} | {s['wall_time_s']:.0f} |")
PY
    exit 0
fi
cargo build --release --quiet
bin=target/release/bondlab
mkdir -p "$root"
genesis() { # SHAPE VESSEL
    [ -f "$root/$1.json" ] && return 0
    cat > "$root/$1.toml" <<TOML
[specimen]
vessel = $2
count = 10000
seed = 1
target = { stress = 1e5 }
packing_modulus = 30e9
TOML
    /usr/bin/time -f "%e" -o "$root/$1_genesis_time.txt" "$bin" genesis "$root/$1.toml" --out "$root/$1.json" | tee "$root/$1_genesis.log"
}
test_on() { # TEST SHAPE ARGS...
    local t=$1 shape=$2; shift 2
    [ -f "$root/$t/summary.json" ] && grep -q '"completed"' "$root/$t/summary.json" && return 0
    "$bin" test "$t" "$root/$shape.json" --out "$root/$t" --quiet "$@" | tee "$root/$t.log"
}
genesis cylinder '{ shape = "cylinder", diameter = 0.05, height = 0.1 }'
test_on ucs cylinder --strain-rate 1.0
test_on tension cylinder --strain-rate 1.0
genesis disc '{ shape = "disc", diameter = 0.05, thickness = 0.025 }'
test_on brazilian disc --strain-rate 1.0
genesis prism '{ shape = "prism", size = [0.04, 0.04, 0.08] }'
test_on triaxial prism --strain-rate 1.0 --confinement 5e6
