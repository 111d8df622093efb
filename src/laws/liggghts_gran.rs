//! What LIGGGHTS 3.8.0's `pair gran` models share, whatever the normal
//! model (`liggghts_hooke`, `liggghts_hertz`): the effective values, the
//! normal force with viscous damping, sjkr cohesion and the tangential
//! history, in the order `docs/peers/liggghts.md` gives from the source and
//! in bondlab's conventions (forces on B, normal from A to B).
//!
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

use super::{ContactHistory, Response};
use crate::geometry::PairKinematics;
use std::f64::consts::PI;

/// How a force is wanted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mode {
    /// A time step: the history is advanced, reset at the limit, stored.
    Step,
    /// LIGGGHTS's set-up: the same force, the history left as it is.
    Setup,
    /// Recording: the force the last step applied, from the stored history.
    Report,
}

impl Mode {
    /// Step or set-up, as the kinematics say.
    pub(crate) fn of(kin: &PairKinematics) -> Mode {
        if kin.advance { Mode::Step } else { Mode::Setup }
    }
}

/// Stiffness and damping of one pair at one step.
pub(crate) struct Coefficients {
    pub kn: f64,
    pub kt: f64,
    pub gamma_n: f64,
    pub gamma_t: f64,
}

/// 1/Y* = (1 - nu^2)/Y + (1 - nu^2)/Y, for a pair of one material.
pub fn effective_modulus(young: f64, poisson: f64) -> f64 {
    let c = (1.0 - poisson.powf(2.0)) / young;
    1.0 / (c + c)
}

/// 1/G* = 2 (2 - nu)(1 + nu)/Y + 2 (2 - nu)(1 + nu)/Y, for one material.
pub fn effective_shear_modulus(young: f64, poisson: f64) -> f64 {
    let c = 2. * (2. - poisson) * (1. + poisson) / young;
    1.0 / (c + c)
}

/// R* = R_A R_B / (R_A + R_B).
pub(crate) fn effective_radius(kin: &PairKinematics) -> f64 {
    kin.radius_a * kin.radius_b / (kin.radius_a + kin.radius_b)
}

/// m* = m_A m_B / (m_A + m_B) (m_B against a wall).
pub(crate) fn effective_mass(kin: &PairKinematics) -> f64 {
    if kin.mass_a.is_finite() {
        kin.mass_a * kin.mass_b / (kin.mass_a + kin.mass_b)
    } else {
        kin.mass_b
    }
}

/// The sjkr attraction, N (negative: towards each other); zero for k_c = 0.
fn cohesion(kin: &PairKinematics, energy_density: f64) -> f64 {
    if energy_density == 0.0 {
        return 0.0;
    }
    let (r, ri, rj) = (kin.distance, kin.radius_a, kin.radius_b);
    let area = -PI / 4. * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / (r * r);
    -energy_density * area
}

/// The pair's force in `mode`, from its coefficients.
pub(crate) fn force(
    kin: &PairKinematics,
    state: &mut ContactHistory,
    mode: Mode,
    c: &Coefficients,
    friction: f64,
    cohesion_energy_density: f64,
) -> Response {
    let n = kin.normal;
    let vn = kin.relative_velocity.dot(&n);
    let vt = kin.relative_velocity - n * vn;
    let normal = c.kn * kin.overlap - c.gamma_n * vn;
    let attraction = cohesion(kin, cohesion_energy_density);
    if mode == Mode::Step {
        let h = state.tangential + kin.shear_increment;
        state.tangential = h - n * h.dot(&n);
    }
    let h = state.tangential;
    let elastic = c.kt * h.norm();
    let limit = friction * normal.abs();
    let mut tangential = -h * c.kt;
    let sliding = match mode {
        // The branch the step took: recomputing the test on a history reset
        // to the limit could flip it by an ulp.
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
    let total_normal = normal + attraction;
    Response {
        force_on_b: n * total_normal + tangential,
        normal_force: total_normal,
        shear_force: tangential.norm(),
        ..Response::default()
    }
}

/// k_n delta^2 / 2 + k_t |h|^2 / 2, J (a hertzian normal spring stores
/// 2/5 k_n delta^2, handled by the caller; the cohesion's energy is not counted).
pub(crate) fn tangential_energy(c: &Coefficients, state: &ContactHistory) -> f64 {
    0.5 * c.kt * state.tangential.norm_squared()
}
