//! LAMMPS's `bond_style bpm/rotational` (22 Jul 2025), mirrored operation
//! by operation from `BondBPMRotational::elastic_forces`, `damping_forces`
//! and `compute` (`docs/peers/lammps.md` section 4;
//! `scripts/peers/lammps/ref_bpm.py` is the Python mirror that agrees with
//! the LAMMPS binary to the bit).
//!
//! LAMMPS's atom 1 (the smaller tag) is body A, atom 2 is B. The geometry
//! is orientation based: the current bond vector r = x_A - x_B in B's body
//! frame, rb = R(q_B)^T r, is compared with the lab-frame reference r0
//! stored at the first force computation (LAMMPS's `store_data` at the
//! set-up of the first run), and the relative orientation q_B* q_A with
//! the identity. Like LAMMPS, the law thus assumes both orientations were
//! the identity when the reference was stored (bondlab's particles start
//! so). Shear, bending and twisting angles come from `acos`, exactly as
//! LAMMPS takes them (its precision near zero angle is LAMMPS's own:
//! `docs/peers/lammps.md` section 7).
//!
//! The bond breaks when B = Fr/Fcr + |Fs|/Fcs + |Tb|/Tcb + |Tt|/Tct >= 1
//! (Fr signed, tension positive): in that step it carries nothing. Damping
//! is added after the break test, and `smooth` scales everything by
//! 1 - B^4.
//!
//! The law returns the force on B and the pure moment on B, R(q_B)(Tt + Tb)
//! plus the rolling and twisting damping torques; the shear torques of
//! LAMMPS are those of the force acting at the middle of the centre line,
//! which is where the engine applies it (the raw-body bond loop of [`crate::groups`]).

use super::{BondLaw, Failure, FailureMode, Kinematics, Response, StoredForces};
use crate::Vec3;
use crate::geometry::{PairBodies, PairKinematics, YadeGeometry};
use serde::{Deserialize, Serialize};

/// The double nearest sqrt(2), as LAMMPS's `MY_SQRT2`.
const SQRT2: f64 = std::f64::consts::SQRT_2;

/// `bond_coeff` and `bond_style` options of one bond type.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsBpmRotational {
    /// Kr, N/m (N per unit strain with `normalize`).
    pub kr: f64,
    /// Ks, N/m (N per unit strain with `normalize`).
    pub ks: f64,
    /// Kt, N m/rad.
    pub kt: f64,
    /// Kb, N m/rad.
    pub kb: f64,
    /// Fcr, N.
    pub fcr: f64,
    /// Fcs, N.
    pub fcs: f64,
    /// Tct, N m.
    pub tct: f64,
    /// Tcb, N m.
    pub tcb: f64,
    /// gamma_n, gamma_s, gamma_r, gamma_t: the damping coefficients.
    pub damping: [f64; 4],
    /// `smooth yes`: every force and torque scaled by 1 - B^4.
    pub smooth: bool,
    /// `normalize yes`: Kr and Ks divided by r0.
    pub normalize: bool,
    /// `break yes`: the bond breaks at B >= 1.
    pub breaks: bool,
    /// `overlay/pair yes`: the pair's contact law acts while bonded too;
    /// with `no` (LAMMPS's default) it is excluded while the bond holds and
    /// at the step it breaks, and acts from the next one.
    pub overlay_pair: bool,
}

/// What bpm/rotational stores per bond (`store_data`, at the first
/// computation): no force history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BpmState {
    /// |r0|, m.
    pub reference_distance: f64,
    /// r0_hat, the unit lab-frame reference direction from B to A (zero
    /// until stored).
    pub r0_hat: Vec3,
}

type Q = [f64; 4];

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )
}
fn norm3(v: Vec3) -> Vec3 {
    let val = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if val > 0.0 {
        let s = 1.0 / val.sqrt();
        Vec3::new(v[0] * s, v[1] * s, v[2] * s)
    } else {
        v
    }
}
fn length(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
fn conj(q: Q) -> Q {
    [q[0], -q[1], -q[2], -q[3]]
}
/// MathExtra::quatquat, the Hamilton product a b.
fn qq(a: Q, b: Q) -> Q {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + b[0] * a[1] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] + b[0] * a[2] + a[3] * b[1] - a[1] * b[3],
        a[0] * b[3] + b[0] * a[3] + a[1] * b[2] - a[2] * b[1],
    ]
}
/// MathExtra::quatrotvec: R(a) b.
fn rot(a: Q, b: Vec3) -> Vec3 {
    let t0 = -a[1] * b[0] - a[2] * b[1] - a[3] * b[2];
    let t1 = a[0] * b[0] + a[2] * b[2] - a[3] * b[1];
    let t2 = a[0] * b[1] + a[3] * b[0] - a[1] * b[2];
    let t3 = a[0] * b[2] + a[1] * b[1] - a[2] * b[0];
    Vec3::new(
        -a[1] * t0 + a[0] * t1 - a[3] * t2 + a[2] * t3,
        -a[2] * t0 + a[3] * t1 + a[0] * t2 - a[1] * t3,
        -a[3] * t0 - a[2] * t1 + a[1] * t2 + a[0] * t3,
    )
}
fn acos_limit(c: f64) -> f64 {
    c.clamp(-1.0, 1.0).acos()
}
/// A unit quaternion as LAMMPS's (w, i, j, k).
pub(crate) fn wijk(q: &crate::Quat) -> Q {
    let c = q.as_ref().coords;
    [c[3], c[0], c[1], c[2]]
}

/// The elastic terms of one step, in LAMMPS's names.
struct Elastic {
    breakage: f64,
    fr: f64,
    fs_mag: f64,
    tb_mag: f64,
    tt_mag: f64,
    /// Force on 2 (B), lab.
    f12: Vec3,
    /// R(q2)(Tt + Tb): the pure moment on B, lab.
    moment: Vec3,
    /// LAMMPS's torques on 2 (B) and on 1 (A): R(q2)(Ts + Tt + Tb) and
    /// R(q2)(Ts - Tt - Tb), Ts the shear torque LAMMPS forms from the
    /// direction r0 x rb (not the lever arm of the shear force: the two
    /// differ where the angle is round-off, as at the first step of every
    /// bond in a general direction).
    t12: Vec3,
    t21: Vec3,
}

/// The pair's geometry as `compute` forms it.
struct Geometry {
    q1: Q,
    q2: Q,
    r: Vec3,
    r_mag: f64,
    r_mag_inv: f64,
    rhat: Vec3,
    r0: Vec3,
    r0_mag: f64,
}

impl Geometry {
    fn new(b: &PairBodies, state: &BpmState) -> Self {
        let (x1, x2) = (b.position[0], b.position[1]);
        let r0_mag = state.reference_distance;
        let h = state.r0_hat;
        let r = x1 - x2;
        let r_mag = dot(r, r).sqrt();
        let r_mag_inv = 1.0 / r_mag;
        Geometry {
            q1: wijk(&b.orientation[0]),
            q2: wijk(&b.orientation[1]),
            r,
            r_mag,
            r_mag_inv,
            rhat: Vec3::new(r_mag_inv * r[0], r_mag_inv * r[1], r_mag_inv * r[2]),
            r0: Vec3::new(h[0] * r0_mag, h[1] * r0_mag, h[2] * r0_mag),
            r0_mag,
        }
    }
}

impl LammpsBpmRotational {
    /// (translational, shear, rotational) stiffness, for time-step
    /// estimates: max(Kr, Ks), Ks and max(Kb, Kt).
    pub fn stiffness(&self) -> (f64, f64, f64) {
        (self.kr.max(self.ks), self.ks, self.kb.max(self.kt))
    }

    /// Strain energy of the bond in its current geometry, J:
    /// Fr^2/2Kr + |Fs|^2/2Ks + Tt^2/2Kt + |Tb|^2/2Kb (Fs with the
    /// bending-induced shear). Needs `kin.bodies`.
    pub fn strain_energy(&self, kin: &PairKinematics, state: &BpmState) -> f64 {
        let Some(e) = self.current(kin, state) else { return 0.0 };
        let half = |f: f64, k: f64| if k > 0.0 { 0.5 * f * f / k } else { 0.0 };
        half(e.fr, self.kr) + half(e.fs_mag, self.ks) + half(e.tt_mag, self.kt) + half(e.tb_mag, self.kb)
    }

    /// The elastic terms in the current geometry (None before the
    /// reference is stored or without the bodies).
    fn current(&self, kin: &PairKinematics, state: &BpmState) -> Option<Elastic> {
        let b = kin.bodies?;
        if state.r0_hat == Vec3::zeros() {
            return None;
        }
        let g = Geometry::new(b, state);
        Some(self.elastic(g.q1, g.q2, g.r, g.r_mag, g.r_mag_inv, g.r0, g.r0_mag))
    }

    /// `elastic_forces`, with LAMMPS's arguments.
    #[allow(clippy::too_many_arguments)]
    fn elastic(&self, q1: Q, q2: Q, r: Vec3, r_mag: f64, r_mag_inv: f64, r0: Vec3, r0_mag: f64) -> Elastic {
        let (mut kr, mut ks) = (self.kr, self.ks);
        let (kt, kb) = (self.kt, self.kb);
        let r0_mag_inv = 1.0 / r0_mag;
        if self.normalize {
            kr *= r0_mag_inv;
            ks *= r0_mag_inv;
        }
        let q2inv = conj(q2);
        let rb = rot(q2inv, r);
        let fr = kr * (r_mag - r0_mag);
        let mut f_rot = Vec3::new(fr * r_mag_inv * rb[0], fr * r_mag_inv * rb[1], fr * r_mag_inv * rb[2]);
        let c = dot(r0, rb) * r_mag_inv * r0_mag_inv;
        let gamma = acos_limit(c);
        let s = norm3(cross(rb, cross(rb, r0)));
        let mut fs = Vec3::new(
            ks * r_mag * gamma * s[0],
            ks * r_mag * gamma * s[1],
            ks * r_mag * gamma * s[2],
        );
        let t = norm3(cross(r0, rb));
        let mut ts = Vec3::new(
            0.5 * r_mag * ks * r_mag * gamma * t[0],
            0.5 * r_mag * ks * r_mag * gamma * t[1],
            0.5 * r_mag * ks * r_mag * gamma * t[2],
        );
        // mq: the quaternion that turns z onto rb (Wang & Mora 2009)
        let mut temp = r_mag + rb[2];
        if temp < 0.0 {
            temp = 0.0;
        }
        let mut mq: Q = [SQRT2 * 0.5 * (temp * r_mag_inv).sqrt(), 0.0, 0.0, 0.0];
        temp = (rb[0] * rb[0] + rb[1] * rb[1]).sqrt();
        if temp != 0.0 {
            let mut m1 = -SQRT2 * 0.5 / temp;
            temp = r_mag - rb[2];
            if temp < 0.0 {
                temp = 0.0;
            }
            m1 *= (temp * r_mag_inv).sqrt();
            let m2 = -m1;
            mq[1] = m1 * rb[1];
            mq[2] = m2 * rb[0];
        }
        let qp21 = qq(q2inv, q1);
        let q21 = qq(qq(conj(mq), qp21), mq);
        temp = (q21[0] * q21[0] + q21[3] * q21[3]).sqrt();
        let mut psi = if temp != 0.0 {
            2.0 * acos_limit(q21[0] / temp)
        } else {
            0.0
        };
        if q21[3] < 0.0 {
            psi = -psi;
        }
        if q21[3] == 0.0 {
            psi = 0.0;
        }
        let c = q21[0] * q21[0] - q21[1] * q21[1] - q21[2] * q21[2] + q21[3] * q21[3];
        let theta = acos_limit(c);
        let mag_out = q21[0] * q21[0] + q21[3] * q21[3];
        let mag_in = q21[1] * q21[1] + q21[2] * q21[2];
        let (cos_phi, sin_phi) = if mag_in == 0.0 {
            (0.0, 0.0)
        } else if mag_out == 0.0 {
            (q21[2] / mag_in.sqrt(), -q21[1] / mag_in.sqrt())
        } else {
            let c = q21[1] * q21[3] + q21[0] * q21[2];
            let s = q21[2] * q21[3] - q21[0] * q21[1];
            (c / (mag_out * mag_in).sqrt(), s / (mag_out * mag_in).sqrt())
        };
        let tbp = Vec3::new(-kb * theta * sin_phi, kb * theta * cos_phi, 0.0);
        let ttp = Vec3::new(0.0, 0.0, kt * psi);
        let fsp = Vec3::new(
            -0.5 * ks * r_mag * theta * cos_phi,
            -0.5 * ks * r_mag * theta * sin_phi,
            0.0,
        );
        let tsp = Vec3::new(
            0.25 * ks * r_mag * r_mag * theta * sin_phi,
            -0.25 * ks * r_mag * r_mag * theta * cos_phi,
            0.0,
        );
        fs += rot(mq, fsp);
        ts += rot(mq, tsp);
        let tb = rot(mq, tbp);
        let tt = rot(mq, ttp);
        f_rot += fs;
        let f12 = rot(q2, f_rot);
        let moment = rot(q2, tt + tb);
        let t12 = rot(q2, ts + tt + tb);
        let t21 = rot(q2, ts - tt - tb);
        let breakage = fr / self.fcr + length(fs) / self.fcs + length(tb) / self.tcb + length(tt) / self.tct;
        Elastic {
            breakage: breakage.max(0.0),
            fr,
            fs_mag: length(fs),
            tb_mag: length(tb),
            tt_mag: length(tt),
            f12,
            moment,
            t12,
            t21,
        }
    }

    /// `damping_forces`: added to the force on 2 and the pure moment on 2.
    fn damping(&self, b: &PairBodies, rhat: Vec3, r: Vec3, f12: &mut Vec3, moment: &mut Vec3, torques: &mut [Vec3; 2]) {
        let [gn, gs, gr, gt] = self.damping;
        if gn == 0.0 && gs == 0.0 && gr == 0.0 && gt == 0.0 {
            return;
        }
        let (v1, v2) = (b.velocity[0], b.velocity[1]);
        let (w1, w2) = (b.angular_velocity[0], b.angular_velocity[1]);
        let vn1 = rhat * dot(v1, rhat);
        let vn2 = rhat * dot(v2, rhat);
        *f12 += (vn1 - vn2) * gn;
        let vt1 = v1 - vn1;
        let vt2 = v2 - vn2;
        let tmp = (vt2 - vt1) * 0.5;
        let s1 = cross(w1, r) * -0.5 - tmp;
        let s2 = cross(w2, r) * 0.5 + tmp;
        // The sliding force's torque 0.5 r x d on both is that of d at the
        // middle of the centre line (the engine's lever arms).
        let d = (s1 - s2) * gs;
        *f12 += d;
        let td = cross(r, d) * 0.5;
        torques[1] += td;
        torques[0] += td;
        let vroll = cross(w1, rhat) - cross(w2, rhat);
        let td = cross(r, vroll) * (0.5 * gr);
        *moment += td;
        torques[1] += td;
        torques[0] -= td;
        let wn1 = rhat * dot(w1, rhat);
        let wn2 = rhat * dot(w2, rhat);
        let td = (wn1 - wn2) * (0.5 * gt);
        *moment += td;
        torques[1] += td;
        torques[0] -= td;
    }

    fn force(&self, kin: &PairKinematics, state: &mut BpmState) -> Response {
        self.force_and_torques(kin, state).0
    }

    /// The force and pure moment on B, and LAMMPS's own torques on A and B
    /// (`[t21, t12]`, what `compute` adds to atoms 1 and 2; none in the step
    /// of a break). The engine applies these torques
    /// (the bond group's raw-body loop) rather than the lever arm of
    /// the force at the midpoint plus the pure moment: equal in exact
    /// arithmetic, but LAMMPS's shear torque comes from its own direction
    /// r0 x rb, which where the shear angle is round-off (every bond at the
    /// first step: acos(1 - ulp)) is noise with a component along the bond
    /// that no lever arm has.
    pub fn force_and_torques(&self, kin: &PairKinematics, state: &mut BpmState) -> (Response, Option<[Vec3; 2]>) {
        let Some(b) = kin.bodies else {
            panic!("lammps_bpm_rotational needs the bodies' states (Kinematics::RawBodies)");
        };
        if state.r0_hat == Vec3::zeros() {
            // store_data, at the first computation
            let d = b.position[0] - b.position[1];
            let rr = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let rinv = 1.0 / rr;
            state.reference_distance = rr;
            state.r0_hat = Vec3::new(d[0] * rinv, d[1] * rinv, d[2] * rinv);
        }
        let g = Geometry::new(b, state);
        let (r, rhat) = (g.r, g.rhat);
        let e = self.elastic(g.q1, g.q2, g.r, g.r_mag, g.r_mag_inv, g.r0, g.r0_mag);
        if self.breaks && e.breakage >= 1.0 {
            let terms = [
                (e.fr / self.fcr, FailureMode::Tension),
                (e.fs_mag / self.fcs, FailureMode::Shear),
                (e.tb_mag / self.tcb, FailureMode::Bending),
                (e.tt_mag / self.tct, FailureMode::Twisting),
            ];
            let mode = terms.iter().fold(terms[0], |m, t| if t.0 > m.0 { *t } else { m }).1;
            let f = Failure {
                mode,
                sigma: e.fr,
                tau: e.fs_mag,
                strength: e.breakage,
            };
            return (
                Response {
                    failure: Some(f),
                    ..Response::default()
                },
                None,
            );
        }
        let (mut f12, mut moment) = (e.f12, e.moment);
        let mut torques = [e.t21, e.t12];
        self.damping(b, rhat, r, &mut f12, &mut moment, &mut torques);
        if self.smooth {
            let mut sm = e.breakage * e.breakage;
            sm = 1.0 - sm * sm;
            let scale = |v: Vec3| Vec3::new(v[0] * sm, v[1] * sm, v[2] * sm);
            f12 = scale(f12);
            moment = scale(moment);
            torques = [scale(torques[0]), scale(torques[1])];
        }
        (super::liggghts_gran::response(kin, f12, moment), Some(torques))
    }
}

impl BondLaw for LammpsBpmRotational {
    type State = BpmState;
    const NAME: &'static str = "lammps_bpm_rotational";
    const HISTORY: &'static [&'static str] = &[
        "reference_distance: |r0|, m, stored at the first computation",
        "r0_hat: the unit lab-frame reference direction from B to A, stored with it (zero until then)",
    ];
    const KINEMATICS: Kinematics = Kinematics::RawBodies;

    fn new_state(&self, distance: f64, _tensile: f64, _shear: f64) -> BpmState {
        BpmState {
            reference_distance: distance,
            r0_hat: Vec3::zeros(),
        }
    }

    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut BpmState) -> Response {
        self.force(kin, state)
    }

    #[inline(never)]
    fn apply_with_torques(
        &self,
        kin: &PairKinematics,
        _yade: &YadeGeometry,
        state: &mut BpmState,
    ) -> (Response, Option<[Vec3; 2]>) {
        self.force_and_torques(kin, state)
    }

    fn report(&self, kin: &PairKinematics, state: &BpmState) -> Response {
        let mut copy = *state;
        let r = self.force(kin, &mut copy);
        Response { failure: None, ..r }
    }

    fn stiffness(&self, _kin: &PairKinematics, _state: &BpmState, intact: bool) -> (f64, f64, f64) {
        if intact {
            LammpsBpmRotational::stiffness(self)
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &BpmState, intact: bool) -> f64 {
        if intact {
            LammpsBpmRotational::strain_energy(self, kin, state)
        } else {
            0.0
        }
    }

    /// No force history: the forces are recomputed from the geometry.
    fn stored(&self, _state: &BpmState) -> StoredForces {
        StoredForces::default()
    }

    fn overlays_contact(&self) -> bool {
        self.overlay_pair
    }
}
