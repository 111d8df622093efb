"""An independent re-implementation of YADE's two-sphere step, from docs/peers/yade.md.

    python3 scripts/peers/yade/mirror_yade.py OUTDIR CASE.json [CASE.json ...]

Writes OUTDIR/<name>.csv with the same columns as run_yade.py. Pure Python
(floats are IEEE doubles), no YADE code: the formulas and their order are the
ones the note gives. Laws: frict (Ip2_FrictMat_FrictMat_FrictPhys +
Law2_ScGeom_FrictPhys_CundallStrack), cohfrict (Ip2_CohFrictMat... +
Law2_ScGeom6D_CohFrictPhys_CohesionMoment), jcfpm (Ip2_JCFpmMat... +
Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM).
"""
import json
import math
import os
import sys

# ---------------------------------------------------------------- vectors


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def mul(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def neg(a):
    return [-a[0], -a[1], -a[2]]


ZERO = [0.0, 0.0, 0.0]

# ------------------------------------------------------------ quaternions (w, x, y, z)


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by + ay * bw + az * bx - ax * bz,
            aw * bz + az * bw + ax * by - ay * bx]


def qconj(q):
    return [q[0], -q[1], -q[2], -q[3]]


def qnormalized(q):
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return [c / n for c in q]


def q_from_angle_axis(angle, axis):
    h = 0.5 * angle
    s = math.sin(h)
    return [math.cos(h), axis[0] * s, axis[1] * s, axis[2] * s]


def angle_axis(q):
    """Eigen 3.4 AngleAxis(quaternion): angle in [0, pi]."""
    v = q[1:]
    n = norm(v)
    if n != 0.0:
        angle = 2.0 * math.atan2(n, abs(q[0]))
        if q[0] < 0.0:
            n = -n
        return angle, [v[0] / n, v[1] / n, v[2] / n]
    return 0.0, [1.0, 0.0, 0.0]


def sign(x):
    return (x > 0.0) - (x < 0.0)


# ---------------------------------------------------------------- state


class Body:
    def __init__(self, b, rho):
        self.pos = list(map(float, b["pos"]))
        self.r = float(b["r"])
        V = (4.0 / 3) * math.pi * self.r ** 3
        self.mass = V * rho
        self.inertia = (2.0 / 5.0) * V * self.r ** 2 * rho
        self.fixed = b.get("fixed", True)
        self.vel = ZERO[:]
        self.angVel = ZERO[:]
        self.ori = [1.0, 0.0, 0.0, 0.0]


class Geom:
    """ScGeom / ScGeom6D."""

    def __init__(self):
        self.normal = ZERO[:]
        self.ortho = ZERO[:]
        self.twist_axis = ZERO[:]
        self.shearInc = ZERO[:]
        self.un = 0.0
        self.cp = ZERO[:]
        self.r1 = self.r2 = 0.0
        self.q01 = self.q02 = [1.0, 0.0, 0.0, 0.0]
        self.twist = 0.0
        self.bending = ZERO[:]

    def rotate(self, v):
        v = sub(v, cross(v, self.ortho))
        v = sub(v, cross(v, self.twist_axis))
        return v


class Phys:
    pass


class Mirror:
    def __init__(self, case):
        self.c = case
        self.law = case["law"]
        self.mat = case["mat"]
        self.mat2 = dict(case["mat"], **case.get("mat2", {}))
        self.dt = case["dt"]
        self.b = [Body(x, m.get("density", 1000.0)) for x, m in zip(case["bodies"], (self.mat, self.mat2))]
        for k, x in enumerate(case["bodies"]):
            self.b[k].vel = list(map(float, x.get("vel", case["segments"][0]["vel"][k])))
            self.b[k].angVel = list(map(float, x.get("angVel", case["segments"][0]["angVel"][k])))
        self.geom = None
        self.phys = None
        self.iterMadeReal = -1
        self.iter = 0
        self.ig2 = case.get("ig2", {})
        self.ip2 = dict(case.get("ip2", {}))
        self.law2 = case.get("law2", {})
        self.cohesionDefinitionIteration = -1
        nw = case.get("newton", {})
        self.damping = nw.get("damping", 0.2)
        self.gravity = list(map(float, nw.get("gravity", [0, 0, 0])))
        self.dampGravity = nw.get("dampGravity", True)
        self.seg_end = []
        n = 0
        for s in case["segments"]:
            n += s["steps"]
            self.seg_end.append(n)
        self.nsteps = n
        self.rows = []

    # ------------------------------------------------------------ Ig2
    def ig2_go(self, force):
        b1, b2 = self.b
        normal = sub(b2.pos, b1.pos)
        real = self.geom is not None and self.phys is not None
        if not real and not force:
            if (1.0 * (b1.r + b2.r)) ** 2 - dot(normal, normal) < 0:
                return False
        isNew = self.geom is None
        if isNew:
            self.geom = Geom()
        g = self.geom
        n = norm(normal)
        normal = [normal[0] / n, normal[1] / n, normal[2] / n]
        un = b1.r + b2.r - n
        g.cp = add(b1.pos, mul(normal, b1.r - 0.5 * un))
        g.un = un
        g.r1, g.r2 = b1.r, b2.r
        # precompute
        if not isNew:
            g.ortho = cross(g.normal, normal)
            angle = self.dt * 0.5 * dot(g.normal, add(b1.angVel, b2.angVel))
            g.twist_axis = mul(g.normal, angle)
        else:
            g.ortho = ZERO[:]
            g.twist_axis = ZERO[:]
        g.normal = normal
        if self.ig2.get("avoidGranularRatcheting", True):
            alpha = (g.r1 + g.r2) / (g.r1 + g.r2 - g.un)
            rv = add(add(mul(sub(b2.vel, b1.vel), alpha), cross(b2.angVel, mul(g.normal, -g.r2))),
                     neg(cross(b1.angVel, mul(g.normal, g.r1))))
        else:
            c1x = sub(g.cp, b1.pos)
            c2x = sub(g.cp, b2.pos)
            rv = sub(add(b2.vel, cross(b2.angVel, c2x)), add(b1.vel, cross(b1.angVel, c1x)))
        rv = sub(rv, mul(g.normal, dot(g.normal, rv)))
        g.shearInc = mul(rv, self.dt)
        if self.law == "cohfrict":  # Ig2_Sphere_Sphere_ScGeom6D, updateRotations=True
            if isNew:
                self.init_rotations()
            else:
                delta = qmul(qmul(b1.ori, qconj(g.q01)), qmul(g.q02, qconj(b2.ori)))
                delta = qnormalized(delta)
                angle, axis = angle_axis(delta)
                if angle > math.pi:
                    angle -= 2 * math.pi
                g.twist = angle * dot(axis, g.normal)
                g.bending = sub(mul(axis, angle), mul(g.normal, g.twist))
        return True

    def init_rotations(self):
        g = self.geom
        g.q01 = self.b[0].ori[:]
        g.q02 = self.b[1].ori[:]
        g.twist = 0.0
        g.bending = ZERO[:]

    # ------------------------------------------------------------ Ip2
    def ip2_go(self):
        """Ip2 functors; material a of sphere 1, b of sphere 2 (mat2 if given)."""
        ma, mb = self.mat, self.mat2
        g = self.geom

        def get(m, k, d):
            return m.get(k, d)
        Ea, Eb = get(ma, "young", 1e9), get(mb, "young", 1e9)
        Va, Vb = get(ma, "poisson", 0.25), get(mb, "poisson", 0.25)
        fa, fb = get(ma, "frictionAngle", 0.5), get(mb, "frictionAngle", 0.5)
        Da, Db = g.r1, g.r2
        if self.law == "frict":
            if self.phys is not None:
                return
            p = Phys()
            kna, knb = Ea * Da, Eb * Db
            ksa, ksb = kna * Va, knb * Vb
            p.kn = 2 * kna * knb / (kna + knb)
            p.ks = 2 * ksa * ksb / (ksa + ksb)
            p.tanphi = math.tan(min(fa, fb))
            p.shear = ZERO[:]
            p.normalForce = ZERO[:]
            self.phys = p
        elif self.law == "cohfrict":
            setNow = self.ip2.get("setCohesionNow", False)
            if setNow and self.cohesionDefinitionIteration == -1:
                self.cohesionDefinitionIteration = self.iter
            if setNow and self.cohesionDefinitionIteration != -1 and self.cohesionDefinitionIteration != self.iter:
                self.cohesionDefinitionIteration = -1
                self.ip2["setCohesionNow"] = setNow = False
            nAdh0 = min(get(ma, "normalCohesion", -1.0), get(mb, "normalCohesion", -1.0))
            sAdh0 = min(get(ma, "shearCohesion", -1.0), get(mb, "shearCohesion", -1.0))
            cohesive = get(ma, "isCohesive", True) and get(mb, "isCohesive", True)
            fragile = get(ma, "fragile", True) or get(mb, "fragile", True)
            if self.phys is None:
                p = Phys()
                p.kn = 2.0 * Ea * Da * Eb * Db / (Ea * Da + Eb * Db)
                a1, a2 = get(ma, "alphaKr", 2.0), get(mb, "alphaKr", 2.0)
                AlphaKr = 2.0 * a1 * a2 / (a1 + a2) if (a1 and a2) else 0.0
                a1, a2 = get(ma, "alphaKtw", 2.0), get(mb, "alphaKtw", 2.0)
                AlphaKtw = 2.0 * a1 * a2 / (a1 + a2) if (a1 and a2) else 0.0
                Ks = 2.0 * Ea * Da * Va * Eb * Db * Vb / (Ea * Da * Va + Eb * Db * Vb) if (Va and Vb) else 0.0
                p.kr = Da * Db * Ks * AlphaKr
                p.ktw = Da * Db * Ks * AlphaKtw
                p.tanphi = math.tan(min(fa, fb))
                p.cohesionBroken = True
                p.normalAdhesion = 0.0
                p.shearAdhesion = 0.0
                p.fragile = True
                if (self.ip2.get("setCohesionOnNewContacts", False) or setNow) and cohesive:
                    p.cohesionBroken = False
                    p.normalAdhesion = nAdh0 * min(Db, Da) ** 2
                    p.shearAdhesion = sAdh0 * min(Db, Da) ** 2
                    self.init_rotations()
                    p.fragile = fragile
                p.ks = Ks
                p.maxRollPl = min(get(ma, "etaRoll", -1.0) * Da, get(mb, "etaRoll", -1.0) * Db)
                p.maxTwistPl = min(get(ma, "etaTwist", -1.0) * Da, get(mb, "etaTwist", -1.0) * Db)
                p.momentRotationLaw = get(ma, "momentRotationLaw", False) and get(mb, "momentRotationLaw", False)
                p.unp = 0.0
                p.unpMax = self.c.get("unpMax", 0.0) if self.iter == 0 else 0.0
                p.shear = ZERO[:]
                p.normalForce = ZERO[:]
                p.mt = ZERO[:]
                p.mb = ZERO[:]
                self.phys = p
            else:
                p = self.phys
                if setNow and cohesive:
                    p.cohesionBroken = False
                    p.normalAdhesion = nAdh0 * min(g.r2, g.r1) ** 2
                    p.shearAdhesion = sAdh0 * min(g.r2, g.r1) ** 2
                    self.init_rotations()
                    p.fragile = fragile
        elif self.law == "jcfpm":
            if self.phys is not None:
                return
            p = Phys()
            A = math.pi * min(Da, Db) ** 2
            p.kn = 2.0 * Ea * Da * Eb * Db / (Ea * Da + Eb * Db)
            p.ks = 0.0 if (Va == 0 and Vb == 0) else 2.0 * Ea * Da * Va * Eb * Db * Vb / (Ea * Da * Va + Eb * Db * Vb)
            sigT = min(get(ma, "tensileStrength", 0.0), get(mb, "tensileStrength", 0.0))
            coh = min(get(ma, "cohesion", 0.0), get(mb, "cohesion", 0.0))
            ra, rb = get(ma, "residualFrictionAngle", -1.0), get(mb, "residualFrictionAngle", -1.0)
            ra = ra if ra >= 0 else fa
            rb = rb if rb >= 0 else fb
            same_type = get(ma, "type", 0) == get(mb, "type", 0)
            p.isCohesive = (self.iter < 1) and (sigT > 0 or coh > 0) and same_type  # cohesiveTresholdIteration = 1
            p.FnMax = sigT * A if p.isCohesive else 0.0
            p.FsMax = coh * A if p.isCohesive else 0.0
            p.tanphi = math.tan(min(fa, fb)) if p.isCohesive else math.tan(min(ra, rb))
            p.initD = 0.0
            p.shear = ZERO[:]
            p.normalForce = ZERO[:]
            self.phys = p

    # ------------------------------------------------------------ Law2
    def law_go(self, F, T):
        g, p = self.geom, self.phys
        fresh = self.iterMadeReal == self.iter
        b1, b2 = self.b
        if self.law == "frict":
            if g.un < 0:
                return False
            p.normalForce = mul(g.normal, p.kn * max(g.un, 0.0))
            p.shear = g.rotate(p.shear)
            p.shear = sub(p.shear, mul(g.shearInc, p.ks))
            maxFs = dot(p.normalForce, p.normalForce) * p.tanphi ** 2
            if dot(p.shear, p.shear) > maxFs:
                p.shear = mul(p.shear, math.sqrt(maxFs) / norm(p.shear))
            force = sub(neg(p.normalForce), p.shear)
            F[0] = add(F[0], force)
            F[1] = sub(F[1], force)
            T[0] = add(T[0], mul(cross(g.normal, force), g.r1 - 0.5 * g.un))
            T[1] = add(T[1], mul(cross(g.normal, force), g.r2 - 0.5 * g.un))
            return True
        if self.law == "cohfrict":
            dt = self.dt
            if fresh:
                p.shear = ZERO[:]
            un = g.un
            Fn = p.kn * (un - p.unp)
            if p.fragile and -Fn > p.normalAdhesion:
                return False
            if -Fn > p.normalAdhesion:
                Fn = -p.normalAdhesion
                p.unp = un + p.normalAdhesion / p.kn
                if p.unpMax >= 0 and -p.unp > p.unpMax:
                    return False
            p.normalForce = mul(g.normal, Fn)
            p.shear = g.rotate(p.shear)
            p.shear = sub(p.shear, mul(g.shearInc, p.ks))
            Fs = norm(p.shear)
            maxFs = p.shearAdhesion
            maxFs += Fn * p.tanphi  # cohesionDisablesFriction = False
            maxFs = max(0.0, maxFs)
            if Fs > maxFs:
                if p.fragile and not p.cohesionBroken:
                    p.cohesionBroken = True
                    p.normalAdhesion = 0.0
                    p.shearAdhesion = 0.0
                    maxFs = max(0.0, Fn * p.tanphi)
                p.shear = mul(p.shear, maxFs / Fs)
                if Fn < 0:
                    p.normalForce = ZERO[:]
            force = sub(neg(p.normalForce), p.shear)
            F[0] = add(F[0], force)
            F[1] = sub(F[1], force)
            T[0] = add(T[0], cross(sub(g.cp, b1.pos), force))
            T[1] = sub(T[1], cross(sub(g.cp, b2.pos), force))
            if p.momentRotationLaw and (not p.cohesionBroken or self.law2.get("always_use_moment_law", False)):
                if not self.law2.get("useIncrementalForm", False):
                    p.mt = mul(g.normal, g.twist * p.ktw)
                    p.mb = mul(g.bending, p.kr)
                else:
                    rel = sub(b2.angVel, b1.angVel)
                    relBend = sub(rel, mul(g.normal, dot(g.normal, rel)))
                    p.mb = sub(g.rotate(p.mb), mul(mul(relBend, dt), p.kr))
                    relTw = mul(g.normal, dot(g.normal, rel))
                    p.mt = sub(g.rotate(p.mt), mul(mul(relTw, dt), p.ktw))
                if p.maxRollPl >= 0.0:
                    rmax = p.maxRollPl * norm(p.normalForce)
                    s = norm(p.mb)
                    if s > rmax:
                        p.mb = mul(p.mb, rmax / s)
                if p.maxTwistPl >= 0.0:
                    tmax = p.maxTwistPl * norm(p.normalForce)
                    s = norm(p.mt)
                    if s > tmax:
                        p.mt = mul(p.mt, tmax / s)
                moment = add(p.mt, p.mb)
                T[0] = sub(T[0], moment)
                T[1] = add(T[1], moment)
            return True
        if self.law == "jcfpm":
            Dtensile = p.FnMax / p.kn
            if fresh:
                p.normalForce = ZERO[:]
                p.shear = ZERO[:]
                p.initD = g.un
            D = g.un - p.initD
            # neverErase: where the law would erase, it zeroes the forces and keeps the interaction (and initD)
            keep = self.c.get("law2", {}).get("neverErase", False)

            def erase():
                if keep:
                    p.normalForce = ZERO[:]
                    p.shear = ZERO[:]
                return keep
            if D < 0:
                if not p.isCohesive:
                    return erase()
                if p.FnMax > 0 and abs(D) > Dtensile:
                    p.isCohesive = False
                    p.FnMax = p.FsMax = 0.0
                    return erase()
            Fn = p.kn * D
            p.shear = g.rotate(p.shear)
            p.shear = sub(p.shear, mul(g.shearInc, p.ks))
            maxFs = p.FsMax + Fn * p.tanphi
            s = norm(p.shear)
            if s > maxFs:
                p.shear = mul(p.shear, maxFs / s) if s != 0 else ZERO[:]
                if p.isCohesive:
                    p.isCohesive = False
                    p.FnMax = p.FsMax = 0.0
                    if D < 0:
                        return erase()
            p.normalForce = mul(g.normal, Fn)
            f = add(p.normalForce, p.shear)
            F[0] = sub(F[0], f)
            F[1] = add(F[1], f)
            T[0] = add(T[0], mul(cross(g.normal, neg(f)), g.r1 - 0.5 * g.un))
            T[1] = add(T[1], mul(cross(g.normal, neg(f)), g.r2 - 0.5 * g.un))
            return True
        raise ValueError(self.law)

    # ------------------------------------------------------------ one iteration
    def segment(self, it):
        for k, e in enumerate(self.seg_end):
            if it < e:
                return self.c["segments"][k]
        return self.c["segments"][-1]

    def create_bond(self):
        """utils.createInteraction(0, 1) before the first iteration."""
        self.ig2_go(force=True)
        self.ip2_go()
        self.iterMadeReal = self.iter

    def step(self):
        F = [ZERO[:], ZERO[:]]
        T = [ZERO[:], ZERO[:]]
        # InteractionLoop: Ig2, Ip2, Law2 (the potential interaction always exists here)
        wasReal = self.geom is not None and self.phys is not None
        if self.ig2_go(force=False):
            self.ip2_go()
            if not wasReal:
                self.iterMadeReal = self.iter
            if not self.law_go(F, T):
                self.geom = None  # requestErase: interaction reset, becomes virtual
                self.phys = None
        # PyRunner: record, then set the velocities of the fixed spheres
        self.record(F, T)
        seg = self.segment(self.iter)
        for k, b in enumerate(self.b):
            if b.fixed:
                b.vel = list(map(float, seg["vel"][k]))
                b.angVel = list(map(float, seg["angVel"][k]))
        # NewtonIntegrator
        dt = self.dt
        for k, b in enumerate(self.b):
            if not b.fixed:
                f, m = F[k], T[k]
                if self.dampGravity:
                    acc = [f[i] / b.mass + self.gravity[i] for i in range(3)]
                    acc = [acc[i] * (1 - self.damping * sign(acc[i] * (b.vel[i] + 0.5 * dt * acc[i]))) for i in range(3)]
                else:
                    acc = [f[i] / b.mass for i in range(3)]
                    acc = [acc[i] * (1 - self.damping * sign(acc[i] * (b.vel[i] + 0.5 * dt * acc[i]))) for i in range(3)]
                    acc = [acc[i] + self.gravity[i] for i in range(3)]
                b.vel = add(b.vel, mul(acc, dt))
                aacc = [m[i] / b.inertia for i in range(3)]
                aacc = [aacc[i] * (1 - self.damping * sign(aacc[i] * (b.angVel[i] + 0.5 * dt * aacc[i]))) for i in range(3)]
                b.angVel = add(b.angVel, mul(aacc, dt))
            b.pos = add(b.pos, mul(b.vel, dt))
            a2 = dot(b.angVel, b.angVel)
            if a2 != 0:
                a = math.sqrt(a2)
                q = q_from_angle_axis(a * dt, [b.angVel[0] / a, b.angVel[1] / a, b.angVel[2] / a])
                b.ori = qmul(q, b.ori)
            b.ori = qnormalized(b.ori)
        self.iter += 1

    def record(self, F, T):
        row = [self.iter]
        for k in range(2):
            b = self.b[k]
            row += F[k] + T[k] + b.pos + b.vel + b.angVel + b.ori
        g, p = self.geom, self.phys
        if g is not None and p is not None:
            row += [1, g.un] + g.normal + p.normalForce + p.shear
            if self.law == "cohfrict":
                row += p.mt + p.mb + [p.unp, int(p.cohesionBroken)]
            elif self.law == "jcfpm":
                row += [int(p.isCohesive), p.FnMax, p.FsMax]
        else:
            row += [0] + [math.nan] * 10
            row += [math.nan] * {"cohfrict": 8, "jcfpm": 3}.get(self.law, 0)
        self.rows.append(row)

    def run(self):
        if self.c.get("bond", False):
            self.create_bond()
        stages = set(self.c.get("stages", []))
        for _ in range(self.nsteps):
            if self.iter in stages:   # velocities set before this stage's O.run: seen by its first Ig2
                seg = self.segment(self.iter)
                for k, b in enumerate(self.b):
                    if b.fixed:
                        b.vel = list(map(float, seg["vel"][k]))
                        b.angVel = list(map(float, seg["angVel"][k]))
            self.step()
        return self.rows


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    for path in sys.argv[2:]:
        with open(path) as fh:
            case = json.load(fh)
        rows = Mirror(case).run()
        with open(os.path.join(out, case["name"] + ".csv"), "w") as fh:
            for r in rows:
                fh.write(",".join(repr(float(x)) if isinstance(x, float) else str(x) for x in r) + "\n")


if __name__ == "__main__":
    main()
