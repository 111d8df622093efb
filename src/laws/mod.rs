//! Contact and bond laws, one per file, all behind the [`Law`] trait.
//!
//! A law is its parameters (validated when the scene is read) plus a function
//! from the pair's kinematics and its own typed history to the force and
//! moment on body B. Like LAMMPS's granular sub-models, each law declares the
//! history it keeps ([`Law::HISTORY`]). The engine keeps the set of laws in
//! enums ([`ContactModel`], [`BondModel`]) so the hot loops use static
//! dispatch.

pub mod ding_zhang;
pub mod linear;
pub mod parallel_bond;

use crate::Vec3;
use crate::geometry::PairKinematics;

pub use ding_zhang::{DingZhang, NormalStressForShear};
pub use linear::{Linear, LinearState};
pub use parallel_bond::{BondSection, BondState, NormalUpdate, ParallelBond};

/// What a law returns for one pair at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Response {
    /// Force the pair applies to body B, global components, N (A gets minus it).
    pub force_on_b: Vec3,
    /// Pure moment (bond bending plus twisting, or rolling and twisting
    /// resistance) on B, global components, N m; not the lever-arm torque.
    pub moment_on_b: Vec3,
    /// Normal force, compression positive, N.
    pub normal_force: f64,
    /// Magnitude of the shear force, N.
    pub shear_force: f64,
    /// Twisting moment about the normal A to B (signed), N m.
    pub twist_moment: f64,
    /// Magnitude of the bending (rolling) moment, N m.
    pub bending_moment: f64,
    /// Set on the step a bond breaks; the bond then carries nothing.
    pub failure: Option<Failure>,
}

impl Response {
    /// Sum of two laws acting in parallel on the same pair. The scalar
    /// diagnostics are recomputed from the summed vectors.
    pub fn parallel(self, other: Response, normal: Vec3) -> Response {
        let force_on_b = self.force_on_b + other.force_on_b;
        let moment_on_b = self.moment_on_b + other.moment_on_b;
        let fn_ = force_on_b.dot(&normal);
        let mt = moment_on_b.dot(&normal);
        Response {
            force_on_b,
            moment_on_b,
            normal_force: fn_,
            shear_force: (force_on_b - normal * fn_).norm(),
            twist_moment: mt,
            bending_moment: (moment_on_b - normal * mt).norm(),
            failure: self.failure.or(other.failure),
        }
    }
}

/// How a bond failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureMode {
    /// The peripheral tensile stress reached the tensile strength.
    Tension,
    /// The shear stress reached the shear strength.
    Shear,
}

impl FailureMode {
    /// Lower-case name used in `breaks.csv`.
    pub fn name(self) -> &'static str {
        match self {
            FailureMode::Tension => "tension",
            FailureMode::Shear => "shear",
        }
    }
}

/// A bond's failure: the stresses at failure and the strength crossed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Failure {
    /// Mode of failure.
    pub mode: FailureMode,
    /// Normal stress, tension positive, Pa (as the law defines it).
    pub sigma: f64,
    /// Shear stress, Pa (as the law defines it).
    pub tau: f64,
    /// The strength that was reached, Pa (tensile strength for tension, the
    /// shear strength at the current normal stress for shear).
    pub strength: f64,
}

/// A contact or bond law.
pub trait Law {
    /// The per-pair history the law keeps.
    type State: Clone + std::fmt::Debug;
    /// Name used in scenes and outputs.
    const NAME: &'static str;
    /// Names of the history variables, for documentation and `run.json`.
    const HISTORY: &'static [&'static str];
    /// Advances the history by one step and returns the force and moment on B.
    fn apply(&self, kin: &PairKinematics, state: &mut Self::State) -> Response;
    /// The force and moment the pair carries in its current state, without
    /// advancing anything (for recording).
    fn report(&self, kin: &PairKinematics, state: &Self::State) -> Response;
}

/// The frictional contact laws the engine knows.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactModel {
    /// PFC linear model, section 1 of bond-laws.md.
    Linear(Linear),
}

impl ContactModel {
    /// Normal stiffness of this law for a pair, N/m, for time-step estimates.
    pub fn normal_stiffness(&self, radius_a: f64, radius_b: f64) -> f64 {
        match self {
            ContactModel::Linear(l) => l.stiffness(radius_a, radius_b).0,
        }
    }
    /// Shear stiffness, N/m.
    pub fn shear_stiffness(&self, radius_a: f64, radius_b: f64) -> f64 {
        match self {
            ContactModel::Linear(l) => l.stiffness(radius_a, radius_b).1,
        }
    }
    /// Name of the law.
    pub fn name(&self) -> &'static str {
        match self {
            ContactModel::Linear(_) => Linear::NAME,
        }
    }
    /// Whether [`ContactModel::apply`] reads the increments and the frame
    /// transport of a pair that does not touch. The linear contact does not:
    /// apart, it only clears its history, so the engine need not compute them.
    #[inline]
    pub fn reads_increments_apart(&self) -> bool {
        match self {
            ContactModel::Linear(_) => false,
        }
    }
    /// Advances one pair.
    #[inline]
    pub fn apply(&self, kin: &PairKinematics, state: &mut LinearState) -> Response {
        match self {
            ContactModel::Linear(l) => l.apply(kin, state),
        }
    }
    /// Reports one pair without advancing it.
    pub fn report(&self, kin: &PairKinematics, state: &LinearState) -> Response {
        match self {
            ContactModel::Linear(l) => l.report(kin, state),
        }
    }
}

/// The bond laws the engine knows.
#[derive(Clone, Debug, PartialEq)]
pub enum BondModel {
    /// Potyondy & Cundall (2004) parallel bond.
    ParallelBond(ParallelBond),
    /// Ding & Zhang (2014) bond: moment contribution and Mohr-Coulomb.
    DingZhang(DingZhang),
}

impl BondModel {
    /// Name of the law.
    pub fn name(&self) -> &'static str {
        match self {
            BondModel::ParallelBond(_) => ParallelBond::NAME,
            BondModel::DingZhang(_) => DingZhang::NAME,
        }
    }
    /// The elastic part shared by both laws.
    pub fn elastic(&self) -> &parallel_bond::BondElastic {
        match self {
            BondModel::ParallelBond(b) => &b.elastic,
            BondModel::DingZhang(b) => &b.elastic,
        }
    }
    /// Advances one bond.
    #[inline]
    pub fn apply(&self, kin: &PairKinematics, state: &mut BondState) -> Response {
        match self {
            BondModel::ParallelBond(b) => b.apply(kin, state),
            BondModel::DingZhang(b) => b.apply(kin, state),
        }
    }
    /// Reports one bond without advancing it.
    pub fn report(&self, kin: &PairKinematics, state: &BondState) -> Response {
        match self {
            BondModel::ParallelBond(b) => b.report(kin, state),
            BondModel::DingZhang(b) => b.report(kin, state),
        }
    }
}
