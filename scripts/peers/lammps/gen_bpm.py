#!/usr/bin/env python3
"""Command line for gen_lammps.py (style bpm): two spheres joined by one bond bpm/rotational.

Atom 1 (smaller tag) starts at the origin, atom 2 at (d0, 0, 0) unless
--x2 is given.  Both get a huge mass so that their velocities and spins stay
as set (the dumped forces are then the bond terms alone).  Kinematics come
in phases: --phase N:v1:w1:v2:w2 with each vector as x,y,z; the velocities
are set with `set atom` before each `run N`.

Example (pull + shear + bend + twist, then break):
  gen_bpm.py --phase 200:0,0,0:0,0,0.002:0.001,0.0005,0:0.003,0,0.001 \
             --crit 0.5,0.5,0.5,0.5 > case.in
"""
import argparse
import sys


def vec(s):
    v = [float(t) for t in s.split(",")]
    assert len(v) == 3
    return v


def parse_phase(s):
    n, v1, w1, v2, w2 = s.split(":")
    return {"n": int(n), "v1": vec(v1), "w1": vec(w1), "v2": vec(v2), "w2": vec(w2)}


def build_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--radius", type=float, default=0.5)
    p.add_argument("--x2", type=vec, default=None, help="initial position of atom 2 (default d0,0,0)")
    p.add_argument("--d0", type=float, default=1.0, help="initial centre distance along x")
    p.add_argument("--mass", type=float, default=1e23, help="per-atom mass (huge: kinematic drive)")
    p.add_argument("--dt", type=float, default=0.01)
    p.add_argument("--k", type=vec4, default=[100.0, 40.0, 3.0, 5.0], help="Kr,Ks,Kt,Kb")
    p.add_argument("--crit", type=vec4, default=[1e9, 1e9, 1e9, 1e9], help="Fcr,Fcs,Tct,Tcb")
    p.add_argument("--gamma", type=vec4, default=[0.0, 0.0, 0.0, 0.0], help="gnorm,gslide,groll,gtwist")
    p.add_argument("--smooth", default="no", choices=["yes", "no"])
    p.add_argument("--normalize", default="no", choices=["yes", "no"])
    p.add_argument("--pair", default="none", help="'none' or 'hooke:kn' (pair granular after a break)")
    p.add_argument("--quat1", type=vec4, default=None, help="initial quaternion of atom 1 (w,i,j,k)")
    p.add_argument("--phase", action="append", type=parse_phase, required=True)
    a = p.parse_args(argv)
    a.style = "bpm"
    a.x1 = [0.0, 0.0, 0.0]
    if a.x2 is None:
        a.x2 = [a.d0, 0.0, 0.0]
    a.radius2, a.mass2 = a.radius, a.mass
    return a


def vec4(s):
    v = [float(t) for t in s.split(",")]
    assert len(v) == 4
    return v


def generate(a):
    from gen_lammps import generate_bpm
    return generate_bpm(a)


if __name__ == "__main__":
    sys.path.insert(0, __import__("os").path.dirname(__file__))
    sys.stdout.write(generate(build_args()))
