"""bondlab's cross-check scripts as a package, with one direction of imports.

Layers, each importing only the ones below it (tests/crosscheck_scripts.rs checks the graph):

1. core, peer-neutral: common (paths, errors, running a program), caseio (the case file), schema
   (columns, derived quantities, comparison), dump (the one LAMMPS/LIGGGHTS dump reader), assembly
   (assemblies' converted form and checks), diagnostics (events and break placement);
2. peers/base.py, the adapter interface, and one adapter per peer (peers/yade.py, liggghts.py,
   lammps.py), each on the core and on that peer's own generator and mirror in scripts/peers/<peer>/,
   never on another adapter;
3. peers/__init__.py, the registry of adapters by name.

The command-line scripts (scripts/crosscheck/run.py, generate.py, ...) sit on top and reach a peer
only through the registry.
"""
