#!/usr/bin/env python3
"""Command line for gen_lammps.py (style granular): two spheres in contact under pair granular (or the
classic gran/hooke/history), atom_style sphere, fix nve/sphere.

Atom 1 at the origin, atom 2 at --x2 (default: touching along x with the
overlap --overlap).  Kinematics in phases like gen_bpm.py:
  --phase N:v1:w1:v2:w2      (vectors as x,y,z; set before each `run N`)
With --mass huge (default 1e23) the spheres follow the set velocities; with
a moderate mass they move under the contact forces (a dynamic check of the
integrator).

Model strings (pair granular):
  --normal hooke:k:damp | hertz:k:damp | hertz/material:E:damp:nu
  --damping viscoelastic | velocity | mass_velocity | coeff_restitution | tsuji
  --tangential linear_history:k:xt:mu | mindlin:k|NULL:xt:mu | linear_nohistory:xt:mu
  --rolling sds:k:gamma:mu     --twisting marshall | sds:k:gamma:mu
  --limit_damping
Classic:  --classic kn,kt|NULL,gamman,gammat|NULL,xmu,dampflag

Example (load normally, then slide to the Coulomb limit):
  gen_gran.py --normal hooke:1000:0 --damping velocity \
     --tangential linear_history:800:0:0.5 \
     --phase 50:0,0,0:0,0,0:-0.002,0,0:0,0,0 --phase 200:0,0,0:0,0,0:0,0.003,0:0,0,0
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
    p.add_argument("--radius2", type=float, default=None)
    p.add_argument("--overlap", type=float, default=0.0, help="initial overlap along x")
    p.add_argument("--x2", type=vec, default=None)
    p.add_argument("--mass", type=float, default=1e23)
    p.add_argument("--mass2", type=float, default=None)
    p.add_argument("--dt", type=float, default=0.001)
    p.add_argument("--normal", default="hooke:1000:0")
    p.add_argument("--damping", default=None)
    p.add_argument("--tangential", default="linear_history:800:0:0.5")
    p.add_argument("--rolling", default=None)
    p.add_argument("--twisting", default=None)
    p.add_argument("--limit_damping", action="store_true")
    p.add_argument("--classic", default=None, help="gran/hooke/history args kn,kt,gn,gt,xmu,dampflag")
    p.add_argument("--phase", action="append", type=parse_phase, required=True)
    a = p.parse_args(argv)
    if a.radius2 is None:
        a.radius2 = a.radius
    if a.mass2 is None:
        a.mass2 = a.mass
    if a.x2 is None:
        a.x2 = [a.radius + a.radius2 - a.overlap, 0.0, 0.0]
    a.style = "granular"
    a.x1 = [0.0, 0.0, 0.0]
    return a


def generate(a):
    from gen_lammps import generate_granular
    return generate_granular(a)


if __name__ == "__main__":
    sys.path.insert(0, __import__("os").path.dirname(__file__))
    sys.stdout.write(generate(build_args()))
