//! LAMMPS's (22 Jul 2025) classic `pair_style gran/hooke/history kn kt
//! gamma_n gamma_t xmu dampflag [limit_damping]`, mirrored operation by
//! operation from `PairGranHookeHistory::compute` (`docs/peers/lammps.md`
//! section 6): F_n = kn delta - m* gamma_n v_n (kn in N/m), a shear history
//! incremented by vtr dt and then projected on the tangent plane (not
//! rescaled), F_t = -(kt shear + m* gamma_t vtr) capped at xmu |F_n| with
//! the history rescaled to match, the full radii as torque arms. The shared
//! arithmetic is [`super::lammps_classic`].

use super::lammps_classic::{self, ClassicArgs, ShearHistory};
use super::{ContactLaw, Kinematics, Response};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};

/// `pair_style gran/hooke/history`'s arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsGranHookeHistory {
    /// The resolved arguments (kn, kt in N/m).
    pub args: ClassicArgs,
}

impl LammpsGranHookeHistory {
    /// The response on B and the torques on A and B; the history is zeroed
    /// when the pair does not touch.
    fn compute(&self, kin: &PairKinematics, h: &mut ShearHistory) -> (Response, Option<[Vec3; 2]>) {
        let Some(p) = lammps_classic::pair(kin) else {
            *h = ShearHistory::default();
            return (Response::default(), None);
        };
        let a = &self.args;
        let ccel = lammps_classic::Pair::limited(p.hooke_ccel(a), a);
        let fs = p.shear_force(a, ccel, None, h, kin.advance, kin.dt);
        let (r, t) = p.response(kin, ccel, fs);
        (r, Some(t))
    }
}

impl ContactLaw for LammpsGranHookeHistory {
    type State = ShearHistory;
    const KINEMATICS: Kinematics = Kinematics::RawBodies;
    const READS_VELOCITY: bool = true;
    const NAME: &'static str = "lammps_gran_hooke_history";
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

    fn stiffness(&self, _kin: &PairKinematics) -> (f64, f64) {
        (self.args.kn, self.args.kt)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &ShearHistory) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        lammps_classic::spring_energy(self.args.kn, self.args.kt, kin.overlap, state.shear)
    }
}
