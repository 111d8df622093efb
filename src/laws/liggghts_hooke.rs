//! LIGGGHTS 3.8.0's `pair gran model hooke tangential history` (optionally
//! `cohesion sjkr`), mirrored from its source (`docs/peers/liggghts.md`):
//! k_n = k_t = 16/15 sqrt(R*) Y* (15 m* V_c^2 / (16 sqrt(R*) Y*))^(1/5),
//! gamma_n = gamma_t = sqrt(4 m* k_n ln(e)^2 / (ln(e)^2 + pi^2)). The normal
//! force, cohesion and tangential history are those of
//! [`super::liggghts_gran`].

use super::liggghts_gran::LiggghtsState;
use super::liggghts_gran::{self, Coefficients, Mode, Models};
use super::{ContactLaw, Response};
use crate::geometry::PairKinematics;
use crate::geometry::YadeGeometry;
use std::f64::consts::PI;

/// Parameters of the LIGGGHTS hooke contact between two materials.
#[derive(Clone, Debug, PartialEq)]
pub struct LiggghtsHooke {
    /// Y*, Pa (from Young's modulus and Poisson's ratio of the pair).
    pub effective_modulus: f64,
    /// ln of the coefficient of restitution (negative, or zero for e = 1).
    pub ln_restitution: f64,
    /// LIGGGHTS's `characteristicVelocity` V_c, m/s.
    pub characteristic_velocity: f64,
    /// Friction, cohesion, rolling friction and switches.
    pub models: Models,
    /// `ktToKnUser on`: k_t = 0.285714286 k_n (else k_t = k_n).
    pub kt_to_kn: bool,
}

impl LiggghtsHooke {
    /// Y* of a pair of one material, in LIGGGHTS's order of operations.
    pub fn effective_modulus(young: f64, poisson: f64) -> f64 {
        liggghts_gran::effective_modulus(young, poisson)
    }

    fn coefficients(&self, kin: &PairKinematics) -> Coefficients {
        let r_star = liggghts_gran::effective_radius(kin);
        let m_star = liggghts_gran::effective_mass(kin);
        let y = self.effective_modulus;
        let v = self.characteristic_velocity;
        let sqrtval = r_star.sqrt();
        let kn = 16. / 15. * sqrtval * y * (15. * m_star * v * v / (16. * sqrtval * y)).powf(0.2);
        let ln_e = self.ln_restitution;
        let gamma_n = (4. * m_star * kn * ln_e * ln_e / (ln_e * ln_e + PI * PI)).sqrt();
        Coefficients {
            kn,
            kt: if self.kt_to_kn { kn * 0.285714286 } else { kn },
            gamma_n,
            gamma_t: gamma_n,
        }
    }

    /// (k_n, k_t), N/m, of a pair with these radii and masses.
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        let c = self.coefficients(kin);
        (c.kn, c.kt)
    }

    /// Strain energy of the springs, J (k_n delta^2 / 2 + k_t |h|^2 / 2).
    pub fn strain_energy(&self, kin: &PairKinematics, state: &LiggghtsState) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        let c = self.coefficients(kin);
        0.5 * c.kn * kin.overlap * kin.overlap + liggghts_gran::tangential_energy(&c, state)
    }

    fn force(&self, kin: &PairKinematics, state: &mut LiggghtsState, mode: Mode) -> Response {
        if !kin.touching() {
            return Response::default();
        }
        let c = self.coefficients(kin);
        liggghts_gran::force(kin, state, mode, &c, &self.models)
    }
}

impl ContactLaw for LiggghtsHooke {
    type State = LiggghtsState;
    const READS_VELOCITY: bool = true;
    const NAME: &'static str = "liggghts_hooke";
    const HISTORY: &'static [&'static str] = &[
        "tangential: the shear displacement of B relative to A, m",
        "rolling: epsd2's rolling torque on B, N m, global components",
    ];

    #[inline]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut LiggghtsState) -> Response {
        self.force(kin, state, Mode::of(kin))
    }

    /// The force at the velocities in `kin`, without advancing the history.
    /// The engine records damped laws from the loads of the last step
    /// instead ([`crate::engine::Simulation::pair_report`]): by then the
    /// integrator has moved the velocities on.
    fn report(&self, kin: &PairKinematics, state: &LiggghtsState) -> Response {
        let mut copy = *state;
        self.force(kin, &mut copy, Mode::Setup)
    }

    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        LiggghtsHooke::stiffness(self, kin)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &LiggghtsState) -> f64 {
        LiggghtsHooke::strain_energy(self, kin, state)
    }
}
