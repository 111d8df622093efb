//! LIGGGHTS 3.8.0's `pair gran model hertz tangential history` (optionally
//! `cohesion sjkr`), mirrored from its source (`docs/peers/liggghts.md`):
//! with s = sqrt(R* delta), k_n = 4/3 Y* s, k_t = 8 G* s, and
//! gamma_n = -2 sqrt(5/6) beta sqrt(2 Y* s m*),
//! gamma_t = -2 sqrt(5/6) beta sqrt(8 G* s m*), beta = ln e / sqrt(ln^2 e + pi^2).
//! The normal force, cohesion and tangential history are those of
//! [`super::liggghts_gran`].

use super::liggghts_gran::LiggghtsState;
use super::liggghts_gran::{self, Coefficients, Mode, Models};
use super::{ContactLaw, Response};
use crate::geometry::PairKinematics;
use crate::geometry::YadeGeometry;
use std::f64::consts::PI;

/// Parameters of the LIGGGHTS hertz contact between two materials.
#[derive(Clone, Debug, PartialEq)]
pub struct LiggghtsHertz {
    /// Y*, Pa.
    pub effective_modulus: f64,
    /// G*, Pa.
    pub effective_shear_modulus: f64,
    /// ln of the coefficient of restitution.
    pub ln_restitution: f64,
    /// Friction, cohesion, rolling friction and switches.
    pub models: Models,
}

/// sqrt(5/6) as LIGGGHTS writes it (0.91287092917527685576, which rounds to
/// this double).
const SQRT_FIVE_SIXTHS: f64 = 0.912_870_929_175_276_9;

impl LiggghtsHertz {
    fn coefficients(&self, kin: &PairKinematics) -> Coefficients {
        let r_star = liggghts_gran::effective_radius(kin);
        let m_star = liggghts_gran::effective_mass(kin);
        let ln_e = self.ln_restitution;
        let beta = ln_e / (ln_e * ln_e + PI * PI).sqrt();
        let sqrtval = (r_star * kin.overlap).sqrt();
        let sn = 2. * self.effective_modulus * sqrtval;
        let st = 8. * self.effective_shear_modulus * sqrtval;
        Coefficients {
            kn: 4. / 3. * self.effective_modulus * sqrtval,
            kt: st,
            gamma_n: -2. * SQRT_FIVE_SIXTHS * beta * (sn * m_star).sqrt(),
            gamma_t: -2. * SQRT_FIVE_SIXTHS * beta * (st * m_star).sqrt(),
        }
    }

    /// (k_n, k_t), N/m, at the pair's overlap (zero apart); for time-step
    /// estimates a touching pair is needed.
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        if !kin.touching() {
            return (0.0, 0.0);
        }
        let c = self.coefficients(kin);
        (c.kn, c.kt)
    }

    /// Strain energy, J: 2/5 k_n delta^2 for the hertzian normal spring plus
    /// k_t |h|^2 / 2.
    pub fn strain_energy(&self, kin: &PairKinematics, state: &LiggghtsState) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        let c = self.coefficients(kin);
        0.4 * c.kn * kin.overlap * kin.overlap + liggghts_gran::tangential_energy(&c, state)
    }

    fn force(&self, kin: &PairKinematics, state: &mut LiggghtsState, mode: Mode) -> Response {
        if !kin.touching() {
            return Response::default();
        }
        let c = self.coefficients(kin);
        liggghts_gran::force(kin, state, mode, &c, &self.models)
    }
}

impl ContactLaw for LiggghtsHertz {
    type State = LiggghtsState;
    const READS_VELOCITY: bool = true;
    const NAME: &'static str = "liggghts_hertz";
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
        LiggghtsHertz::stiffness(self, kin)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &LiggghtsState) -> f64 {
        LiggghtsHertz::strain_energy(self, kin, state)
    }
}
