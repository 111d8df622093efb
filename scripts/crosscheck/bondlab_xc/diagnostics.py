"""What a reference does, measured on its full-resolution rows: events, how far
each break lies from its threshold, and (bpm/rotational) how large the
angles that LAMMPS takes from acos are.

A break at step N is well placed when the threshold is crossed well inside
the step from N-1 to N: with r the law's failure ratio (1 at the
threshold), r(N-1) < 1 <= r(N), the crossing lies at the fraction
f = (1 - r(N-1)) / (r(N) - r(N-1)) of that step. peer-codes.md asks that no
break land within a step of its threshold in the sense that matters: a
break exactly on its threshold flips by a step between double and 128-bit
arithmetic. The cases keep 0.1 <= f <= 0.9.
"""
import math

C = {name: j for j, name in enumerate(["step", "time", "id_a", "id_b", "state", "fx", "fy", "fz", "mx", "my", "mz",
                                        "fn", "fs", "mt", "mb", "overlap"])}


def _cap(out, limit=12):
    if len(out) > limit:
        return {"first": out[:limit], "total": len(out)}
    return out


def events(rows):
    """State changes of contacts.csv: [{step, from, to}] (the first 12 and the total if there are more)."""
    out = []
    prev = None
    for r in rows:
        s = r[C["state"]]
        if prev is not None and s != prev:
            out.append({"step": r[0], "from": prev, "to": s})
        prev = s
    return _cap(out)


def touch_events(steps):
    """Steps where the peer's own contact test changes (YADE: the interaction is real; LIGGGHTS, LAMMPS:
    rsq < (R_a + R_b)^2), which the state column hides once a bond is broken."""
    out = []
    prev = None
    for s in steps:
        if prev is not None and s.touching != prev:
            out.append({"step": s.step, "touching": s.touching})
        prev = s.touching
    return _cap(out)


def first_break(rows):
    for r in rows:
        if r[C["state"]] == "broken":
            return r[0]
    return None


def _yade_consts(case):
    p = dict(case.params)
    p2 = dict(p, **case.particle_1)
    R1, R2 = case.particles[0]["radius"], case.particles[1]["radius"]
    E1, E2 = p["young"], p2["young"]
    kn = 2.0 * E1 * R1 * E2 * R2 / (E1 * R1 + E2 * R2)
    R = min(R1, R2)
    tanphi = math.tan(min(p["friction_angle"], p2["friction_angle"]))
    return p, p2, kn, R, tanphi


def _ratio(case, mode, r, row0):
    """The failure ratio of `mode` at contact row r (None where it cannot be computed from the row)."""
    fn, fs, mt, mb, ov = (r[C["fn"]], r[C["fs"]], r[C["mt"]], r[C["mb"]], r[C["overlap"]])
    if case.law == "yade_cohfrict":
        p, p2, kn, R, tanphi = _yade_consts(case)
        an = min(p["normal_cohesion"], p2["normal_cohesion"]) * R * R
        as_ = min(p["shear_cohesion"], p2["shear_cohesion"]) * R * R
        if mode == "tension":
            return -kn * ov / an
        if mode == "plastic_tension":
            return -(ov + an / kn) / p["unp_max"]
        if mode == "shear":
            return fs / (as_ + fn * tanphi) if r[C["state"]] == "bonded" else None
    if case.law == "yade_jcfpm":
        p, p2, kn, R, tanphi = _yade_consts(case)
        A = math.pi * R * R
        initD = row0[C["overlap"]]
        if mode == "tension":
            return -(ov - initD) * kn / (min(p["tensile_strength"], p2["tensile_strength"]) * A)
        if mode == "shear":
            return fs / (min(p["cohesion"], p2["cohesion"]) * A + fn * tanphi) if r[C["state"]] == "bonded" else None
    if case.law == "lammps_bpm_rotational":
        p = case.params
        if r[C["state"]] != "bonded":
            return None
        return max(0.0, -fn / p["fcr"] + fs / p["fcs"] + mb / p["tcb"] + abs(mt) / p["tct"])
    raise ValueError((case.law, mode))


def bpm_terms(case, r):
    p = case.params
    return {"tension": -r[C["fn"]] / p["fcr"], "shear": r[C["fs"]] / p["fcs"], "bending": r[C["mb"]] / p["tcb"],
            "twisting": abs(r[C["mt"]]) / p["tct"]}


def break_placement(case, rows, mirror_B=None):
    """{step, mode, r_before, r_at, fraction, how} for the first break, or None."""
    N = first_break(rows)
    if N is None:
        return None
    if N < 2:
        return {"step": N, "error": "breaks at step %d: no history before the break" % N}
    by = {r[0]: r for r in rows}
    exp = (case.expect or {}).get("breaks") or [{}]
    mode = exp[0].get("mode")
    if case.law == "lammps_bpm_rotational":
        terms = bpm_terms(case, by[N - 1])
        dominant = max(terms, key=terms.get)
        mode = mode or dominant
    if mode is None:
        mode = {"yade_cohfrict": "tension", "yade_jcfpm": "tension"}[case.law]
    r1 = _ratio(case, mode, by[N - 1], rows[0])
    r2 = _ratio(case, mode, by[N], rows[0])
    how = "direct"
    if mirror_B is not None and N in mirror_B and N - 1 in mirror_B:
        r1, r2, how = mirror_B[N - 1], mirror_B[N], "B from the mirror (ref_bpm.py) at N-1 and N"
    elif r2 is None:
        r0 = _ratio(case, mode, by[N - 2], rows[0])
        r2 = 2 * r1 - r0
        how = "r(N) extrapolated linearly from N-2, N-1 (the peer caps or drops the force at N)"
    out = {"step": N, "mode": mode, "r_before": r1, "r_at": r2, "how": how}
    if r2 != r1:
        out["fraction"] = (1.0 - r1) / (r2 - r1)
    if case.law == "lammps_bpm_rotational":
        out["terms_before"] = bpm_terms(case, by[N - 1])
        out["dominant"] = max(out["terms_before"], key=out["terms_before"].get)
    return out


def bpm_angles(mirror_out, last_intact):
    """Over steps 1..last_intact: per angle (gamma, theta, psi) the largest value, the smallest value above
    1e-6 rad, and the number of steps with 1e-6 < angle < 1e-3 (the acos range where a code that does not mirror
    LAMMPS' arithmetic exactly differs by more than 1e-9) or 0 < angle <= 1e-6 (acos(1 - ulp) = 1.5e-8 noise)."""
    res = {}
    for name in ("gamma", "theta", "psi"):
        vals = []
        for s in sorted(mirror_out):
            if 1 <= s <= last_intact:
                d = mirror_out[s][2].get("diag") or {}
                if name in d:
                    vals.append(abs(d[name]))
        active = [x for x in vals if x > 1e-6]
        res[name] = {"max": max(vals) if vals else 0.0, "min_active": min(active) if active else None,
                     "steps_1e-6_to_1e-3": sum(1 for x in vals if 1e-6 < x < 1e-3),
                     "steps_noise_below_1e-6": sum(1 for x in vals if 0 < x <= 1e-6)}
    return res
