"""Independent re-implementation of pair granular (GranularModel and its sub
models), of the classic pair styles gran/hooke, gran/hooke/history and
gran/hertz/history, and of fix nve/sphere
(LAMMPS 22Jul2025), written from docs/peers/lammps.md in plain Python floats
with the same order of operations.

simulate(a, init) -> {step: {1: rec, 2: rec}};  `a` is gen_gran.py's namespace.
"""
import math

EPS = 1e-10
TWOTHIRDS = 2.0 / 3.0
FOURTHIRDS = 4.0 / 3.0
SQRT2 = 1.41421356237309504880


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def length(v):
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def rotate_rescale(v, n):
    rsht = dot(v, n)
    shrmag = length(v)
    v = [v[k] - rsht * n[k] for k in range(3)]
    prjmag = length(v)
    scale = shrmag / prjmag if prjmag > 0.0 else 0.0
    return [c * scale for c in v]


def powint(x, n):
    """MathSpecial::powint (binary exponentiation)."""
    if x == 0.0:
        return 0.0
    nn = abs(n)
    ww = x
    yy = 1.0
    while nn != 0:
        if nn & 1:
            yy *= ww
        nn >>= 1
        ww *= ww
    return yy if n > 0 else 1.0 / yy


def mixE(E1, E2, n1, n2):
    f1 = (1 - n1 * n1) / E1
    f2 = (1 - n2 * n2) / E2
    return 1 / (f1 + f2)


def mixG(E1, E2, n1, n2):
    f1 = 2 * (2 - n1) * (1 + n1) / E1
    f2 = 2 * (2 - n2) * (1 + n2) / E2
    return 1 / (f1 + f2)


class Model:
    """GranularModel::calculate_forces for one pair (contact_type PAIR)."""

    def __init__(self, a):
        f = a.normal.split(":")
        self.normal = f[0]
        if f[0] in ("hooke", "hertz"):
            self.kn, self.ndamp = float(f[1]), float(f[2])
        elif f[0] == "hertz/material":
            self.E, self.ndamp, self.nu = float(f[1]), float(f[2]), float(f[3])
            self.kn = FOURTHIRDS * mixE(self.E, self.E, self.nu, self.nu)
        else:
            raise ValueError(f[0])
        self.damping = (a.damping or "viscoelastic").split(":")[0]
        cor = self.ndamp
        if self.damping == "tsuji":
            # 22Jul2025: Marshall eq. 53 polynomial, WITHOUT the later sqrt(2) factor
            d = 1.2728 - 4.2783 * cor + 11.087 * (cor * cor)
            d += -22.348 * (cor * cor * cor) + 27.467 * powint(cor, 4)
            d += -18.022 * powint(cor, 5) + 4.8218 * powint(cor, 6)
            self.ddamp = d
        elif self.damping == "coeff_restitution":
            lc = math.log(cor)
            if self.normal == "hooke":
                self.ddamp = -2 * lc / math.sqrt(math.pi * math.pi + lc * lc)
            else:
                self.ddamp = -1.22474487139158894067 * 1.82574185835055380345 * lc
                self.ddamp /= math.sqrt(math.pi * math.pi + lc * lc)
        else:
            self.ddamp = cor
        t = a.tangential.split(":")
        self.tang = t[0]
        if t[0] == "linear_nohistory":
            self.kt, self.xt, self.mu = 0.0, float(t[1]), float(t[2])
        else:
            self.xt, self.mu = float(t[2]), float(t[3])
            if t[1] == "NULL":
                self.kt = 8.0 * mixG(self.E, self.E, self.nu, self.nu)
            else:
                self.kt = float(t[1])
        self.rolling = None
        if a.rolling:
            r = a.rolling.split(":")
            assert r[0] == "sds"
            self.rolling = [float(r[1]), float(r[2]), float(r[3])]
        self.twisting = None
        if a.twisting:
            w = a.twisting.split(":")
            self.twisting = w[0]
            if w[0] == "sds":
                self.tw = [float(w[1]), float(w[2]), float(w[3])]
        self.limit_damping = a.limit_damping
        self.hist = {"t": [0.0] * 3, "r": [0.0] * 3, "w": 0.0}
        self.count = {"contact": 0, "tslip": 0, "rslip": 0, "wslip": 0}

    def compute(self, xi, xj, vi, vj, wi, wj, radi, radj, meff, dt, history_update):
        h = self.hist
        dx = [xi[k] - xj[k] for k in range(3)]
        rsq = dot(dx, dx)
        radsum = radi + radj
        Reff = radi * radj / radsum
        if not rsq < radsum * radsum:
            h["t"], h["r"], h["w"] = [0.0] * 3, [0.0] * 3, 0.0
            return None
        r = math.sqrt(rsq)
        rinv = 1.0 / r
        delta = radsum - r
        dR = delta * Reff
        self.count["contact"] += 1
        vr = [vi[k] - vj[k] for k in range(3)]
        nx = [rinv * c for c in dx]
        vnnr = dot(vr, nx)
        vn = [vnnr * c for c in nx]
        vt = [vr[k] - vn[k] for k in range(3)]
        wr = [radi * wi[k] + radj * wj[k] for k in range(3)]
        tmp = cross(wr, nx)
        vtr = [vt[k] - tmp[k] for k in range(3)]
        vrel = length(vtr)
        a = math.sqrt(dR)               # contact radius (default model)
        if self.normal == "hooke":
            Fnormal = self.kn * delta
        else:
            Fnormal = self.kn * a * delta
        if self.damping == "viscoelastic":
            pref = self.ddamp * meff * a
        elif self.damping == "velocity":
            pref = self.ddamp
        elif self.damping == "mass_velocity":
            pref = self.ddamp * meff
        else:  # tsuji, coeff_restitution
            s1 = max(0.0, meff * Fnormal / delta) if delta > 0.0 else 0.0
            pref = self.ddamp * math.sqrt(s1)
        Fdamp = -pref * vnnr
        Fntot = Fnormal + Fdamp
        if self.limit_damping and Fntot < 0.0:
            Fntot = 0.0
        Fncrit = abs(Fntot)
        # tangential
        damp_t = self.xt * pref
        Fscrit = Fncrit * self.mu
        if self.tang == "linear_nohistory":
            fsmag = damp_t * vrel
            Ft = min(Fscrit, fsmag) / vrel if vrel != 0.0 else 0.0
            fs = [-Ft * c for c in vtr]
        else:
            k = self.kt if self.tang == "linear_history" else self.kt * a
            hist = h["t"]
            if history_update:
                rsht = dot(hist, nx)
                if abs(rsht) * k > EPS * Fscrit:
                    hist = rotate_rescale(hist, nx)
                hist = [hist[c] + dt * vtr[c] for c in range(3)]
            fs = [-k * c for c in hist]
            fdamp = [-damp_t * c for c in vtr]
            fs = [fs[c] + fdamp[c] for c in range(3)]
            magfs = length(fs)
            if magfs > Fscrit:
                self.count["tslip"] += 1
                if length(hist) != 0.0:
                    # 22Jul2025 form: 1/|fs| first, history from the scaled force
                    magfs_inv = 1.0 / magfs
                    sc = Fscrit * magfs_inv
                    hist = [sc * c for c in fs]
                    tmp = [damp_t * c for c in vtr]
                    hist = [hist[c] + tmp[c] for c in range(3)]
                    m1k = -1.0 / k
                    hist = [c * m1k for c in hist]
                    fs = [c * sc for c in fs]
                else:
                    fs = [0.0] * 3
            h["t"] = hist
        forces = [Fntot * c for c in nx]
        forces = [forces[c] + fs[c] for c in range(3)]
        ti = cross(nx, fs)
        ti = [c * -1 for c in ti]
        tj = list(ti)
        di = radi - 0.5 * delta
        dj = radj - 0.5 * delta
        ti = [c * di for c in ti]
        tj = [c * dj for c in tj]
        if self.rolling or self.twisting:
            relrot = [wi[c] - wj[c] for c in range(3)]
        if self.rolling:
            kr, gr, mur = self.rolling
            vrl = [Reff * (relrot[1] * nx[2] - relrot[2] * nx[1]),
                   Reff * (relrot[2] * nx[0] - relrot[0] * nx[2]),
                   Reff * (relrot[0] * nx[1] - relrot[1] * nx[0])]
            Frcrit = mur * Fncrit
            ht = list(h["r"])
            if history_update:
                rd = dot(ht, nx)
                if abs(rd) * kr > EPS * Frcrit:
                    ht = rotate_rescale(ht, nx)
                ht = [ht[c] + dt * vrl[c] for c in range(3)]
            fr = [-kr * ht[c] + -gr * vrl[c] for c in range(3)]
            magfr = length(fr)
            if magfr > Frcrit:
                self.count["rslip"] += 1
                if length(ht) != 0.0:
                    k_inv = 1.0 / kr
                    magfr_inv = 1.0 / magfr
                    s = -Frcrit * k_inv * magfr_inv
                    ht = [s * c for c in fr]
                    s2 = -gr * k_inv
                    t2 = [s2 * c for c in vrl]
                    ht = [ht[c] + t2[c] for c in range(3)]
                    s3 = Frcrit * magfr_inv
                    fr = [c * s3 for c in fr]
                else:
                    fr = [0.0] * 3
            if history_update:
                h["r"] = ht
            torroll = cross(nx, fr)
            torroll = [c * Reff for c in torroll]
            ti = [ti[c] + torroll[c] for c in range(3)]
            tj = [tj[c] - torroll[c] for c in range(3)]
        if self.twisting:
            magtwist = dot(relrot, nx)
            if self.twisting == "marshall":
                k = 0.5 * self.kt * a * a
                damp = 0.5 * damp_t * a * a
                mu = TWOTHIRDS * self.mu * a
            else:
                k, damp, mu = self.tw
            if history_update:
                h["w"] += magtwist * dt
            mt = -k * h["w"] - damp * magtwist
            sign = float((magtwist > 0) - (magtwist < 0))
            Mtcrit = mu * Fncrit
            if abs(mt) > Mtcrit:
                self.count["wslip"] += 1
                h["w"] = (Mtcrit * sign - damp * magtwist) / k
                mt = -Mtcrit * sign
            tt = [mt * c for c in nx]
            ti = [ti[c] + tt[c] for c in range(3)]
            tj = [tj[c] - tt[c] for c in range(3)]
        return forces, ti, tj


class Classic:
    """pair gran/hooke, gran/hooke/history, gran/hertz/history (a.classic_style, gran/hooke/history by default)."""

    def __init__(self, a):
        v = a.classic.split(",")
        self.style = getattr(a, "classic_style", "gran/hooke/history")
        self.kn = float(v[0])
        self.kt = self.kn * 2.0 / 7.0 if v[1] == "NULL" else float(v[1])
        self.gamman = float(v[2])
        self.gammat = 0.5 * self.gamman if v[3] == "NULL" else float(v[3])
        self.xmu = float(v[4])
        if int(v[5]) == 0:
            self.gammat = 0.0
        self.limit_damping = len(v) > 6 and v[6] == "limit_damping"
        self.shear = [0.0] * 3
        self.count = {"contact": 0, "tslip": 0, "limited": 0}

    def compute(self, xi, xj, vi, vj, wi, wj, radi, radj, meff, dt, shearupdate):
        d = [xi[k] - xj[k] for k in range(3)]
        rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        radsum = radi + radj
        if rsq >= radsum * radsum:
            self.shear = [0.0] * 3
            return None
        r = math.sqrt(rsq)
        rinv = 1.0 / r
        rsqinv = 1.0 / rsq
        vr = [vi[k] - vj[k] for k in range(3)]
        vnnr = vr[0] * d[0] + vr[1] * d[1] + vr[2] * d[2]
        vn = [d[k] * vnnr * rsqinv for k in range(3)]
        vt = [vr[k] - vn[k] for k in range(3)]
        wr = [(radi * wi[k] + radj * wj[k]) * rinv for k in range(3)]
        damp = meff * self.gamman * vnnr * rsqinv
        ccel = self.kn * (radsum - r) * rinv - damp
        hertz = self.style == "gran/hertz/history"
        if hertz:
            polyhertz = math.sqrt((radsum - r) * radi * radj / radsum)
            ccel *= polyhertz
        if self.limit_damping and ccel < 0.0:
            self.count["limited"] += 1
            ccel = 0.0
        vtr = [vt[0] - (d[2] * wr[1] - d[1] * wr[2]),
               vt[1] - (d[0] * wr[2] - d[2] * wr[0]),
               vt[2] - (d[1] * wr[0] - d[0] * wr[1])]
        self.count["contact"] += 1
        mg = meff * self.gammat
        if self.style == "gran/hooke":
            vrel = math.sqrt(vtr[0] * vtr[0] + vtr[1] * vtr[1] + vtr[2] * vtr[2])
            fn = self.xmu * abs(ccel * r)
            fsv = mg * vrel
            ft = (fn if fn < fsv else fsv) / vrel if vrel != 0.0 else 0.0
            if vrel != 0.0 and fn < fsv:
                self.count["tslip"] += 1
            fs = [-ft * vtr[k] for k in range(3)]
        else:
            sh = self.shear
            if shearupdate:
                sh = [sh[k] + vtr[k] * dt for k in range(3)]
            shrmag = math.sqrt(sh[0] * sh[0] + sh[1] * sh[1] + sh[2] * sh[2])
            rsht = sh[0] * d[0] + sh[1] * d[1] + sh[2] * d[2]
            rsht *= rsqinv
            if shearupdate:
                sh = [sh[k] - rsht * d[k] for k in range(3)]
            if hertz:
                fs = [-polyhertz * (self.kt * sh[k] + mg * vtr[k]) for k in range(3)]
            else:
                fs = [-(self.kt * sh[k] + mg * vtr[k]) for k in range(3)]
            fsm = math.sqrt(fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2])
            fn = self.xmu * abs(ccel * r)
            if fsm > fn:
                self.count["tslip"] += 1
                if shrmag != 0.0:
                    sh = [(fn / fsm) * (sh[k] + mg * vtr[k] / self.kt) - mg * vtr[k] / self.kt for k in range(3)]
                    fs = [fs[k] * (fn / fsm) for k in range(3)]
                else:
                    fs = [0.0] * 3
            self.shear = sh
        forces = [d[k] * ccel + fs[k] for k in range(3)]
        tor = [rinv * (d[1] * fs[2] - d[2] * fs[1]),
               rinv * (d[2] * fs[0] - d[0] * fs[2]),
               rinv * (d[0] * fs[1] - d[1] * fs[0])]
        ti = [-radi * c for c in tor]
        tj = [-radj * c for c in tor]
        return forces, ti, tj


def simulate(a, init):
    model = Classic(a) if a.classic else Model(a)
    dt = a.dt
    dtf = 0.5 * dt
    dtfrot = dtf / 0.4
    st = {}
    for i in (1, 2):
        rec = init[0][i]
        st[i] = {"x": [rec["x"], rec["y"], rec["z"]], "m": rec["mass"], "R": rec["radius"],
                 "v": [0.0] * 3, "w": [0.0] * 3, "f": [0.0] * 3, "t": [0.0] * 3}
    out = {}
    step = [0]

    def forces(update):
        s1, s2 = st[1], st[2]
        for s in (s1, s2):
            s["f"] = [0.0] * 3
            s["t"] = [0.0] * 3
        mi, mj = s1["m"], s2["m"]
        meff = mi * mj / (mi + mj)
        res = model.compute(s1["x"], s2["x"], s1["v"], s2["v"], s1["w"], s2["w"],
                            s1["R"], s2["R"], meff, dt, update)
        if res is None:
            return
        fo, ti, tj = res
        s1["f"] = [s1["f"][k] + fo[k] for k in range(3)]
        s1["t"] = [s1["t"][k] + ti[k] for k in range(3)]
        s2["f"] = [s2["f"][k] - fo[k] for k in range(3)]
        s2["t"] = [s2["t"][k] + tj[k] for k in range(3)]

    def record():
        out[step[0]] = {i: {"x": st[i]["x"][0], "y": st[i]["x"][1], "z": st[i]["x"][2],
                            "fx": st[i]["f"][0], "fy": st[i]["f"][1], "fz": st[i]["f"][2],
                            "tqx": st[i]["t"][0], "tqy": st[i]["t"][1], "tqz": st[i]["t"][2],
                            "vx": st[i]["v"][0], "vy": st[i]["v"][1], "vz": st[i]["v"][2],
                            "omegax": st[i]["w"][0], "omegay": st[i]["w"][1], "omegaz": st[i]["w"][2]}
                        for i in (1, 2)}

    first = True
    # fix move linear (a.move_linear): the driven atoms are placed from each run's start, x = x0 + v (n - n0) dt,
    # with v as set and w untouched; fix nve/sphere integrates the free ones only
    linear = getattr(a, "move_linear", False)
    moved = [i for i in (1, 2) if linear and all(ph["v%d" % i] is not None for ph in a.phase)]
    for ph in a.phase:
        for i in (1, 2):                    # None: a free atom keeps its integrated v and w
            if ph["v%d" % i] is not None:
                st[i]["v"] = list(ph["v%d" % i])
            if ph["w%d" % i] is not None:
                st[i]["w"] = list(ph["w%d" % i])
        origin = step[0]
        for i in moved:
            st[i]["x0"] = st[i]["x"][:]
        forces(False)                       # setup: history is not advanced
        if first:
            record()
            first = False
        for _ in range(ph["n"]):
            step[0] += 1
            for i, s in st.items():
                if i in moved:
                    delta = (step[0] - origin) * dt
                    s["x"] = [s["x0"][k] + s["v"][k] * delta for k in range(3)]
                    continue
                dtfm = dtf / s["m"]
                s["v"] = [s["v"][k] + dtfm * s["f"][k] for k in range(3)]
                s["x"] = [s["x"][k] + dt * s["v"][k] for k in range(3)]
                dtir = dtfrot / (s["R"] * s["R"] * s["m"])
                s["w"] = [s["w"][k] + dtir * s["t"][k] for k in range(3)]
            forces(True)
            for i, s in st.items():
                if i in moved:
                    continue
                dtfm = dtf / s["m"]
                s["v"] = [s["v"][k] + dtfm * s["f"][k] for k in range(3)]
                dtir = dtfrot / (s["R"] * s["R"] * s["m"])
                s["w"] = [s["w"][k] + dtir * s["t"][k] for k in range(3)]
            record()
    return out, model
