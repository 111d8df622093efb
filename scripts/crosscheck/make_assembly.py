#!/usr/bin/env python3
"""Write the assembly case files (fixtures/cases/*_pile.toml, *_cluster_impact.toml, *_chain_bending.toml, ...).

    python3 scripts/crosscheck/make_assembly.py [--check]

Deterministic: the offsets and radius spreads come from random.Random(seed) with the seed named in each
file's header. The committed .toml files are the source of truth (their sha256 is in the references);
this script is how they were made, and `--check` verifies that it still makes them byte for byte.
"""
import math
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CASES = os.path.join(ROOT, "fixtures", "cases")

R0 = 0.005          # m: the nominal radius of every assembly
RHO = 2500.0        # kg/m^3


def r17(x):
    return repr(float(x))


def vec(v):
    return "[%s]" % ", ".join(r17(c) for c in v)


def floor(nx, spacing, z=0.0):
    """nx x nx driven spheres of radius R0 centred on the z axis."""
    off = (nx - 1) * spacing / 2
    return [{"r": R0, "x": [i * spacing - off, j * spacing - off, z], "motion": "driven"}
            for j in range(nx) for i in range(nx)]


def rest_on(placed, x, y, r, gap):
    """The lowest z at which a sphere of radius r at (x, y) clears every placed sphere by gap."""
    z = -math.inf
    for q in placed:
        h2 = (x - q["x"][0]) ** 2 + (y - q["x"][1]) ** 2
        d = r + q["r"] + gap
        if h2 < d * d:
            z = max(z, q["x"][2] + math.sqrt(d * d - h2))
    return z


def min_gap(parts):
    g = math.inf
    for i in range(len(parts)):
        for j in range(i + 1, len(parts)):
            a, b = parts[i], parts[j]
            d = math.sqrt(sum((a["x"][k] - b["x"][k]) ** 2 for k in range(3)))
            g = min(g, d - a["r"] - b["r"])
    return g


def pile(seed):
    """A 4 x 4 driven floor (spacing 2.1 R0: no floor contacts, deep hollows) and 16 free spheres: a
    3 x 3 / 2 x 2 / 1 pyramid over the hollows (each layer at spacing 2.1 R0, radii R0 (1 - U[0, 0.03]),
    lateral offsets up to 0.03 R0, so that spheres of one layer never touch), then two spheres on top
    (offsets up to 0.4 R0); each is lowered until it clears everything below it by 10 um."""
    rnd = random.Random(seed)
    s = 2.1 * R0
    parts = floor(4, s)
    gap = 1e-5
    for n in (3, 2, 1):
        off = (n - 1) * s / 2
        for j in range(n):
            for i in range(n):
                r = R0 * (1 - rnd.uniform(0.0, 0.03))
                x = i * s - off + rnd.uniform(-0.03, 0.03) * R0
                y = j * s - off + rnd.uniform(-0.03, 0.03) * R0
                parts.append({"r": r, "x": [x, y, rest_on(parts, x, y, r, gap)], "motion": "free"})
    for k in range(2):
        r = R0 * (1 - rnd.uniform(0.0, 0.03))
        x = (0.4 if k == 0 else -0.3) * R0 + rnd.uniform(-0.05, 0.05) * R0
        y = (-0.25 if k == 0 else 0.35) * R0 + rnd.uniform(-0.05, 0.05) * R0
        parts.append({"r": r, "x": [x, y, rest_on(parts, x, y, r, gap)], "motion": "free"})
    assert min_gap(parts) > 0.9 * gap
    return parts


def cluster(seed, n, nplate, V, W, S, centre_xy, gap):
    """An n x n x n cubic cluster of free spheres at spacing 2 R0, radii R0 (1 + U[0, 5e-4]) (so lattice
    neighbours overlap by 0..1e-3 R0), its lowest layer `gap` above an nplate x nplate driven plate (spacing
    2.002 R0) at z = 0. Velocities v = V + W x (x - c) (a slow turn of the whole cluster), spins S."""
    rnd = random.Random(seed)
    parts = floor(nplate, 2.002 * R0)
    off = (n - 1) * R0
    zc = 2 * R0 + gap + off + R0 * 0.0
    c = [centre_xy[0], centre_xy[1], zc]
    free = []
    for k in range(n):
        for j in range(n):
            for i in range(n):
                x = [c[0] + 2 * R0 * i - off, c[1] + 2 * R0 * j - off, c[2] + 2 * R0 * k - off]
                r = R0 * (1 + rnd.uniform(0.0, 5e-4))
                d = [x[a] - c[a] for a in range(3)]
                v = [V[0] + W[1] * d[2] - W[2] * d[1], V[1] + W[2] * d[0] - W[0] * d[2],
                     V[2] + W[0] * d[1] - W[1] * d[0]]
                free.append({"r": r, "x": x, "motion": "free", "v": v, "w": list(S)})
    g = min(math.sqrt(sum((a["x"][t] - b["x"][t]) ** 2 for t in range(3))) - a["r"] - b["r"]
            for a in parts for b in free)
    assert g > 0.5 * gap, g
    return parts + free


def chain(n):
    """n spheres of radius R0 on the -z axis, ids 0.. downwards, 2 R0 (1 - 1e-4) apart (bonded in a slight
    compression), bonds (i, i + 1)."""
    d = 2 * R0 * (1 - 1e-4)
    return [{"r": R0, "x": [0.0, 0.0, -i * d], "motion": "driven" if i in (0, 1, n - 1) else "free"}
            for i in range(n)]


def lattice(n, seed):
    """An n x n x n simple cubic lattice at spacing 2 R0 of spheres of radius R0 (1 + U[0, 2e-3]) (bonds start
    compressed by 0..20 um), ids x fastest, then y, then z (bottom layer first); bonds between lattice
    neighbours."""
    rnd = random.Random(seed)
    d = 2 * R0
    off = (n - 1) * d / 2
    parts, bonds = [], []
    idx = lambda i, j, k: i + n * (j + n * k)
    for k in range(n):
        for j in range(n):
            for i in range(n):
                parts.append({"r": R0 * (1 + rnd.uniform(0.0, 2e-3)), "x": [i * d - off, j * d - off, k * d],
                              "motion": "driven" if k in (0, n - 1) else "free"})
    for k in range(n):
        for j in range(n):
            for i in range(n):
                for di, dj, dk in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
                    if i + di < n and j + dj < n and k + dk < n:
                        bonds.append((idx(i, j, k), idx(i + di, j + dj, k + dk)))
    return parts, sorted(bonds)


def gapped_grid(seed, sx, sy):
    """A 3 x 3 x 3 grid of spheres of radius R0 (1 + U[0, 2e-3]) (random.Random(seed)), ids x fastest, then y,
    then z: spacing sx 2 R0 along x, sy 2 R0 along y, 2 R0 along z (so that z neighbours overlap by 0..20 um);
    the bottom layer driven, the middle free, the top driven."""
    rnd = random.Random(seed)
    parts = []
    for k in range(3):
        for j in range(3):
            for i in range(3):
                parts.append({"r": R0 * (1 + rnd.uniform(0.0, 2e-3)),
                              "x": [(i - 1) * sx * 2 * R0, (j - 1) * sy * 2 * R0, k * 2 * R0],
                              "motion": "driven" if k in (0, 2) else "free"})
    return parts


def ratios(parts):
    """d / (R_a + R_b) of every pair, sorted."""
    out = []
    for a in range(len(parts)):
        for b in range(a + 1, len(parts)):
            p, q = parts[a], parts[b]
            d = math.sqrt(sum((q["x"][k] - p["x"][k]) ** 2 for k in range(3)))
            out.append(d / (p["r"] + q["r"]))
    return sorted(out)


def particles_toml(parts):
    out = []
    for i, q in enumerate(parts):
        out.append("[[particle]]              # id %d" % i)
        out.append("radius = %s" % r17(q["r"]))
        out.append("position = %s" % vec(q["x"]))
        out.append("density = %s" % r17(RHO))
        out.append('motion = "%s"' % q["motion"])
        if q.get("v") is not None:
            out.append("velocity = %s" % vec(q["v"]))
        if q.get("w") is not None:
            out.append("angular_velocity = %s" % vec(q["w"]))
        out.append("")
    return "\n".join(out)


def comment(text):
    return "\n".join(("# " + line).rstrip() for line in text.strip("\n").split("\n")) + "\n"


MADE = "Made by scripts/crosscheck/make_assembly.py (%s); the file is the source of truth."


def case_file(header, desc, law, peer, sim, parts, bonds, lawtext, phases, every, expect=True, factor=None):
    L = [comment(header), "[case]", 'description = "%s"' % desc, 'law = "%s"' % law, 'peers = ["%s"]' % peer, "",
         "[simulation]"]
    L += ["%s = %s" % (k, v) for k, v in sim]
    L += ["", particles_toml(parts)]
    if factor is not None:
        L += ["[bonds]", "detection_factor = %s   # YADE's interactionDetectionFactor at iteration 0" % r17(factor), ""]
    elif bonds:
        L += ["[bonds]", "pairs = [%s]" % ", ".join("[%d, %d]" % b for b in bonds), ""]
    L += ["[law]", lawtext.strip("\n"), ""]
    for ph in phases:
        L.append("[[phase]]" + ("                 # " + ph["comment"] if ph.get("comment") else ""))
        L.append("steps = %d" % ph["steps"])
        for key in ("velocity", "angular_velocity"):
            if ph.get(key):
                L.append("%s = { %s }" % (key, ", ".join("%d = %s" % (i, vec(v)) for i, v in sorted(ph[key].items()))))
        L.append("")
    L += ["[output]", "every = %d" % every, ""]
    if expect:
        L += ["[expect]", "breaks = []             # no bond may break", ""]
    return "\n".join(L)


def all_cases():
    out = {}
    # ---------------------------------------------------------------- piles
    parts = pile(7)
    nfree = sum(1 for q in parts if q["motion"] == "free")
    geom = """Geometry: a 4 x 4 floor of driven spheres (ids 0-15, R = 5 mm, spacing 2.1 R: the floor spheres do
not touch each other), held still (no [[phase]] velocity: zero), and %d free spheres (ids 16-%d, radii
R (1 - U[0, 0.03]), density 2500) stacked loosely on it: a 3 x 3, 2 x 2, 1 pyramid over the hollows
(spacing 2.1 R, lateral offsets up to 0.03 R) and two spheres on top (offsets up to 0.4 R), from
random.Random(7), each lowered until it clears everything below it by 10 um. Gravity -9.81 z: the
stack falls the 10 um, collides and settles into itself.""" % (nfree, len(parts) - 1)
    out["liggghts_hooke_pile"] = case_file(
        MADE % "pile, seed 7" + """

LIGGGHTS hooke, an assembly: a loose stack settling under gravity on a held floor.

""" + geom + """

Restitution is 1 (no damping) on purpose: an assembly's pair forces come from compute pair/gran/local,
which LIGGGHTS re-evaluates at dump time with the end-of-step velocities; only without velocity-dependent
terms are they the applied forces (scripts/crosscheck/assembly.py refuses anything else). Energy leaves
through Coulomb sliding only, so the stack keeps jostling: the first contacts form at about step 90, up to
38 at once (around 30 from step 2500; 12 at the last step), 0.01 to 0.1 m/s left in the pyramid at the end
and the two top spheres rolling off it. sjkr and rolling off. kn (hooke, V_c 1 m/s) is about 2e4 N/m: a collision lasts about 28 steps of 2e-5 s.
Exercises: many simultaneous hooke contacts with history (stick and slip), contacts made and lost, a
neighbour list of 32 atoms with a 2 mm skin, gravity on the free atoms (fix gravity), fix move atoms
held still, velocity Verlet (nve/sphere) for the free ones.""",
        "liggghts_hooke assembly: 16 free spheres stacked loosely on a held 4x4 floor, settling under gravity (elastic, frictional)",
        "liggghts_hooke", "liggghts", [("dt", "2.0e-5"), ("gravity", "[0.0, 0.0, -9.81]")], parts, [],
        """young = 5.0e7   # Pa
poisson = 0.3
restitution = 1.0   # no damping: the recomputed pair forces are the applied ones
friction = 0.5
characteristic_velocity = 1.0   # m/s (hooke's kn)
neighbor_skin = 0.002   # m""",
        [{"steps": 3000, "comment": "the floor held, the stack settles"}], 50, expect=False)
    out["yade_frict_pile"] = case_file(
        MADE % "pile, seed 7" + """

YADE frict (Cundall-Strack), an assembly: the same loose stack as liggghts_hooke_pile settling under
gravity on a held floor.

""" + geom + """

kn = 2 E R1 R2 / (R1 + R2), about 5e4 N/m (E = 1e7 Pa), ks = 0.3 kn, friction angle 0.5 rad. YADE's
NewtonIntegrator damping is set explicitly: local_damping = 0.3 (it acts on the free spheres only, on
gravity too: damp_gravity true). The first contacts form at about step 200; by step 3000 the pyramid is
nearly at rest (speeds below 2 mm/s, 33 contacts, up to 35 on the way) while the two top spheres, slower
to fall under the damping, still roll down its side at 0.03 to 0.05 m/s. dt = 1e-5 s (a collision lasts
about 36 steps). Exercises: many simultaneous frictional contacts, interactions made and
erased, leap-frog with local damping and gravity, the fixed (driven) floor.""",
        "yade_frict assembly: 16 free spheres stacked loosely on a held 4x4 floor, settling under gravity with local damping 0.3",
        "yade_frict", "yade", [("dt", "1.0e-5"), ("gravity", "[0.0, 0.0, -9.81]"), ("local_damping", "0.3")],
        parts, [], """young = 1.0e7   # Pa: kn = 2 E R1 R2 / (R1 + R2)
poisson = 0.3   # YADE's ks/kn
friction_angle = 0.5   # rad""",
        [{"steps": 3000, "comment": "the floor held, the stack settles"}], 50, expect=False)

    # ---------------------------------------------------------------- cluster impacts
    V, W, S = [0.05, -0.02, -0.5], [0.0, 3.0, 1.0], [0.0, 40.0, 15.0]
    parts = cluster(11, 3, 4, V, W, S, [0.3 * R0, -0.2 * R0], 2e-4)
    out["liggghts_hertz_cluster_impact"] = case_file(
        MADE % "cluster, seed 11" + """

LIGGGHTS hertz, an assembly: a compact free cluster flies into a held plate, with spin.

Geometry: a 4 x 4 plate of driven spheres (ids 0-15, R = 5 mm, spacing 2.002 R, z = 0) held still, and a
3 x 3 x 3 cubic cluster of free spheres (ids 16-42) at spacing 2 R = 10 mm with radii R (1 + U[0, 5e-4])
(random.Random(11)), so that lattice neighbours overlap by 0 to 5 um; its centre is offset (1.5, -1) mm
from the plate's axis and its lowest layer 0.2 mm above the plate. Velocities v = V + W x (x - c), with
V = (0.05, -0.02, -0.5) m/s and a slow turn W = (0, 3, 1) rad/s of the whole cluster; every sphere spins
at w = (0, 40, 15) rad/s (so neighbours slide on each other). Its initial overlaps and the spins push
the cluster apart as it flies (no cohesion holds it: 54 contacts at step 0, a few left by step 200); its
lowest spheres come down over the plate's hollows and first touch the plate at about step 320; up to 9
plate contacts and some 40 cluster contacts during the impact, then the rebound (a straggler touches
the plate again near the end).

Restitution is 1 (no damping), for the reason given in liggghts_hooke_pile (the recomputed pair forces
are the applied ones only without velocity-dependent terms); friction 0.4. dt = 1e-5 s (a hertz impact
at 0.5 m/s lasts about 60 steps). Exercises: hertz with history on many contacts at once, free-free and
free-driven pairs, spinning free atoms (nve/sphere), contacts made and lost.""",
        "liggghts_hertz assembly: a spinning 3x3x3 free cluster hits a held 4x4 plate obliquely and rebounds (elastic, frictional)",
        "liggghts_hertz", "liggghts", [("dt", "1.0e-5")], parts, [],
        """young = 5.0e7   # Pa
poisson = 0.3
restitution = 1.0   # no damping: the recomputed pair forces are the applied ones
friction = 0.4
neighbor_skin = 0.002   # m""",
        [{"steps": 1000, "comment": "flight, impact, rebound"}], 10, expect=False)
    V, W, S = [0.04, 0.03, -0.5], [2.0, -4.0, 0.0], [20.0, -40.0, 0.0]
    parts = cluster(13, 2, 3, V, W, S, [-0.25 * R0, 0.35 * R0], 2e-4)
    out["lammps_hertz_mindlin_cluster_impact"] = case_file(
        MADE % "cluster, seed 13" + """

LAMMPS pair granular hertz/material + mindlin, an assembly: a compact free cluster flies into a held
plate, with spin.

Geometry: a 3 x 3 plate of driven atoms (ids 0-8, R = 5 mm, spacing 2.002 R, z = 0; mass 1e23, velocities
set to zero) and a 2 x 2 x 2 cubic cluster of free atoms (ids 9-16) at spacing 2 R with radii
R (1 + U[0, 5e-4]) (random.Random(13)): lattice neighbours overlap by 0 to 5 um. Its centre is offset
(-1.25, 1.75) mm from the plate's axis, its lowest layer 0.2 mm above the plate. Velocities
v = V + W x (x - c), V = (0.04, 0.03, -0.5) m/s, a slow turn W = (2, -4, 0) rad/s of the whole cluster,
and every atom spins at w = (20, -40, 0) rad/s. Its initial overlaps push the cluster apart as it flies
(12 contacts at step 0, none by step 120); it first touches the plate at about step 300, hits it
obliquely (up to 4 plate contacts and 12 in the cluster) and has rebounded by step 470.

No damping (damping velocity with normal_damping = 0, tangential damping 0): an assembly's pair forces
come from compute pair/local (pair granular's single()) at dump time, which sees the end-of-step
velocities; only undamped forces are the applied ones (scripts/crosscheck/assembly.py refuses others).
No rolling or twisting (no per-pair torque output). mindlin with k_t NULL = 8 G*, friction 0.4.
Exercises: hertz/material + mindlin history on many contacts, free-free and free-driven pairs, spinning
free atoms (nve/sphere), contacts made and lost.""",
        "lammps_granular assembly: a spinning 2x2x2 free cluster hits a held 3x3 plate obliquely and rebounds (hertz/material + mindlin, undamped)",
        "lammps_granular", "lammps", [("dt", "1.0e-5")], parts, [],
        """normal = "hertz/material"
young = 5.0e7   # Pa: k = 4/3 E*, Fn = k a delta
poisson = 0.3
damping = "velocity"
normal_damping = 0.0   # undamped: the recomputed pair forces are the applied ones
tangential = "mindlin"   # k_t NULL = 8 G* (times a)
tangential_damping = 0.0
friction = 0.4""",
        [{"steps": 1000, "comment": "flight, impact, rebound"}], 10, expect=False)

    V, W, S = [0.05, -0.03, -0.4], [3.0, 1.0, 0.0], [-15.0, 30.0, 5.0]
    parts = cluster(19, 2, 2, V, W, S, [0.6 * R0, -0.4 * R0], 2e-4)
    out["lammps_gran_hooke_history_cluster_impact"] = case_file(
        MADE % "cluster, seed 19" + """

LAMMPS's classic pair_style gran/hooke/history, an assembly: a small free cluster flies into a held plate,
with spin.

Geometry: a 2 x 2 plate of driven atoms (ids 0-3, R = 5 mm, spacing 2.002 R, z = 0; mass 1e23, velocities
set to zero) and a 2 x 2 x 2 cubic cluster of free atoms (ids 4-11) at spacing 2 R with radii
R (1 + U[0, 5e-4]) (random.Random(19)): lattice neighbours overlap by 0 to 5 um. Its centre is offset
(3, -2) mm from the plate's axis, its lowest layer 0.2 mm above the plate. Velocities v = V + W x (x - c),
V = (0.05, -0.03, -0.4) m/s, a turn W = (3, 1, 0) rad/s of the whole cluster, and every atom spins at
w = (-15, 30, 5) rad/s.

No damping (gamma_n = 0, dampflag = 0): an assembly's pair forces come from compute pair/local (the pair
style's single()) at dump time, which sees the end-of-step velocities; only undamped forces are the
applied ones. kn = 1e4 N/m, kt NULL = 2/7 kn, xmu = 0.3. Exercises: the classic shear history (increment,
projection on the tangent plane, Coulomb rescale) on many contacts at once, its full-radius torque arms,
free-free and free-driven pairs, spinning free atoms (nve/sphere), contacts made and lost.""",
        "lammps_gran_hooke_history assembly: a spinning 2x2x2 free cluster hits a held 2x2 plate obliquely and rebounds (undamped)",
        "lammps_gran_hooke_history", "lammps", [("dt", "1.0e-5")], parts, [],
        """kn = 1.0e4   # N/m: Fn = kn delta
gamma_n = 0.0   # undamped: the recomputed pair forces are the applied ones
xmu = 0.3
dampflag = 0   # kt and gamma_t absent: LAMMPS's NULL (kt = 2/7 kn)""",
        [{"steps": 600, "comment": "flight, impact, rebound"}], 10, expect=False)

    # ---------------------------------------------------------------- chains
    n = 10
    parts = chain(n)
    bonds = [(i, i + 1) for i in range(n - 1)]
    chain_geom = """Geometry: %d spheres of R = 5 mm (density 2500) on the -z axis, id 0 at the origin and id i at
z = -i d, d = 2 R (1 - 1e-4) (every bond starts in a slight compression), bonded (i, i + 1). Ids 0 and 1
are driven and held (zero velocity: the clamp of a cantilever), id %d (the tip) is driven along +x at
1 m/s for 800 steps (8 mm), then held for 1200 steps; ids 2-%d are free, so the chain bends as a
cantilever loaded at its tip and then vibrates. Motion stays in the x-z plane, rotations about y.""" % (n, n - 1, n - 2)
    out["yade_cohfrict_chain_bending"] = case_file(
        MADE % "chain" + """

YADE cohfrict, an assembly: a bonded chain bent as a cantilever.

""" + chain_geom + """

CohFrict with moments (momentRotationLaw, total form), kn = E R = 1e5 N/m (E = 2e7 Pa), ks = 0.4 kn,
kr = R^2 ks alpha_kr = 2 N m/rad, ktw the same; cohesions 1e9 Pa (adhesion 2.5e4 N: no bond can break).
local_damping is set explicitly to 0 (YADE's own default is 0.2): the interior spheres move by the bond
forces alone. dt = 1e-5 s. Exercises: a chain of 9 CohFrict bonds carrying normal, shear, bending
moments; free spheres driven only through bonds; the driven clamp and tip.""",
        "yade_cohfrict assembly: a chain of 10 bonded spheres, two held, the tip driven sideways: cantilever bending, then free vibration",
        "yade_cohfrict", "yade", [("dt", "1.0e-5"), ("local_damping", "0.0")], parts, bonds,
        """young = 2.0e7   # Pa: kn = E R
poisson = 0.4   # ks/kn
friction_angle = 0.5   # rad
normal_cohesion = 1.0e9   # Pa: adhesion = 1e9 R^2 = 2.5e4 N, never reached
shear_cohesion = 1.0e9   # Pa
moment_rotation_law = true""",
        [{"steps": 800, "velocity": {n - 1: [1.0, 0.0, 0.0]}, "comment": "the tip moves along +x"},
         {"steps": 1200, "comment": "everything driven is held: the chain vibrates"}], 10)
    out["lammps_bpm_chain_bending"] = case_file(
        MADE % "chain" + """

LAMMPS bpm/rotational, an assembly: a bonded chain bent as a cantilever.

""" + chain_geom + """

The chain runs down the z axis so that every bond vector LAMMPS uses, r = x1 - x2 (smaller tag minus
larger), points along +z, the axis its bond frame leaves alone (along -z that frame is singular,
docs/peers/lammps.md, trap 13); with motions in the x-z plane and rotations about y, every twist angle and
every out-of-plane direction factor is exactly 0. The in-plane angles (gamma, theta) of the interior
bonds start from 0 and grow through 1e-6..1e-3 rad in the first steps: the acos trap (section 7) cannot
be avoided by free spheres starting from rest; it costs an absolute angle error of ~2e-16/angle, i.e. a
torque error of order Kb 1e-8 rad while an angle is below 1e-8 rad. The tip bond turns by 1e-3 rad per
step from step 1. Kr 1e5 N/m, Ks 4e4 N/m, Kt 0.3, Kb 0.5 N m/rad, no damping, smooth no, strengths 1e9
(no break); pair_style zero (bonded neighbours only ever meet through their bond). dt = 1e-5 s; driven
atoms have a mass of 1e23. Exercises: a chain of 9 bpm/rotational bonds carrying stretch, shear and
bending (with the bending-induced shear); free atoms integrated by nve/bpm/sphere (Richardson
quaternions) through bonds only.""",
        "lammps_bpm_rotational assembly: a chain of 10 bonded spheres, two held, the tip driven sideways: cantilever bending, then free vibration",
        "lammps_bpm_rotational", "lammps", [("dt", "1.0e-5")], parts, bonds,
        """kr = 1.0e5   # N/m
ks = 40000.0   # N/m
kt = 0.3   # N m/rad
kb = 0.5   # N m/rad
fcr = 1.0e9   # N: no break
fcs = 1.0e9   # N
tct = 1.0e9   # N m
tcb = 1.0e9   # N m""",
        [{"steps": 800, "velocity": {n - 1: [1.0, 0.0, 0.0]}, "comment": "the tip moves along +x"},
         {"steps": 1200, "comment": "everything driven is held: the chain vibrates"}], 10)
    # ---------------------------------------------------------------- bonded lattice, sheared and compressed
    parts, bonds = lattice(3, 17)
    out["yade_cohfrict_lattice_break"] = case_file(
        MADE % "lattice" + """

YADE cohfrict, an assembly: a small bonded lattice compressed and sheared until its bonds break.

Geometry: a 3 x 3 x 3 simple cubic lattice at spacing 2 R0 = 10 mm of spheres of radius
R0 (1 + U[0, 2e-3]) (random.Random(17); density 2500), so that every bond starts compressed by 0 to
20 um and the lattice is not quite symmetric; ids x fastest, then y, then z; the 54 lattice-neighbour
pairs are bonded (CohFrict, moments on, total form). The bottom layer (ids 0-8) is driven and held, the
top layer (ids 18-26) is driven at (0.5, 0.15, -0.05) m/s (shear and a little compression), the middle
layer (ids 9-17) is free. Cohesions 1.2e6 Pa (adhesion 1.2e6 min(R)^2, about 30 N, in tension and
shear), fragile: the vertical bonds between the bottom and middle layers fail one after the other
(steps 366 to 412), then bonds within the middle layer (435 to 454): 13 of 54 by step 1000. A broken
bond turns frictional and its state stays broken (also once the spheres part). kn = E R = 1e5 N/m, ks = 0.4 kn, friction angle 0.5,
local_damping 0.1 (set explicitly; it acts on the free middle layer only), dt = 1e-5 s. No [expect]: an
assembly cannot declare its breaks (which bond breaks when is in the provenance's events.breaks); a
break that lies within round-off of its threshold may move by a step in another arithmetic.
Exercises: 54 CohFrict bonds at once with normal, shear and bending moments, shear and tension breaks,
fragile bonds turning frictional, new frictional contacts between unbonded neighbours.""",
        "yade_cohfrict assembly: a bonded 3x3x3 lattice, bottom held, top driven sideways and a little down: bonds break one after the other",
        "yade_cohfrict", "yade", [("dt", "1.0e-5"), ("local_damping", "0.1")], parts, bonds,
        """young = 2.0e7   # Pa: kn = E R
poisson = 0.4   # ks/kn
friction_angle = 0.5   # rad
normal_cohesion = 1.2e6   # Pa: adhesion 1.2e6 R^2 = 30 N
shear_cohesion = 1.2e6   # Pa
moment_rotation_law = true""",
        [{"steps": 1000, "velocity": {i: [0.5, 0.15, -0.05] for i in range(18, 27)},
          "comment": "the top layer slides and comes down a little"}], 10, expect=False)
    # ---------------------------------------------------------------- bonded by interactionDetectionFactor
    parts = gapped_grid(23, 1.15, 1.24)
    rs = ratios(parts)
    inside = [x for x in rs if x <= 1.2]
    outside = [x for x in rs if x > 1.2]
    grid = """Geometry: a 3 x 3 x 3 grid of spheres of radius R0 (1 + U[0, 2e-3]) (R0 = 5 mm, random.Random(23),
density 2500), ids x fastest, then y, then z; spacing 1.15 x 2 R0 along x, 1.24 x 2 R0 along y, 2 R0
along z. With interactionDetectionFactor 1.2 at iteration 0 (then 1, as YADE's JCFpm and CohFrict
scripts do), YADE makes an interaction of every pair with d <= 1.2 (R1 + R2), each cohesive: the 18 z
neighbours (overlapping by 0 to 20 um) and the 18 x neighbours (d / (R1 + R2) = %.4f to %.4f: gaps of
1.5 mm, just inside), %d bonds, but not the 18 y neighbours (%.4f to %.4f: just outside) nor any
diagonal. bondlab's [bonds] create = "detection_factor" makes the same %d (YADE's test,
(f (R1 + R2))^2 - d^2 >= 0). The bottom layer (ids 0-8) is held, the top (ids 18-26) driven, the
middle (ids 9-17) free, local_damping 0.1.""" % (min(inside[18:]), max(inside), len(inside), min(outside), outside[17],
                                                   len(inside))
    assert len(inside) == 36 and min(outside) > 1.2 * 1.02 and max(inside) < 1.2 / 1.04
    out["yade_jcfpm_detection_factor"] = case_file(
        MADE % "gapped_grid, seed 23" + """

YADE JCFpm, an assembly bonded by interactionDetectionFactor, pulled apart and pushed back.

""" + grid + """

JCFpm takes each bond's distance at iteration 0 as its equilibrium (initD: minus the gap for the x
bonds), so nothing is loaded at first. kn = 2 E R1 R2 / (R1 + R2) (about 1e5 N/m), ks = 0.4 kn,
FnMax = sigma_t pi min(R)^2 (about 1 N), FsMax = c pi min(R)^2 + Fn tan(phi). The top layer is pulled
up and sideways at (0.02, 0.01, 0.05) m/s for 400 steps, then pushed down at 0.08 m/s for 600 steps:
the nine bonds between the bottom and middle layers break at steps 33 to 37, the nine between the
middle and top layers at 448 to 452, each erased once in tension; the x bonds across their gaps hold
(loaded from their initD). dt = 1e-5 s.""",
        "yade_jcfpm assembly: 27 spheres bonded by interactionDetectionFactor 1.2 (gaps just inside bonded, just outside not), pulled up and sideways, then pushed back",
        "yade_jcfpm", "yade", [("dt", "1.0e-5"), ("local_damping", "0.1")], parts, None,
        """young = 2.0e7   # Pa: kn = 2 E R1 R2 / (R1 + R2)
poisson = 0.4   # ks/kn
friction_angle = 0.5   # rad
residual_friction_angle = 0.3   # rad: contacts that were never cohesive
tensile_strength = 1.3e4   # Pa: FnMax = sigma_t pi min(R)^2, about 1 N
cohesion = 2.0e4   # Pa: FsMax = c pi min(R)^2, about 1.6 N""",
        [{"steps": 400, "velocity": {i: [0.02, 0.01, 0.05] for i in range(18, 27)},
          "comment": "the top layer is pulled up and sideways"},
         {"steps": 600, "velocity": {i: [0.0, 0.0, -0.08] for i in range(18, 27)},
          "comment": "and pushed back down"}], 10, expect=False, factor=1.2)
    out["yade_jcfpm_detection_factor_never_erase"] = case_file(
        MADE % "gapped_grid, seed 23" + """

YADE JCFpm with Law2's neverErase, an assembly bonded by interactionDetectionFactor, pulled apart and
pushed back together: broken bonds keep their interactions and initD.

""" + grid + """

The law, the loading and the breaks are those of yade_jcfpm_detection_factor, with neverErase = True
(law.never_erase): a broken bond's interaction is never erased, carries nothing while un < initD and
carries force again, from its initD of iteration 0 and with the intact friction angle, as soon as
un >= initD. The push lasts 1200 steps, so the layers are pressed back together.""",
        "yade_jcfpm assembly with neverErase: 27 spheres bonded by interactionDetectionFactor 1.2, pulled apart, pushed back: broken bonds come back with their initD",
        "yade_jcfpm", "yade", [("dt", "1.0e-5"), ("local_damping", "0.1")], parts, None,
        """young = 2.0e7   # Pa: kn = 2 E R1 R2 / (R1 + R2)
poisson = 0.4   # ks/kn
friction_angle = 0.5   # rad
residual_friction_angle = 0.3   # rad: contacts that were never cohesive
tensile_strength = 1.3e4   # Pa: FnMax = sigma_t pi min(R)^2, about 1 N
cohesion = 2.0e4   # Pa: FsMax = c pi min(R)^2, about 1.6 N
never_erase = true   # Law2's neverErase""",
        [{"steps": 400, "velocity": {i: [0.02, 0.01, 0.05] for i in range(18, 27)},
          "comment": "the top layer is pulled up and sideways"},
         {"steps": 1200, "velocity": {i: [0.0, 0.0, -0.08] for i in range(18, 27)},
          "comment": "and pushed back down"}], 10, expect=False, factor=1.2)
    out["yade_cohfrict_detection_factor"] = case_file(
        MADE % "gapped_grid, seed 23" + """

YADE CohFrict, an assembly bonded by interactionDetectionFactor: bonds across gaps start in tension.

""" + grid + """

CohFrict has no reference distance: each x bond starts with Fn = kn (R1 + R2 - d) = -kn x 1.5 mm
(about -150 N, tension) and the z bonds with kn x their overlap; adhesions 1e7 R^2 (250 N) hold them
(fragile; no bond breaks). The free middle layer is pulled together along x at once; the top layer is
driven at (0.2, 0.05, -0.02) m/s for 1000 steps. kn = 2 E R1 R2 / (R1 + R2) (about 1e5 N/m),
ks = 0.4 kn, moments on (total form), dt = 1e-5 s.""",
        "yade_cohfrict assembly: 27 spheres bonded by interactionDetectionFactor 1.2, bonds across 1.5 mm gaps in tension from the start, top driven sideways",
        "yade_cohfrict", "yade", [("dt", "1.0e-5"), ("local_damping", "0.1")], parts, None,
        """young = 2.0e7   # Pa: kn = 2 E R1 R2 / (R1 + R2)
poisson = 0.4   # ks/kn
friction_angle = 0.5   # rad
normal_cohesion = 1.0e7   # Pa: adhesion 1e7 R^2 = 250 N
shear_cohesion = 1.0e7   # Pa
moment_rotation_law = true""",
        [{"steps": 1000, "velocity": {i: [0.2, 0.05, -0.02] for i in range(18, 27)},
          "comment": "the top layer is driven sideways and a little down"}], 10, expect=True, factor=1.2)
    return out


def main():
    check = "--check" in sys.argv[1:]
    bad = 0
    for name, text in sorted(all_cases().items()):
        p = os.path.join(CASES, name + ".toml")
        if check:
            with open(p) as fh:
                same = fh.read() == text
            print("%-40s %s" % (name, "same" if same else "DIFFERS"))
            bad += not same
        else:
            with open(p, "w") as fh:
                fh.write(text)
            print("wrote", os.path.relpath(p, ROOT))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
