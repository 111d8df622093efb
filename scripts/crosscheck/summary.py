#!/usr/bin/env python3
"""Print a markdown table of the references and their agreement with the peers' mirrors.

    python3 scripts/crosscheck/summary.py [REFERENCE_DIR]

One row per reference/<peer>/<case>.provenance.json: case, peer, steps
(recorded every k), what happens (breaks, contact changes), the agreement of
the reference with the peer's Python mirror in bondlab's schema (largest
error over contact forces, moments, overlap, kinematics and particle forces;
"bitwise" when every value is identical), and where a break lies in its step. An assembly has no
mirror: its column shows the worst balance residual (pair forces and torques against the particles')
and integration residual (free particles against their recorded forces).
"""
import glob
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def what(d):
    a = d.get("assembly")
    if a:
        ev = d["events"]
        s = "assembly: %d particles (%d free), %d bonds; %d..%d unbonded contacts" % (
            a["particles"], a["free"], a["bonds"], ev["contacts_min"], ev["contacts_max"])
        cv = d.get("curve")
        if cv:
            s += "; curve: bonds %d -> %d (first break @%s), peak fz %.6g N @%d" % (
                cv["bonds_at_step_0"], cv["bonds_at_last_step"], cv["first_break"], cv["peak_fz"], cv["peak_step"])
        elif ev["breaks"]:
            s += "; %d bonds break (first @%d)" % (len(ev["breaks"]), ev["breaks"][0]["step"])
        return s
    out = []
    b = d.get("break")
    if b:
        out.append("%s break @%d (at %.2f of its step)" % (b.get("mode"), b["step"], b.get("fraction", float("nan"))))
    ev = d.get("peer_contact_events") or []
    if isinstance(ev, dict):
        out.append("%d contact changes" % ev["total"])
    elif ev:
        out.append("contact " + ", ".join(("+%d" if e["touching"] else "-%d") % e["step"] for e in ev))
    return "; ".join(out) or "-"


def mirror(d):
    m = d.get("mirror_agreement")
    if d.get("assembly"):
        b, i = d["balance"], d["integration"]
        bal = ("%.0e" % max(b["force_residual"], b.get("torque_residual", 0.0)) if "force_residual" in b
               else "not checked (no pair rows)")
        return "no mirror (assembly); balance %s, integration %.0e" % (
            bal, max(i["velocity_residual"], i["angular_velocity_residual"]))
    if not m:
        return "not checked"
    if m["bitwise"]:
        return "bitwise"
    s = "%.1e" % m["max"]
    if m["state_mismatch"]:
        s += ", %d states differ" % m["state_mismatch"]
    return s


def main():
    ref = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "reference")
    rows = []
    versions = {}
    for p in sorted(glob.glob(os.path.join(ref, "*", "*.provenance.json"))):
        with open(p) as fh:
            d = json.load(fh)
        versions[d["peer"]] = d.get("peer_version")
        rows.append(d)
    print("# Cross-check references\n")
    print("Written by scripts/crosscheck/summary.py from reference/*/*.provenance.json.\n")
    for k, v in sorted(versions.items()):
        print("- %s: %s" % (k, v))
    print("\n| case | peer | steps (every) | what happens | vs mirror |")
    print("|---|---|---|---|---|")
    for d in sorted(rows, key=lambda d: (d["peer"], d["case"])):
        print("| %s | %s | %d (%d) | %s | %s |" % (d["case"], d["peer"], d["steps"], d["record_every"], what(d), mirror(d)))
    worst = {}
    for d in rows:
        m = d.get("mirror_agreement")
        if m:
            worst[d["peer"]] = max(worst.get(d["peer"], 0.0), m["max"])
    print("\nLargest difference from the mirror, per peer: " +
          ", ".join("%s %s" % (k, "0 (bitwise)" if v == 0 else "%.1e" % v) for k, v in sorted(worst.items())) + ".")


if __name__ == "__main__":
    main()
