//! Replaying a case through bondlab and comparing it with a peer's
//! reference (`reference/<peer>/<case>.{contacts,particles}.csv`, bondlab's
//! own schema), recorded step by recorded step.

use super::{Case, Replay, Tolerance, scene_for};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One compared value: bondlab's and the peer's, at a recorded step.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Step number.
    pub step: u64,
    /// Time, s.
    pub time: f64,
    /// The pair (`id_a < id_b`) or, for particle quantities, `(id, id)`.
    pub ids: (usize, usize),
    /// What it is: `fn`, `fs`, `mt`, `mb` (pair: N, N, N m, N m; `fn`
    /// compression positive) or `x`, `y`, `z` (particle position, m).
    pub quantity: &'static str,
    /// bondlab's value.
    pub ours: f64,
    /// The peer's value.
    pub theirs: f64,
}

/// The largest error of one family of quantities over a history.
#[derive(Clone, Debug)]
pub struct FamilyError {
    /// `pair force`, `pair fn`, `pair fs`, `pair moment`, `force`,
    /// `torque`, `position`, `velocity`, `spin`.
    pub family: &'static str,
    /// Largest absolute difference, in the family's SI unit.
    pub max_abs: f64,
    /// Largest of abs(ours - theirs) / max(abs(theirs), floor), where the
    /// floor is 1e-3 of the family's scale (for pair and particle forces, of
    /// the pair's load scale: the largest pair force, or the largest pair
    /// moment over the largest radius if that is larger; for moments and
    /// torques, that times the largest radius; for velocities and spins, of
    /// the larger of the largest velocity and the largest spin times the
    /// largest radius, divided by that radius for spins, as a spin w moves a
    /// surface at w R): a value that is physically zero (the shear force of
    /// a pure normal load, the force of a bond only bent, the spin a normal
    /// load gives) is compared with what it could be, not with its own
    /// round-off.
    pub max_rel: f64,
    /// The step where `max_rel` is reached.
    pub at_step: u64,
    /// The floor used, in the family's unit.
    pub floor: f64,
}

/// One step of a specimen's curve (`[output].curve`): the summed force on
/// the curve's particles (the top grip) and the intact bonds, in bondlab and
/// in the peer, at every step.
#[derive(Clone, Copy, Debug)]
pub struct CurvePoint {
    /// Step number.
    pub step: u64,
    /// Time, s.
    pub time: f64,
    /// bondlab's summed force, N.
    pub ours: [f64; 3],
    /// The peer's summed force, N.
    pub theirs: [f64; 3],
    /// Intact bonds in bondlab.
    pub bonds_ours: usize,
    /// Intact bonds in the peer.
    pub bonds_theirs: usize,
}

/// What a specimen's curve says: where the first bond breaks in each code,
/// how far the axial forces (z) are apart until then, and the peaks.
#[derive(Clone, Copy, Debug)]
pub struct CurveAgreement {
    /// The first step with fewer intact bonds than at step 0, in bondlab
    /// and in the peer.
    pub first_break: (Option<u64>, Option<u64>),
    /// Largest |fz ours - fz theirs| / max(|fz theirs|, 1e-3 peak) over the
    /// steps before the earlier first break.
    pub max_rel_to_first_break: f64,
    /// Where it is reached.
    pub at_step: u64,
    /// The peak axial force (largest fz) and its step, bondlab and peer.
    pub peak_ours: (f64, u64),
    /// The peer's peak.
    pub peak_theirs: (f64, u64),
}

impl CurveAgreement {
    /// (peak ours - peak theirs) / peak theirs.
    pub fn peak_rel(&self) -> f64 {
        (self.peak_ours.0 - self.peak_theirs.0) / self.peak_theirs.0
    }
}

/// The agreement of a curve (none if it is empty).
pub fn curve_agreement(curve: &[CurvePoint]) -> Option<CurveAgreement> {
    let first = curve.first()?;
    let first_break = |bonds: fn(&CurvePoint) -> usize| curve.iter().find(|c| bonds(c) < bonds(first)).map(|c| c.step);
    let fb = (first_break(|c| c.bonds_ours), first_break(|c| c.bonds_theirs));
    let peak = |f: fn(&CurvePoint) -> f64| {
        curve
            .iter()
            .map(|c| (f(c), c.step))
            .fold((f64::NEG_INFINITY, 0), |m, v| if v.0 > m.0 { v } else { m })
    };
    let (peak_ours, peak_theirs) = (peak(|c| c.ours[2]), peak(|c| c.theirs[2]));
    let floor = 1e-3 * peak_theirs.0.abs();
    let until = match fb {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => u64::MAX,
    };
    let (mut max_rel, mut at_step) = (0.0, 0);
    for c in curve.iter().filter(|c| c.step < until) {
        let rel = (c.ours[2] - c.theirs[2]).abs() / c.theirs[2].abs().max(floor);
        let rel = if rel.is_nan() { f64::INFINITY } else { rel };
        if rel > max_rel {
            (max_rel, at_step) = (rel, c.step);
        }
    }
    Some(CurveAgreement {
        first_break: fb,
        max_rel_to_first_break: max_rel,
        at_step,
        peak_ours,
        peak_theirs,
    })
}

/// The result of replaying one case against one peer's reference.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Case name.
    pub case: String,
    /// Peer name.
    pub peer: String,
    /// Recorded steps compared.
    pub steps_compared: usize,
    /// Pair rows compared (over all steps).
    pub pair_rows: usize,
    /// The tolerance of this case against this peer.
    pub tolerance: Tolerance,
    /// Error per family, over the steps compared.
    pub families: Vec<FamilyError>,
    /// Disagreements that are not numbers: a pair bonded in one and broken
    /// in the other, a contact one code has and the other has not.
    pub mismatches: Vec<String>,
    /// The last recorded step up to which every family is within the
    /// tolerance and nothing mismatches (`None`: not even step 0).
    pub agrees_until: Option<u64>,
    /// The last step judged (`Replay::compare_until`, or the last step).
    pub compared_until: u64,
    /// The largest relative error over all families at each recorded step,
    /// over the whole history (also past `compared_until`): how the two
    /// codes' trajectories separate.
    pub step_errors: Vec<(u64, f64)>,
    /// The pair and particle histories, for overlays.
    pub samples: Vec<Sample>,
    /// A specimen's curve at every step (`[output].curve`; else empty).
    pub curve: Vec<CurvePoint>,
    /// Every break against the peer's, when the reference records them
    /// (`breaks.csv`); a break not on the same bond and step in both is
    /// also a mismatch.
    pub breaks: Option<BreakAgreement>,
}

/// bondlab's breaks against the peer's, over the whole run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BreakAgreement {
    /// Breaks in bondlab.
    pub ours: usize,
    /// Breaks in the peer.
    pub theirs: usize,
    /// Breaks on the same bond at the same step in both.
    pub same: usize,
}

impl Outcome {
    /// Largest relative error over all families.
    pub fn max_rel(&self) -> f64 {
        self.families.iter().map(|f| f.max_rel).fold(0.0, f64::max)
    }
    /// Largest absolute error over the pair-force families, N.
    pub fn max_abs_force(&self) -> f64 {
        self.families
            .iter()
            .filter(|f| f.family.starts_with("pair f") || f.family == "pair force")
            .map(|f| f.max_abs)
            .fold(0.0, f64::max)
    }
    /// Whether every family is within the tolerance and nothing mismatches.
    pub fn passed(&self) -> bool {
        self.mismatches.is_empty() && self.max_rel() <= self.tolerance.relative
    }
    /// `Ok` if [`Outcome::passed`], else what failed first, in words: the
    /// first mismatches, or the family over the tolerance, by how much and
    /// where.
    pub fn verdict(&self) -> Result<(), String> {
        if !self.mismatches.is_empty() {
            let first = &self.mismatches[..self.mismatches.len().min(5)];
            return Err(format!("{} against {}: {first:?}", self.case, self.peer));
        }
        match self.families.iter().find(|f| f.max_rel > self.tolerance.relative) {
            None => Ok(()),
            Some(f) => Err(format!(
                "{} against {}: {} differs by {:e} (relative) at step {}, beyond {:e} (judged to step {})",
                self.case, self.peer, f.family, f.max_rel, f.at_step, self.tolerance.relative, self.compared_until
            )),
        }
    }
    /// One line per family: its largest relative error and where.
    pub fn summary(&self) -> String {
        self.families
            .iter()
            .map(|f| {
                format!(
                    "{} ({}): {:<12} max rel {:.3e} (step {})\n",
                    self.case, self.peer, f.family, f.max_rel, f.at_step
                )
            })
            .collect()
    }
}

/// Rows of a reference CSV, by step.
struct Table {
    header: Vec<String>,
    rows: BTreeMap<u64, Vec<csv::StringRecord>>,
}

impl Table {
    fn read(path: &Path) -> Result<Table, String> {
        let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let header = r
            .headers()
            .map_err(|e| format!("{}: {e}", path.display()))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows: BTreeMap<u64, Vec<csv::StringRecord>> = BTreeMap::new();
        for (line, row) in r.records().enumerate() {
            let row = row.map_err(|e| format!("{}: {e}", path.display()))?;
            let step = row
                .get(0)
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("{}: row {}: no step", path.display(), line + 2))?;
            rows.entry(step).or_default().push(row);
        }
        Ok(Table { header, rows })
    }
    fn column(&self, name: &str, path: &Path) -> Result<usize, String> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    }
}

fn field<T: std::str::FromStr>(row: &csv::StringRecord, k: usize, path: &Path) -> Result<T, String> {
    row.get(k)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("{}: bad field {k} in {:?}", path.display(), row))
}

/// Values of one family over a history: (step, ours, theirs).
#[derive(Default)]
struct Family {
    values: Vec<(u64, f64, f64)>,
}

impl Family {
    /// The largest magnitude the peer reports, up to step `last`.
    fn scale(&self, last: u64) -> f64 {
        self.values
            .iter()
            .filter(|v| v.0 <= last)
            .map(|v| v.2.abs())
            .fold(0.0, f64::max)
    }
}

const FAMILIES: [&str; 9] = [
    "pair force",
    "pair fn",
    "pair fs",
    "pair moment",
    "force",
    "torque",
    "position",
    "velocity",
    "spin",
];

/// Replays `case` through bondlab as it mirrors `peer`, and compares every
/// recorded step with `reference_dir/<peer>/<case>.*`.
pub fn replay(case: &Case, peer: &str, reference_dir: &Path) -> Result<Outcome, String> {
    replay_scene(case, peer, reference_dir, scene_for(case, peer)?)
}

/// Replays `case` as the scene `replay` gives (the mirror of `peer`, or
/// another bondlab law mapped onto the peer's) and compares every recorded
/// step up to `replay.compare_until` with `reference_dir/<peer>/<case>.*`.
pub fn replay_scene(case: &Case, peer: &str, reference_dir: &Path, replay: Replay) -> Result<Outcome, String> {
    let Replay {
        scene,
        steps,
        compare_until,
        every,
        tolerance,
    } = replay;
    let last = compare_until.min(steps);
    let built = scene
        .build(false)
        .map_err(|e| format!("{}: the generated scene is refused: {e}", case.name))?;
    let mut sim = built.sim;
    let stem = reference_dir.join(peer).join(&case.name);
    let contacts_path = stem.with_extension("contacts.csv");
    let particles_path = stem.with_extension("particles.csv");
    let contacts = Table::read(&contacts_path)?;
    let particles = Table::read(&particles_path)?;
    let c = |name| contacts.column(name, &contacts_path);
    let (ca, cb, cstate) = (c("id_a")?, c("id_b")?, c("state")?);
    let cforce = [c("fx")?, c("fy")?, c("fz")?];
    let cmoment = [c("mx")?, c("my")?, c("mz")?];
    let (cfn, cfs, cmt, cmb) = (c("fn")?, c("fs")?, c("mt")?, c("mb")?);
    let pid = particles.column("id", &particles_path)?;
    let particle_families: [(&'static str, [&str; 3]); 5] = [
        ("force", ["fx", "fy", "fz"]),
        ("torque", ["tx", "ty", "tz"]),
        ("position", ["x", "y", "z"]),
        ("velocity", ["vx", "vy", "vz"]),
        ("spin", ["wx", "wy", "wz"]),
    ];
    let mut pcols = Vec::new();
    for (family, names) in particle_families {
        let mut k = [0; 3];
        for (slot, name) in k.iter_mut().zip(names) {
            *slot = particles.column(name, &particles_path)?;
        }
        pcols.push((family, k));
    }

    let reader = case.reader();
    let no_pairs = reader.records_no_pairs();
    let curve_ids = reader.curve_ids()?;
    let theirs_curve = match &curve_ids {
        None => BTreeMap::new(),
        Some(_) => read_curve(&stem.with_extension("curve.csv"))?,
    };
    let mut curve = Vec::new();
    let mut families: BTreeMap<&'static str, Family> = BTreeMap::new();
    let mut mismatches: Vec<(u64, String)> = Vec::new();
    let mut samples = Vec::new();
    let mut steps_replayed = 0;
    let mut pair_rows = 0;
    // The whole history is replayed: steps past `last` are not judged, but
    // their errors are measured (how far the agreement reaches).
    for step in 0..=steps {
        if step > 0 {
            sim.advance()
                .map_err(|e| format!("{}: bondlab failed at step {step}: {e}", case.name))?;
        }
        if let Some(ids) = &curve_ids {
            let &(theirs, bonds_theirs) = theirs_curve
                .get(&step)
                .ok_or_else(|| format!("{}: the reference's curve has no step {step}", case.name))?;
            let mut ours = [0.0; 3];
            for &i in ids {
                let f = sim
                    .particles
                    .force
                    .get(i)
                    .ok_or_else(|| format!("{}: output.curve: particle {i} is not in the case", case.name))?;
                for (o, v) in ours.iter_mut().zip([f.x, f.y, f.z]) {
                    *o += v;
                }
            }
            curve.push(CurvePoint {
                step,
                time: sim.time,
                ours,
                theirs,
                bonds_ours: sim.bonds().filter(|b| b.intact).count(),
                bonds_theirs,
            });
        }
        if !(step.is_multiple_of(every) || step == steps) {
            continue;
        }
        let rows = contacts.rows.get(&step).map(Vec::as_slice).unwrap_or(&[]);
        let time = sim.time;
        let mut theirs_active = BTreeSet::new();
        for row in rows {
            let (a, b): (usize, usize) = (field(row, ca, &contacts_path)?, field(row, cb, &contacts_path)?);
            let state = row.get(cstate).unwrap_or("");
            if state != "none" {
                theirs_active.insert((a, b));
            }
            let (status, r) = sim.pair_report(a, b);
            if status.name() != state {
                mismatches.push((
                    step,
                    format!(
                        "step {step}: pair ({a}, {b}) is {} in bondlab, {state} in {peer}",
                        status.name()
                    ),
                ));
            }
            for (k, ours) in cforce.iter().zip([r.force_on_b.x, r.force_on_b.y, r.force_on_b.z]) {
                families
                    .entry("pair force")
                    .or_default()
                    .values
                    .push((step, ours, field(row, *k, &contacts_path)?));
            }
            for (k, ours) in cmoment.iter().zip([r.moment_on_b.x, r.moment_on_b.y, r.moment_on_b.z]) {
                families
                    .entry("pair moment")
                    .or_default()
                    .values
                    .push((step, ours, field(row, *k, &contacts_path)?));
            }
            let fn_theirs: f64 = field(row, cfn, &contacts_path)?;
            let fs_theirs: f64 = field(row, cfs, &contacts_path)?;
            families
                .entry("pair fn")
                .or_default()
                .values
                .push((step, r.normal_force, fn_theirs));
            families
                .entry("pair fs")
                .or_default()
                .values
                .push((step, r.shear_force, fs_theirs));
            for (quantity, ours, theirs) in [
                ("fn", r.normal_force, fn_theirs),
                ("fs", r.shear_force, fs_theirs),
                ("mt", r.twist_moment, field(row, cmt, &contacts_path)?),
                ("mb", r.bending_moment, field(row, cmb, &contacts_path)?),
            ] {
                samples.push(Sample {
                    step,
                    time,
                    ids: (a, b),
                    quantity,
                    ours,
                    theirs,
                });
            }
            pair_rows += 1;
        }
        for (a, b) in sim.active_pairs() {
            if !no_pairs && !theirs_active.contains(&(a, b)) {
                mismatches.push((
                    step,
                    format!("step {step}: pair ({a}, {b}) is active in bondlab, not in {peer}"),
                ));
            }
        }
        for row in particles.rows.get(&step).map(Vec::as_slice).unwrap_or(&[]) {
            let id: usize = field(row, pid, &particles_path)?;
            if id >= sim.particles.len() {
                return Err(format!(
                    "{}: particle {id} is not in the case",
                    particles_path.display()
                ));
            }
            let p = &sim.particles;
            let ours = |family: &str| match family {
                "force" => p.force[id],
                "torque" => p.torque[id],
                "position" => p.position[id],
                "velocity" => p.velocity[id],
                _ => p.angular_velocity[id],
            };
            for (family, k) in &pcols {
                let v = ours(family);
                for (j, &col) in k.iter().enumerate() {
                    let theirs: f64 = field(row, col, &particles_path)?;
                    families.entry(family).or_default().values.push((step, v[j], theirs));
                    if *family == "position" {
                        samples.push(Sample {
                            step,
                            time,
                            ids: (id, id),
                            quantity: ["x", "y", "z"][j],
                            ours: v[j],
                            theirs,
                        });
                    }
                }
            }
        }
        steps_replayed += 1;
    }
    // The particles file has a row per particle at every recorded step (the
    // contacts file none at a step where nothing touches).
    let recorded = particles.rows.len();
    let extra: Vec<u64> = contacts
        .rows
        .keys()
        .filter(|s| !particles.rows.contains_key(s))
        .copied()
        .collect();
    if steps_replayed != recorded || !extra.is_empty() {
        return Err(format!(
            "{}: {recorded} recorded steps in the reference, {steps_replayed} replayed (steps {steps}, every {every}){}",
            case.name,
            if extra.is_empty() {
                String::new()
            } else {
                format!("; contact rows at unrecorded steps {extra:?}")
            }
        ));
    }
    let steps_compared = particles.rows.range(..=last).count();

    let radius = case
        .reader()
        .particles()?
        .iter()
        .filter_map(|p| p.get("radius").and_then(|r| r.as_float()))
        .fold(0.0, f64::max);
    // The pair's load scale: its largest force, or its largest pure moment
    // over the largest radius when that is larger (a bond only bent or
    // twisted carries forces that are round-off of the moments: they are
    // compared with what they could be, not with their own noise).
    let mut load_scale = families
        .get("pair force")
        .map_or(0.0, |f| f.scale(last))
        .max(families.get("pair moment").map_or(0.0, |f| f.scale(last)) / radius);
    // A reference without pair rows (`[output].pairs = "none"`, a
    // specimen): the particles' largest force (or torque over the largest
    // radius) is the load scale instead.
    if no_pairs {
        load_scale = families
            .get("force")
            .map_or(0.0, |f| f.scale(last))
            .max(families.get("torque").map_or(0.0, |f| f.scale(last)) / radius);
    }
    let force_floor = 1e-3 * load_scale;
    // Velocities and spins are one kinematic scale (w R is a velocity): a
    // case that only spins its particles has velocities of round-off size
    // alone (a peer's kicks on its driven atoms of mass 1e23 leave ~1e-27),
    // and a pure normal load has spins of round-off size alone.
    let kinematic = families
        .get("velocity")
        .map_or(0.0, |f| f.scale(last))
        .max(families.get("spin").map_or(0.0, |f| f.scale(last)) * radius);
    let breaks = compare_breaks(&stem.with_extension("breaks.csv"), &sim, &mut mismatches)?;
    let mut errors = Vec::new();
    // The first step at which something exceeds the tolerance.
    let mut first_bad: Option<u64> = mismatches.first().map(|m| m.0);
    let mut step_errors: BTreeMap<u64, f64> = BTreeMap::new();
    for name in FAMILIES {
        let Some(f) = families.get(name) else { continue };
        let floor = match name {
            "pair force" | "pair fn" | "pair fs" | "force" => force_floor,
            "pair moment" | "torque" => force_floor * radius,
            "velocity" => 1e-3 * kinematic,
            "spin" if radius > 0.0 => 1e-3 * kinematic / radius,
            _ => 1e-3 * f.scale(last),
        };
        let mut e = FamilyError {
            family: name,
            max_abs: 0.0,
            max_rel: 0.0,
            at_step: 0,
            floor,
        };
        for &(step, ours, theirs) in &f.values {
            let abs = (ours - theirs).abs();
            let rel = if floor > 0.0 || theirs != 0.0 {
                abs / theirs.abs().max(floor)
            } else {
                abs
            };
            // NaN in either code is a disagreement, never a pass.
            let rel = if rel.is_nan() { f64::INFINITY } else { rel };
            let worst = step_errors.entry(step).or_insert(0.0);
            *worst = worst.max(rel);
            if rel > tolerance.relative && first_bad.is_none_or(|s| step < s) {
                first_bad = Some(step);
            }
            if step > last {
                continue;
            }
            e.max_abs = e.max_abs.max(abs);
            if rel > e.max_rel {
                e.max_rel = rel;
                e.at_step = step;
            }
        }
        errors.push(e);
    }
    let recorded: Vec<u64> = particles.rows.keys().copied().collect();
    let agrees_until = match first_bad {
        None => recorded.last().copied(),
        Some(bad) => recorded.iter().copied().take_while(|&s| s < bad).last(),
    };
    Ok(Outcome {
        case: case.name.clone(),
        peer: peer.to_string(),
        steps_compared,
        pair_rows,
        tolerance,
        families: errors,
        mismatches: mismatches.into_iter().filter(|m| m.0 <= last).map(|m| m.1).collect(),
        agrees_until,
        compared_until: last,
        step_errors: step_errors.into_iter().collect(),
        samples,
        curve,
        breaks,
    })
}

/// Every break of the run, bondlab's against the peer's (`breaks.csv`,
/// `step,id_a,id_b`, when the peer records them): each break that is not
/// on the same bond at the same step in both is a mismatch (in step order).
/// None without the file.
fn compare_breaks(
    path: &Path,
    sim: &crate::engine::Simulation,
    mismatches: &mut Vec<(u64, String)>,
) -> Result<Option<BreakAgreement>, String> {
    if !path.exists() {
        return Ok(None);
    }
    let t = Table::read(path)?;
    let (ka, kb) = (t.column("id_a", path)?, t.column("id_b", path)?);
    let mut theirs = BTreeSet::new();
    for (&step, rows) in &t.rows {
        for row in rows {
            let (a, b): (u32, u32) = (field(row, ka, path)?, field(row, kb, path)?);
            theirs.insert((step, a.min(b), a.max(b)));
        }
    }
    let ours: BTreeSet<(u64, u32, u32)> = sim
        .breaks
        .iter()
        .map(|e| (e.step, e.a.min(e.b), e.a.max(e.b)))
        .collect();
    let mut bad = Vec::new();
    for &(step, a, b) in ours.difference(&theirs) {
        bad.push((
            step,
            format!("step {step}: bond ({a}, {b}) breaks in bondlab, not in the peer"),
        ));
    }
    for &(step, a, b) in theirs.difference(&ours) {
        bad.push((
            step,
            format!("step {step}: bond ({a}, {b}) breaks in the peer, not in bondlab"),
        ));
    }
    mismatches.extend(bad);
    mismatches.sort_by_key(|m| m.0);
    Ok(Some(BreakAgreement {
        ours: ours.len(),
        theirs: theirs.len(),
        same: ours.intersection(&theirs).count(),
    }))
}

/// A reference curve (`step,time,fx,fy,fz,bonds_intact`), by step.
fn read_curve(path: &Path) -> Result<BTreeMap<u64, ([f64; 3], usize)>, String> {
    let t = Table::read(path)?;
    let k = |name| t.column(name, path);
    let (fx, fy, fz, nb) = (k("fx")?, k("fy")?, k("fz")?, k("bonds_intact")?);
    let mut out = BTreeMap::new();
    for (&step, rows) in &t.rows {
        for row in rows {
            let f = [field(row, fx, path)?, field(row, fy, path)?, field(row, fz, path)?];
            out.insert(step, (f, field(row, nb, path)?));
        }
    }
    Ok(out)
}
