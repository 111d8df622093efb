"""The one LAMMPS input generator: two spheres, joined by a bond
bpm/rotational (style "bpm") or in contact under pair granular or the
classic gran/hooke, gran/hooke/history, gran/hertz/history (style
"granular").

generate(a) takes a namespace with the attributes below and returns the
input text. gen_bpm.py and gen_gran.py build that namespace from their
command lines (the checks of docs/peers/lammps.md, section 8);
scripts/crosscheck/bondlab_xc/peers/lammps.py builds it from a case file. The mirrors
ref_bpm.py and ref_gran.py read the same namespace.

Common attributes:
  style          "bpm" | "granular"
  x1, x2         initial positions (atom 1 = smaller tag = bondlab id 0)
  radius, radius2, mass, mass2
  dt
  phase          list of {"n": steps, "v1", "w1", "v2", "w2"}: before each
                 `run n`, `set atom I vx .. omega ..` for every atom whose
                 vectors are not None (None: a free atom, integrated only)
bpm:       k (Kr,Ks,Kt,Kb), crit (Fcr,Fcs,Tct,Tcb), gamma (gn,gs,gr,gt),
           smooth, normalize ("yes"|"no"), pair ("none" | "hooke:kn"),
           quat1 (None or w,i,j,k)
granular:  normal, damping, tangential, rolling, twisting (colon strings,
           see gen_gran.py), limit_damping (bool), classic (None or the
           classic argument list "kn,kt,gn,gt,xmu,dampflag[,limit_damping]"),
           classic_style ("gran/hooke", "gran/hooke/history" (the default)
           or "gran/hertz/history")
"""
import math

DUMP_COLS = ("id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz "
             "radius mass")


def dump_block(every=1, extra=""):
    cols = DUMP_COLS + ((" " + extra) if extra else "")
    return ("dump d all custom %d dump.atoms %s\n"
            "dump_modify d format float %%.17g sort id\n" % (every, cols))


def _g(x):
    return "%.17g" % x


def _box(a):
    """Half-width of the cubic box: 5, or more when the atoms are far out."""
    big = max(abs(c) for c in list(a.x1) + list(a.x2)) + 4 * max(a.radius, a.radius2)
    return 5.0 if big < 4.0 else math.ceil(2 * big)


def _atoms(a):
    L = ["create_atoms 1 single %s %s %s\n" % tuple(_g(c) for c in a.x1),
         "create_atoms 1 single %s %s %s\n" % tuple(_g(c) for c in a.x2),
         "set atom 1 diameter %s\nset atom 2 diameter %s\n" % (_g(2 * a.radius), _g(2 * a.radius2)),
         "set atom 1 mass %s\nset atom 2 mass %s\n" % (_g(a.mass), _g(a.mass2))]
    return "".join(L)


def _driven(a):
    """The atoms whose vectors every phase sets (the rest are free)."""
    return [i for i in (1, 2) if all(ph["v%d" % i] is not None for ph in a.phase)]


def _phases(a):
    L = []
    linear = getattr(a, "move_linear", False)
    for ph in a.phase:
        for i in (1, 2):
            v, w = ph["v%d" % i], ph["w%d" % i]
            if v is None and w is None:
                continue                     # free atom: keeps its integrated state
            L.append("set atom %d vx %s vy %s vz %s omega %s %s %s\n" % ((i,) + tuple(_g(c) for c in list(v) + list(w))))
        if linear:                           # fix move linear for this run: x = xoriginal + v (n - n0) dt
            for i in _driven(a):
                L.append("fix mv%d a%d move linear %s %s %s\n" % ((i, i) + tuple(_g(c) for c in ph["v%d" % i])))
        L.append("run %d\n" % ph["n"])
        if linear:
            L.extend("unfix mv%d\n" % i for i in _driven(a))
    return "".join(L)


def coeff_string(a):
    def sub(s):
        return " ".join(s.split(":"))
    s = sub(a.normal)
    if a.damping:
        s += " damping " + sub(a.damping)
    s += " tangential " + sub(a.tangential)
    if a.rolling:
        s += " rolling " + sub(a.rolling)
    if a.twisting:
        s += " twisting " + sub(a.twisting)
    if a.limit_damping:
        s += " limit_damping"
    return s


def generate_bpm(a):
    h = _box(a)
    L = []
    L.append("units lj\natom_style bpm/sphere\nboundary f f f\nnewton on off\n"
             "comm_modify vel yes\natom_modify map array\n")
    L.append("region box block %s %s %s %s %s %s\n" % ((_g(-h), _g(h)) * 3) +
             "create_box 1 box bond/types 1 extra/bond/per/atom 2 extra/special/per/atom 4\n")
    L.append(_atoms(a))
    if a.quat1 is not None:
        # `set quat` takes an axis and an angle in degrees; give the raw quaternion instead
        w, i, j, k = a.quat1
        ang = 2.0 * math.degrees(math.acos(max(-1.0, min(1.0, w))))
        s = math.sqrt(max(0.0, 1.0 - w * w)) or 1.0
        L.append("set atom 1 quat %.17g %.17g %.17g %.17g\n" % (i / s, j / s, k / s, ang))
    L.append("neighbor 0.5 bin\nneigh_modify every 1 delay 0 check no\n")
    cut = 2 * (a.radius + a.radius2)
    if a.pair == "none":
        L.append("pair_style zero %.17g\npair_coeff * *\n" % cut)
    else:
        kind, kn = a.pair.split(":")
        assert kind == "hooke"
        L.append("pair_style granular\n"
                 "pair_coeff * * hooke %s 0.0 tangential linear_nohistory 0.0 0.0 damping velocity\n" % kn)
    L.append("bond_style zero\nbond_coeff 1\ncreate_bonds single/bond 1 1 2\n")
    L.append("special_bonds lj 0 1 1 coul 1 1 1\n")
    L.append("bond_style bpm/rotational smooth %s normalize %s\n" % (a.smooth, a.normalize))
    L.append("bond_coeff 1 %s %s %s\n" % (" ".join("%.17g" % v for v in a.k),
                                          " ".join("%.17g" % v for v in a.crit),
                                          " ".join("%.17g" % v for v in a.gamma)))
    L.append("fix 1 all nve/bpm/sphere\ntimestep %.17g\n" % a.dt)
    L.append("thermo 0\nthermo_modify lost ignore lost/bond ignore\n")
    L.append("compute nb all nbond/atom\n")
    L.append(dump_block(extra="c_nb"))
    L.append(_phases(a))
    return "".join(L)


def generate_granular(a):
    h = _box(a)
    L = ["units lj\natom_style sphere\nboundary f f f\nnewton on\ncomm_modify vel yes\n",
         "atom_modify map array\n",
         "region box block %s %s %s %s %s %s\ncreate_box 1 box\n" % ((_g(-h), _g(h)) * 3),
         _atoms(a),
         "neighbor 0.5 bin\nneigh_modify every 1 delay 0 check no\n"]
    if a.classic:
        style = getattr(a, "classic_style", "gran/hooke/history")
        L.append("pair_style %s %s\npair_coeff * *\n" % (style, " ".join(a.classic.split(","))))
    else:
        L.append("pair_style granular\npair_coeff * * %s\n" % coeff_string(a))
    if getattr(a, "move_linear", False):    # driven atoms under fix move only
        for i in (1, 2):
            L.append("group a%d id %d\n" % (i, i))
        free = [i for i in (1, 2) if i not in _driven(a)]
        if free:
            L.append("group free id %s\nfix 1 free nve/sphere\n" % " ".join(map(str, free)))
        L.append("timestep %.17g\nthermo 0\n" % a.dt)
    else:
        L.append("fix 1 all nve/sphere\ntimestep %.17g\nthermo 0\n" % a.dt)
    L.append(dump_block())
    L.append(_phases(a))
    return "".join(L)


def generate(a):
    if a.style == "bpm":
        return generate_bpm(a)
    if a.style == "granular":
        return generate_granular(a)
    raise ValueError("unknown LAMMPS style %r" % a.style)
