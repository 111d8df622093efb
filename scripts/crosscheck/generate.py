#!/usr/bin/env python3
"""Write a peer's input for one case.

    python3 scripts/crosscheck/generate.py CASE PEER OUTDIR

CASE is fixtures/cases/<CASE>.toml (or a path), PEER one of yade, liggghts,
lammps. Writes OUTDIR/<CASE>.yade.py (run: yade -n -x <CASE>.yade.py OUT.csv),
OUTDIR/<CASE>.in for LIGGGHTS (liggghts -in <CASE>.in -log none -screen none
-nocite) or for LAMMPS (lmp -in <CASE>.in -screen none -log log.lammps
-nocite), and prints the paths. The generators are the peers' own:
scripts/peers/yade/gen_yade.py (run_yade.py), scripts/peers/liggghts/
run_liggghts.py (make_input), scripts/peers/lammps/gen_lammps.py, for
assemblies the adapters in bondlab_xc/peers/.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bondlab_xc import caseio, common, peers  # noqa: E402


def main():
    if len(sys.argv) != 4 or sys.argv[2] not in peers.ADAPTERS:
        sys.exit(__doc__)
    name, peer, outdir = sys.argv[1:]
    try:
        case = caseio.load(caseio.find_case(name, common.ROOT))
        if peer not in case.peers:
            common.fail(case, peer, "the case does not list this peer (peers = %s)" % case.peers)
        for p in peers.get(peer).generate(case, outdir):
            print(p)
    except (caseio.CaseError, common.PeerFailure) as e:
        sys.exit("generate.py: FAILED: %s" % e)


if __name__ == "__main__":
    main()
