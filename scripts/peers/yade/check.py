"""Run the two-particle YADE cases in YADE and in the mirror, compare.

    python3 scripts/peers/yade/check.py [NAME ...] [--dt 1e-6] [--speed 1] [--work target/peer_checks/yade]

Prints, per case, the largest relative difference (see compare_csv.py) of
the forces and torques on both spheres, of the kinematics (positions,
velocities, spins, orientations) and of the interaction's stored state.
"""
import argparse
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from compare_csv import compare  # noqa: E402

GROUPS = {
    "forces": lambda q: q in ("f1", "f2", "t1", "t2"),
    "kinematics": lambda q: q[:-1] in ("pos", "vel", "angVel", "ori"),
    "interaction": lambda q: q in ("un", "nx", "ny", "nz", "Fn", "Fs", "Mt", "Mb", "unp", "FnMax", "FsMax"),
}
FAMILIES = {"f": ["f1", "f2"], "t": ["t1", "t2"], "pos": ["pos1", "pos2"], "vel": ["vel1", "vel2"],
            "angVel": ["angVel1", "angVel2"], "ori": ["ori1", "ori2"], "F": ["Fn", "Fs"], "M": ["Mt", "Mb"]}
FLOORS = {"t": ("f", 1e-2), "M": ("F", 1e-2)}  # torque scale >= force scale x 1 cm (the radii are 0.8 and 1 cm)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--dt", default="1e-6")
    ap.add_argument("--speed", default="1")
    ap.add_argument("--work", default=os.path.join(HERE, "..", "..", "..", "target", "peer_checks", "yade"))
    a = ap.parse_args()
    cdir = os.path.join(a.work, "cases")
    out = subprocess.run([sys.executable, os.path.join(HERE, "cases.py"), cdir, *a.names, "--dt", a.dt, "--speed", a.speed],
                         check=True, capture_output=True, text=True).stdout.split()
    yade_cmd = ["yade", "-n", "-x", os.path.join(HERE, "run_yade.py"), os.path.join(a.work, "yade"), *out]
    r = subprocess.run(yade_cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        sys.exit("yade failed")
    subprocess.run([sys.executable, os.path.join(HERE, "mirror_yade.py"), os.path.join(a.work, "mirror"), *out], check=True)
    print("command: " + " ".join(yade_cmd[:4]) + " OUTDIR CASES...")
    print("%-26s %6s %10s %10s %10s %10s  %s" % ("case", "steps", "forces", "pointwise", "kinem.", "interact.", "worst force column @ step"))
    worst = 0.0
    for p in out:
        name = os.path.splitext(os.path.basename(p))[0]
        res = compare(os.path.join(a.work, "yade", name + ".csv"), os.path.join(a.work, "mirror", name + ".csv"), GROUPS, FAMILIES, FLOORS)
        g = res["groups"]
        flag = "" if res["rows_ref"] == res["rows_mirror"] and res["nan_mismatch"] == 0 else \
            "  ROWS %d/%d NAN-MISMATCH %d" % (res["rows_ref"], res["rows_mirror"], res["nan_mismatch"])
        print("%-26s %6d %10.2e %10.2e %10.2e %10.2e  %s @ %s%s" % (
            name, res["rows_ref"], g["forces"]["max_rel"], g["forces"]["pointwise"], g["kinematics"]["max_rel"],
            g["interaction"]["max_rel"], g["forces"]["where"], g["forces"]["step"], flag))
        worst = max(worst, g["forces"]["max_rel"], g["kinematics"]["max_rel"], g["interaction"]["max_rel"])
        if flag:
            worst = float("inf")
    print("worst: %.2e" % worst)


if __name__ == "__main__":
    main()
