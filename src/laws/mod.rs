//! Contact and bond laws, one per file, all behind the [`Law`] trait.
//!
//! A law is its parameters (validated when the scene is read) plus a function
//! from the pair's kinematics and its own typed history to the force and
//! moment on body B. Like LAMMPS's granular sub-models, each law declares the
//! history it keeps ([`Law::HISTORY`]). The engine keeps the set of laws in
//! enums ([`ContactModel`], [`BondModel`]) so the hot loops use static
//! dispatch.

pub mod ding_zhang;
pub mod lammps_bpm_rotational;
pub mod lammps_granular;
pub mod liggghts_gran;
pub mod liggghts_hertz;
pub mod liggghts_hooke;
pub mod linear;
pub mod parallel_bond;
pub mod yade_cohfrict;
pub mod yade_frict;
pub mod yade_jcfpm;

use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};

pub use ding_zhang::{DingZhang, NormalStressForShear};
pub use lammps_bpm_rotational::LammpsBpmRotational;
pub use lammps_granular::LammpsGranular;
pub use liggghts_hertz::LiggghtsHertz;
pub use liggghts_hooke::LiggghtsHooke;
pub use linear::Linear;
pub use parallel_bond::{BondSection, BondState, NormalUpdate, ParallelBond};
pub use yade_cohfrict::YadeCohFrict;
pub use yade_frict::YadeFrict;
pub use yade_jcfpm::{YadeJcfpm, YadeJcfpmBond};

/// The switches of a YADE interaction (docs/peers/yade.md, section 2): what
/// its `Interaction` and `phys` say beyond the numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct YadeFlags {
    /// The interaction is real (has geom and phys); false once erased.
    pub real: bool,
    /// Made real and not yet seen by the law (`isFresh`).
    pub fresh: bool,
    /// Cohesion intact (CohFrict: not `cohesionBroken`; JCFpm: `isCohesive`).
    pub cohesive: bool,
    /// The phys was made cohesive (JCFpm: keeps the intact friction angle).
    pub made_cohesive: bool,
    /// The phys is `fragile` (CohFrict).
    pub fragile: bool,
}

/// What a YADE bond law keeps beyond [`BondState`]'s forces (zero and
/// unused for the other laws).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct YadeHistory {
    /// CohFrict's `moment_twist` on B, N m (a vector: the incremental form
    /// rotates it with the contact).
    pub moment_twist: Vec3,
    /// CohFrict: `unp`, m; JCFpm: `initD`, m.
    pub offset: f64,
    /// CohFrict: the phys's `unpMax`, m.
    pub unp_max: f64,
    /// The interaction's switches.
    pub flags: YadeFlags,
}

/// The history a frictional contact keeps between steps, one flat record for
/// every contact law (as LAMMPS's granular sub-models share one history
/// array): each law's `HISTORY` says what its fields mean.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactHistory {
    /// The tangential history: the linear law's shear force on B (N), or
    /// LIGGGHTS's shear displacement of B relative to A (m).
    pub tangential: Vec3,
    /// The rolling history: LIGGGHTS epsd2's rolling torque on B (N m, in
    /// global components, never rotated), or LAMMPS sds's rolling
    /// displacement (m).
    pub rolling: Vec3,
    /// The twisting history: LAMMPS marshall/sds's twist angle of A
    /// relative to B about LAMMPS's normal (rad); unused by the other laws.
    pub twisting: f64,
}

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
    /// A non-fragile YADE CohFrict bond whose plastic opening exceeded unpMax.
    PlasticTension,
    /// The bending moment dominated the breakage measure
    /// (`lammps_bpm_rotational`).
    Bending,
    /// The twisting moment dominated the breakage measure
    /// (`lammps_bpm_rotational`).
    Twisting,
}

impl FailureMode {
    /// Lower-case name used in `breaks.csv`.
    pub fn name(self) -> &'static str {
        match self {
            FailureMode::Tension => "tension",
            FailureMode::Shear => "shear",
            FailureMode::PlasticTension => "plastic_tension",
            FailureMode::Bending => "bending",
            FailureMode::Twisting => "twisting",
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
    /// LIGGGHTS 3.8.0 hooke with tangential history (and sjkr cohesion).
    LiggghtsHooke(LiggghtsHooke),
    /// LIGGGHTS 3.8.0 hertz with tangential history (and sjkr cohesion).
    LiggghtsHertz(LiggghtsHertz),
    /// YADE 2023.02a FrictMat, CundallStrack.
    YadeFrict(YadeFrict),
    /// YADE 2023.02a JCFpm, the frictional (never cohesive) interaction.
    YadeJcfpm(YadeJcfpm),
    /// LAMMPS (22 Jul 2025) `pair_style granular`.
    LammpsGranular(LammpsGranular),
}

impl ContactModel {
    /// (normal, shear) stiffness of this law for a pair, N/m, for time-step
    /// estimates and energies (at the pair's current overlap).
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        match self {
            ContactModel::Linear(l) => l.stiffness(kin.radius_a, kin.radius_b),
            ContactModel::LiggghtsHooke(l) => l.stiffness(kin),
            ContactModel::LiggghtsHertz(l) => l.stiffness(kin),
            ContactModel::YadeFrict(l) => l.stiffness(kin),
            ContactModel::YadeJcfpm(l) => l.stiffness(kin),
            ContactModel::LammpsGranular(l) => l.stiffness(kin),
        }
    }
    /// Strain energy stored in the pair, J.
    pub fn strain_energy(&self, kin: &PairKinematics, state: &ContactHistory) -> f64 {
        match self {
            ContactModel::Linear(l) => {
                if !kin.touching() {
                    return 0.0;
                }
                let (kn, ks) = l.stiffness(kin.radius_a, kin.radius_b);
                0.5 * kn * kin.overlap * kin.overlap + 0.5 * state.tangential.norm_squared() / ks
            }
            ContactModel::LiggghtsHooke(l) => l.strain_energy(kin, state),
            ContactModel::LiggghtsHertz(l) => l.strain_energy(kin, state),
            ContactModel::YadeFrict(l) => l.strain_energy(kin, state),
            ContactModel::YadeJcfpm(l) => l.contact_energy(kin, state),
            ContactModel::LammpsGranular(l) => l.strain_energy(kin, state),
        }
    }
    /// Name of the law.
    pub fn name(&self) -> &'static str {
        match self {
            ContactModel::Linear(_) => Linear::NAME,
            ContactModel::LiggghtsHooke(_) => LiggghtsHooke::NAME,
            ContactModel::LiggghtsHertz(_) => LiggghtsHertz::NAME,
            ContactModel::YadeFrict(_) => YadeFrict::NAME,
            ContactModel::YadeJcfpm(_) => YadeJcfpm::NAME,
            ContactModel::LammpsGranular(_) => LammpsGranular::NAME,
        }
    }
    /// Whether [`ContactModel::apply`] reads the increments and the frame
    /// transport of a pair that does not touch. No law does: apart, the
    /// linear contact and LAMMPS's clear their history, LIGGGHTS's keep it
    /// and YADE's erase the interaction, so the engine need not compute them.
    #[inline]
    pub fn reads_increments_apart(&self) -> bool {
        match self {
            ContactModel::Linear(_)
            | ContactModel::LiggghtsHooke(_)
            | ContactModel::LiggghtsHertz(_)
            | ContactModel::YadeFrict(_)
            | ContactModel::YadeJcfpm(_)
            | ContactModel::LammpsGranular(_) => false,
        }
    }
    /// Whether the pair is in contact: the spheres overlap, except for
    /// YADE's JCFpm, whose interaction is erased when the overlap falls
    /// below the one it was made at (and exists while it does not).
    #[inline]
    pub fn is_active(&self, kin: &PairKinematics, state: &ContactHistory) -> bool {
        match self {
            ContactModel::YadeJcfpm(_) => YadeJcfpm::contact_active(state),
            // YADE's interaction exists down to an overlap of exactly zero
            // (Ig2 refuses only a negative one; Law2 erases only then).
            ContactModel::YadeFrict(_) => kin.overlap >= 0.0,
            _ => kin.touching(),
        }
    }
    /// Whether the law computes from the raw body states
    /// ([`PairKinematics::bodies`]), as a peer does, so that the engine
    /// fills them in (touching or not: the law decides contact itself).
    #[inline]
    pub fn reads_bodies(&self) -> bool {
        matches!(self, ContactModel::LammpsGranular(_))
    }
    /// Whether the law reads the relative velocity (damping), so that the
    /// engine computes it also at set-up and when recording.
    #[inline]
    pub fn reads_velocity(&self) -> bool {
        match self {
            ContactModel::Linear(_) | ContactModel::YadeFrict(_) | ContactModel::YadeJcfpm(_) => false,
            ContactModel::LiggghtsHooke(_) | ContactModel::LiggghtsHertz(_) | ContactModel::LammpsGranular(_) => true,
        }
    }
    /// Advances one pair.
    #[inline]
    pub fn apply(&self, kin: &PairKinematics, state: &mut ContactHistory) -> Response {
        match self {
            ContactModel::Linear(l) => l.apply(kin, state),
            ContactModel::LiggghtsHooke(l) => l.apply(kin, state),
            ContactModel::LiggghtsHertz(l) => l.apply(kin, state),
            ContactModel::YadeFrict(l) => l.apply(kin, state),
            ContactModel::YadeJcfpm(l) => l.apply(kin, state),
            ContactModel::LammpsGranular(l) => l.apply(kin, state),
        }
    }
    /// [`ContactModel::apply`] for the pair loops of scenes without YADE's
    /// increment geometry, where no YADE law can be (the scene refuses
    /// them): the native laws inline, the others out of line and cold, so
    /// the hot dispatch is what it was before YADE's laws.
    #[inline]
    pub fn apply_native(&self, kin: &PairKinematics, state: &mut ContactHistory) -> Response {
        match self {
            ContactModel::Linear(l) => l.apply(kin, state),
            ContactModel::LiggghtsHooke(l) => l.apply(kin, state),
            ContactModel::LiggghtsHertz(l) => l.apply(kin, state),
            _ => self.apply_cold(kin, state),
        }
    }
    #[cold]
    #[inline(never)]
    fn apply_cold(&self, kin: &PairKinematics, state: &mut ContactHistory) -> Response {
        self.apply(kin, state)
    }
    /// Advances one pair with YADE's ScGeom view of the step (the YADE
    /// laws read it; the others are [`ContactModel::apply`]).
    #[inline(never)]
    pub fn apply_yade(&self, kin: &PairKinematics, yg: &YadeGeometry, state: &mut ContactHistory) -> Response {
        match self {
            ContactModel::YadeFrict(l) => l.apply_with(kin, yg, state),
            ContactModel::YadeJcfpm(l) => l.apply_with(kin, yg, state),
            _ => self.apply(kin, state),
        }
    }
    /// Reports one pair without advancing it.
    pub fn report(&self, kin: &PairKinematics, state: &ContactHistory) -> Response {
        match self {
            ContactModel::Linear(l) => l.report(kin, state),
            ContactModel::LiggghtsHooke(l) => l.report(kin, state),
            ContactModel::LiggghtsHertz(l) => l.report(kin, state),
            ContactModel::YadeFrict(l) => l.report(kin, state),
            ContactModel::YadeJcfpm(l) => l.report(kin, state),
            ContactModel::LammpsGranular(l) => l.report(kin, state),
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
    /// YADE 2023.02a CohFrictMat bond, CohesionMoment.
    YadeCohFrict(YadeCohFrict),
    /// YADE 2023.02a JCFpm bond.
    YadeJcfpm(YadeJcfpmBond),
    /// LAMMPS (22 Jul 2025) `bond_style bpm/rotational`.
    LammpsBpmRotational(LammpsBpmRotational),
}

impl BondModel {
    /// Name of the law.
    pub fn name(&self) -> &'static str {
        match self {
            BondModel::ParallelBond(_) => ParallelBond::NAME,
            BondModel::DingZhang(_) => DingZhang::NAME,
            BondModel::YadeCohFrict(_) => YadeCohFrict::NAME,
            BondModel::YadeJcfpm(_) => YadeJcfpmBond::NAME,
            BondModel::LammpsBpmRotational(_) => LammpsBpmRotational::NAME,
        }
    }
    /// The elastic part shared by the parallel-bond laws (`None` for YADE's
    /// and `lammps_bpm_rotational`, whose springs are their own).
    pub fn elastic(&self) -> Option<&parallel_bond::BondElastic> {
        match self {
            BondModel::ParallelBond(b) => Some(&b.elastic),
            BondModel::DingZhang(b) => Some(&b.elastic),
            BondModel::YadeCohFrict(_) | BondModel::YadeJcfpm(_) | BondModel::LammpsBpmRotational(_) => None,
        }
    }
    /// Whether the law goes on acting on its bond after the bond broke (in
    /// place of a parallel contact law). YADE's laws do: a broken YADE bond
    /// is the same interaction, now frictional, until YADE erases it, and a
    /// later one between the same spheres is YADE's too.
    #[inline]
    pub fn acts_when_broken(&self) -> bool {
        matches!(self, BondModel::YadeCohFrict(_) | BondModel::YadeJcfpm(_))
    }
    /// Sets up the state of a bond made at step 0 (YADE's switches; nothing
    /// for the other laws).
    pub fn init_state(&self, state: &mut BondState) {
        match self {
            BondModel::ParallelBond(_) | BondModel::DingZhang(_) | BondModel::LammpsBpmRotational(_) => {}
            BondModel::YadeCohFrict(b) => b.init(state),
            BondModel::YadeJcfpm(b) => b.init(state),
        }
    }
    /// (translational, shear, rotational) stiffness of a YADE bond for the
    /// time-step estimate (`None` for the parallel-bond laws, which the
    /// engine reads from [`BondModel::elastic`]).
    pub fn yade_stiffness(&self, kin: &PairKinematics) -> Option<(f64, f64, f64)> {
        match self {
            BondModel::ParallelBond(_) | BondModel::DingZhang(_) | BondModel::LammpsBpmRotational(_) => None,
            BondModel::YadeCohFrict(b) => Some(b.stiffness(kin)),
            BondModel::YadeJcfpm(b) => {
                let (kn, ks) = b.0.stiffness(kin);
                Some((kn.max(ks), ks, 0.0))
            }
        }
    }
    /// Strain energy of a YADE bond's interaction, J (`None` for the
    /// parallel-bond laws).
    pub fn yade_strain_energy(&self, kin: &PairKinematics, state: &BondState) -> Option<f64> {
        match self {
            BondModel::ParallelBond(_) | BondModel::DingZhang(_) | BondModel::LammpsBpmRotational(_) => None,
            BondModel::YadeCohFrict(b) => Some(b.strain_energy(kin, state)),
            BondModel::YadeJcfpm(b) => Some(b.0.bond_energy(kin, state)),
        }
    }
    /// Whether the law computes from the raw body states and orientations
    /// ([`PairKinematics::bodies`]), so that the engine fills them in.
    #[inline]
    pub fn reads_bodies(&self) -> bool {
        matches!(self, BondModel::LammpsBpmRotational(_))
    }
    /// Whether the law's force acts at the middle of the centre line (its
    /// shear torques are those of that lever arm) rather than at the
    /// contact point.
    #[inline]
    pub fn acts_at_midpoint(&self) -> bool {
        matches!(self, BondModel::LammpsBpmRotational(_))
    }
    /// Whether the pair's frictional contact law acts in parallel with the
    /// intact bond (every law but `lammps_bpm_rotational` with
    /// `overlay_pair = false`, which excludes it while the bond holds and
    /// at the step it breaks, as LAMMPS's special bonds do).
    #[inline]
    pub fn overlays_contact(&self) -> bool {
        match self {
            BondModel::LammpsBpmRotational(b) => b.overlay_pair,
            _ => true,
        }
    }
    /// Advances one bond. Always inlined in the bond loop, as it was with
    /// the two native laws alone (the LAMMPS law's body is kept out of line).
    #[inline(always)]
    pub fn apply(&self, kin: &PairKinematics, state: &mut BondState) -> Response {
        match self {
            BondModel::ParallelBond(b) => b.apply(kin, state),
            BondModel::DingZhang(b) => b.apply(kin, state),
            BondModel::YadeCohFrict(b) => b.apply(kin, state),
            BondModel::YadeJcfpm(b) => b.apply(kin, state),
            BondModel::LammpsBpmRotational(b) => b.apply(kin, state),
        }
    }
    /// [`BondModel::apply`] for the bond loops of scenes without YADE's
    /// increment geometry (see [`ContactModel::apply_native`]).
    #[inline]
    pub fn apply_native(&self, kin: &PairKinematics, state: &mut BondState) -> Response {
        match self {
            BondModel::ParallelBond(b) => b.apply(kin, state),
            BondModel::DingZhang(b) => b.apply(kin, state),
            _ => self.apply_cold(kin, state),
        }
    }
    #[cold]
    #[inline(never)]
    fn apply_cold(&self, kin: &PairKinematics, state: &mut BondState) -> Response {
        self.apply(kin, state)
    }
    /// Advances one bond with YADE's ScGeom6D view of the step (the YADE
    /// laws read it; the others are [`BondModel::apply`]).
    #[inline(never)]
    pub fn apply_yade(&self, kin: &PairKinematics, yg: &YadeGeometry, state: &mut BondState) -> Response {
        match self {
            BondModel::YadeCohFrict(b) => b.apply_with(kin, yg, state),
            BondModel::YadeJcfpm(b) => b.apply_with(kin, yg, state),
            _ => self.apply(kin, state),
        }
    }
    /// Reports one bond without advancing it.
    pub fn report(&self, kin: &PairKinematics, state: &BondState) -> Response {
        match self {
            BondModel::ParallelBond(b) => b.report(kin, state),
            BondModel::DingZhang(b) => b.report(kin, state),
            BondModel::YadeCohFrict(b) => b.report(kin, state),
            BondModel::YadeJcfpm(b) => b.report(kin, state),
            BondModel::LammpsBpmRotational(b) => b.report(kin, state),
        }
    }
}
