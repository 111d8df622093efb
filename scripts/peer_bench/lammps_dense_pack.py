#!/usr/bin/env python3
"""Writes LAMMPS's version of fixtures/bench_dense_pack_linear.toml and optionally runs and times it.

    python3 scripts/peer_bench/lammps_dense_pack.py OUTDIR [--run LMP] [--steps N] [--np N] [--dt DT]

The input comes from scripts/peer_bench/scenes.py (write_lammps: the scene read from the fixture,
pair gran/hooke/history with bondlab's k_n and k_t, viscous damping for bondlab's local damping,
six granular walls, gravity; radii from Python's generator, same distribution and seed). --dt
defaults to bondlab's "auto" step for this scene (run.json of `bondlab run`); scripts/bench_peers.sh
reads it from a bondlab run instead. With --run, runs LMP on one rank, or on --np ranks with the
mpiexec beside LMP (set LD_LIBRARY_PATH for the PyPI wheel), and prints the loop time,
particle-steps per second and the number of touching sphere-sphere contacts at the end."""
import argparse
import os
import pathlib
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "crosscheck"))
import scenes  # noqa: E402
from bondlab_xc import dump  # noqa: E402

FIXTURE = os.path.join(HERE, "..", "..", "fixtures", "bench_dense_pack_linear.toml")

ap = argparse.ArgumentParser()
ap.add_argument("outdir")
ap.add_argument("--run", metavar="LMP", help="LAMMPS executable to run the case with")
ap.add_argument("--steps", type=int, default=2000)
ap.add_argument("--np", type=int, default=1, help="MPI ranks (runs the mpiexec next to LMP)")
ap.add_argument("--dt", type=float, default=1.1748920819258004e-6, help="time step, s (bondlab's auto step)")
args = ap.parse_args()
out = pathlib.Path(args.outdir)
scenes.write_lammps(FIXTURE, str(out), args.steps, args.dt)

if args.run:
    log = out / "log.lammps"
    cmd = [args.run, "-in", "case.in", "-screen", "none", "-log", log.name]
    if args.np > 1:
        cmd = [str(pathlib.Path(args.run).parent / "mpiexec"), "-np", str(args.np)] + cmd
    subprocess.run(cmd, cwd=out, check=True)
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log.read_text())
    loop, procs, steps, natoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    (final,) = dump.read(str(out / "final.dump")).values()
    cols = [final.columns.index(c) for c in ("x", "y", "z", "radius")]
    pts = [tuple(r[c] for c in cols) for r in final.rows]
    print(f"LAMMPS: {natoms} atoms, {steps} steps on {procs} rank(s): loop time {loop:.3f} s, "
          f"{natoms * steps / loop:.4g} particle-steps/s, {scenes.touching_pairs(pts)} sphere-sphere contacts at the end")
