#!/usr/bin/env python3
"""Run a gen_gran.py case in LAMMPS and in ref_gran.py; print the max relative
difference of per-atom forces and torques (and positions) over the history.

Takes the arguments of gen_gran.py, plus --workdir DIR and --show N.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_gran  # noqa: E402
import ref_gran  # noqa: E402
from lmpcommon import run_lammps, compare  # noqa: E402


def main(argv):
    wd, show, rest, i = None, 0, [], 0
    while i < len(argv):
        if argv[i] == "--workdir":
            wd = argv[i + 1]; i += 2
        elif argv[i] == "--show":
            show = int(argv[i + 1]); i += 2
        else:
            rest.append(argv[i]); i += 1
    a = gen_gran.build_args(rest)
    lmp, wd = run_lammps(gen_gran.generate(a), wd)
    ref, model = ref_gran.simulate(a, lmp)
    res = compare(lmp, ref)
    # position check (dynamic cases)
    px = 0.0
    for s in lmp:
        for k in (1, 2):
            for c in ("x", "y", "z"):
                px = max(px, abs(lmp[s][k][c] - ref[s][k][c]))
    print("workdir %s  steps %d  max |dx| %.3e  ref counts %s" % (wd, max(lmp), px, model.count))
    for g in ("force", "torque"):
        r = res[g]
        print("%-6s max_rel %.3e  (scale %.3e)  worst %s" % (g, r["max_rel"], r["scale"], r["where"]))
    for s in sorted(lmp)[:show]:
        print(s, [lmp[s][2][c] for c in ("fx", "fy", "fz", "tqx", "tqy", "tqz")])
        print(s, [ref[s][2][c] for c in ("fx", "fy", "fz", "tqx", "tqy", "tqz")])
    return res, lmp, ref


if __name__ == "__main__":
    main(sys.argv[1:])
