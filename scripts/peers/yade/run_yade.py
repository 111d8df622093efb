# Run two-particle cases in YADE and write one CSV per case.
#
#   yade -n -x scripts/peers/yade/run_yade.py OUTDIR CASE.json [CASE.json ...]
#
# A case (see cases.py) gives two spheres, one material, the law options, the
# Newton options and a schedule of prescribed velocities for the fixed
# spheres. Every iteration a PyRunner placed just before NewtonIntegrator
# records O.forces, the states and the interaction, then sets the velocities
# that NewtonIntegrator will use to move the fixed spheres in this iteration.
# Several cases run in one process (YADE takes ~1.5 s to start).
#
# This file is also the one YADE generator: gen_yade.py copies everything
# above the CLI marker below into a standalone script for one case.
import json
import math
import os
import sys

from yade import *  # noqa: F401,F403  (O, engines, materials, utils)
from yade import utils

def r17(x):
    return repr(float(x))


def vec(v):
    return Vector3(float(v[0]), float(v[1]), float(v[2]))


class Recorder:
    def __init__(self, case):
        self.case = case
        self.rows = []
        self.seg_end = []
        n = 0
        for s in case["segments"]:
            n += s["steps"]
            self.seg_end.append(n)
        self.nsteps = n

    def segment(self, it):
        for k, e in enumerate(self.seg_end):
            if it < e:
                return self.case["segments"][k]
        return self.case["segments"][-1]

    def set_velocities(self, it):
        seg = self.segment(it)
        for k, b in enumerate(self.case["bodies"]):
            if b.get("fixed", True):
                O.bodies[k].state.vel = vec(seg["vel"][k])
                O.bodies[k].state.angVel = vec(seg["angVel"][k])

    def record(self):
        it = O.iter
        row = [it]
        for k in range(2):
            st = O.bodies[k].state
            f = O.forces.f(k)
            t = O.forces.t(k)
            q = st.ori
            row += list(f) + list(t) + list(st.pos) + list(st.vel) + list(st.angVel)
            row += [q[3], q[0], q[1], q[2]]  # minieigen Quaternion indexes x,y,z,w
        i = O.interactions[0, 1] if O.interactions.has(0, 1) else None
        law = self.case["law"]
        if i is not None and i.isReal:
            g, p = i.geom, i.phys
            row += [1, g.penetrationDepth] + list(g.normal) + list(p.normalForce) + list(p.shearForce)
            if law == "cohfrict":
                row += list(p.moment_twist) + list(p.moment_bending) + [p.unp, int(p.cohesionBroken)]
            elif law == "jcfpm":
                row += [int(p.isCohesive), p.FnMax, p.FsMax]
        else:
            row += [0] + [math.nan] * 10
            if law == "cohfrict":
                row += [math.nan] * 8
            elif law == "jcfpm":
                row += [math.nan] * 3
        self.rows.append(row)
        self.set_velocities(it)

    def header(self):
        h = ["iter"]
        for k in (1, 2):
            for name in ("f", "t", "pos", "vel", "angVel"):
                h += ["%s%d_%s" % (name, k, c) for c in "xyz"]
            h += ["ori%d_%s" % (k, c) for c in "wxyz"]
        h += ["real", "un", "nx", "ny", "nz", "Fn_x", "Fn_y", "Fn_z", "Fs_x", "Fs_y", "Fs_z"]
        law = self.case["law"]
        if law == "cohfrict":
            h += ["Mt_x", "Mt_y", "Mt_z", "Mb_x", "Mb_y", "Mb_z", "unp", "cohesionBroken"]
        elif law == "jcfpm":
            h += ["isCohesive", "FnMax", "FsMax"]
        return h


REC = None


def record_step():
    REC.record()


def run_case_dict(case, csv_path):
    """Build the scene of `case` (a cases.py dict), run it, write csv_path."""
    global REC
    O.reset()
    O.dt = case["dt"]
    law = case["law"]
    m = dict(case["mat"])
    if law == "frict":
        mat = FrictMat(**m)
        ig2 = Ig2_Sphere_Sphere_ScGeom(**case.get("ig2", {}))
        ip2 = Ip2_FrictMat_FrictMat_FrictPhys()
        law2 = Law2_ScGeom_FrictPhys_CundallStrack(**case.get("law2", {}))
    elif law == "cohfrict":
        mat = CohFrictMat(**m)
        ig2 = Ig2_Sphere_Sphere_ScGeom6D(**case.get("ig2", {}))
        ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(**case.get("ip2", {}))
        law2 = Law2_ScGeom6D_CohFrictPhys_CohesionMoment(**case.get("law2", {}))
    elif law == "jcfpm":
        mat = JCFpmMat(**m)
        ig2 = Ig2_Sphere_Sphere_ScGeom(**case.get("ig2", {}))
        ip2 = Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(**case.get("ip2", {}))
        law2 = Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(**case.get("law2", {}))
    else:
        raise ValueError(law)
    mids = [O.materials.append(mat)]
    if "mat2" in case:  # sphere 2 of another material: the Ip2 mixing rules
        m.update(case["mat2"])
        mids.append(O.materials.append(type(mat)(**m)))
    else:
        mids.append(mids[0])
    for b, mid in zip(case["bodies"], mids):
        s = utils.sphere(vec(b["pos"]), b["r"], fixed=b.get("fixed", True), material=mid)
        O.bodies.append(s)
    for k, b in enumerate(case["bodies"]):
        O.bodies[k].state.vel = vec(b.get("vel", case["segments"][0]["vel"][k]))
        O.bodies[k].state.angVel = vec(b.get("angVel", case["segments"][0]["angVel"][k]))
    REC = Recorder(case)
    nw = case.get("newton", {})
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([ig2], [ip2], [law2]),
        PyRunner(command="record_step()", iterPeriod=1, initRun=True),
        NewtonIntegrator(damping=nw.get("damping", 0.2), gravity=vec(nw.get("gravity", [0, 0, 0])),
                         dampGravity=nw.get("dampGravity", True)),
    ]
    if case.get("bond", False):
        utils.createInteraction(0, 1)
        if "unpMax" in case:  # a CohFrictPhys attribute, default 0: set on the bond itself
            O.interactions[0, 1].phys.unpMax = case["unpMax"]
    done = 0
    for start in case.get("stages", []):   # a new stage: velocities set, then O.run (its Ig2 counts them at once)
        O.run(start - done, True)
        REC.set_velocities(start)
        done = start
    O.run(REC.nsteps - done, True)
    name = csv_path
    with open(name, "w") as fh:
        fh.write(",".join(REC.header()) + "\n")
        for r in REC.rows:
            fh.write(",".join(r17(x) if isinstance(x, float) else str(x) for x in r) + "\n")
    print("wrote", name, len(REC.rows), "rows")


def run_case(outdir, path):
    with open(path) as fh:
        case = json.load(fh)
    run_case_dict(case, os.path.join(outdir, case["name"] + ".csv"))


# ---- CLI (gen_yade.py copies nothing from here on) ----
OUT = sys.argv[1]
CASES = sys.argv[2:]
os.makedirs(OUT, exist_ok=True)
for c in CASES:
    run_case(OUT, c)
