"""Run the two-particle LIGGGHTS cases in LIGGGHTS and in the mirror, compare.

    python3 scripts/peers/liggghts/check.py [NAME ...] [--dt 2e-6] [--speed 1] [--work target/peer_checks/liggghts]

Prints, per case, the largest relative difference (see compare_csv.py) of
the per-atom forces and torques, of the kinematics (x, v, omega) and of the
pair history (shear, epsd2 torque).
"""
import argparse
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from compare_csv import compare  # noqa: E402

GROUPS = {
    "forces": lambda q: q in ("f1", "f2", "tq1", "tq2"),
    "kinematics": lambda q: q in ("x1", "x2", "v1", "v2", "omega1", "omega2"),
    "history": lambda q: q in ("shear", "rtorque"),
}
FAMILIES = {"f": ["f1", "f2"], "tq": ["tq1", "tq2"], "x": ["x1", "x2"], "v": ["v1", "v2"], "omega": ["omega1", "omega2"]}
FLOORS = {"tq": ("f", 1e-2)}  # torque scale >= force scale x 1 cm (the radii are 0.8 and 1 cm)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--dt", default="2e-6")
    ap.add_argument("--speed", default="1")
    ap.add_argument("--work", default=os.path.join(HERE, "..", "..", "..", "target", "peer_checks", "liggghts"))
    a = ap.parse_args()
    cdir = os.path.join(a.work, "cases")
    out = subprocess.run([sys.executable, os.path.join(HERE, "cases.py"), cdir, *a.names, "--dt", a.dt, "--speed", a.speed],
                         check=True, capture_output=True, text=True).stdout.split()
    subprocess.run([sys.executable, os.path.join(HERE, "run_liggghts.py"), os.path.join(a.work, "liggghts"), *out], check=True)
    subprocess.run([sys.executable, os.path.join(HERE, "mirror_liggghts.py"), os.path.join(a.work, "mirror"), *out], check=True)
    print("command: liggghts -in case.in -log none -screen none -nocite  (inputs in %s/liggghts/<case>/)" % a.work)
    print("%-22s %6s %10s %10s %10s %10s  %s" % ("case", "steps", "forces", "pointwise", "kinem.", "history", "worst force column @ step"))
    worst = 0.0
    for p in out:
        name = os.path.splitext(os.path.basename(p))[0]
        res = compare(os.path.join(a.work, "liggghts", name + ".csv"), os.path.join(a.work, "mirror", name + ".csv"),
                      GROUPS, FAMILIES, FLOORS)
        g = res["groups"]
        flag = "" if res["rows_ref"] == res["rows_mirror"] and res["nan_mismatch"] == 0 else \
            "  ROWS %d/%d NAN-MISMATCH %d" % (res["rows_ref"], res["rows_mirror"], res["nan_mismatch"])
        print("%-22s %6d %10.2e %10.2e %10.2e %10.2e  %s @ %s%s" % (
            name, res["rows_ref"] - 1, g["forces"]["max_rel"], g["forces"]["pointwise"], g["kinematics"]["max_rel"],
            g["history"]["max_rel"], g["forces"]["where"], g["forces"]["step"], flag))
        worst = max(worst, g["forces"]["max_rel"], g["kinematics"]["max_rel"], g["history"]["max_rel"])
        if flag:
            worst = float("inf")
    print("worst: %.2e" % worst)


if __name__ == "__main__":
    main()
