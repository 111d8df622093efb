#!/usr/bin/env python3
"""Run a gen_bpm.py case in LAMMPS and in ref_bpm.py; print the max relative
difference of the per-atom forces and torques over the whole history.

Takes exactly the arguments of gen_bpm.py, plus --workdir and --show N
(print N steps of the comparison).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_bpm  # noqa: E402
import ref_bpm  # noqa: E402
from lmpcommon import run_lammps, compare  # noqa: E402


def main(argv):
    wd = None
    show = 0
    rest = []
    i = 0
    while i < len(argv):
        if argv[i] == "--workdir":
            wd = argv[i + 1]; i += 2
        elif argv[i] == "--show":
            show = int(argv[i + 1]); i += 2
        else:
            rest.append(argv[i]); i += 1
    a = gen_bpm.build_args(rest)
    lmp, wd = run_lammps(gen_bpm.generate(a), wd)
    ref, bond = ref_bpm.simulate(a, lmp)
    res = compare(lmp, ref)
    broke = bond.get("broke_at")
    lmp_broke = None
    for s in sorted(lmp):
        if all(lmp[s][k][c] == 0.0 for k in (1, 2) for c in ("fx", "fy", "fz")) and s > 0:
            lmp_broke = s
            break
    d = bond.get("diag", {})
    print("workdir %s  steps %d  ref break step %s  first all-zero LAMMPS step %s" % (
        wd, max(lmp), broke, lmp_broke))
    print("last angles: gamma %.6g theta %.6g psi %.6g  B %.6g" % (
        d.get("gamma", 0), d.get("theta", 0), d.get("psi", 0), d.get("B", 0)))
    for g in ("force", "torque"):
        r = res[g]
        print("%-6s max_rel %.3e  (scale %.3e)  worst %s" % (g, r["max_rel"], r["scale"], r["where"]))
    for s in sorted(lmp)[:show]:
        print(s, [lmp[s][2][c] for c in ("fx", "fy", "fz", "tqx", "tqy", "tqz")])
        print(s, [ref[s][2][c] for c in ("fx", "fy", "fz", "tqx", "tqy", "tqz")])
    return res


if __name__ == "__main__":
    main(sys.argv[1:])
