#!/usr/bin/env python3
"""Markdown tables of the lab study under out/study (scripts/lab/study.sh)."""
import json, statistics, sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/study")


def load(d):
    out = {}
    for t in ("ucs", "tension"):
        f = d / t / "summary.json"
        if f.exists():
            s = json.loads(f.read_text())
            if s.get("status") == "completed":
                out[t] = s
    spec = d / "specimen.json"
    if spec.exists():
        out["specimen"] = json.loads(spec.read_text())["report"]
    gt = d / "genesis_time.txt"
    if gt.exists() and gt.read_text().split():
        out["genesis_s"] = float(gt.read_text().split()[-1])
    return out


def row(name, r):
    u, t = r.get("ucs"), r.get("tension")
    sp = r.get("specimen", {})
    cells = [name, str(sp.get("particles", "")), f"{sp.get('porosity', float('nan')):.3f}",
             f"{r.get('genesis_s', float('nan')):.0f}"]
    cells += [f"{u['peak_stress']/1e6:.2f}" if u else "", f"{u['moduli']['young_modulus']/1e9:.2f}" if u else "",
              f"{u['moduli']['poisson_ratio']:.3f}" if u else "", f"{u['cracks']['total']}" if u else "",
              f"{u['wall_time_s']:.0f}" if u else ""]
    cells += [f"{t['peak_stress']/1e6:.2f}" if t else "", f"{t['wall_time_s']:.0f}" if t else "",
              f"{u['peak_stress']/t['peak_stress']:.2f}" if u and t else ""]
    return "| " + " | ".join(cells) + " |"


head = ("| run | grains | porosity | genesis (s) | UCS (MPa) | E (GPa) | nu | cracks | UCS wall (s) "
        "| T (MPa) | T wall (s) | UCS/T |\n|---|---|---|---|---|---|---|---|---|---|---|---|")
for group in sorted(root.glob("seeds_*")) + ([root / "sizes"] if (root / "sizes").exists() else []):
    runs = sorted(p for p in group.iterdir() if p.is_dir())
    print(f"\n### {group.name}\n\n{head}")
    data = []
    for d in sorted(runs, key=lambda p: (len(p.name), p.name)):
        r = load(d)
        data.append(r)
        print(row(d.name, r))
    if group.name.startswith("seeds"):
        for key, label in (("ucs", "UCS"), ("tension", "T")):
            v = [r[key]["peak_stress"] / 1e6 for r in data if key in r]
            if len(v) >= 2:
                print(f"\n{label}: mean {statistics.mean(v):.2f} MPa, standard deviation {statistics.stdev(v):.2f} MPa "
                      f"({100*statistics.stdev(v)/statistics.mean(v):.1f}%) over {len(v)} seeds")
        ratio = [r["ucs"]["peak_stress"] / r["tension"]["peak_stress"] for r in data if "ucs" in r and "tension" in r]
        if len(ratio) >= 2:
            print(f"UCS/T: mean {statistics.mean(ratio):.2f}, standard deviation {statistics.stdev(ratio):.2f}")
