#!/usr/bin/env python3
"""Generate a LAMMPS input: two spheres joined by one bond bpm/rotational.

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
    return p.parse_args(argv)


def vec4(s):
    v = [float(t) for t in s.split(",")]
    assert len(v) == 4
    return v


def generate(a):
    from lmpcommon import dump_block
    x2 = a.x2 if a.x2 is not None else [a.d0, 0.0, 0.0]
    L = []
    L.append("units lj\natom_style bpm/sphere\nboundary f f f\nnewton on off\n"
             "comm_modify vel yes\natom_modify map array\n")
    L.append("region box block -5 5 -5 5 -5 5\n"
             "create_box 1 box bond/types 1 extra/bond/per/atom 2 extra/special/per/atom 4\n")
    L.append("create_atoms 1 single 0 0 0\ncreate_atoms 1 single %.17g %.17g %.17g\n" % tuple(x2))
    L.append("set atom * diameter %.17g\nset atom * mass %.17g\n" % (2 * a.radius, a.mass))
    if a.quat1 is not None:
        # `set quat` takes an axis and an angle in degrees; give the raw quaternion instead
        import math
        w, i, j, k = a.quat1
        ang = 2.0 * math.degrees(math.acos(max(-1.0, min(1.0, w))))
        s = math.sqrt(max(0.0, 1.0 - w * w)) or 1.0
        L.append("set atom 1 quat %.17g %.17g %.17g %.17g\n" % (i / s, j / s, k / s, ang))
    L.append("neighbor 0.5 bin\nneigh_modify every 1 delay 0 check no\n")
    if a.pair == "none":
        L.append("pair_style zero %.17g\npair_coeff * *\n" % (4 * a.radius))
    else:
        kind, kn = a.pair.split(":")
        assert kind == "hooke"
        L.append("pair_style granular\n"
                 "pair_coeff * * hooke %s 0.0 tangential linear_nohistory 0.0 0.0 damping velocity\n" % kn)
    L.append("bond_style zero\nbond_coeff 1\ncreate_bonds single/bond 1 1 2\n")
    L.append("special_bonds lj 0 1 1 coul 1 1 1\n")
    L.append("bond_style bpm/rotational smooth %s normalize %s\n" % (a.smooth, a.normalize))
    L.append("bond_coeff 1 %s %s %s\n" % (" ".join("%.17g" % v for v in a.k),
                                          " ".join("%.17g" % v for v in a.crit),
                                          " ".join("%.17g" % v for v in a.gamma)))
    L.append("fix 1 all nve/bpm/sphere\ntimestep %.17g\n" % a.dt)
    L.append("thermo 0\nthermo_modify lost ignore lost/bond ignore\n")
    L.append(dump_block())
    for ph in a.phase:
        L.append("set atom 1 vx %.17g vy %.17g vz %.17g omega %.17g %.17g %.17g\n" % tuple(ph["v1"] + ph["w1"]))
        L.append("set atom 2 vx %.17g vy %.17g vz %.17g omega %.17g %.17g %.17g\n" % tuple(ph["v2"] + ph["w2"]))
        L.append("run %d\n" % ph["n"])
    return "".join(L)


if __name__ == "__main__":
    sys.path.insert(0, __import__("os").path.dirname(__file__))
    sys.stdout.write(generate(build_args()))
