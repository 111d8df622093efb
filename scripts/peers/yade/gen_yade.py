"""The YADE generator: a standalone YADE script for one two-sphere case.

    generate(case) -> script text

`case` is a dict in the format of cases.py (bodies, mat, segments, law,
...). The script is the scene builder and recorder of run_yade.py (its text
above the CLI marker, copied verbatim, so the two cannot diverge) followed
by the case itself; run it as

    yade -n -x SCRIPT OUT.csv

and it writes one row per iteration in run_yade.py's columns, or exits
non-zero (a Python exception in a YADE script exits 1).
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
MARKER = "# ---- CLI (gen_yade.py copies nothing from here on) ----"


def library_text():
    with open(os.path.join(HERE, "run_yade.py")) as fh:
        src = fh.read()
    if MARKER not in src:
        raise RuntimeError("run_yade.py has lost its CLI marker")
    return src[:src.index(MARKER)]


def generate(case, header=""):
    out = []
    if header:
        out.append("".join("# " + line + "\n" for line in header.splitlines()))
    out.append(library_text())
    out.append("# ---- the case (generated) ----\n")
    out.append("CASE = json.loads(r'''%s''')\n" % json.dumps(case, indent=1, sort_keys=True))
    out.append("if len(sys.argv) != 2:\n    raise SystemExit('usage: yade -n -x SCRIPT OUT.csv')\n")
    out.append("run_case_dict(CASE, sys.argv[1])\n")
    return "".join(out)
