//! YADE 2023.02a's CohFrictMat bond: `Ip2_CohFrictMat_CohFrictMat_CohFrictPhys`
//! (with `setCohesionNow` on the bond made at step 0) and
//! `Law2_ScGeom6D_CohFrictPhys_CohesionMoment` (docs/peers/yade.md,
//! sections 3 to 5), in YADE's order of operations and bondlab's
//! conventions (force and moment on B).
//!
//! - k_n, k_s as FrictMat (k_s = 0 if either ratio is 0); k_r = R_A R_B k_s
//!   hm(alpha_kr), k_tw = R_A R_B k_s hm(alpha_ktw); tan(min(phi));
//!   adhesions min(cohesion) min(R)^2 (R^2, not pi R^2);
//! - F_n = k_n (un - unp): no reference distance;
//! - fragile: a tensile break (-F_n > normal adhesion) erases the
//!   interaction; not fragile: F_n held at minus the adhesion, unp grows,
//!   and -unp > unp_max (>= 0) erases it (`plastic_tension`);
//! - F_s = rotate(F_s) - k_s shearInc against shear adhesion + F_n tan(phi)
//!   (at least 0); beyond it a fragile bond breaks (`shear`) and the force is
//!   scaled to the frictional strength of the same step; sliding in tension
//!   carries no normal force;
//! - moments (momentRotationLaw on both sides, cohesion intact): the total
//!   form from the orientations (ScGeom6D twist and bending) or the
//!   incremental form, capped by eta R |F_n| when eta >= 0;
//! - after the break, the same interaction is frictional until its first
//!   tension erases it; a later overlap makes a new frictional interaction.
//!
//! The total form's reference orientations are those at step 0, when every
//! bondlab particle has the identity orientation (scenes set none), so
//! YADE's (q_A q_A0^*)(q_B0 q_B^*) is q_A q_B^* exactly.

use super::{BondLaw, Failure, FailureMode, Kinematics, Response, StoredForces, YadeFlags, YadeHistory};
use crate::Vec3;
use crate::geometry::{PairKinematics, YadeGeometry};
use serde::{Deserialize, Serialize};

/// One side's CohFrictMat values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CohFrictMat {
    /// `young`, Pa.
    pub young: f64,
    /// `poisson`: YADE's k_s/k_n ratio.
    pub poisson: f64,
    /// `frictionAngle`, rad.
    pub friction_angle: f64,
    /// `normalCohesion`, Pa.
    pub normal_cohesion: f64,
    /// `shearCohesion`, Pa.
    pub shear_cohesion: f64,
    /// `alphaKr`.
    pub alpha_kr: f64,
    /// `alphaKtw`.
    pub alpha_ktw: f64,
    /// `etaRoll` (negative: elastic).
    pub eta_roll: f64,
    /// `etaTwist` (negative: elastic).
    pub eta_twist: f64,
    /// `fragile`.
    pub fragile: bool,
    /// `momentRotationLaw`.
    pub moment_rotation_law: bool,
}

/// The history of a CohFrict bond: YADE's phys of the interaction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CohFrictState {
    /// Minus the applied F_n (tension positive), N.
    pub normal_force: f64,
    /// YADE's shearForce on B, N.
    pub shear_force: Vec3,
    /// moment_bending on B, N m.
    pub bending_moment: Vec3,
    /// normalCohesion of the bond, Pa (0 once broken).
    pub tensile_strength: f64,
    /// shearCohesion of the bond, Pa (the adhesion once broken).
    pub shear_strength: f64,
    /// moment_twist, unp, unpMax and the switches.
    pub yade: YadeHistory,
}

/// The CohFrict bond between the material of A (`sides[0]`) and of B.
#[derive(Clone, Debug, PartialEq)]
pub struct YadeCohFrict {
    /// Materials of A and B.
    pub sides: [CohFrictMat; 2],
    /// Law2 `useIncrementalForm`.
    pub incremental_form: bool,
    /// `phys.unpMax` of the bond, m (negative: no limit; YADE's default 0).
    pub unp_max: f64,
}

/// The CohFrictPhys values of one pair.
struct Phys {
    kn: f64,
    ks: f64,
    kr: f64,
    ktw: f64,
    tan_phi: f64,
    max_roll: f64,
    max_twist: f64,
}

/// 2 a b / (a + b), 0 if either is 0.
fn hm_or_zero(a: f64, b: f64) -> f64 {
    if a != 0.0 && b != 0.0 {
        2.0 * a * b / (a + b)
    } else {
        0.0
    }
}

/// Hamilton product of (w, x, y, z) quaternions, Eigen's order.
fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by + ay * bw + az * bx - ax * bz,
        aw * bz + az * bw + ax * by - ay * bx,
    ]
}

/// ScGeom6D's (twist, bending) of B relative to A since step 0.
fn twist_bending(kin: &PairKinematics, yg: &YadeGeometry) -> (f64, Vec3) {
    let [bw, bx, by, bz] = yg.orientation_b;
    let d = qmul(yg.orientation_a, [bw, -bx, -by, -bz]);
    let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + d[3] * d[3]).sqrt();
    let d = d.map(|c| c / norm);
    // Eigen's AngleAxis from a quaternion: angle in [0, pi].
    let v = Vec3::new(d[1], d[2], d[3]);
    let mut s = v.norm();
    let (angle, axis) = if s != 0.0 {
        let angle = 2.0 * s.atan2(d[0].abs());
        if d[0] < 0.0 {
            s = -s;
        }
        (angle, Vec3::new(v.x / s, v.y / s, v.z / s))
    } else {
        (0.0, Vec3::x())
    };
    let n = kin.normal;
    let twist = angle * axis.dot(&n);
    (twist, axis * angle - n * twist)
}

impl YadeCohFrict {
    fn phys(&self, kin: &PairKinematics) -> Phys {
        let [a, b] = self.sides;
        let (da, db) = (kin.radius_a, kin.radius_b);
        let kn = 2.0 * a.young * da * b.young * db / (a.young * da + b.young * db);
        let ks = if a.poisson != 0.0 && b.poisson != 0.0 {
            2.0 * a.young * da * a.poisson * b.young * db * b.poisson
                / (a.young * da * a.poisson + b.young * db * b.poisson)
        } else {
            0.0
        };
        Phys {
            kn,
            ks,
            kr: da * db * ks * hm_or_zero(a.alpha_kr, b.alpha_kr),
            ktw: da * db * ks * hm_or_zero(a.alpha_ktw, b.alpha_ktw),
            tan_phi: a.friction_angle.min(b.friction_angle).tan(),
            max_roll: (a.eta_roll * da).min(b.eta_roll * db),
            max_twist: (a.eta_twist * da).min(b.eta_twist * db),
        }
    }

    /// (normal, shear) adhesion of an intact bond, N.
    fn adhesion(&self, kin: &PairKinematics) -> (f64, f64) {
        let [a, b] = self.sides;
        let r2 = kin.radius_b.min(kin.radius_a).powi(2);
        (
            a.normal_cohesion.min(b.normal_cohesion) * r2,
            a.shear_cohesion.min(b.shear_cohesion) * r2,
        )
    }

    /// Whether the bond is fragile (either side).
    pub fn fragile(&self) -> bool {
        self.sides[0].fragile || self.sides[1].fragile
    }

    /// Whether moments act (both sides' momentRotationLaw).
    pub fn moments(&self) -> bool {
        self.sides[0].moment_rotation_law && self.sides[1].moment_rotation_law
    }

    /// (translation, shear, rotation) stiffness for the time-step estimate.
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64, f64) {
        let p = self.phys(kin);
        (p.kn.max(p.ks), p.ks, p.kr.max(p.ktw))
    }

    /// Strain energy of a real interaction, J.
    pub fn strain_energy(&self, kin: &PairKinematics, state: &CohFrictState) -> f64 {
        if !state.yade.flags.real {
            return 0.0;
        }
        let p = self.phys(kin);
        let share = |m: f64, k: f64| if k > 0.0 { 0.5 * m * m / k } else { 0.0 };
        share(state.normal_force, p.kn)
            + share(state.shear_force.norm(), p.ks)
            + share(state.yade.moment_twist.norm(), p.ktw)
            + share(state.bending_moment.norm(), p.kr)
    }

    fn erase(state: &mut CohFrictState, failure: Option<Failure>) -> Response {
        state.yade.flags.real = false;
        state.yade.flags.cohesive = false;
        state.normal_force = 0.0;
        state.shear_force = Vec3::zeros();
        state.bending_moment = Vec3::zeros();
        state.yade.moment_twist = Vec3::zeros();
        Response {
            failure,
            ..Response::default()
        }
    }

    fn moments_on(&self, state: &CohFrictState) -> bool {
        self.moments() && state.yade.flags.cohesive
    }
}

impl BondLaw for YadeCohFrict {
    type State = CohFrictState;
    const NAME: &'static str = "yade_cohfrict";
    const HISTORY: &'static [&'static str] = &[
        "normal_force: minus the applied F_n (tension positive), N",
        "shear_force: YADE's shearForce on B, N",
        "bending_moment: moment_bending on B, N m",
        "yade.moment_twist: moment_twist on B, N m",
        "yade.offset: unp, the plastic normal displacement, m",
        "yade.flags: the interaction exists / is fresh / cohesion intact (not cohesionBroken) / the phys is fragile",
        "tensile_strength, shear_strength: normalCohesion, shearCohesion of the bond, Pa (0 once broken)",
    ];
    const KINEMATICS: Kinematics = Kinematics::YadeScGeom;
    const ACTS_WHEN_BROKEN: bool = true;

    /// The state of the bond made at step 0 (`createInteraction` with
    /// `setCohesionNow`): real, fresh, cohesive, fragile if either side is,
    /// with the law's unp_max.
    fn new_state(&self, _distance: f64, tensile_strength: f64, shear_strength: f64) -> CohFrictState {
        CohFrictState {
            tensile_strength,
            shear_strength,
            yade: YadeHistory {
                flags: YadeFlags {
                    real: true,
                    fresh: true,
                    cohesive: true,
                    made_cohesive: true,
                    fragile: self.fragile(),
                },
                unp_max: self.unp_max,
                ..YadeHistory::default()
            },
            ..CohFrictState::default()
        }
    }

    /// With ScGeom6D's view `yade` of the step (the identity where the
    /// engine builds none).
    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, yade: &YadeGeometry, state: &mut CohFrictState) -> Response {
        self.apply_with(kin, yade, state)
    }

    fn report(&self, kin: &PairKinematics, state: &CohFrictState) -> Response {
        self.reported(kin, state)
    }

    fn stiffness(&self, kin: &PairKinematics, _state: &CohFrictState, _intact: bool) -> (f64, f64, f64) {
        YadeCohFrict::stiffness(self, kin)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &CohFrictState, _intact: bool) -> f64 {
        YadeCohFrict::strain_energy(self, kin, state)
    }

    fn stored(&self, state: &CohFrictState) -> StoredForces {
        StoredForces {
            normal_force: state.normal_force,
            shear_force: state.shear_force.norm(),
            twist_moment: 0.0,
            bending_moment: state.bending_moment.norm(),
        }
    }
}

impl YadeCohFrict {
    /// One step with ScGeom6D's view `yg` of it.
    pub fn apply_with(&self, kin: &PairKinematics, yg: &YadeGeometry, state: &mut CohFrictState) -> Response {
        let un = kin.overlap;
        if !state.yade.flags.real {
            if un < 0.0 {
                return Response::default();
            }
            // A new interaction after step 0: frictional, fragile (the
            // CohFrictPhys defaults), unp = unpMax = 0.
            state.yade.flags = YadeFlags {
                real: true,
                fresh: true,
                cohesive: false,
                made_cohesive: false,
                fragile: true,
            };
            state.yade.offset = 0.0;
            state.yade.unp_max = 0.0;
        }
        let p = self.phys(kin);
        let flags = &mut state.yade.flags;
        let fragile = flags.fragile;
        if flags.fresh {
            state.shear_force = Vec3::zeros();
            flags.fresh = false;
        }
        let (n_adh, mut s_adh) = if flags.cohesive { self.adhesion(kin) } else { (0.0, 0.0) };
        let was_cohesive = flags.cohesive;
        // Failure stresses in the adhesions' units: force / min(R)^2.
        let r2 = kin.radius_b.min(kin.radius_a).powi(2);
        let mut fn_ = p.kn * (un - state.yade.offset);
        if fragile && -fn_ > n_adh {
            let failure = was_cohesive.then(|| Failure {
                mode: FailureMode::Tension,
                sigma: -fn_ / r2,
                tau: state.shear_force.norm() / r2,
                strength: n_adh / r2,
            });
            return Self::erase(state, failure);
        }
        if -fn_ > n_adh {
            fn_ = -n_adh;
            state.yade.offset = un + n_adh / p.kn;
            let unp_max = state.yade.unp_max;
            if unp_max >= 0.0 && -state.yade.offset > unp_max {
                let failure = was_cohesive.then(|| Failure {
                    mode: FailureMode::PlasticTension,
                    sigma: -fn_ / r2,
                    tau: state.shear_force.norm() / r2,
                    strength: n_adh / r2,
                });
                return Self::erase(state, failure);
            }
        }
        let n = kin.normal;
        let mut normal = n * fn_;
        let mut applied_fn = fn_;
        let mut shear = yg.rotate(state.shear_force) - kin.shear_increment * p.ks;
        let fs = shear.norm();
        let mut max_fs = s_adh;
        max_fs += fn_ * p.tan_phi;
        max_fs = max_fs.max(0.0);
        let mut failure = None;
        if fs > max_fs {
            if fragile && state.yade.flags.cohesive {
                state.yade.flags.cohesive = false;
                failure = Some(Failure {
                    mode: FailureMode::Shear,
                    sigma: -fn_ / r2,
                    tau: fs / r2,
                    strength: max_fs / r2,
                });
                s_adh = 0.0;
                state.tensile_strength = 0.0;
                state.shear_strength = s_adh;
                max_fs = (fn_ * p.tan_phi).max(0.0);
            }
            shear *= max_fs / fs;
            if fn_ < 0.0 {
                normal = Vec3::zeros();
                applied_fn = 0.0;
            }
        }
        state.shear_force = shear;
        state.normal_force = -applied_fn;
        let on = self.moments_on(state);
        let mut moment = Vec3::zeros();
        if on {
            let (mut mt, mut mb) = if self.incremental_form {
                let rel = kin.relative_angular_velocity;
                let rel_bend = rel - n * n.dot(&rel);
                let mb = yg.rotate(state.bending_moment) - rel_bend * kin.dt * p.kr;
                let rel_tw = n * n.dot(&rel);
                let mt = yg.rotate(state.yade.moment_twist) - rel_tw * kin.dt * p.ktw;
                (mt, mb)
            } else {
                let (twist, bending) = twist_bending(kin, yg);
                (n * (twist * p.ktw), bending * p.kr)
            };
            if p.max_roll >= 0.0 {
                let rmax = p.max_roll * normal.norm();
                let s = mb.norm();
                if s > rmax {
                    mb *= rmax / s;
                }
            }
            if p.max_twist >= 0.0 {
                let tmax = p.max_twist * normal.norm();
                let s = mt.norm();
                if s > tmax {
                    mt *= tmax / s;
                }
            }
            state.yade.moment_twist = mt;
            state.bending_moment = mb;
            moment = mt + mb;
        }
        Response {
            force_on_b: normal + shear,
            moment_on_b: moment,
            normal_force: applied_fn,
            shear_force: shear.norm(),
            twist_moment: if on { state.yade.moment_twist.dot(&n) } else { 0.0 },
            bending_moment: if on { state.bending_moment.norm() } else { 0.0 },
            failure,
        }
    }

    fn reported(&self, kin: &PairKinematics, state: &CohFrictState) -> Response {
        if !state.yade.flags.real {
            return Response::default();
        }
        let n = kin.normal;
        let fn_ = -state.normal_force;
        let (mt, mb) = if self.moments_on(state) {
            (state.yade.moment_twist, state.bending_moment)
        } else {
            (Vec3::zeros(), Vec3::zeros())
        };
        Response {
            force_on_b: n * fn_ + state.shear_force,
            moment_on_b: mt + mb,
            normal_force: fn_,
            shear_force: state.shear_force.norm(),
            twist_moment: mt.dot(&n),
            bending_moment: mb.norm(),
            failure: None,
        }
    }
}
