"""What a peer adapter is: the interface run.py and generate.py call, the same for every peer.

An adapter turns a case (caseio.Case) into the peer's input, runs the peer, and converts its raw
output into the schema's steps (schema.Step for two particles, assembly.AStep for an assembly). It
imports the core (common, caseio, schema, assembly, dump, diagnostics) and the peer's own generator
and mirror under scripts/peers/<peer>/, never another adapter. The registry (peers/__init__.py)
lists the adapters; nothing else names a peer.
"""


class PeerAdapter:
    """Base of the three adapters. Subclasses set the class attributes and implement the pair_*
    (two-particle) and assembly_* methods; the dispatch on case.assembly is here, once."""

    name = None                # the peer's name in case files ([case].peers) and reference/<name>/
    integrator = None          # "leapfrog" (YADE: v(n-1/2)) or "velocity_verlet" (v(n)), for the assembly check
    mirror_name = None         # the Python mirror of the two-particle runs, as the provenance names it
    mirror_bound = 0.0         # the largest mirror difference the peer notes promise (docs/peers/<name>.md)
    notes = []                 # column notes of a two-particle reference (provenance)
    assembly_notes = []        # column notes of an assembly reference

    # ---- the interface
    def generate(self, case, outdir):
        """Write the peer's input for `case` into outdir; return the paths written."""
        return self.assembly_generate(case, outdir) if case.assembly else self.pair_generate(case, outdir)

    def run(self, case, workdir):
        """Generate and run the case in workdir: (header, raw output, command)."""
        return self.assembly_run(case, workdir) if case.assembly else self.pair_run(case, workdir)

    def steps(self, case, header, raw):
        """The raw output as schema Steps (an assembly: assembly.AStep)."""
        return self.assembly_steps(case, raw) if case.assembly else self.pair_steps(case, header, raw)

    def version(self):
        """The peer's version line, or None when it cannot be run."""
        raise NotImplementedError

    def mirror(self, case, header, raw):
        """The Python mirror's run of a two-particle case: (header, raw) in the peer's raw form."""
        raise NotImplementedError

    def mirror_diagnostics(self, case, crow, mirror_raw):
        """Extra provenance entries from the mirror's run of a two-particle case (none by default)."""
        return {}

    def assembly_torques(self, case):
        """f(step, i) -> the pair torques on particle i, for the balance check; None: not checked."""
        return None

    def balance_skipped(self, case):
        """Why an assembly's balance cannot be checked, or None (it can)."""
        return None

    def assembly_diagnostics(self, case, steps):
        """Extra provenance entries of an assembly reference (none by default)."""
        return {}

    # ---- what each adapter implements
    def pair_generate(self, case, outdir):
        raise NotImplementedError

    def pair_run(self, case, workdir):
        raise NotImplementedError

    def pair_steps(self, case, header, raw):
        raise NotImplementedError

    def assembly_generate(self, case, outdir):
        raise NotImplementedError

    def assembly_run(self, case, workdir):
        raise NotImplementedError

    def assembly_steps(self, case, raw):
        raise NotImplementedError
