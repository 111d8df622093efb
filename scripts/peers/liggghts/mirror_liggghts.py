"""An independent re-implementation of a LIGGGHTS 3.8.0 two-atom run, from docs/peers/liggghts.md.

    python3 scripts/peers/liggghts/mirror_liggghts.py OUTDIR CASE.json [CASE.json ...]

Writes OUTDIR/<name>.csv with the columns of run_liggghts.py. Pure Python,
no LIGGGHTS code: pair gran model hooke|hertz, tangential history, cohesion
sjkr, rolling_friction epsd2|cdt; fix nve/sphere and fix move variable
(velocity variables); Verlet::setup and Verlet::run order; neighbour list
rebuild when an atom moved more than skin/2 (history kept only for pairs in
contact at the rebuild).
"""
import json
import math
import os
import sys

SQRT56 = 0.91287092917527685576161630466800355658790782499663875  # as the source spells it


class Atom:
    def __init__(self, a):
        self.x = [float(c) for c in a["pos"]]
        self.r = float(a["r"])
        self.m = 4.0 * math.pi / 3.0 * self.r * self.r * self.r * float(a["density"])
        self.mode = a["mode"]
        self.v = [0.0, 0.0, 0.0]
        self.w = [0.0, 0.0, 0.0]
        if self.mode in ("nve", "static"):
            self.v = [float(c) for c in a.get("vel", [0, 0, 0])]
            self.w = [float(c) for c in a.get("omega", [0, 0, 0])]
        self.f = [0.0, 0.0, 0.0]
        self.tq = [0.0, 0.0, 0.0]
        self.xhold = self.x[:]


class Mirror:
    def __init__(self, c):
        self.c = c
        m = c["mat"]
        self.dt = float(c["dt"])
        self.at = [Atom(a) for a in c["atoms"]]
        nu, Y = m["nu"], m["Y"]
        # one atom type: the matrices of global_properties.cpp
        self.Yeff = 1. / ((1. - nu ** 2.) / Y + (1. - nu ** 2.) / Y)
        self.Geff = 1. / (2. * (2. - nu) * (1. + nu) / Y + 2. * (2. - nu) * (1. + nu) / Y)
        self.lne = math.log(m["e"])
        self.beta = self.lne / math.sqrt(self.lne ** 2. + math.pi ** 2.)
        self.mu, self.mu_r, self.ced, self.charVel = m["mu"], m.get("mu_r", 0.0), m.get("ced", 0.0), m.get("charVel", 0.0)
        o = c.get("options", {})
        self.limitForce = o.get("limitForce", "off") == "on"
        self.tdamp = o.get("tangential_damping", "on") == "on"
        self.ktToKn = o.get("ktToKnUser", "off") == "on"
        self.torsion = o.get("torsionTorque", "off") == "on"
        self.tangential_reduce = o.get("tangential_reduce", "off") == "on"
        self.skin = float(c["skin"])
        self.shear = [0.0, 0.0, 0.0]      # history of pair (i = atom 1, j = atom 2)
        self.rhist = [0.0, 0.0, 0.0]
        self.flag = False                 # contact flag of the pair in the neighbour list
        self.in_list = False
        self.rows = []

    # -------------------------------------------------------------- neighbour list
    def build(self):
        """neigh_gran: pair listed within (radsum + skin); history kept only if touching now and flagged."""
        a, b = self.at
        d = [a.x[k] - b.x[k] for k in range(3)]
        rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        radsum = (a.r + b.r) * 1.0
        self.in_list = rsq <= (radsum + self.skin) * (radsum + self.skin)
        if not (self.in_list and rsq < radsum * radsum and self.flag):
            self.shear = [0.0, 0.0, 0.0]
            self.rhist = [0.0, 0.0, 0.0]
            self.flag = False
        for t in self.at:
            t.xhold = t.x[:]

    def decide(self):
        trig = 0.25 * self.skin * self.skin
        for t in self.at:
            d = [t.x[k] - t.xhold[k] for k in range(3)]
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > trig:
                return True
        return False

    # -------------------------------------------------------------- pair gran
    def pair(self, update):
        for t in self.at:
            t.f = [0.0, 0.0, 0.0]
            t.tq = [0.0, 0.0, 0.0]
        if not self.in_list:
            return
        I, J = self.at
        dt = self.dt
        delx, dely, delz = I.x[0] - J.x[0], I.x[1] - J.x[1], I.x[2] - J.x[2]
        rsq = delx * delx + dely * dely + delz * delz
        radi, radj = I.r, J.r
        radsum = radi + radj
        if not rsq < radsum * radsum:
            return  # not touching; history left as it is (no surfacesClose with contact_distance_factor 1)
        r = math.sqrt(rsq)
        rinv = 1.0 / r
        en = [delx * rinv, dely * rinv, delz * rinv]
        meff = I.m * J.m / (I.m + J.m)
        Fi = [0.0, 0.0, 0.0]
        Ti = [0.0, 0.0, 0.0]
        Tj = [0.0, 0.0, 0.0]
        # surface model default
        vr = [I.v[k] - J.v[k] for k in range(3)]
        vn = vr[0] * en[0] + vr[1] * en[1] + vr[2] * en[2]
        vt = [vr[k] - vn * en[k] for k in range(3)]
        deltan = radsum - r
        cri = radi - 0.5 * deltan
        crj = radj - 0.5 * deltan
        wr = [(cri * I.w[k] + crj * J.w[k]) * rinv for k in range(3)]
        vtr = [vt[0] - (delz * wr[1] - dely * wr[2]),
               vt[1] - (delx * wr[2] - delz * wr[0]),
               vt[2] - (dely * wr[0] - delx * wr[1])]
        # normal model
        reff = radi * radj / (radi + radj)
        Y = self.Yeff
        if self.c["model"] == "hooke":
            sqrtval = math.sqrt(reff)
            kn = 16. / 15. * sqrtval * Y * math.pow(15. * meff * self.charVel * self.charVel / (16. * sqrtval * Y), 0.2)
            kt = kn
            if self.ktToKn:
                kt *= 0.285714286
            l2 = self.lne * self.lne
            gamman = math.sqrt(4. * meff * kn * l2 / (l2 + math.pi * math.pi))
            gammat = gamman if self.tdamp else 0.0
        else:
            sqrtval = math.sqrt(reff * deltan)
            Sn = 2. * Y * sqrtval
            St = 8. * self.Geff * sqrtval
            kn = 4. / 3. * Y * sqrtval
            kt = St
            gamman = -2. * SQRT56 * self.beta * math.sqrt(Sn * meff)
            gammat = -2. * SQRT56 * self.beta * math.sqrt(St * meff) if self.tdamp else 0.0
        Fn = -gamman * vn + kn * deltan
        if self.limitForce and Fn < 0.0:
            Fn = 0.0
        Fi = [Fi[k] + Fn * en[k] for k in range(3)]
        Fn_for_friction = Fn
        # cohesion sjkr
        if self.c["cohesion"] == "sjkr":
            Acont = - math.pi / 4 * ((r - radi - radj) * (r + radi - radj) * (r - radi + radj) * (r + radi + radj)) / (r * r)
            Fn_coh = -self.ced * Acont
            if self.tangential_reduce:
                Fn_for_friction += Fn_coh
            Fi = [Fi[k] + Fn_coh * en[k] for k in range(3)]
        # tangential history
        sh = self.shear
        if update:
            sh = [sh[k] + vtr[k] * dt for k in range(3)]
            rsht = sh[0] * en[0] + sh[1] * en[1] + sh[2] * en[2]
            sh = [sh[k] - rsht * en[k] for k in range(3)]
        shrmag = math.sqrt(sh[0] * sh[0] + sh[1] * sh[1] + sh[2] * sh[2])
        Ft = [-(kt * sh[k]) for k in range(3)]
        Ft_shear = kt * shrmag
        Ft_friction = self.mu * abs(Fn_for_friction)
        if Ft_shear > Ft_friction:
            if shrmag != 0.0:
                ratio = Ft_friction / Ft_shear
                Ft = [Ft[k] * ratio for k in range(3)]
                if update:
                    sh = [-Ft[k] / kt for k in range(3)]
            else:
                Ft = [0.0, 0.0, 0.0]
        else:
            Ft = [Ft[k] - gammat * vtr[k] for k in range(3)]
        if update:
            self.shear = sh
        tor = [en[1] * Ft[2] - en[2] * Ft[1], en[2] * Ft[0] - en[0] * Ft[2], en[0] * Ft[1] - en[1] * Ft[0]]
        Fi = [Fi[k] + Ft[k] for k in range(3)]
        Ti = [Ti[k] - cri * tor[k] for k in range(3)]
        Tj = [Tj[k] - crj * tor[k] for k in range(3)]
        # rolling
        rt = [0.0, 0.0, 0.0]
        if self.c["rolling"] == "epsd2":
            w = [I.w[k] - J.w[k] for k in range(3)]
            if not self.torsion:
                wd = w[0] * en[0] + w[1] * en[1] + w[2] * en[2]
                w = [w[k] - en[k] * wd for k in range(3)]
            kr = kt * reff * reff
            rt = [self.rhist[k] + w[k] * (dt * kr) for k in range(3)]
            mag = math.sqrt(rt[0] * rt[0] + rt[1] * rt[1] + rt[2] * rt[2])
            rmax = abs(Fn_for_friction) * reff * self.mu_r
            if mag > rmax:
                fac = rmax / mag
                rt = [rt[k] * fac for k in range(3)]
            if update:
                self.rhist = rt[:]
        elif self.c["rolling"] == "cdt":
            w = [I.w[k] - J.w[k] for k in range(3)]
            mag = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
            if mag > 0.:
                s = self.mu_r * kn * deltan * reff / mag
                rt = [w[k] * s for k in range(3)]
                if not self.torsion:
                    d = rt[0] * en[0] + rt[1] * en[1] + rt[2] * en[2]
                    rt = [rt[k] - en[k] * d for k in range(3)]
        Ti = [Ti[k] - rt[k] for k in range(3)]
        Tj = [Tj[k] + rt[k] for k in range(3)]
        self.flag = True
        I.f = [I.f[k] + Fi[k] for k in range(3)]
        I.tq = [I.tq[k] + Ti[k] for k in range(3)]
        J.f = [J.f[k] - Fi[k] for k in range(3)]
        J.tq = [J.tq[k] + Tj[k] for k in range(3)]

    # -------------------------------------------------------------- integrators
    def initial_integrate(self, seg, n_in_seg):
        dt = self.dt
        dtf = 0.5 * dt * 1.0
        for k, t in enumerate(self.at):
            if t.mode == "nve":
                dtfm = dtf / (t.m * 1.0)
                t.v = [t.v[d] + dtfm * t.f[d] for d in range(3)]
                t.x = [t.x[d] + dt * t.v[d] for d in range(3)]
                dtirotate = (dtf / 0.4) / (t.r * t.r * t.m)
                t.w = [t.w[d] + dtirotate * t.tq[d] for d in range(3)]
            elif t.mode == "move":
                t.v = [float(c) for c in seg["vel"][k]]
                if "flip" in seg and n_in_seg > seg["flip"]:
                    t.v = [c * (1 - 2 * 1) for c in t.v]
                if self.c.get("drive") == "move_linear":   # fix move linear: x = xoriginal + v delta
                    delta = n_in_seg * dt
                    t.x = [t.x0[d] + t.v[d] * delta for d in range(3)]
                else:
                    t.x = [t.x[d] + dt * t.v[d] for d in range(3)]

    def final_integrate(self):
        dtf = 0.5 * self.dt * 1.0
        for t in self.at:
            if t.mode == "nve":
                dtfm = dtf / (t.m * 1.0)
                t.v = [t.v[d] + dtfm * t.f[d] for d in range(3)]
                dtirotate = (dtf / 0.4) / (t.r * t.r * t.m)
                t.w = [t.w[d] + dtirotate * t.tq[d] for d in range(3)]

    def record(self, step):
        row = [step]
        for t in self.at:
            row += t.x + t.v + t.f + t.w + t.tq
        if self.in_list and self.flag_touching():
            row += self.shear[:]
            if self.c["rolling"] == "epsd2":
                row += self.rhist[:]
        else:
            row += [math.nan] * (6 if self.c["rolling"] == "epsd2" else 3)
        self.rows.append(row)

    def flag_touching(self):
        a, b = self.at
        d = [a.x[k] - b.x[k] for k in range(3)]
        rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        return rsq < (a.r + b.r) * (a.r + b.r)

    def run(self):
        step = 0
        for si, seg in enumerate(self.c["segments"]):
            if not (seg.get("continue") and si > 0):   # a new run command (a continued segment has none)
                for k, t in enumerate(self.at):
                    if t.mode in ("move", "static"):
                        t.w = [float(c) for c in seg["omega"][k]]
                    t.x0 = t.x[:]   # fix move linear's xoriginal, made at this run
                # Verlet::setup: neighbour build, forces without history update
                self.build()
                self.pair(update=False)
            if si == 0:
                self.record(0)
            for n in range(1, seg["steps"] + 1):
                step += 1
                self.initial_integrate(seg, n)
                if self.decide():
                    self.build()
                self.pair(update=True)
                self.final_integrate()
                self.record(step)
        return self.rows


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for p in sys.argv[2:]:
        with open(p) as fh:
            c = json.load(fh)
        rows = Mirror(c).run()
        with open(os.path.join(out, c["name"] + ".csv"), "w") as fh:
            for r in rows:
                fh.write(",".join(repr(float(x)) if not isinstance(x, int) else str(x) for x in r) + "\n")


if __name__ == "__main__":
    main()
