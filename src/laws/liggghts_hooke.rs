//! LIGGGHTS 3.8.0's `pair gran model hooke tangential history` (optionally
//! `cohesion sjkr`), mirrored from its source as `docs/peers/liggghts.md`
//! sets it out, in bondlab's conventions (forces on B, normal from A to B).
//!
//! - R* = R_A R_B / (R_A + R_B), m* = m_A m_B / (m_A + m_B),
//!   1/Y* = (1 - nu^2)/Y + (1 - nu^2)/Y (one material pair);
//! - k_n = 16/15 sqrt(R*) Y* (15 m* V_c^2 / (16 sqrt(R*) Y*))^(1/5), k_t = k_n,
//!   gamma_n = gamma_t = sqrt(4 m* k_n ln(e)^2 / (ln(e)^2 + pi^2));
//! - F_n = k_n delta - gamma_n v_n (compression positive, may turn tensile
//!   when separating fast, as LIGGGHTS without `limitForce`);
//! - sjkr: an attraction k_c A with A the lens' contact area, inside the
//!   overlap only, not part of the friction limit;
//! - tangential history (a displacement of B relative to A): h += v_t dt,
//!   then projected on the current tangent plane (no rotation, no rescaling);
//!   F_t = -k_t h - gamma_t v_t, or, when k_t |h| > mu |F_n|, F_t = -k_t h
//!   scaled to mu |F_n| with no damping, and h reset to -F_t / k_t;
//! - apart, the history is kept (LIGGGHTS drops it only at a neighbour
//!   rebuild where the pair does not touch; so does bondlab's list).
//!
//! Forces act at the contact point with lever arms R - delta/2 (bondlab's
//! contact point). Damping needs the relative velocity, also at set-up
//! ([`crate::laws::ContactModel::reads_velocity`]).

use super::{ContactHistory, Law, Response};
use crate::geometry::PairKinematics;
use std::f64::consts::PI;

/// Parameters of the LIGGGHTS hooke contact between two materials.
#[derive(Clone, Debug, PartialEq)]
pub struct LiggghtsHooke {
    /// Y*, Pa (from Young's modulus and Poisson's ratio of the pair).
    pub effective_modulus: f64,
    /// ln of the coefficient of restitution (negative, or zero for e = 1).
    pub ln_restitution: f64,
    /// Friction coefficient mu.
    pub friction: f64,
    /// LIGGGHTS's `characteristicVelocity` V_c, m/s.
    pub characteristic_velocity: f64,
    /// sjkr cohesion energy density k_c, J/m^3 (0: no cohesion).
    pub cohesion_energy_density: f64,
}

/// How the force is wanted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// A time step: the history is advanced, reset at the limit, stored.
    Step,
    /// LIGGGHTS's set-up: the same force, the history left as it is.
    Setup,
    /// Recording: the force the last step applied, from the stored history.
    Report,
}

/// Coefficients of one pair at one step.
struct Coefficients {
    kn: f64,
    kt: f64,
    gamma_n: f64,
    gamma_t: f64,
}

impl LiggghtsHooke {
    /// Y* of a pair of one material, in LIGGGHTS's order of operations.
    pub fn effective_modulus(young: f64, poisson: f64) -> f64 {
        let c = (1.0 - poisson.powf(2.0)) / young;
        1.0 / (c + c)
    }

    fn coefficients(&self, kin: &PairKinematics) -> Coefficients {
        let (ri, rj) = (kin.radius_a, kin.radius_b);
        let r_star = ri * rj / (ri + rj);
        let m_star = if kin.mass_a.is_finite() {
            kin.mass_a * kin.mass_b / (kin.mass_a + kin.mass_b)
        } else {
            kin.mass_b
        };
        let y = self.effective_modulus;
        let v = self.characteristic_velocity;
        let sqrtval = r_star.sqrt();
        let kn = 16. / 15. * sqrtval * y * (15. * m_star * v * v / (16. * sqrtval * y)).powf(0.2);
        let ln_e = self.ln_restitution;
        let gamma_n = (4. * m_star * kn * ln_e * ln_e / (ln_e * ln_e + PI * PI)).sqrt();
        Coefficients {
            kn,
            kt: kn,
            gamma_n,
            gamma_t: gamma_n,
        }
    }

    /// (k_n, k_t), N/m, of a pair with these radii and masses.
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        let c = self.coefficients(kin);
        (c.kn, c.kt)
    }

    /// The sjkr attraction, N (negative: towards each other).
    fn cohesion(&self, kin: &PairKinematics) -> f64 {
        if self.cohesion_energy_density == 0.0 {
            return 0.0;
        }
        let (r, ri, rj) = (kin.distance, kin.radius_a, kin.radius_b);
        let area = -PI / 4. * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / (r * r);
        -self.cohesion_energy_density * area
    }

    /// The force in one of the three ways LIGGGHTS's arithmetic is used.
    fn force(&self, kin: &PairKinematics, state: &mut ContactHistory, mode: Mode) -> Response {
        if !kin.touching() {
            return Response::default();
        }
        let c = self.coefficients(kin);
        let n = kin.normal;
        let vn = kin.relative_velocity.dot(&n);
        let vt = kin.relative_velocity - n * vn;
        let normal = c.kn * kin.overlap - c.gamma_n * vn;
        let cohesion = self.cohesion(kin);
        if mode == Mode::Step {
            let h = state.tangential + kin.shear_increment;
            state.tangential = h - n * h.dot(&n);
        }
        let h = state.tangential;
        let elastic = c.kt * h.norm();
        let limit = self.friction * normal.abs();
        let mut tangential = -h * c.kt;
        let sliding = match mode {
            // The branch the step took: recomputing the test on a history
            // reset to the limit could flip it by an ulp.
            Mode::Report => state.sliding,
            Mode::Step | Mode::Setup => elastic > limit,
        };
        if sliding {
            if mode != Mode::Report {
                tangential *= limit / elastic;
            }
            if mode == Mode::Step {
                state.tangential = -tangential / c.kt;
            }
        } else {
            tangential -= vt * c.gamma_t;
        }
        if mode == Mode::Step {
            state.sliding = sliding;
        }
        let total_normal = normal + cohesion;
        Response {
            force_on_b: n * total_normal + tangential,
            normal_force: total_normal,
            shear_force: tangential.norm(),
            ..Response::default()
        }
    }

    /// Strain energy of the springs, J (k_n delta^2 / 2 + k_t |h|^2 / 2; the
    /// cohesion's energy is not counted).
    pub fn strain_energy(&self, kin: &PairKinematics, state: &ContactHistory) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        let c = self.coefficients(kin);
        0.5 * c.kn * kin.overlap * kin.overlap + 0.5 * c.kt * state.tangential.norm_squared()
    }
}

impl Law for LiggghtsHooke {
    type State = ContactHistory;
    const NAME: &'static str = "liggghts_hooke";
    const HISTORY: &'static [&'static str] = &[
        "tangential: the shear displacement of B relative to A, m",
        "sliding: whether the last update was at the Coulomb limit",
    ];

    #[inline]
    fn apply(&self, kin: &PairKinematics, state: &mut ContactHistory) -> Response {
        // At set-up (no step taken) LIGGGHTS computes forces without
        // updating the history.
        let mode = if kin.advance { Mode::Step } else { Mode::Setup };
        self.force(kin, state, mode)
    }

    fn report(&self, kin: &PairKinematics, state: &ContactHistory) -> Response {
        let mut copy = *state;
        self.force(kin, &mut copy, Mode::Report)
    }
}
