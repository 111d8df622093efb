//! Specimen genesis: a dense random packing of polydisperse spheres in a
//! vessel, floaters removed, bonds installed.
//!
//! # Method
//!
//! Radius expansion (as PFC's genesis of Potyondy & Cundall 2004) with the
//! dynamics replaced by an energy minimiser:
//!
//! 1. The radii are drawn from [`SizeSpec`] (relative sizes; the absolute
//!    scale comes later) and scaled to a solid fraction of
//!    `1 - initial_porosity` (0.35 by default); the centres are drawn
//!    uniformly where the whole sphere is inside the vessel. Overlaps are
//!    allowed.
//! 2. Growth stages: the radii are all multiplied by one factor (solid
//!    fraction +0.02 per stage below 0.5, +0.01 above) and the packing is
//!    relaxed (at most 3000 iterations, until loose or a rough equilibrium)
//!    with FIRE (Bitzek et al. 2006, with the FIRE 2.0 backtracking of
//!    Guénolé et al. 2020) on the elastic energy of frictionless linear
//!    contacts, `k_n = E* pi min(Ra,Rb)^2 / (Ra+Rb)` between spheres (the
//!    form of `src/laws/linear.rs`) and `k = E* pi R` on the analytic walls
//!    (cylinder side and end planes; six prism planes; a disc is a cylinder
//!    of axis y). FIRE is a damped dynamics with an adaptive time step and
//!    needs no damping tuning; the masses are `m_i = E* pi R_i` (every
//!    particle has the same contact frequency) and the time unit is
//!    dimensionless (`dt <= 1`).
//! 3. The target:
//!    * porosity: the growth stops at the target solid fraction and the
//!      packing relaxes to equilibrium at fixed radii. A target below what
//!      the packing reaches without large overlaps (the largest
//!      sphere-sphere overlap above `max_overlap_ratio` of the smaller
//!      radius) is an error naming `target.porosity` that says between
//!      which porosities the packing jammed; a target above the jamming
//!      porosity (the spheres would not touch) is an error too.
//!    * stress: the growth stops when the packing jams; a servo then scales
//!      the radii at every FIRE iteration towards the target (3% of the
//!      estimated correction per iteration, at most 2e-5 of the radius)
//!      until the packing is in equilibrium with the stress within
//!      `stress_tolerance`. The packing is first brought to 10x the target
//!      (at most 1% of the modulus; unbalanced ratio 1e-3) and then unloaded
//!      to it: a network far from jamming settles fast, and unloading keeps
//!      it; measured 2-3x fewer iterations than loading straight to 0.1 MPa
//!      (E* = 1 GPa puts 0.1 MPa at overlaps of ~2e-3 R, very near
//!      jamming, where FIRE converges slowly).
//! 4. Floaters are removed, repeatedly (a removal can make others
//!    floaters): a floater has fewer than `min_contacts` contacts, a contact
//!    being a bondable neighbour (see 5) or a wall within the same gap.
//!    Walls are counted because a sphere pressed on a wall by two
//!    neighbours carries load: removing those unjammed the packing
//!    (measured: 24% of the particles went, the stress fell from 0.1 MPa to
//!    ~5 Pa); with walls counted 1.5-3% go and the stress hardly moves. The
//!    packing is relaxed again (a stress target re-servoed, a porosity
//!    target rescaled to the porosity of the particles kept) and this
//!    repeats until no floater is left (at most 8 passes). Ids stay compact,
//!    in order.
//! 5. Bonds on every pair with gap `<= bond_gap_ratio * min(Ra, Rb)`
//!    (overlapping pairs included), sorted.
//!
//! **Equilibrium** is the unbalanced-force ratio (mean over particles of
//! |net force| over the mean magnitude of the contact forces, wall contacts
//! included) below `force_ratio` (1e-3 by default), or a *loose* packing: no
//! overlap larger than 1e-7 of the smaller radius (nothing carries load).
//!
//! **Stress**: the mean isotropic stress of the contact forces over the
//! vessel's volume V (pores included), compression positive,
//! `sigma = (1 / 3V) [ sum over sphere pairs |f| |x_b - x_a| + sum over wall
//! contacts |f| d ]` with d the distance from the centre to the wall (the
//! trace of the Love-Weber average; in equilibrium it equals the mean
//! pressure on the walls).
//!
//! Everything is single-threaded and in a fixed order: the same spec gives a
//! bit-identical specimen.
//!
//! # Measured
//!
//! The genesis times, porosities and coordination numbers of the default
//! spec at 2,000, 10,000 and 20,000 grains are in docs/lab-tests.md with the
//! commands that reproduce them (`scripts/lab/study.sh`,
//! `scripts/lab/ten_k.sh`; the `timing` test below prints them too:
//! `GENESIS_COUNTS=2000,10000 cargo test --release --test genesis --
//! --ignored --nocapture timing`). About 100 ns per particle per
//! iteration, 60% of it in the pair-force loop (a pair list with a skin of
//! 0.2 mean radius over a cell grid of 2 R_max + skin, rebuilt when a
//! particle may have moved half the skin; particles numbered in spatial
//! slabs). What costs is the number of iterations near jamming: at
//! 0.1 MPa / 1 GPa and an unbalanced ratio of 1e-4 they grew 6x from 10,000
//! to 20,000 grains (54,314 to 328,195 iterations, 58 s to 744 s). The
//! porosity is high because of the walls (10 grains across the diameter at
//! 2,000, 18 at 10,000); frictionless packings jam near 0.36 in bulk.

use crate::error::SceneError;
use crate::lab::specimen::{GenesisReport, Specimen, Vessel};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::f64::consts::PI;

/// Particle count used when neither `count` nor `mean_radius` is given.
pub const DEFAULT_COUNT: u64 = 2000;
/// Largest particle count a genesis accepts.
pub const MAX_COUNT: u64 = 5_000_000;
/// Overlap ratio below which a packing is loose (carries no load).
const LOOSE_OVERLAP: f64 = 1e-7;
/// Stress servo: fraction of the estimated scale correction applied per step.
const SERVO_GAIN: f64 = 0.03;
/// Stress servo: largest relative change of the radii per step.
const SERVO_MAX: f64 = 2e-5;
/// Stress target: the packing is first brought to this multiple of the
/// target (at most 1% of the modulus), then unloaded to it.
const OVERCOMPRESS: f64 = 10.0;
/// Skin of the pair list, as a fraction of the mean radius.
const SKIN: f64 = 0.2;

/// The `[specimen]` table of a genesis.
///
/// ```toml
/// [specimen]
/// vessel = { shape = "cylinder", diameter = 0.05, height = 0.1 }
/// sizes = { distribution = "uniform", ratio = 1.66 }
/// count = 2000              # or mean_radius = 0.0011 (m), not both
/// seed = 1
/// target = { stress = 1e5 } # or target = { porosity = 0.38 }
/// packing_modulus = 30e9
/// min_contacts = 3
/// bond_gap_ratio = 0.01
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenesisSpec {
    /// The vessel the spheres are packed in (default: a cylinder 50 mm in
    /// diameter and 100 mm high).
    #[serde(default = "default_vessel")]
    pub vessel: Vessel,
    /// Distribution of the radii (default: uniform with
    /// radius_max / radius_min = 1.66).
    #[serde(default)]
    pub sizes: SizeSpec,
    /// Number of particles drawn (before floaters are removed). Exactly one
    /// of `count` and `mean_radius`; neither means 2000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// Mean radius, m: the count is then the number of such particles that
    /// fill the vessel at the target porosity (0.36 for a stress target);
    /// the growth sets the final scale, so the final mean radius is close to
    /// it, not equal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_radius: Option<f64>,
    /// Seed of the random radii and positions (PCG64).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// What the packing is grown to (default: isotropic stress 0.1 MPa).
    #[serde(default)]
    pub target: Target,
    /// E*, Pa, of the frictionless linear packing contact:
    /// `k_n = E* pi min(Ra,Rb)^2 / (Ra+Rb)`, and `E* pi R` on a wall
    /// (default 30e9 Pa, the embedded law's contact modulus: pack with the
    /// modulus of the law the specimen will be tested with, since the
    /// overlaps are those of this stiffness at the target stress).
    #[serde(default = "default_modulus")]
    pub packing_modulus: f64,
    /// A particle with fewer contacts than this is a floater and is
    /// removed; a contact is a bondable neighbour or a wall within the bond
    /// gap (walls are counted; default 3).
    #[serde(default = "default_min_contacts")]
    pub min_contacts: u32,
    /// Bonds join every pair whose gap is at most this fraction of the
    /// smaller radius (overlapping pairs included; default 0.01).
    #[serde(default = "default_gap_ratio")]
    pub bond_gap_ratio: f64,
    /// Porosity of the initial random placement, in (0, 1) (default 0.65).
    #[serde(default = "default_initial_porosity")]
    pub initial_porosity: f64,
    /// Equilibrium: the unbalanced-force ratio (mean |net force| over mean
    /// contact force) to reach (default 1e-3: the tests install each bond
    /// carrying its contact's force, so a pair's residual does not reach a
    /// test; 1e-4 took three times as long for the same porosity and bonds).
    #[serde(default = "default_force_ratio")]
    pub force_ratio: f64,
    /// Relative tolerance on a stress target (default 0.02).
    #[serde(default = "default_stress_tolerance")]
    pub stress_tolerance: f64,
    /// Largest sphere-sphere overlap a porosity target may need, as a
    /// fraction of the smaller radius (default 0.05).
    #[serde(default = "default_max_overlap")]
    pub max_overlap_ratio: f64,
    /// Budget of relaxation iterations of the whole genesis (default 2e6):
    /// the genesis errs rather than run longer.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: u64,
}

/// The distribution of the radii. Only the ratios of the sizes matter: the
/// scale is set by `count` or `mean_radius` and the target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "snake_case", deny_unknown_fields)]
pub enum SizeSpec {
    /// Radius uniform (by number) between r_min and r_max = ratio r_min, as
    /// PFC's `ball distribute`.
    Uniform {
        /// r_max / r_min, >= 1.
        ratio: f64,
    },
    /// Discrete size classes with their fractions **by volume** (as PFC),
    /// reproduced exactly up to one particle: the number of particles of
    /// class i is the largest-remainder rounding of
    /// `N (f_i / r_i^3) / sum_j (f_j / r_j^3)`.
    List {
        /// Radius of each class (relative; any unit).
        radii: Vec<f64>,
        /// Volume fraction of each class, >= 0, summing to 1 (within 1e-6).
        fractions: Vec<f64>,
    },
}

impl Default for SizeSpec {
    fn default() -> Self {
        SizeSpec::Uniform { ratio: 1.66 }
    }
}

/// What the growth aims at: `target = { porosity = 0.38 }` or
/// `target = { stress = 1e5 }`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// Porosity of the final specimen, in (0, 1).
    Porosity(f64),
    /// Mean isotropic locked-in stress of the packing contacts, Pa,
    /// compression positive.
    Stress(f64),
}

impl Default for Target {
    fn default() -> Self {
        Target::Stress(1e5)
    }
}

fn default_vessel() -> Vessel {
    Vessel::Cylinder {
        diameter: 0.05,
        height: 0.1,
    }
}
fn default_seed() -> u64 {
    1
}
fn default_modulus() -> f64 {
    30e9
}
fn default_min_contacts() -> u32 {
    3
}
fn default_gap_ratio() -> f64 {
    0.01
}
fn default_initial_porosity() -> f64 {
    0.65
}
fn default_force_ratio() -> f64 {
    1e-3
}
fn default_stress_tolerance() -> f64 {
    0.02
}
fn default_max_overlap() -> f64 {
    0.05
}
fn default_max_iterations() -> u64 {
    2_000_000
}
fn default_relax() -> bool {
    true
}

impl Default for GenesisSpec {
    fn default() -> Self {
        GenesisSpec {
            vessel: default_vessel(),
            sizes: SizeSpec::default(),
            count: Some(DEFAULT_COUNT),
            mean_radius: None,
            seed: default_seed(),
            target: Target::default(),
            packing_modulus: default_modulus(),
            min_contacts: default_min_contacts(),
            bond_gap_ratio: default_gap_ratio(),
            initial_porosity: default_initial_porosity(),
            force_ratio: default_force_ratio(),
            stress_tolerance: default_stress_tolerance(),
            max_overlap_ratio: default_max_overlap(),
            max_iterations: default_max_iterations(),
        }
    }
}

impl GenesisSpec {
    /// The spec with its defaults filled in (the count when neither `count`
    /// nor `mean_radius` is given): what the specimen records.
    pub fn resolved(&self) -> GenesisSpec {
        let mut s = self.clone();
        if s.count.is_none() && s.mean_radius.is_none() {
            s.count = Some(DEFAULT_COUNT);
        }
        s
    }
}

/// Options of [`import`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportSpec {
    /// The vessel the packing is in (centred at the origin); `None`: no
    /// walls, the packing is translated so that the bounding box of its
    /// spheres is centred at the origin and that box is the specimen's
    /// (prism) vessel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vessel: Option<Vessel>,
    /// E*, Pa, of the frictionless packing contact (as [`GenesisSpec`]).
    #[serde(default = "default_modulus")]
    pub packing_modulus: f64,
    /// Floater threshold (as [`GenesisSpec`]).
    #[serde(default = "default_min_contacts")]
    pub min_contacts: u32,
    /// Bond gap ratio (as [`GenesisSpec`]).
    #[serde(default = "default_gap_ratio")]
    pub bond_gap_ratio: f64,
    /// Whether to relax the packing to equilibrium (at fixed radii,
    /// frictionless) before floaters are removed and bonds installed.
    #[serde(default = "default_relax")]
    pub relax: bool,
    /// Equilibrium criterion (as [`GenesisSpec`]).
    #[serde(default = "default_force_ratio")]
    pub force_ratio: f64,
    /// Iteration budget (as [`GenesisSpec`]).
    #[serde(default = "default_max_iterations")]
    pub max_iterations: u64,
}

impl Default for ImportSpec {
    fn default() -> Self {
        ImportSpec {
            vessel: None,
            packing_modulus: default_modulus(),
            min_contacts: default_min_contacts(),
            bond_gap_ratio: default_gap_ratio(),
            relax: true,
            force_ratio: default_force_ratio(),
            max_iterations: default_max_iterations(),
        }
    }
}

fn err(field: impl Into<String>, reason: impl Into<String>) -> SceneError {
    SceneError::new(field, reason)
}

fn check_common(modulus: f64, gap: f64, force_ratio: f64, max_iterations: u64) -> Result<(), SceneError> {
    if !(modulus.is_finite() && modulus > 0.0) {
        return Err(err(
            "packing_modulus",
            format!("must be a finite stiffness > 0 Pa, got {modulus}"),
        ));
    }
    if !(gap.is_finite() && (0.0..=1.0).contains(&gap)) {
        return Err(err(
            "bond_gap_ratio",
            format!("must be in [0, 1] (a fraction of the smaller radius), got {gap}"),
        ));
    }
    if !(force_ratio.is_finite() && force_ratio > 0.0 && force_ratio < 1.0) {
        return Err(err("force_ratio", format!("must be in (0, 1), got {force_ratio}")));
    }
    if max_iterations == 0 {
        return Err(err("max_iterations", "must be at least 1"));
    }
    Ok(())
}

/// Relative radii drawn from the distribution, and the field that sets it.
fn draw_radii(sizes: &SizeSpec, n: usize, rng: &mut rand_pcg::Pcg64) -> Vec<f64> {
    match sizes {
        SizeSpec::Uniform { ratio } => (0..n).map(|_| 1.0 + (ratio - 1.0) * rng.random::<f64>()).collect(),
        SizeSpec::List { radii, fractions } => {
            let w: Vec<f64> = radii.iter().zip(fractions).map(|(r, f)| f / (r * r * r)).collect();
            let total: f64 = w.iter().sum();
            let exact: Vec<f64> = w.iter().map(|x| n as f64 * x / total).collect();
            let mut counts: Vec<usize> = exact.iter().map(|x| x.floor() as usize).collect();
            let mut left = n - counts.iter().sum::<usize>();
            // Largest remainder, ties to the first class.
            let mut order: Vec<usize> = (0..radii.len()).collect();
            order.sort_by(|&a, &b| {
                (exact[b] - exact[b].floor())
                    .total_cmp(&(exact[a] - exact[a].floor()))
                    .then(a.cmp(&b))
            });
            for &k in order.iter().cycle() {
                if left == 0 {
                    break;
                }
                if fractions[k] > 0.0 {
                    counts[k] += 1;
                    left -= 1;
                }
            }
            let mut out = Vec::with_capacity(n);
            for (k, &c) in counts.iter().enumerate() {
                out.extend(std::iter::repeat_n(radii[k], c));
            }
            for i in (1..out.len()).rev() {
                let j = rng.random_range(0..=i);
                out.swap(i, j);
            }
            out
        }
    }
}

/// Mean of r and of r^3 of the distribution with r_min (or the unit of the
/// list) = 1.
fn moments(sizes: &SizeSpec) -> (f64, f64) {
    match sizes {
        SizeSpec::Uniform { ratio } => {
            let a = 1.0;
            let b = *ratio;
            if b - a < 1e-12 {
                (1.0, 1.0)
            } else {
                (0.5 * (a + b), (b.powi(4) - a.powi(4)) / (4.0 * (b - a)))
            }
        }
        SizeSpec::List { radii, fractions } => {
            let w: Vec<f64> = radii.iter().zip(fractions).map(|(r, f)| f / (r * r * r)).collect();
            let t: f64 = w.iter().sum();
            let m1 = radii.iter().zip(&w).map(|(r, x)| r * x).sum::<f64>() / t;
            let m3 = radii.iter().zip(&w).map(|(r, x)| r * r * r * x).sum::<f64>() / t;
            (m1, m3)
        }
    }
}

fn validate_sizes(sizes: &SizeSpec) -> Result<(), SceneError> {
    match sizes {
        SizeSpec::Uniform { ratio } => {
            if !(ratio.is_finite() && *ratio >= 1.0 && *ratio <= 100.0) {
                return Err(err(
                    "sizes.ratio",
                    format!("must be r_max / r_min in [1, 100], got {ratio}"),
                ));
            }
        }
        SizeSpec::List { radii, fractions } => {
            if radii.is_empty() {
                return Err(err("sizes.radii", "must list at least one radius"));
            }
            if radii.len() != fractions.len() {
                return Err(err(
                    "sizes.fractions",
                    format!("has {} entries but sizes.radii has {}", fractions.len(), radii.len()),
                ));
            }
            for (i, r) in radii.iter().enumerate() {
                if !(r.is_finite() && *r > 0.0) {
                    return Err(err(
                        format!("sizes.radii[{i}]"),
                        format!("must be finite and > 0, got {r}"),
                    ));
                }
            }
            let (lo, hi) = radii
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
            if hi / lo > 100.0 {
                return Err(err("sizes.radii", format!("span a ratio {} > 100", hi / lo)));
            }
            for (i, f) in fractions.iter().enumerate() {
                if !(f.is_finite() && *f >= 0.0) {
                    return Err(err(
                        format!("sizes.fractions[{i}]"),
                        format!("must be a volume fraction >= 0, got {f}"),
                    ));
                }
            }
            let s: f64 = fractions.iter().sum();
            if (s - 1.0).abs() > 1e-6 {
                return Err(err(
                    "sizes.fractions",
                    format!("are volume fractions and must sum to 1, they sum to {s}"),
                ));
            }
        }
    }
    Ok(())
}

/// Makes the specimen: packs, removes floaters, installs bonds.
///
/// Deterministic: the same spec gives a bit-identical specimen.
///
/// Errors (naming the field) on a bad spec, on a target out of reach and
/// when the iteration budget `max_iterations` runs out; never panics. The
/// timings are in the module documentation.
pub fn generate(spec: &GenesisSpec) -> Result<Specimen, SceneError> {
    let t0 = std::time::Instant::now();
    let spec = spec.resolved();
    spec.vessel.validate("vessel")?;
    validate_sizes(&spec.sizes)?;
    check_common(
        spec.packing_modulus,
        spec.bond_gap_ratio,
        spec.force_ratio,
        spec.max_iterations,
    )?;
    match spec.target {
        Target::Porosity(p) => {
            if !(p.is_finite() && p > 0.0 && p < 1.0) {
                return Err(err("target.porosity", format!("must be in (0, 1), got {p}")));
            }
        }
        Target::Stress(s) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(err("target.stress", format!("must be a finite stress > 0 Pa, got {s}")));
            }
            if s > 0.05 * spec.packing_modulus {
                return Err(err(
                    "target.stress",
                    format!(
                        "{s} Pa would need overlaps of about 10% of the radius with packing_modulus {} Pa: \
                         keep it below 5% of the modulus",
                        spec.packing_modulus
                    ),
                ));
            }
        }
    }
    let ip = spec.initial_porosity;
    if !(ip.is_finite() && ip > 0.0 && ip < 1.0) {
        return Err(err("initial_porosity", format!("must be in (0, 1), got {ip}")));
    }
    if let Target::Porosity(p) = spec.target
        && ip <= p
    {
        return Err(err(
            "initial_porosity",
            format!("{ip} must be above the target porosity {p} (the radii only grow)"),
        ));
    }
    if !(spec.stress_tolerance.is_finite() && spec.stress_tolerance > 0.0 && spec.stress_tolerance < 1.0) {
        return Err(err(
            "stress_tolerance",
            format!("must be in (0, 1), got {}", spec.stress_tolerance),
        ));
    }
    if !(spec.max_overlap_ratio.is_finite() && spec.max_overlap_ratio > 0.0) {
        return Err(err(
            "max_overlap_ratio",
            format!("must be > 0, got {}", spec.max_overlap_ratio),
        ));
    }
    let volume = spec.vessel.volume();
    let (m1, m3) = moments(&spec.sizes);
    let est_porosity = match spec.target {
        Target::Porosity(p) => p,
        Target::Stress(_) => 0.36,
    };
    let (n, count_field) = match (spec.count, spec.mean_radius) {
        (Some(_), Some(_)) => {
            return Err(err(
                "count",
                "count and mean_radius are both given: give one (the other follows from the target)",
            ));
        }
        (Some(c), None) => (c, "count"),
        (None, Some(r)) => {
            if !(r.is_finite() && r > 0.0) {
                return Err(err("mean_radius", format!("must be a finite length > 0 m, got {r}")));
            }
            let s = r / m1;
            let c = ((1.0 - est_porosity) * volume / (4.0 / 3.0 * PI * m3 * s * s * s)).round();
            if c.is_nan() || c > MAX_COUNT as f64 {
                return Err(err(
                    "mean_radius",
                    format!("{r} m gives about {c:.3e} particles in the vessel, more than the limit {MAX_COUNT}"),
                ));
            }
            (c as u64, "mean_radius")
        }
        (None, None) => unreachable!("resolved() fills the count"),
    };
    if n < 2 {
        return Err(err(
            count_field,
            format!("gives {n} particles: a specimen needs at least 2"),
        ));
    }
    if n > MAX_COUNT {
        return Err(err(
            count_field,
            format!("{n} particles is more than the limit {MAX_COUNT}"),
        ));
    }
    let mut rng = rand_pcg::Pcg64::seed_from_u64(spec.seed);
    let rel = draw_radii(&spec.sizes, n as usize, &mut rng);
    let rel_max = rel.iter().cloned().fold(0.0, f64::max);
    let rel_vol: f64 = rel.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
    let scale_for = |solid: f64| (solid * volume / rel_vol).cbrt();
    // The largest sphere at the final scale must fit in the vessel (with
    // room to move: 0.45 of the smallest dimension as diameter).
    let s_fin = scale_for(1.0 - est_porosity.min(0.3));
    let small = spec.vessel.smallest_dimension();
    if 2.0 * rel_max * s_fin > 0.45 * small {
        return Err(err(
            count_field,
            format!(
                "the largest particle would be {:.3e} m in radius, too large for the vessel's smallest \
                 dimension {small} m (it needs at least a few particles across): ask for more or smaller particles",
                rel_max * s_fin
            ),
        ));
    }
    let s0 = scale_for(1.0 - ip);
    let mut pos = Vec::with_capacity(n as usize);
    for &r in &rel {
        pos.push(random_inside(&spec.vessel, r * s0, &mut rng));
    }
    // Number the particles along z, then y, then x, in slabs of about two
    // diameters, so that neighbours are near in memory (2-3x faster force
    // loops than the random order).
    let (rel, pos) = {
        let c = 4.0 * rel_max * scale_for(1.0 - est_porosity.min(0.3));
        let key = |x: &[f64; 3]| {
            let q = x.map(|v| (v / c).floor() as i64);
            (q[2], q[1], q[0])
        };
        let mut order: Vec<usize> = (0..pos.len()).collect();
        order.sort_by_key(|&i| key(&pos[i]));
        (
            order.iter().map(|&i| rel[i]).collect::<Vec<_>>(),
            order.iter().map(|&i| pos[i]).collect::<Vec<_>>(),
        )
    };
    let mut p = Packer::new(
        pos,
        rel,
        s0,
        spec.packing_modulus,
        Some(spec.vessel.clone()),
        spec.max_iterations,
    );
    let loose = Crit {
        force_ratio: spec.force_ratio,
        loose: LOOSE_OVERLAP,
        max_steps: u64::MAX,
        servo: None,
    };
    let stage = Crit {
        force_ratio: 1e-2,
        loose: 1e-3,
        max_steps: 3000,
        servo: None,
    };
    p.servo_limit = scale_for(0.9);
    let mut solid = 1.0 - ip;
    let mut last_loose_solid = solid;
    let mut jam_solid: Option<f64> = None;
    // Growth stages.
    loop {
        let (end, e) = p.relax(&stage)?;
        let is_loose = end == End::Loose;
        if let Target::Porosity(t) = spec.target
            && end == End::Equilibrium
            && e.max_overlap > 1.5 * spec.max_overlap_ratio
        {
            // Rough equilibrium already: the overlaps will not relax away.
            return Err(err(
                "target.porosity",
                format!(
                    "{t} is out of reach: the packing jammed near porosity {:.4}, and at {:.4} the overlaps                      already reach {:.2}% of the radius (max_overlap_ratio allows {:.2}%)",
                    1.0 - jam_solid.unwrap_or(solid),
                    1.0 - solid,
                    100.0 * e.max_overlap,
                    100.0 * spec.max_overlap_ratio
                ),
            ));
        }
        if is_loose {
            last_loose_solid = solid;
        } else if jam_solid.is_none() {
            jam_solid = Some(solid);
        }
        match spec.target {
            Target::Porosity(t) => {
                if solid >= 1.0 - t {
                    break;
                }
                let step = if solid < 0.5 { 0.02 } else { 0.01 };
                solid = (solid + step).min(1.0 - t);
            }
            Target::Stress(_) => {
                if !is_loose {
                    break;
                }
                if solid > 0.9 {
                    return Err(err(
                        "target.stress",
                        "the packing did not jam below a solid fraction of 0.9",
                    ));
                }
                let step = if solid < 0.5 { 0.02 } else { 0.01 };
                solid += step;
            }
        }
        p.set_scale(scale_for(solid));
    }
    let jam_text = |jam: Option<f64>| match jam {
        Some(j) => format!(
            "the packing jammed between porosity {:.4} and {:.4}",
            1.0 - last_loose_solid.min(j),
            1.0 - j
        ),
        None => "the packing did not jam".to_string(),
    };
    let mut floaters = 0usize;
    let mut ev;
    match spec.target {
        Target::Porosity(t) => {
            let mut pass = 0;
            loop {
                let (end, e) = p.relax(&loose)?;
                ev = e;
                if end == End::Loose {
                    return Err(err(
                        "target.porosity",
                        format!(
                            "{t} is looser than the jammed packing ({}): the spheres would not touch; \
                             ask for a lower porosity or a stress target",
                            jam_text(jam_solid)
                        ),
                    ));
                }
                if ev.max_overlap > spec.max_overlap_ratio {
                    return Err(err(
                        "target.porosity",
                        format!(
                            "{t} is out of reach: {}, and at {t} the overlaps reach {:.2}% of the radius \
                             (max_overlap_ratio allows {:.2}%)",
                            jam_text(jam_solid),
                            100.0 * ev.max_overlap,
                            100.0 * spec.max_overlap_ratio
                        ),
                    ));
                }
                let removed = p.remove_floaters(spec.min_contacts, spec.bond_gap_ratio);
                floaters += removed;
                if p.n() < 2 {
                    return Err(err(
                        "min_contacts",
                        "fewer than 2 particles are left after the floaters are removed",
                    ));
                }
                pass += 1;
                if removed == 0 || pass >= 8 {
                    break;
                }
                let vol: f64 = p.rel.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
                p.set_scale(((1.0 - t) * volume / vol).cbrt());
            }
        }
        Target::Stress(t) => {
            let servo = Crit {
                servo: Some((t, spec.stress_tolerance)),
                ..loose
            };
            // Over-compress first (the network is far from jamming there and
            // settles fast), then unload to the target: 2-3x fewer
            // iterations than loading straight to it.
            let over = OVERCOMPRESS.min(0.01 * spec.packing_modulus / t);
            if over > 1.5 {
                p.relax(&Crit {
                    servo: Some((over * t, 0.1)),
                    force_ratio: 1e-3,
                    ..loose
                })?;
            }
            let mut pass = 0;
            loop {
                p.relax(&servo)?;
                let removed = p.remove_floaters(spec.min_contacts, spec.bond_gap_ratio);
                floaters += removed;
                if p.n() < 2 {
                    return Err(err(
                        "min_contacts",
                        "fewer than 2 particles are left after the floaters are removed",
                    ));
                }
                pass += 1;
                if removed == 0 || pass >= 8 {
                    break;
                }
            }
            ev = p.eval_now();
        }
    }
    if matches!(spec.target, Target::Porosity(_)) {
        ev = p.eval_now();
    }
    let genesis = serde_json::to_value(&spec).map_err(|e| err("", format!("cannot record the spec: {e}")))?;
    let method = format!(
        "radius expansion with FIRE relaxation, frictionless linear contacts (E* = {} Pa), analytic walls",
        spec.packing_modulus
    );
    finish(
        p,
        ev,
        genesis,
        spec.vessel.clone(),
        method,
        spec.bond_gap_ratio,
        floaters,
        t0,
    )
}

/// Imports an external packing: lines `x y z r` (m; whitespace or commas,
/// `#` starts a comment), then the same relaxation (at fixed radii),
/// floater removal and bonding as [`generate`].
pub fn import(text: &str, source: &str, spec: &ImportSpec) -> Result<Specimen, SceneError> {
    let t0 = std::time::Instant::now();
    check_common(
        spec.packing_modulus,
        spec.bond_gap_ratio,
        spec.force_ratio,
        spec.max_iterations,
    )?;
    if let Some(v) = &spec.vessel {
        v.validate("vessel")?;
    }
    let mut pos = Vec::new();
    let mut rad = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line_no = k + 1;
        let body = line.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let words: Vec<&str> = body
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|w| !w.is_empty())
            .collect();
        if words.len() != 4 {
            return Err(err(
                "import",
                format!(
                    "{source} line {line_no}: expected 4 numbers `x y z r`, got {} fields",
                    words.len()
                ),
            ));
        }
        let mut v = [0.0; 4];
        for (i, w) in words.iter().enumerate() {
            v[i] = w
                .parse::<f64>()
                .map_err(|_| err("import", format!("{source} line {line_no}: `{w}` is not a number")))?;
            if !v[i].is_finite() {
                return Err(err("import", format!("{source} line {line_no}: `{w}` is not finite")));
            }
        }
        if v[3] <= 0.0 {
            return Err(err(
                "import",
                format!("{source} line {line_no}: the radius {} must be > 0 m", v[3]),
            ));
        }
        if let Some(vs) = &spec.vessel
            && 2.0 * v[3] >= vs.smallest_dimension()
        {
            return Err(err(
                "vessel",
                format!(
                    "{source} line {line_no}: a sphere of radius {} m does not fit in the vessel (smallest dimension {} m)",
                    v[3],
                    vs.smallest_dimension()
                ),
            ));
        }
        pos.push([v[0], v[1], v[2]]);
        rad.push(v[3]);
        if rad.len() as u64 > MAX_COUNT {
            return Err(err(
                "import",
                format!("{source}: more than the limit of {MAX_COUNT} particles"),
            ));
        }
    }
    if rad.len() < 2 {
        return Err(err(
            "import",
            format!("{source}: {} particles; a specimen needs at least 2", rad.len()),
        ));
    }
    let mut p = Packer::new(
        pos,
        rad,
        1.0,
        spec.packing_modulus,
        spec.vessel.clone(),
        spec.max_iterations,
    );
    let crit = Crit {
        force_ratio: spec.force_ratio,
        loose: LOOSE_OVERLAP,
        max_steps: u64::MAX,
        servo: None,
    };
    let mut floaters = 0;
    for pass in 0..8 {
        if spec.relax {
            p.relax(&crit)?;
        }
        let removed = p.remove_floaters(spec.min_contacts, spec.bond_gap_ratio);
        floaters += removed;
        if p.n() < 2 {
            return Err(err(
                "min_contacts",
                "fewer than 2 particles are left after the floaters are removed",
            ));
        }
        if removed == 0 || !spec.relax || pass == 7 {
            break;
        }
    }
    let vessel = match &spec.vessel {
        Some(v) => v.clone(),
        None => {
            // The bounding box of the spheres, centred at the origin.
            let (lo, hi) = p.sphere_bounds();
            let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
            for x in &mut p.pos {
                for k in 0..3 {
                    x[k] -= c[k];
                }
            }
            let size = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
            let v = Vessel::Prism { size };
            v.validate("vessel")?;
            p.stress_volume = v.volume();
            v
        }
    };
    let ev = p.eval_now();
    let mut genesis = serde_json::to_value(spec).map_err(|e| err("", format!("cannot record the spec: {e}")))?;
    if let serde_json::Value::Object(m) = &mut genesis {
        m.insert("import".into(), source.into());
        let h: String = Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        m.insert("sha256".into(), h.into());
    }
    let method = format!(
        "import of {source}{}, frictionless linear contacts (E* = {} Pa)",
        if spec.relax {
            " relaxed with FIRE"
        } else {
            " (not relaxed)"
        },
        spec.packing_modulus
    );
    finish(p, ev, genesis, vessel, method, spec.bond_gap_ratio, floaters, t0)
}

#[allow(clippy::too_many_arguments)]
fn finish(
    mut p: Packer,
    ev: Eval,
    genesis: serde_json::Value,
    vessel: Vessel,
    method: String,
    gap_ratio: f64,
    floaters: usize,
    t0: std::time::Instant,
) -> Result<Specimen, SceneError> {
    p.rebuild_with_skin(gap_ratio);
    let n = p.n();
    let mut bonds = Vec::new();
    let mut touching = 0usize;
    let mut max_overlap = 0.0f64;
    for &(a, b) in &p.pairs {
        let (i, j) = (a as usize, b as usize);
        let d = dist(p.pos[i], p.pos[j]);
        let (ri, rj) = (p.rad[i], p.rad[j]);
        let gap = d - ri - rj;
        let rmin = ri.min(rj);
        if gap < 0.0 {
            touching += 1;
            max_overlap = max_overlap.max(-gap / rmin);
        }
        if gap <= gap_ratio * rmin {
            bonds.push([a, b]);
        }
    }
    bonds.sort_unstable();
    let volume = vessel.volume();
    let solid: f64 = p.rad.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
    let mean = p.rad.iter().sum::<f64>() / n as f64;
    let var = p.rad.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / n as f64;
    let mut max_wall = 0.0f64;
    if p.walls.is_some() {
        for i in 0..n {
            max_wall = max_wall.max((p.rad[i] - vessel.depth(p.pos[i])) / p.rad[i]);
        }
    }
    if p.pos.iter().flatten().any(|x| !x.is_finite()) {
        return Err(err(
            "packing_modulus",
            "the relaxation diverged (a position became NaN or infinite)",
        ));
    }
    let report = GenesisReport {
        method,
        particles: n,
        bonds: bonds.len(),
        porosity: 1.0 - solid / volume,
        coordination_all: 2.0 * touching as f64 / n as f64,
        coordination_bonded: 2.0 * bonds.len() as f64 / n as f64,
        radius_min: p.rad.iter().cloned().fold(f64::INFINITY, f64::min),
        radius_max: p.rad.iter().cloned().fold(0.0, f64::max),
        radius_mean: mean,
        radius_std: var.sqrt(),
        locked_in_stress: p.stress(&ev),
        max_overlap_ratio: max_overlap,
        floaters_removed: floaters,
        particles_across: vessel.smallest_dimension() / (2.0 * mean),
        iterations: p.iterations,
        wall_time_s: t0.elapsed().as_secs_f64(),
        max_wall_overlap_ratio: max_wall.max(0.0),
        unbalanced_ratio: ev.ratio(),
    };
    Ok(Specimen::new(genesis, vessel, p.rad, p.pos, bonds, report))
}

/// A point where a sphere of radius r lies wholly inside the vessel.
fn random_inside(v: &Vessel, r: f64, rng: &mut rand_pcg::Pcg64) -> [f64; 3] {
    let mut u = |h: f64| (2.0 * rng.random::<f64>() - 1.0) * h.max(0.0);
    match *v {
        Vessel::Prism { size } => [u(0.5 * size[0] - r), u(0.5 * size[1] - r), u(0.5 * size[2] - r)],
        Vessel::Cylinder { diameter, height } => {
            let a = 0.5 * diameter - r;
            let z = u(0.5 * height - r);
            loop {
                let (x, y) = (u(a), u(a));
                if x * x + y * y <= a * a {
                    return [x, y, z];
                }
            }
        }
        Vessel::Disc { diameter, thickness } => {
            let a = 0.5 * diameter - r;
            let y = u(0.5 * thickness - r);
            loop {
                let (x, z) = (u(a), u(a));
                if x * x + z * z <= a * a {
                    return [x, y, z];
                }
            }
        }
    }
}

#[inline]
fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// When a relaxation stops.
struct Crit {
    /// Unbalanced-force ratio of equilibrium.
    force_ratio: f64,
    /// Largest overlap ratio of a loose packing.
    loose: f64,
    /// Step cap of this relaxation.
    max_steps: u64,
    /// Stress servo: (target stress, Pa; relative tolerance). The radii are
    /// scaled at every step towards the target and the relaxation ends only
    /// in equilibrium within the tolerance.
    servo: Option<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum End {
    Equilibrium,
    Loose,
    Cap,
}

/// What a force evaluation measured.
#[derive(Clone, Copy, Debug, Default)]
struct Eval {
    /// Sum of |f| over contacts (walls included), N.
    contact_force: f64,
    /// Number of contacts.
    contacts: usize,
    /// Sum over particles of |net force|, N.
    net_force: f64,
    /// Number of particles.
    particles: usize,
    /// Largest sphere-sphere overlap over the smaller radius.
    max_overlap: f64,
    /// Sum of |f| times branch length, N m.
    virial: f64,
    /// Largest sphere-wall overlap over the sphere's radius.
    max_wall: f64,
}

impl Eval {
    fn ratio(&self) -> f64 {
        if self.contacts == 0 || self.contact_force <= 0.0 {
            0.0
        } else {
            (self.net_force / self.particles as f64) / (self.contact_force / self.contacts as f64)
        }
    }
}

/// The packing's state and its neighbour list.
struct Packer {
    pos: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
    force: Vec<[f64; 3]>,
    /// Relative radii (the radii over the scale).
    rel: Vec<f64>,
    rad: Vec<f64>,
    inv_mass: Vec<f64>,
    scale: f64,
    /// E* pi.
    kfac: f64,
    /// E*, Pa.
    modulus: f64,
    /// Largest scale the stress servo may reach.
    servo_limit: f64,
    walls: Option<Vessel>,
    /// Volume the stress is averaged over, m^3.
    stress_volume: f64,
    pairs: Vec<(u32, u32)>,
    ref_pos: Vec<[f64; 3]>,
    ref_scale: f64,
    skin: f64,
    rel_max: f64,
    iterations: u64,
    budget: u64,
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    cell_of: Vec<u32>,
}

impl Packer {
    fn new(pos: Vec<[f64; 3]>, rel: Vec<f64>, scale: f64, modulus: f64, walls: Option<Vessel>, budget: u64) -> Self {
        let n = pos.len();
        let rel_max = rel.iter().cloned().fold(0.0, f64::max);
        let mut p = Packer {
            vel: vec![[0.0; 3]; n],
            force: vec![[0.0; 3]; n],
            rad: vec![0.0; n],
            inv_mass: vec![0.0; n],
            pos,
            rel,
            scale,
            kfac: modulus * PI,
            modulus,
            servo_limit: f64::INFINITY,
            stress_volume: 0.0,
            walls,
            pairs: Vec::new(),
            ref_pos: Vec::new(),
            ref_scale: scale,
            skin: 0.0,
            rel_max,
            iterations: 0,
            budget,
            cell_start: Vec::new(),
            cell_items: Vec::new(),
            cell_of: Vec::new(),
        };
        p.stress_volume = match &p.walls {
            Some(v) => v.volume(),
            None => {
                let (lo, hi) = p.sphere_bounds();
                (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
            }
        };
        p.set_scale(scale);
        p
    }

    fn n(&self) -> usize {
        self.pos.len()
    }

    fn set_scale(&mut self, s: f64) {
        self.scale = s;
        for i in 0..self.n() {
            self.rad[i] = self.rel[i] * s;
            self.inv_mass[i] = 1.0 / (self.kfac * self.rad[i]);
        }
    }

    fn sphere_bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (x, r) in self.pos.iter().zip(&self.rad) {
            for k in 0..3 {
                lo[k] = lo[k].min(x[k] - r);
                hi[k] = hi[k].max(x[k] + r);
            }
        }
        (lo, hi)
    }

    fn stress(&self, ev: &Eval) -> f64 {
        if self.stress_volume > 0.0 {
            ev.virial / (3.0 * self.stress_volume)
        } else {
            0.0
        }
    }

    /// Rebuilds the pair list with a skin of at least `gap_ratio` times the
    /// largest radius (so every bondable pair is listed).
    fn rebuild_with_skin(&mut self, gap_ratio: f64) {
        let mean = self.rad.iter().sum::<f64>() / self.n() as f64;
        let skin = (SKIN * mean).max(2.0 * gap_ratio * self.rel_max * self.scale);
        self.build(skin);
    }

    fn needs_rebuild(&self) -> bool {
        if self.ref_pos.len() != self.n() {
            return true;
        }
        let mut m2 = 0.0f64;
        for (x, r) in self.pos.iter().zip(&self.ref_pos) {
            let d = [x[0] - r[0], x[1] - r[1], x[2] - r[2]];
            m2 = m2.max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        let growth = (self.scale - self.ref_scale).max(0.0) * self.rel_max;
        2.0 * m2.sqrt() + 2.0 * growth >= self.skin
    }

    /// Cell grid (cell size 2 R_max + skin) over the particles' bounding
    /// box, then every pair within reach.
    fn build(&mut self, skin: f64) {
        let n = self.n();
        self.skin = skin;
        let rmax = self.rel_max * self.scale;
        let mut c = 2.0 * rmax + skin;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for x in &self.pos {
            for k in 0..3 {
                lo[k] = lo[k].min(x[k]);
                hi[k] = hi[k].max(x[k]);
            }
        }
        let cap = (8 * n).max(64) as f64;
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let cells = |c: f64| ext.iter().map(|e| (e / c).floor() + 1.0).product::<f64>();
        if cells(c) > cap {
            c *= (cells(c) / cap).cbrt() * 1.01;
        }
        let dims = [0, 1, 2].map(|k| ((ext[k] / c).floor() as usize + 1).max(1));
        let ncell = dims[0] * dims[1] * dims[2];
        let cell_coord =
            |x: [f64; 3]| [0, 1, 2].map(|k| (((x[k] - lo[k]) / c).floor().max(0.0) as usize).min(dims[k] - 1));
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for x in &self.pos {
            let q = cell_coord(*x);
            let id = (q[2] * dims[1] + q[1]) * dims[0] + q[0];
            self.cell_of.push(id as u32);
            self.cell_start[id + 1] += 1;
        }
        for i in 0..ncell {
            self.cell_start[i + 1] += self.cell_start[i];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        let mut fill: Vec<u32> = self.cell_start[..ncell].to_vec();
        for (i, &cid) in self.cell_of.iter().enumerate() {
            self.cell_items[fill[cid as usize] as usize] = i as u32;
            fill[cid as usize] += 1;
        }
        self.pairs.clear();
        for i in 0..n {
            let q = cell_coord(self.pos[i]);
            let xi = self.pos[i];
            let ri = self.rad[i];
            for dz in -1i64..=1 {
                let z = q[2] as i64 + dz;
                if z < 0 || z >= dims[2] as i64 {
                    continue;
                }
                for dy in -1i64..=1 {
                    let y = q[1] as i64 + dy;
                    if y < 0 || y >= dims[1] as i64 {
                        continue;
                    }
                    for dx in -1i64..=1 {
                        let x = q[0] as i64 + dx;
                        if x < 0 || x >= dims[0] as i64 {
                            continue;
                        }
                        let id = ((z as usize) * dims[1] + y as usize) * dims[0] + x as usize;
                        let (s, e) = (self.cell_start[id] as usize, self.cell_start[id + 1] as usize);
                        for &j in &self.cell_items[s..e] {
                            if (j as usize) <= i {
                                continue;
                            }
                            let xj = self.pos[j as usize];
                            let reach = ri + self.rad[j as usize] + skin;
                            let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
                            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach {
                                self.pairs.push((i as u32, j));
                            }
                        }
                    }
                }
            }
        }
        // Sorted, so that the force sums run in one fixed order.
        self.pairs.sort_unstable();
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(&self.pos);
        self.ref_scale = self.scale;
    }

    /// Forces at the current state (rebuilding the list if needed).
    fn eval_now(&mut self) -> Eval {
        if self.needs_rebuild() {
            let mean = self.rad.iter().sum::<f64>() / self.n() as f64;
            self.build(SKIN * mean);
        }
        self.eval()
    }

    fn eval(&mut self) -> Eval {
        let mut ev = Eval {
            particles: self.n(),
            ..Eval::default()
        };
        for f in &mut self.force {
            *f = [0.0; 3];
        }
        let pos = &self.pos;
        let rad = &self.rad;
        let force = &mut self.force;
        for &(a, b) in &self.pairs {
            let (i, j) = (a as usize, b as usize);
            let (xi, xj) = (pos[i], pos[j]);
            let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
            let sum = rad[i] + rad[j];
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if d2 >= sum * sum {
                continue;
            }
            let len = d2.sqrt();
            let rmin = rad[i].min(rad[j]);
            let delta = sum - len;
            let fmag = self.kfac * rmin * rmin / sum * delta;
            // Coincident centres: push apart along x (deterministic).
            let n = if len > 1e-12 * sum {
                [d[0] / len, d[1] / len, d[2] / len]
            } else {
                [1.0, 0.0, 0.0]
            };
            for k in 0..3 {
                force[j][k] += fmag * n[k];
                force[i][k] -= fmag * n[k];
            }
            ev.contacts += 1;
            ev.contact_force += fmag;
            ev.virial += fmag * len;
            ev.max_overlap = ev.max_overlap.max(delta / rmin);
        }
        if let Some(v) = &self.walls {
            for i in 0..pos.len() {
                let x = pos[i];
                let r = rad[i];
                let kw = self.kfac * r;
                let mut wall = |gap: f64, dir: [f64; 3]| {
                    let delta = r - gap;
                    if delta > 0.0 {
                        let f = kw * delta;
                        for k in 0..3 {
                            force[i][k] += f * dir[k];
                        }
                        ev.contacts += 1;
                        ev.contact_force += f;
                        ev.virial += f * gap.max(0.0);
                        ev.max_wall = ev.max_wall.max(delta / r);
                    }
                };
                match *v {
                    Vessel::Prism { size } => {
                        for k in 0..3 {
                            let mut e = [0.0; 3];
                            e[k] = -1.0;
                            wall(0.5 * size[k] - x[k], e);
                            e[k] = 1.0;
                            wall(0.5 * size[k] + x[k], e);
                        }
                    }
                    Vessel::Cylinder { diameter, height } => {
                        radial(&mut wall, 0.5 * diameter, r, x, 0, 1);
                        wall(0.5 * height - x[2], [0.0, 0.0, -1.0]);
                        wall(0.5 * height + x[2], [0.0, 0.0, 1.0]);
                    }
                    Vessel::Disc { diameter, thickness } => {
                        radial(&mut wall, 0.5 * diameter, r, x, 0, 2);
                        wall(0.5 * thickness - x[1], [0.0, -1.0, 0.0]);
                        wall(0.5 * thickness + x[1], [0.0, 1.0, 0.0]);
                    }
                }
            }
        }
        for f in force.iter() {
            ev.net_force += (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        }
        ev
    }

    /// FIRE until the criterion holds; errors when the genesis's iteration
    /// budget runs out.
    fn relax(&mut self, crit: &Crit) -> Result<(End, Eval), SceneError> {
        const DT0: f64 = 0.05;
        const DT_MAX: f64 = 1.0;
        const ALPHA0: f64 = 0.1;
        const N_MIN: u32 = 5;
        let n = self.n();
        for v in &mut self.vel {
            *v = [0.0; 3];
        }
        let mut dt = DT0;
        let mut alpha = ALPHA0;
        let mut npos = 0u32;
        let mut steps = 0u64;
        loop {
            let ev = self.eval_now();
            let sigma = self.stress(&ev);
            let end = if let Some((t, tol)) = crit.servo {
                if ev.contacts > 0 && ev.ratio() < crit.force_ratio && (sigma - t).abs() <= tol * t {
                    Some(End::Equilibrium)
                } else {
                    None
                }
            } else if ev.contacts == 0 || (ev.max_overlap < crit.loose && ev.max_wall < crit.loose) {
                Some(End::Loose)
            } else if ev.ratio() < crit.force_ratio {
                Some(End::Equilibrium)
            } else if steps >= crit.max_steps {
                Some(End::Cap)
            } else {
                None
            };
            if let Some(end) = end {
                return Ok((end, ev));
            }
            if self.iterations >= self.budget {
                return Err(err(
                    "max_iterations",
                    format!(
                        "the relaxation used all {} iterations without reaching equilibrium \
                         (unbalanced-force ratio {:.2e}, asked {:.1e}): raise max_iterations or force_ratio",
                        self.budget,
                        ev.ratio(),
                        crit.force_ratio
                    ),
                ));
            }
            if !ev.net_force.is_finite() {
                return Err(err(
                    "packing_modulus",
                    "the relaxation diverged (a force became NaN or infinite)",
                ));
            }
            steps += 1;
            self.iterations += 1;
            if let Some((t, _)) = crit.servo {
                // sigma ~ E*/2 (delta / R) near jamming: move 3% of the way
                // to the target per step, at most 2e-5 of the scale (0.01 to
                // 0.3 measured: 0.03 and above settle 1.5-5x faster than 0.01).
                let rate = (SERVO_GAIN * (t - sigma) / (0.5 * self.modulus)).clamp(-SERVO_MAX, SERVO_MAX);
                self.set_scale(self.scale * (1.0 + rate));
                if self.scale > self.servo_limit {
                    return Err(err(
                        "target.stress",
                        "the radii grew past a solid fraction of 0.9 without reaching it",
                    ));
                }
            }
            // FIRE on accelerations a = F / m.
            let (mut p, mut vv, mut aa) = (0.0, 0.0, 0.0);
            for i in 0..n {
                let w = self.inv_mass[i];
                for k in 0..3 {
                    let a = self.force[i][k] * w;
                    p += a * self.vel[i][k];
                    vv += self.vel[i][k] * self.vel[i][k];
                    aa += a * a;
                }
            }
            if p > 0.0 {
                let mix = if aa > 0.0 { alpha * (vv / aa).sqrt() } else { 0.0 };
                for i in 0..n {
                    let w = self.inv_mass[i];
                    for k in 0..3 {
                        self.vel[i][k] = (1.0 - alpha) * self.vel[i][k] + mix * self.force[i][k] * w;
                    }
                }
                npos += 1;
                if npos > N_MIN {
                    dt = (dt * 1.1).min(DT_MAX);
                    alpha *= 0.99;
                }
            } else {
                npos = 0;
                dt *= 0.5;
                alpha = ALPHA0;
                for i in 0..n {
                    for k in 0..3 {
                        self.pos[i][k] -= 0.5 * dt * self.vel[i][k];
                    }
                    self.vel[i] = [0.0; 3];
                }
            }
            for i in 0..n {
                let w = self.inv_mass[i];
                for k in 0..3 {
                    self.vel[i][k] += dt * self.force[i][k] * w;
                    self.pos[i][k] += dt * self.vel[i][k];
                }
            }
        }
    }

    /// Removes, repeatedly, every particle with fewer than `min` bondable
    /// neighbours (gap <= gap_ratio * min radius); keeps the order of the
    /// rest. Returns how many were removed.
    fn remove_floaters(&mut self, min: u32, gap_ratio: f64) -> usize {
        if min == 0 {
            return 0;
        }
        self.rebuild_with_skin(gap_ratio);
        let n = self.n();
        let mut count = vec![0u32; n];
        let mut links = Vec::new();
        for &(a, b) in &self.pairs {
            let (i, j) = (a as usize, b as usize);
            let gap = dist(self.pos[i], self.pos[j]) - self.rad[i] - self.rad[j];
            if gap <= gap_ratio * self.rad[i].min(self.rad[j]) {
                count[i] += 1;
                count[j] += 1;
                links.push((a, b));
            }
        }
        // Adjacency (CSR) of the bondable pairs.
        let mut start = vec![0usize; n + 1];
        for &(a, b) in &links {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut adj = vec![0u32; start[n]];
        for &(a, b) in &links {
            adj[fill[a as usize]] = b;
            fill[a as usize] += 1;
            adj[fill[b as usize]] = a;
            fill[b as usize] += 1;
        }
        if let Some(v) = &self.walls {
            for (i, c) in count.iter_mut().enumerate() {
                let r = self.rad[i];
                let (d, k) = wall_distances(v, self.pos[i]);
                *c += d[..k].iter().filter(|&&g| g - r <= gap_ratio * r).count() as u32;
            }
        }
        let mut removed = vec![false; n];
        let mut stack: Vec<usize> = (0..n).filter(|&i| count[i] < min).collect();
        for &i in &stack {
            removed[i] = true;
        }
        while let Some(i) = stack.pop() {
            for &j in &adj[start[i]..start[i + 1]] {
                let j = j as usize;
                if !removed[j] {
                    count[j] -= 1;
                    if count[j] < min {
                        removed[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        let k = removed.iter().filter(|&&r| r).count();
        if k == 0 {
            return 0;
        }
        let keep = |v: &mut Vec<[f64; 3]>| {
            let mut it = removed.iter();
            v.retain(|_| !*it.next().unwrap_or(&false));
        };
        keep(&mut self.pos);
        keep(&mut self.vel);
        keep(&mut self.force);
        let keep1 = |v: &mut Vec<f64>| {
            let mut it = removed.iter();
            v.retain(|_| !*it.next().unwrap_or(&false));
        };
        keep1(&mut self.rel);
        keep1(&mut self.rad);
        keep1(&mut self.inv_mass);
        self.ref_pos.clear();
        k
    }
}

/// The contact of a sphere at `x` with the side of a cylinder of radius `a`
/// whose axis is normal to the plane of coordinates `u`, `v`.
#[inline(always)]
fn radial(wall: &mut impl FnMut(f64, [f64; 3]), a: f64, r: f64, x: [f64; 3], u: usize, v: usize) {
    let r2 = x[u] * x[u] + x[v] * x[v];
    // Far from the side (the usual case): no contact, no square root.
    if a > r && r2 < (a - r) * (a - r) {
        return;
    }
    let rr = r2.sqrt();
    let mut dir = [0.0; 3];
    if rr > 0.0 {
        dir[u] = -x[u] / rr;
        dir[v] = -x[v] / rr;
    } else {
        dir[u] = -1.0;
    }
    wall(a - rr, dir);
}

/// Distances from `x` to each wall surface of the vessel (positive inside),
/// m, and how many surfaces it has.
pub fn wall_distances(v: &Vessel, x: [f64; 3]) -> ([f64; 6], usize) {
    let mut d = [0.0; 6];
    match *v {
        Vessel::Prism { size } => {
            for k in 0..3 {
                d[2 * k] = 0.5 * size[k] - x[k];
                d[2 * k + 1] = 0.5 * size[k] + x[k];
            }
            (d, 6)
        }
        Vessel::Cylinder { diameter, height } => {
            d[0] = 0.5 * diameter - (x[0] * x[0] + x[1] * x[1]).sqrt();
            d[1] = 0.5 * height - x[2];
            d[2] = 0.5 * height + x[2];
            (d, 3)
        }
        Vessel::Disc { diameter, thickness } => {
            d[0] = 0.5 * diameter - (x[0] * x[0] + x[2] * x[2]).sqrt();
            d[1] = 0.5 * thickness - x[1];
            d[2] = 0.5 * thickness + x[1];
            (d, 3)
        }
    }
}
