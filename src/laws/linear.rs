//! The linear frictional contact (PFC "linear" model; bond-laws.md section 1).
//!
//! Normal force k_n u for overlap u > 0 (no tension); shear force updated
//! incrementally in the rotating contact frame and capped by Coulomb's
//! mu F_n. Stiffness from the "deformability" form k_n = E* A / L with
//! A = pi min(R_A, R_B)^2 and L = R_A + R_B (L = R for a sphere on a wall),
//! k_s = k_n / kappa*.

use super::{ContactLaw, Response};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};
use serde::{Deserialize, Serialize};

/// Parameters of the linear contact.
#[derive(Clone, Debug, PartialEq)]
pub struct Linear {
    /// Effective modulus E*, Pa.
    pub modulus: f64,
    /// Normal to shear stiffness ratio kappa* = k_n / k_s.
    pub stiffness_ratio: f64,
    /// Friction coefficient mu.
    pub friction: f64,
}

impl Linear {
    /// (k_n, k_s) in N/m for radii R_A, R_B (R_A infinite for a wall).
    #[inline]
    pub fn stiffness(&self, radius_a: f64, radius_b: f64) -> (f64, f64) {
        let r = radius_a.min(radius_b);
        let length = if radius_a.is_finite() {
            radius_a + radius_b
        } else {
            radius_b
        };
        let kn = self.modulus * std::f64::consts::PI * r * r / length;
        (kn, kn / self.stiffness_ratio)
    }
}

/// The linear contact's history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LinearState {
    /// The shear force on B, in the contact plane, global components, N.
    pub shear_force: Vec3,
}

impl ContactLaw for Linear {
    type State = LinearState;
    const NAME: &'static str = "linear";
    const HISTORY: &'static [&'static str] = &["shear_force: the shear force on B, N"];
    const INERT_APART: bool = true;

    #[inline]
    fn clear_apart(&self, state: &mut LinearState) {
        state.shear_force = Vec3::zeros();
    }

    #[inline]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut LinearState) -> Response {
        if !kin.touching() {
            state.shear_force = Vec3::zeros();
            return Response::default();
        }
        let (kn, ks) = self.stiffness(kin.radius_a, kin.radius_b);
        let normal_force = kn * kin.overlap;
        let mut shear = kin.frame.apply_tangential(state.shear_force) - kin.shear_increment * ks;
        let limit = self.friction * normal_force;
        let magnitude = shear.norm();
        if magnitude > limit {
            shear *= limit / magnitude;
        }
        state.shear_force = shear;
        Response {
            force_on_b: kin.normal * normal_force + shear,
            moment_on_b: Vec3::zeros(),
            normal_force,
            shear_force: magnitude.min(limit),
            twist_moment: 0.0,
            bending_moment: 0.0,
            failure: None,
        }
    }

    fn report(&self, kin: &PairKinematics, state: &LinearState) -> Response {
        if !kin.touching() {
            return Response::default();
        }
        let normal_force = self.stiffness(kin.radius_a, kin.radius_b).0 * kin.overlap;
        Response {
            force_on_b: kin.normal * normal_force + state.shear_force,
            normal_force,
            shear_force: state.shear_force.norm(),
            ..Response::default()
        }
    }

    #[inline]
    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        Linear::stiffness(self, kin.radius_a, kin.radius_b)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &LinearState) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        let (kn, ks) = Linear::stiffness(self, kin.radius_a, kin.radius_b);
        0.5 * kn * kin.overlap * kin.overlap + 0.5 * state.shear_force.norm_squared() / ks
    }
}
