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
//! ([`crate::laws::ContactLaw::READS_VELOCITY`]).

use super::Response;
use crate::Vec3;
use crate::geometry::PairKinematics;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The history of the LIGGGHTS contact laws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LiggghtsState {
    /// The shear displacement of B relative to A, m.
    pub tangential: Vec3,
    /// epsd2's rolling torque on B, N m, global components (never rotated).
    pub rolling: Vec3,
}

/// How a force is wanted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mode {
    /// A time step: the history is advanced, reset at the limit, stored.
    Step,
    /// LIGGGHTS's set-up: the same force, the history left as it is.
    Setup,
}

impl Mode {
    /// Step or set-up, as the kinematics say.
    pub(crate) fn of(kin: &PairKinematics) -> Mode {
        if kin.advance { Mode::Step } else { Mode::Setup }
    }
}

/// LIGGGHTS's rolling friction models (`torsionTorque off`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rolling {
    /// No rolling resistance.
    None,
    /// epsd2: an elastic-plastic rolling torque with stiffness k_t R*^2,
    /// capped at mu_r |F_n| R*, kept in the history (lab frame).
    Epsd2 {
        /// Rolling friction coefficient mu_r.
        coefficient: f64,
    },
    /// cdt: a constant torque mu_r k_n delta R* against the relative spin.
    Cdt {
        /// Rolling friction coefficient mu_r.
        coefficient: f64,
    },
}

/// LIGGGHTS `pair gran` switches that bondlab mirrors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Switches {
    /// `limitForce on`: a tensile F_n (damping while separating) becomes 0.
    pub limit_force: bool,
    /// `tangential_damping on` (LIGGGHTS's default): gamma_t as computed;
    /// off: gamma_t = 0.
    pub tangential_damping: bool,
}

impl Default for Switches {
    fn default() -> Self {
        Self {
            limit_force: false,
            tangential_damping: true,
        }
    }
}

/// What a LIGGGHTS law adds to its normal model: friction, cohesion,
/// rolling resistance and the switches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Models {
    /// Friction coefficient mu.
    pub friction: f64,
    /// sjkr cohesion energy density k_c, J/m^3 (0: no cohesion).
    pub cohesion_energy_density: f64,
    /// Rolling friction model.
    pub rolling: Rolling,
    /// `limitForce`, `tangential_damping`.
    pub switches: Switches,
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

/// The force of a touching pair in `mode`, from its coefficients.
pub(crate) fn force(
    kin: &PairKinematics,
    state: &mut LiggghtsState,
    mode: Mode,
    c: &Coefficients,
    models: &Models,
) -> Response {
    let Models {
        friction,
        cohesion_energy_density,
        rolling,
        switches,
    } = *models;
    let n = kin.normal;
    let vn = kin.relative_velocity.dot(&n);
    let vt = kin.relative_velocity - n * vn;
    let mut normal = c.kn * kin.overlap - c.gamma_n * vn;
    if switches.limit_force && normal < 0.0 {
        normal = 0.0;
    }
    let gamma_t = if switches.tangential_damping { c.gamma_t } else { 0.0 };
    let attraction = cohesion(kin, cohesion_energy_density);
    if mode == Mode::Step {
        let h = state.tangential + kin.shear_increment;
        state.tangential = h - n * h.dot(&n);
    }
    let h = state.tangential;
    let elastic = c.kt * h.norm();
    let limit = friction * normal.abs();
    let mut tangential = -h * c.kt;
    if elastic > limit {
        tangential *= limit / elastic;
        if mode == Mode::Step {
            state.tangential = -tangential / c.kt;
        }
    } else {
        tangential -= vt * gamma_t;
    }
    let moment = rolling_moment(kin, state, mode, c, normal, rolling);
    response(kin, n * (normal + attraction) + tangential, moment)
}

/// A force and moment on B with the scalar diagnostics in the contact frame.
pub(crate) fn response(kin: &PairKinematics, f: Vec3, m: Vec3) -> Response {
    let n = kin.normal;
    let normal_force = f.dot(&n);
    let twist = m.dot(&n);
    Response {
        force_on_b: f,
        moment_on_b: m,
        normal_force,
        shear_force: (f - n * normal_force).norm(),
        twist_moment: twist,
        bending_moment: (m - n * twist).norm(),
        failure: None,
    }
}

/// The rolling torque on B, N m. `normal` is F_n without cohesion.
fn rolling_moment(
    kin: &PairKinematics,
    state: &mut LiggghtsState,
    mode: Mode,
    c: &Coefficients,
    normal: f64,
    rolling: Rolling,
) -> Vec3 {
    let n = kin.normal;
    // LIGGGHTS's dw = w_i - w_j with i = A, projected on the contact plane.
    let dw = -kin.relative_angular_velocity;
    let dw = dw - n * dw.dot(&n);
    let r_star = effective_radius(kin);
    match rolling {
        Rolling::None => Vec3::zeros(),
        Rolling::Epsd2 { coefficient } => {
            let kr = c.kt * r_star * r_star;
            let mut m = state.rolling + dw * (kin.dt * kr);
            let limit = normal.abs() * r_star * coefficient;
            let magnitude = m.norm();
            if magnitude > limit {
                m *= limit / magnitude;
            }
            if mode == Mode::Step {
                state.rolling = m;
            }
            m
        }
        Rolling::Cdt { coefficient } => {
            // LIGGGHTS takes |dw| before projecting, then projects the torque.
            let dw_full = -kin.relative_angular_velocity;
            let magnitude = dw_full.norm();
            if magnitude == 0.0 {
                return Vec3::zeros();
            }
            let m = dw_full * (coefficient * c.kn * kin.overlap * r_star / magnitude);
            m - n * m.dot(&n)
        }
    }
}

/// k_n delta^2 / 2 + k_t |h|^2 / 2, J (a hertzian normal spring stores
/// 2/5 k_n delta^2, handled by the caller; the cohesion's energy is not counted).
pub(crate) fn tangential_energy(c: &Coefficients, state: &LiggghtsState) -> f64 {
    0.5 * c.kt * state.tangential.norm_squared()
}
