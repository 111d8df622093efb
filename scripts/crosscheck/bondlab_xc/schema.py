"""bondlab's output schema for the references, and the comparison of two runs.

Columns are those of src/record.rs (UNITS) and docs/scene-format.md:

  contacts.csv   step,time,id_a,id_b,state,fx,fy,fz,mx,my,mz,fn,fs,mt,mb,overlap
  particles.csv  step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz

A peer adapter (peer_*.py) turns each step of a peer run into a `Step`:
the two particles' states and, for the pair (a = particle 0, b = particle
1), the force and pure moment on b, whether a bond is intact and whether
the spheres touch, plus any scalar the peer stores itself (fn, fs, mt, mb).
`contact_rows` fills in what the peer does not store, from the vectors and
the geometry, with one arithmetic for every peer:

  d = x_b - x_a, dist = |d|, n = d / dist, overlap = R_a + R_b - dist
  fn = F.n (compression positive: a pushed-apart b has F.n > 0)
  fs = |F - fn n|, mt = M.n, mb = |M - mt n|

and the state: "bonded" while the bond is intact, "broken" from the first
step it is not (for ever after, as bondlab keeps a broken bond), else
"contact" when the spheres touch (the peer's own test), else "none".
"""
import csv
import math

CONTACT_COLS = ["step", "time", "id_a", "id_b", "state", "fx", "fy", "fz", "mx", "my", "mz",
                "fn", "fs", "mt", "mb", "overlap"]
PARTICLE_COLS = ["step", "time", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz",
                 "fx", "fy", "fz", "tx", "ty", "tz"]
ZERO = [0.0, 0.0, 0.0]


class Step:
    __slots__ = ("step", "p", "F", "M", "intact", "touching", "scalars")

    def __init__(self, step, p, F, M, intact, touching, scalars=None):
        self.step = step          # int
        self.p = p                # [ {x, v, w, f, t}, {...} ] for particles 0 and 1
        self.F = F                # force on particle 1 (b) from the pair
        self.M = M                # pure moment on particle 1 from the pair
        self.intact = intact      # True/False for a bond, None if the pair has no bond
        self.touching = touching  # the peer's own contact test
        self.scalars = scalars or {}   # fn, fs, mt, mb when the peer stores them


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(dot(a, a))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def mul(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def geometry(xa, xb, ra, rb):
    d = sub(xb, xa)
    dist = norm(d)
    return mul(d, 1.0 / dist), ra + rb - dist, dist


def contact_rows(steps, radii, dt):
    """Steps -> contacts.csv rows (lists), one per step."""
    rows = []
    broken = False
    for s in steps:
        n, overlap, _ = geometry(s.p[0]["x"], s.p[1]["x"], radii[0], radii[1])
        if s.intact is False:
            broken = True
        if s.intact and not broken:
            state = "bonded"
        elif broken or s.intact is False:
            state = "broken"
        elif s.touching:
            state = "contact"
        else:
            state = "none"
        F, M = s.F, s.M
        fn = s.scalars.get("fn")
        if fn is None:
            fn = dot(F, n)
        fs = s.scalars.get("fs")
        if fs is None:
            fs = norm(sub(F, mul(n, dot(F, n))))
        mt = s.scalars.get("mt")
        if mt is None:
            mt = dot(M, n)
        mb = s.scalars.get("mb")
        if mb is None:
            mb = norm(sub(M, mul(n, dot(M, n))))
        rows.append([s.step, s.step * dt, 0, 1, state] + list(F) + list(M) + [fn, fs, mt, mb, overlap])
    return rows


def particle_rows(steps, dt):
    rows = []
    for s in steps:
        for i, p in enumerate(s.p):
            rows.append([s.step, s.step * dt, i] + list(p["x"]) + list(p["v"]) + list(p["w"]) + list(p["f"]) + list(p["t"]))
    return rows


def recorded(step, last, every):
    return step % every == 0 or step == last


def subsample(rows, last, every):
    return [r for r in rows if recorded(r[0], last, every)]


def fmt(x):
    if isinstance(x, bool):
        return str(int(x))
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        return repr(x)
    return str(x)


def write_csv(path, header, rows):
    with open(path, "w", newline="") as fh:
        fh.write(",".join(header) + "\n")
        for r in rows:
            fh.write(",".join(fmt(x) for x in r) + "\n")


def read_csv(path):
    with open(path, newline="") as fh:
        rd = csv.reader(fh)
        header = next(rd)
        rows = []
        for r in rd:
            rows.append([r[j] if header[j] == "state" else (int(r[j]) if header[j] in ("step", "id", "id_a", "id_b") else float(r[j]))
                         for j in range(len(r))])
    return header, rows


# ------------------------------------------------------------------ comparison

def _vecs(rows, cols, header):
    idx = [header.index(c) for c in cols]
    return [[float(r[j]) for j in idx] for r in rows]


def _err(ref, oth, floor):
    """max_n |a - b| / max(max_n |b|, floor) for lists of vectors."""
    scale = max([norm(b) if len(b) == 3 else abs(b[0]) for b in ref] + [0.0])
    S = max(scale, floor)
    worst, at = 0.0, None
    for k, (a, b) in enumerate(zip(oth, ref)):
        d = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
        if S > 0:
            e = d / S
        else:
            e = math.inf if d > 0 else 0.0
        if e > worst:
            worst, at = e, k
    return worst, at, scale


def compare(ref_c, oth_c, ref_p, oth_p, length):
    """Compare two runs in the schema (full-resolution row lists, same steps).

    Errors are max over steps |other - ref| / S, S = max(largest |ref| of the
    quantity, 1e-3 x the largest of its family); forces, moments and lengths
    are families, moments are also floored by forces x `length` (the smaller
    radius), so a quantity that is zero up to round-off does not read as a
    100% error. Returns {group: max error}, the worst quantity, and the
    number of rows whose state differs."""
    H, P = CONTACT_COLS, PARTICLE_COLS
    res = {"rows": [len(ref_c), len(oth_c), len(ref_p), len(oth_p)]}
    if len(ref_c) != len(oth_c) or len(ref_p) != len(oth_p):
        res["row_mismatch"] = True
        n = min(len(ref_c), len(oth_c))
        ref_c, oth_c = ref_c[:n], oth_c[:n]
        n = min(len(ref_p), len(oth_p))
        ref_p, oth_p = ref_p[:n], oth_p[:n]
    res["state_mismatch"] = sum(1 for a, b in zip(ref_c, oth_c) if a[4] != b[4])
    qc = {"f": ["fx", "fy", "fz"], "fn": ["fn"], "fs": ["fs"], "m": ["mx", "my", "mz"], "mt": ["mt"], "mb": ["mb"],
          "overlap": ["overlap"]}
    scale = {q: max([norm(v) if len(v) == 3 else abs(v[0]) for v in _vecs(ref_c, cols, H)] + [0.0]) for q, cols in qc.items()}
    fam_f = max(scale["f"], scale["fn"], scale["fs"])
    fam_m = max(scale["m"], scale["mt"], scale["mb"], fam_f * length)
    floors = {"f": fam_f, "fn": fam_f, "fs": fam_f, "m": fam_m, "mt": fam_m, "mb": fam_m, "overlap": scale["overlap"]}
    groups = {"contact_force": ("f", "fn", "fs"), "contact_moment": ("m", "mt", "mb"), "overlap": ("overlap",)}
    worst = (0.0, None)
    for g, qs in groups.items():
        e = 0.0
        for q in qs:
            x, at, _ = _err(_vecs(ref_c, qc[q], H), _vecs(oth_c, qc[q], H), 1e-3 * floors[q])
            e = max(e, x)
            if x > worst[0]:
                worst = (x, "contacts.%s @ step %s" % (q, ref_c[at][0] if at is not None else "?"))
        res[g] = e
    # particles, per id
    qp = {"x": ["x", "y", "z"], "v": ["vx", "vy", "vz"], "w": ["wx", "wy", "wz"], "f": ["fx", "fy", "fz"],
          "t": ["tx", "ty", "tz"]}
    by_id = {}
    for i in (0, 1):
        by_id[i] = ([r for r in ref_p if r[2] == i], [r for r in oth_p if r[2] == i])
    pscale = {q: max(max([norm(v) for v in _vecs(by_id[i][0], cols, P)] + [0.0]) for i in (0, 1)) for q, cols in qp.items()}
    pfloor = dict(pscale)
    pfloor["t"] = max(pscale["t"], pscale["f"] * length)
    pgroups = {"kinematics": ("x", "v", "w"), "particle_forces": ("f", "t")}
    for g, qs in pgroups.items():
        e = 0.0
        for q in qs:
            for i in (0, 1):
                x, at, _ = _err(_vecs(by_id[i][0], qp[q], P), _vecs(by_id[i][1], qp[q], P), 1e-3 * pfloor[q])
                e = max(e, x)
                if x > worst[0]:
                    worst = (x, "particles[%d].%s @ step %s" % (i, q, by_id[i][0][at][0] if at is not None else "?"))
        res[g] = e
    res["worst"] = worst[1]
    res["max"] = max(res[g] for g in list(groups) + list(pgroups))
    return res
