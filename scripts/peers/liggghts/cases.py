"""Two-particle LIGGGHTS cases, written as JSON for run_liggghts.py and mirror_liggghts.py.

    python3 scripts/peers/liggghts/cases.py OUTDIR [NAME ...] [--dt 2e-6] [--speed 1]

Atom 1 (tag 1, radius R1) sits at the origin; atom 2 (tag 2, radius R2) at
distance R1 + R2 + gap along a skewed direction D. An atom is "static" (no
integrator: velocity zero, spin as set), "move" (fix move variable with
velocity variables: v = V, x += dt v; spin as set, never integrated) or "nve"
(fix nve/sphere). Segments give, for each run command, the velocity of the
"move" atoms and the spin of the "static"/"move" atoms.
"""
import argparse
import json
import math
import os


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def scale(v, s):
    return [c * s for c in v]


def add(*vs):
    return [sum(c) for c in zip(*vs)]


D = unit([1.0, 0.3, 0.2])
T1 = unit(cross(D, [0.0, 0.0, 1.0]))
T2 = cross(D, T1)
Z = [0.0, 0.0, 0.0]
R1, R2 = 0.01, 0.008

MAT = {"Y": 1e7, "nu": 0.3, "e": 0.6, "mu": 0.5, "mu_r": 0.1, "ced": 1e5, "charVel": 1.0}


def seg(steps, v2=Z, w2=Z, w1=Z, flip=None):
    """flip: after this many steps of the segment the move velocities reverse (same run command)."""
    s = {"steps": steps, "vel": [Z, v2], "omega": [w1, w2]}
    if flip is not None:
        s["flip"] = flip
    return s


def atoms(gap, mode2="move"):
    return [
        {"pos": [0.0, 0.0, 0.0], "r": R1, "density": 2500.0, "mode": "static"},
        {"pos": scale(D, R1 + R2 + gap), "r": R2, "density": 2500.0, "mode": mode2},
    ]


def driven_path(u):
    """approach, slide with spins, reverse and unload, separate and re-contact within one run, load."""
    return [
        seg(1200, v2=scale(D, -0.05 * u)),
        seg(1500, v2=add(scale(T1, 0.05 * u), scale(T2, 0.01 * u)), w2=add(scale(D, 3.0 * u), scale(T2, 2.0 * u)),
            w1=scale(T1, 1.0 * u)),
        seg(1000, v2=add(scale(T1, -0.06 * u), scale(D, 0.01 * u)), w2=scale(T1, -2.0 * u)),
        seg(2000, v2=scale(D, 0.1 * u), flip=1000),            # out of contact and back, in one run
        seg(800, v2=scale(D, -0.05 * u), w1=scale(T2, 1.5 * u)),
    ]


def all_cases(u):
    c = []
    base = {"mat": MAT, "atoms": atoms(1e-5), "segments": driven_path(u), "skin": 1e-3,
            "tangential": "history", "cohesion": "off", "rolling": "off", "options": {}}
    c.append(dict(base, name="lig_hooke_slide", model="hooke"))
    c.append(dict(base, name="lig_hooke_full", model="hooke", cohesion="sjkr", rolling="epsd2"))
    c.append(dict(base, name="lig_hertz_slide", model="hertz"))
    c.append(dict(base, name="lig_hertz_full", model="hertz", cohesion="sjkr", rolling="epsd2"))
    c.append(dict(base, name="lig_hertz_cdt", model="hertz", rolling="cdt"))
    # options: limitForce on, no tangential damping, kt = 2/7 kn (hooke), a fast pull-off (damping > elastic)
    c.append(dict(base, name="lig_hooke_options", model="hooke", cohesion="sjkr", rolling="epsd2",
                  options={"limitForce": "on", "tangential_damping": "off", "ktToKnUser": "on"},
                  segments=driven_path(u)[:3] + [seg(400, v2=scale(D, 0.5 * u))]))
    # a tiny skin: the neighbour list is rebuilt during the separation, so the history is dropped
    c.append(dict(base, name="lig_hooke_smallskin", model="hooke", cohesion="sjkr", rolling="epsd2", skin=2e-5))
    # atom 2 free (nve/sphere): oblique impact with spin
    a = atoms(1e-5, mode2="nve")
    a[1]["vel"] = add(scale(D, -0.2 * u), scale(T1, 0.05 * u), scale(T2, -0.03 * u))
    a[1]["omega"] = [20.0 * u, -10.0 * u, 5.0 * u]
    free = dict(base, atoms=a, segments=[seg(2000, w1=scale(T2, 2.0 * u))])
    c.append(dict(free, name="lig_hooke_nve", model="hooke", cohesion="sjkr", rolling="epsd2"))
    c.append(dict(free, name="lig_hertz_nve", model="hertz", cohesion="sjkr", rolling="epsd2"))
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("names", nargs="*")
    ap.add_argument("--dt", type=float, default=2e-6)
    ap.add_argument("--speed", type=float, default=1.0)
    a = ap.parse_args()
    os.makedirs(a.outdir, exist_ok=True)
    out = []
    for c in all_cases(a.speed):
        if a.names and c["name"] not in a.names:
            continue
        c["dt"] = a.dt
        p = os.path.join(a.outdir, c["name"] + ".json")
        with open(p, "w") as fh:
            json.dump(c, fh, indent=1)
        out.append(p)
    print("\n".join(out))


if __name__ == "__main__":
    main()
