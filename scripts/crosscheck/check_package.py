#!/usr/bin/env python3
"""Checks of the cross-check package's structure (run by tests/crosscheck_scripts.rs).

    python3 scripts/crosscheck/check_package.py layers|registry|dump|entry_points

layers        the imports inside bondlab_xc form no cycle (function-level imports included), the core
              imports no adapter, an adapter imports no other adapter, and no script under
              scripts/crosscheck/ finds a module by a string (__import__, importlib);
registry      every peer a case file lists has an adapter in the registry, under its own name, that
              implements the whole interface; an unknown name is refused naming the known ones;
dump          the one dump reader: snapshots and columns, the first snapshot of a repeated step kept,
              per-id records, a truncated file refused naming the file;
entry_points  every scripts/crosscheck/*.py that docs, scripts or CI name loads (its imports resolve)
              without running its main.

Exits non-zero with the reasons on the first failing check.
"""
import ast
import importlib.util
import os
import re
import sys
import tempfile
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PKG = os.path.join(HERE, "bondlab_xc")
sys.path.insert(0, HERE)


def module_name(path):
    rel = os.path.relpath(path, HERE)[:-3].replace(os.sep, ".")
    return rel[:-len(".__init__")] if rel.endswith(".__init__") else rel


def package_imports(path):
    """The bondlab_xc modules that the file at path imports, anywhere in it (functions included)."""
    me = module_name(path)
    base = me.split(".") if path.endswith("__init__.py") else me.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(open(path).read(), path)):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "bondlab_xc"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parent = base[:len(base) - node.level + 1]
                mod = ".".join(parent + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "bondlab_xc":
                continue
            for a in node.names:
                # `from pkg import mod` imports a module when pkg/mod.py exists
                sub = mod + "." + a.name
                out.add(sub if module_exists(sub) else mod)
    out.discard(me)
    return out


def module_exists(name):
    p = os.path.join(HERE, *name.split("."))
    return os.path.exists(p + ".py") or os.path.exists(os.path.join(p, "__init__.py"))


def find_cycle(graph):
    """A list of modules forming a cycle of graph {module: {imported modules}}, or None."""
    state, stack = {}, []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                c = visit(n)
                if c:
                    return c
        stack.pop()
        state[m] = 2
        return None
    for m in sorted(graph):
        if m not in state:
            c = visit(m)
            if c:
                return c
    return None


def graph():
    g = {}
    for d, _, files in os.walk(PKG):
        for f in files:
            if f.endswith(".py"):
                p = os.path.join(d, f)
                g[module_name(p)] = package_imports(p)
    return g


def check_layers():
    problems = []
    # the checker itself finds a cycle it is shown
    if find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) != ["a", "b", "c", "a"] or find_cycle({"a": {"b"}}):
        problems.append("find_cycle does not find the cycle a -> b -> c -> a (or finds one in a -> b)")
    g = graph()
    # a package's __init__ runs before its modules: importing bondlab_xc.peers.x runs bondlab_xc.peers
    # (the registry), so an edge to a submodule is also an edge to each enclosing package
    full = {m: set(deps) | {".".join(d.split(".")[:k]) for d in deps for k in range(2, len(d.split(".")))}
            for m, deps in g.items()}
    for m in full:
        full[m].discard(m)
        full[m] -= {p for p in full[m] if m.startswith(p + ".")}   # a module's own packages are already running
    c = find_cycle(full)
    if c:
        problems.append("import cycle: " + " -> ".join(c))
    adapters = {m for m in g if m.startswith("bondlab_xc.peers.") and m != "bondlab_xc.peers.base"}
    for m, deps in sorted(g.items()):
        peer_deps = {d for d in deps if d.startswith("bondlab_xc.peers")}
        if not m.startswith("bondlab_xc.peers") and peer_deps:
            problems.append("core module %s imports adapters %s" % (m, sorted(peer_deps)))
        if m in adapters and peer_deps - {"bondlab_xc.peers.base"}:
            problems.append("adapter %s imports %s (an adapter stands on the core alone)"
                            % (m, sorted(peer_deps - {"bondlab_xc.peers.base"})))
    if not adapters:
        problems.append("no adapter modules found under bondlab_xc/peers/")
    for d, _, files in os.walk(HERE):
        for f in files:
            if f.endswith(".py") and f != "check_package.py":
                p = os.path.join(d, f)
                text = open(p).read()
                for bad in ("__import__(", "importlib"):
                    if bad in text:
                        problems.append("%s finds a module by a string (%s)" % (os.path.relpath(p, ROOT), bad))
    return problems, "%d modules, %d adapters, no cycle" % (len(g), len(adapters))


def check_registry():
    from bondlab_xc import common, peers
    from bondlab_xc.peers.base import PeerAdapter
    problems = []
    listed = set()
    cases = os.path.join(ROOT, "fixtures", "cases")
    for f in sorted(os.listdir(cases)):
        if f.endswith(".toml"):
            with open(os.path.join(cases, f), "rb") as fh:
                listed |= set(tomllib.load(fh)["case"]["peers"])
    for name in sorted(listed - set(peers.ADAPTERS)):
        problems.append("case files list peer %r, the registry has no adapter for it" % name)
    required = [k for k, v in vars(PeerAdapter).items() if callable(v) and not k.startswith("_")]
    optional = {"mirror_diagnostics", "assembly_torques", "balance_skipped", "assembly_diagnostics"}
    for name, ad in sorted(peers.ADAPTERS.items()):
        if not isinstance(ad, PeerAdapter) or ad.name != name:
            problems.append("registry entry %r is not a PeerAdapter named %r" % (name, name))
            continue
        if ad.integrator not in ("leapfrog", "velocity_verlet") or not ad.mirror_name or not ad.notes:
            problems.append("adapter %s lacks its integrator, mirror or column notes" % name)
        missing = [k for k in required if k not in optional and getattr(type(ad), k) is getattr(PeerAdapter, k)
                   and k not in ("generate", "run", "steps")]
        if missing:
            problems.append("adapter %s does not implement %s" % (name, missing))
    try:
        peers.get("no_such_peer")
        problems.append("peers.get accepted an unknown name")
    except common.PeerFailure as e:
        if not all(n in str(e) for n in peers.names()):
            problems.append("the unknown-peer error does not list the known peers: %s" % e)
    return problems, "peers %s, case files list %s" % (peers.names(), sorted(listed))


def check_dump():
    from bondlab_xc import dump
    problems = []
    text = """ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1 1
-1 1
-1 1
ITEM: ATOMS id x fx
1 0.5 1e-3
2 -0.5 -1e-3
ITEM: TIMESTEP
5
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1 1
-1 1
-1 1
ITEM: ATOMS id x fx
1 0.25 2
2 -0.25 -2
ITEM: TIMESTEP
5
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1 1
-1 1
-1 1
ITEM: ATOMS id x fx
1 9 9
2 9 9
"""
    local = """ITEM: TIMESTEP
3
ITEM: NUMBER OF ENTRIES
1
ITEM: BOX BOUNDS ff ff ff
-1 1
-1 1
-1 1
ITEM: ENTRIES c_p[1] c_p[2] c_p[3]
1 2 0.125
"""
    with tempfile.TemporaryDirectory() as d:
        a, b, t = os.path.join(d, "atoms.dump"), os.path.join(d, "pairs.dump"), os.path.join(d, "cut.dump")
        open(a, "w").write(text)
        open(b, "w").write(local)
        open(t, "w").write(text[:text.index("2 -0.5")])
        snaps = dump.read(a)
        if sorted(snaps) != [0, 5] or snaps[0].columns != ["id", "x", "fx"]:
            problems.append("read: steps %s, columns %s" % (sorted(snaps), snaps[0].columns))
        if dump.rows(a)[5] != [[1.0, 0.25, 2.0], [2.0, -0.25, -2.0]]:
            problems.append("rows: a repeated step did not keep its first snapshot: %s" % dump.rows(a)[5])
        ids = dump.by_id(a)
        if ids[0][2] != {"id": 2.0, "x": -0.5, "fx": -1e-3}:
            problems.append("by_id: %s" % ids[0])
        if dump.rows(b) != {3: [[1.0, 2.0, 0.125]]} or dump.read(b)[3].columns != ["c_p[1]", "c_p[2]", "c_p[3]"]:
            problems.append("a local dump (ENTRIES): %s" % dump.rows(b))
        try:
            dump.read(t)
            problems.append("a truncated dump was read without an error")
        except dump.DumpError as e:
            if t not in str(e) or "step 0" not in str(e):
                problems.append("the truncated dump's error does not name the file and the step: %s" % e)
        try:
            dump.by_id(b)
            problems.append("by_id accepted a dump without an id column")
        except dump.DumpError:
            pass
    # one reader: no other dump parser in the scripts
    for d, _, files in os.walk(os.path.join(ROOT, "scripts")):
        for f in files:
            p = os.path.join(d, f)
            if f.endswith(".py") and p != os.path.join(PKG, "dump.py") and f != "check_package.py":
                if re.search(r"startswith\(\s*\"ITEM: TIMESTEP", open(p).read()):
                    problems.append("%s parses dump files itself (use bondlab_xc.dump)" % os.path.relpath(p, ROOT))
    return problems, "snapshots, repeated steps, local dumps and truncation"


def check_entry_points():
    problems = []
    named = set()
    sources = [os.path.join(ROOT, "README.md"), os.path.join(ROOT, ".ci", "run")]
    for d in ("docs", "scripts", "tests", "src"):
        for dd, _, files in os.walk(os.path.join(ROOT, d)):
            sources += [os.path.join(dd, f) for f in files if f.endswith((".md", ".sh", ".py", ".rs"))]
    for p in sources:
        if os.path.basename(p) == "make_assembly.py":
            continue     # it writes the committed case files' comments byte for byte (their hash keys the references)
        named |= set(re.findall(r"scripts/crosscheck/([a-z_]+\.py)", open(p).read()))
    for f in sorted(named):
        p = os.path.join(HERE, f)
        if not os.path.exists(p):
            problems.append("%s is named in the repository but does not exist" % f)
            continue
        if f in ("plot.py", "check_package.py"):   # plot.py needs matplotlib (the LAMMPS venv's python)
            continue
        spec = importlib.util.spec_from_file_location("entry_" + f[:-3], p)
        try:
            spec.loader.exec_module(importlib.util.module_from_spec(spec))
        except SystemExit:
            pass
        except Exception as e:     # an import that no longer resolves
            problems.append("%s does not load: %s: %s" % (f, type(e).__name__, e))
    return problems, "%d entry points load: %s" % (len(named), ", ".join(sorted(named)))


CHECKS = {"layers": check_layers, "registry": check_registry, "dump": check_dump, "entry_points": check_entry_points}


def main():
    if len(sys.argv) != 2 or sys.argv[1] not in CHECKS:
        sys.exit(__doc__)
    problems, summary = CHECKS[sys.argv[1]]()
    if problems:
        sys.exit("check_package.py %s: FAILED\n  " % sys.argv[1] + "\n  ".join(problems))
    print("check_package.py %s: ok (%s)" % (sys.argv[1], summary))


if __name__ == "__main__":
    main()
