"""The registry of peer adapters: the one place that lists the peers.

run.py, generate.py and every other caller look an adapter up here by the name a case file uses
([case].peers); a new peer is one module under peers/ (a PeerAdapter subclass, see base.py) and one
line in ADAPTERS.
"""
from ..common import PeerFailure
from . import lammps, liggghts, yade

ADAPTERS = {a.name: a for a in (yade.ADAPTER, liggghts.ADAPTER, lammps.ADAPTER)}


def names():
    """The peers' names, sorted."""
    return sorted(ADAPTERS)


def get(name):
    """The adapter of peer `name`; PeerFailure naming the known peers when there is none."""
    try:
        return ADAPTERS[name]
    except KeyError:
        raise PeerFailure("unknown peer %r (known: %s)" % (name, ", ".join(names()))) from None
