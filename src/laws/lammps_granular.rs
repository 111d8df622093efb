//! LAMMPS's `pair_style granular` (22 Jul 2025) as the cross-check cases use
//! it, mirrored operation by operation from `GranularModel::calculate_forces`
//! and its sub-models (`docs/peers/lammps.md` section 5;
//! `scripts/peers/lammps/ref_gran.py` is the Python mirror that agrees with
//! the LAMMPS binary to the bit).
//!
//! As in LAMMPS's GRANULAR package the law is a set of sub-models, each a
//! type here: [`Normal`] (hooke, hertz, hertz/material), [`Damping`]
//! (velocity, mass_velocity, viscoelastic, tsuji, coeff_restitution),
//! [`Tangential`] (linear_nohistory, linear_history, mindlin), [`Rolling`]
//! (sds) and [`Twisting`] (marshall, sds). The history each keeps is one
//! field of [`LammpsGranularState`]: `tangential` (3 values, linear_history and
//! mindlin), `rolling` (3, sds) and `twisting` (1, marshall and sds).
//!
//! LAMMPS's atom i is body A (the smaller id), j is B; LAMMPS's normal
//! points from B to A (bondlab's from A to B), and its histories are those
//! of A relative to B. The law reads the raw body states
//! ([`PairKinematics::bodies`]) and computes in LAMMPS's order, so that it
//! reproduces LAMMPS to the last bit or nearly; it returns the force on B
//! and the rolling and twisting torques on B, and LAMMPS's own torques on
//! both atoms (`torquesi`, `torquesj`: the tangential force's with the arms
//! R - delta/2, plus rolling and twisting), which the engine applies in
//! place of the lever arms of the force at bondlab's contact point.
//!
//! `kin.advance` is LAMMPS's `history_update`: false at set-up, where the
//! increments are not added and the history is not rotated, but the
//! Coulomb resets of the tangential and twisting models still write it.

use super::{ContactLaw, Kinematics, Response};
use crate::Vec3;
use crate::geometry::YadeGeometry;
use crate::geometry::{PairBodies, PairKinematics};
use serde::{Deserialize, Serialize};

const EPS: f64 = 1e-10;
const TWOTHIRDS: f64 = 2.0 / 3.0;
const FOURTHIRDS: f64 = 4.0 / 3.0;

/// The normal sub-model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Normal {
    /// `hooke k`: F = k delta.
    Hooke {
        /// k, N/m.
        stiffness: f64,
    },
    /// `hertz k`: F = k a delta.
    Hertz {
        /// k, N/m^2.
        stiffness: f64,
    },
    /// `hertz/material E nu`: F = (4/3 E*) a delta.
    HertzMaterial {
        /// Young's modulus E, Pa.
        young: f64,
        /// Poisson's ratio nu.
        poisson: f64,
    },
}

impl Normal {
    /// k of the model (4/3 E* for hertz/material, mixed as LAMMPS does for
    /// two particles of one material).
    pub fn stiffness(&self) -> f64 {
        match *self {
            Normal::Hooke { stiffness } | Normal::Hertz { stiffness } => stiffness,
            Normal::HertzMaterial { young, poisson } => FOURTHIRDS * mix_stiffness_e(young, poisson),
        }
    }
    /// The elastic normal force at overlap `delta` with contact radius `a`.
    #[inline]
    fn force(&self, k: f64, delta: f64, a: f64) -> f64 {
        match self {
            Normal::Hooke { .. } => k * delta,
            _ => k * a * delta,
        }
    }
}

/// E* of two particles of one material: 1/((1-nu^2)/E + (1-nu^2)/E).
pub fn mix_stiffness_e(young: f64, poisson: f64) -> f64 {
    let f1 = (1.0 - poisson * poisson) / young;
    let f2 = (1.0 - poisson * poisson) / young;
    1.0 / (f1 + f2)
}

/// G* of two particles of one material: 1/(2(2-nu)(1+nu)/E + ...).
pub fn mix_stiffness_g(young: f64, poisson: f64) -> f64 {
    let f1 = 2.0 * (2.0 - poisson) * (1.0 + poisson) / young;
    let f2 = 2.0 * (2.0 - poisson) * (1.0 + poisson) / young;
    1.0 / (f1 + f2)
}

/// The damping sub-model: the damping prefactor eta (the normal damping
/// force is -eta v_n).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damping {
    /// eta = d.
    Velocity,
    /// eta = d m*.
    MassVelocity,
    /// eta = d m* a (LAMMPS's default).
    Viscoelastic,
    /// eta = d' sqrt(m* F_n / delta), d' from the coefficient of restitution
    /// by Marshall's polynomial (no sqrt(2) in this release).
    Tsuji,
    /// eta = d' sqrt(m* F_n / delta), d' from ln(e).
    CoeffRestitution,
}

/// MathSpecial::powint (binary exponentiation).
fn powint(x: f64, n: i32) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let mut nn = n.unsigned_abs();
    let mut ww = x;
    let mut yy = 1.0;
    while nn != 0 {
        if nn & 1 == 1 {
            yy *= ww;
        }
        nn >>= 1;
        ww *= ww;
    }
    if n > 0 { yy } else { 1.0 / yy }
}

impl Damping {
    /// The coefficient LAMMPS derives once from the given one (`damp` of
    /// the normal model): itself, or the tsuji / coeff_restitution value.
    pub fn coefficient(&self, given: f64, normal: &Normal) -> f64 {
        let cor = given;
        match self {
            Damping::Tsuji => {
                let mut d = 1.2728 - 4.2783 * cor + 11.087 * (cor * cor);
                d += -22.348 * (cor * cor * cor) + 27.467 * powint(cor, 4);
                d += -18.022 * powint(cor, 5) + 4.8218 * powint(cor, 6);
                d
            }
            Damping::CoeffRestitution => {
                let lc = cor.ln();
                let pi = std::f64::consts::PI;
                if matches!(normal, Normal::Hooke { .. }) {
                    -2.0 * lc / (pi * pi + lc * lc).sqrt()
                } else {
                    let d = -1.224_744_871_391_589 * 1.825_741_858_350_553_8 * lc;
                    d / (pi * pi + lc * lc).sqrt()
                }
            }
            _ => given,
        }
    }
}

/// The history of `pair_style granular`, one field per sub-model that keeps one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LammpsGranularState {
    /// linear_history/mindlin's history xi of A relative to B, m.
    pub tangential: Vec3,
    /// sds's rolling history, m.
    pub rolling: Vec3,
    /// marshall/sds's twisting angle, rad.
    pub twisting: f64,
}

/// The tangential sub-model. The friction limit is mu |F_n + F_damp|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tangential {
    /// `linear_nohistory xt mu`: a capped viscous force.
    LinearNohistory,
    /// `linear_history k xt mu`: a spring on the history (3 values).
    LinearHistory,
    /// `mindlin k xt mu`: the spring k a (k = 8 G* for `NULL`).
    Mindlin,
}

/// The rolling sub-model `sds k_r gamma_r mu_r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sds {
    /// Stiffness, N/m (rolling) or N m/rad (twisting).
    pub stiffness: f64,
    /// Damping.
    pub damping: f64,
    /// Friction coefficient (rolling: mu_r; twisting: the torque limit per
    /// unit normal force, m).
    pub friction: f64,
}

/// The twisting sub-model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Twisting {
    /// None.
    None,
    /// `marshall`: k = k_t a^2/2, gamma = damp_t a^2/2, mu = 2/3 mu_t a from
    /// the tangential model.
    Marshall,
    /// `sds k gamma mu`.
    Sds(Sds),
}

/// `pair_style granular`'s `pair_coeff` for one pair of types.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsGranular {
    /// Normal model.
    pub normal: Normal,
    /// Damping model.
    pub damping: Damping,
    /// The damping coefficient as LAMMPS uses it (after the tsuji or
    /// coeff_restitution conversion: [`Damping::coefficient`]).
    pub damping_coefficient: f64,
    /// Tangential model.
    pub tangential: Tangential,
    /// Tangential stiffness k_t as LAMMPS stores it (N/m for
    /// linear_history; for mindlin, k with F = k a xi, 8 G* for `NULL`; 0
    /// for linear_nohistory).
    pub tangential_stiffness: f64,
    /// xt: the tangential damping is xt eta.
    pub tangential_damping: f64,
    /// Friction coefficient mu.
    pub friction: f64,
    /// Rolling model, if any.
    pub rolling: Option<Sds>,
    /// Twisting model.
    pub twisting: Twisting,
    /// `limit_damping`: F_n + F_damp is not allowed below 0.
    pub limit_damping: bool,
}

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

fn length(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `v * s` component by component (as LAMMPS's `scale3`).
fn scale(s: f64, v: Vec3) -> Vec3 {
    Vec3::new(s * v[0], s * v[1], s * v[2])
}

/// GranSubMod::rotate_rescale_vec: project on the plane normal to `n` and
/// rescale to the old length.
fn rotate_rescale(v: Vec3, n: Vec3) -> Vec3 {
    let rsht = dot(v, n);
    let shrmag = length(v);
    let p = Vec3::new(v[0] - rsht * n[0], v[1] - rsht * n[1], v[2] - rsht * n[2]);
    let prjmag = length(p);
    let s = if prjmag > 0.0 { shrmag / prjmag } else { 0.0 };
    Vec3::new(p[0] * s, p[1] * s, p[2] * s)
}

/// What the law produces in LAMMPS's terms: the force on i and the torques
/// on i and j, plus the pure (rolling + twisting) torque on j.
struct Forces {
    force_on_i: Vec3,
    moment_on_j: Vec3,
    /// LAMMPS's torques on i and j (`torquesi`, `torquesj`).
    torques: [Vec3; 2],
}

impl LammpsGranular {
    /// (k_n, k_t) at the pair's current overlap, N/m, for time-step
    /// estimates: k or k a for the normal, k_t or k_t a for the tangential.
    pub fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        let r_star = kin.radius_a * kin.radius_b / (kin.radius_a + kin.radius_b);
        let a = (kin.overlap.max(0.0) * r_star).sqrt();
        let k = self.normal.stiffness();
        let kn = match self.normal {
            Normal::Hooke { .. } => k,
            _ => k * a,
        };
        let kt = match self.tangential {
            Tangential::Mindlin => self.tangential_stiffness * a,
            _ => self.tangential_stiffness,
        };
        (kn, kt)
    }

    /// Strain energy of the normal and tangential springs, J.
    pub fn strain_energy(&self, kin: &PairKinematics, state: &LammpsGranularState) -> f64 {
        if !kin.touching() {
            return 0.0;
        }
        let (kn, kt) = self.stiffness(kin);
        let d = kin.overlap;
        let normal = match self.normal {
            Normal::Hooke { .. } => 0.5 * kn * d * d,
            _ => 0.4 * kn * d * d,
        };
        normal + 0.5 * kt * state.tangential.norm_squared()
    }

    /// GranularModel::calculate_forces for the pair, with i = A, j = B.
    /// None when the pair does not touch (the history is then zeroed).
    fn compute(&self, kin: &PairKinematics, b: &PairBodies, h: &mut LammpsGranularState) -> Option<Forces> {
        let history_update = kin.advance;
        let dt = kin.dt;
        let (xi, xj) = (b.position[0], b.position[1]);
        let (vi, vj) = (b.velocity[0], b.velocity[1]);
        let (wi, wj) = (b.angular_velocity[0], b.angular_velocity[1]);
        let (radi, radj) = (kin.radius_a, kin.radius_b);
        let meff = if kin.mass_a.is_finite() {
            kin.mass_a * kin.mass_b / (kin.mass_a + kin.mass_b)
        } else {
            kin.mass_b
        };
        // check_contact
        let dx = xi - xj;
        let rsq = dot(dx, dx);
        let radsum = radi + radj;
        let reff = radi * radj / radsum;
        // LAMMPS's test is `rsq < radsum^2` (a NaN is apart).
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let apart = !(rsq < radsum * radsum);
        if apart {
            *h = LammpsGranularState::default();
            return None;
        }
        // calculate_forces
        let r = rsq.sqrt();
        let rinv = 1.0 / r;
        let delta = radsum - r;
        let d_r = delta * reff;
        let vr = vi - vj;
        let nx = scale(rinv, dx);
        let vnnr = dot(vr, nx);
        let vn = scale(vnnr, nx);
        let vt = vr - vn;
        let wr = Vec3::new(
            radi * wi[0] + radj * wj[0],
            radi * wi[1] + radj * wj[1],
            radi * wi[2] + radj * wj[2],
        );
        let vtr = vt - cross(wr, nx);
        let vrel = length(vtr);
        let a = d_r.sqrt();
        // normal
        let kn = self.normal.stiffness();
        let fnormal = self.normal.force(kn, delta, a);
        // damping
        let dd = self.damping_coefficient;
        let pref = match self.damping {
            Damping::Viscoelastic => dd * meff * a,
            Damping::Velocity => dd,
            Damping::MassVelocity => dd * meff,
            Damping::Tsuji | Damping::CoeffRestitution => {
                let s1 = if delta > 0.0 {
                    (meff * fnormal / delta).max(0.0)
                } else {
                    0.0
                };
                dd * s1.sqrt()
            }
        };
        let fdamp = -pref * vnnr;
        let mut fntot = fnormal + fdamp;
        if self.limit_damping && fntot < 0.0 {
            fntot = 0.0;
        }
        let fncrit = fntot.abs();
        // tangential
        let damp_t = self.tangential_damping * pref;
        let fscrit = fncrit * self.friction;
        let fs = match self.tangential {
            Tangential::LinearNohistory => {
                let fsmag = damp_t * vrel;
                let ft = if vrel != 0.0 { fscrit.min(fsmag) / vrel } else { 0.0 };
                scale(-ft, vtr)
            }
            Tangential::LinearHistory | Tangential::Mindlin => {
                let k = match self.tangential {
                    Tangential::Mindlin => self.tangential_stiffness * a,
                    _ => self.tangential_stiffness,
                };
                let mut hist = h.tangential;
                if history_update {
                    let rsht = dot(hist, nx);
                    if rsht.abs() * k > EPS * fscrit {
                        hist = rotate_rescale(hist, nx);
                    }
                    hist = Vec3::new(hist[0] + dt * vtr[0], hist[1] + dt * vtr[1], hist[2] + dt * vtr[2]);
                }
                let mut fs = scale(-k, hist) + scale(-damp_t, vtr);
                let magfs = length(fs);
                if magfs > fscrit {
                    if length(hist) != 0.0 {
                        // 22 Jul 2025: 1/|fs| first, the history from the scaled force
                        let magfs_inv = 1.0 / magfs;
                        let sc = fscrit * magfs_inv;
                        hist = scale(sc, fs) + scale(damp_t, vtr);
                        let m1k = -1.0 / k;
                        hist = Vec3::new(hist[0] * m1k, hist[1] * m1k, hist[2] * m1k);
                        fs = Vec3::new(fs[0] * sc, fs[1] * sc, fs[2] * sc);
                    } else {
                        fs = Vec3::zeros();
                    }
                }
                h.tangential = hist;
                fs
            }
        };
        let forces = scale(fntot, nx) + fs;
        // torquesi = -(n x fs) (Ri - delta/2), torquesj the same with Rj: no
        // torque from the normal force at all, where a lever arm crossed with
        // the whole force leaves round-off
        let c = cross(nx, fs);
        let t = Vec3::new(-c[0], -c[1], -c[2]);
        let (di, dj) = (radi - 0.5 * delta, radj - 0.5 * delta);
        let mut torques = [
            Vec3::new(t[0] * di, t[1] * di, t[2] * di),
            Vec3::new(t[0] * dj, t[1] * dj, t[2] * dj),
        ];
        let mut moment_on_j = Vec3::zeros();
        let relrot = wi - wj;
        if let Some(roll) = self.rolling {
            let (kr, gr, mur) = (roll.stiffness, roll.damping, roll.friction);
            let vrl = Vec3::new(
                reff * (relrot[1] * nx[2] - relrot[2] * nx[1]),
                reff * (relrot[2] * nx[0] - relrot[0] * nx[2]),
                reff * (relrot[0] * nx[1] - relrot[1] * nx[0]),
            );
            let frcrit = mur * fncrit;
            let mut ht = h.rolling;
            if history_update {
                let rd = dot(ht, nx);
                if rd.abs() * kr > EPS * frcrit {
                    ht = rotate_rescale(ht, nx);
                }
                ht = Vec3::new(ht[0] + dt * vrl[0], ht[1] + dt * vrl[1], ht[2] + dt * vrl[2]);
            }
            let mut fr = Vec3::new(
                -kr * ht[0] + -gr * vrl[0],
                -kr * ht[1] + -gr * vrl[1],
                -kr * ht[2] + -gr * vrl[2],
            );
            let magfr = length(fr);
            if magfr > frcrit {
                if length(ht) != 0.0 {
                    let k_inv = 1.0 / kr;
                    let magfr_inv = 1.0 / magfr;
                    let s = -frcrit * k_inv * magfr_inv;
                    ht = scale(s, fr) + scale(-gr * k_inv, vrl);
                    let s3 = frcrit * magfr_inv;
                    fr = Vec3::new(fr[0] * s3, fr[1] * s3, fr[2] * s3);
                } else {
                    fr = Vec3::zeros();
                }
            }
            if history_update {
                h.rolling = ht;
            }
            let c = cross(nx, fr);
            let torroll = Vec3::new(c[0] * reff, c[1] * reff, c[2] * reff);
            moment_on_j -= torroll;
            torques[0] += torroll;
            torques[1] -= torroll;
        }
        let core = match self.twisting {
            Twisting::None => None,
            Twisting::Marshall => Some((
                0.5 * self.tangential_stiffness * a * a,
                0.5 * damp_t * a * a,
                TWOTHIRDS * self.friction * a,
            )),
            Twisting::Sds(s) => Some((s.stiffness, s.damping, s.friction)),
        };
        if let Some((k, damp, mu)) = core {
            let magtwist = dot(relrot, nx);
            if history_update {
                h.twisting += magtwist * dt;
            }
            let mut mt = -k * h.twisting - damp * magtwist;
            let sign = if magtwist > 0.0 {
                1.0
            } else if magtwist < 0.0 {
                -1.0
            } else {
                0.0
            };
            let mtcrit = mu * fncrit;
            if mt.abs() > mtcrit {
                h.twisting = (mtcrit * sign - damp * magtwist) / k;
                mt = -mtcrit * sign;
            }
            let tortwist = scale(mt, nx);
            moment_on_j -= tortwist;
            torques[0] += tortwist;
            torques[1] -= tortwist;
        }
        Some(Forces {
            force_on_i: forces,
            moment_on_j,
            torques,
        })
    }

    fn force(&self, kin: &PairKinematics, state: &mut LammpsGranularState) -> Response {
        self.force_and_torques(kin, state).0
    }

    /// The force and pure moment on B, and LAMMPS's own torques on A and B
    /// (`torquesi`, `torquesj`; none when apart). The engine applies these
    /// rather than the lever arms of the force at the contact point: equal
    /// in exact arithmetic, but LAMMPS's have no part from the normal force,
    /// which a lever arm along bondlab's normal crossed with a force along
    /// LAMMPS's leaves as round-off (an ulp of the normal's direction).
    pub fn force_and_torques(
        &self,
        kin: &PairKinematics,
        state: &mut LammpsGranularState,
    ) -> (Response, Option<[Vec3; 2]>) {
        let Some(bodies) = kin.bodies else {
            panic!("lammps_granular needs the bodies' states (Kinematics::RawBodies)");
        };
        match self.compute(kin, bodies, state) {
            None => (Response::default(), None),
            Some(f) => (
                super::liggghts_gran::response(kin, -f.force_on_i, f.moment_on_j),
                Some(f.torques),
            ),
        }
    }
}

impl ContactLaw for LammpsGranular {
    type State = LammpsGranularState;
    const KINEMATICS: Kinematics = Kinematics::RawBodies;
    const READS_VELOCITY: bool = true;
    const NAME: &'static str = "lammps_granular";
    const HISTORY: &'static [&'static str] = &[
        "tangential: linear_history/mindlin's history xi of A relative to B, m (LAMMPS's, i = A)",
        "rolling: sds's rolling history, m",
        "twisting: marshall/sds's twisting angle, rad",
    ];

    #[inline(never)]
    fn apply(&self, kin: &PairKinematics, _yade: &YadeGeometry, state: &mut LammpsGranularState) -> Response {
        self.force(kin, state)
    }

    #[inline(never)]
    fn apply_with_torques(
        &self,
        kin: &PairKinematics,
        _yade: &YadeGeometry,
        state: &mut LammpsGranularState,
    ) -> (Response, Option<[Vec3; 2]>) {
        self.force_and_torques(kin, state)
    }

    /// The force at the velocities in `kin`, the history untouched. The
    /// engine records damped laws from the loads of the last step instead.
    fn report(&self, kin: &PairKinematics, state: &LammpsGranularState) -> Response {
        let mut copy = *state;
        let mut k = *kin;
        k.advance = false;
        self.force(&k, &mut copy)
    }

    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        LammpsGranular::stiffness(self, kin)
    }

    fn strain_energy(&self, kin: &PairKinematics, state: &LammpsGranularState) -> f64 {
        LammpsGranular::strain_energy(self, kin, state)
    }
}
