//! The parallel bond of Potyondy & Cundall (2004) (bond-laws.md section 2),
//! and the elastic part it shares with [`super::DingZhang`].
//!
//! A disk of cement of radius R_b = lambda min(R_A, R_B) acting in parallel
//! with the frictional contact. Forces and moments are updated incrementally
//! in the rotating contact frame:
//! F_n += k_n A dU_n, F_s -= k_s A dU_s, M_t -= k_s J dtheta_t,
//! M_b -= k_n I dtheta_b, with k_n = E_b / (R_A + R_B), k_s = k_n / kappa_b.
//! It breaks in tension when F_n/A + |M_b| R_b / I >= sigma_c, otherwise in
//! shear when |F_s|/A + |M_t| R_b / J >= tau_c.

use super::{BondLaw, Failure, FailureMode, Response, StoredForces};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the bond's normal force follows the normal displacement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalUpdate {
    /// F_n += k_n A dU_n each step (PFC; the default).
    Incremental,
    /// F_n = k_n A (d - d_0) from the centre distance d_0 at bonding.
    Absolute,
}

/// Cross-section of a bond disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondSection {
    /// Bond radius R_b, m.
    pub radius: f64,
    /// Area pi R_b^2, m^2.
    pub area: f64,
    /// Second moment pi R_b^4 / 4, m^4.
    pub inertia: f64,
    /// Polar moment pi R_b^4 / 2, m^4.
    pub polar: f64,
}

impl BondSection {
    /// Section of radius `radius`.
    pub fn of_radius(radius: f64) -> Self {
        let r2 = radius * radius;
        Self {
            radius,
            area: PI * r2,
            inertia: PI * r2 * r2 / 4.0,
            polar: PI * r2 * r2 / 2.0,
        }
    }
}

/// The elastic part of a parallel bond, shared by the bond laws.
#[derive(Clone, Debug, PartialEq)]
pub struct BondElastic {
    /// Bond modulus E_b, Pa.
    pub modulus: f64,
    /// Normal to shear stiffness ratio kappa_b.
    pub stiffness_ratio: f64,
    /// Radius multiplier lambda: R_b = lambda min(R_A, R_B).
    pub radius_multiplier: f64,
    /// Normal force update.
    pub normal_update: NormalUpdate,
}

/// History and strengths of one parallel bond (or Ding & Zhang bond).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BondState {
    /// Normal force, tension positive, N.
    pub normal_force: f64,
    /// Shear force on B, in the contact plane, global components, N.
    pub shear_force: Vec3,
    /// Twisting moment on B about the normal, N m.
    pub twist_moment: f64,
    /// Bending moment on B, in the contact plane, global components, N m.
    pub bending_moment: Vec3,
    /// Centre distance when the bond was made, m (for [`NormalUpdate::Absolute`]).
    pub reference_distance: f64,
    /// Tensile strength of this bond, Pa.
    pub tensile_strength: f64,
    /// Shear strength (parallel bond) or cohesion (Ding & Zhang), Pa.
    pub shear_strength: f64,
}

impl BondState {
    /// A fresh, unloaded bond made at centre distance `distance`.
    pub fn new(distance: f64, tensile_strength: f64, shear_strength: f64) -> Self {
        Self {
            normal_force: 0.0,
            shear_force: Vec3::zeros(),
            twist_moment: 0.0,
            bending_moment: Vec3::zeros(),
            reference_distance: distance,
            tensile_strength,
            shear_strength,
        }
    }
}

/// Peripheral stresses of a bond, with moment contribution factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondStresses {
    /// F_n/A + beta_n |M_b| R_b / I, tension positive, Pa.
    pub sigma: f64,
    /// |F_s|/A + beta_s |M_t| R_b / J, Pa.
    pub tau: f64,
    /// Mean normal stress F_n / A, tension positive, Pa.
    pub mean_normal: f64,
}

impl BondElastic {
    /// The section of a bond between spheres of radii `ra`, `rb`.
    #[inline]
    pub fn section(&self, ra: f64, rb: f64) -> BondSection {
        BondSection::of_radius(self.radius_multiplier * ra.min(rb))
    }

    /// Normal and shear stiffness per unit area, Pa/m.
    #[inline]
    pub fn stiffness_per_area(&self, ra: f64, rb: f64) -> (f64, f64) {
        let kn = self.modulus / (ra + rb);
        (kn, kn / self.stiffness_ratio)
    }

    /// Advances the bond's force and moments by one step; returns the section.
    #[inline]
    pub fn update(&self, kin: &PairKinematics, state: &mut BondState) -> BondSection {
        let section = self.section(kin.radius_a, kin.radius_b);
        let (kn, ks) = self.stiffness_per_area(kin.radius_a, kin.radius_b);
        let n = kin.normal;
        state.normal_force = match self.normal_update {
            NormalUpdate::Incremental => state.normal_force + kn * section.area * kin.normal_increment,
            NormalUpdate::Absolute => kn * section.area * (kin.distance - state.reference_distance),
        };
        state.shear_force = kin.frame.apply_tangential(state.shear_force) - kin.shear_increment * (ks * section.area);
        let twist_increment = kin.rotation_increment.dot(&n);
        let bend_increment = kin.rotation_increment - n * twist_increment;
        state.twist_moment -= ks * section.polar * twist_increment;
        state.bending_moment =
            kin.frame.apply_tangential(state.bending_moment) - bend_increment * (kn * section.inertia);
        section
    }

    /// Stresses with moment contribution factors `beta_n`, `beta_s`.
    #[inline]
    pub fn stresses(state: &BondState, section: &BondSection, beta_n: f64, beta_s: f64) -> BondStresses {
        let mean_normal = state.normal_force / section.area;
        BondStresses {
            sigma: mean_normal + beta_n * state.bending_moment.norm() * section.radius / section.inertia,
            tau: state.shear_force.norm() / section.area
                + beta_s * state.twist_moment.abs() * section.radius / section.polar,
            mean_normal,
        }
    }

    /// The response of an intact bond in its current state.
    #[inline]
    pub fn response(state: &BondState, normal: Vec3) -> Response {
        Response {
            force_on_b: -normal * state.normal_force + state.shear_force,
            moment_on_b: normal * state.twist_moment + state.bending_moment,
            normal_force: -state.normal_force,
            shear_force: state.shear_force.norm(),
            twist_moment: state.twist_moment,
            bending_moment: state.bending_moment.norm(),
            failure: None,
        }
    }
}

impl BondElastic {
    /// (translational, shear, rotational) stiffness of an intact bond.
    pub fn time_step_stiffness(&self, kin: &PairKinematics, intact: bool) -> (f64, f64, f64) {
        if !intact {
            return (0.0, 0.0, 0.0);
        }
        let s = self.section(kin.radius_a, kin.radius_b);
        let (kn, ks) = self.stiffness_per_area(kin.radius_a, kin.radius_b);
        (
            (kn * s.area).max(ks * s.area),
            ks * s.area,
            (kn * s.inertia).max(ks * s.polar),
        )
    }

    /// Strain energy of an intact bond, J.
    pub fn strain_energy(&self, kin: &PairKinematics, st: &BondState, intact: bool) -> f64 {
        if !intact {
            return 0.0;
        }
        let s = self.section(kin.radius_a, kin.radius_b);
        let (kn, ks) = self.stiffness_per_area(kin.radius_a, kin.radius_b);
        0.5 * st.normal_force.powi(2) / (kn * s.area)
            + 0.5 * st.shear_force.norm_squared() / (ks * s.area)
            + 0.5 * st.twist_moment.powi(2) / (ks * s.polar)
            + 0.5 * st.bending_moment.norm_squared() / (kn * s.inertia)
    }

    /// The stored forces, for `bonds.vtp`.
    pub fn stored(st: &BondState) -> StoredForces {
        StoredForces {
            normal_force: st.normal_force,
            shear_force: st.shear_force.norm(),
            twist_moment: st.twist_moment,
            bending_moment: st.bending_moment.norm(),
        }
    }

    /// Installs a contact's normal force as the bond's tension.
    pub fn preload(&self, kin: &PairKinematics, st: &mut BondState, fc: f64) -> bool {
        let (kn, _) = self.stiffness_per_area(kin.radius_a, kin.radius_b);
        let area = self.section(kin.radius_a, kin.radius_b).area;
        match self.normal_update {
            NormalUpdate::Incremental => st.normal_force = fc,
            NormalUpdate::Absolute => st.reference_distance = kin.distance - fc / (kn * area),
        }
        true
    }
}

/// The [`BondLaw`] methods every parallel-bond law shares, delegated to its
/// `elastic` part.
macro_rules! elastic_bond_methods {
    () => {
        fn new_state(&self, distance: f64, tensile: f64, shear: f64) -> BondState {
            BondState::new(distance, tensile, shear)
        }
        fn report(&self, kin: &PairKinematics, state: &BondState) -> Response {
            BondElastic::response(state, kin.normal)
        }
        fn stiffness(&self, kin: &PairKinematics, _state: &BondState, intact: bool) -> (f64, f64, f64) {
            self.elastic.time_step_stiffness(kin, intact)
        }
        fn strain_energy(&self, kin: &PairKinematics, state: &BondState, intact: bool) -> f64 {
            self.elastic.strain_energy(kin, state, intact)
        }
        fn stored(&self, state: &BondState) -> crate::laws::StoredForces {
            BondElastic::stored(state)
        }
        fn preload(&self, kin: &PairKinematics, state: &mut BondState, fc: f64) -> bool {
            self.elastic.preload(kin, state, fc)
        }
    };
}
pub(crate) use elastic_bond_methods;

/// Clears a broken bond's force and moments and returns the failure response:
/// a bond that breaks carries nothing from that step on (as in PFC).
pub(crate) fn broken(state: &mut BondState, failure: Failure) -> Response {
    state.normal_force = 0.0;
    state.shear_force = Vec3::zeros();
    state.twist_moment = 0.0;
    state.bending_moment = Vec3::zeros();
    Response {
        failure: Some(failure),
        ..Response::default()
    }
}

/// The Potyondy & Cundall parallel bond.
#[derive(Clone, Debug, PartialEq)]
pub struct ParallelBond {
    /// Elastic part.
    pub elastic: BondElastic,
}

impl BondLaw for ParallelBond {
    type State = BondState;
    const NAME: &'static str = "parallel_bond";
    const HISTORY: &'static [&'static str] = &["normal_force", "shear_force", "twist_moment", "bending_moment"];

    elastic_bond_methods!();

    #[inline(always)]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut BondState) -> Response {
        let section = self.elastic.update(kin, state);
        let s = BondElastic::stresses(state, &section, 1.0, 1.0);
        if s.sigma >= state.tensile_strength {
            let f = Failure {
                mode: FailureMode::Tension,
                sigma: s.sigma,
                tau: s.tau,
                strength: state.tensile_strength,
            };
            return broken(state, f);
        }
        if s.tau >= state.shear_strength {
            let f = Failure {
                mode: FailureMode::Shear,
                sigma: s.sigma,
                tau: s.tau,
                strength: state.shear_strength,
            };
            return broken(state, f);
        }
        BondElastic::response(state, kin.normal)
    }
}
