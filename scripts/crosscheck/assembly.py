"""Assemblies (3..100 particles): the peer inputs, the conversion of the peers' output, and the checks.

A case with more than two [[particle]] tables is an assembly (caseio.Case.assembly). Its peer inputs are
written here, not by the two-particle generators of scripts/peers/ (whose mirrors and checks stay
two-particle, and whose inputs stay byte for byte what they were); peer_yade.py, peer_liggghts.py and
peer_lammps.py hand an assembly over to this module.

What each peer reports per pair, and how the reference gets the force and pure moment on b (id_b > id_a):

- YADE: every real interaction, as the law left it: normalForce + shearForce is the force on id2 (the law
  applies -(Fn + Fs) to id1 and +(Fn + Fs) to id2), moment_twist + moment_bending the pure moment on id2
  (CohFrict with moments, cohesion intact). Exact: these are the applied values.
- LIGGGHTS: `compute pair/gran/local id force torque` in a local dump. That compute re-runs the pair at dump
  time without a history update (docs/peers/liggghts.md, 6), with the end-of-step velocities; its force is
  the applied one only if no force depends on velocities: restitution = 1 (no normal or tangential
  damping), no cohesion, no rolling. The generator refuses anything else for an assembly. Then the
  recomputed force equals the applied force to the last bit, except on a sliding contact, where the reset
  shear is turned back into a force (-kt (-Ft/kt)): an ulp.
- LAMMPS pair granular: `compute pair/local dist fx fy fz p1 p2 p3 cutoff radius` (pair granular's single():
  Fntot n + fs on i) with `compute property/local patom1 patom2 cutoff radius` for the ids, both at dump
  time; exact under the same condition (no damping: normal_damping = tangential_damping = 0, no rolling or
  twisting), refused otherwise.
- LAMMPS bpm/rotational: no per-bond output is reliable (peer-codes.md; compute bond/local gives no torques),
  so the bond forces and torques are peeled off the per-atom forces and torques of a bond graph that is a
  forest, with no other interaction (no pair force): a leaf's only bond carries its whole force and torque;
  its partner then gets -F and the torque r x F_b - T_b (r = x_a - x_b; bpm/rotational's shear torque is
  (r/2) x F_s on each atom), which are taken off the partner before it is peeled in turn. Exact for the
  leaves' bonds, otherwise within a few ulps of the forces and torques met on the way.

Every assembly reference is checked on every step (`balance`): the pair forces on each particle plus its
gravity (free particles) must give the particle's force in particles.csv, and likewise the torques (YADE,
LAMMPS bpm; LIGGGHTS reports the pair torque on i); the worst residual, relative to the particle's largest
force, is stored in the provenance.
"""
import math
import os

import common
from common import fail
from schema import ZERO, add, cross, dot, mul, norm, sub

# ------------------------------------------------------------------ the converted form


class AStep:
    """One step of an assembly: p[i] = {x, v, w, f, t} for every particle; pairs[(a, b)] (a < b) =
    {F (on b), M (pure moment on b), intact (True/False for a declared bond, None otherwise), touching,
    scalars (fn, fs, mt, mb when the peer stores them)}; and optionally extra per-pair data (tq_a) for
    the balance check."""
    __slots__ = ("step", "p", "pairs")

    def __init__(self, step, p, pairs):
        self.step = step
        self.p = p
        self.pairs = pairs


def image(case, xa, xb):
    """xb at its image nearest to xa in a periodic case's cell [0, size) (every axis periodic); xb itself
    otherwise. Positions are unwrapped in every peer's output (YADE's state.pos; LAMMPS's xu)."""
    if getattr(case, "periodic", None) is None:
        return xb
    return [xb[d] - case.periodic[d] * round((xb[d] - xa[d]) / case.periodic[d]) for d in range(3)]


def contact_rows(case, steps):
    """AStep list -> contacts.csv rows: every declared bond (bonded, then broken for ever after) and every
    touching unbonded pair, one row per pair and step, sorted by (id_a, id_b)."""
    radii = [q["radius"] for q in case.particles]
    bonds = set(case.bonds)
    broken = set()
    rows = []
    for s in steps:
        keys = set(k for k, d in s.pairs.items() if d["touching"] or d["intact"] is not None) | bonds
        for (a, b) in sorted(keys):
            d = s.pairs.get((a, b))
            xa = s.p[a]["x"]
            xb = image(case, xa, s.p[b]["x"])
            dd = sub(xb, xa)
            dist = norm(dd)
            n = mul(dd, 1.0 / dist)
            overlap = radii[a] + radii[b] - dist
            if (a, b) in bonds:
                intact = d is not None and d["intact"]
                if not intact:
                    broken.add((a, b))
                state = "broken" if (a, b) in broken else "bonded"
            else:
                state = "contact"
            if d is None:
                F, M, sc = ZERO, ZERO, {}
            else:
                F, M, sc = d["F"], d["M"], d.get("scalars") or {}
            fn = sc.get("fn")
            if fn is None:
                fn = dot(F, n)
            fs = sc.get("fs")
            if fs is None:
                fs = norm(sub(F, mul(n, dot(F, n))))
            mt = sc.get("mt")
            if mt is None:
                mt = dot(M, n)
            mb = sc.get("mb")
            if mb is None:
                mb = norm(sub(M, mul(n, dot(M, n))))
            rows.append([s.step, s.step * case.dt, a, b, state] + list(F) + list(M) + [fn, fs, mt, mb, overlap])
    return rows


def masses(case):
    return [(4.0 / 3) * math.pi * q["radius"] ** 3 * q["density"] for q in case.particles]


def balance(case, steps, torque_from_pairs):
    """Per step and particle: |f_i - (sum of pair forces on i) - m g (free)| / max_n |f_i|, the worst over the
    run, and the same for torques when torque_from_pairs(step, i) -> the pair torques on i (or None)."""
    m = masses(case)
    worst_f, at_f = 0.0, None
    worst_t, at_t = 0.0, None
    n = len(case.particles)
    fscale = [0.0] * n
    tscale = [0.0] * n
    for s in steps:
        for i in range(n):
            fscale[i] = max(fscale[i], norm(s.p[i]["f"]))
            tscale[i] = max(tscale[i], norm(s.p[i]["t"]))
    big_f = max(fscale) or 1.0
    big_t = max(tscale) or 1.0
    for s in steps:
        acc = [[0.0, 0.0, 0.0] for _ in range(n)]
        for (a, b), d in s.pairs.items():
            acc[b] = add(acc[b], d["F"])
            acc[a] = sub(acc[a], d["F"])
        for i in range(n):
            g = mul(case.gravity, m[i]) if case.particles[i]["motion"] == "free" else ZERO
            r = norm(sub(s.p[i]["f"], add(acc[i], g))) / max(fscale[i], 1e-3 * big_f)
            if r > worst_f:
                worst_f, at_f = r, (s.step, i)
        if torque_from_pairs is not None:
            for i in range(n):
                t = torque_from_pairs(s, i)
                if t is None:
                    continue
                r = norm(sub(s.p[i]["t"], t)) / max(tscale[i], 1e-3 * big_t)
                if r > worst_t:
                    worst_t, at_t = r, (s.step, i)
    out = {"force_residual": worst_f, "force_residual_at": at_f}
    if torque_from_pairs is not None:
        out["torque_residual"] = worst_t
        out["torque_residual_at"] = at_t
    return out


def curve_summary(case, curve):
    """The curve's events (rows step, time, fx, fy, fz, bonds_intact at every step): the first step with fewer
    intact bonds than at step 0, the bonds left at the end, and the peak of the axial force (fz, compression of
    the grip positive)."""
    n0 = curve[0][5]
    first = next((r[0] for r in curve if r[5] < n0), None)
    peak = max(curve, key=lambda r: r[4])
    return {"ids": case.curve, "bonds_at_step_0": n0, "bonds_at_last_step": curve[-1][5], "first_break": first,
            "peak_fz": peak[4], "peak_step": peak[0]}


def pair_events(case, crow):
    """State changes per pair (appear, disappear, bonded -> broken), counted, with the first few (a selective
    case: between its recorded steps)."""
    prev = {}
    present_prev = set()
    changes = []
    by_step = {}
    for step in case.peer_steps():
        by_step[step] = {}
    for r in crow:
        by_step[r[0]][(r[2], r[3])] = r[4]
    counts = []
    for step in sorted(by_step):
        cur = by_step[step]
        counts.append(sum(1 for v in cur.values() if v == "contact"))
        if step > 0:
            for k in sorted(set(cur) | present_prev):
                a, b = prev.get(k, "none"), cur.get(k, "none")
                if a != b:
                    changes.append({"step": step, "pair": list(k), "from": a, "to": b})
        prev = cur
        present_prev = set(cur)
    first = by_step[min(by_step)]
    return {"pairs_at_step_0": {"bonded": sum(1 for v in first.values() if v == "bonded"),
                                "contact": sum(1 for v in first.values() if v == "contact")},
            "contacts_min": min(counts), "contacts_max": max(counts), "contacts_last": counts[-1],
            "pairs_ever": len(set(k for d in by_step.values() for k in d)),
            "state_changes": len(changes), "first_changes": changes[:20],
            "breaks": [c for c in changes if c["to"] == "broken"][:20]}


def _r(x):
    return repr(float(x))


def _g(x):
    return "%.17g" % x


def _box(case, margin):
    lo = [min(q["position"][d] - q["radius"] for q in case.particles) - margin for d in range(3)]
    hi = [max(q["position"][d] + q["radius"] for q in case.particles) + margin for d in range(3)]
    return lo, hi


def _header(case, peer, comment, run_line):
    return "".join("%s %s\n" % (comment, line) for line in (
        "Generated by scripts/crosscheck/generate.py (assembly.py) from %s (sha256 %s)."
        % (os.path.relpath(case.path, common.ROOT), case.sha256),
        "Do not edit: change the case file and regenerate.",
        "Run: " + run_line))


# ------------------------------------------------------------------ YADE

YADE_TEMPLATE = r'''
import json
import math
import sys

from yade import *  # noqa: F401,F403
from yade import utils


def vec(v):
    return Vector3(float(v[0]), float(v[1]), float(v[2]))


def r17(x):
    return repr(float(x))


ENDS = []
_n = 0
for _s in CASE["segments"]:
    _n += _s["steps"]
    ENDS.append(_n)
NSTEPS = _n
LAW = CASE["law"]
PROWS = []
IROWS = []
CROWS = []
RECORD = set(CASE["record_steps"]) if CASE.get("record_steps") is not None else None
CURVE = CASE.get("curve")


def segment(it):
    for k, e in enumerate(ENDS):
        if it < e:
            return CASE["segments"][k]
    return CASE["segments"][-1]


def intact(p):
    if LAW == "cohfrict":
        return not p.cohesionBroken
    return LAW == "jcfpm" and p.isCohesive


def record_step():
    it = O.iter
    if RECORD is None or it in RECORD:
        for k in range(len(CASE["bodies"])):
            st = O.bodies[k].state
            PROWS.append([it, k] + list(O.forces.f(k)) + list(O.forces.t(k)) + list(st.pos) + list(st.vel)
                         + list(st.angVel))
        for i in O.interactions:
            if not i.isReal:
                continue
            g, p = i.geom, i.phys
            row = [it, i.id1, i.id2] + list(g.normal) + list(p.normalForce) + list(p.shearForce)
            if LAW == "cohfrict":
                row += list(p.moment_twist) + list(p.moment_bending) + [int(p.cohesionBroken)]
            elif LAW == "jcfpm":
                row += [int(p.isCohesive)]
            IROWS.append(row)
    if CURVE is not None:
        f = [0.0, 0.0, 0.0]
        for k in CURVE:
            fk = O.forces.f(k)
            f = [f[0] + fk[0], f[1] + fk[1], f[2] + fk[2]]
        CROWS.append([it] + f + [sum(1 for i in O.interactions if i.isReal and intact(i.phys))])
    seg = segment(it)
    for k, b in enumerate(CASE["bodies"]):
        if b["fixed"]:
            O.bodies[k].state.vel = vec(seg["vel"][k])
            O.bodies[k].state.angVel = vec(seg["angVel"][k])


O.reset()
O.dt = CASE["dt"]
if CASE.get("periodic") is not None:
    O.periodic = True                  # a cell [0, size) on all three axes; positions stay unwrapped
    O.cell.setBox(vec(CASE["periodic"]))
m = dict(CASE["mat"])
if LAW == "frict":
    mat = FrictMat(**m)
    ig2 = Ig2_Sphere_Sphere_ScGeom(**CASE["ig2"])
    ip2 = Ip2_FrictMat_FrictMat_FrictPhys()
    law2 = Law2_ScGeom_FrictPhys_CundallStrack(**CASE["law2"])
elif LAW == "cohfrict":
    mat = CohFrictMat(**m)
    ig2 = Ig2_Sphere_Sphere_ScGeom6D(**CASE["ig2"])
    ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(**CASE["ip2"])
    law2 = Law2_ScGeom6D_CohFrictPhys_CohesionMoment(**CASE["law2"])
elif LAW == "jcfpm":
    mat = JCFpmMat(**m)
    ig2 = Ig2_Sphere_Sphere_ScGeom(**CASE["ig2"])
    ip2 = Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(**CASE["ip2"])
    law2 = Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(**CASE["law2"])
else:
    raise ValueError(LAW)
mid = O.materials.append(mat)
for b in CASE["bodies"]:
    O.bodies.append(utils.sphere(vec(b["pos"]), b["r"], fixed=b["fixed"], material=mid))
for k, b in enumerate(CASE["bodies"]):
    O.bodies[k].state.vel = vec(b.get("vel", CASE["segments"][0]["vel"][k]))
    O.bodies[k].state.angVel = vec(b.get("angVel", CASE["segments"][0]["angVel"][k]))
nw = CASE["newton"]
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([ig2], [ip2], [law2]),
    PyRunner(command="record_step()", iterPeriod=1, initRun=True),
    NewtonIntegrator(damping=nw["damping"], gravity=vec(nw["gravity"]), dampGravity=nw["dampGravity"]),
]
for (a, b) in CASE["bonds"]:
    utils.createInteraction(a, b)
    if "unpMax" in CASE:
        O.interactions[a, b].phys.unpMax = CASE["unpMax"]
O.run(NSTEPS, True)
if len(sys.argv) != 2:
    raise SystemExit("usage: yade -n -x SCRIPT OUTDIR")
with open(sys.argv[1] + "/particles.raw", "w") as fh:
    for r in PROWS:
        fh.write(",".join(r17(x) if isinstance(x, float) else str(x) for x in r) + "\n")
with open(sys.argv[1] + "/pairs.raw", "w") as fh:
    for r in IROWS:
        fh.write(",".join(r17(x) if isinstance(x, float) else str(x) for x in r) + "\n")
if CURVE is not None:
    with open(sys.argv[1] + "/curve.raw", "w") as fh:
        for r in CROWS:
            fh.write(",".join(r17(x) if isinstance(x, float) else str(x) for x in r) + "\n")
print("wrote", len(PROWS), "particle rows and", len(IROWS), "interaction rows")
'''


def yade_translate(case):
    import peer_yade
    d = peer_yade.translate(case)       # the same material, law and Newton options as a two-particle case
    d["bonds"] = [list(b) for b in case.bonds]
    d.pop("bond", None)
    if case.periodic is not None:
        d["periodic"] = case.periodic
    if case.selective:
        d["record_steps"] = case.peer_steps()
        d["curve"] = case.curve
    for b in d["bodies"]:
        b["fixed"] = bool(b["fixed"])
    return d


def yade_generate(case, outdir, script_name):
    import json
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, script_name)
    text = (_header(case, "yade", "#", "yade -n -x %s OUTDIR  (writes OUTDIR/particles.raw, OUTDIR/pairs.raw)"
                    % script_name)
            + "import json\nCASE = json.loads(r'''%s''')\n" % json.dumps(yade_translate(case), indent=1, sort_keys=True)
            + YADE_TEMPLATE)
    with open(path, "w") as fh:
        fh.write(text)
    return [path]


def _read_rows(path):
    out = []
    with open(path) as fh:
        for line in fh:
            if line.strip():
                out.append([float(x) for x in line.split(",")])
    return out


def yade_run(case, workdir, script_name):
    yade_generate(case, workdir, script_name)
    cmd = ["yade", "-n", "-x", script_name, "."]
    common.run_peer(case, "yade", cmd, workdir, env={"OMP_NUM_THREADS": "1"}, expect=["particles.raw"])
    prows = _read_rows(os.path.join(workdir, "particles.raw"))
    irows = _read_rows(os.path.join(workdir, "pairs.raw")) if os.path.getsize(os.path.join(workdir, "pairs.raw")) else []
    n = len(case.particles)
    want = len(case.peer_steps()) * n
    if len(prows) != want:
        fail(case, "yade", "particles.raw has %d rows, expected %d" % (len(prows), want))
    raw = {"particles": prows, "pairs": irows}
    if case.curve is not None:
        raw["curve"] = _read_rows(os.path.join(workdir, "curve.raw"))
        if [int(r[0]) for r in raw["curve"]] != list(range(case.nsteps + 1)):
            fail(case, "yade", "curve.raw does not hold steps 0..%d" % case.nsteps)
    return raw, cmd


def yade_steps(case, raw):
    law = case.law
    m = masses(case)
    n = len(case.particles)
    moments = law == "yade_cohfrict" and case.params["moment_rotation_law"]
    bonds = set(case.bonds)
    steps = []
    pr = raw["particles"]
    by_step = {}
    for r in raw["pairs"]:
        by_step.setdefault(int(r[0]), []).append(r)
    for j, k in enumerate(case.peer_steps()):
        p = []
        for i in range(n):
            r = pr[j * n + i]
            assert int(r[0]) == k and int(r[1]) == i
            f = r[2:5]
            if case.particles[i]["motion"] == "free":   # O.forces holds no gravity: NewtonIntegrator adds it
                f = add(f, mul(case.gravity, m[i]))
            p.append({"f": f, "t": r[5:8], "x": r[8:11], "v": r[11:14], "w": r[14:17]})
        pairs = {}
        for r in by_step.get(k, []):
            id1, id2 = int(r[1]), int(r[2])
            sign = 1.0 if id1 < id2 else -1.0
            key = (min(id1, id2), max(id1, id2))
            nrm, Fn, Fs = r[3:6], r[6:9], r[9:12]
            F = mul(add(Fn, Fs), sign)
            M = ZERO
            sc = {"fn": dot(Fn, nrm), "fs": norm(Fs)}
            cohesive = False
            if law == "yade_cohfrict":
                cohesive = r[18] == 0
                if moments and cohesive:
                    Mt, Mb = r[12:15], r[15:18]
                    M = mul(add(Mt, Mb), sign)
                    sc["mt"] = dot(Mt, nrm)
                    sc["mb"] = norm(Mb)
            elif law == "yade_jcfpm":
                cohesive = r[12] == 1
            pairs[key] = {"F": F, "M": M, "intact": (cohesive if key in bonds else None), "touching": True,
                          "scalars": sc}
        steps.append(AStep(k, p, pairs))
    return steps


def yade_torques(case):
    """The pair torques on i, for the balance check: YADE applies the force at the contact point
    x1 + (R1 - overlap/2) n and the pure moment; rebuilt from the stored normal is not exact, so torques
    are checked from the positions (to round-off, relative)."""
    radii = [q["radius"] for q in case.particles]

    def t(s, i):
        acc = [0.0, 0.0, 0.0]
        for (a, b), d in s.pairs.items():
            if i not in (a, b):
                continue
            xa = s.p[a]["x"]
            xb = image(case, xa, s.p[b]["x"])
            dd = sub(xb, xa)
            dist = norm(dd)
            nn = mul(dd, 1.0 / dist)
            ov = radii[a] + radii[b] - dist
            cp = add(xa, mul(nn, radii[a] - 0.5 * ov))
            F = d["F"]
            if i == b:
                acc = add(acc, add(cross(sub(cp, xb), F), d["M"]))
            else:
                acc = add(acc, sub(cross(sub(cp, xa), mul(F, -1.0)), d["M"]))
        return acc
    return t


# ------------------------------------------------------------------ LIGGGHTS

def liggghts_check(case):
    p = case.params
    why = []
    if p["restitution"] != 1.0:
        why.append("restitution = %g (the damping would depend on the velocities)" % p["restitution"])
    if p["cohesion"] != "off":
        why.append("cohesion = %s" % p["cohesion"])
    if p["rolling"] != "off":
        why.append("rolling = %s (its torque history is incremented in the recompute)" % p["rolling"])
    if case.local_damping:
        why.append("local_damping (LIGGGHTS has none)")
    if why:
        fail(case, "liggghts", "an assembly's pair forces come from compute pair/gran/local, which recomputes them "
                               "at dump time with the end-of-step velocities and no history update; they equal "
                               "the applied forces only without velocity-dependent terms: refused: " + "; ".join(why))


def liggghts_input(case):
    import peer_liggghts
    c = peer_liggghts.translate(case)
    m = c["mat"]
    R = max(q["radius"] for q in case.particles)
    lo, hi = _box(case, 20 * R + 0.05)
    if case.periodic is not None:
        lo, hi = [0.0, 0.0, 0.0], list(case.periodic)
    L = []
    a = L.append
    a("atom_style granular")
    a("atom_modify map array")
    a("boundary p p p" if case.periodic is not None else "boundary f f f")
    a("newton off")
    a("communicate single vel yes")
    a("units si")
    a("region reg block %s %s %s %s %s %s units box" % (_g(lo[0]), _g(hi[0]), _g(lo[1]), _g(hi[1]), _g(lo[2]), _g(hi[2])))
    a("create_box 1 reg")
    a("neighbor %s bin" % _g(c["skin"]))
    a("neigh_modify delay 0")
    a("fix m1 all property/global youngsModulus peratomtype %s" % _g(m["Y"]))
    a("fix m2 all property/global poissonsRatio peratomtype %s" % _g(m["nu"]))
    a("fix m3 all property/global coefficientRestitution peratomtypepair 1 %s" % _g(m["e"]))
    a("fix m4 all property/global coefficientFriction peratomtypepair 1 %s" % _g(m["mu"]))
    if c["model"] == "hooke":
        a("fix m5 all property/global characteristicVelocity scalar %s" % _g(m["charVel"]))
    ps = "pair_style gran model %s tangential %s" % (c["model"], c["tangential"])
    for k, v in c.get("options", {}).items():
        ps += " %s %s" % (k, v)
    a(ps)
    a("pair_coeff * *")
    a("timestep %s" % _g(c["dt"]))
    for at in c["atoms"]:
        a("create_atoms 1 single %s %s %s units box" % tuple(_g(x) for x in at["pos"]))
    free = [k + 1 for k, at in enumerate(c["atoms"]) if at["mode"] == "nve"]
    for k, at in enumerate(c["atoms"]):
        a("set atom %d diameter %s density %s" % (k + 1, _g(2 * at["r"]), _g(at["density"])))
    for k, at in enumerate(c["atoms"]):
        if at["mode"] == "nve":
            v, w = at.get("vel", [0, 0, 0]), at.get("omega", [0, 0, 0])
            a("set atom %d vx %s vy %s vz %s omegax %s omegay %s omegaz %s" % ((k + 1,) + tuple(_g(x) for x in v + w)))
    if free:
        a("group free id %s" % " ".join(str(i) for i in free))
        a("fix nve free nve/sphere")
        gmag = math.sqrt(sum(x * x for x in case.gravity))
        if gmag > 0:
            a("fix grav free gravity %s vector %s %s %s" % ((_g(gmag),) + tuple(_g(x / gmag) for x in case.gravity)))
    segs = c["segments"]
    driven = [k for k, at in enumerate(c["atoms"]) if at["mode"] == "move"]
    for k in driven:
        a("group a%d id %d" % (k + 1, k + 1))
        for d, comp in enumerate("xyz"):
            a("variable v%s%d equal %s" % (comp, k + 1, _g(segs[0]["vel"][k][d])))
        a("fix mv%d a%d move variable NULL NULL NULL v_vx%d v_vy%d v_vz%d" % ((k + 1,) * 5))
    a("compute pl all pair/gran/local id force torque")
    # Unwrapped positions in a periodic cell (image flags), as bondlab writes them.
    xyz = "xu yu zu" if case.periodic is not None else "x y z"
    a("dump d1 all custom 1 atoms.dump id %s vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz" % xyz)
    a('dump_modify d1 sort id format "%%d%s"' % (" %.17g" * 15))
    a("dump d2 all local 1 pairs.dump c_pl[1] c_pl[2] c_pl[3] c_pl[4] c_pl[5] c_pl[6] c_pl[7] c_pl[8] c_pl[9]")
    a('dump_modify d2 format "%s"' % " ".join(["%.17g"] * 9))
    runs = []
    for s in segs:
        if s.get("continue") and runs:
            runs[-1].append(s)
        else:
            runs.append([s])
    start = 0
    for run in runs:
        s = run[0]
        for k in driven:
            for d, comp in enumerate("xyz"):
                if len(run) > 1:
                    terms, e = [], start
                    for j, sj in enumerate(run):
                        lo_, e = e, e + sj["steps"]
                        f = _g(sj["vel"][k][d])
                        if j == 0:
                            terms.append("%s*(step<=%d)" % (f, e))
                        elif j == len(run) - 1:
                            terms.append("%s*(step>%d)" % (f, lo_))
                        else:
                            terms.append("%s*(step>%d)*(step<=%d)" % (f, lo_, e))
                    a('variable v%s%d equal "%s"' % (comp, k + 1, "+".join(terms)))
                else:
                    a("variable v%s%d equal %s" % (comp, k + 1, _g(s["vel"][k][d])))
            a("set atom %d omegax %s omegay %s omegaz %s" % ((k + 1,) + tuple(_g(x) for x in s["omega"][k])))
        nn = sum(sj["steps"] for sj in run)
        a("run %d" % nn)
        start += nn
    return "\n".join(L) + "\n"


def liggghts_generate(case, outdir):
    liggghts_check(case)
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, case.name + ".in")
    with open(path, "w") as fh:
        fh.write(_header(case, "liggghts", "#", "liggghts -in %s -log none -screen none -nocite" % os.path.basename(path))
                 + liggghts_input(case))
    return [path]


def _read_local(path):
    """{step: [rows]} of a LAMMPS/LIGGGHTS dump (atoms or local), keeping the first block of each step."""
    out = {}
    with open(path) as fh:
        lines = fh.read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            j = i + 4
            while not (lines[j].startswith("ITEM: ATOMS") or lines[j].startswith("ITEM: ENTRIES")):
                j += 1
            rows = [[float(x) for x in lines[j + 1 + k].split()] for k in range(n)]
            if step not in out:
                out[step] = rows
            i = j + 1 + n
        else:
            i += 1
    return out


def liggghts_run(case, workdir, cmd):
    liggghts_generate(case, workdir)
    common.run_peer(case, "liggghts", cmd, workdir, expect=["atoms.dump", "pairs.dump"])
    atoms = _read_local(os.path.join(workdir, "atoms.dump"))
    pairs = _read_local(os.path.join(workdir, "pairs.dump"))
    n = len(case.particles)
    missing = [s for s in range(case.nsteps + 1) if s not in atoms or len(atoms[s]) != n or s not in pairs]
    if missing:
        fail(case, "liggghts", "the dumps lack %d of steps 0..%d (first %d)" % (len(missing), case.nsteps, missing[0]))
    return {"atoms": atoms, "pairs": pairs}


def liggghts_steps(case, raw):
    radii = [q["radius"] for q in case.particles]
    n = len(case.particles)
    steps = []
    problems = []
    for k in range(case.nsteps + 1):
        p = []
        for i, r in enumerate(raw["atoms"][k]):
            assert int(r[0]) == i + 1
            p.append({"x": r[1:4], "v": r[4:7], "f": r[7:10], "w": r[10:13], "t": r[13:16]})
        pairs = {}
        for r in raw["pairs"][k]:
            ti, tj = int(r[0]) - 1, int(r[1]) - 1
            key = (min(ti, tj), max(ti, tj))
            if key in pairs:
                problems.append("step %d: pair %s listed twice" % (k, key))
            Fi = r[3:6]
            F = Fi if ti == key[1] else mul(Fi, -1.0)        # the force on b
            pairs[key] = {"F": F, "M": ZERO, "intact": None, "touching": True, "tq_i": (ti, r[6:9])}
        # the peer's own contact test on the dumped positions must list the same pairs
        for a in range(n):
            xa = p[a]["x"]
            for b in range(a + 1, n):
                xb = image(case, xa, p[b]["x"])
                dx, dy, dz = xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]
                rs = radii[a] + radii[b]
                touch = dx * dx + dy * dy + dz * dz < rs * rs
                if touch != ((a, b) in pairs):
                    problems.append("step %d: pair (%d, %d) touching %s but %s in pair/gran/local"
                                    % (k, a, b, touch, "listed" if (a, b) in pairs else "not"))
        steps.append(AStep(k, p, pairs))
    if problems:
        fail(case, "liggghts", "pair list and positions disagree: " + "; ".join(problems[:5]))
    return steps


def liggghts_torques(case):
    """The pair torques on i from pair/gran/local's torque on i, and for j: the same tangential torque with
    j's lever arm, -(r_j - delta/2)/(r_i - delta/2) times (no rolling, no pure moment)."""
    radii = [q["radius"] for q in case.particles]

    def t(s, i):
        acc = [0.0, 0.0, 0.0]
        for (a, b), d in s.pairs.items():
            if i not in (a, b):
                continue
            ti, tq = d["tq_i"]
            if ti == i:
                acc = add(acc, tq)
            else:
                xa = s.p[a]["x"]
                xb = image(case, xa, s.p[b]["x"])
                delta = radii[a] + radii[b] - norm(sub(xb, xa))
                acc = add(acc, mul(tq, (radii[i] - 0.5 * delta) / (radii[ti] - 0.5 * delta)))
        return acc
    return t


# ------------------------------------------------------------------ LAMMPS

DRIVEN_MASS = 1e23


def lammps_check(case):
    p = case.params
    why = []
    if any(case.gravity):
        why.append("gravity (not generated for LAMMPS)")
    if case.local_damping:
        why.append("local_damping (LAMMPS has none)")
    if any(ph["continue_run"] for ph in case.phases):
        why.append("continue_run")
    if case.law == "lammps_granular":
        if p["normal_damping"] != 0 or p["tangential_damping"] != 0:
            why.append("damping: compute pair/local re-evaluates the pair at dump time with the end-of-step "
                       "velocities, so only undamped forces are the applied ones (normal_damping = "
                       "tangential_damping = 0)")
        if p["rolling"] != "none" or p["twisting"] != "none":
            why.append("rolling/twisting (their torques are not reported per pair)")
    else:
        if any(p[k] for k in ("gamma_n", "gamma_s", "gamma_r", "gamma_t")):
            why.append("bpm damping (the peeled torques assume the elastic terms only)")
        if p["contact_hooke_stiffness"] is not None:
            why.append("contact_hooke_stiffness (the bond forces are peeled off per-atom forces: no pair force "
                       "may act)")
        if p["smooth"]:
            why.append("smooth")
        if case.output_pairs != "none" and _peel_order(case.bonds) is None:
            # pairs = "none" (a specimen): no per-bond rows, so nothing to peel; any bond graph, breaks allowed
            why.append("the bonds contain a cycle (only a forest of bonds can be peeled off per-atom forces; "
                       "[output] pairs = \"none\" records none)")
    if why:
        fail(case, "lammps", "not generated for an assembly: " + "; ".join(why))


def _peel_order(bonds):
    """The bonds in an order where each is the last bond of one of its atoms (the leaf), or None if a cycle."""
    adj = {}
    for a, b in bonds:
        adj.setdefault(a, set()).add(b)
        adj.setdefault(b, set()).add(a)
    order = []
    leaves = sorted(i for i, s in adj.items() if len(s) == 1)
    while leaves:
        i = leaves.pop(0)
        if len(adj[i]) != 1:
            continue
        j = next(iter(adj[i]))
        order.append((i, j))
        adj[i].discard(j)
        adj[j].discard(i)
        if len(adj[j]) == 1:
            leaves.append(j)
            leaves.sort()
    if any(adj[i] for i in adj):
        return None
    return order


def lammps_input(case):
    p = case.params
    bpm = case.law == "lammps_bpm_rotational"
    R = max(q["radius"] for q in case.particles)
    big = max(abs(x) for q in case.particles for x in q["position"]) + 20 * R
    h = 5.0 if big < 4.0 else math.ceil(2 * big)
    if case.periodic is not None:
        # a cell [0, size) periodic on all three axes; the dumps write unwrapped positions (image flags)
        bounds = "p p p"
        region = "region box block 0 %s 0 %s 0 %s\n" % tuple(_g(x) for x in case.periodic)
    else:
        bounds = "f f f"
        region = "region box block %s %s %s %s %s %s\n" % ((_g(-h), _g(h)) * 3)
    L = []
    a = L.append
    if bpm:
        a("units lj\natom_style bpm/sphere\nboundary %s\nnewton on off\ncomm_modify vel yes\natom_modify map array\n"
          % bounds)
        a(region)
        deg = {}
        for b in case.bonds:
            for i in b:
                deg[i] = deg.get(i, 0) + 1
        most = max(deg.values()) if deg else 0
        # room for create_bonds: a lattice's 6 bonds and 24 specials; a specimen's grain may have a dozen bonds
        a("create_box 1 box bond/types 1 extra/bond/per/atom %d extra/special/per/atom %d\n"
          % ((6, 24) if most <= 6 else (most, 400)))
    else:
        a("units lj\natom_style sphere\nboundary %s\nnewton on\ncomm_modify vel yes\natom_modify map array\n" % bounds)
        a(region + "create_box 1 box\n")
    for q in case.particles:
        a("create_atoms 1 single %s %s %s\n" % tuple(_g(c) for c in q["position"]))
    for i, q in enumerate(case.particles):
        a("set atom %d diameter %s\n" % (i + 1, _g(2 * q["radius"])))
    for i, q in enumerate(case.particles):
        # bondlab's arithmetic for a sphere's mass (model.rs: density * 4 / 3 * pi * R^3, R^3 = (R R) R), so that
        # the replay's masses are LAMMPS's to the bit
        r = q["radius"]
        mass = DRIVEN_MASS if q["motion"] == "driven" else q["density"] * 4.0 / 3.0 * math.pi * (r * r * r)
        a("set atom %d mass %s\n" % (i + 1, _g(mass)))
    a("neighbor 0.5 bin\nneigh_modify every 1 delay 0 check no\n")
    if bpm:
        a("pair_style zero %s\npair_coeff * *\n" % _g(4 * R))
        a("bond_style zero\nbond_coeff 1\n")
        for (i, j) in case.bonds:
            a("create_bonds single/bond 1 %d %d\n" % (i + 1, j + 1))
        a("special_bonds lj 0 1 1 coul 1 1 1\n")
        a("bond_style bpm/rotational smooth no normalize %s\n" % ("yes" if p["normalize"] else "no"))
        a("bond_coeff 1 %s\n" % " ".join(_g(p[k]) for k in ("kr", "ks", "kt", "kb", "fcr", "fcs", "tct", "tcb",
                                                               "gamma_n", "gamma_s", "gamma_r", "gamma_t")))
        a("fix 1 all nve/bpm/sphere\ntimestep %s\n" % _g(case.dt))
        a("thermo 0\nthermo_modify lost ignore lost/bond ignore\n")
        a("compute nb all nbond/atom\ncompute q all property/atom quatw quati quatj quatk\n")
        if case.selective:
            # a specimen: the atoms at the recorded steps and the step after each (two dumps), and at every step
            # the curve's atoms and the number of intact bonds (half the sum of nbond/atom)
            every, last = case.every, case.nsteps
            a("dump d all custom %d dump.atoms id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_nb "
              "c_q[1] c_q[2] c_q[3] c_q[4]\n"
              "dump_modify d format float %%.17g sort id\n" % every)
            a("variable after equal stride(1,%d,%d)\n" % (last, every))
            a("dump d1 all custom 1 dump.after id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_nb "
              "c_q[1] c_q[2] c_q[3] c_q[4]\n"
              "dump_modify d1 format float %.17g sort id every v_after\n")
            if case.curve is not None:
                a("group curve id %s\n" % " ".join(str(i + 1) for i in case.curve))
                a("dump dc curve custom 1 dump.curve id fx fy fz\ndump_modify dc format float %.17g sort id\n")
                a("compute nbsum all reduce sum c_nb\nvariable intact equal c_nbsum/2\n"
                  "fix fc all ave/time 1 1 1 v_intact file curve.intact format \" %.17g\"\n")
        else:
            a("dump d all custom 1 dump.atoms id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_nb "
              "c_q[1] c_q[2] c_q[3] c_q[4]\n"
              "dump_modify d format float %.17g sort id\n")
    else:
        import peer_lammps
        import gen_lammps
        import copy
        two = copy.copy(case)              # the coefficients only: translate reads two particles, which it gets
        two.particles = case.particles[:2]
        a("pair_style granular\npair_coeff * * %s\n" % gen_lammps.coeff_string(peer_lammps.translate(two)))
        a("fix 1 all nve/sphere\ntimestep %s\nthermo 0\n" % _g(case.dt))
        a("dump d all custom 1 dump.atoms id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz\n"
          "dump_modify d format float %.17g sort id\n")
        a("compute pl all pair/local dist fx fy fz p1 p2 p3 cutoff radius\n")
        a("compute pp all property/local patom1 patom2 cutoff radius\n")
        a("dump d2 all local 1 dump.pairs c_pp[1] c_pp[2] c_pl[1] c_pl[2] c_pl[3] c_pl[4] c_pl[5] c_pl[6] c_pl[7]\n"
          "dump_modify d2 format float %.17g\n")
    for k, ph in enumerate(case.phases):
        for i, q in enumerate(case.particles):
            if q["motion"] == "driven":
                v, w = ph["velocity"][i], ph["angular_velocity"][i]
            elif k == 0:
                v, w = q["velocity"], q["angular_velocity"]
            else:
                continue
            if k > 0 or any(v) or any(w) or q["motion"] == "driven":
                a("set atom %d vx %s vy %s vz %s omega %s %s %s\n" % ((i + 1,) + tuple(_g(c) for c in list(v) + list(w))))
        a("run %d\n" % ph["steps"])
    text = "".join(L)
    if case.periodic is not None:
        text = text.replace(" id x y z vx ", " id xu yu zu vx ")     # unwrapped, as bondlab writes positions
    return text


def lammps_generate(case, outdir):
    lammps_check(case)
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, case.name + ".in")
    with open(path, "w") as fh:
        fh.write(_header(case, "lammps", "#", "LD_LIBRARY_PATH=%s/lib %s/bin/lmp -in %s -screen none -log log.lammps "
                         "-nocite" % (common.LMP_PREFIX, common.LMP_PREFIX, os.path.basename(path)))
                 + lammps_input(case))
    return [path]


def lammps_run(case, workdir, cmd, env):
    lammps_generate(case, workdir)
    bpm = case.law == "lammps_bpm_rotational"
    common.run_peer(case, "lammps", cmd, workdir, env=env, expect=["dump.atoms"] + ([] if bpm else ["dump.pairs"]))
    atoms = _read_local(os.path.join(workdir, "dump.atoms"))
    pairs = None if bpm else _read_local(os.path.join(workdir, "dump.pairs"))
    out = {"atoms": atoms, "pairs": pairs}
    if case.selective:
        if not bpm:
            fail(case, "lammps", "[output] particles, pairs and curve are generated for bpm/rotational only")
        for k, v in _read_local(os.path.join(workdir, "dump.after")).items():
            atoms.setdefault(k, v)
        if case.curve is not None:
            grip = _read_local(os.path.join(workdir, "dump.curve"))
            intact = {}
            with open(os.path.join(workdir, "curve.intact")) as fh:
                for line in fh:
                    if line.strip() and not line.startswith("#"):
                        k, v = line.split()
                        intact.setdefault(int(k), float(v))
            if any(k not in grip or k not in intact for k in range(case.nsteps + 1)):
                fail(case, "lammps", "dump.curve or curve.intact lacks steps of 0..%d" % case.nsteps)
            rows = []
            for k in range(case.nsteps + 1):
                f = [0.0, 0.0, 0.0]
                for r in grip[k]:
                    f = [f[0] + r[1], f[1] + r[2], f[2] + r[3]]
                rows.append([k] + f + [intact[k]])
            out["curve"] = rows
    n = len(case.particles)
    missing = [s for s in case.peer_steps() if s not in atoms or len(atoms[s]) != n
               or (pairs is not None and s not in pairs)]
    if missing:
        fail(case, "lammps", "the dumps lack %d of steps 0..%d (first %d)" % (len(missing), case.nsteps, missing[0]))
    return out


def lammps_steps(case, raw):
    bpm = case.law == "lammps_bpm_rotational"
    radii = [q["radius"] for q in case.particles]
    n = len(case.particles)
    order = _peel_order(case.bonds) if bpm else None
    nbonds = {}
    for a, b in case.bonds:
        nbonds[a] = nbonds.get(a, 0) + 1
        nbonds[b] = nbonds.get(b, 0) + 1
    steps = []
    problems = []
    peel = bpm and case.output_pairs != "none"
    for k in case.peer_steps():
        p = []
        nb = []
        for i, r in enumerate(raw["atoms"][k]):   # id x y z vx vy vz omegax.. fx.. tqx.. [c_nb]
            assert int(r[0]) == i + 1
            p.append({"x": r[1:4], "v": r[4:7], "w": r[7:10], "f": r[10:13], "t": r[13:16]})
            if bpm:
                nb.append(int(r[16]))
                p[-1]["q"] = r[17:21]
        pairs = {}
        if bpm and not peel:
            pass                       # a specimen records no pairs (and its bonds may break)
        elif bpm:
            if any(nb[i] != nbonds.get(i, 0) for i in range(n)):
                problems.append("step %d: a bond broke (nbond/atom %s); the peeling assumes every bond intact" % (k, nb))
            rest_f = [list(q["f"]) for q in p]
            rest_t = [list(q["t"]) for q in p]
            for leaf, other in order:
                a, b = min(leaf, other), max(leaf, other)
                r_ab = sub(p[a]["x"], image(case, p[a]["x"], p[b]["x"]))   # r = x_a - x_b (from 2 to 1)
                if leaf == b:
                    Fb, Tb = rest_f[b], rest_t[b]
                    Ta = sub(cross(r_ab, Fb), Tb)
                    rest_f[a] = add(rest_f[a], Fb)              # take the bond's -F_b off a
                    rest_t[a] = sub(rest_t[a], Ta)
                else:
                    Fa, Ta = rest_f[a], rest_t[a]
                    Fb = mul(Fa, -1.0)
                    Tb = sub(cross(r_ab, Fb), Ta)
                    rest_f[b] = sub(rest_f[b], Fb)
                    rest_t[b] = sub(rest_t[b], Tb)
                rest_f[leaf], rest_t[leaf] = ZERO, ZERO
                M = sub(Tb, cross(mul(r_ab, 0.5), Fb))          # pure moment on b: tq_b - (r/2) x F_b
                pairs[(a, b)] = {"F": Fb, "M": M, "intact": True, "touching": True, "Ta": Ta, "Tb": Tb}
            for (a, b), d in pairs.items():
                xa = p[a]["x"]
                xb = image(case, xa, p[b]["x"])
                rr = norm(sub(xb, xa))
                d["touching"] = rr < radii[a] + radii[b]
        else:
            for r in raw["pairs"][k]:      # patom1 patom2 dist fx fy fz (normal, on i) p1 p2 p3 (tangential, on i)
                ti, tj = int(r[0]) - 1, int(r[1]) - 1
                key = (min(ti, tj), max(ti, tj))
                Fi = add(r[3:6], r[6:9])
                F = Fi if ti == key[1] else mul(Fi, -1.0)
                if key in pairs:
                    problems.append("step %d: pair %s listed twice" % (k, key))
                pairs[key] = {"F": F, "M": ZERO, "intact": None, "touching": True}
            for a in range(n):
                xa = p[a]["x"]
                for b in range(a + 1, n):
                    xb = image(case, xa, p[b]["x"])
                    dx = [xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]]
                    rs = radii[a] + radii[b]
                    touch = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2] < rs * rs
                    if touch != ((a, b) in pairs):
                        problems.append("step %d: pair (%d, %d) touching %s but %s in pair/local"
                                        % (k, a, b, touch, "listed" if (a, b) in pairs else "not"))
        steps.append(AStep(k, p, pairs))
    if problems:
        fail(case, "lammps", "; ".join(problems[:5]))
    return steps


def _qmul(a, b):
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]]


def _qrot_t(q, v):
    """R(q)^T v = R(conj q) v."""
    c = [q[0], -q[1], -q[2], -q[3]]
    t = _qmul(_qmul(c, [0.0] + list(v)), q)
    return t[1:]


def bpm_angles(case, steps):
    """How close the bonds' angles come to the acos trap (docs/peers/lammps.md, section 7), measured here
    with atan2 (not LAMMPS's formulas: a diagnostic): gamma, the angle between r0 and the bond vector in
    atom 2's frame, and theta + psi, the rotation angle of conj(q2) q1. Per angle: the largest, the smallest
    above 1e-6, and the number of (bond, step) values between 1e-6 and 1e-3 rad."""
    r0 = {}
    stats = {"gamma": [0.0, math.inf, 0, 0], "relative_rotation": [0.0, math.inf, 0, 0]}
    for s in steps:
        for (a, b) in case.bonds:
            r = sub(s.p[a]["x"], image(case, s.p[a]["x"], s.p[b]["x"]))
            if s.step == 0:
                r0[(a, b)] = r
            rb = _qrot_t(s.p[b]["q"], r)
            c = cross(r0[(a, b)], rb)
            gam = math.atan2(norm(c), dot(r0[(a, b)], rb))
            qr = _qmul([s.p[b]["q"][0], -s.p[b]["q"][1], -s.p[b]["q"][2], -s.p[b]["q"][3]], s.p[a]["q"])
            rot = 2 * math.atan2(norm(qr[1:]), abs(qr[0]))
            for name, v in (("gamma", gam), ("relative_rotation", rot)):
                st = stats[name]
                st[0] = max(st[0], v)
                if v > 1e-6:
                    st[1] = min(st[1], v)
                if 1e-6 < v < 1e-3:
                    st[2] += 1
                if 0 < v <= 1e-6:
                    st[3] += 1
    n = len(steps) * len(case.bonds)
    return {k: {"max": v[0], "min_active": v[1] if v[1] != math.inf else None, "values_1e-6_to_1e-3": v[2],
                "values_0_to_1e-6": v[3], "values": n} for k, v in stats.items()}


def lammps_torques(case):
    if case.law != "lammps_bpm_rotational":
        return None

    def t(s, i):
        acc = [0.0, 0.0, 0.0]
        for (a, b), d in s.pairs.items():
            if i == a:
                acc = add(acc, d["Ta"])
            elif i == b:
                acc = add(acc, d["Tb"])
        return acc
    return t


# ------------------------------------------------------------------ column notes (provenance)

_COMMON_NOTES = [
    "contacts.csv (assembly): at every recorded step one row per declared bond (bonded, then broken for ever "
    "after, listed whether or not the spheres touch) and per touching unbonded pair (contact), id_a < id_b, "
    "sorted by (id_a, id_b); fx..fz the force on id_b from that pair, mx..mz the pure moment on id_b; "
    "fn = F.n (compression positive), fs, mt, mb, overlap as in two-particle cases with n = (x_b - x_a)/|x_b - x_a|.",
    "particles.csv: every particle at every recorded step, sorted by id.",
    "balance (provenance): the pair forces (and torques) on each particle, plus m g for free particles, against "
    "the particle's own force (torque); the worst residual relative to that particle's largest force (torque).",
]
NOTES = {
    "yade": _COMMON_NOTES + [
        "fx..fz = phys.normalForce + phys.shearForce of the real interaction (the force the law applied to id2; "
        "negated when YADE's id1 > id2); fn = normalForce . geom.normal, fs = |shearForce| as YADE stores them.",
        "mx..mz = moment_twist + moment_bending while CohFrict applies them (momentRotationLaw, cohesion intact), "
        "else 0; mt = moment_twist . normal, mb = |moment_bending|.",
        "state: a declared bond is bonded while its interaction is real and cohesive; an undeclared real "
        "interaction is a contact.",
        "particles: vx..wz are leap-frog's v(n-1/2); fx..tz are O.forces (before local damping) plus m g for "
        "free spheres (NewtonIntegrator adds gravity itself).",
    ],
    "liggghts": _COMMON_NOTES + [
        "fx..fz from compute pair/gran/local (force on the pair's atom i, negated when i is id_a), recomputed by "
        "LIGGGHTS at dump time without a history update: equal to the applied force because an assembly case "
        "has no velocity-dependent term (restitution 1, no cohesion, no rolling); an ulp off on sliding "
        "contacts. mx..mz = 0 (no rolling: no pure moment).",
        "state: contact while rsq < (r_i + r_j)^2 on the dumped positions; the pair list of the dump is checked "
        "to be exactly those pairs at every step.",
        "particles: velocity Verlet's full-step v(n), w(n); f includes gravity (fix gravity on the free atoms).",
    ],
    "lammps": _COMMON_NOTES + [
        "pair granular: fx..fz = pair/local's (fx, fy, fz) + (p1, p2, p3), the normal and tangential force on "
        "atom i from single() at dump time, negated when i is id_a; equal to the applied force because an "
        "assembly case has no damping (normal_damping = tangential_damping = 0) and no rolling or twisting; "
        "mx..mz = 0.",
        "bpm/rotational: the bond forces F_b and torques T_b are peeled off the per-atom forces and torques "
        "(the bonds form a forest and nothing else acts: pair_style zero): a leaf atom's force and torque are "
        "its only bond's; the partner gets -F_b and r x F_b - T_b (r = x_a - x_b). mx..mz = T_b - (r/2) x F_b "
        "(the twisting and bending torques, as in two-particle cases).",
        "Driven atoms have mass 1e23 (their zero velocity components carry ~1e-27 from the kicks).",
    ],
}


# ------------------------------------------------------------------ the free particles' integration

def integration(case, peer, steps):
    """Do the free particles move by the forces and torques of particles.csv? Over every step n (full
    resolution) and free particle, the worst of |dv - expected| / (dt max|f|/m) (and the same for w, I = 0.4 m R^2):
    velocity Verlet (LIGGGHTS, LAMMPS): v(n+1) - v(n) = dt/(2m) (f(n) + f(n+1)), skipping the steps that
    start a new run (their first half kick uses the setup forces); YADE leap-frog: v(n+1/2) - v(n-1/2) =
    dt f(n)/m, each component scaled by 1 -+ local_damping (NewtonIntegrator's non-viscous damping; the
    sign is YADE's business, either is accepted)."""
    m = masses(case)
    free = case.free()
    starts = set(case.phase_starts()[1:])
    d = case.local_damping
    dt = case.dt
    worst = {"velocity": 0.0, "angular_velocity": 0.0}
    at = {"velocity": None, "angular_velocity": None}
    for i in free:
        I = 0.4 * m[i] * case.particles[i]["radius"] ** 2
        for key, vk, fk, inertia in (("velocity", "v", "f", m[i]), ("angular_velocity", "w", "t", I)):
            scale = max(norm(s.p[i][fk]) for s in steps) / inertia * dt or 1.0
            for n in range(len(steps) - 1):
                if steps[n + 1].step != steps[n].step + 1:
                    continue                # a selective case records pairs of consecutive steps only
                a, b = steps[n].p[i], steps[n + 1].p[i]
                dv = sub(b[vk], a[vk])
                if peer == "yade":
                    acc = mul(a[fk], dt / inertia)
                    err = 0.0
                    for c in range(3):
                        err = max(err, min(abs(dv[c] - acc[c] * f) for f in (1.0 - d, 1.0 + d, 1.0)))
                else:
                    if steps[n + 1].step in starts:
                        continue
                    acc = mul(add(a[fk], b[fk]), 0.5 * dt / inertia)
                    err = norm(sub(dv, acc))
                if err / scale > worst[key]:
                    worst[key], at[key] = err / scale, (steps[n].step, i)
    return {"velocity_residual": worst["velocity"], "velocity_residual_at": at["velocity"],
            "angular_velocity_residual": worst["angular_velocity"],
            "angular_velocity_residual_at": at["angular_velocity"]}
