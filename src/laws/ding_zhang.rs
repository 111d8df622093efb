//! The Ding & Zhang (2014) bond (bond-laws.md section 3).
//!
//! The elastic law is the parallel bond's. Failure stresses scale the
//! moments' contribution by beta_n and beta_s in [0, 1]:
//! sigma = F_n/A + beta_n |M_b| R_b / I, tau = |F_s|/A + beta_s |M_t| R_b / J.
//! The bond breaks in tension when sigma >= sigma_t, otherwise in shear when
//! tau >= c + s_n tan(phi) (Mohr-Coulomb), where s_n is the compression-positive
//! normal stress chosen by [`NormalStressForShear`].
//!
//! With beta_n = beta_s = 1, phi = 0 and c = tau_c the law is the
//! Potyondy & Cundall bond, step for step.

use super::parallel_bond::{BondElastic, broken, elastic_bond_methods};
use super::{BondLaw, BondState, Failure, FailureMode, Response};
use crate::geometry::{PairKinematics, YadeGeometry};

/// Which normal stress enters the Mohr-Coulomb shear strength.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalStressForShear {
    /// The mean stress -F_n / A (PFC 5's linearpbond reading). The default:
    /// it keeps the shear strength a property of the load the bond carries,
    /// not of the moment-contribution factor chosen for failure, so beta_n
    /// and the Mohr-Coulomb line can be calibrated separately.
    Mean,
    /// The peripheral stress -sigma including the beta_n bending term
    /// (ESyS-Particle's BrittleBeamDZC reading).
    Peripheral,
}

/// Parameters of the Ding & Zhang bond (strengths are per bond, in the state).
#[derive(Clone, Debug, PartialEq)]
pub struct DingZhang {
    /// Elastic part (the parallel bond's).
    pub elastic: BondElastic,
    /// Moment contribution to the normal stress, in [0, 1].
    pub beta_n: f64,
    /// Moment contribution to the shear stress, in [0, 1].
    pub beta_s: f64,
    /// tan of the bond friction angle.
    pub tan_friction: f64,
    /// Normal stress used in Mohr-Coulomb.
    pub normal_stress: NormalStressForShear,
    /// Cap the Mohr-Coulomb normal stress at the tensile cut-off, so the shear
    /// strength never falls below c - sigma_t tan(phi) (PFC 5).
    pub tension_cap: bool,
}

impl DingZhang {
    /// Mohr-Coulomb shear strength, Pa, at compression-positive normal stress
    /// `s_n` for a bond of cohesion `c` and tensile strength `sigma_t`.
    #[inline]
    pub fn shear_strength(&self, s_n: f64, c: f64, sigma_t: f64) -> f64 {
        let s = if self.tension_cap { s_n.max(-sigma_t) } else { s_n };
        c + s * self.tan_friction
    }
}

impl BondLaw for DingZhang {
    type State = BondState;
    const NAME: &'static str = "ding_zhang";
    const HISTORY: &'static [&'static str] = &["normal_force", "shear_force", "twist_moment", "bending_moment"];

    elastic_bond_methods!();

    #[inline(always)]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut BondState) -> Response {
        let section = self.elastic.update(kin, state);
        let s = BondElastic::stresses(state, &section, self.beta_n, self.beta_s);
        if s.sigma >= state.tensile_strength {
            let f = Failure {
                mode: FailureMode::Tension,
                sigma: s.sigma,
                tau: s.tau,
                strength: state.tensile_strength,
            };
            return broken(state, f);
        }
        let s_n = match self.normal_stress {
            NormalStressForShear::Mean => -s.mean_normal,
            NormalStressForShear::Peripheral => -s.sigma,
        };
        let strength = self.shear_strength(s_n, state.shear_strength, state.tensile_strength);
        if s.tau >= strength {
            let f = Failure {
                mode: FailureMode::Shear,
                sigma: s.sigma,
                tau: s.tau,
                strength,
            };
            return broken(state, f);
        }
        BondElastic::response(state, kin.normal)
    }
}
