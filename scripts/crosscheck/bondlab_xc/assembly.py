"""Assemblies (3 or more particles): the converted form of the peers' output, and the checks.

A case with more than two [[particle]] tables is an assembly (caseio.Case.assembly). This module is the
peer-neutral part (core: it imports no adapter): the converted form (AStep), the contacts.csv rows, the
balance and integration checks, the events and the column notes every peer shares. Each peer's assembly
input, run and conversion live in its adapter (bondlab_xc/peers/<peer>.py), not in the two-particle
generators of scripts/peers/ (whose mirrors and checks stay two-particle, and whose inputs stay byte for
byte what they were).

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

from . import common
from .schema import ZERO, add, dot, mul, norm, sub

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


def g17(x):
    return "%.17g" % x


def box(case, margin):
    lo = [min(q["position"][d] - q["radius"] for q in case.particles) - margin for d in range(3)]
    hi = [max(q["position"][d] + q["radius"] for q in case.particles) + margin for d in range(3)]
    return lo, hi


def header(case, comment, run_line):
    """The comment lines that open a generated assembly input: its source, its hash, how to run it."""
    return "".join("%s %s\n" % (comment, line) for line in (
        "Generated by scripts/crosscheck/generate.py (assembly.py) from %s (sha256 %s)."
        % (os.path.relpath(case.path, common.ROOT), case.sha256),
        "Do not edit: change the case file and regenerate.",
        "Run: " + run_line))


def read_rows(path):
    """Rows of a comma-separated raw file (the YADE recorder's), as floats, blank lines skipped."""
    out = []
    with open(path) as fh:
        for line in fh:
            if line.strip():
                out.append([float(x) for x in line.split(",")])
    return out


# ------------------------------------------------------------------ column notes (provenance)

COMMON_NOTES = [
    "contacts.csv (assembly): at every recorded step one row per declared bond (bonded, then broken for ever "
    "after, listed whether or not the spheres touch) and per touching unbonded pair (contact), id_a < id_b, "
    "sorted by (id_a, id_b); fx..fz the force on id_b from that pair, mx..mz the pure moment on id_b; "
    "fn = F.n (compression positive), fs, mt, mb, overlap as in two-particle cases with n = (x_b - x_a)/|x_b - x_a|.",
    "particles.csv: every particle at every recorded step, sorted by id.",
    "balance (provenance): the pair forces (and torques) on each particle, plus m g for free particles, against "
    "the particle's own force (torque); the worst residual relative to that particle's largest force (torque).",
]


# ------------------------------------------------------------------ the free particles' integration

def integration(case, steps, leapfrog):
    """Do the free particles move by the forces and torques of particles.csv? Over every step n (full
    resolution) and free particle, the worst of |dv - expected| / (dt max|f|/m) (and the same for w, I = 0.4 m R^2):
    velocity Verlet (leapfrog false: LIGGGHTS, LAMMPS): v(n+1) - v(n) = dt/(2m) (f(n) + f(n+1)), skipping the
    steps that start a new run (their first half kick uses the setup forces); leap-frog (YADE): v(n+1/2) -
    v(n-1/2) = dt f(n)/m, each component scaled by 1 -+ local_damping (NewtonIntegrator's non-viscous damping;
    the sign is YADE's business, either is accepted)."""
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
                if leapfrog:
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
