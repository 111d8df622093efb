"""The Python mirror's run of every YADE case, written as references.

    python3 scripts/peers/yade/mirror_reference.py OUTDIR

Writes OUTDIR/yade/<case>.contacts.csv and .particles.csv for every
fixtures/cases/yade_*.toml: mirror_yade.py's rows (no YADE needed) through
the same conversion as the committed references (scripts/crosscheck/
bondlab_xc/peers/yade.py, bondlab_xc/schema.py). bondlab's replay of them is the ignored test

    YADE_MIRROR_REF=OUTDIR cargo test --release --test crosscheck_yade -- --ignored

which separates bondlab's round-off from YADE's own (docs/crosscheck.md,
"YADE on the Rust side").
"""
import glob
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, "scripts", "crosscheck"))
from bondlab_xc import caseio, schema  # noqa: E402
from bondlab_xc.peers import yade as peer_yade  # noqa: E402


def raw_header(law):
    """run_yade.py's raw columns (its Recorder.header)."""
    h = ["iter"]
    for k in (1, 2):
        for name in ("f", "t", "pos", "vel", "angVel"):
            h += ["%s%d_%s" % (name, k, c) for c in "xyz"]
        h += ["ori%d_%s" % (k, c) for c in "wxyz"]
    h += ["real", "un", "nx", "ny", "nz", "Fn_x", "Fn_y", "Fn_z", "Fs_x", "Fs_y", "Fs_z"]
    if law == "cohfrict":
        h += ["Mt_x", "Mt_y", "Mt_z", "Mb_x", "Mb_y", "Mb_z", "unp", "cohesionBroken"]
    elif law == "jcfpm":
        h += ["isCohesive", "FnMax", "FsMax"]
    return h


def main():
    out = os.path.join(sys.argv[1], "yade")
    os.makedirs(out, exist_ok=True)
    for path in sorted(glob.glob(os.path.join(ROOT, "fixtures", "cases", "yade_*.toml"))):
        case = caseio.load(path)
        mh, mraw = peer_yade.mirror(case, raw_header(peer_yade.LAW[case.law]))
        steps = peer_yade.steps(case, mh, mraw)
        radii = [q["radius"] for q in case.particles]
        rows = (("contacts", schema.CONTACT_COLS, schema.contact_rows(steps, radii, case.dt)),
                ("particles", schema.PARTICLE_COLS, schema.particle_rows(steps, case.dt)))
        for kind, hdr, r in rows:
            schema.write_csv(os.path.join(out, "%s.%s.csv" % (case.name, kind)), hdr,
                             schema.subsample(r, case.nsteps, case.every))
        print(case.name)


if __name__ == "__main__":
    main()
