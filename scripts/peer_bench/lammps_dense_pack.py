#!/usr/bin/env python3
"""Writes a LAMMPS input equivalent to fixtures/bench_dense_pack_linear.toml,
for the peer ratio in docs/performance.md, and optionally runs and times it.

    python3 scripts/peer_bench/lammps_dense_pack.py OUTDIR [--run LMP] [--steps N]

writes OUTDIR/pack.data (the same 20 x 20 x 20 hexagonal close-packed sites,
1.99 mm apart, radii uniform in [0.99, 1.00] mm drawn with Python's random,
seed 11: the same distribution as bondlab's draw, not the same numbers) and
OUTDIR/case.in: pair gran/hooke/history (the classic Hooke contact with
shear history, friction 0.5), the same normal stiffness as bondlab's linear
contact for two 1 mm spheres (k_n = E* pi R^2 / (2 R) with E* = 1e8 Pa) and
k_t = k_n / 2.5, viscous contact damping (gamma_n = 1e5 /s, about 0.3 of
critical, gamma_t = gamma_n / 2, in place of bondlab's local damping, which
LAMMPS lacks; with no damping at all the granular walls give NaN forces),
six granular walls at bondlab's wall planes, gravity, the same time step,
a 0.198 mm skin
(bondlab's default, 0.2 of the smallest radius) checked every step, and
2,000 steps. With --run, runs LMP on one rank, or on --np ranks with the
mpiexec beside LMP (set LD_LIBRARY_PATH for the PyPI wheel), and prints the loop time, particle-steps per second and the
number of touching sphere-sphere contacts at the end."""
import argparse
import math
import pathlib
import random
import re
import subprocess

ap = argparse.ArgumentParser()
ap.add_argument("outdir")
ap.add_argument("--run", metavar="LMP", help="LAMMPS executable to run the case with")
ap.add_argument("--steps", type=int, default=2000)
ap.add_argument("--np", type=int, default=1, help="MPI ranks (runs the mpiexec next to LMP)")
args = ap.parse_args()
out = pathlib.Path(args.outdir)
out.mkdir(parents=True, exist_ok=True)

# The scene, as in fixtures/bench_dense_pack_linear.toml.
n, s, radius, spread, density = 20, 1.99e-3, 1.0e-3, 0.01, 2500.0
modulus, kappa, friction = 1.0e8, 2.5, 0.5
dt = 1.1748920819258004e-6  # bondlab's "auto" step for this scene (run.json)
walls = {"x": (-1.0e-3, 40.8e-3), "y": (-1.0e-3, 34.32e-3), "z": (-1.0e-3, 31.88e-3)}

rng = random.Random(11)
atoms = []
dy, dz = s * math.sqrt(3) / 2, s * math.sqrt(2 / 3)
for k in range(n):
    ox, oy = (0.5 * s, s * math.sqrt(3) / 6) if k % 2 else (0.0, 0.0)
    for j in range(n):
        row = 0.5 * s if j % 2 else 0.0
        for i in range(n):
            r = radius * (1.0 - spread * rng.random())
            atoms.append((i * s + row + ox, j * dy + oy, k * dz, r))

pad = 2.0e-3
lo = {a: w[0] - pad for a, w in walls.items()}
hi = {a: w[1] + pad for a, w in walls.items()}
with open(out / "pack.data", "w") as f:
    f.write("dense pack for the bondlab peer ratio\n\n")
    f.write(f"{len(atoms)} atoms\n1 atom types\n\n")
    for a in "xyz":
        f.write(f"{lo[a]!r} {hi[a]!r} {a}lo {a}hi\n")
    f.write("\nAtoms # sphere\n\n")
    for i, (x, y, z, r) in enumerate(atoms, 1):
        f.write(f"{i} 1 {2 * r!r} {density!r} {x!r} {y!r} {z!r}\n")

kn = modulus * math.pi * radius * radius / (2 * radius)
kt = kn / kappa
skin = 0.2 * radius * (1.0 - spread)
gamma_n = 1.0e5
gran = f"{kn!r} {kt!r} {gamma_n!r} {gamma_n / 2!r} {friction!r} 1"
wall_lines = "\n".join(
    f"fix wall_{a} all wall/gran hooke/history {gran} {a}plane {w[0]!r} {w[1]!r}" for a, w in walls.items()
)
(out / "case.in").write_text(f"""# Written by scripts/peer_bench/lammps_dense_pack.py
units si
atom_style sphere
atom_modify map array
boundary f f f
newton off
comm_modify vel yes
read_data pack.data
pair_style gran/hooke/history {gran}
pair_coeff * *
neighbor {skin!r} bin
neigh_modify delay 0 every 1 check yes
{wall_lines}
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
timestep {dt!r}
thermo {args.steps}
run {args.steps}
write_dump all custom final.dump id x y z radius modify format float %.17g
""")

if args.run:
    log = out / "log.lammps"
    cmd = [args.run, "-in", "case.in", "-screen", "none", "-log", log.name]
    if args.np > 1:
        cmd = [str(pathlib.Path(args.run).parent / "mpiexec"), "-np", str(args.np)] + cmd
    subprocess.run(cmd, cwd=out, check=True)
    text = log.read_text()
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    loop, procs, steps, natoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    # Touching sphere-sphere pairs at the end, from the final dump (cell grid).
    lines = (out / "final.dump").read_text().splitlines()
    start = lines.index(next(x for x in lines if x.startswith("ITEM: ATOMS"))) + 1
    pts = [tuple(map(float, x.split()[1:5])) for x in lines[start:]]
    h = 2.0 * radius
    cells = {}
    for i, (x, y, z, r) in enumerate(pts):
        cells.setdefault((int(x // h), int(y // h), int(z // h)), []).append(i)
    contacts = 0
    for (cx, cy, cz), members in cells.items():
        for ddx in (-1, 0, 1):
            for ddy in (-1, 0, 1):
                for ddz in (-1, 0, 1):
                    for j in cells.get((cx + ddx, cy + ddy, cz + ddz), ()):
                        for i in members:
                            if i < j:
                                xi, yi, zi, ri = pts[i]
                                xj, yj, zj, rj = pts[j]
                                if (xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2 < (ri + rj) ** 2:
                                    contacts += 1
    print(f"LAMMPS: {natoms} atoms, {steps} steps on {procs} rank(s): loop time {loop:.3f} s, "
          f"{natoms * steps / loop:.4g} particle-steps/s, {contacts} sphere-sphere contacts at the end")
