//! The checks of a case file, as strict as `scripts/crosscheck/bondlab_xc/caseio.py`
//! (the validator of record): the same tables and keys (unknown ones
//! refused), the same required keys, kinds and ranges, the same limits on
//! the particles, bonds, phases and output. A case that passes here can be
//! indexed without a bound check by the scene builders; one that fails is
//! refused with the file and the key named, never with a panic.

use super::Case;
use toml::Value;

/// Largest number of `[[particle]]` tables (caseio.py's MAX_PARTICLES).
pub const MAX_PARTICLES: usize = 5000;

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Num,
    Bool,
    Str,
    Int,
}
use Kind::*;

/// A law parameter: name, kind, required.
type Key = (&'static str, Kind, bool);

const YADE_COMMON: &[Key] = &[
    ("young", Num, true),
    ("poisson", Num, true),
    ("friction_angle", Num, true),
];

fn law_keys(law: &str) -> Option<Vec<Key>> {
    let own: &[Key] = match law {
        "yade_frict" => &[("avoid_granular_ratcheting", Bool, false)],
        "yade_cohfrict" => &[
            ("normal_cohesion", Num, true),
            ("shear_cohesion", Num, true),
            ("alpha_kr", Num, false),
            ("alpha_ktw", Num, false),
            ("eta_roll", Num, false),
            ("eta_twist", Num, false),
            ("fragile", Bool, false),
            ("is_cohesive", Bool, false),
            ("moment_rotation_law", Bool, true),
            ("incremental_form", Bool, false),
            ("unp_max", Num, false),
            ("avoid_granular_ratcheting", Bool, false),
        ],
        "yade_jcfpm" => &[
            ("tensile_strength", Num, true),
            ("cohesion", Num, true),
            ("residual_friction_angle", Num, false),
            ("type", Int, false),
            ("avoid_granular_ratcheting", Bool, false),
            ("never_erase", Bool, false),
        ],
        "liggghts_hooke" | "liggghts_hertz" => &[
            ("young", Num, true),
            ("poisson", Num, true),
            ("restitution", Num, true),
            ("friction", Num, true),
            ("cohesion", Str, false),
            ("cohesion_energy_density", Num, false),
            ("rolling", Str, false),
            ("rolling_friction", Num, false),
            ("limit_force", Bool, false),
            ("tangential_damping", Bool, false),
            ("torsion_torque", Bool, false),
            ("tangential_reduce", Bool, false),
            ("neighbor_skin", Num, true),
        ],
        "lammps_granular" => &[
            ("normal", Str, true),
            ("normal_stiffness", Num, false),
            ("young", Num, false),
            ("poisson", Num, false),
            ("damping", Str, true),
            ("normal_damping", Num, true),
            ("tangential", Str, true),
            ("tangential_stiffness", Num, false),
            ("tangential_damping", Num, true),
            ("friction", Num, true),
            ("rolling", Str, false),
            ("rolling_stiffness", Num, false),
            ("rolling_damping", Num, false),
            ("rolling_friction", Num, false),
            ("twisting", Str, false),
            ("twisting_stiffness", Num, false),
            ("twisting_damping", Num, false),
            ("twisting_friction", Num, false),
            ("limit_damping", Bool, false),
        ],
        "lammps_gran_hooke" | "lammps_gran_hooke_history" | "lammps_gran_hertz_history" => &[
            ("kn", Num, true),
            ("kt", Num, false),
            ("gamma_n", Num, true),
            ("gamma_t", Num, false),
            ("xmu", Num, true),
            ("dampflag", Int, true),
            ("limit_damping", Bool, false),
        ],
        "lammps_bpm_rotational" => &[
            ("kr", Num, true),
            ("ks", Num, true),
            ("kt", Num, true),
            ("kb", Num, true),
            ("fcr", Num, true),
            ("fcs", Num, true),
            ("tct", Num, true),
            ("tcb", Num, true),
            ("gamma_n", Num, false),
            ("gamma_s", Num, false),
            ("gamma_r", Num, false),
            ("gamma_t", Num, false),
            ("smooth", Bool, false),
            ("normalize", Bool, false),
            ("contact_hooke_stiffness", Num, false),
        ],
        _ => return None,
    };
    let mut keys: Vec<Key> = if law.starts_with("yade") {
        YADE_COMMON.to_vec()
    } else {
        Vec::new()
    };
    keys.extend_from_slice(own);
    if law == "liggghts_hooke" {
        keys.push(("characteristic_velocity", Num, true));
        keys.push(("kt_to_kn", Bool, false));
    }
    Some(keys)
}

/// The peer that has each law family.
fn family_peer(law: &str) -> Option<&'static str> {
    Some(match law {
        "yade_frict" | "yade_cohfrict" | "yade_jcfpm" => "yade",
        "liggghts_hooke" | "liggghts_hertz" => "liggghts",
        "lammps_granular"
        | "lammps_bpm_rotational"
        | "lammps_gran_hooke"
        | "lammps_gran_hooke_history"
        | "lammps_gran_hertz_history" => "lammps",
        _ => return None,
    })
}

fn choices(law: &str, key: &str) -> Option<&'static [&'static str]> {
    let liggghts = law.starts_with("liggghts");
    Some(match key {
        "cohesion" if liggghts => &["off", "sjkr"],
        "rolling" if liggghts => &["off", "epsd2", "cdt"],
        "normal" if law == "lammps_granular" => &["hooke", "hertz", "hertz/material"],
        "damping" if law == "lammps_granular" => &[
            "velocity",
            "viscoelastic",
            "mass_velocity",
            "tsuji",
            "coeff_restitution",
        ],
        "tangential" if law == "lammps_granular" => &["linear_history", "mindlin", "linear_nohistory"],
        "rolling" if law == "lammps_granular" => &["none", "sds"],
        "twisting" if law == "lammps_granular" => &["none", "marshall", "sds"],
        _ => return None,
    })
}

fn break_modes(law: &str) -> &'static [&'static str] {
    match law {
        "yade_cohfrict" => &["tension", "shear", "plastic_tension"],
        "yade_jcfpm" => &["tension", "shear"],
        "lammps_bpm_rotational" => &["tension", "shear", "bending", "twisting"],
        _ => &[],
    }
}

const POSITIVE: &[&str] = &[
    "young",
    "kn",
    "kr",
    "ks",
    "kt",
    "kb",
    "fcr",
    "fcs",
    "tct",
    "tcb",
    "normal_stiffness",
    "tangential_stiffness",
    "characteristic_velocity",
    "neighbor_skin",
    "restitution",
    "rolling_stiffness",
    "twisting_stiffness",
    "contact_hooke_stiffness",
];
const NON_NEGATIVE: &[&str] = &[
    "friction",
    "xmu",
    "friction_angle",
    "rolling_friction",
    "twisting_friction",
    "normal_damping",
    "tangential_damping",
    "rolling_damping",
    "twisting_damping",
    "gamma_n",
    "gamma_s",
    "gamma_r",
    "gamma_t",
    "cohesion_energy_density",
    "tensile_strength",
    "cohesion",
];
const YADE_MATERIAL_KEYS: &[&str] = &[
    "young",
    "poisson",
    "friction_angle",
    "normal_cohesion",
    "shear_cohesion",
    "alpha_kr",
    "alpha_ktw",
    "eta_roll",
    "eta_twist",
    "fragile",
    "is_cohesive",
    "moment_rotation_law",
    "tensile_strength",
    "cohesion",
    "residual_friction_angle",
    "type",
];

struct Check<'a> {
    path: String,
    _case: &'a Case,
}

type R<T> = Result<T, String>;

impl Check<'_> {
    fn err<T>(&self, key: &str, msg: impl std::fmt::Display) -> R<T> {
        Err(format!("{}: `{key}`: {msg}", self.path))
    }

    fn table<'v>(&self, v: &'v Value, at: &str, known: &[&str]) -> R<&'v toml::Table> {
        let t = match v.as_table() {
            Some(t) => t,
            None => return self.err(if at.is_empty() { "(file)" } else { at }, "must be a table"),
        };
        for k in t.keys() {
            if !known.contains(&k.as_str()) {
                let mut names = known.to_vec();
                names.sort_unstable();
                let key = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                return self.err(&key, format!("unknown key (known: {})", names.join(", ")));
            }
        }
        Ok(t)
    }

    fn num(&self, key: &str, v: &Value) -> R<f64> {
        let x = match v {
            Value::Float(f) => *f,
            Value::Integer(i) => *i as f64,
            _ => return self.err(key, format!("must be a number, not {v}")),
        };
        if !x.is_finite() {
            return self.err(key, "must be finite");
        }
        Ok(x)
    }

    fn num_range(&self, key: &str, v: &Value, lo: f64, lo_open: bool, hi: Option<f64>) -> R<f64> {
        let x = self.num(key, v)?;
        if x < lo || (lo_open && x == lo) {
            return self.err(key, format!("must be {} {lo}", if lo_open { ">" } else { ">=" }));
        }
        if let Some(hi) = hi
            && x > hi
        {
            return self.err(key, format!("must be <= {hi}"));
        }
        Ok(x)
    }

    fn vec3(&self, key: &str, v: &Value) -> R<()> {
        match v.as_array() {
            Some(a) if a.len() == 3 => {
                for (i, c) in a.iter().enumerate() {
                    self.num(&format!("{key}[{i}]"), c)?;
                }
                Ok(())
            }
            _ => self.err(key, "must be a vector of three numbers"),
        }
    }

    fn kind(&self, key: &str, kind: Kind, v: &Value) -> R<()> {
        match kind {
            Num => self.num(key, v).map(|_| ()),
            Bool if v.is_bool() => Ok(()),
            Bool => self.err(key, "must be true or false"),
            Str if v.is_str() => Ok(()),
            Str => self.err(key, "must be a string"),
            Int if v.is_integer() => Ok(()),
            Int => self.err(key, "must be an integer"),
        }
    }

    /// `{ "1" = [x, y, z] }`: the particle ids it names.
    fn per_particle(&self, key: &str, v: Option<&Value>, n: usize) -> R<Vec<usize>> {
        let Some(v) = v else { return Ok(Vec::new()) };
        let Some(t) = v.as_table() else {
            return self.err(key, "must be an inline table { id = [x, y, z] }");
        };
        let mut ids = Vec::new();
        for (k, x) in t {
            let id = k
                .parse::<usize>()
                .ok()
                .filter(|&i| i < n && k.bytes().all(|b| b.is_ascii_digit()));
            let Some(id) = id else {
                return self.err(&format!("{key}.{k}"), format!("not a particle id (0..{})", n - 1));
            };
            self.vec3(&format!("{key}.{k}"), x)?;
            ids.push(id);
        }
        Ok(ids)
    }

    fn ids(&self, key: &str, v: &Value, n: usize) -> R<()> {
        let ok = v.as_array().is_some_and(|a| {
            let mut seen = std::collections::HashSet::new();
            !a.is_empty()
                && a.iter().all(|i| {
                    i.as_integer()
                        .is_some_and(|i| i >= 0 && (i as usize) < n && seen.insert(i))
                })
        });
        if ok {
            Ok(())
        } else {
            self.err(
                key,
                format!("a non-empty list of distinct particle ids (0..{}), or \"all\"", n - 1),
            )
        }
    }
}

/// Checks `case` as `caseio.py` does; the first problem found, with the
/// file and the key.
pub(crate) fn check(case: &Case) -> R<()> {
    let c = Check {
        path: case.path.display().to_string(),
        _case: case,
    };
    let doc = c.table(
        &case.doc,
        "",
        &[
            "case",
            "simulation",
            "particle",
            "bonds",
            "law",
            "phase",
            "output",
            "expect",
            "periodic",
        ],
    )?;
    for t in ["case", "simulation", "particle", "law", "phase"] {
        if !doc.contains_key(t) {
            return c.err(t, "missing table");
        }
    }

    // [case]
    let cs = c.table(&doc["case"], "case", &["description", "law", "peers"])?;
    for k in ["description", "law", "peers"] {
        if !cs.contains_key(k) {
            return c.err(&format!("case.{k}"), "required");
        }
    }
    c.kind("case.description", Str, &cs["description"])?;
    c.kind("case.law", Str, &cs["law"])?;
    let law = cs["law"].as_str().unwrap_or_default();
    let Some(home) = family_peer(law) else {
        return c.err(
            "case.law",
            format!(
                "unknown law family {law:?} (known: yade_frict, yade_cohfrict, yade_jcfpm, liggghts_hooke, \
                 liggghts_hertz, lammps_granular, lammps_gran_hooke, lammps_gran_hooke_history, \
                 lammps_gran_hertz_history, lammps_bpm_rotational)"
            ),
        );
    };
    let peers = cs["peers"].as_array().filter(|p| !p.is_empty());
    let Some(peers) = peers else {
        return c.err("case.peers", "must be a non-empty list of peer names");
    };
    for p in peers {
        match p.as_str() {
            Some(p @ ("yade" | "liggghts" | "lammps")) if p != home => {
                return c.err("case.peers", format!("law {law} exists only in {home}, not in {p}"));
            }
            Some("yade" | "liggghts" | "lammps") => {}
            _ => {
                return c.err(
                    "case.peers",
                    format!("unknown peer {p} (known: yade, liggghts, lammps)"),
                );
            }
        }
    }

    // [simulation]
    let sim = c.table(
        &doc["simulation"],
        "simulation",
        &["dt", "gravity", "local_damping", "damp_gravity", "drive"],
    )?;
    match sim.get("dt") {
        None => return c.err("simulation.dt", "required"),
        Some(v) => c.num_range("simulation.dt", v, 0.0, true, None)?,
    };
    if let Some(g) = sim.get("gravity") {
        c.vec3("simulation.gravity", g)?;
    }
    if let Some(d) = sim.get("local_damping") {
        c.num_range("simulation.local_damping", d, 0.0, false, Some(0.999))?;
    }
    if let Some(d) = sim.get("damp_gravity") {
        c.kind("simulation.damp_gravity", Bool, d)?;
    }
    let drive = match sim.get("drive") {
        None => "velocity",
        Some(d) => {
            c.kind("simulation.drive", Str, d)?;
            match d.as_str() {
                Some(name @ ("velocity" | "move_linear")) => name,
                other => {
                    return c.err(
                        "simulation.drive",
                        format!("one of velocity, move_linear, not {other:?}"),
                    );
                }
            }
        }
    };

    // [[particle]]
    let parts = doc["particle"].as_array();
    let n = parts.map_or(0, Vec::len);
    let Some(parts) = parts.filter(|p| (2..=MAX_PARTICLES).contains(&p.len())) else {
        return c.err(
            "particle",
            format!(
                "2 to {MAX_PARTICLES} [[particle]] tables are supported (two: a single contact or bond; more: an \
                 assembly), not {n}"
            ),
        );
    };
    let assembly = n > 2;
    // The motion of each particle: "driven" (the phases set it), "free" or
    // "frozen" (its own velocity, seen by the laws, and no integration).
    let mut motion = vec!["driven"; n];
    for (i, p) in parts.iter().enumerate() {
        let w = format!("particle[{i}]");
        let t = c.table(
            p,
            &w,
            &[
                "radius",
                "position",
                "density",
                "motion",
                "velocity",
                "angular_velocity",
            ],
        )?;
        for k in ["radius", "position", "density"] {
            if !t.contains_key(k) {
                return c.err(&format!("{w}.{k}"), "required");
            }
        }
        c.num_range(&format!("{w}.radius"), &t["radius"], 0.0, true, None)?;
        c.vec3(&format!("{w}.position"), &t["position"])?;
        c.num_range(&format!("{w}.density"), &t["density"], 0.0, true, None)?;
        match t.get("motion").map(|m| m.as_str()) {
            None | Some(Some("driven")) => {}
            Some(Some("free")) => motion[i] = "free",
            Some(Some("frozen")) => motion[i] = "frozen",
            Some(_) => return c.err(&format!("{w}.motion"), "must be \"driven\", \"free\" or \"frozen\""),
        }
        if motion[i] == "frozen" && (!law.starts_with("liggghts_") || n != 2) {
            return c.err(
                &format!("{w}.motion"),
                "\"frozen\" (a LIGGGHTS atom with a velocity, in no integrating fix) is for two-particle liggghts_* \
                 cases",
            );
        }
        if motion[i] == "driven" && (t.contains_key("velocity") || t.contains_key("angular_velocity")) {
            return c.err(
                &w,
                "a driven particle takes its velocities from the [[phase]] tables, not velocity/angular_velocity",
            );
        }
        for k in ["velocity", "angular_velocity"] {
            if let Some(v) = t.get(k) {
                c.vec3(&format!("{w}.{k}"), v)?;
            }
        }
    }

    // [bonds]
    let mut bonds = 0;
    let mut by_factor = false;
    if let Some(b) = doc.get("bonds") {
        let t = c.table(b, "bonds", &["pairs", "detection_factor"])?;
        if let Some(f) = t.get("detection_factor") {
            c.num_range("bonds.detection_factor", f, 1.0, false, None)?;
            if !(assembly && matches!(law, "yade_cohfrict" | "yade_jcfpm")) {
                return c.err(
                    "bonds.detection_factor",
                    "is for assemblies (3 or more particles) of yade_cohfrict or yade_jcfpm",
                );
            }
            if t.get("pairs").and_then(|p| p.as_array()).is_some_and(|p| !p.is_empty()) {
                return c.err(
                    "bonds.detection_factor",
                    "and bonds.pairs are two ways of making the bonds: give one",
                );
            }
            if doc.get("periodic").is_some() {
                return c.err(
                    "bonds.detection_factor",
                    "is not generated in a periodic cell (list the bonds)",
                );
            }
            by_factor = true;
        }
        let empty = Vec::new();
        let pairs = match t.get("pairs") {
            None => &empty,
            Some(p) => match p.as_array() {
                Some(p) => p,
                None => return c.err("bonds.pairs", "must be a list of [i, j] pairs"),
            },
        };
        let mut seen = std::collections::HashSet::new();
        for (k, pr) in pairs.iter().enumerate() {
            let w = format!("bonds.pairs[{k}]");
            let ij = pr
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| Some((a[0].as_integer()?, a[1].as_integer()?)));
            let Some((i, j)) = ij else {
                return c.err(&w, format!("must be a pair of particle ids [i, j], not {pr}"));
            };
            if !assembly && (i, j) != (0, 1) {
                return c.err("bonds.pairs", "must be [] or [[0, 1]]");
            }
            if !(0..n as i64).contains(&i) || !(0..n as i64).contains(&j) {
                return c.err(&w, format!("not a pair of particle ids (0..{}): {pr}", n - 1));
            }
            if i == j {
                return c.err(&w, format!("a particle cannot be bonded to itself: {pr}"));
            }
            if !seen.insert((i.min(j), i.max(j))) {
                return c.err(&w, format!("the bond [{}, {}] is listed twice", i.min(j), i.max(j)));
            }
        }
        bonds = pairs.len();
    }
    let bonded_family = matches!(law, "yade_cohfrict" | "yade_jcfpm" | "lammps_bpm_rotational");
    if bonds > 0 && !bonded_family {
        return c.err("bonds.pairs", format!("law {law} has no bonds"));
    }
    if matches!(law, "yade_cohfrict" | "lammps_bpm_rotational") && bonds == 0 && !by_factor {
        return c.err(
            "bonds.pairs",
            if assembly {
                format!("law {law} needs at least one bond")
            } else {
                format!("law {law} needs the bond [[0, 1]]")
            },
        );
    }

    // [law]
    check_law(&c, doc, law, assembly)?;

    // [[phase]]
    let phases = doc["phase"].as_array().filter(|p| !p.is_empty());
    let Some(phases) = phases else {
        return c.err("phase", "at least one [[phase]]");
    };
    let mut previous_spin: Option<Vec<(usize, String)>> = None;
    let mut total: u64 = 0;
    let mut any_continues = false;
    for (k, ph) in phases.iter().enumerate() {
        let w = format!("phase[{k}]");
        let t = c.table(
            ph,
            &w,
            &["steps", "velocity", "angular_velocity", "continue_run", "stage"],
        )?;
        let Some(steps) = t.get("steps") else {
            return c.err(&format!("{w}.steps"), "required");
        };
        c.kind(&format!("{w}.steps"), Int, steps)?;
        let steps = steps.as_integer().unwrap_or(0);
        if steps < 1 {
            return c.err(&format!("{w}.steps"), "must be >= 1");
        }
        total = match total.checked_add(steps as u64) {
            Some(t) => t,
            None => return c.err(&format!("{w}.steps"), "the phases' steps overflow"),
        };
        let v = c.per_particle(&format!("{w}.velocity"), t.get("velocity"), n)?;
        let om = c.per_particle(&format!("{w}.angular_velocity"), t.get("angular_velocity"), n)?;
        if let Some(&i) = v.iter().chain(&om).find(|&&i| motion[i] != "driven") {
            return c.err(
                &w,
                format!("particle {i} is {}: its motion cannot be prescribed", motion[i]),
            );
        }
        let cont = match t.get("continue_run") {
            None => false,
            Some(x) => {
                c.kind(&format!("{w}.continue_run"), Bool, x)?;
                x.as_bool() == Some(true)
            }
        };
        // The spins this phase prescribes, comparable with the previous one's.
        let mut spin: Vec<(usize, String)> = match t.get("angular_velocity").and_then(Value::as_table) {
            Some(s) => s
                .iter()
                .map(|(id, x)| (id.parse().unwrap_or(0), spin_text(x)))
                .filter(|(_, s)| s != "0,0,0")
                .collect(),
            None => Vec::new(),
        };
        spin.sort();
        if cont && k == 0 {
            return c.err(&format!("{w}.continue_run"), "the first phase starts the first run");
        }
        if cont && previous_spin.as_ref() != Some(&spin) {
            return c.err(
                &format!("{w}.continue_run"),
                "a phase that continues a run cannot change angular velocities (LIGGGHTS sets spins only between \
                 runs)",
            );
        }
        previous_spin = Some(spin);
        let stage = match t.get("stage") {
            None => false,
            Some(x) => {
                c.kind(&format!("{w}.stage"), Bool, x)?;
                x.as_bool() == Some(true)
            }
        };
        if stage && (k == 0 || !law.starts_with("yade_") || assembly) {
            return c.err(
                &format!("{w}.stage"),
                "a YADE stage (its own O.run, the velocities set before it) starts a later phase of a two-particle \
                 yade_* case (LIGGGHTS and LAMMPS phases are runs already)",
            );
        }
        any_continues |= cont;
    }
    if drive == "move_linear" {
        if !(matches!(law, "liggghts_hooke" | "liggghts_hertz" | "lammps_granular") || law.starts_with("lammps_gran_"))
            || assembly
        {
            return c.err(
                "simulation.drive",
                "\"move_linear\" is LIGGGHTS's and LAMMPS's fix move linear, for two-particle liggghts_*, \
                 lammps_granular and lammps_gran_* cases (bpm/rotational atoms need their orientation integrated)",
            );
        }
        if any_continues {
            return c.err(
                "simulation.drive",
                "\"move_linear\" takes one velocity per run: no phase may continue_run",
            );
        }
    }

    // [output]
    let empty = Value::Table(toml::Table::new());
    let out = c.table(
        doc.get("output").unwrap_or(&empty),
        "output",
        &["every", "particles", "pairs", "curve"],
    )?;
    if let Some(e) = out.get("every") {
        c.kind("output.every", Int, e)?;
        if e.as_integer().unwrap_or(0) < 1 {
            return c.err("output.every", "must be >= 1");
        }
    }
    let mut selective = false;
    if let Some(p) = out.get("particles")
        && p.as_str() != Some("all")
    {
        c.ids("output.particles", p, n)?;
        selective = true;
    }
    if let Some(p) = out.get("pairs") {
        match p.as_str() {
            Some("all") => {}
            Some("none") => selective = true,
            _ => return c.err("output.pairs", "must be \"all\" or \"none\""),
        }
    }
    if let Some(cv) = out.get("curve") {
        c.ids("output.curve", cv, n)?;
        selective = true;
    }
    if selective && !assembly {
        return c.err("output", "particles, pairs and curve are for assemblies");
    }

    // [periodic]: a cell [0, size) periodic on all three axes.
    if let Some(p) = doc.get("periodic") {
        let t = c.table(p, "periodic", &["size"])?;
        let Some(size) = t.get("size") else {
            return c.err("periodic.size", "required");
        };
        c.vec3("periodic.size", size)?;
        let edge = |x: &Value| x.as_float().or(x.as_integer().map(|i| i as f64));
        if size
            .as_array()
            .is_some_and(|a| a.iter().any(|x| edge(x).is_none_or(|e| e.is_nan() || e <= 0.0)))
        {
            return c.err("periodic.size", "every edge must be > 0 m");
        }
    }

    // [expect]
    if let Some(e) = doc.get("expect") {
        let t = c.table(e, "expect", &["breaks"])?;
        let empty = Vec::new();
        let breaks = match t.get("breaks") {
            None => &empty,
            Some(b) => match b.as_array() {
                Some(b) => b,
                None => return c.err("expect.breaks", "must be a list of { step, mode } tables"),
            },
        };
        for (k, b) in breaks.iter().enumerate() {
            let w = format!("expect.breaks[{k}]");
            let bt = c.table(b, &w, &["step", "mode"])?;
            let (Some(step), Some(mode)) = (bt.get("step"), bt.get("mode")) else {
                return c.err(&w, "needs step and mode");
            };
            let modes = break_modes(law);
            if !mode.as_str().is_some_and(|m| modes.contains(&m)) {
                let list = if modes.is_empty() {
                    "none".to_string()
                } else {
                    modes.join(", ")
                };
                return c.err(&format!("{w}.mode"), format!("law {law} has break modes {list}"));
            }
            c.kind(&format!("{w}.step"), Int, step)?;
        }
        if breaks.len() > 1 {
            return c.err("expect.breaks", "a single bond breaks at most once");
        }
        if assembly && !breaks.is_empty() {
            return c.err(
                "expect.breaks",
                "an assembly can only declare breaks = [] (no bond breaks); the placement check of a break is \
                 written for a single bond",
            );
        }
    }
    Ok(())
}

/// A spin vector as text, so that two phases' spins compare exactly.
fn spin_text(v: &Value) -> String {
    v.as_array()
        .map(|a| {
            a.iter()
                .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)).unwrap_or(0.0))
                .map(|x| if x == 0.0 { "0".to_string() } else { format!("{x:e}") })
                .collect::<Vec<_>>()
                .join(",")
        })
        .unwrap_or_default()
}

/// `[law]`: the family's keys, kinds, choices and ranges (caseio.py's
/// `_check_law`).
fn check_law(c: &Check, doc: &toml::Table, law: &str, assembly: bool) -> R<()> {
    let keys = law_keys(law).unwrap_or_default();
    let Some(t) = doc["law"].as_table() else {
        return c.err("law", "must be a table");
    };
    let yade = law.starts_with("yade");
    let mut known: Vec<&str> = keys.iter().map(|k| k.0).collect();
    if yade {
        known.push("particle_1");
    }
    c.table(&doc["law"], "law", &known)?;
    for &(k, kind, required) in &keys {
        match t.get(k) {
            Some(v) => c.kind(&format!("law.{k}"), kind, v)?,
            None if required => return c.err(&format!("law.{k}"), format!("required for law {law}")),
            None => {}
        }
        if let Some(ch) = choices(law, k) {
            let v = t.get(k).and_then(Value::as_str).unwrap_or(ch[0]);
            if !ch.contains(&v) {
                return c.err(&format!("law.{k}"), format!("must be one of {}", ch.join(", ")));
            }
        }
    }
    let empty = toml::Table::new();
    let p1 = match t.get("particle_1") {
        None => &empty,
        Some(_) if assembly => {
            return c.err(
                "law.particle_1",
                "an assembly has one material (law.particle_1 is for two-particle cases)",
            );
        }
        Some(v) => {
            let allowed: Vec<&str> = YADE_MATERIAL_KEYS
                .iter()
                .copied()
                .filter(|k| keys.iter().any(|x| x.0 == *k))
                .collect();
            let p1 = c.table(v, "law.particle_1", &allowed)?;
            for (k, v) in p1 {
                let kind = keys.iter().find(|x| x.0 == k).map_or(Num, |x| x.1);
                c.kind(&format!("law.particle_1.{k}"), kind, v)?;
            }
            p1
        }
    };
    for (src, prefix) in [(t, "law."), (p1, "law.particle_1.")] {
        for (k, v) in src {
            let Some(x) = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)) else {
                continue;
            };
            if POSITIVE.contains(&k.as_str()) && (x <= 0.0 || x.is_nan()) {
                return c.err(&format!("{prefix}{k}"), "must be > 0");
            }
            if NON_NEGATIVE.contains(&k.as_str()) && x < 0.0 {
                return c.err(&format!("{prefix}{k}"), "must be >= 0");
            }
        }
    }
    let num = |tab: &toml::Table, k: &str| {
        tab.get(k)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
    };
    let s = |k: &str, default: &'static str| t.get(k).and_then(Value::as_str).unwrap_or(default).to_string();
    if law == "yade_frict" && !(num(t, "poisson").unwrap_or(0.0) > 0.0 && num(p1, "poisson").unwrap_or(1.0) > 0.0) {
        return c.err(
            "law.poisson",
            "must be > 0 for yade_frict (ks = 2 ksa ksb / (ksa + ksb) is 0/0 otherwise)",
        );
    }
    if law.starts_with("liggghts") {
        if num(t, "restitution").is_some_and(|e| e > 1.0) {
            return c.err("law.restitution", "must be in (0, 1]");
        }
        if s("cohesion", "off") == "sjkr" && !t.contains_key("cohesion_energy_density") {
            return c.err("law.cohesion_energy_density", "required with cohesion = \"sjkr\"");
        }
        let rolling = s("rolling", "off");
        if rolling != "off" && !t.contains_key("rolling_friction") {
            return c.err("law.rolling_friction", format!("required with rolling = \"{rolling}\""));
        }
        if num(t, "young").is_some_and(|y| !(5e6..=1e9).contains(&y)) {
            return c.err("law.young", "LIGGGHTS refuses SI moduli outside 5e6..1e9 Pa");
        }
    }
    if law.starts_with("lammps_gran_") {
        if let Some(d) = t.get("dampflag").and_then(Value::as_integer)
            && d != 0
            && d != 1
        {
            return c.err("law.dampflag", "must be 0 (no tangential damping) or 1");
        }
        if num(t, "xmu").is_some_and(|x| x > 10000.0) {
            return c.err("law.xmu", "must be at most 10000 (LAMMPS refuses more)");
        }
    }
    if law == "lammps_granular" {
        let has = |k: &str| t.contains_key(k);
        let normal = s("normal", "hooke");
        if normal == "hertz/material" {
            if !has("young") || !has("poisson") {
                return c.err("law.young", "hertz/material needs young and poisson");
            }
            if has("normal_stiffness") {
                return c.err(
                    "law.normal_stiffness",
                    "not used by hertz/material (it takes young, poisson)",
                );
            }
        } else {
            if !has("normal_stiffness") {
                return c.err("law.normal_stiffness", format!("required with normal = \"{normal}\""));
            }
            if has("young") || has("poisson") {
                return c.err("law.young", "only hertz/material takes young and poisson");
            }
        }
        let tangential = s("tangential", "linear_history");
        if tangential == "linear_history" && !has("tangential_stiffness") {
            return c.err("law.tangential_stiffness", "required with linear_history");
        }
        if tangential == "mindlin" && !has("tangential_stiffness") && normal != "hertz/material" {
            return c.err(
                "law.tangential_stiffness",
                "mindlin without a stiffness (NULL: 8 G*) needs hertz/material",
            );
        }
        for (model, keys) in [
            ("rolling", ["rolling_stiffness", "rolling_damping", "rolling_friction"]),
            (
                "twisting",
                ["twisting_stiffness", "twisting_damping", "twisting_friction"],
            ),
        ] {
            if s(model, "none") == "sds" {
                for k in keys {
                    if !has(k) {
                        return c.err(&format!("law.{k}"), format!("required with {model} = \"sds\""));
                    }
                }
            }
        }
        if s("twisting", "none") == "marshall" && tangential == "linear_nohistory" {
            return c.err(
                "law.twisting",
                "marshall twisting needs a tangential model with a stiffness",
            );
        }
    }
    Ok(())
}
