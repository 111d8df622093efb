//! YADE 2023.02a's JCFpm: `Ip2_JCFpmMat_JCFpmMat_JCFpmPhys` and
//! `Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM` without the joint
//! options (docs/peers/yade.md, sections 4 and 5), in YADE's order of
//! operations and bondlab's conventions (force on B).
//!
//! - A = pi min(R_A, R_B)^2; k_n = 2 E_A R_A E_B R_B / (E_A R_A + E_B R_B),
//!   k_s likewise with E_i R_i nu_i (0 if both nu are 0);
//! - the distance at the first step the law sees the interaction is its
//!   equilibrium (initD): D = un - initD, F_n = k_n D (no initial force);
//! - cohesive (only an interaction made at step 0 between materials of the
//!   same `type`: in bondlab, a bond): a tensile break when -D > F_n,max/k_n
//!   (F_n,max = sigma_t A; none when sigma_t = 0), a shear break when
//!   |F_s| > c A + F_n tan(phi) (unclamped: negative in tension), the force of
//!   that step scaled to the intact strength and, if D < 0, erased;
//! - frictional: erased as soon as D < 0, even while the spheres still
//!   overlap by up to initD; a broken bond keeps initD and the intact
//!   friction angle; an interaction made later (a new one after an erase, or
//!   any unbonded contact) takes the overlap then as initD and
//!   tan(min(residual angle)), a negative residual angle meaning the
//!   friction angle;
//! - `neverErase = True` ([`YadeJcfpm::never_erase`]): where YADE would
//!   erase, the interaction stays, with no force that step, its shear
//!   zeroed and its initD kept: it carries force again (from that initD)
//!   as soon as D >= 0, however long the spheres were apart.
//!
//! As a contact law it is the frictional (never cohesive) interaction; as a
//! bond law the cohesive one made at step 0, followed by whatever YADE does
//! with that pair afterwards (the bond law acts on its broken bond too:
//! [`crate::laws::BondLaw::ACTS_WHEN_BROKEN`]).

use super::{BondLaw, ContactLaw, Failure, FailureMode, Kinematics, Response, StoredForces, YadeFlags, YadeHistory};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One side's JCFpmMat values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JcfpmMat {
    /// `young`, Pa.
    pub young: f64,
    /// `poisson`: YADE's k_s/k_n ratio.
    pub poisson: f64,
    /// `frictionAngle`, rad.
    pub friction_angle: f64,
    /// `residualFrictionAngle`, rad (negative: the friction angle).
    pub residual_friction_angle: f64,
    /// `tensileStrength`, Pa.
    pub tensile_strength: f64,
    /// `cohesion`, Pa.
    pub cohesion: f64,
}

/// The JCFpm interaction between the material of A (`sides[0]`) and of B.
#[derive(Clone, Debug, PartialEq)]
pub struct YadeJcfpm {
    /// Materials of A and B.
    pub sides: [JcfpmMat; 2],
    /// tan(min(phi)): the cohesive interaction's, kept after a break.
    pub tan_phi: f64,
    /// tan(min(residual phi)): an interaction that was never cohesive.
    pub tan_residual: f64,
    /// min(sigma_t), Pa.
    pub tensile_strength: f64,
    /// min(c), Pa.
    pub cohesion: f64,
    /// Law2's `neverErase`: keep the interaction (and its initD) where YADE
    /// would otherwise erase it.
    pub never_erase: bool,
}

impl YadeJcfpm {
    /// The law between `a` (the lower id's material) and `b`.
    pub fn new(a: JcfpmMat, b: JcfpmMat) -> Self {
        let residual = |m: &JcfpmMat| {
            if m.residual_friction_angle >= 0.0 {
                m.residual_friction_angle
            } else {
                m.friction_angle
            }
        };
        Self {
            sides: [a, b],
            tan_phi: a.friction_angle.min(b.friction_angle).tan(),
            tan_residual: residual(&a).min(residual(&b)).tan(),
            tensile_strength: a.tensile_strength.min(b.tensile_strength),
            cohesion: a.cohesion.min(b.cohesion),
            never_erase: false,
        }
    }

    /// The same law with Law2's `neverErase` set to `never_erase`.
    pub fn with_never_erase(self, never_erase: bool) -> Self {
        Self { never_erase, ..self }
    }

    /// (k_n, k_s), N/m.
    #[inline]
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        let [a, b] = self.sides;
        let (da, db) = (kin.radius_a, kin.radius_b);
        let kn = 2.0 * a.young * da * b.young * db / (a.young * da + b.young * db);
        let ks = if a.poisson == 0.0 && b.poisson == 0.0 {
            0.0
        } else {
            2.0 * a.young * da * a.poisson * b.young * db * b.poisson
                / (a.young * da * a.poisson + b.young * db * b.poisson)
        };
        (kn, ks)
    }

    /// The cross-section pi min(R)^2, m^2.
    #[inline]
    pub fn area(kin: &PairKinematics) -> f64 {
        PI * kin.radius_a.min(kin.radius_b).powi(2)
    }

    /// One step of the law on an interaction's state. `shear`, `init_d`,
    /// `flags` are the phys's shearForce, initD and switches; returns the
    /// response (no force when erased) and the break, if any.
    #[inline]
    fn step(
        &self,
        kin: &PairKinematics,
        yg: &YadeGeometry,
        shear: &mut Vec3,
        init_d: &mut f64,
        flags: &mut YadeFlags,
    ) -> Response {
        let un = kin.overlap;
        if !flags.real {
            // Ig2: a virtual interaction becomes real only when touching; a
            // new one is fresh and never cohesive (made after step 0).
            if un < 0.0 {
                return Response::default();
            }
            *flags = YadeFlags {
                real: true,
                fresh: true,
                ..YadeFlags::default()
            };
        }
        let (kn, ks) = self.stiffness(kin);
        let area = Self::area(kin);
        let fn_max = if flags.cohesive {
            self.tensile_strength * area
        } else {
            0.0
        };
        let fs_max = if flags.cohesive { self.cohesion * area } else { 0.0 };
        let tan_phi = if flags.made_cohesive {
            self.tan_phi
        } else {
            self.tan_residual
        };
        let d_tensile = fn_max / kn;
        if flags.fresh {
            *shear = Vec3::zeros();
            *init_d = un;
            flags.fresh = false;
        }
        let d = un - *init_d;
        if d < 0.0 {
            if !flags.cohesive {
                // neverErase: the interaction stays real, initD kept.
                flags.real = self.never_erase;
                *shear = Vec3::zeros();
                return Response::default();
            }
            if fn_max > 0.0 && d.abs() > d_tensile {
                let failure = Failure {
                    mode: FailureMode::Tension,
                    sigma: -kn * d / area,
                    tau: shear.norm() / area,
                    strength: self.tensile_strength,
                };
                flags.cohesive = false;
                flags.real = self.never_erase;
                *shear = Vec3::zeros();
                return Response {
                    failure: Some(failure),
                    ..Response::default()
                };
            }
        }
        let fn_ = kn * d;
        *shear = yg.rotate(*shear) - kin.shear_increment * ks;
        let max_fs = fs_max + fn_ * tan_phi;
        let s = shear.norm();
        let mut failure = None;
        if s > max_fs {
            let tau = s / area;
            *shear = if s != 0.0 { *shear * (max_fs / s) } else { Vec3::zeros() };
            if flags.cohesive {
                flags.cohesive = false;
                failure = Some(Failure {
                    mode: FailureMode::Shear,
                    sigma: -fn_ / area,
                    tau,
                    strength: max_fs / area,
                });
                if d < 0.0 {
                    flags.real = self.never_erase;
                    *shear = Vec3::zeros();
                    return Response {
                        failure,
                        ..Response::default()
                    };
                }
            }
        }
        let normal = kin.normal * fn_;
        Response {
            force_on_b: normal + *shear,
            normal_force: fn_,
            shear_force: shear.norm(),
            failure,
            ..Response::default()
        }
    }

    /// Whether an interaction carries force: real, and (unless cohesive)
    /// D >= 0. A non-cohesive one with D < 0 is real only under
    /// `neverErase`, which zeroes its forces.
    #[inline]
    fn loaded(kin: &PairKinematics, init_d: f64, flags: YadeFlags) -> bool {
        flags.real && (flags.cohesive || kin.overlap - init_d >= 0.0)
    }

    fn reported(&self, kin: &PairKinematics, shear: Vec3, init_d: f64, flags: YadeFlags) -> Response {
        if !Self::loaded(kin, init_d, flags) {
            return Response::default();
        }
        let (kn, _) = self.stiffness(kin);
        let fn_ = kn * (kin.overlap - init_d);
        Response {
            force_on_b: kin.normal * fn_ + shear,
            normal_force: fn_,
            shear_force: shear.norm(),
            ..Response::default()
        }
    }

    /// A contact's switches: real or not, never cohesive.
    #[inline]
    fn contact_flags(state: &JcfpmContactState) -> YadeFlags {
        YadeFlags {
            real: state.real,
            ..YadeFlags::default()
        }
    }

    /// Strain energy of a real interaction, J.
    fn energy(&self, kin: &PairKinematics, shear: Vec3, init_d: f64, flags: YadeFlags) -> f64 {
        if !Self::loaded(kin, init_d, flags) {
            return 0.0;
        }
        let (kn, ks) = self.stiffness(kin);
        let d = kin.overlap - init_d;
        0.5 * kn * d * d + if ks > 0.0 { 0.5 * shear.norm_squared() / ks } else { 0.0 }
    }
}

/// The history of a JCFpm contact (never cohesive).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JcfpmContactState {
    /// YADE's shearForce, the shear force on B, N.
    pub shear_force: Vec3,
    /// initD, the overlap at which the interaction was made, m.
    pub init_d: f64,
    /// Whether the interaction exists (YADE erases it when un < initD,
    /// unless `neverErase`).
    pub real: bool,
}

/// The contact law: the frictional, never cohesive JCFpm interaction.
impl ContactLaw for YadeJcfpm {
    type State = JcfpmContactState;
    const NAME: &'static str = "yade_jcfpm";
    const HISTORY: &'static [&'static str] = &[
        "shear_force: YADE's shearForce, the shear force on B, N",
        "init_d: initD, the overlap at which the interaction was made, m",
        "real: whether the interaction exists (YADE erases it when un < initD, unless neverErase)",
    ];
    const KINEMATICS: Kinematics = Kinematics::YadeScGeom;

    /// One step with ScGeom's view `yade` of it (the identity where the
    /// engine builds none).
    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, yade: &YadeGeometry, state: &mut JcfpmContactState) -> Response {
        let mut flags = YadeFlags {
            real: state.real,
            ..YadeFlags::default()
        };
        let r = self.step(kin, yade, &mut state.shear_force, &mut state.init_d, &mut flags);
        state.real = flags.real;
        r
    }

    fn report(&self, kin: &PairKinematics, state: &JcfpmContactState) -> Response {
        self.reported(kin, state.shear_force, state.init_d, Self::contact_flags(state))
    }

    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        YadeJcfpm::stiffness(self, kin)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &JcfpmContactState) -> f64 {
        self.energy(kin, state.shear_force, state.init_d, Self::contact_flags(state))
    }

    /// YADE erases the interaction at D < 0, while the spheres may still
    /// overlap (or, with `neverErase`, keeps it however far apart).
    fn is_active(&self, _kin: &PairKinematics, state: &JcfpmContactState) -> bool {
        state.real
    }

    /// Under `neverErase` a real interaction outlives the contact.
    fn keeps_history_apart(&self, state: &JcfpmContactState) -> bool {
        self.never_erase && state.real
    }
}

/// The bond law: the cohesive interaction made at step 0 and what follows.
#[derive(Clone, Debug, PartialEq)]
pub struct YadeJcfpmBond(pub YadeJcfpm);

/// The history of a JCFpm bond: YADE's phys of the interaction made
/// cohesive at step 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JcfpmBondState {
    /// Minus the normal force YADE applies (tension positive), N.
    pub normal_force: f64,
    /// YADE's shearForce, the shear force on B, N.
    pub shear_force: Vec3,
    /// initD in `offset`, and the interaction's switches.
    pub yade: YadeHistory,
}

impl BondLaw for YadeJcfpmBond {
    type State = JcfpmBondState;
    const NAME: &'static str = "yade_jcfpm";
    const HISTORY: &'static [&'static str] = &[
        "shear_force: YADE's shearForce, the shear force on B, N",
        "yade.offset: initD, m",
        "yade.flags: the interaction exists / is fresh / is cohesive / was made cohesive",
    ];
    const KINEMATICS: Kinematics = Kinematics::YadeScGeom;
    const ACTS_WHEN_BROKEN: bool = true;

    /// Real, fresh, cohesive (the scene refuses bonds between different
    /// `type`s, and strengths of 0); the strengths are the law's.
    fn new_state(&self, _distance: f64, _tensile: f64, _shear: f64) -> JcfpmBondState {
        JcfpmBondState {
            yade: YadeHistory {
                flags: YadeFlags {
                    real: true,
                    fresh: true,
                    cohesive: true,
                    made_cohesive: true,
                    fragile: true,
                },
                ..YadeHistory::default()
            },
            ..JcfpmBondState::default()
        }
    }

    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, yade: &YadeGeometry, state: &mut JcfpmBondState) -> Response {
        let r = self.0.step(
            kin,
            yade,
            &mut state.shear_force,
            &mut state.yade.offset,
            &mut state.yade.flags,
        );
        state.normal_force = -r.normal_force;
        r
    }

    fn report(&self, kin: &PairKinematics, state: &JcfpmBondState) -> Response {
        self.0
            .reported(kin, state.shear_force, state.yade.offset, state.yade.flags)
    }

    fn stiffness(&self, kin: &PairKinematics, _state: &JcfpmBondState, _intact: bool) -> (f64, f64, f64) {
        let (kn, ks) = self.0.stiffness(kin);
        (kn.max(ks), ks, 0.0)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &JcfpmBondState, _intact: bool) -> f64 {
        self.0
            .energy(kin, state.shear_force, state.yade.offset, state.yade.flags)
    }

    fn stored(&self, state: &JcfpmBondState) -> StoredForces {
        StoredForces {
            normal_force: state.normal_force,
            shear_force: state.shear_force.norm(),
            ..StoredForces::default()
        }
    }
}
