//! LAMMPS's (22 Jul 2025) classic `pair_style gran/hooke kn kt gamma_n
//! gamma_t xmu dampflag [limit_damping]`, mirrored operation by operation
//! from `PairGranHooke::compute` (`docs/peers/lammps.md` section 6): the
//! normal force of gran/hooke/history and no shear history: the tangential
//! force is the viscous m* gamma_t vtr alone, capped at xmu |F_n| (kt is
//! read but unused, as in LAMMPS; with `dampflag = 0` there is no
//! tangential force at all). Its state is empty. The shared arithmetic is
//! [`super::lammps_classic`].

use super::lammps_classic::{self, ClassicArgs};
use super::{ContactLaw, Kinematics, Response};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};

/// `pair_style gran/hooke`'s arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsGranHooke {
    /// The resolved arguments (kn in N/m; kt unused).
    pub args: ClassicArgs,
}

impl LammpsGranHooke {
    /// The response on B and the torques on A and B.
    fn compute(&self, kin: &PairKinematics) -> (Response, Option<[Vec3; 2]>) {
        let Some(p) = lammps_classic::pair(kin) else {
            return (Response::default(), None);
        };
        let a = &self.args;
        let ccel = lammps_classic::Pair::limited(p.hooke_ccel(a), a);
        let fn_ = a.xmu * (ccel * p.r).abs();
        let fs = p.meff * a.gamma_t * p.vrel;
        // MIN(fn, fs) / vrel
        let ft = if p.vrel != 0.0 {
            (if fn_ < fs { fn_ } else { fs }) / p.vrel
        } else {
            0.0
        };
        let f = Vec3::new(-ft * p.vtr[0], -ft * p.vtr[1], -ft * p.vtr[2]);
        let (r, t) = p.response(kin, ccel, f);
        (r, Some(t))
    }
}

impl ContactLaw for LammpsGranHooke {
    type State = ();
    const KINEMATICS: Kinematics = Kinematics::RawBodies;
    const READS_VELOCITY: bool = true;
    const NAME: &'static str = "lammps_gran_hooke";
    const HISTORY: &'static [&'static str] = &[];

    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, _state: &mut ()) -> Response {
        self.compute(kin).0
    }

    #[inline(never)]
    fn apply_with_torques(
        &self,
        kin: &PairKinematics,
        _yade: &YadeGeometry,
        _state: &mut (),
    ) -> (Response, Option<[Vec3; 2]>) {
        self.compute(kin)
    }

    /// The force at the velocities in `kin`. The engine records damped laws
    /// from the loads of the last step instead.
    fn report(&self, kin: &PairKinematics, _state: &()) -> Response {
        self.compute(kin).0
    }

    /// (kn, 0): the tangential force is viscous, no spring.
    fn stiffness(&self, _kin: &PairKinematics) -> (f64, f64) {
        (self.args.kn, 0.0)
    }

    fn strain_energy(&self, kin: &PairKinematics, _state: &()) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        lammps_classic::spring_energy(self.args.kn, 0.0, kin.overlap, Vec3::zeros())
    }
}
