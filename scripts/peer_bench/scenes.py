"""The benchmark scenes as the peers run them, derived from bondlab's own scene files.

One description per scene: the bondlab fixture (fixtures/bench_dense_pack_linear.toml,
fixtures/bench_bonded_lattice_dz.toml) is read with tomllib, and every peer input is written from
its fields (lattice, radii, spacing, material, laws, walls, motion, gravity, damping, steps), so
changing the fixture changes every peer's scene. The time step is bondlab's: "auto" is resolved by
a bondlab run (run.json's dt), handed in as `dt`.

    write_bondlab(fixture, outdir, steps)             -> scene.toml (the fixture with `steps` replaced)
    write_lammps(fixture, outdir, steps, dt)          -> case.in (+ pack.data for the dense pack)
    write_liggghts(fixture, outdir, steps, dt)        -> case.in (dense pack only)
    write_yade(fixture, outdir, steps, dt)            -> case.py (dense pack only)

What differs between the codes, by design of each (docs/performance.md says it with the figures):
radii of the dense pack are drawn with Python's generator (same distribution and seed, not bondlab's
numbers); LAMMPS and LIGGGHTS have no local damping, so their dense pack gets viscous contact damping
(about 0.3 of critical) instead; the bonded lattice in LAMMPS is bpm/rotational bonds (created
between every pair closer than the touching distance, as bondlab's `create = "gap"`) with
bpm/spring contacts between unbonded pairs (bonded pairs are excluded from the pair list, LAMMPS's
special bonds), where bondlab adds a linear contact in parallel to each bond.
"""
import math
import os
import random
import re
import tomllib


def load(fixture):
    with open(fixture, "rb") as fh:
        return tomllib.load(fh)


def kind(scene):
    """'dense' (unbonded, walls) or 'bonded' (bond law, driven layers)."""
    return "bonded" if scene.get("bond_law") else "dense"


def hcp_sites(lat):
    """bondlab's hexagonal close-packed sites of a [[lattice]] (origin, count, spacing, default 2 R)."""
    n = lat["count"]
    s = lat.get("spacing", 2.0 * lat["radius"])
    o = lat.get("origin", [0.0, 0.0, 0.0])
    dy, dz = s * math.sqrt(3) / 2, s * math.sqrt(2 / 3)
    out = []
    for k in range(n[2]):
        ox, oy = (0.5 * s, s * math.sqrt(3) / 6) if k % 2 else (0.0, 0.0)
        for j in range(n[1]):
            row = 0.5 * s if j % 2 else 0.0
            for i in range(n[0]):
                out.append((o[0] + i * s + row + ox, o[1] + j * dy + oy, o[2] + k * dz))
    return out


def spheres(scene):
    """[(x, y, z, r)] of the scene's one lattice; radii uniform in [R (1 - spread), R] from Python's
    generator with the lattice's seed (bondlab's draw has the same distribution, not the same numbers)."""
    (lat,) = scene["lattice"]
    spread = lat.get("radius_spread", 0.0)
    rng = random.Random(lat.get("seed", 0))
    out = []
    for x, y, z in hcp_sites(lat):
        r = lat["radius"] * (1.0 - spread * rng.random()) if spread else lat["radius"]
        out.append((x, y, z, r))
    return out


def density(scene):
    (lat,) = scene["lattice"]
    return next(m["density"] for m in scene["material"] if m["name"] == lat["material"])


def contact(scene):
    (c,) = scene["contact_law"]
    if c["law"] != "linear":
        raise ValueError("the peer scenes mirror the linear contact only, not %r" % c["law"])
    return c


def linear_kn(c, radius):
    """bondlab's linear contact normal stiffness for two spheres of `radius`: E* pi R^2 / (2 R)."""
    return c["modulus"] * math.pi * radius * radius / (2 * radius)


def walls(scene):
    """{axis: (lo, hi)} of six axis-aligned walls."""
    out = {}
    for w in scene.get("wall", []):
        a = [abs(x) for x in w["normal"]].index(1.0)
        axis = "xyz"[a]
        lo, hi = out.get(axis, (None, None))
        if w["normal"][a] > 0:
            lo = w["point"][a]
        else:
            hi = w["point"][a]
        out[axis] = (lo, hi)
    if sorted(out) != ["x", "y", "z"] or any(v is None for p in out.values() for v in p):
        raise ValueError("the dense pack needs six axis-aligned walls, got %s" % out)
    return out


def skin(scene):
    """bondlab's default neighbour skin: 0.2 of the smallest radius."""
    (lat,) = scene["lattice"]
    return 0.2 * lat["radius"] * (1.0 - lat.get("radius_spread", 0.0))


def motion_layers(scene):
    """[(zmin, zmax, velocity)] of the [[motion]] tables (one constant segment each)."""
    out = []
    for m in scene.get("motion", []):
        (seg,) = m["segments"]
        out.append((m["select"]["min"][2], m["select"]["max"][2], seg["velocity"]))
    return out


def touching_pairs(pts):
    """The number of touching pairs among spheres [(x, y, z, r)] (a cell grid of the largest diameter)."""
    h = 2.0 * max(p[3] for p in pts)
    cells = {}
    for i, (x, y, z, r) in enumerate(pts):
        cells.setdefault((int(x // h), int(y // h), int(z // h)), []).append(i)
    n = 0
    for (cx, cy, cz), members in cells.items():
        for ddx in (-1, 0, 1):
            for ddy in (-1, 0, 1):
                for ddz in (-1, 0, 1):
                    for j in cells.get((cx + ddx, cy + ddy, cz + ddz), ()):
                        for i in members:
                            if i < j:
                                xi, yi, zi, ri = pts[i]
                                xj, yj, zj, rj = pts[j]
                                n += (xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2 < (ri + rj) ** 2
    return n


def _box(pts, pad):
    lo = [min(p[d] - p[3] for p in pts) - pad for d in range(3)]
    hi = [max(p[d] + p[3] for p in pts) + pad for d in range(3)]
    return lo, hi


def write_bondlab(fixture, outdir, steps):
    """The fixture with [simulation] steps = `steps` (the only change), as scene.toml."""
    os.makedirs(outdir, exist_ok=True)
    text = open(fixture).read()
    text, n = re.subn(r"(?m)^steps = \d+", "steps = %d" % steps, text, count=1)
    if n != 1:
        raise ValueError("%s: no [simulation] steps line" % fixture)
    p = os.path.join(outdir, "scene.toml")
    with open(p, "w") as fh:
        fh.write(text)
    return p


# ------------------------------------------------------------------ LAMMPS

def write_lammps(fixture, outdir, steps, dt):
    scene = load(fixture)
    os.makedirs(outdir, exist_ok=True)
    if kind(scene) == "dense":
        text = _lammps_dense(scene, outdir, steps, dt)
    else:
        text = _lammps_bonded(scene, steps, dt)
    p = os.path.join(outdir, "case.in")
    with open(p, "w") as fh:
        fh.write("# Written by scripts/peer_bench/scenes.py from %s\n" % os.path.basename(fixture) + text)
    return p


def _lammps_dense(scene, outdir, steps, dt):
    pts = spheres(scene)
    rho = density(scene)
    c = contact(scene)
    (lat,) = scene["lattice"]
    w = walls(scene)
    lo = {a: v[0] - 2.0e-3 for a, v in w.items()}
    hi = {a: v[1] + 2.0e-3 for a, v in w.items()}
    with open(os.path.join(outdir, "pack.data"), "w") as f:
        f.write("dense pack for the bondlab peer benchmark\n\n%d atoms\n1 atom types\n\n" % len(pts))
        for a in "xyz":
            f.write("%r %r %slo %shi\n" % (lo[a], hi[a], a, a))
        f.write("\nAtoms # sphere\n\n")
        for i, (x, y, z, r) in enumerate(pts, 1):
            f.write("%d 1 %r %r %r %r %r\n" % (i, 2 * r, rho, x, y, z))
    kn = linear_kn(c, lat["radius"])
    kt = kn / c["stiffness_ratio"]
    gamma_n = 1.0e5   # viscous damping, about 0.3 of critical, in place of local damping (LAMMPS has none)
    gran = "%r %r %r %r %r 1" % (kn, kt, gamma_n, gamma_n / 2, c["friction"])
    walls_in = "\n".join("fix wall_%s all wall/gran hooke/history %s %splane %r %r" % (a, gran, a, v[0], v[1])
                         for a, v in sorted(w.items()))
    g = scene["simulation"].get("gravity", [0.0, 0.0, 0.0])
    gmag = math.sqrt(sum(x * x for x in g))
    grav = ("fix gravity all gravity %r vector %r %r %r\n" % ((gmag,) + tuple(x / gmag for x in g))) if gmag else ""
    return f"""units si
atom_style sphere
atom_modify map array
boundary f f f
newton off
comm_modify vel yes
read_data pack.data
pair_style gran/hooke/history {gran}
pair_coeff * *
neighbor {skin(scene)!r} bin
neigh_modify delay 0 every 1 check yes
{walls_in}
{grav}fix integrate all nve/sphere
timestep {dt!r}
thermo {steps}
run {steps}
write_dump all custom final.dump id x y z radius modify format float %.17g
"""


def _lammps_bonded(scene, steps, dt):
    (lat,) = scene["lattice"]
    (b,) = scene["bond_law"]
    c = contact(scene)
    R = lat["radius"]
    rho = density(scene)
    pts = [(x, y, z, R) for x, y, z in hcp_sites(lat)]
    lo, hi = _box(pts, 0.5 * R)
    lo[2] -= 0.05 * (hi[2] - lo[2])      # room for the top layer's travel
    # bpm/rotational stiffnesses of a beam of bondlab's Ding & Zhang section (radius_multiplier R):
    # kr = E A / L, ks = kr / stiffness_ratio, kt = G J / L, kb = E I / L, L = 2 R, G = E / (2 (1 + 0.25))
    Rb = b.get("radius_multiplier", 1.0) * R
    A, I = math.pi * Rb * Rb, math.pi * Rb ** 4 / 4
    L = 2 * R
    kr = b["modulus"] * A / L
    ks = kr / b["stiffness_ratio"]
    kt = b["modulus"] / 2.5 * 2 * I / L
    kb = b["modulus"] * I / L
    # strengths far above any load of the run (bondlab's bonds do not break either), finite so that LAMMPS's
    # estimate of the longest bond (from Fcr / Kr) stays within the communication cutoff
    crit = "%r %r %r %r" % (1e-4 * kr, 1e-4 * kr, 1e-4 * kb, 1e-4 * kb)
    kc = linear_kn(c, R)
    cut = 2 * R * (1 + 1e-6)
    layers = motion_layers(scene)
    lines = ["units si", "atom_style bpm/sphere", "boundary f f f", "newton on off", "comm_modify vel yes cutoff %r" % (4 * R),
             "atom_modify map array",
             "region box block %r %r %r %r %r %r" % (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]),
             "create_box 1 box bond/types 1 extra/bond/per/atom 12 extra/special/per/atom 60"]
    lines += ["create_atoms 1 single %r %r %r" % p[:3] for p in pts]
    lines += ["set type 1 diameter %r density %r" % (2 * R, rho),
              "pair_style bpm/spring", "pair_coeff * * %r %r 0.0" % (kc, 2 * R),
              "neighbor %r bin" % (0.2 * R), "neigh_modify every 1 delay 0 check yes",
              # create_bonds wants 1-2 weights of 0, bpm/rotational coul 1 1 1: bonds made under a zero style first
              "bond_style zero", "bond_coeff 1", "special_bonds lj 0 1 1 coul 0 1 1",
              "create_bonds many all all 1 0.0 %r" % cut,
              "special_bonds lj 0 1 1 coul 1 1 1",
              "bond_style bpm/rotational", "bond_coeff 1 %r %r %r %r %s 0 0 0 0" % (kr, ks, kt, kb, crit)]
    held = []
    for k, (zmin, zmax, v) in enumerate(layers):
        lines.append("region layer%d block INF INF INF INF %r %r" % (k, zmin, zmax))
        lines.append("group layer%d region layer%d" % (k, k))
        held.append("layer%d" % k)
        lines.append("fix move%d layer%d move linear %r %r %r" % ((k, k) + tuple(v)))
    lines.append("group driven union %s" % " ".join(held) if held else "group driven empty")
    lines.append("group free subtract all driven")
    lines += ["fix integrate free nve/bpm/sphere", "timestep %r" % dt, "thermo %d" % steps, "run %d" % steps]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ LIGGGHTS (dense pack)

def write_liggghts(fixture, outdir, steps, dt):
    """The dense pack with pair gran model hooke tangential history and six mesh-free plane walls
    (fix wall/gran model hooke ... primitive). LIGGGHTS's Hooke model derives k_n from Young's modulus,
    restitution and a characteristic velocity; the modulus is chosen to give bondlab's k_n at the
    characteristic velocity for two spheres of radius R."""
    scene = load(fixture)
    if kind(scene) != "dense":
        raise ValueError("LIGGGHTS has no bond model: the dense pack only")
    os.makedirs(outdir, exist_ok=True)
    pts = spheres(scene)
    rho = density(scene)
    c = contact(scene)
    (lat,) = scene["lattice"]
    R = lat["radius"]
    w = walls(scene)
    kn_want = linear_kn(c, R)
    nu, e, vchar = 0.3, 0.5, 0.1
    # LIGGGHTS hooke: kn = 16/15 sqrt(R*) Y* (15 m* Y* sqrt(R*) / (16 sqrt(R*) ... )): solved for Y numerically
    Rs, ms = R / 2, rho * 4 / 3 * math.pi * R ** 3 / 2

    def kn_of(Y):
        Ys = Y / (2 * (1 - nu * nu))
        return 16.0 / 15.0 * math.sqrt(Rs) * Ys * (15.0 * ms * vchar * vchar / (16.0 * math.sqrt(Rs) * Ys)) ** 0.2
    Y = 1e6
    for _ in range(200):
        Y *= (kn_want / kn_of(Y)) ** 1.25
    lo = {a: v[0] - 2.0e-3 for a, v in w.items()}
    hi = {a: v[1] + 2.0e-3 for a, v in w.items()}
    g = scene["simulation"].get("gravity", [0.0, 0.0, 0.0])
    gmag = math.sqrt(sum(x * x for x in g))
    L = ["# Written by scripts/peer_bench/scenes.py from %s" % os.path.basename(fixture),
         "atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
         "communicate single vel yes", "units si", "hard_particles yes",
         "region reg block %r %r %r %r %r %r units box" % (lo["x"], hi["x"], lo["y"], hi["y"], lo["z"], hi["z"]),
         "create_box 1 reg", "neighbor %r bin" % skin(scene), "neigh_modify delay 0",
         "fix m1 all property/global youngsModulus peratomtype %r" % Y,
         "fix m2 all property/global poissonsRatio peratomtype %r" % nu,
         "fix m3 all property/global coefficientRestitution peratomtypepair 1 %r" % e,
         "fix m4 all property/global coefficientFriction peratomtypepair 1 %r" % c["friction"],
         "fix m5 all property/global characteristicVelocity scalar %r" % vchar,
         "pair_style gran model hooke tangential history", "pair_coeff * *", "timestep %r" % dt]
    for a, (wlo, whi) in sorted(w.items()):
        L.append("fix wlo_%s all wall/gran model hooke tangential history primitive type 1 %splane %r" % (a, a, wlo))
        L.append("fix whi_%s all wall/gran model hooke tangential history primitive type 1 %splane %r" % (a, a, whi))
    for x, y, z, r in pts:
        L.append("create_atoms 1 single %r %r %r units box" % (x, y, z))
    L.append("set group all density %r" % rho)
    for i, (x, y, z, r) in enumerate(pts, 1):
        L.append("set atom %d diameter %r" % (i, 2 * r))
    if gmag:
        L.append("fix grav all gravity %r vector %r %r %r" % ((gmag,) + tuple(x / gmag for x in g)))
    L += ["fix integrate all nve/sphere", "thermo %d" % steps, "run %d" % steps]
    p = os.path.join(outdir, "case.in")
    with open(p, "w") as fh:
        fh.write("\n".join(L) + "\n")
    return p


# ------------------------------------------------------------------ YADE (dense pack)

def write_yade(fixture, outdir, steps, dt):
    """The dense pack with FrictMat and Law2_ScGeom_FrictPhys_CundallStrack: k_n = 2 E R1 R2 / (R1 + R2)
    set to bondlab's linear k_n for two spheres of radius R, k_s / k_n = poisson = 1 / stiffness_ratio,
    friction angle atan(mu); NewtonIntegrator's local damping and gravity as the fixture's; six
    axis-aligned walls; the collider's Verlet distance is bondlab's skin."""
    scene = load(fixture)
    if kind(scene) != "dense":
        raise ValueError("the YADE benchmark scene is the dense pack only")
    os.makedirs(outdir, exist_ok=True)
    pts = spheres(scene)
    c = contact(scene)
    (lat,) = scene["lattice"]
    R = lat["radius"]
    young = linear_kn(c, R) / R            # 2 E R R / (2 R) = E R
    sim = scene["simulation"]
    w = walls(scene)
    wall_lines = []
    for a, (wlo, whi) in sorted(w.items()):
        ax = "xyz".index(a)
        wall_lines.append("O.bodies.append(utils.wall(%r, axis=%d, sense=1, material=mid))" % (wlo, ax))
        wall_lines.append("O.bodies.append(utils.wall(%r, axis=%d, sense=-1, material=mid))" % (whi, ax))
    text = f"""# Written by scripts/peer_bench/scenes.py from {os.path.basename(fixture)}
# Run: yade -j1 -n -x case.py
import math
from yade import *  # noqa: F401,F403
from yade import utils
O.reset()
mid = O.materials.append(FrictMat(young={young!r}, poisson={1.0 / c["stiffness_ratio"]!r},
                                  frictionAngle=math.atan({c["friction"]!r}), density={density(scene)!r}))
PTS = {[tuple(p) for p in pts]!r}
for x, y, z, r in PTS:
    O.bodies.append(utils.sphere((x, y, z), r, material=mid))
{chr(10).join(wall_lines)}
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist={skin(scene)!r}),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping={sim.get("local_damping", 0.0)!r}, gravity={tuple(sim.get("gravity", [0, 0, 0]))!r}),
]
O.dt = {dt!r}
O.run({steps}, True)
n = sum(1 for i in O.interactions if i.isReal and isinstance(O.bodies[i.id1].shape, Sphere)
        and isinstance(O.bodies[i.id2].shape, Sphere))
print("yade: %d spheres, %d steps, %d sphere-sphere contacts at the end" % (len(PTS), O.iter, n))
"""
    p = os.path.join(outdir, "case.py")
    with open(p, "w") as fh:
        fh.write(text)
    return p
