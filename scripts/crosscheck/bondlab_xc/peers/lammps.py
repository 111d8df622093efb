"""LAMMPS adapter: case -> LAMMPS input, run, convert, mirror; two-particle cases and assemblies.

The input is written by scripts/peers/lammps/gen_lammps.py (the one LAMMPS
generator; gen_bpm.py and gen_gran.py are its command lines); the mirrors
are scripts/peers/lammps/ref_bpm.py and ref_gran.py. Driven spheres get the
huge mass DRIVEN_MASS, so that the velocity Verlet kicks leave their set
velocities as they are (docs/peers/lammps.md, section 3). An assembly's input is written here
(lammps_input).
"""
import argparse
import copy
import math
import os
import subprocess

from .. import assembly, caseio, common, diagnostics, dump
from ..assembly import AStep, g17
from ..common import fail
from ..schema import Step, ZERO, add, cross, dot, mul, norm, sub
from .base import PeerAdapter

PEER = "lammps"
DRIVEN_MASS = 1e23
MASS_WEIGHTED = ("viscoelastic", "mass_velocity", "tsuji", "coeff_restitution")


def _r(x):
    return repr(float(x))


def translate(case):
    """The case as the namespace that gen_lammps.generate and the mirrors read."""
    p = case.params
    a = argparse.Namespace()
    q0, q1 = case.particles
    a.x1, a.x2 = list(q0["position"]), list(q1["position"])
    a.radius, a.radius2 = q0["radius"], q1["radius"]
    masses = []
    for q in case.particles:
        if q["motion"] == "driven":
            masses.append(DRIVEN_MASS)
        else:
            masses.append(q["density"] * (4.0 / 3.0) * math.pi * q["radius"] ** 3)
    a.mass, a.mass2 = masses
    a.dt = case.dt
    a.move_linear = case.drive == "move_linear"
    a.phase = []
    for k, ph in enumerate(case.phases):
        d = {"n": ph["steps"]}
        for i, q in enumerate(case.particles):
            if q["motion"] == "driven":
                d["v%d" % (i + 1)], d["w%d" % (i + 1)] = ph["velocity"][i], ph["angular_velocity"][i]
            elif k == 0:                    # a free atom: its initial state, set once
                d["v%d" % (i + 1)], d["w%d" % (i + 1)] = q["velocity"], q["angular_velocity"]
            else:
                d["v%d" % (i + 1)] = d["w%d" % (i + 1)] = None
        a.phase.append(d)
    if case.law == "lammps_bpm_rotational":
        a.style = "bpm"
        a.k = [p["kr"], p["ks"], p["kt"], p["kb"]]
        a.crit = [p["fcr"], p["fcs"], p["tct"], p["tcb"]]
        a.gamma = [p["gamma_n"], p["gamma_s"], p["gamma_r"], p["gamma_t"]]
        a.smooth = "yes" if p["smooth"] else "no"
        a.normalize = "yes" if p["normalize"] else "no"
        a.pair = "none" if p["contact_hooke_stiffness"] is None else "hooke:" + _r(p["contact_hooke_stiffness"])
        a.quat1 = None
    elif case.law in caseio.CLASSIC_STYLES:
        a.style = "granular"
        a.classic_style = caseio.CLASSIC_STYLES[case.law]
        a.classic = classic_args(p)
    else:
        a.style = "granular"
        a.classic = None
        if p["normal"] == "hertz/material":
            a.normal = "hertz/material:%s:%s:%s" % (_r(p["young"]), _r(p["normal_damping"]), _r(p["poisson"]))
        else:
            a.normal = "%s:%s:%s" % (p["normal"], _r(p["normal_stiffness"]), _r(p["normal_damping"]))
        a.damping = p["damping"]
        if p["tangential"] == "linear_nohistory":
            a.tangential = "linear_nohistory:%s:%s" % (_r(p["tangential_damping"]), _r(p["friction"]))
        else:
            k = "NULL" if p["tangential_stiffness"] is None else _r(p["tangential_stiffness"])
            a.tangential = "%s:%s:%s:%s" % (p["tangential"], k, _r(p["tangential_damping"]), _r(p["friction"]))
        a.rolling = None
        if p["rolling"] == "sds":
            a.rolling = "sds:%s:%s:%s" % (_r(p["rolling_stiffness"]), _r(p["rolling_damping"]), _r(p["rolling_friction"]))
        a.twisting = None
        if p["twisting"] == "marshall":
            a.twisting = "marshall"
        elif p["twisting"] == "sds":
            a.twisting = "sds:%s:%s:%s" % (_r(p["twisting_stiffness"]), _r(p["twisting_damping"]),
                                           _r(p["twisting_friction"]))
        a.limit_damping = p["limit_damping"]
    return a


def classic_args(p):
    """The classic pair style's argument list, comma-separated (gen_lammps.py's `classic`): kn kt gamma_n gamma_t
    xmu dampflag [limit_damping], an absent kt or gamma_t written NULL."""
    v = [_r(p["kn"]), "NULL" if p["kt"] is None else _r(p["kt"]), _r(p["gamma_n"]),
         "NULL" if p["gamma_t"] is None else _r(p["gamma_t"]), _r(p["xmu"]), str(p["dampflag"])]
    if p["limit_damping"]:
        v.append("limit_damping")
    return ",".join(v)


def classic_damped(p):
    """Whether a classic style damps (its damping is m* gamma: mass-weighted)."""
    gamma_t = 0.0 if p["dampflag"] == 0 else (0.5 * p["gamma_n"] if p["gamma_t"] is None else p["gamma_t"])
    return p["gamma_n"] != 0 or gamma_t != 0


def check_supported(case):
    if any(case.gravity):
        fail(case, PEER, "gravity is not generated for LAMMPS")
    if case.local_damping:
        fail(case, PEER, "LAMMPS has no local damping")
    if any(ph["continue_run"] for ph in case.phases):
        fail(case, PEER, "continue_run is not generated for LAMMPS (velocities are set only between runs)")
    if case.law == "lammps_granular" and case.driven() and case.params["damping"] in MASS_WEIGHTED \
            and case.params["normal_damping"] != 0:
        fail(case, PEER, "damping %s is mass-weighted: with a driven sphere of mass %g it would be huge; use "
                         "damping = \"velocity\" or normal_damping = 0 in driven cases"
             % (case.params["damping"], DRIVEN_MASS))
    if case.law in caseio.CLASSIC_STYLES and case.driven() and classic_damped(case.params):
        fail(case, PEER, "the classic styles' damping is m* gamma (mass-weighted): with a driven sphere of mass %g "
                         "it would be huge; use gamma_n = 0 and dampflag = 0 (or gamma_t = 0) in driven cases"
             % DRIVEN_MASS)


def generate(case, outdir):
    import gen_lammps
    check_supported(case)
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, case.name + ".in")
    head = ("# Generated by scripts/crosscheck/generate.py from %s (sha256 %s).\n"
            "# Do not edit: change the case file and regenerate.\n"
            "# Run: LD_LIBRARY_PATH=%s/lib %s/bin/lmp -in %s -screen none -log log.lammps -nocite\n"
            % (os.path.relpath(case.path, common.ROOT), case.sha256, common.LMP_PREFIX, common.LMP_PREFIX,
               os.path.basename(path)))
    with open(path, "w") as fh:
        fh.write(head + gen_lammps.generate(translate(case)))
    return [path]


def _lmp():
    return os.path.join(common.LMP_PREFIX, "bin", "lmp")


def _env():
    return {"LD_LIBRARY_PATH": os.path.join(common.LMP_PREFIX, "lib") + ":" + os.environ.get("LD_LIBRARY_PATH", ""),
            "OMP_NUM_THREADS": "1"}


def version():
    env = dict(os.environ)
    env.update(_env())
    try:
        r = subprocess.run([_lmp(), "-h"], capture_output=True, text=True, env=env)
    except FileNotFoundError:
        return None
    lines = [x.strip() for x in r.stdout.splitlines() if x.strip()]
    out = [x for x in lines[:3] if x.startswith("Large-scale") or x.startswith("Git info")]
    return " / ".join(out) if out else None


def command(case):
    return [_lmp(), "-in", case.name + ".in", "-screen", "none", "-log", "log.lammps", "-nocite"]


def run(case, workdir):
    generate(case, workdir)
    cmd = command(case)
    common.run_peer(case, PEER, cmd, workdir, env=_env(), expect=["dump.atoms"])
    atoms = dump.by_id(os.path.join(workdir, "dump.atoms"))
    missing = [s for s in range(case.nsteps + 1) if s not in atoms or sorted(atoms[s]) != [1, 2]]
    if missing:
        fail(case, PEER, "dump.atoms lacks %d of steps 0..%d (first %d)" % (len(missing), case.nsteps, missing[0]))
    return None, atoms, cmd


def mirror(case, dump):
    a = translate(case)
    if a.style == "bpm":
        import ref_bpm
        out, bond = ref_bpm.simulate(a, dump)
    else:
        import ref_gran
        out, model = ref_gran.simulate(a, dump)
    return None, out


def steps(case, header, atoms):
    """The dump's atoms ({step: {id: {column: value}}}) -> schema Steps."""
    ra, rb = case.particles[0]["radius"], case.particles[1]["radius"]
    bpm = case.law == "lammps_bpm_rotational"
    pure_moment = bpm or case.params.get("rolling") != "none" or case.params.get("twisting") != "none"
    out = []
    for s in sorted(atoms):
        recs = atoms[s]
        p = []
        for i in (1, 2):
            r = recs[i]
            p.append({"x": [r["x"], r["y"], r["z"]], "v": [r["vx"], r["vy"], r["vz"]],
                      "w": [r["omegax"], r["omegay"], r["omegaz"]], "f": [r["fx"], r["fy"], r["fz"]],
                      "t": [r["tqx"], r["tqy"], r["tqz"]]})
        xi, xj = p[0]["x"], p[1]["x"]
        dx = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]]     # as GranularModel::check_contact, i = atom 1
        rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]
        radsum = ra + rb
        touching = rsq < radsum * radsum
        F = p[1]["f"]
        intact = None
        if bpm:
            intact = recs[1]["c_nb"] > 0
        M = ZERO
        if pure_moment and (intact or touching):
            if intact:   # bpm/rotational: the shear torque has the arm r/2 from each centre to the bond's middle
                M = sub(p[1]["t"], cross(mul(dx, 0.5), F))
            else:        # pair granular: arm R_b - delta/2 towards a
                rr = math.sqrt(rsq)
                n = mul(dx, -1.0 / rr)
                M = add(p[1]["t"], mul(cross(n, F), rb - 0.5 * (radsum - rr)))
        out.append(Step(s, p, F, M, intact, touching))
    return out


NOTES = [
    "fx,fy,fz: the per-atom force of atom 2 (id 1) from dump custom: the bond (bpm/rotational) or the pair "
    "(granular), its only interaction.",
    "fn, fs derived from that vector and the geometry (schema.py); granular fn includes the normal damping.",
    "mx,my,mz: the pure moment on atom 2. bpm/rotational: tq_b - (r/2) x F_b with r = x_a - x_b, i.e. "
    "R(q2)(Tt + Tb), the twisting and bending torques (the shear torque Ts, including the bending-induced "
    "shear's, is the lever-arm torque of the shear force about the bond's middle). granular: the sds rolling "
    "and marshall/sds twisting torques, tq_b + (R_b - delta/2) n x F_b; exactly 0 without rolling or twisting.",
    "Driven spheres have mass %g: a velocity component set to 0 picks up about f dt / (2 m) ~ 1e-27 per kick "
    "and positions drift by ~1e-30 m (docs/peers/lammps.md, trap 11); particles.csv keeps those values." % DRIVEN_MASS,
    "particles: velocities and spins are velocity Verlet's full-step v(n), w(n) as dumped.",
    "state (bpm): bonded while compute nbond/atom counts the bond, broken from the step it breaks (its force "
    "is 0 in that step); granular: contact while rsq < (R_i + R_j)^2, else none.",
    "Each [[phase]] is one `run` command: its setup does not advance the histories, but the Coulomb rescale "
    "still writes them (docs/peers/lammps.md, section 2).",
]


# ------------------------------------------------------------------ assemblies

def lammps_check(case):
    p = case.params
    why = []
    if any(case.gravity):
        why.append("gravity (not generated for LAMMPS)")
    if case.local_damping:
        why.append("local_damping (LAMMPS has none)")
    if any(ph["continue_run"] for ph in case.phases):
        why.append("continue_run")
    if case.law == "lammps_granular":
        if p["normal_damping"] != 0 or p["tangential_damping"] != 0:
            why.append("damping: compute pair/local re-evaluates the pair at dump time with the end-of-step "
                       "velocities, so only undamped forces are the applied ones (normal_damping = "
                       "tangential_damping = 0)")
        if p["rolling"] != "none" or p["twisting"] != "none":
            why.append("rolling/twisting (their torques are not reported per pair)")
    elif case.law in caseio.CLASSIC_STYLES:
        if classic_damped(p):
            why.append("damping: compute pair/local re-evaluates the pair at dump time with the end-of-step "
                       "velocities, so only undamped forces are the applied ones (gamma_n = 0, and dampflag = 0 "
                       "or gamma_t = 0)")
    elif case.output_pairs != "none":
        # what the peeling of per-bond rows off the per-atom forces needs; a specimen (pairs = "none") peels nothing
        if any(p[k] for k in ("gamma_n", "gamma_s", "gamma_r", "gamma_t")):
            why.append("bpm damping (the peeled torques assume the elastic terms only)")
        if p["contact_hooke_stiffness"] is not None:
            why.append("contact_hooke_stiffness (the bond forces are peeled off per-atom forces: no pair force "
                       "may act)")
        if p["smooth"]:
            why.append("smooth")
        if _peel_order(case.bonds) is None:
            why.append("the bonds contain a cycle (only a forest of bonds can be peeled off per-atom forces; "
                       "[output] pairs = \"none\" records none)")
    if why:
        fail(case, "lammps", "not generated for an assembly: " + "; ".join(why))


def _peel_order(bonds):
    """The bonds in an order where each is the last bond of one of its atoms (the leaf), or None if a cycle."""
    adj = {}
    for a, b in bonds:
        adj.setdefault(a, set()).add(b)
        adj.setdefault(b, set()).add(a)
    order = []
    leaves = sorted(i for i, s in adj.items() if len(s) == 1)
    while leaves:
        i = leaves.pop(0)
        if len(adj[i]) != 1:
            continue
        j = next(iter(adj[i]))
        order.append((i, j))
        adj[i].discard(j)
        adj[j].discard(i)
        if len(adj[j]) == 1:
            leaves.append(j)
            leaves.sort()
    if any(adj[i] for i in adj):
        return None
    return order


def lammps_input(case):
    p = case.params
    bpm = case.law == "lammps_bpm_rotational"
    R = max(q["radius"] for q in case.particles)
    big = max(abs(x) for q in case.particles for x in q["position"]) + 20 * R
    h = 5.0 if big < 4.0 else math.ceil(2 * big)
    if case.periodic is not None:
        # a cell [0, size) periodic on all three axes; the dumps write unwrapped positions (image flags)
        bounds = "p p p"
        region = "region box block 0 %s 0 %s 0 %s\n" % tuple(g17(x) for x in case.periodic)
    else:
        bounds = "f f f"
        region = "region box block %s %s %s %s %s %s\n" % ((g17(-h), g17(h)) * 3)
    L = []
    a = L.append
    if bpm:
        a("units lj\natom_style bpm/sphere\nboundary %s\nnewton on off\ncomm_modify vel yes\natom_modify map array\n"
          % bounds)
        a(region)
        deg = {}
        for b in case.bonds:
            for i in b:
                deg[i] = deg.get(i, 0) + 1
        most = max(deg.values()) if deg else 0
        # room for create_bonds: a lattice's 6 bonds and 24 specials; a specimen's grain may have a dozen bonds
        a("create_box 1 box bond/types 1 extra/bond/per/atom %d extra/special/per/atom %d\n"
          % ((6, 24) if most <= 6 else (most, 400)))
    else:
        a("units lj\natom_style sphere\nboundary %s\nnewton on\ncomm_modify vel yes\natom_modify map array\n" % bounds)
        a(region + "create_box 1 box\n")
    for q in case.particles:
        a("create_atoms 1 single %s %s %s\n" % tuple(g17(c) for c in q["position"]))
    for i, q in enumerate(case.particles):
        a("set atom %d diameter %s\n" % (i + 1, g17(2 * q["radius"])))
    for i, q in enumerate(case.particles):
        # bondlab's arithmetic for a sphere's mass (model.rs: density * 4 / 3 * pi * R^3, R^3 = (R R) R), so that
        # the replay's masses are LAMMPS's to the bit
        r = q["radius"]
        mass = DRIVEN_MASS if q["motion"] == "driven" else q["density"] * 4.0 / 3.0 * math.pi * (r * r * r)
        a("set atom %d mass %s\n" % (i + 1, g17(mass)))
    a("neighbor 0.5 bin\nneigh_modify every 1 delay 0 check no\n")
    if bpm:
        if p["contact_hooke_stiffness"] is None:
            a("pair_style zero %s\npair_coeff * *\n" % g17(4 * R))
        else:
            # a contact between unbonded grains and once a bond broke (special_bonds lj 0: none while bonded)
            a("pair_style granular\npair_coeff * * hooke %s 0.0 tangential linear_nohistory 0.0 0.0 damping velocity\n"
              % g17(p["contact_hooke_stiffness"]))
        a("bond_style zero\nbond_coeff 1\n")
        # the special list once, by the special_bonds line below, not after each bond (a specimen of 5,000
        # bonds spent minutes rebuilding it)
        for (i, j) in case.bonds:
            a("create_bonds single/bond 1 %d %d special no\n" % (i + 1, j + 1))
        a("special_bonds lj 0 1 1 coul 1 1 1\n")
        # a specimen stores each break (step, tags) in fix store/local, dumped at every step (dump.breaks)
        a("bond_style bpm/rotational smooth %s normalize %s%s\n" % ("yes" if p["smooth"] else "no",
                                                                    "yes" if p["normalize"] else "no",
                                                                    " store/local brk 1 time id1 id2"
                                                                    if case.selective else ""))
        a("bond_coeff 1 %s\n" % " ".join(g17(p[k]) for k in ("kr", "ks", "kt", "kb", "fcr", "fcs", "tct", "tcb",
                                                               "gamma_n", "gamma_s", "gamma_r", "gamma_t")))
        a("fix 1 all nve/bpm/sphere\ntimestep %s\n" % g17(case.dt))
        a("thermo 0\nthermo_modify lost ignore lost/bond ignore\n")
        a("compute nb all nbond/atom\ncompute q all property/atom quatw quati quatj quatk\n")
        if case.selective:
            # a specimen: the atoms at the recorded steps and the step after each (two dumps), and at every step
            # the curve's atoms and the number of intact bonds (half the sum of nbond/atom)
            every, last = case.every, case.nsteps
            a("dump d all custom %d dump.atoms id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_nb "
              "c_q[1] c_q[2] c_q[3] c_q[4]\n"
              "dump_modify d format float %%.17g sort id\n" % every)
            a("variable after equal stride(1,%d,%d)\n" % (last, every))
            a("dump d1 all custom 1 dump.after id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_nb "
              "c_q[1] c_q[2] c_q[3] c_q[4]\n"
              "dump_modify d1 format float %.17g sort id every v_after\n")
            a("dump db all local 1 dump.breaks f_brk[1] f_brk[2] f_brk[3]\n")
            if case.curve is not None:
                a("group curve id %s\n" % " ".join(str(i + 1) for i in case.curve))
                a("dump dc curve custom 1 dump.curve id fx fy fz\ndump_modify dc format float %.17g sort id\n")
                a("compute nbsum all reduce sum c_nb\nvariable intact equal c_nbsum/2\n"
                  "fix fc all ave/time 1 1 1 v_intact file curve.intact format \" %.17g\"\n")
        else:
            a("dump d all custom 1 dump.atoms id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_nb "
              "c_q[1] c_q[2] c_q[3] c_q[4]\n"
              "dump_modify d format float %.17g sort id\n")
    else:
        import gen_lammps
        if case.law in caseio.CLASSIC_STYLES:
            a("pair_style %s %s\npair_coeff * *\n" % (caseio.CLASSIC_STYLES[case.law],
                                                      " ".join(classic_args(p).split(","))))
        else:
            two = copy.copy(case)          # the coefficients only: translate reads two particles, which it gets
            two.particles = case.particles[:2]
            a("pair_style granular\npair_coeff * * %s\n" % gen_lammps.coeff_string(translate(two)))
        a("fix 1 all nve/sphere\ntimestep %s\nthermo 0\n" % g17(case.dt))
        a("dump d all custom 1 dump.atoms id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz\n"
          "dump_modify d format float %.17g sort id\n")
        a("compute pl all pair/local dist fx fy fz p1 p2 p3 cutoff radius\n")
        a("compute pp all property/local patom1 patom2 cutoff radius\n")
        a("dump d2 all local 1 dump.pairs c_pp[1] c_pp[2] c_pl[1] c_pl[2] c_pl[3] c_pl[4] c_pl[5] c_pl[6] c_pl[7]\n"
          "dump_modify d2 format float %.17g\n")
    for k, ph in enumerate(case.phases):
        for i, q in enumerate(case.particles):
            if q["motion"] == "driven":
                v, w = ph["velocity"][i], ph["angular_velocity"][i]
            elif k == 0:
                v, w = q["velocity"], q["angular_velocity"]
            else:
                continue
            if k > 0 or any(v) or any(w) or q["motion"] == "driven":
                a("set atom %d vx %s vy %s vz %s omega %s %s %s\n" % ((i + 1,) + tuple(g17(c) for c in list(v) + list(w))))
        a("run %d\n" % ph["steps"])
    text = "".join(L)
    if case.periodic is not None:
        text = text.replace(" id x y z vx ", " id xu yu zu vx ")     # unwrapped, as bondlab writes positions
    return text


def lammps_generate(case, outdir):
    lammps_check(case)
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, case.name + ".in")
    with open(path, "w") as fh:
        fh.write(assembly.header(case, "#", "LD_LIBRARY_PATH=%s/lib %s/bin/lmp -in %s -screen none -log log.lammps "
                         "-nocite" % (common.LMP_PREFIX, common.LMP_PREFIX, os.path.basename(path)))
                 + lammps_input(case))
    return [path]


def lammps_run(case, workdir, cmd, env):
    lammps_generate(case, workdir)
    bpm = case.law == "lammps_bpm_rotational"
    common.run_peer(case, "lammps", cmd, workdir, env=env, expect=["dump.atoms"] + ([] if bpm else ["dump.pairs"]))
    atoms = dump.rows(os.path.join(workdir, "dump.atoms"))
    pairs = None if bpm else dump.rows(os.path.join(workdir, "dump.pairs"))
    out = {"atoms": atoms, "pairs": pairs}
    if case.selective:
        if not bpm:
            fail(case, "lammps", "[output] particles, pairs and curve are generated for bpm/rotational only")
        for k, v in dump.rows(os.path.join(workdir, "dump.after")).items():
            atoms.setdefault(k, v)
        # every break: (step, id_a, id_b), ids from 0, a < b, sorted (fix store/local's time id1 id2)
        breaks = []
        for k, rows in dump.rows(os.path.join(workdir, "dump.breaks")).items():
            for r in rows:
                if int(r[0]) != k:
                    fail(case, "lammps", "dump.breaks: a break stored at step %d is dumped at step %d" % (r[0], k))
                a, b = int(r[1]) - 1, int(r[2]) - 1
                breaks.append([k, min(a, b), max(a, b)])
        out["breaks"] = sorted(breaks)
        if case.curve is not None:
            grip = dump.rows(os.path.join(workdir, "dump.curve"))
            intact = {}
            with open(os.path.join(workdir, "curve.intact")) as fh:
                for line in fh:
                    if line.strip() and not line.startswith("#"):
                        k, v = line.split()
                        intact.setdefault(int(k), float(v))
            if any(k not in grip or k not in intact for k in range(case.nsteps + 1)):
                fail(case, "lammps", "dump.curve or curve.intact lacks steps of 0..%d" % case.nsteps)
            rows = []
            for k in range(case.nsteps + 1):
                f = [0.0, 0.0, 0.0]
                for r in grip[k]:
                    f = [f[0] + r[1], f[1] + r[2], f[2] + r[3]]
                rows.append([k] + f + [intact[k]])
            out["curve"] = rows
    n = len(case.particles)
    missing = [s for s in case.peer_steps() if s not in atoms or len(atoms[s]) != n
               or (pairs is not None and s not in pairs)]
    if missing:
        fail(case, "lammps", "the dumps lack %d of steps 0..%d (first %d)" % (len(missing), case.nsteps, missing[0]))
    return out


def lammps_steps(case, raw):
    bpm = case.law == "lammps_bpm_rotational"
    radii = [q["radius"] for q in case.particles]
    n = len(case.particles)
    order = _peel_order(case.bonds) if bpm else None
    nbonds = {}
    for a, b in case.bonds:
        nbonds[a] = nbonds.get(a, 0) + 1
        nbonds[b] = nbonds.get(b, 0) + 1
    steps = []
    problems = []
    peel = bpm and case.output_pairs != "none"
    classic = case.law in caseio.CLASSIC_STYLES
    for k in case.peer_steps():
        p = []
        nb = []
        for i, r in enumerate(raw["atoms"][k]):   # id x y z vx vy vz omegax.. fx.. tqx.. [c_nb]
            assert int(r[0]) == i + 1
            p.append({"x": r[1:4], "v": r[4:7], "w": r[7:10], "f": r[10:13], "t": r[13:16]})
            if bpm:
                nb.append(int(r[16]))
                p[-1]["q"] = r[17:21]
        pairs = {}
        if bpm and not peel:
            pass                       # a specimen records no pairs (and its bonds may break)
        elif bpm:
            if any(nb[i] != nbonds.get(i, 0) for i in range(n)):
                problems.append("step %d: a bond broke (nbond/atom %s); the peeling assumes every bond intact" % (k, nb))
            rest_f = [list(q["f"]) for q in p]
            rest_t = [list(q["t"]) for q in p]
            for leaf, other in order:
                a, b = min(leaf, other), max(leaf, other)
                r_ab = sub(p[a]["x"], assembly.image(case, p[a]["x"], p[b]["x"]))   # r = x_a - x_b (from 2 to 1)
                if leaf == b:
                    Fb, Tb = rest_f[b], rest_t[b]
                    Ta = sub(cross(r_ab, Fb), Tb)
                    rest_f[a] = add(rest_f[a], Fb)              # take the bond's -F_b off a
                    rest_t[a] = sub(rest_t[a], Ta)
                else:
                    Fa, Ta = rest_f[a], rest_t[a]
                    Fb = mul(Fa, -1.0)
                    Tb = sub(cross(r_ab, Fb), Ta)
                    rest_f[b] = sub(rest_f[b], Fb)
                    rest_t[b] = sub(rest_t[b], Tb)
                rest_f[leaf], rest_t[leaf] = ZERO, ZERO
                M = sub(Tb, cross(mul(r_ab, 0.5), Fb))          # pure moment on b: tq_b - (r/2) x F_b
                pairs[(a, b)] = {"F": Fb, "M": M, "intact": True, "touching": True, "Ta": Ta, "Tb": Tb}
            for (a, b), d in pairs.items():
                xa = p[a]["x"]
                xb = assembly.image(case, xa, p[b]["x"])
                rr = norm(sub(xb, xa))
                d["touching"] = rr < radii[a] + radii[b]
        else:
            for r in raw["pairs"][k]:      # patom1 patom2 dist fx fy fz (normal, on i) p1 p2 p3 (tangential, on i)
                ti, tj = int(r[0]) - 1, int(r[1]) - 1
                key = (min(ti, tj), max(ti, tj))
                Fi = add(r[3:6], r[6:9])
                F = Fi if ti == key[1] else mul(Fi, -1.0)
                if key in pairs:
                    problems.append("step %d: pair %s listed twice" % (k, key))
                M = ZERO
                if classic:
                    # the classic torque on b is -R_b n x F_b (full radius, n from a to b): less the lever arm
                    # of bondlab's contact point, -(R_b - delta/2) n x F_b, it is the pure moment -(delta/2) n x F_b
                    xa = p[key[0]]["x"]
                    d = sub(assembly.image(case, xa, p[key[1]]["x"]), xa)
                    rr = norm(d)
                    delta = radii[key[0]] + radii[key[1]] - rr
                    M = mul(cross(mul(d, 1.0 / rr), F), -0.5 * delta)
                pairs[key] = {"F": F, "M": M, "intact": None, "touching": True}
            for a in range(n):
                xa = p[a]["x"]
                for b in range(a + 1, n):
                    xb = assembly.image(case, xa, p[b]["x"])
                    dx = [xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]]
                    rs = radii[a] + radii[b]
                    touch = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2] < rs * rs
                    if touch != ((a, b) in pairs):
                        problems.append("step %d: pair (%d, %d) touching %s but %s in pair/local"
                                        % (k, a, b, touch, "listed" if (a, b) in pairs else "not"))
        steps.append(AStep(k, p, pairs))
    if problems:
        fail(case, "lammps", "; ".join(problems[:5]))
    return steps


def _qmul(a, b):
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]]


def _qrot_t(q, v):
    """R(q)^T v = R(conj q) v."""
    c = [q[0], -q[1], -q[2], -q[3]]
    t = _qmul(_qmul(c, [0.0] + list(v)), q)
    return t[1:]


def bpm_angles(case, steps):
    """How close the bonds' angles come to the acos trap (docs/peers/lammps.md, section 7), measured here
    with atan2 (not LAMMPS's formulas: a diagnostic): gamma, the angle between r0 and the bond vector in
    atom 2's frame, and theta + psi, the rotation angle of conj(q2) q1. Per angle: the largest, the smallest
    above 1e-6, and the number of (bond, step) values between 1e-6 and 1e-3 rad."""
    r0 = {}
    stats = {"gamma": [0.0, math.inf, 0, 0], "relative_rotation": [0.0, math.inf, 0, 0]}
    for s in steps:
        for (a, b) in case.bonds:
            r = sub(s.p[a]["x"], assembly.image(case, s.p[a]["x"], s.p[b]["x"]))
            if s.step == 0:
                r0[(a, b)] = r
            rb = _qrot_t(s.p[b]["q"], r)
            c = cross(r0[(a, b)], rb)
            gam = math.atan2(norm(c), dot(r0[(a, b)], rb))
            qr = _qmul([s.p[b]["q"][0], -s.p[b]["q"][1], -s.p[b]["q"][2], -s.p[b]["q"][3]], s.p[a]["q"])
            rot = 2 * math.atan2(norm(qr[1:]), abs(qr[0]))
            for name, v in (("gamma", gam), ("relative_rotation", rot)):
                st = stats[name]
                st[0] = max(st[0], v)
                if v > 1e-6:
                    st[1] = min(st[1], v)
                if 1e-6 < v < 1e-3:
                    st[2] += 1
                if 0 < v <= 1e-6:
                    st[3] += 1
    n = len(steps) * len(case.bonds)
    return {k: {"max": v[0], "min_active": v[1] if v[1] != math.inf else None, "values_1e-6_to_1e-3": v[2],
                "values_0_to_1e-6": v[3], "values": n} for k, v in stats.items()}


def lammps_torques(case):
    if case.law != "lammps_bpm_rotational":
        return None

    def t(s, i):
        acc = [0.0, 0.0, 0.0]
        for (a, b), d in s.pairs.items():
            if i == a:
                acc = add(acc, d["Ta"])
            elif i == b:
                acc = add(acc, d["Tb"])
        return acc
    return t


ASSEMBLY_NOTES = assembly.COMMON_NOTES + [
        "pair granular: fx..fz = pair/local's (fx, fy, fz) + (p1, p2, p3), the normal and tangential force on "
        "atom i from single() at dump time, negated when i is id_a; equal to the applied force because an "
        "assembly case has no damping (normal_damping = tangential_damping = 0) and no rolling or twisting; "
        "mx..mz = 0.",
        "classic gran/hooke/history (and the other classic styles): fx..fz as pair granular's (single() gives "
        "fforce = ccel and svector = the tangential force on i); mx..mz = -(delta/2) n x F_b, the pure moment on b: "
        "the classic torque on b, -R_b n x F_b with the full radius (n from a to b), less the lever-arm torque of "
        "bondlab's contact point, -(R_b - delta/2) n x F_b.",
        "bpm/rotational: the bond forces F_b and torques T_b are peeled off the per-atom forces and torques "
        "(the bonds form a forest and nothing else acts: pair_style zero): a leaf atom's force and torque are "
        "its only bond's; the partner gets -F_b and r x F_b - T_b (r = x_a - x_b). mx..mz = T_b - (r/2) x F_b "
        "(the twisting and bending torques, as in two-particle cases).",
        "Driven atoms have mass 1e23 (their zero velocity components carry ~1e-27 from the kicks).",
]


class Lammps(PeerAdapter):
    name = PEER
    integrator = "velocity_verlet"
    mirror_name = "scripts/peers/lammps/ref_bpm.py | ref_gran.py"
    mirror_bound = 0.0          # the notes promise the mirrors bit for bit
    notes = NOTES
    assembly_notes = ASSEMBLY_NOTES

    def version(self):
        return version()

    def pair_generate(self, case, outdir):
        return generate(case, outdir)

    def pair_run(self, case, workdir):
        return run(case, workdir)

    def pair_steps(self, case, header, raw):
        return steps(case, header, raw)

    def mirror(self, case, header, raw):
        return mirror(case, raw)

    def mirror_diagnostics(self, case, crow, mirror_raw):
        """bpm/rotational: how close the bond's angles come to the acos trap, up to the step before the break."""
        if case.law != "lammps_bpm_rotational":
            return {}
        first = diagnostics.first_break(crow)
        last = (first - 1) if first is not None else case.nsteps
        return {"bpm_angles": diagnostics.bpm_angles(mirror_raw, last)}

    def assembly_generate(self, case, outdir):
        return lammps_generate(case, outdir)

    def assembly_run(self, case, workdir):
        return None, lammps_run(case, workdir, command(case), _env()), command(case)

    def assembly_steps(self, case, raw):
        return lammps_steps(case, raw)

    def assembly_torques(self, case):
        return lammps_torques(case)

    def balance_skipped(self, case):
        if case.law == "lammps_bpm_rotational" and case.output_pairs == "none":
            return ("bpm/rotational with [output] pairs = \"none\": no per-bond forces (the bonds are not a forest and "
                    "may break, so they cannot be peeled off the per-atom forces)")
        return None

    def assembly_diagnostics(self, case, steps):
        if case.law != "lammps_bpm_rotational":
            return {}
        return {"bpm_angles": bpm_angles(case, steps),
                "bpm_angles_note": ("free atoms start from rest, so the angles of the interior bonds grow from 0 "
                                    "through 1e-6..1e-3 rad, the acos trap of docs/peers/lammps.md section 7, "
                                    "which an assembly cannot avoid (two-particle cases must); measured here with "
                                    "atan2 as a diagnostic, not a failure")}


ADAPTER = Lammps()
