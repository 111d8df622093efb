#!/usr/bin/env python3
"""The load curve of a specimen-scale case: bondlab's replay against the peer.

    python3 scripts/crosscheck/specimen_curve.py [REPORT_DIR] [CASE ...]

REPORT_DIR (default out/crosscheck) is where `bondlab crosscheck` wrote `curves/<peer>/<case>.csv` (columns
step, time_s, fx/fy/fz/bonds for bondlab and for the peer: the summed force on the top grip at every step and
the intact bonds). For each curve it prints: the first break in each code (the first step with fewer intact bonds
than at step 0), the largest relative difference of the axial force fz up to the earlier first break,
|fz_bondlab - fz_peer| / max(|fz_peer|, 1e-3 peak), the peaks (largest fz, its step and the grip displacement
there), and how long the two curves stay within 1e-6 of each other (over the whole run). The same numbers are
`bondlab::crosscheck::curve_agreement`, which tests/crosscheck_assemblies.rs asserts.

The displacement of the top grip is v t (it moves at the case's constant velocity from step 0).
"""
import csv
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bondlab_xc import caseio, common  # noqa: E402


def read(path):
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return [{"step": int(r["step"]), "t": float(r["time_s"]), "ours": float(r["fz_bondlab"]),
             "theirs": float(r["fz_peer"]), "bo": int(r["bonds_bondlab"]), "bt": int(r["bonds_peer"])} for r in rows]


def first_break(rows, key):
    return next((r["step"] for r in rows if r[key] < rows[0][key]), None)


def agreement(rows):
    fb = (first_break(rows, "bo"), first_break(rows, "bt"))
    known = [s for s in fb if s is not None]
    until = min(known) if known else None
    peak_o = max(rows, key=lambda r: r["ours"])
    peak_t = max(rows, key=lambda r: r["theirs"])
    floor = 1e-3 * abs(peak_t["theirs"])
    rel = [(abs(r["ours"] - r["theirs"]) / max(abs(r["theirs"]), floor), r["step"]) for r in rows]
    before = [x for x in rel if until is None or x[1] < until]
    worst = max(before) if before else (0.0, None)
    within = next((s for e, s in rel if e > 1e-6), None)
    return {"first_break": fb, "max_rel_to_first_break": worst[0], "at_step": worst[1], "peak_ours": peak_o,
            "peak_theirs": peak_t, "peak_rel": (peak_o["ours"] - peak_t["theirs"]) / peak_t["theirs"],
            "first_step_beyond_1e-6": within, "steps": rows[-1]["step"]}


def main():
    args = sys.argv[1:]
    out = args.pop(0) if args and os.path.isdir(args[0]) else os.path.join(common.ROOT, "out", "crosscheck")
    d = os.path.join(out, "curves")
    if not os.path.isdir(d):
        sys.exit("specimen_curve.py: no %s (run `bondlab crosscheck` on a specimen case first)" % d)
    bad = 0
    for peer in sorted(os.listdir(d)):
        for f in sorted(os.listdir(os.path.join(d, peer))):
            name = f[:-4]
            if args and name not in args:
                continue
            case = caseio.load(caseio.find_case(name, common.ROOT))
            top = case.curve[0]
            v = abs(case.phases[0]["velocity"][top][2])
            a = agreement(read(os.path.join(d, peer, f)))
            po, pt = a["peak_ours"], a["peak_theirs"]
            print("%s (%s), %d steps:" % (name, peer, a["steps"]))
            print("  first break: bondlab step %s, %s step %s" % (a["first_break"][0], peer, a["first_break"][1]))
            print("  fz up to the first break: largest relative difference %.2e (step %s)"
                  % (a["max_rel_to_first_break"], a["at_step"]))
            print("  peak: bondlab %.17g N at step %d (%.4g um), %s %.17g N at step %d (%.4g um): relative %.2e"
                  % (po["ours"], po["step"], 1e6 * v * po["t"], peer, pt["theirs"], pt["step"], 1e6 * v * pt["t"],
                     a["peak_rel"]))
            print("  the curves stay within 1e-6 until %s" % ("the end" if a["first_step_beyond_1e-6"] is None
                                                             else "step %d" % (a["first_step_beyond_1e-6"] - 1)))
            bad += a["max_rel_to_first_break"] > 1e-6
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
