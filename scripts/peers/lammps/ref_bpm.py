"""Independent re-implementation of bond bpm/rotational + fix nve/bpm/sphere
(LAMMPS 22Jul2025), written from docs/peers/lammps.md, in plain Python floats
with the same order of operations, so that it can agree bit for bit.

simulate(a, init) -> {step: {1: rec, 2: rec}} with rec holding x..tqz.
`a` is the argparse namespace of gen_bpm.py; `init` the LAMMPS dump at step 0
(used only for the radius and mass actually stored by LAMMPS).
"""
import math

SQRT2 = 1.41421356237309504880


# ---- small vector / quaternion helpers (MathExtra equivalents) ----------
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm3(v):
    val = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if val > 0.0:
        s = 1.0 / math.sqrt(val)
        return [v[0] * s, v[1] * s, v[2] * s]
    return list(v)


def length(v):
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def conj(q):
    return [q[0], -q[1], -q[2], -q[3]]


def qq(a, b):  # Hamilton product a*b
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + b[0] * a[1] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] + b[0] * a[2] + a[3] * b[1] - a[1] * b[3],
            a[0] * b[3] + b[0] * a[3] + a[1] * b[2] - a[2] * b[1]]


def vecquat(a, b):  # (0,a)*b
    return [-a[0] * b[1] - a[1] * b[2] - a[2] * b[3],
            b[0] * a[0] + a[1] * b[3] - a[2] * b[2],
            b[0] * a[1] + a[2] * b[1] - a[0] * b[3],
            b[0] * a[2] + a[0] * b[2] - a[1] * b[1]]


def rot(a, b):  # a * (0,b) * conj(a), as MathExtra::quatrotvec
    t0 = -a[1] * b[0] - a[2] * b[1] - a[3] * b[2]
    t1 = a[0] * b[0] + a[2] * b[2] - a[3] * b[1]
    t2 = a[0] * b[1] + a[3] * b[0] - a[1] * b[2]
    t3 = a[0] * b[2] + a[1] * b[1] - a[2] * b[0]
    return [-a[1] * t0 + a[0] * t1 - a[3] * t2 + a[2] * t3,
            -a[2] * t0 + a[3] * t1 + a[0] * t2 - a[1] * t3,
            -a[3] * t0 - a[2] * t1 + a[1] * t2 + a[0] * t3]


def qnormalize(q):
    n = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return [q[0] * n, q[1] * n, q[2] * n, q[3] * n]


def acos_limit(c):
    return math.acos(min(1.0, max(-1.0, c)))


def richardson_sphere(q, w, dtq):
    wq = vecquat(w, q)
    qfull = qnormalize([q[k] + dtq * wq[k] for k in range(4)])
    qhalf = qnormalize([q[k] + 0.5 * dtq * wq[k] for k in range(4)])
    wq = vecquat(w, qhalf)
    qhalf = qnormalize([qhalf[k] + 0.5 * dtq * wq[k] for k in range(4)])
    return qnormalize([2.0 * qhalf[k] - qfull[k] for k in range(4)])


# ---- the bond law ---------------------------------------------------------
def elastic(P, q1, q2, r, r_mag, r_mag_inv, r0, r0_mag):
    Kr, Ks, Kt, Kb = P["K"]
    Fcr, Fcs, Tct, Tcb = P["crit"]
    r0_mag_inv = 1.0 / r0_mag
    if P["normalize"]:
        Kr *= r0_mag_inv
        Ks *= r0_mag_inv
    q2inv = conj(q2)
    rb = rot(q2inv, r)                      # bond vector in particle 2's body frame
    Fr = Kr * (r_mag - r0_mag)
    F_rot = [Fr * r_mag_inv * c for c in rb]
    c = dot(r0, rb) * r_mag_inv * r0_mag_inv
    gamma = acos_limit(c)
    s = norm3(cross(rb, cross(rb, r0)))
    Fs = [Ks * r_mag * gamma * x for x in s]
    t = norm3(cross(r0, rb))
    Ts = [0.5 * r_mag * Ks * r_mag * gamma * x for x in t]
    # quaternion mq that rotates z onto rb (Wang & Mora 2009)
    temp = r_mag + rb[2]
    if temp < 0.0:
        temp = 0.0
    mq = [SQRT2 * 0.5 * math.sqrt(temp * r_mag_inv), 0.0, 0.0, 0.0]
    temp = math.sqrt(rb[0] * rb[0] + rb[1] * rb[1])
    if temp != 0.0:
        m1 = -SQRT2 * 0.5 / temp
        temp = r_mag - rb[2]
        if temp < 0.0:
            temp = 0.0
        m1 *= math.sqrt(temp * r_mag_inv)
        m2 = -m1
        mq[1] = m1 * rb[1]
        mq[2] = m2 * rb[0]
    qp21 = qq(q2inv, q1)
    q21 = qq(qq(conj(mq), qp21), mq)
    temp = math.sqrt(q21[0] * q21[0] + q21[3] * q21[3])
    if temp != 0.0:
        psi = 2.0 * acos_limit(q21[0] / temp)
    else:
        psi = 0.0
    if q21[3] < 0.0:
        psi = -psi
    if q21[3] == 0.0:
        psi = 0.0
    c = q21[0] * q21[0] - q21[1] * q21[1] - q21[2] * q21[2] + q21[3] * q21[3]
    theta = acos_limit(c)
    mag_out = q21[0] * q21[0] + q21[3] * q21[3]
    mag_in = q21[1] * q21[1] + q21[2] * q21[2]
    if mag_in == 0.0:
        cos_phi = sin_phi = 0.0
    elif mag_out == 0.0:
        cos_phi = q21[2] / math.sqrt(mag_in)
        sin_phi = -q21[1] / math.sqrt(mag_in)
    else:
        cos_phi = q21[1] * q21[3] + q21[0] * q21[2]
        sin_phi = q21[2] * q21[3] - q21[0] * q21[1]
        cos_phi /= math.sqrt(mag_out * mag_in)
        sin_phi /= math.sqrt(mag_out * mag_in)
    Tbp = [-Kb * theta * sin_phi, Kb * theta * cos_phi, 0.0]
    Ttp = [0.0, 0.0, Kt * psi]
    Fsp = [-0.5 * Ks * r_mag * theta * cos_phi, -0.5 * Ks * r_mag * theta * sin_phi, 0.0]
    Tsp = [0.25 * Ks * r_mag * r_mag * theta * sin_phi, -0.25 * Ks * r_mag * r_mag * theta * cos_phi, 0.0]
    Ftmp = rot(mq, Fsp)
    Ttmp = rot(mq, Tsp)
    Fs = [Fs[k] + Ftmp[k] for k in range(3)]
    Ts = [Ts[k] + Ttmp[k] for k in range(3)]
    Tb = rot(mq, Tbp)
    Tt = rot(mq, Ttp)
    F_rot = [F_rot[k] + Fs[k] for k in range(3)]
    f12 = rot(q2, F_rot)
    t12 = rot(q2, [Ts[k] + Tt[k] + Tb[k] for k in range(3)])
    t21 = rot(q2, [Ts[k] - Tt[k] - Tb[k] for k in range(3)])
    B = Fr / Fcr + length(Fs) / Fcs + length(Tb) / Tcb + length(Tt) / Tct
    if B < 0.0:
        B = 0.0
    diag = {"Fr": Fr, "gamma": gamma, "theta": theta, "psi": psi, "B": B}
    return B, f12, t12, t21, diag


def damping(P, v1, v2, w1, w2, rhat, r, f12, t12, t21):
    gn, gs, gr, gt = P["gamma"]
    vn1 = [dot(v1, rhat) * c for c in rhat]
    vn2 = [dot(v2, rhat) * c for c in rhat]
    tmp = [gn * (vn1[k] - vn2[k]) for k in range(3)]
    f12 = [f12[k] + tmp[k] for k in range(3)]
    vt1 = [v1[k] - vn1[k] for k in range(3)]
    vt2 = [v2[k] - vn2[k] for k in range(3)]
    tmp = [0.5 * (vt2[k] - vt1[k]) for k in range(3)]
    s1 = [-0.5 * c for c in cross(w1, r)]
    s1 = [s1[k] - tmp[k] for k in range(3)]
    s2 = [0.5 * c for c in cross(w2, r)]
    s2 = [s2[k] + tmp[k] for k in range(3)]
    tmp = [gs * (s1[k] - s2[k]) for k in range(3)]
    f12 = [f12[k] + tmp[k] for k in range(3)]
    td = [0.5 * c for c in cross(r, tmp)]
    t12 = [t12[k] + td[k] for k in range(3)]
    t21 = [t21[k] + td[k] for k in range(3)]
    vroll = [a - b for a, b in zip(cross(w1, rhat), cross(w2, rhat))]
    td = [0.5 * gr * c for c in cross(r, vroll)]
    t12 = [t12[k] + td[k] for k in range(3)]
    t21 = [t21[k] - td[k] for k in range(3)]
    wn1 = [dot(w1, rhat) * c for c in rhat]
    wn2 = [dot(w2, rhat) * c for c in rhat]
    td = [0.5 * gt * (wn1[k] - wn2[k]) for k in range(3)]
    t12 = [t12[k] + td[k] for k in range(3)]
    t21 = [t21[k] - td[k] for k in range(3)]
    return f12, t12, t21


def pair_hooke(kn, xi, xj, ri, rj):
    """pair granular hooke, no damping, no tangential force: force on i."""
    dx = [xi[k] - xj[k] for k in range(3)]
    rsq = dot(dx, dx)
    radsum = ri + rj
    if not rsq < radsum * radsum:
        return None
    r = math.sqrt(rsq)
    rinv = 1.0 / r
    nx = [rinv * c for c in dx]
    Fn = kn * (radsum - r)
    return [Fn * c for c in nx]


def simulate(a, init):
    P = {"K": a.k, "crit": a.crit, "gamma": a.gamma, "normalize": a.normalize == "yes",
         "smooth": a.smooth == "yes"}
    pairkn = None if a.pair == "none" else float(a.pair.split(":")[1])
    dt = a.dt
    dtf = 0.5 * dt            # ftm2v = 1 in lj units
    dtq = 0.5 * dt
    st = {}
    for i in (1, 2):
        rec = init[0][i]
        st[i] = {"x": [rec["x"], rec["y"], rec["z"]], "m": rec["mass"], "R": rec["radius"],
                 "q": [1.0, 0.0, 0.0, 0.0], "v": [0.0] * 3, "w": [0.0] * 3,
                 "f": [0.0] * 3, "t": [0.0] * 3}
    if a.quat1 is not None:
        st[1]["q"] = list(a.quat1)   # approximate: LAMMPS builds it from axis/angle
    bond = {"alive": True, "r0": None, "r0_mag": None, "special": True}
    out = {}

    def forces():
        for i in (1, 2):
            st[i]["f"] = [0.0] * 3
            st[i]["t"] = [0.0] * 3
        # pair (computed before the bond; skipped while the pair is special)
        if pairkn is not None and not bond["special"]:
            fi = pair_hooke(pairkn, st[1]["x"], st[2]["x"], st[1]["R"], st[2]["R"])
            if fi is not None:
                st[1]["f"] = [st[1]["f"][k] + fi[k] for k in range(3)]
                st[2]["f"] = [st[2]["f"][k] - fi[k] for k in range(3)]
        if not bond["alive"]:
            return
        x1, x2 = st[1]["x"], st[2]["x"]
        if bond["r0"] is None:       # store_data at the first bond compute (setup of run 1)
            d = [x1[k] - x2[k] for k in range(3)]
            rr = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
            rinv = 1.0 / rr
            bond["r0_mag"] = rr
            bond["r0"] = [d[0] * rinv, d[1] * rinv, d[2] * rinv]
        r0_mag = bond["r0_mag"]
        r0 = [c * r0_mag for c in bond["r0"]]
        r = [x1[k] - x2[k] for k in range(3)]
        r_mag = math.sqrt(dot(r, r))
        r_mag_inv = 1.0 / r_mag
        rhat = [r_mag_inv * c for c in r]
        B, f12, t12, t21, diag = elastic(P, st[1]["q"], st[2]["q"], r, r_mag, r_mag_inv, r0, r0_mag)
        bond["diag"] = diag
        if B >= 1.0:
            bond["alive"] = False
            bond["broke_at"] = step[0]
            return
        f12, t12, t21 = damping(P, st[1]["v"], st[2]["v"], st[1]["w"], st[2]["w"], rhat, r, f12, t12, t21)
        sm = 1.0
        if P["smooth"]:
            sm = B * B
            sm = 1.0 - sm * sm
        st[1]["f"] = [st[1]["f"][k] - f12[k] * sm for k in range(3)]
        st[1]["t"] = [st[1]["t"][k] + t21[k] * sm for k in range(3)]
        st[2]["f"] = [st[2]["f"][k] + f12[k] * sm for k in range(3)]
        st[2]["t"] = [st[2]["t"][k] + t12[k] * sm for k in range(3)]

    def record():
        out[step[0]] = {}
        for i in (1, 2):
            s = st[i]
            out[step[0]][i] = {"x": s["x"][0], "y": s["x"][1], "z": s["x"][2],
                               "fx": s["f"][0], "fy": s["f"][1], "fz": s["f"][2],
                               "tqx": s["t"][0], "tqy": s["t"][1], "tqz": s["t"][2],
                               "vx": s["v"][0], "vy": s["v"][1], "vz": s["v"][2],
                               "omegax": s["w"][0], "omegay": s["w"][1], "omegaz": s["w"][2],
                               "c_nb": 1.0 if bond["alive"] else 0.0,
                               "B": bond.get("diag", {}).get("B", 0.0) if bond["alive"] else None,
                               "diag": dict(bond.get("diag", {}))}

    step = [0]
    first = True
    for ph in a.phase:
        for i in (1, 2):                    # None: a free atom keeps its integrated v and w
            if ph["v%d" % i] is not None:
                st[i]["v"] = list(ph["v%d" % i])
            if ph["w%d" % i] is not None:
                st[i]["w"] = list(ph["w%d" % i])
        # setup: forces without integration; special bits of a broken bond are
        # cleared by fix update/special/bonds (pre_force of the next step)
        if not bond["alive"]:
            bond["special"] = False
        forces()
        if first:
            record()
            first = False
        for _ in range(ph["n"]):
            step[0] += 1
            for i in (1, 2):
                s = st[i]
                dtfm = dtf / s["m"]
                s["v"] = [s["v"][k] + dtfm * s["f"][k] for k in range(3)]
                s["x"] = [s["x"][k] + dt * s["v"][k] for k in range(3)]
                dtir = dtf / (0.4 * (s["R"] * s["R"] * s["m"]))
                s["w"] = [s["w"][k] + dtir * s["t"][k] for k in range(3)]
                s["q"] = richardson_sphere(s["q"], s["w"], dtq)
            if not bond["alive"]:
                bond["special"] = False      # pre_force: pair now included
            forces()
            for i in (1, 2):
                s = st[i]
                dtfm = dtf / s["m"]
                s["v"] = [s["v"][k] + dtfm * s["f"][k] for k in range(3)]
                dtir = dtf / (0.4 * (s["R"] * s["R"] * s["m"]))
                s["w"] = [s["w"][k] + dtir * s["t"][k] for k in range(3)]
            record()
    return out, bond
