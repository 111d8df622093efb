"""Reading and checking a cross-check case (fixtures/cases/<name>.toml).

The format is documented key by key in docs/crosscheck.md. load(path)
returns a Case: the validated tables with every default filled in. Every
error names the file and the key, and unknown keys are refused (as bondlab's
own scene reader does), so a misspelt key never passes silently.

This file is the one source of the case format's defaults (the tables
below). The Rust reader (src/crosscheck/case.rs) fills the keys a case
leaves out from scripts/crosscheck/case_defaults.json, which
`python3 scripts/crosscheck/bondlab_xc/caseio.py --write-defaults` writes from them;
`cargo test --test case_defaults` fails when the two differ.
"""
import hashlib
import json
import math
import os
import sys
import tomllib

PEERS = ("yade", "liggghts", "lammps")

# law family -> the peer that has it
FAMILIES = {
    "yade_frict": "yade",
    "yade_cohfrict": "yade",
    "yade_jcfpm": "yade",
    "liggghts_hooke": "liggghts",
    "liggghts_hertz": "liggghts",
    "lammps_granular": "lammps",
    "lammps_bpm_rotational": "lammps",
    "lammps_gran_hooke": "lammps",
    "lammps_gran_hooke_history": "lammps",
    "lammps_gran_hertz_history": "lammps",
}

# LAMMPS's classic pair styles: the case family -> the pair_style name
CLASSIC_STYLES = {
    "lammps_gran_hooke": "gran/hooke",
    "lammps_gran_hooke_history": "gran/hooke/history",
    "lammps_gran_hertz_history": "gran/hertz/history",
}

BONDED_FAMILIES = ("yade_cohfrict", "yade_jcfpm", "lammps_bpm_rotational")

# Law parameters per family: key -> (kind, default); default REQUIRED means the key must be given.
REQUIRED = object()
NUM, BOOL, STR, INT = "number", "bool", "string", "integer"

YADE_COMMON = {
    "young": (NUM, REQUIRED),
    "poisson": (NUM, REQUIRED),
    "friction_angle": (NUM, REQUIRED),
}
LAW_KEYS = {
    "yade_frict": dict(YADE_COMMON, avoid_granular_ratcheting=(BOOL, True)),
    "yade_cohfrict": dict(YADE_COMMON,
                          normal_cohesion=(NUM, REQUIRED), shear_cohesion=(NUM, REQUIRED),
                          alpha_kr=(NUM, 2.0), alpha_ktw=(NUM, 2.0),
                          eta_roll=(NUM, -1.0), eta_twist=(NUM, -1.0),
                          fragile=(BOOL, True), is_cohesive=(BOOL, True),
                          moment_rotation_law=(BOOL, REQUIRED), incremental_form=(BOOL, False),
                          unp_max=(NUM, 0.0), avoid_granular_ratcheting=(BOOL, True)),
    "yade_jcfpm": dict(YADE_COMMON,
                       tensile_strength=(NUM, REQUIRED), cohesion=(NUM, REQUIRED),
                       residual_friction_angle=(NUM, -1.0), type=(INT, 0),
                       avoid_granular_ratcheting=(BOOL, True), never_erase=(BOOL, False)),
    "liggghts_hooke": {
        "young": (NUM, REQUIRED), "poisson": (NUM, REQUIRED), "restitution": (NUM, REQUIRED),
        "friction": (NUM, REQUIRED), "characteristic_velocity": (NUM, REQUIRED),
        "cohesion": (STR, "off"), "cohesion_energy_density": (NUM, None),
        "rolling": (STR, "off"), "rolling_friction": (NUM, None),
        "limit_force": (BOOL, False), "tangential_damping": (BOOL, True), "kt_to_kn": (BOOL, False),
        "torsion_torque": (BOOL, False), "tangential_reduce": (BOOL, False),
        "neighbor_skin": (NUM, REQUIRED),
    },
    "liggghts_hertz": {
        "young": (NUM, REQUIRED), "poisson": (NUM, REQUIRED), "restitution": (NUM, REQUIRED),
        "friction": (NUM, REQUIRED),
        "cohesion": (STR, "off"), "cohesion_energy_density": (NUM, None),
        "rolling": (STR, "off"), "rolling_friction": (NUM, None),
        "limit_force": (BOOL, False), "tangential_damping": (BOOL, True),
        "torsion_torque": (BOOL, False), "tangential_reduce": (BOOL, False),
        "neighbor_skin": (NUM, REQUIRED),
    },
    "lammps_granular": {
        "normal": (STR, REQUIRED), "normal_stiffness": (NUM, None), "young": (NUM, None), "poisson": (NUM, None),
        "damping": (STR, REQUIRED), "normal_damping": (NUM, REQUIRED),
        "tangential": (STR, REQUIRED), "tangential_stiffness": (NUM, None),
        "tangential_damping": (NUM, REQUIRED), "friction": (NUM, REQUIRED),
        "rolling": (STR, "none"), "rolling_stiffness": (NUM, None), "rolling_damping": (NUM, None),
        "rolling_friction": (NUM, None),
        "twisting": (STR, "none"), "twisting_stiffness": (NUM, None), "twisting_damping": (NUM, None),
        "twisting_friction": (NUM, None),
        "limit_damping": (BOOL, False),
    },
    # pair_style gran/... kn kt gamma_n gamma_t xmu dampflag [limit_damping]; kt, gamma_t absent = NULL
    **{family: {"kn": (NUM, REQUIRED), "kt": (NUM, None), "gamma_n": (NUM, REQUIRED), "gamma_t": (NUM, None),
                "xmu": (NUM, REQUIRED), "dampflag": (INT, REQUIRED), "limit_damping": (BOOL, False)}
       for family in CLASSIC_STYLES},
    "lammps_bpm_rotational": {
        "kr": (NUM, REQUIRED), "ks": (NUM, REQUIRED), "kt": (NUM, REQUIRED), "kb": (NUM, REQUIRED),
        "fcr": (NUM, REQUIRED), "fcs": (NUM, REQUIRED), "tct": (NUM, REQUIRED), "tcb": (NUM, REQUIRED),
        "gamma_n": (NUM, 0.0), "gamma_s": (NUM, 0.0), "gamma_r": (NUM, 0.0), "gamma_t": (NUM, 0.0),
        "smooth": (BOOL, False), "normalize": (BOOL, False),
        "contact_hooke_stiffness": (NUM, None),
    },
}
# Defaults of the other tables: key -> value.
SIMULATION_DEFAULTS = {"gravity": [0.0, 0.0, 0.0], "local_damping": 0.0, "damp_gravity": True, "drive": "velocity"}
PARTICLE_DEFAULTS = {"motion": "driven", "velocity": [0.0, 0.0, 0.0], "angular_velocity": [0.0, 0.0, 0.0]}
# A phase's velocity and angular_velocity tables name the particles they drive; a driven particle not named gets
# PHASE_UNNAMED_PARTICLE.
PHASE_DEFAULTS = {"velocity": {}, "angular_velocity": {}, "continue_run": False, "stage": False}
PHASE_UNNAMED_PARTICLE = [0.0, 0.0, 0.0]
OUTPUT_DEFAULTS = {"every": 1, "particles": "all", "pairs": "all"}

# YADE material keys that [law.particle_1] may override (the material of particle 1)
YADE_MATERIAL_KEYS = ("young", "poisson", "friction_angle", "normal_cohesion", "shear_cohesion", "alpha_kr",
                      "alpha_ktw", "eta_roll", "eta_twist", "fragile", "is_cohesive", "moment_rotation_law",
                      "tensile_strength", "cohesion", "residual_friction_angle", "type")

CHOICES = {
    ("liggghts_hooke", "cohesion"): ("off", "sjkr"), ("liggghts_hertz", "cohesion"): ("off", "sjkr"),
    ("liggghts_hooke", "rolling"): ("off", "epsd2", "cdt"), ("liggghts_hertz", "rolling"): ("off", "epsd2", "cdt"),
    ("lammps_granular", "normal"): ("hooke", "hertz", "hertz/material"),
    ("lammps_granular", "damping"): ("velocity", "viscoelastic", "mass_velocity", "tsuji", "coeff_restitution"),
    ("lammps_granular", "tangential"): ("linear_history", "mindlin", "linear_nohistory"),
    ("lammps_granular", "rolling"): ("none", "sds"),
    ("lammps_granular", "twisting"): ("none", "marshall", "sds"),
}

BREAK_MODES = {
    "yade_cohfrict": ("tension", "shear", "plastic_tension"),
    "yade_jcfpm": ("tension", "shear"),
    "lammps_bpm_rotational": ("tension", "shear", "bending", "twisting"),
}


# [simulation] drive: how LIGGGHTS and LAMMPS drive the driven atoms. "velocity": LIGGGHTS fix move variable,
# LAMMPS set velocities on atoms of mass 1e23 (x += v dt); "move_linear": fix move linear, made for each run
# (x = x0 + v (n - n0) dt).
DRIVES = ("velocity", "move_linear")


class CaseError(Exception):
    pass


class Case:
    """A validated case. Attributes: name, path, sha256, description, law, peers, dt, gravity,
    local_damping, damp_gravity, particles (list of dicts), bonds, params, particle_1, phases,
    every, expect, nsteps, assembly (more than two particles)."""

    def phase_starts(self):
        s, out = 0, []
        for ph in self.phases:
            out.append(s)
            s += ph["steps"]
        return out

    def driven(self):
        return [i for i, p in enumerate(self.particles) if p["motion"] == "driven"]

    @property
    def selective(self):
        """An assembly whose [output] chooses what is recorded (particles, pairs, curve): a specimen-scale case,
        whose peer records only the steps of peer_steps(), and the curve at every step."""
        return getattr(self, "curve", None) is not None or getattr(self, "output_particles", None) is not None \
            or getattr(self, "output_pairs", "all") != "all"

    def peer_steps(self):
        """The steps a peer records: every step, or for a selective case the recorded steps (0, every, ... and
        the last) and the step after each (the integration check needs consecutive steps)."""
        if not self.selective:
            return list(range(self.nsteps + 1))
        rec = [s for s in range(self.nsteps + 1) if s % self.every == 0 or s == self.nsteps]
        return sorted(set(rec) | set(s + 1 for s in rec if s < self.nsteps))

    def free(self):
        return [i for i, p in enumerate(self.particles) if p["motion"] == "free"]


def _err(path, key, msg):
    raise CaseError("%s: %s: %s" % (path, key, msg))


def _table(path, d, where, known):
    if not isinstance(d, dict):
        _err(path, where, "must be a table")
    for k in d:
        if k not in known:
            _err(path, "%s.%s" % (where, k) if where else k,
                 "unknown key (known: %s)" % ", ".join(sorted(known)))


def _num(path, key, v, lo=None, lo_open=False, hi=None):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        _err(path, key, "must be a number, not %r" % (v,))
    v = float(v)
    if not math.isfinite(v):
        _err(path, key, "must be finite")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        _err(path, key, "must be %s %g" % (">" if lo_open else ">=", lo))
    if hi is not None and v > hi:
        _err(path, key, "must be <= %g" % hi)
    return v


def _vec(path, key, v):
    if not isinstance(v, list) or len(v) != 3:
        _err(path, key, "must be a vector of three numbers")
    return [_num(path, "%s[%d]" % (key, i), c) for i, c in enumerate(v)]


def _kind(path, key, kind, v):
    if kind == NUM:
        return _num(path, key, v)
    if kind == BOOL:
        if not isinstance(v, bool):
            _err(path, key, "must be true or false")
        return v
    if kind == STR:
        if not isinstance(v, str):
            _err(path, key, "must be a string")
        return v
    if kind == INT:
        if isinstance(v, bool) or not isinstance(v, int):
            _err(path, key, "must be an integer")
        return v
    raise AssertionError(kind)


def _per_particle(path, key, d, n):
    """{ "1" = [..] } -> {1: [..]}"""
    if not isinstance(d, dict):
        _err(path, key, "must be an inline table { id = [x, y, z] }")
    out = {}
    for k, v in d.items():
        if not k.isdigit() or int(k) >= n:
            _err(path, "%s.%s" % (key, k), "not a particle id (0..%d)" % (n - 1))
        out[int(k)] = _vec(path, "%s.%s" % (key, k), v)
    return out


def load(path):
    with open(path, "rb") as fh:
        raw = fh.read()
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise CaseError("%s: not valid TOML: %s" % (path, e))
    c = Case()
    c.path = path
    c.name = os.path.splitext(os.path.basename(path))[0]
    c.sha256 = hashlib.sha256(raw).hexdigest()
    _table(path, doc, "", {"case", "simulation", "particle", "bonds", "law", "phase", "output", "expect", "periodic"})
    for t in ("case", "simulation", "particle", "law", "phase"):
        if t not in doc:
            _err(path, t, "missing table")

    cs = doc["case"]
    _table(path, cs, "case", {"description", "law", "peers"})
    for k in ("description", "law", "peers"):
        if k not in cs:
            _err(path, "case." + k, "required")
    c.description = _kind(path, "case.description", STR, cs["description"])
    c.law = _kind(path, "case.law", STR, cs["law"])
    if c.law not in FAMILIES:
        _err(path, "case.law", "unknown law family %r (known: %s)" % (c.law, ", ".join(FAMILIES)))
    if not isinstance(cs["peers"], list) or not cs["peers"]:
        _err(path, "case.peers", "must be a non-empty list of peer names")
    c.peers = []
    for p in cs["peers"]:
        if p not in PEERS:
            _err(path, "case.peers", "unknown peer %r (known: %s)" % (p, ", ".join(PEERS)))
        if FAMILIES[c.law] != p:
            _err(path, "case.peers", "law %s exists only in %s, not in %s" % (c.law, FAMILIES[c.law], p))
        c.peers.append(p)

    sim = doc["simulation"]
    _table(path, sim, "simulation", {"dt", "gravity", "local_damping", "damp_gravity", "drive"})
    if "dt" not in sim:
        _err(path, "simulation.dt", "required")
    c.dt = _num(path, "simulation.dt", sim["dt"], lo=0.0, lo_open=True)
    c.gravity = _vec(path, "simulation.gravity", sim.get("gravity", SIMULATION_DEFAULTS["gravity"]))
    c.local_damping = _num(path, "simulation.local_damping", sim.get("local_damping", SIMULATION_DEFAULTS["local_damping"]), lo=0.0, hi=0.999)
    c.damp_gravity = _kind(path, "simulation.damp_gravity", BOOL, sim.get("damp_gravity", SIMULATION_DEFAULTS["damp_gravity"]))
    c.drive = _kind(path, "simulation.drive", STR, sim.get("drive", SIMULATION_DEFAULTS["drive"]))
    if c.drive not in DRIVES:
        _err(path, "simulation.drive", "one of %s, not %r" % (", ".join(DRIVES), c.drive))

    c.periodic = None
    if "periodic" in doc:
        pt = doc["periodic"]
        _table(path, pt, "periodic", {"size"})
        if "size" not in pt:
            _err(path, "periodic.size", "required")
        size = _vec(path, "periodic.size", pt["size"])
        if any(not x > 0.0 for x in size):
            _err(path, "periodic.size", "every edge must be > 0 m")
        # A cell [0, size) periodic on all three axes, the one form every peer has (YADE's cell starts at 0).
        c.periodic = size

    parts = doc["particle"]
    if not isinstance(parts, list) or not 2 <= len(parts) <= MAX_PARTICLES:
        _err(path, "particle", "2 to %d [[particle]] tables are supported (two: a single contact or bond; "
                               "more: an assembly), not %s" % (MAX_PARTICLES, len(parts) if isinstance(parts, list) else 0))
    n = len(parts)
    c.assembly = n > 2
    c.particles = []
    for i, p in enumerate(parts):
        w = "particle[%d]" % i
        _table(path, p, w, {"radius", "position", "density", "motion", "velocity", "angular_velocity"})
        for k in ("radius", "position", "density"):
            if k not in p:
                _err(path, w + "." + k, "required")
        q = {"radius": _num(path, w + ".radius", p["radius"], lo=0.0, lo_open=True),
             "position": _vec(path, w + ".position", p["position"]),
             "density": _num(path, w + ".density", p["density"], lo=0.0, lo_open=True),
             "motion": p.get("motion", PARTICLE_DEFAULTS["motion"])}
        if q["motion"] not in ("driven", "free", "frozen"):
            _err(path, w + ".motion", "must be \"driven\", \"free\" or \"frozen\"")
        if q["motion"] == "frozen" and (not c.law.startswith("liggghts_") or n != 2):
            _err(path, w + ".motion", "\"frozen\" (a LIGGGHTS atom with a velocity, in no integrating fix) is for "
                                      "two-particle liggghts_* cases")
        if q["motion"] == "driven" and ("velocity" in p or "angular_velocity" in p):
            _err(path, w, "a driven particle takes its velocities from the [[phase]] tables, not velocity/angular_velocity")
        q["velocity"] = _vec(path, w + ".velocity", p.get("velocity", PARTICLE_DEFAULTS["velocity"]))
        q["angular_velocity"] = _vec(path, w + ".angular_velocity", p.get("angular_velocity", PARTICLE_DEFAULTS["angular_velocity"]))
        c.particles.append(q)

    c.bonds = []
    c.detection_factor = None
    if "bonds" in doc:
        _table(path, doc["bonds"], "bonds", {"pairs", "detection_factor"})
        pairs = doc["bonds"].get("pairs", [])
        if "detection_factor" in doc["bonds"]:
            c.detection_factor = _num(path, "bonds.detection_factor", doc["bonds"]["detection_factor"], lo=1.0)
            if not (c.assembly and c.law in ("yade_cohfrict", "yade_jcfpm")):
                _err(path, "bonds.detection_factor", "is for assemblies (3 or more particles) of yade_cohfrict or "
                                                     "yade_jcfpm")
            if pairs:
                _err(path, "bonds.detection_factor", "and bonds.pairs are two ways of making the bonds: give one")
            if c.periodic is not None:
                _err(path, "bonds.detection_factor", "is not generated in a periodic cell (list the bonds)")
            c.bonds = detection_factor_bonds(c.particles, c.detection_factor)
            if not c.bonds:
                _err(path, "bonds.detection_factor", "bonds no pair of these particles")
        elif not c.assembly:
            if pairs not in ([], [[0, 1]]):
                _err(path, "bonds.pairs", "must be [] or [[0, 1]]")
            c.bonds = [tuple(x) for x in pairs]
        else:
            c.bonds = _bond_pairs(path, pairs, n)
    if c.bonds and c.law not in BONDED_FAMILIES:
        _err(path, "bonds.pairs", "law %s has no bonds" % c.law)
    if c.law in ("yade_cohfrict", "lammps_bpm_rotational") and not c.bonds:
        _err(path, "bonds.pairs", "law %s needs the bond [[0, 1]]" % c.law if not c.assembly
             else "law %s needs at least one bond" % c.law)

    law = dict(doc["law"])
    p1 = law.pop("particle_1", None)
    keys = LAW_KEYS[c.law]
    _table(path, law, "law", set(keys) | ({"particle_1"} if c.law.startswith("yade") else set()))
    c.params = {}
    for k, (kind, default) in keys.items():
        if k in law:
            c.params[k] = _kind(path, "law." + k, kind, law[k])
        elif default is REQUIRED:
            _err(path, "law." + k, "required for law %s" % c.law)
        else:
            c.params[k] = default
        if (c.law, k) in CHOICES and c.params[k] not in CHOICES[(c.law, k)]:
            _err(path, "law." + k, "must be one of %s" % ", ".join(CHOICES[(c.law, k)]))
    c.particle_1 = {}
    if p1 is not None and c.assembly:
        _err(path, "law.particle_1", "an assembly has one material (law.particle_1 is for two-particle cases)")
    if p1 is not None:
        allowed = [k for k in YADE_MATERIAL_KEYS if k in keys]
        _table(path, p1, "law.particle_1", set(allowed))
        for k, v in p1.items():
            c.particle_1[k] = _kind(path, "law.particle_1." + k, keys[k][0], v)
    _check_law(path, c)

    phases = doc["phase"]
    if not isinstance(phases, list) or not phases:
        _err(path, "phase", "at least one [[phase]]")
    c.phases = []
    for k, ph in enumerate(phases):
        w = "phase[%d]" % k
        _table(path, ph, w, {"steps", "velocity", "angular_velocity", "continue_run", "stage"})
        if "steps" not in ph:
            _err(path, w + ".steps", "required")
        steps = _kind(path, w + ".steps", INT, ph["steps"])
        if steps < 1:
            _err(path, w + ".steps", "must be >= 1")
        v = _per_particle(path, w + ".velocity", ph.get("velocity", PHASE_DEFAULTS["velocity"]), n)
        om = _per_particle(path, w + ".angular_velocity", ph.get("angular_velocity", PHASE_DEFAULTS["angular_velocity"]), n)
        for i in list(v) + list(om):
            if c.particles[i]["motion"] != "driven":
                _err(path, w, "particle %d is %s: its motion cannot be prescribed" % (i, c.particles[i]["motion"]))
        cont = _kind(path, w + ".continue_run", BOOL, ph.get("continue_run", PHASE_DEFAULTS["continue_run"]))
        stage = _kind(path, w + ".stage", BOOL, ph.get("stage", PHASE_DEFAULTS["stage"]))
        if stage and (k == 0 or not c.law.startswith("yade_") or c.assembly):
            _err(path, w + ".stage", "a YADE stage (its own O.run, the velocities set before it) starts a later "
                                     "phase of a two-particle yade_* case (LIGGGHTS and LAMMPS phases are runs already)")
        c.phases.append({"steps": steps,
                         "velocity": [v.get(i, PHASE_UNNAMED_PARTICLE) for i in range(n)],
                         "angular_velocity": [om.get(i, PHASE_UNNAMED_PARTICLE) for i in range(n)],
                         "continue_run": cont, "stage": stage})
        if cont and k == 0:
            _err(path, w + ".continue_run", "the first phase starts the first run")
        if cont and c.phases[-1]["angular_velocity"] != c.phases[-2]["angular_velocity"]:
            _err(path, w + ".continue_run", "a phase that continues a run cannot change angular velocities "
                                             "(LIGGGHTS sets spins only between runs)")
    c.nsteps = sum(ph["steps"] for ph in c.phases)
    if c.drive == "move_linear":
        if c.law not in ("liggghts_hooke", "liggghts_hertz", "lammps_granular") + tuple(CLASSIC_STYLES) or c.assembly:
            _err(path, "simulation.drive", "\"move_linear\" is LIGGGHTS's and LAMMPS's fix move linear, for two-particle "
                                           "liggghts_*, lammps_granular and lammps_gran_* cases (bpm/rotational atoms need their "
                                           "orientation integrated)")
        if any(ph["continue_run"] for ph in c.phases):
            _err(path, "simulation.drive", "\"move_linear\" takes one velocity per run: no phase may continue_run")

    out = doc.get("output", {})
    _table(path, out, "output", {"every", "particles", "pairs", "curve"})
    c.every = _kind(path, "output.every", INT, out.get("every", OUTPUT_DEFAULTS["every"]))
    if c.every < 1:
        _err(path, "output.every", "must be >= 1")
    # What the reference records (specimen-scale assemblies keep their files small): the particles listed (default
    # "all"), the pairs ("all" or "none"), and the curve: the summed force on the listed particles at every step.
    c.output_particles = None
    c.output_pairs = OUTPUT_DEFAULTS["pairs"]
    c.curve = None
    if out.get("particles", OUTPUT_DEFAULTS["particles"]) != "all":
        c.output_particles = _ids(path, "output.particles", out["particles"], n)
    if "pairs" in out:
        if out["pairs"] not in ("all", "none"):
            _err(path, "output.pairs", 'must be "all" or "none"')
        c.output_pairs = out["pairs"]
    if "curve" in out:
        c.curve = _ids(path, "output.curve", out["curve"], n)
    if (c.output_particles is not None or c.output_pairs != "all" or c.curve is not None) and not c.assembly:
        _err(path, "output", "particles, pairs and curve are for assemblies")

    c.expect = None
    if "expect" in doc:
        e = doc["expect"]
        _table(path, e, "expect", {"breaks"})
        c.expect = {"breaks": []}
        for k, b in enumerate(e.get("breaks", [])):
            w = "expect.breaks[%d]" % k
            _table(path, b, w, {"step", "mode"})
            if "step" not in b or "mode" not in b:
                _err(path, w, "needs step and mode")
            if c.law not in BREAK_MODES or b["mode"] not in BREAK_MODES[c.law]:
                _err(path, w + ".mode", "law %s has break modes %s" % (c.law, ", ".join(BREAK_MODES.get(c.law, ())) or "none"))
            c.expect["breaks"].append({"step": _kind(path, w + ".step", INT, b["step"]), "mode": b["mode"]})
        if len(c.expect["breaks"]) > 1:
            _err(path, "expect.breaks", "a single bond breaks at most once")
        if c.assembly and c.expect["breaks"]:
            _err(path, "expect.breaks", "an assembly can only declare breaks = [] (no bond breaks); the placement "
                                        "check of a break is written for a single bond")
    return c


# Specimen-scale cases reach a few thousand grains (the benchmark replays of docs/performance.md: 1,963).
MAX_PARTICLES = 5000


def _ids(path, where, v, n):
    """A non-empty list of distinct particle ids in 0..n-1, sorted."""
    if not isinstance(v, list) or not v or any(not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < n
                                               for i in v) or len(set(v)) != len(v):
        _err(path, where, "a non-empty list of distinct particle ids (0..%d), or \"all\"" % (n - 1))
    return sorted(v)


def detection_factor_bonds(particles, factor):
    """The pairs YADE's Ig2_Sphere_Sphere_ScGeom makes interactions at iteration 0 under interactionDetectionFactor
    `factor`: (factor (R1 + R2))^2 - |x2 - x1|^2 >= 0, as sorted (a, b) tuples (the bonds of a JCFpm or CohFrict
    assembly of one cohesive material)."""
    out = []
    for a, p in enumerate(particles):
        for b in range(a + 1, len(particles)):
            q = particles[b]
            d = [q["position"][k] - p["position"][k] for k in range(3)]
            reach = factor * (p["radius"] + q["radius"])
            if reach * reach - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) >= 0:
                out.append((a, b))
    return out


def _bond_pairs(path, pairs, n):
    """An assembly's bonds: a list of distinct [i, j], i != j, ids in 0..n-1; returned as sorted (min, max) tuples
    in the order given."""
    if not isinstance(pairs, list):
        _err(path, "bonds.pairs", "must be a list of [i, j] pairs")
    out, seen = [], set()
    for k, pr in enumerate(pairs):
        w = "bonds.pairs[%d]" % k
        if not isinstance(pr, list) or len(pr) != 2 or any(isinstance(x, bool) or not isinstance(x, int) for x in pr):
            _err(path, w, "must be a pair of particle ids [i, j], not %r" % (pr,))
        i, j = pr
        if not (0 <= i < n and 0 <= j < n):
            _err(path, w, "not a pair of particle ids (0..%d): %r" % (n - 1, pr))
        if i == j:
            _err(path, w, "a particle cannot be bonded to itself: %r" % (pr,))
        key = (min(i, j), max(i, j))
        if key in seen:
            _err(path, w, "the bond %r is listed twice" % (list(key),))
        seen.add(key)
        out.append(key)
    return out


POSITIVE = ("young", "kn", "kr", "ks", "kt", "kb", "fcr", "fcs", "tct", "tcb", "normal_stiffness", "tangential_stiffness",
            "characteristic_velocity", "neighbor_skin", "restitution", "rolling_stiffness", "twisting_stiffness",
            "contact_hooke_stiffness")
NON_NEGATIVE = ("friction", "xmu", "friction_angle", "rolling_friction", "twisting_friction", "normal_damping",
                "tangential_damping", "rolling_damping", "twisting_damping", "gamma_n", "gamma_s", "gamma_r", "gamma_t",
                "cohesion_energy_density", "tensile_strength", "cohesion")


def _check_law(path, c):
    p = c.params
    for src, prefix in ((p, "law."), (c.particle_1, "law.particle_1.")):
        for k, v in src.items():
            if v is None or isinstance(v, (bool, str)):
                continue
            if k in POSITIVE and not v > 0:
                _err(path, prefix + k, "must be > 0")
            if k in NON_NEGATIVE and v < 0:
                _err(path, prefix + k, "must be >= 0")
    if c.law == "yade_frict" and not (p["poisson"] > 0 and c.particle_1.get("poisson", 1.0) > 0):
        _err(path, "law.poisson", "must be > 0 for yade_frict (ks = 2 ksa ksb / (ksa + ksb) is 0/0 otherwise)")
    if c.law.startswith("liggghts") and not p["restitution"] <= 1.0:
        _err(path, "law.restitution", "must be in (0, 1]")
    if c.law.startswith("liggghts"):
        if p["cohesion"] == "sjkr" and p["cohesion_energy_density"] is None:
            _err(path, "law.cohesion_energy_density", "required with cohesion = \"sjkr\"")
        if p["rolling"] != "off" and p["rolling_friction"] is None:
            _err(path, "law.rolling_friction", "required with rolling = \"%s\"" % p["rolling"])
        for k in ("young",):
            if not 5e6 <= p[k] <= 1e9:
                _err(path, "law." + k, "LIGGGHTS refuses SI moduli outside 5e6..1e9 Pa")
    if c.law == "lammps_granular":
        if p["normal"] == "hertz/material":
            if p["young"] is None or p["poisson"] is None:
                _err(path, "law.young", "hertz/material needs young and poisson")
            if p["normal_stiffness"] is not None:
                _err(path, "law.normal_stiffness", "not used by hertz/material (it takes young, poisson)")
        else:
            if p["normal_stiffness"] is None:
                _err(path, "law.normal_stiffness", "required with normal = \"%s\"" % p["normal"])
            if p["young"] is not None or p["poisson"] is not None:
                _err(path, "law.young", "only hertz/material takes young and poisson")
        if p["tangential"] == "linear_history" and p["tangential_stiffness"] is None:
            _err(path, "law.tangential_stiffness", "required with linear_history")
        if p["tangential"] == "mindlin" and p["tangential_stiffness"] is None and p["normal"] != "hertz/material":
            _err(path, "law.tangential_stiffness", "mindlin without a stiffness (NULL: 8 G*) needs hertz/material")
        if p["rolling"] == "sds":
            for k in ("rolling_stiffness", "rolling_damping", "rolling_friction"):
                if p[k] is None:
                    _err(path, "law." + k, "required with rolling = \"sds\"")
        if p["twisting"] == "sds":
            for k in ("twisting_stiffness", "twisting_damping", "twisting_friction"):
                if p[k] is None:
                    _err(path, "law." + k, "required with twisting = \"sds\"")
        if p["twisting"] == "marshall" and p["tangential"] == "linear_nohistory":
            _err(path, "law.twisting", "marshall twisting needs a tangential model with a stiffness")
    if c.law in CLASSIC_STYLES:
        if p["dampflag"] not in (0, 1):
            _err(path, "law.dampflag", "must be 0 (no tangential damping) or 1")
        if p["xmu"] > 10000.0:
            _err(path, "law.xmu", "must be at most 10000 (LAMMPS refuses more)")
    if c.law == "lammps_bpm_rotational" and p["smooth"]:
        pass  # allowed (smooth yes scales every bond force by 1 - B^4); clean cases use false


def find_case(arg, root):
    """A case given as a path or as a name in fixtures/cases/."""
    if os.path.exists(arg):
        return arg
    p = os.path.join(root, "fixtures", "cases", arg + ".toml")
    if os.path.exists(p):
        return p
    raise CaseError("no case %r (neither a file nor fixtures/cases/%s.toml)" % (arg, arg))


def defaults():
    """Every default of the case format, as data: per table the value of each key a case may leave out (None: the
    key is optional and has no value when absent); per law family the same for [law]. Required keys are not
    listed."""
    return {
        "simulation": SIMULATION_DEFAULTS,
        "particle": PARTICLE_DEFAULTS,
        "phase": PHASE_DEFAULTS,
        "phase_unnamed_particle": PHASE_UNNAMED_PARTICLE,
        "output": OUTPUT_DEFAULTS,
        "law": {family: {k: d for k, (_, d) in keys.items() if d is not REQUIRED} for family, keys in LAW_KEYS.items()},
    }


def defaults_json():
    """defaults() as the text of case_defaults.json."""
    return json.dumps(defaults(), indent=1, sort_keys=True) + "\n"


# next to the package, in scripts/crosscheck/ (src/crosscheck/case.rs includes it from there)
DEFAULTS_FILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "case_defaults.json")

if __name__ == "__main__":
    if sys.argv[1:] == ["--write-defaults"]:
        with open(DEFAULTS_FILE, "w") as fh:
            fh.write(defaults_json())
    elif sys.argv[1:] == ["--defaults"]:
        sys.stdout.write(defaults_json())
    else:
        sys.exit("usage: caseio.py --defaults (print the case format's defaults as JSON) | --write-defaults "
                 "(write them to case_defaults.json)")
