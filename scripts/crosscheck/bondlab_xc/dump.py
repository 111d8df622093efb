"""The one reader of LAMMPS and LIGGGHTS dump files (core: imports nothing of the package).

Both codes write the same text format: per snapshot `ITEM: TIMESTEP`, the step, `ITEM: NUMBER OF
...`, the count, the box lines, then `ITEM: ATOMS <columns>` (dump custom) or `ITEM: ENTRIES
<columns>` (dump local) and that many rows. A step can appear twice (LIGGGHTS writes a snapshot at
each `run` set-up as well as at the end of the previous run): the first snapshot of a step is kept,
the one computed in the step itself.

    read(path)   -> {step: Snapshot(columns, rows)}
    rows(path)   -> {step: [[float, ...], ...]}           rows in file order
    by_id(path)  -> {step: {id: {column: float}}}        dump custom with an `id` column
"""


class DumpError(ValueError):
    """A dump file that does not parse: the message names the file, the line and what was expected."""


class Snapshot:
    __slots__ = ("columns", "rows")

    def __init__(self, columns, rows):
        self.columns = columns
        self.rows = rows


def read(path):
    """Every snapshot of the dump at `path`, keyed by step (the first snapshot of a repeated step)."""
    out = {}
    with open(path) as fh:
        lines = fh.read().split("\n")
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        try:
            step = int(lines[i + 1])
            n = int(lines[i + 3])
        except (IndexError, ValueError):
            raise DumpError("%s, line %d: a TIMESTEP item without its step and count" % (path, i + 1)) from None
        j = i + 4
        while j < len(lines) and not lines[j].startswith(("ITEM: ATOMS", "ITEM: ENTRIES")):
            j += 1
        if j + n >= len(lines):
            raise DumpError("%s, line %d: step %d announces %d rows, the file ends before them" % (path, i + 1, step, n))
        columns = lines[j].split()[2:]
        try:
            data = [[float(x) for x in lines[j + 1 + k].split()] for k in range(n)]
        except ValueError as e:
            raise DumpError("%s, step %d: a row that is not numbers (%s)" % (path, step, e)) from None
        short = next((k for k, r in enumerate(data) if len(r) != len(columns)), None)
        if short is not None:
            raise DumpError("%s, step %d: row %d has %d values for the %d columns %s"
                            % (path, step, short + 1, len(data[short]), len(columns), columns))
        if step not in out:
            out[step] = Snapshot(columns, data)
        i = j + 1 + n
    return out


def rows(path):
    """{step: rows} in file order (the columns are those the dump command listed)."""
    return {s: snap.rows for s, snap in read(path).items()}


def by_id(path):
    """{step: {id: {column: value}}} of a dump custom that has an `id` column."""
    out = {}
    for s, snap in read(path).items():
        if "id" not in snap.columns:
            raise DumpError("%s, step %d: no id column (columns %s)" % (path, s, snap.columns))
        out[s] = {int(r[snap.columns.index("id")]): dict(zip(snap.columns, r)) for r in snap.rows}
    return out
