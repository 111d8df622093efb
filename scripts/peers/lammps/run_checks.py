#!/usr/bin/env python3
"""Run every confirmation case of docs/peers/lammps.md and print a table of the
max relative difference (LAMMPS vs the Python re-implementation) per case.

  python3 scripts/peers/lammps/run_checks.py     (LAMMPS in target/peers/lammps, or LMP_PREFIX)

Relative error = |ref - lmp| / max(|lmp|, 1e-6 * largest |lmp| of that kind).
Each run is a few hundred steps of two atoms (about 0.3 s each).
"""
import contextlib
import io
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_bpm  # noqa: E402
import check_gran  # noqa: E402

BPM = [
    ("pull", "--phase 100:0,0,0:0,0,0:0.001,0,0:0,0,0"),
    ("compress", "--phase 100:0,0,0:0,0,0:-0.001,0,0:0,0,0"),
    ("shear", "--phase 100:0,0,0:0,0,0:0,0.002,0.001:0,0,0"),
    ("bend (spin 2 about y)", "--phase 100:0,0,0:0,0,0:0,0,0:0,0.05,0"),
    ("bend (spin 1 z, 2 y)", "--phase 100:0,0,0:0,0,0.03:0,0,0:0,-0.02,0"),
    ("twist", "--phase 100:0,0,0:0.04,0,0:0,0,0:-0.03,0,0"),
    ("combined, 3 phases", "--phase 60:0,0,0:0,0,0.02:0.002,0.001,0:0.03,0,0.01 "
     "--phase 60:0,0.001,0:0.01,0.02,0:-0.001,0,0.002:0,-0.03,0.02 --phase 60:0,0,0:0,0,0:0,0,0:0.05,0.05,0.05"),
    ("bond along -x, combined", "--x2=-1,0,0 --phase 100:0,0,0:0.01,0,0.03:0.001,0.002,0:0.03,0,0.01"),
    ("break: tension (step 51)", "--phase 100:0,0,0:0,0,0:0.001,0,0:0,0,0 --crit 0.05055,1e9,1e9,1e9"),
    ("break: shear (step 61)", "--phase 100:0,0,0:0,0,0:0,0.002,0:0,0,0 --crit 1e9,0.0484,1e9,1e9"),
    ("break: bend (step 41)", "--phase 100:0,0,0:0,0,0:0,0,0:0,0.05,0 --crit 1e9,1e9,1e9,0.10125"),
    ("break: twist (step 31)", "--phase 100:0,0,0:0.04,0,0:0,0,0:-0.03,0,0 --crit 1e9,1e9,0.06405,1e9"),
    ("no break: compression adds strength", "--phase 100:0,0,0:0,0,0:-0.0005,0.002,0:0,0,0 --crit 0.05,0.0484,1e9,1e9"),
    ("break in overlap, then pair hooke", "--d0 0.98 --pair hooke:1000 --phase 100:0,0,0:0,0,0:0,0.002,0:0,0,0 --crit 1e9,0.0484,1e9,1e9"),
    ("smooth yes + damping + normalize", "--smooth yes --normalize yes --gamma 0.3,0.2,0.1,0.05 "
     "--phase 80:0,0.001,0:0.01,0,0.02:0.002,0.001,-0.001:0.03,-0.02,0.01 --crit 0.3,0.3,0.3,0.3"),
]

DYN = "--mass 0.5 --mass2 0.3 --radius2 0.4 --x2 0.9,0.0,0.0 --dt 0.0005 --phase 150:0,0,0:0.05,0,0.1:-0.5,0.05,0.02:0.1,-0.2,0.3"
GRAN = [
    ("hooke/linear_history: load then slide to Coulomb (kinematic)",
     "--normal hooke:1000:0 --damping velocity --tangential linear_history:800:0:0.5 "
     "--phase 50:0,0,0:0,0,0:-0.002,0,0:0,0,0 --phase 200:0,0,0:0,0,0:0,0.003,0:0,0,0"),
    ("hooke/viscoelastic/linear_history xt (dynamic)", "--normal hooke:1000:0.5 --tangential linear_history:700:0.5:0.4 " + DYN),
    ("hooke/viscoelastic, all-slip oblique (dynamic)",
     "--mass 0.5 --mass2 0.3 --radius2 0.4 --x2 0.9,0.05,0.02 --dt 0.0005 --normal hooke:1000:0.5 "
     "--tangential linear_history:700:0.5:0.4 --phase 120:0,0,0:0,0,1:-0.5,0.3,0.1:0.5,-2,3"),
    ("hertz/material+mindlin NULL+sds+marshall (dynamic)",
     "--normal hertz/material:1e5:0.3:0.3 --tangential mindlin:NULL:0.6:0.4 --rolling sds:5:0.02:0.1 --twisting marshall " + DYN),
    ("same, rolling/twisting slip (dynamic)",
     "--mass 0.5 --mass2 0.3 --radius2 0.4 --x2 0.9,0.05,0.02 --dt 0.0005 --normal hertz/material:1e5:0.3:0.3 "
     "--tangential mindlin:NULL:0.6:0.4 --rolling sds:50:0.2:0.1 --twisting marshall --phase 150:0,0,0:1,0,2:-0.5,0.3,0.1:0.5,-2,3"),
    ("hertz+mindlin k: load then slide (kinematic)",
     "--normal hertz:20000:0 --damping velocity --tangential mindlin:15000:0:0.5 "
     "--phase 50:0,0,0:0,0,0:-0.002,0,0:0,0,0 --phase 200:0,0,0:0,0,0:0,0.003,0.001:0,0,0"),
    ("hooke + sds rolling + sds twisting, spin (kinematic)",
     "--overlap 0.001 --normal hooke:1000:0 --damping velocity --tangential linear_history:800:0:0.5 "
     "--rolling sds:20:0:0.05 --twisting sds:5:0:0.02 --phase 300:0,0,0:0.01,0.02,0:0,0,0:-0.01,0,0.03"),
    ("hertz/material coeff_restitution (dynamic)",
     "--normal hertz/material:1e5:0.7:0.3 --damping coeff_restitution --tangential mindlin:NULL:1.0:0.4 " + DYN),
    ("hooke tsuji (dynamic)", "--normal hooke:1000:0.7 --damping tsuji --tangential linear_history:700:0.5:0.4 " + DYN),
    ("hertz mass_velocity mindlin (dynamic)", "--normal hertz:20000:0.4 --damping mass_velocity --tangential mindlin:15000:0.5:0.4 " + DYN),
    ("velocity damping, separating: attractive Fn (dynamic)",
     "--mass 0.5 --overlap 0.01 --normal hooke:1000:50 --damping velocity --tangential linear_history:500:0.5:0.4 "
     "--dt 0.0005 --phase 100:0,0,0:0,0,0:0.3,0.1,0:0,0,0"),
    ("same with limit_damping (Fntot clamped at 0)",
     "--mass 0.5 --overlap 0.01 --normal hooke:1000:50 --damping velocity --tangential linear_history:500:0.5:0.4 "
     "--limit_damping --dt 0.0005 --phase 100:0,0,0:0,0,0:0.3,0.1,0:0,0,0"),
    ("classic gran/hooke/history NULL NULL (dynamic)", "--classic 1000,NULL,50,NULL,0.4,1 " + DYN),
    ("classic: load then slide (kinematic)",
     "--classic 1000,NULL,0,NULL,0.5,1 --phase 50:0,0,0:0,0,0:-0.002,0,0:0,0,0 --phase 200:0,0,0:0,0,0:0,0.003,0:0,0,0"),
]


def quiet(fn, args):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        out = fn(args.split())
    return out, buf.getvalue()


def main():
    worst = {"bpm/rotational": 0.0, "granular": 0.0}
    print("%-62s %-10s %-10s %s" % ("case", "force", "torque", "notes"))
    for name, args in BPM:
        res, txt = quiet(check_bpm.main, args)
        note = txt.split("\n")[0].split("ref break step ")[1].split("  first")[0]
        print("%-62s %-10.2e %-10.2e break=%s" % ("bpm: " + name, res["force"]["max_rel"], res["torque"]["max_rel"], note))
        worst["bpm/rotational"] = max(worst["bpm/rotational"], res["force"]["max_rel"], res["torque"]["max_rel"])
    for name, args in GRAN:
        (res, lmp, ref), txt = quiet(check_gran.main, args)
        counts = txt.split("ref counts ")[1].split("\n")[0]
        print("%-62s %-10.2e %-10.2e %s" % ("gran: " + name, res["force"]["max_rel"], res["torque"]["max_rel"], counts))
        worst["granular"] = max(worst["granular"], res["force"]["max_rel"], res["torque"]["max_rel"])
    print("worst per law:", worst)


if __name__ == "__main__":
    main()
