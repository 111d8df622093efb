//! YADE 2023.02a's FrictMat contact: `Ip2_FrictMat_FrictMat_FrictPhys` and
//! `Law2_ScGeom_FrictPhys_CundallStrack`, mirrored from its source
//! (docs/peers/yade.md, sections 4 and 5; `scripts/peers/yade/mirror_yade.py`)
//! in YADE's order of operations and in bondlab's conventions (force on B,
//! B the higher id, YADE's `id2`).
//!
//! - k_n = 2 (E_A R_A)(E_B R_B) / (E_A R_A + E_B R_B); k_s the same harmonic
//!   form of k_n,i nu_i (`poisson` is YADE's k_s/k_n ratio, not a Poisson
//!   ratio); tan(min(phi_A, phi_B));
//! - F_n = k_n un n; F_s = rotate(F_s) - k_s shearInc, scaled back to
//!   tan(phi) |F_n| when |F_s|^2 > |F_n|^2 tan(phi)^2;
//! - the interaction is erased (history cleared, no force) as soon as
//!   un < 0, and a new one starts from zero shear.
//!
//! The shear increment and `rotate` are YADE's ScGeom ones: the scene needs
//! `increment_geometry = "yade_scgeom"` (or `"yade_scgeom_contact_point"`),
//! which [`crate::scene`] checks.

use super::{ContactLaw, Kinematics, Response};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};
use serde::{Deserialize, Serialize};

/// The switches of a YADE interaction (docs/peers/yade.md, section 2): what
/// its `Interaction` and `phys` say beyond the numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct YadeFlags {
    /// The interaction is real (has geom and phys); false once erased.
    pub real: bool,
    /// Made real and not yet seen by the law (`isFresh`).
    pub fresh: bool,
    /// Cohesion intact (CohFrict: not `cohesionBroken`; JCFpm: `isCohesive`).
    pub cohesive: bool,
    /// The phys was made cohesive (JCFpm: keeps the intact friction angle).
    pub made_cohesive: bool,
    /// The phys is `fragile` (CohFrict).
    pub fragile: bool,
}

/// What a YADE bond law keeps besides its forces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct YadeHistory {
    /// CohFrict's `moment_twist` on B, N m (a vector: the incremental form
    /// rotates it with the contact).
    pub moment_twist: Vec3,
    /// CohFrict: `unp`, m; JCFpm: `initD`, m.
    pub offset: f64,
    /// CohFrict: the phys's `unpMax`, m.
    pub unp_max: f64,
    /// The interaction's switches.
    pub flags: YadeFlags,
}

/// The FrictMat contact's history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct YadeFrictState {
    /// YADE's shearForce, the shear force on B, N.
    pub shear_force: Vec3,
}

/// One side's FrictMat values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictMat {
    /// `young`, Pa.
    pub young: f64,
    /// `poisson`: YADE's k_s/k_n ratio.
    pub poisson: f64,
    /// `frictionAngle`, rad.
    pub friction_angle: f64,
}

/// YADE's harmonic stiffness 2 a b / (a + b) of the two sides, in its order.
#[inline]
pub(crate) fn harmonic(a: f64, b: f64) -> f64 {
    2.0 * a * b / (a + b)
}

/// The FrictMat contact between the material of A (`sides[0]`) and of B.
#[derive(Clone, Debug, PartialEq)]
pub struct YadeFrict {
    /// Materials of A and B.
    pub sides: [FrictMat; 2],
    /// tan(min(phi_A, phi_B)).
    pub tan_phi: f64,
}

impl YadeFrict {
    /// The law between `a` (the lower id's material) and `b`.
    pub fn new(a: FrictMat, b: FrictMat) -> Self {
        Self {
            sides: [a, b],
            tan_phi: a.friction_angle.min(b.friction_angle).tan(),
        }
    }

    /// (k_n, k_s), N/m, as the Ip2 computes them.
    #[inline]
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        let [a, b] = self.sides;
        let kna = a.young * kin.radius_a;
        let knb = b.young * kin.radius_b;
        let ksa = kna * a.poisson;
        let ksb = knb * b.poisson;
        (harmonic(kna, knb), harmonic(ksa, ksb))
    }

    /// Strain energy, J: k_n un^2 / 2 + |F_s|^2 / (2 k_s).
    pub fn strain_energy(&self, kin: &PairKinematics, state: &YadeFrictState) -> f64 {
        if kin.overlap < 0.0 {
            return 0.0;
        }
        let (kn, ks) = self.stiffness(kin);
        0.5 * kn * kin.overlap * kin.overlap + 0.5 * state.shear_force.norm_squared() / ks
    }

    fn response(kin: &PairKinematics, kn: f64, shear: Vec3) -> Response {
        let fn_ = kn * kin.overlap.max(0.0);
        Response {
            force_on_b: kin.normal * fn_ + shear,
            normal_force: fn_,
            shear_force: shear.norm(),
            ..Response::default()
        }
    }
}

impl ContactLaw for YadeFrict {
    type State = YadeFrictState;
    const KINEMATICS: Kinematics = Kinematics::YadeScGeom;
    const NAME: &'static str = "yade_frict";
    const HISTORY: &'static [&'static str] = &["shear_force: YADE's shearForce, the shear force on B, N"];

    /// With ScGeom's view `yade` of the step (the identity where the engine
    /// builds none: on walls, and in parallel with a bond).
    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, yade: &YadeGeometry, state: &mut YadeFrictState) -> Response {
        self.apply_with(kin, yade, state)
    }

    fn report(&self, kin: &PairKinematics, state: &YadeFrictState) -> Response {
        if kin.overlap < 0.0 {
            return Response::default();
        }
        let (kn, _) = self.stiffness(kin);
        Self::response(kin, kn, state.shear_force)
    }

    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        YadeFrict::stiffness(self, kin)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &YadeFrictState) -> f64 {
        YadeFrict::strain_energy(self, kin, state)
    }

    /// YADE's interaction exists down to an overlap of exactly zero (Ig2
    /// refuses only a negative one; Law2 erases only then).
    fn is_active(&self, kin: &PairKinematics, _state: &YadeFrictState) -> bool {
        kin.overlap >= 0.0
    }
}

impl YadeFrict {
    /// One step with ScGeom's view `yg` of it.
    pub fn apply_with(&self, kin: &PairKinematics, yg: &YadeGeometry, state: &mut YadeFrictState) -> Response {
        if kin.overlap < 0.0 {
            // Erased (or never made): a new interaction starts from zero.
            state.shear_force = Vec3::zeros();
            return Response::default();
        }
        let (kn, ks) = self.stiffness(kin);
        let normal = kin.normal * (kn * kin.overlap.max(0.0));
        let mut shear = yg.rotate(state.shear_force) - kin.shear_increment * ks;
        let max_fs = normal.norm_squared() * self.tan_phi.powi(2);
        if shear.norm_squared() > max_fs {
            shear *= max_fs.sqrt() / shear.norm();
        }
        state.shear_force = shear;
        Response {
            force_on_b: normal + shear,
            normal_force: kn * kin.overlap.max(0.0),
            shear_force: shear.norm(),
            ..Response::default()
        }
    }
}
