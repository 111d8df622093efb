"""Shared helpers for the LAMMPS peer scripts (scratch quality).

run_lammps(text, workdir) writes case.in, runs the PyPI LAMMPS binary and
returns the parsed per-atom dump: {step: {atom_id: {column: float}}}.
"""
import os
import subprocess
import sys
import tempfile

from gen_lammps import DUMP_COLS, dump_block  # noqa: F401  (one definition, in the generator)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "crosscheck"))
from bondlab_xc import dump  # noqa: E402  (the one dump reader)

# The venv install_peers.sh makes, inside the project's ignored build area, unless LMP_PREFIX says otherwise.
_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
LMP_PREFIX = os.environ.get("LMP_PREFIX", os.path.join(_ROOT, "target", "peers", "lammps"))


def run_lammps(text, workdir=None, keep=False):
    wd = workdir or tempfile.mkdtemp(prefix="lmpcase_")
    os.makedirs(wd, exist_ok=True)
    with open(os.path.join(wd, "case.in"), "w") as fh:
        fh.write(text)
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.path.join(LMP_PREFIX, "lib") + ":" + env.get("LD_LIBRARY_PATH", "")
    env["OMP_NUM_THREADS"] = "1"
    cmd = [os.path.join(LMP_PREFIX, "bin", "lmp"), "-in", "case.in",
           "-screen", "none", "-log", "log.lammps", "-nocite"]
    res = subprocess.run(cmd, cwd=wd, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        log = open(os.path.join(wd, "log.lammps")).read() if os.path.exists(
            os.path.join(wd, "log.lammps")) else ""
        raise RuntimeError("lammps failed in %s\n%s\n%s" % (wd, res.stderr[-2000:], log[-3000:]))
    data = dump.by_id(os.path.join(wd, "dump.atoms"))
    if workdir is None and not (keep or os.environ.get("LMP_KEEP")):
        import shutil
        shutil.rmtree(wd, ignore_errors=True)
        wd = "(temporary, removed; set LMP_KEEP=1 or --workdir to keep)"
    return data, wd


def relerr(a, b, floor):
    """|a-b| / max(|b|, floor): relative error with a floor for near-zero values."""
    return abs(a - b) / max(abs(b), floor)


def compare(lmp, ref, cols=("fx", "fy", "fz", "tqx", "tqy", "tqz"), floor_frac=1e-6):
    """Max relative difference per column group over all steps and atoms.

    The floor is floor_frac times the largest magnitude of that quantity
    (forces or torques) in the LAMMPS history, so that components that are
    zero up to round-off do not produce meaningless ratios."""
    groups = {"force": ("fx", "fy", "fz"), "torque": ("tqx", "tqy", "tqz")}
    res = {}
    for g, gc in groups.items():
        gc = [c for c in gc if c in cols]
        big = 0.0
        for s in lmp:
            for a in lmp[s]:
                for c in gc:
                    big = max(big, abs(lmp[s][a][c]))
        floor = max(big * floor_frac, 1e-300)
        worst = (0.0, None)
        nsteps = 0
        for s in sorted(lmp):
            if s not in ref:
                continue
            nsteps += 1
            for a in lmp[s]:
                for c in gc:
                    e = relerr(ref[s][a][c], lmp[s][a][c], floor)
                    if e > worst[0]:
                        worst = (e, (s, a, c, lmp[s][a][c], ref[s][a][c]))
        res[g] = {"max_rel": worst[0], "where": worst[1], "scale": big, "steps": nsteps}
    return res
