"""Two-particle YADE cases, written as JSON for run_yade.py and mirror_yade.py.

    python3 scripts/peers/yade/cases.py OUTDIR [NAME ...] [--dt 1e-6] [--speed 1]

Every case: sphere 1 and sphere 2 (radius R, equal or not), one material,
a list of segments {steps, vel: [v1, v2], angVel: [w1, w2]} prescribing the
velocities of the fixed spheres. Directions are deliberately skewed so that
every vector component is exercised. `--speed` scales all velocities (so
paths scale; strengths are chosen for speed 1).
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


D = unit([1.0, 0.3, 0.2])            # initial branch direction, sphere 1 -> sphere 2
T1 = unit(cross(D, [0.0, 0.0, 1.0]))  # a tangent
T2 = cross(D, T1)                     # the other tangent
Z = [0.0, 0.0, 0.0]
R1, R2 = 0.01, 0.008


def seg(steps, v2=Z, w2=Z, v1=Z, w1=Z):
    return {"steps": steps, "vel": [v1, v2], "angVel": [w1, w2]}


def bodies(gap, fixed2=True):
    """Sphere 1 at the origin, sphere 2 at distance R1+R2+gap along D."""
    return [
        {"pos": [0.0, 0.0, 0.0], "r": R1, "fixed": True},
        {"pos": scale(D, R1 + R2 + gap), "r": R2, "fixed": fixed2},
    ]


FRICT_MAT = {"young": 1e8, "poisson": 0.3, "density": 2600.0, "frictionAngle": 0.5}


def frict_cases(u):
    c = []
    # approach, slide with spins (normal turns), reverse, separate, re-contact
    c.append({
        "name": "frict_slide", "law": "frict", "mat": FRICT_MAT, "bodies": bodies(2e-6),
        "segments": [
            seg(300, v2=scale(D, -0.05 * u)),
            seg(600, v2=add(scale(T1, 0.05 * u), scale(T2, 0.01 * u)), w2=scale(D, 3.0 * u), w1=scale(T2, 1.0 * u)),
            seg(400, v2=add(scale(T1, -0.06 * u), scale(D, -0.005 * u)), w2=scale(T1, -2.0 * u)),
            seg(400, v2=scale(D, 0.06 * u)),
            seg(300, v2=scale(D, -0.06 * u), w1=scale(T1, 1.0 * u)),
        ],
        "newton": {"damping": 0.2},
    })
    # two materials (harmonic means, min friction angle), no ratcheting correction
    c.append(dict(c[-1], name="frict_slide_mixed_noratchet", mat2={"young": 3e8, "poisson": 0.2, "frictionAngle": 0.4,
                                                                   "density": 7000.0},
                  ig2={"avoidGranularRatcheting": False}))
    # sphere 2 free: oblique impact with spin, local damping, gravity
    b = bodies(2e-6, fixed2=False)
    b[1]["vel"] = add(scale(D, -0.1 * u), scale(T1, 0.03 * u), scale(T2, -0.02 * u))
    b[1]["angVel"] = [5.0 * u, -3.0 * u, 2.0 * u]
    c.append({
        "name": "frict_free", "law": "frict", "mat": FRICT_MAT, "bodies": b,
        "segments": [seg(1500)],
        "newton": {"damping": 0.2, "gravity": [0.0, -3.0, -9.81], "dampGravity": True},
    })
    c.append(dict(c[-1], name="frict_free_nodampgrav",
                  newton={"damping": 0.3, "gravity": [0.0, -3.0, -9.81], "dampGravity": False}))
    return c


def coh_mat(**kw):
    m = dict(FRICT_MAT)
    m.update({"normalCohesion": 1e7, "shearCohesion": 1e7, "momentRotationLaw": True,
              "alphaKr": 2.0, "alphaKtw": 1.5, "fragile": True, "isCohesive": True})
    m.update(kw)
    return m


def coh_path(u):
    """pull, shear, bend, twist, all together (sphere 1 spinning too)."""
    return [
        seg(200, v2=scale(D, 0.02 * u)),
        seg(200, v2=scale(T1, 0.02 * u)),
        seg(300, w2=scale(T2, 2.0 * u)),
        seg(300, w2=scale(D, 2.0 * u)),
        seg(300, v2=add(scale(D, -0.01 * u), scale(T2, 0.01 * u)), w2=add(scale(T1, 1.0 * u), scale(D, -1.0 * u)),
            w1=scale(T2, -1.5 * u), v1=scale(T1, 0.005 * u)),
    ]


def cohfrict_cases(u):
    c = []
    base = {"law": "cohfrict", "bond": True, "bodies": bodies(0.0),
            "ip2": {"setCohesionNow": True}, "newton": {"damping": 0.2}}
    c.append(dict(base, name="coh_total", mat=coh_mat(), segments=coh_path(u),
                  law2={"useIncrementalForm": False}))
    c.append(dict(base, name="coh_incr", mat=coh_mat(), segments=coh_path(u),
                  law2={"useIncrementalForm": True}))
    c.append(dict(base, name="coh_total_mixed", mat=coh_mat(), segments=coh_path(u),
                  mat2={"young": 3e8, "poisson": 0.2, "alphaKr": 0.5, "alphaKtw": 4.0, "frictionAngle": 0.3,
                        "normalCohesion": 2e7, "fragile": False},
                  law2={"useIncrementalForm": False}))
    # spinning from the first iteration: the incremental form (and the shear) count one extra increment at
    # iteration 0, the total form (orientations) does not
    spin0 = [seg(300, w2=add(scale(T2, 2.0 * u), scale(D, 1.0 * u)), v2=scale(T1, 0.01 * u))]
    c.append(dict(base, name="coh_total_spin0", mat=coh_mat(), segments=spin0, bodies=bodies(-3e-6),
                  law2={"useIncrementalForm": False}))
    c.append(dict(base, name="coh_incr_spin0", mat=coh_mat(), segments=spin0, bodies=bodies(-3e-6),
                  law2={"useIncrementalForm": True}))
    # plastic rolling and twisting limits (only meaningful in incremental form)
    c.append(dict(base, name="coh_incr_plastic_moments", mat=coh_mat(etaRoll=0.02, etaTwist=0.01),
                  bodies=bodies(-6e-6),
                  segments=[seg(300, w2=scale(T2, 3.0 * u)), seg(300, w2=scale(D, 3.0 * u)),
                            seg(300, w2=scale(T1, -3.0 * u), v2=scale(D, 0.01 * u))],
                  law2={"useIncrementalForm": True}))
    # fragile, tension break at about step 250 of 500, then re-contact (frictional)
    c.append(dict(base, name="coh_fragile_tension", mat=coh_mat(normalCohesion=1e5, shearCohesion=1e6),
                  segments=[seg(100, v2=scale(T1, 0.01 * u)), seg(500, v2=scale(D, 0.04 * u), w2=scale(T2, 1.0 * u)),
                            seg(700, v2=scale(D, -0.04 * u))]))
    # fragile, shear break under compression, frictional sliding, then pulled apart (erased)
    c.append(dict(base, name="coh_fragile_shear", mat=coh_mat(normalCohesion=1e6, shearCohesion=3e4),
                  segments=[seg(200, v2=scale(D, -0.01 * u)), seg(600, v2=scale(T1, 0.04 * u), w2=scale(T2, 2.0 * u)),
                            seg(300, v2=scale(D, 0.02 * u))]))
    # not fragile: normal plasticity in tension (unp), elastic unloading, shear plasticity, unpMax break
    c.append(dict(base, name="coh_plastic_unpmax", mat=coh_mat(normalCohesion=5e4, shearCohesion=3e4, fragile=False),
                  ip2={"setCohesionNow": True},
                  segments=[seg(300, v2=scale(D, 0.02 * u)), seg(100, v2=scale(D, -0.02 * u)),
                            seg(400, v2=scale(T1, 0.02 * u), w2=scale(D, 1.0 * u)), seg(600, v2=scale(D, 0.02 * u))],
                  unpMax=1e-5))
    # defaults that bite: normalCohesion = shearCohesion = -1 make the adhesions -R^2 (a fragile bond dies as soon as
    # Fn < R^2, here when the pull relieves the initial overlap); a non-fragile bond with unpMax = 0 dies at its first
    # plastic step
    m = {k: v for k, v in coh_mat().items() if k not in ("normalCohesion", "shearCohesion")}
    c.append(dict(base, name="coh_default_cohesion", mat=m, bodies=bodies(-3e-6), segments=coh_path(u)[:2]))
    c.append(dict(base, name="coh_nonfragile_unpmax0", mat=coh_mat(normalCohesion=5e4, fragile=False), segments=coh_path(u)[:2]))
    return c


JCF_MAT = dict(FRICT_MAT, tensileStrength=2.5e4, cohesion=4e4, frictionAngle=0.6, residualFrictionAngle=0.3)


def jcfpm_cases(u):
    c = []
    base = {"law": "jcfpm", "bond": True, "newton": {"damping": 0.2}}
    # initial overlap 2e-6 is the equilibrium (initD); pull to a tensile break, come back (new frictional contact)
    c.append(dict(base, name="jcf_tension", mat=JCF_MAT, bodies=bodies(-2e-6),
                  segments=[seg(200, v2=scale(T2, 0.01 * u)), seg(400, v2=scale(D, 0.03 * u)),
                            seg(700, v2=scale(D, -0.03 * u), w2=scale(T1, 1.0 * u))]))
    # compress, shear to a shear break, keep sliding (intact friction angle!), pull apart (erased while overlapping)
    c.append(dict(base, name="jcf_shear", mat=JCF_MAT, bodies=bodies(-2e-6),
                  segments=[seg(200, v2=scale(D, -0.02 * u)), seg(700, v2=scale(T1, 0.08 * u), w2=scale(D, 2.0 * u)),
                            seg(300, v2=scale(D, 0.02 * u))]))
    # in tension, shear: strength c*A + Fn tan(phi) with Fn < 0; break while D < 0 erases at once
    c.append(dict(base, name="jcf_tension_shear", mat=JCF_MAT, bodies=bodies(1e-6),
                  segments=[seg(100, v2=scale(D, 0.03 * u)), seg(600, v2=scale(T1, 0.05 * u))]))
    # different JCFpmMat.type: the bond is only frictional from the start (erased in tension)
    c.append(dict(base, name="jcf_types_differ", mat=JCF_MAT, mat2={"type": 1, "young": 2e8, "poisson": 0.25},
                  bodies=bodies(-2e-6),
                  segments=[seg(200, v2=scale(D, -0.02 * u)), seg(300, v2=scale(T1, 0.03 * u)), seg(300, v2=scale(D, 0.02 * u))]))
    return c


def all_cases(u):
    cs = frict_cases(u) + cohfrict_cases(u) + jcfpm_cases(u)
    for c in cs:
        c.setdefault("ig2", {})
        c.setdefault("law2", {})
        c.setdefault("ip2", {})
    return cs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("names", nargs="*", help="case names (default: all)")
    ap.add_argument("--dt", type=float, default=1e-6)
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
