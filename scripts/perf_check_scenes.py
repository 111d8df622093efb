#!/usr/bin/env python3
"""Writes small, fully recorded versions of the two benchmark scenes, for
checking that a performance change leaves results bit-identical.

    python3 scripts/perf_check_scenes.py OUTDIR

writes OUTDIR/dense.toml (2,197 spheres, linear, 500 steps),
OUTDIR/bonded.toml (2,197 spheres, Ding & Zhang, compressed, 500 steps) and
OUTDIR/bonded_pull.toml (the same lattice pulled apart fast, so bonds break
within the run), and the same three with leap-frog and the mid-step
increment geometry (OUTDIR/*_midstep.toml). Every particle and every pair is recorded every 100 steps,
with energies. The sizes are above the engine's parallel chunk sizes, so
the parallel paths run. Run each with `bondlab run` and compare the CSV files with
`cmp` before and after a change (see scripts/perf_check.sh)."""
import math
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
out = pathlib.Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)


def hcp_extent(n, s):
    dy, dz = s * math.sqrt(3) / 2, s * math.sqrt(2 / 3)
    xs, ys, zs = [], [], []
    for k in range(n[2]):
        ox, oy = (0.5 * s, s * math.sqrt(3) / 6) if k % 2 else (0.0, 0.0)
        for j in range(n[1]):
            row = 0.5 * s if j % 2 else 0.0
            for i in range(n[0]):
                xs.append(i * s + row + ox)
                ys.append(j * dy + oy)
                zs.append(k * dz)
    return max(xs), max(ys), max(zs)


def recorded(text, steps):
    text = re.sub(r"(?m)^steps = \d+", f"steps = {steps}", text)
    text = text[: text.index("[output]")]
    return text + '[output]\nevery = 100\npairs = "all"\nparticles = "all"\nenergy = true\n'


dense = (root / "fixtures/bench_dense_pack_linear.toml").read_text()
dense = dense.replace("count = [20, 20, 20]", "count = [13, 13, 13]")
x, y, z = hcp_extent((13, 13, 13), 1.99e-3)
dense = dense.replace("point = [40.8e-3, 0.0, 0.0]", f"point = [{x + 1e-3!r}, 0.0, 0.0]")
dense = dense.replace("point = [0.0, 34.32e-3, 0.0]", f"point = [0.0, {y + 1e-3!r}, 0.0]")
dense = dense.replace("point = [0.0, 0.0, 31.88e-3]", f"point = [0.0, 0.0, {z + 1e-3!r}]")
(out / "dense.toml").write_text(recorded(dense, 500))

bonded = (root / "fixtures/bench_bonded_lattice_dz.toml").read_text()
bonded = bonded.replace("count = [20, 20, 25]", "count = [13, 13, 13]")
_, _, z = hcp_extent((13, 13, 13), 2.0e-3)
bonded = bonded.replace("min = [-1.0, -1.0, 39.1e-3], max = [1.0, 1.0, 39.3e-3]",
                        f"min = [-1.0, -1.0, {z - 1e-4!r}], max = [1.0, 1.0, {z + 1e-4!r}]")
(out / "bonded.toml").write_text(recorded(bonded, 500))
pull = bonded.replace("velocity = [0.0, 0.0, -0.5]", "velocity = [0.0, 0.0, 20.0]")
(out / "bonded_pull.toml").write_text(recorded(pull, 500))

# The same three with the mid-step increment geometry and leap-frog.
for name, text in (("dense", dense), ("bonded", bonded), ("bonded_pull", pull)):
    variant = text.replace('integrator = "velocity_verlet"', 'integrator = "leapfrog"\nincrement_geometry = "midstep"')
    assert variant != text
    (out / f"{name}_midstep.toml").write_text(recorded(variant, 500))
