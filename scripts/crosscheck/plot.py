#!/usr/bin/env python3
"""PNG overlays of a cross-check report's histories.

    python3 scripts/crosscheck/plot.py REPORT_DIR

REPORT_DIR is what `bondlab crosscheck --out REPORT_DIR` wrote: report.csv
and histories/<peer>/<case>.csv (columns step,time_s,id_a,id_b,quantity,
bondlab,peer; quantities fn, fs (N, fn compression positive), mt, mb (N m)
per pair, x, y, z (m) per particle with id_a = id_b). Writes
REPORT_DIR/plots/<peer>/<case>.png: for the pair that carries the largest
force (the only pair of a single-contact case), fn, fs, mt and mb against
time, bondlab as a line and the peer as dots, and under them the absolute
difference of every compared pair quantity and of the particle positions
(log scale: round-off, or the growth that separates an assembly's
trajectories). A specimen-scale case's curve (REPORT_DIR/curves/<peer>/<case>.csv)
is drawn as REPORT_DIR/plots/<peer>/<case>.curve.png: the axial force on the
top grip in both codes and their relative difference. Needs matplotlib (installed by .ci/run in the peers' venv).
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UNITS = {"fn": "N", "fs": "N", "mt": "N m", "mb": "N m"}


def read(path):
    pairs = defaultdict(lambda: defaultdict(list))  # (a, b) -> quantity -> [(t, ours, theirs)]
    for row in csv.DictReader(open(path)):
        key = (int(row["id_a"]), int(row["id_b"]))
        pairs[key][row["quantity"]].append((float(row["time_s"]), float(row["bondlab"]), float(row["peer"])))
    return pairs


def plot(history, png, title):
    pairs = read(history)
    contact = {k: v for k, v in pairs.items() if k[0] != k[1]}
    if not contact:
        return False
    main = max(contact, key=lambda k: max(abs(x[2]) for x in contact[k]["fn"]) if contact[k]["fn"] else 0.0)
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), constrained_layout=True)
    for ax, q in zip(axes[:2].flat, ("fn", "fs", "mt", "mb")):
        rows = contact[main].get(q, [])
        t = [r[0] for r in rows]
        ax.plot(t, [r[1] for r in rows], "-", lw=1.2, label="bondlab")
        ax.plot(t, [r[2] for r in rows], ".", ms=3, label="peer")
        ax.set_title("%s of pair %s" % (q, main))
        ax.set_xlabel("t (s)")
        ax.set_ylabel("%s (%s)" % (q, UNITS[q]))
        ax.grid(alpha=0.3)
    axes[0, 0].legend()
    for ax, (label, keys) in zip(axes[2], (("pair forces fn, fs (N)", ("fn", "fs")), ("positions x, y, z (m)", ("x", "y", "z")))):
        worst, scale = defaultdict(float), 0.0
        for k, qs in pairs.items():
            for q in keys:
                for t, a, b in qs.get(q, []):
                    worst[t] = max(worst[t], abs(a - b))
                    scale = max(scale, abs(b))
        t = sorted(worst)
        # Exact agreement has no logarithm: it is drawn at 1e-17 of the
        # scale, below any round-off of it (an ulp is 2.2e-16 relative).
        floor = 1e-17 * scale if scale > 0 else 1e-300
        ax.semilogy(t, [max(worst[s], floor) for s in t], "-", lw=1)
        ax.axhline(floor, color="0.6", lw=0.8, ls=":")
        ax.set_ylim(bottom=floor / 3)
        ax.set_title("largest |bondlab - peer|: %s\n(dotted: exact agreement)" % label)
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(title)
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return True


def plot_curve(path, png, title):
    """A specimen's curve (curves/<peer>/<case>.csv): the axial force on the top grip against time for both
    codes, and |bondlab - peer| / max(|peer|, 1e-3 peak) over time with the intact bonds."""
    rows = list(csv.DictReader(open(path)))
    t = [float(r["time_s"]) for r in rows]
    ours = [float(r["fz_bondlab"]) for r in rows]
    theirs = [float(r["fz_peer"]) for r in rows]
    floor = 1e-3 * max(abs(x) for x in theirs)
    rel = [max(abs(a - b) / max(abs(b), floor), 1e-17) for a, b in zip(ours, theirs)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    axes[0].plot(t, ours, "-", lw=1.2, label="bondlab")
    axes[0].plot(t[::20], theirs[::20], ".", ms=3, label="peer")
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("axial force on the top grip, fz (N)")
    axes[0].legend()
    axes[0].grid(alpha=0.3)
    axes[1].semilogy(t, rel, "-", lw=1)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("relative difference of fz (floor 1e-3 peak)")
    axes[1].grid(alpha=0.3, which="both")
    bonds = axes[1].twinx()
    bonds.plot(t, [int(r["bonds_peer"]) for r in rows], color="0.5", lw=0.8)
    bonds.set_ylabel("intact bonds (peer)")
    fig.suptitle(title)
    fig.savefig(png, dpi=90)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    report = sys.argv[1]
    rows = list(csv.DictReader(open(os.path.join(report, "report.csv"))))
    made = 0
    for r in rows:
        history = os.path.join(report, "histories", r["peer"], r["case"] + ".csv")
        if not os.path.exists(history):
            continue
        out = os.path.join(report, "plots", r["peer"])
        os.makedirs(out, exist_ok=True)
        title = "%s in %s: largest relative error %.2e (tolerance %.0e), %s" % (
            r["case"], r["peer"], float(r["max_rel"]), float(r["tolerance_rel"]),
            "pass" if r["pass"] == "true" else "FAIL")
        if plot(history, os.path.join(out, r["case"] + ".png"), title):
            made += 1
        curve = os.path.join(report, "curves", r["peer"], r["case"] + ".csv")
        if os.path.exists(curve):
            plot_curve(curve, os.path.join(out, r["case"] + ".curve.png"), title)
            made += 1
    print("wrote %d overlays under %s/plots/" % (made, report))


if __name__ == "__main__":
    main()
