"""Generate a LIGGGHTS input for a two-particle case, run it, convert its dumps to CSV.

    python3 scripts/peers/liggghts/run_liggghts.py OUTDIR CASE.json [CASE.json ...]

make_input(case) is the one LIGGGHTS generator (scripts/crosscheck uses it too).
Runs `liggghts -in case.in -log none -screen none -nocite` in OUTDIR/<name>/
and writes OUTDIR/<name>.csv: one row per time step (0 = setup), per atom
x, v, f, omega, torque (per-atom dump custom, 17 significant digits), then
the pair's history (shear, and the epsd2 torque if present) from
compute pair/gran/local, signed for i = atom 1.
"""
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "crosscheck"))
from bondlab_xc import dump  # noqa: E402  (the one dump reader)

FMT = "%.17g"


def g(x):
    return FMT % x


def make_input(c):
    m = c["mat"]
    L = []
    a = L.append
    a("atom_style granular")
    a("atom_modify map array")
    a("boundary f f f")
    a("newton off")
    a("communicate single vel yes")
    a("units si")
    a("region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box")
    a("create_box 1 reg")
    a("neighbor %s bin" % g(c["skin"]))
    a("neigh_modify delay 0")
    a("fix m1 all property/global youngsModulus peratomtype %s" % g(m["Y"]))
    a("fix m2 all property/global poissonsRatio peratomtype %s" % g(m["nu"]))
    a("fix m3 all property/global coefficientRestitution peratomtypepair 1 %s" % g(m["e"]))
    a("fix m4 all property/global coefficientFriction peratomtypepair 1 %s" % g(m["mu"]))
    if c["model"] == "hooke":
        a("fix m5 all property/global characteristicVelocity scalar %s" % g(m["charVel"]))
    if c["rolling"] != "off":
        a("fix m6 all property/global coefficientRollingFriction peratomtypepair 1 %s" % g(m["mu_r"]))
    if c["cohesion"] != "off":
        a("fix m7 all property/global cohesionEnergyDensity peratomtypepair 1 %s" % g(m["ced"]))
    ps = "pair_style gran model %s tangential %s" % (c["model"], c["tangential"])
    if c["cohesion"] != "off":
        ps += " cohesion %s" % c["cohesion"]
    if c["rolling"] != "off":
        ps += " rolling_friction %s" % c["rolling"]
    for k, v in c.get("options", {}).items():
        ps += " %s %s" % (k, v)
    a(ps)
    a("pair_coeff * *")
    a("timestep %s" % g(c["dt"]))
    for k, at in enumerate(c["atoms"]):
        a("create_atoms 1 single %s %s %s units box" % tuple(g(x) for x in at["pos"]))
    for k, at in enumerate(c["atoms"]):
        a("set atom %d diameter %s density %s" % (k + 1, g(2 * at["r"]), g(at["density"])))
        a("group a%d id %d" % (k + 1, k + 1))
        if at["mode"] in ("nve", "static"):   # static: a velocity the contact sees, in no integrating fix
            v, w = at.get("vel", [0, 0, 0]), at.get("omega", [0, 0, 0])
            a("set atom %d vx %s vy %s vz %s omegax %s omegay %s omegaz %s" % ((k + 1,) + tuple(g(x) for x in v + w)))
        if at["mode"] == "nve":
            a("fix nve%d a%d nve/sphere" % (k + 1, k + 1))
    segs = c["segments"]
    linear = c.get("drive") == "move_linear"   # fix move linear, made for each run: x = x0 + v (n - n0) dt
    for k, at in enumerate(c["atoms"]):
        if at["mode"] == "move" and not linear:
            for d, comp in enumerate("xyz"):
                a("variable v%s%d equal %s" % (comp, k + 1, g(segs[0]["vel"][k][d])))
            a("fix mv%d a%d move variable NULL NULL NULL v_vx%d v_vy%d v_vz%d" % ((k + 1,) * 5))
    start = 0
    hist = "c_h[4] c_h[5] c_h[6]" + (" c_h[7] c_h[8] c_h[9]" if c["rolling"] == "epsd2" else "")
    a("compute h all pair/gran/local id history")
    a("dump d1 all custom 1 atoms.dump id x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz")
    a('dump_modify d1 sort id format "%%d%s"' % (" %.17g" * 15))
    a("dump d2 all local 1 hist.dump c_h[1] c_h[2] " + hist)
    a('dump_modify d2 format "%s"' % " ".join(["%.17g"] * (2 + len(hist.split()))))
    # segments with "continue": true belong to the previous run command (velocities switch inside the run
    # through step-dependent variables; spins cannot change within a run)
    runs = []
    for s in segs:
        if s.get("continue") and runs:
            if "flip" in s or "flip" in runs[-1][0]:
                raise ValueError("a continued segment cannot be combined with flip")
            if s["omega"] != runs[-1][0]["omega"]:
                raise ValueError("a continued segment cannot change the spins (set only between runs)")
            runs[-1].append(s)
        else:
            runs.append([s])
    for run in runs:
        s = run[0]
        for k, at in enumerate(c["atoms"]):
            if at["mode"] == "move" and linear:
                if len(run) > 1 or "flip" in s:
                    raise ValueError("fix move linear takes one velocity per run")
                a("fix mv%d a%d move linear %s %s %s" % ((k + 1, k + 1) + tuple(g(x) for x in s["vel"][k])))
            elif at["mode"] == "move":
                for d, comp in enumerate("xyz"):
                    if "flip" in s:  # v at step n (evaluated by fix move at the new step number)
                        a('variable v%s%d equal "%s*(1-2*(step>%d))"' % (comp, k + 1, g(s["vel"][k][d]), start + s["flip"]))
                    elif len(run) > 1:  # piecewise in the step number: exactly one factor is 1, the others 0
                        terms, e = [], start
                        for j, sj in enumerate(run):
                            lo, e = e, e + sj["steps"]
                            f = g(sj["vel"][k][d])
                            if j == 0:
                                terms.append("%s*(step<=%d)" % (f, e))
                            elif j == len(run) - 1:
                                terms.append("%s*(step>%d)" % (f, lo))
                            else:
                                terms.append("%s*(step>%d)*(step<=%d)" % (f, lo, e))
                        a('variable v%s%d equal "%s"' % (comp, k + 1, "+".join(terms)))
                    else:
                        a("variable v%s%d equal %s" % (comp, k + 1, g(s["vel"][k][d])))
            if at["mode"] in ("move", "static"):
                a("set atom %d omegax %s omegay %s omegaz %s" % ((k + 1,) + tuple(g(x) for x in s["omega"][k])))
        n = sum(sj["steps"] for sj in run)
        a("run %d" % n)
        if linear:
            for k, at in enumerate(c["atoms"]):
                if at["mode"] == "move":
                    a("unfix mv%d" % (k + 1))
        start += n
    return "\n".join(L) + "\n"


def run_case(outdir, path):
    with open(path) as fh:
        c = json.load(fh)
    wd = os.path.join(outdir, c["name"])
    os.makedirs(wd, exist_ok=True)
    with open(os.path.join(wd, "case.in"), "w") as fh:
        fh.write(make_input(c))
    subprocess.run(["liggghts", "-in", "case.in", "-log", "none", "-screen", "none", "-nocite"], cwd=wd, check=True)
    atoms = dump.rows(os.path.join(wd, "atoms.dump"))
    hist = dump.rows(os.path.join(wd, "hist.dump"))
    nh = 6 if c["rolling"] == "epsd2" else 3
    header = ["step"]
    for k in (1, 2):
        for q in ("x", "v", "f", "omega", "tq"):
            header += ["%s%d_%s" % (q, k, comp) for comp in "xyz"]
    header += ["shear_%s" % comp for comp in "xyz"]
    if nh == 6:
        header += ["rtorque_%s" % comp for comp in "xyz"]
    with open(os.path.join(outdir, c["name"] + ".csv"), "w") as fh:
        fh.write(",".join(header) + "\n")
        for step in sorted(atoms):
            row = [step]
            for r in atoms[step]:
                row += r[1:]
            h = hist.get(step, [])
            if h:
                sgn = 1.0 if int(h[0][0]) == 1 else -1.0
                row += [sgn * x for x in h[0][2:2 + nh]]
            else:
                row += [math.nan] * nh
            fh.write(",".join(repr(float(x)) if not isinstance(x, int) else str(x) for x in row) + "\n")


def main():
    outdir = sys.argv[1]
    os.makedirs(outdir, exist_ok=True)
    for p in sys.argv[2:]:
        run_case(outdir, p)


if __name__ == "__main__":
    main()
