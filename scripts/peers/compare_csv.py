"""Compare a peer's per-step CSV with a mirror's (same columns, same rows).

Used by scripts/peers/{yade,liggghts}/check.py.

Columns named <quantity>_x/_y/_z (or _w.._z for quaternions) are compared as
vectors: the error of a vector quantity is

    max over steps |a - b| / S,   S = max(max over steps |b|, 1e-3 * F)

where F is the largest magnitude in its family (forces of both spheres,
torques and contact moments, positions, ...). The floor keeps a quantity
that is physically zero (a torque component the geometry never loads,
carrying 1e-17 of round-off) from reading as a 100% error. A family may
also be floored by another one (`floors`: torques by forces times a
length of the order of the radii), for cases that never load it at all. `pointwise` is
max |a - b| / |b| over steps where |b| > 1e-3 S. Scalars are compared the
same way on their own. A row present in one file only, or an interaction
alive (finite) in one file and absent (NaN) in the other, is a mismatch.
"""
import csv
import math
import re


def load(path, header=None):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    if header is None:
        header, rows = rows[0], rows[1:]
    return header, [[float(x) for x in r] for r in rows]


def quantities(header):
    """name -> list of column indexes (vector components grouped)."""
    q = {}
    for j, name in enumerate(header):
        m = re.match(r"^(.*)_([wxyz])$", name)
        key = m.group(1) if m else name
        q.setdefault(key, []).append(j)
    return q


def family(key, families):
    for fam, members in families.items():
        if key in members:
            return fam
    return key


def compare(ref_path, mir_path, groups, families, floors=None, mir_has_header=False):
    """groups: {group: predicate(quantity)}; families: {family: [quantities]};
    floors: {family: (other_family, factor)}."""
    header, ref = load(ref_path)
    _, mir = load(mir_path, None if mir_has_header else header)
    res = {"rows_ref": len(ref), "rows_mirror": len(mir), "nan_mismatch": 0}
    n = min(len(ref), len(mir))
    qs = quantities(header)

    def mag(row, cols):
        v = [row[j] for j in cols]
        if any(math.isnan(x) for x in v):
            return math.nan
        return math.sqrt(sum(x * x for x in v))

    qscale = {}
    for key, cols in qs.items():
        m = [mag(ref[i], cols) for i in range(n)]
        m = [x for x in m if not math.isnan(x)]
        qscale[key] = max(m) if m else 0.0
    fscale = {}
    for key in qs:
        f = family(key, families)
        fscale[f] = max(fscale.get(f, 0.0), qscale[key])
    for fam, (other, factor) in (floors or {}).items():
        if fam in fscale:
            fscale[fam] = max(fscale[fam], factor * fscale.get(other, 0.0))
    out = {}
    for gname, pred in groups.items():
        worst = (0.0, None, None)
        worst_pw = 0.0
        for key, cols in qs.items():
            if key == "iter" or not pred(key):
                continue
            S = max(qscale[key], 1e-3 * fscale[family(key, families)])
            for i in range(n):
                a = [mir[i][j] for j in cols]
                b = [ref[i][j] for j in cols]
                na, nb = any(math.isnan(x) for x in a), any(math.isnan(x) for x in b)
                if na or nb:
                    if na != nb:
                        res["nan_mismatch"] += 1
                    continue
                d = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
                bm = math.sqrt(sum(y * y for y in b))
                if S > 0:
                    e = d / S
                    if e > worst[0]:
                        worst = (e, key, int(ref[i][0]))
                    if bm > 1e-3 * S:
                        worst_pw = max(worst_pw, d / bm)
                elif d > 0:
                    worst = (math.inf, key, int(ref[i][0]))
        out[gname] = {"max_rel": worst[0], "where": worst[1], "step": worst[2], "pointwise": worst_pw}
    res["groups"] = out
    return res
