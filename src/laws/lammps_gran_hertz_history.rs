//! LAMMPS's (22 Jul 2025) classic `pair_style gran/hertz/history kn kt
//! gamma_n gamma_t xmu dampflag [limit_damping]`, mirrored operation by
//! operation from `PairGranHertzHistory::compute` (`docs/peers/lammps.md`
//! section 6): gran/hooke/history's arithmetic with both the normal force
//! (damping included) and the tangential force multiplied by the hertz
//! factor sqrt(delta R*), so kn and kt are in N/m^2 (LAMMPS divides them by
//! nktv2p, which is 1 in si units); the Coulomb rescale of the history is
//! gran/hooke/history's, without the factor, as in LAMMPS. The shared
//! arithmetic is [`super::lammps_classic`].

use super::lammps_classic::{self, ClassicArgs, ShearHistory};
use super::{ContactLaw, Kinematics, Response};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};

/// `pair_style gran/hertz/history`'s arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsGranHertzHistory {
    /// The resolved arguments (kn, kt in N/m^2).
    pub args: ClassicArgs,
}

impl LammpsGranHertzHistory {
    /// The hertz factor sqrt(delta R*), m^(1/2), of a pair at overlap `delta`.
    fn polyhertz(delta: f64, radi: f64, radj: f64) -> f64 {
        (delta * radi * radj / (radi + radj)).sqrt()
    }

    /// The response on B and the torques on A and B; the history is zeroed
    /// when the pair does not touch.
    fn compute(&self, kin: &PairKinematics, h: &mut ShearHistory) -> (Response, Option<[Vec3; 2]>) {
        let Some(p) = lammps_classic::pair(kin) else {
            *h = ShearHistory::default();
            return (Response::default(), None);
        };
        let a = &self.args;
        let polyhertz = ((p.radsum - p.r) * p.radi * p.radj / p.radsum).sqrt();
        let ccel = lammps_classic::Pair::limited(p.hooke_ccel(a) * polyhertz, a);
        let fs = p.shear_force(a, ccel, Some(polyhertz), h, kin.advance, kin.dt);
        let (r, t) = p.response(kin, ccel, fs);
        (r, Some(t))
    }
}

impl ContactLaw for LammpsGranHertzHistory {
    type State = ShearHistory;
    const KINEMATICS: Kinematics = Kinematics::RawBodies;
    const READS_VELOCITY: bool = true;
    const NAME: &'static str = "lammps_gran_hertz_history";
    const HISTORY: &'static [&'static str] =
        &["shear: the shear displacement of A relative to B, m (LAMMPS's shear[3], i = A), zeroed apart"];

    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut ShearHistory) -> Response {
        self.compute(kin, state).0
    }

    #[inline(never)]
    fn apply_with_torques(
        &self,
        kin: &PairKinematics,
        _yade: &YadeGeometry,
        state: &mut ShearHistory,
    ) -> (Response, Option<[Vec3; 2]>) {
        self.compute(kin, state)
    }

    /// The force at the velocities in `kin`, the history untouched. The
    /// engine records damped laws from the loads of the last step instead.
    fn report(&self, kin: &PairKinematics, state: &ShearHistory) -> Response {
        let mut copy = *state;
        let mut k = *kin;
        k.advance = false;
        self.compute(&k, &mut copy).0
    }

    /// (kn, kt) times the hertz factor at the current overlap, N/m.
    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        let f = Self::polyhertz(kin.overlap.max(0.0), kin.radius_a, kin.radius_b);
        (self.args.kn * f, self.args.kt * f)
    }

    /// 2/5 kn sqrt(R*) delta^(5/2) + kt sqrt(delta R*) |shear|^2 / 2, J.
    fn strain_energy(&self, kin: &PairKinematics, state: &ShearHistory) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        let (kn, kt) = self.stiffness(kin);
        let d = kin.overlap;
        0.4 * kn * d * d + 0.5 * kt * state.shear.norm_squared()
    }
}
