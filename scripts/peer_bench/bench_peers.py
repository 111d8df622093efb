#!/usr/bin/env python3
"""Side-by-side benchmark: the same scenes in bondlab and in the peers, alternated run by run.

    python3 scripts/peer_bench/bench_peers.py [--quick] [--rounds N] [--out DIR] [--groups G,...]
    (scripts/bench_peers.sh builds the release binary and calls this)

Groups (each a set of programs on one scene; every round runs each program once, in an order that
rotates from round to round, so a shared machine's load falls on all alike):

- dense:  fixtures/bench_dense_pack_linear.toml in bondlab on 1 and on 2 threads, LAMMPS
          gran/hooke/history on 1 rank, YADE Cundall-Strack with -j1, LIGGGHTS hooke (each peer where
          installed);
- bonded: fixtures/bench_bonded_lattice_dz.toml in bondlab on 1 and 2 threads, LAMMPS bpm/rotational
          on 1 rank (the same 10,000 spheres and 55,649 bonds);
- replay_lammps: a specimen compression in LAMMPS bpm/rotational (a case made by
          scripts/crosscheck/make_specimen_case.py from fixtures/lab/cylinder_2k.specimen.json), against
          `bondlab crosscheck` replaying it with lammps_bpm_rotational on 1 thread (which also compares
          every recorded value and break with the peer's);
- replay_yade: the same specimen as a YADE JCFpm case, YADE -j1 against bondlab's yade_jcfpm replay.

The peer inputs are written by scripts/peer_bench/scenes.py from the bondlab scene files (one
description per scene) and by scripts/crosscheck/ (the replays). Every figure is the wall time of
the whole process (start-up, set-up and output included), with its CPU time beside it; a ratio is
peer time / bondlab time (how many times as fast bondlab is), taken within one round, and reported
as the median over the rounds with the lowest and highest. Writes DIR/results.json and prints a
table.
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import scenes  # noqa: E402

LMP_PREFIX = os.environ.get("LMP_PREFIX", os.path.join(ROOT, "target", "peers", "lammps"))
LMP = os.path.join(LMP_PREFIX, "bin", "lmp")
BONDLAB = os.environ.get("BONDLAB_BIN", os.path.join(ROOT, "target", "release", "bondlab"))
DENSE = os.path.join(ROOT, "fixtures", "bench_dense_pack_linear.toml")
BONDED = os.path.join(ROOT, "fixtures", "bench_bonded_lattice_dz.toml")
SPECIMEN = os.path.join(ROOT, "fixtures", "lab", "cylinder_2k.specimen.json")
XC = os.path.join(ROOT, "scripts", "crosscheck")

# steps per group: (full, --quick)
STEPS = {"dense": (2000, 300), "bonded": (2000, 200), "replay_lammps": (10000, 1000), "replay_yade": (3000, 500)}


def lmp_env():
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.path.join(LMP_PREFIX, "lib") + ":" + env.get("LD_LIBRARY_PATH", "")
    env["OMP_NUM_THREADS"] = "1"
    return env


def have(cmd):
    return shutil.which(cmd) is not None or os.access(cmd, os.X_OK)


class Program:
    """One command of a group: label, argv, working directory, environment, optional check of its output."""

    def __init__(self, key, label, argv, cwd, env=None, check=None):
        self.key, self.label, self.argv, self.cwd, self.env, self.check = key, label, argv, cwd, env, check
        self.wall, self.cpu, self.notes = [], [], []

    def run(self):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        r = subprocess.run(self.argv, cwd=self.cwd, env=self.env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        with open(os.path.join(self.cwd, "bench.%s.log" % self.key), "w") as fh:
            fh.write(r.stdout)
        if r.returncode != 0 and not (self.check and self.check.get("allow_failure")):
            sys.exit("bench_peers: %s failed (status %d) in %s:\n%s" % (self.label, r.returncode, self.cwd,
                                                                       r.stdout[-2000:]))
        if self.check and r.returncode != 0:
            self.notes.append("exit %d: %s" % (r.returncode, r.stdout.strip().splitlines()[-1:]))
        self.wall.append(wall)
        self.cpu.append(cpu)
        return wall


def bondlab_scene(fixture, work, steps, threads):
    return ["env", "RAYON_NUM_THREADS=%d" % threads, BONDLAB, "run", os.path.join(work, "scene.toml"),
            "--out", os.path.join(work, "out%d" % threads), "--quiet", "--threads", str(threads)]


def resolved_dt(fixture, work, steps):
    """bondlab's time step for the scene ("auto" resolved), from a run of a few steps."""
    scenes.write_bondlab(fixture, os.path.join(work, "dt"), 1)
    subprocess.run([BONDLAB, "run", os.path.join(work, "dt", "scene.toml"), "--out", os.path.join(work, "dt", "out"),
                    "--quiet"], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(work, "dt", "out", "run.json")) as fh:
        return json.load(fh)["dt"]


def group_scene(name, fixture, work, steps):
    os.makedirs(work, exist_ok=True)
    dt = resolved_dt(fixture, work, steps)
    scenes.write_bondlab(fixture, work, steps)
    progs = [Program("bondlab1", "bondlab, 1 thread", bondlab_scene(fixture, work, steps, 1), work),
             Program("bondlab2", "bondlab, 2 threads", bondlab_scene(fixture, work, steps, 2), work)]
    if have(LMP):
        d = os.path.join(work, "lammps")
        scenes.write_lammps(fixture, d, steps, dt)
        label = "LAMMPS gran/hooke/history, 1 rank" if name == "dense" else "LAMMPS bpm/rotational, 1 rank"
        progs.append(Program("lammps", label, [LMP, "-in", "case.in", "-log", "log.lammps", "-screen", "none",
                                               "-nocite"], d, lmp_env()))
    if name == "dense" and have("yade"):
        d = os.path.join(work, "yade")
        scenes.write_yade(fixture, d, steps, dt)
        progs.append(Program("yade", "YADE Cundall-Strack, -j1", ["yade", "-j1", "-n", "-x", "case.py"], d,
                             dict(os.environ, OMP_NUM_THREADS="1")))
    if name == "dense" and have("liggghts"):
        d = os.path.join(work, "liggghts")
        scenes.write_liggghts(fixture, d, steps, dt)
        progs.append(Program("liggghts", "LIGGGHTS hooke, 1 rank", ["liggghts", "-in", "case.in", "-log",
                                                                    "log.liggghts", "-screen", "none", "-nocite"], d))
    return progs, {"dt": dt, "steps": steps, "scene": os.path.relpath(fixture, ROOT)}


def timing_input(peer, pw, case, tw, rmin, bbox):
    """A copy of the harness's peer input for timing (in tw): LAMMPS with a neighbour list a LAMMPS user
    would set (skin 0.2 of the smallest radius, checked every step, a box around the specimen) where the
    harness lists every pair within 0.5 m without checking (pair_style zero: no pair force either way);
    YADE without its Python recorder's per-step sweep over every interaction (the load curve) and
    recording only the last step. The physics and the driving are the harness's."""
    if os.path.exists(tw):
        shutil.rmtree(tw)
    os.makedirs(tw)
    if peer == "lammps":
        text = open(os.path.join(pw, case + ".in")).read()
        lo, hi = bbox
        pad = 0.05 * max(h - l for l, h in zip(lo, hi))
        box = "region box block %r %r %r %r %r %r" % (lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad,
                                                       lo[2] - pad, hi[2] + pad)
        for old, new in (("region box block -5 5 -5 5 -5 5", box),
                         ("neighbor 0.5 bin\nneigh_modify every 1 delay 0 check no",
                          "neighbor %r bin\nneigh_modify every 1 delay 0 check yes" % (0.2 * rmin))):
            if old not in text:
                sys.exit("bench_peers: the LAMMPS harness input has no %r (scripts/crosscheck changed?)" % old)
            text = text.replace(old, new)
        open(os.path.join(tw, case + ".in"), "w").write(text)
        return Program("lammps", "LAMMPS bpm/rotational, 1 rank", [LMP, "-in", case + ".in", "-screen", "none",
                                                                   "-log", "log.lammps", "-nocite"], tw, lmp_env())
    text = open(os.path.join(pw, case + ".yade.py")).read()
    for old, new in (('RECORD = set(CASE["record_steps"]) if CASE.get("record_steps") is not None else None',
                      "RECORD = {NSTEPS}"), ('CURVE = CASE.get("curve")', "CURVE = None")):
        if old not in text:
            sys.exit("bench_peers: the YADE harness script has no %r (scripts/crosscheck changed?)" % old)
        text = text.replace(old, new)
    open(os.path.join(tw, case + ".yade.py"), "w").write(text)
    return Program("yade", "YADE JCFpm, -j1", ["yade", "-j1", "-n", "-x", case + ".yade.py", "."], tw,
                   dict(os.environ, OMP_NUM_THREADS="1"))


def curve_agreement(timed, harness):
    """The timing input's run against the harness's: whether the intact-bond counts agree at every step, and
    the largest difference of a grip particle's force, relative to the larger of the two and 1e-3 N (the
    order of the bond sums differs with the neighbour set-up, so forces agree to round-off, not to the bit)."""
    sys.path.insert(0, XC)
    from bondlab_xc import dump
    same_counts = open(os.path.join(timed, "curve.intact")).read() == open(os.path.join(harness, "curve.intact")).read()
    a, b = dump.read(os.path.join(timed, "dump.curve")), dump.read(os.path.join(harness, "dump.curve"))
    worst = 0.0
    for s in a:
        for ra, rb in zip(a[s].rows, b[s].rows):
            for x, y in zip(ra[1:], rb[1:]):
                worst = max(worst, abs(x - y) / max(abs(x), abs(y), 1e-3))
    return {"bond_counts_identical": same_counts, "grip_force_max_relative_difference": worst,
            "steps": len(a), "same_steps": sorted(a) == sorted(b)}


def group_replay(name, work, steps):
    """A specimen case for the peer, its reference (run.py, not timed), then the peer's input (timing_input)
    against bondlab's replay of that reference. The case takes the name of the committed specimen case of
    its law, so that `bondlab crosscheck` judges it with that case's measured agreement window."""
    law, peer = ("lammps_bpm_rotational", "lammps") if name == "replay_lammps" else ("yade_jcfpm", "yade")
    if (peer == "lammps" and not have(LMP)) or (peer == "yade" and not have("yade")):
        return [], {"skipped": "%s not installed" % peer}
    cases = os.path.join(work, "cases")
    case = "%s_specimen_uniaxial" % ("lammps_bpm" if peer == "lammps" else "yade_jcfpm")
    subprocess.run([sys.executable, os.path.join(XC, "make_specimen_case.py"), SPECIMEN, "--law", law, "--name", case,
                    "--steps", str(steps), "--every", str(max(100, steps // 10)), "--out-dir", cases],
                   check=True, stdout=subprocess.DEVNULL)
    ref, pw = os.path.join(work, "reference"), os.path.join(work, "peer")
    py = os.path.join(LMP_PREFIX, "bin", "python")
    py = py if os.access(py, os.X_OK) else sys.executable
    t0 = time.perf_counter()
    subprocess.run([py, os.path.join(XC, "run.py"), os.path.join(cases, case + ".toml"), peer, "--out", ref,
                    "--work", pw], check=True, stdout=subprocess.DEVNULL, env=lmp_env())
    t_ref = time.perf_counter() - t0
    with open(os.path.join(ref, peer, case + ".provenance.json")) as fh:
        prov = json.load(fh)
    with open(SPECIMEN) as fh:
        spec = json.load(fh)
    pos = spec["position"]
    bbox = ([min(p[d] for p in pos) for d in range(3)], [max(p[d] for p in pos) for d in range(3)])
    p = timing_input(peer, pw, case, os.path.join(work, "peer_timing"), min(spec["radius"]), bbox)
    xc = os.path.join(work, "bondlab")
    os.makedirs(xc, exist_ok=True)
    b = Program("bondlab1", "bondlab %s replay, 1 thread" % law,
                [BONDLAB, "crosscheck", case, "--cases-dir", cases, "--reference", ref, "--out", os.path.join(xc, "out"),
                 "--threads", "1", "--strict"], xc, check={"allow_failure": True})
    ev = prov.get("curve", {})
    info = {"case": case, "particles": prov["assembly"]["particles"], "bonds": prov["assembly"]["bonds"],
            "steps": steps, "first_break": ev.get("first_break"), "bonds_at_last_step": ev.get("bonds_at_last_step"),
            "specimen": os.path.relpath(SPECIMEN, ROOT), "reference_run_s": round(t_ref, 1)}
    return [b, p], info


PAIRS = [  # (group, numerator program = the slower side's time, denominator, what the ratio says)
    ("dense", "lammps", "bondlab1", "dense pack, linear, 1 thread vs LAMMPS gran/hooke/history 1 rank"),
    ("dense", "yade", "bondlab1", "dense pack, linear, 1 thread vs YADE Cundall-Strack -j1"),
    ("dense", "liggghts", "bondlab1", "dense pack, linear, 1 thread vs LIGGGHTS hooke 1 rank"),
    ("dense", "bondlab1", "bondlab2", "dense pack, 2 threads vs 1 thread"),
    ("bonded", "lammps", "bondlab1", "bonded 10k, ding_zhang, 1 thread vs LAMMPS bpm/rotational 1 rank"),
    ("bonded", "bondlab1", "bondlab2", "bonded 10k, 2 threads vs 1 thread"),
    ("replay_lammps", "lammps", "bondlab1", "lammps_bpm_rotational replay vs LAMMPS bpm/rotational 1 rank"),
    ("replay_yade", "yade", "bondlab1", "yade_jcfpm replay vs YADE JCFpm -j1"),
]


def spread(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer steps and 2 rounds: a few minutes in all")
    ap.add_argument("--rounds", type=int, default=None, help="rounds (default 3, --quick 2)")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "bench_peers"))
    ap.add_argument("--groups", default="dense,bonded,replay_lammps,replay_yade")
    a = ap.parse_args()
    rounds = a.rounds or (2 if a.quick else 3)
    a.out = os.path.abspath(a.out)      # the programs run in their own directories
    if not os.access(BONDLAB, os.X_OK):
        sys.exit("bench_peers: no %s (cargo build --release)" % BONDLAB)
    groups = {}
    for name in a.groups.split(","):
        steps = STEPS[name][1 if a.quick else 0]
        work = os.path.join(a.out, name)
        if os.path.exists(work):
            shutil.rmtree(work)
        if name in ("dense", "bonded"):
            progs, info = group_scene(name, DENSE if name == "dense" else BONDED, work, steps)
        else:
            progs, info = group_replay(name, work, steps)
        groups[name] = (progs, info)
        print("%s: %s" % (name, ", ".join(p.label for p in progs) or info.get("skipped")), flush=True)
    load = [os.getloadavg()[0]]
    for r in range(rounds):
        for name, (progs, info) in groups.items():
            if not progs:
                continue
            k = r % len(progs)
            for p in progs[k:] + progs[:k]:
                t = p.run()
                print("round %d %-14s %-42s %8.2f s wall" % (r + 1, name, p.label, t), flush=True)
        load.append(os.getloadavg()[0])
    results = {"rounds": rounds, "quick": a.quick, "load_average_1min": load, "nproc": os.cpu_count(), "groups": {},
               "ratios": []}
    for name, (progs, info) in groups.items():
        for p in progs:
            if p.key == "bondlab1" and name.startswith("replay"):
                last = open(os.path.join(p.cwd, "bench.bondlab1.log")).read().strip().splitlines()
                info["bondlab_crosscheck"] = last[-1] if last else None
            if p.key == "lammps" and name == "replay_lammps":
                info["timing_input_vs_harness"] = curve_agreement(p.cwd, os.path.join(os.path.dirname(p.cwd), "peer"))
        results["groups"][name] = dict(info, programs={p.key: {"label": p.label, "wall_s": p.wall, "cpu_s": p.cpu,
                                                               "notes": p.notes} for p in progs})
    print("\nmachine: %d cores, 1-minute load average %s over the rounds (the machine is shared)"
          % (os.cpu_count(), " ".join("%.1f" % x for x in load)))
    print("| comparison | steps | ratio (wall), median | lowest..highest | ratio (CPU), median | wall s, median |")
    print("|---|---|---|---|---|---|")
    for g, num, den, what in PAIRS:
        if g not in groups:
            continue
        progs = {p.key: p for p in groups[g][0]}
        if num not in progs or den not in progs:
            continue
        n, d = progs[num], progs[den]
        rw = [x / y for x, y in zip(n.wall, d.wall)]
        rc = [x / y for x, y in zip(n.cpu, d.cpu)]
        sw, sc = spread(rw), spread(rc)
        results["ratios"].append({"comparison": what, "group": g, "numerator": num, "denominator": den,
                                  "wall": sw, "cpu": sc, "per_round_wall": rw})
        print("| %s | %s | %.2fx | %.2f..%.2f | %.2fx | %s %.2f, %s %.2f |" % (
            what, groups[g][1].get("steps"), sw["median"], sw["min"], sw["max"], sc["median"],
            den, statistics.median(d.wall), num, statistics.median(n.wall)))
    for name, (progs, info) in groups.items():
        notes = [(p.label, p.notes) for p in progs if p.notes]
        extra = {k: v for k, v in info.items() if k not in ("steps",)}
        print("%s: %s%s" % (name, json.dumps(extra), ("; " + json.dumps(notes)) if notes else ""))
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "results.json"), "w") as fh:
        json.dump(results, fh, indent=1)
    print("wrote %s" % os.path.join(a.out, "results.json"))


if __name__ == "__main__":
    main()
