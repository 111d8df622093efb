//! What LAMMPS's classic granular pair styles (22 Jul 2025) share:
//! `gran/hooke` ([`super::lammps_gran_hooke`]), `gran/hooke/history`
//! ([`super::lammps_gran_hooke_history`]) and `gran/hertz/history`
//! ([`super::lammps_gran_hertz_history`]). Each style is its own
//! `compute()` in LAMMPS (`pair_gran_hooke.cpp`,
//! `pair_gran_hooke_history.cpp`, `pair_gran_hertz_history.cpp`), copies of
//! one another up to the normal force, the tangential force and the history;
//! what they have in common is here, in LAMMPS's order of operations
//! (`docs/peers/lammps.md` section 6):
//!
//! - the pair style's arguments as `settings()` resolves them
//!   ([`ClassicArgs`]: `kt = NULL` is 2/7 kn, `gamma_t = NULL` is
//!   gamma_n / 2, `dampflag = 0` zeroes gamma_t; `limit_damping`);
//! - the kinematics of the pair from the raw body states ([`Pair`]: the
//!   unnormalised `del = x_i - x_j`, the tangential relative velocity at the
//!   contact `vtr` with the full radii, the effective mass);
//! - the shear history's update ([`ShearHistory`]: the increment, then the
//!   projection on the tangent plane without rescaling, the Coulomb rescale);
//! - the forces and torques as LAMMPS sums them ([`Pair::response`]: the
//!   torque arms are the full radii, so the two torques are not a pure
//!   moment plus lever arms, and the law hands them to the engine).
//!
//! LAMMPS's atom i is body A (the smaller id), j is B.

use super::Response;
use crate::Vec3;
use crate::geometry::PairKinematics;
use serde::{Deserialize, Serialize};

/// The arguments of `pair_style gran/... kn kt gamma_n gamma_t xmu dampflag
/// [limit_damping]` as LAMMPS's `settings()` resolves them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassicArgs {
    /// kn: N/m for the hooke styles; N/m^2 for hertz/history (F = kn
    /// sqrt(delta R*) delta; LAMMPS divides by nktv2p, 1 in si units).
    pub kn: f64,
    /// kt, in kn's units (2/7 kn for `NULL`).
    pub kt: f64,
    /// gamma_n, 1/s (the normal damping force is m* gamma_n v_n).
    pub gamma_n: f64,
    /// gamma_t, 1/s (gamma_n / 2 for `NULL`; 0 when `dampflag` is 0).
    pub gamma_t: f64,
    /// xmu: the Coulomb friction coefficient.
    pub xmu: f64,
    /// `dampflag`: whether the tangential damping is on.
    pub dampflag: bool,
    /// `limit_damping`: a normal force made tensile by the damping is 0.
    pub limit_damping: bool,
}

impl ClassicArgs {
    /// `settings()`: kt, gamma_t from their `NULL` (`None`) defaults and
    /// `dampflag`, in LAMMPS's arithmetic.
    pub fn new(
        kn: f64,
        kt: Option<f64>,
        gamma_n: f64,
        gamma_t: Option<f64>,
        xmu: f64,
        dampflag: bool,
        limit_damping: bool,
    ) -> Self {
        let kt = kt.unwrap_or(kn * 2.0 / 7.0);
        let gamma_t = if dampflag {
            gamma_t.unwrap_or(0.5 * gamma_n)
        } else {
            0.0
        };
        Self {
            kn,
            kt,
            gamma_n,
            gamma_t,
            xmu,
            dampflag,
            limit_damping,
        }
    }
}

/// The shear history of `gran/hooke/history` and `gran/hertz/history`: the
/// accumulated tangential displacement of A relative to B, m, LAMMPS's
/// `shear[3]` (i = A). Zeroed whenever the pair does not touch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShearHistory {
    /// The shear displacement of A relative to B, m, global components.
    pub shear: Vec3,
}

/// A touching pair as the classic styles see it (i = A, j = B).
pub(crate) struct Pair {
    /// `del = x_i - x_j`, m (not normalised).
    pub del: Vec3,
    /// |del|, m.
    pub r: f64,
    /// 1 / r.
    pub rinv: f64,
    /// 1 / r^2.
    pub rsqinv: f64,
    /// R_i, m.
    pub radi: f64,
    /// R_j, m.
    pub radj: f64,
    /// R_i + R_j, m.
    pub radsum: f64,
    /// `vnnr = (v_i - v_j) . del`, m^2/s.
    pub vnnr: f64,
    /// The tangential relative velocity at the contact, m/s.
    pub vtr: Vec3,
    /// |vtr|, m/s.
    pub vrel: f64,
    /// The effective mass m_i m_j / (m_i + m_j), kg.
    pub meff: f64,
}

/// The pair's kinematics from the raw body states, in LAMMPS's order; None
/// when `rsq >= radsum^2` (apart).
#[inline]
pub(crate) fn pair(kin: &PairKinematics) -> Option<Pair> {
    let Some(b) = kin.bodies else {
        panic!("the LAMMPS classic styles need the bodies' states (Kinematics::RawBodies)");
    };
    let (xi, xj) = (b.position[0], b.position[1]);
    let (vi, vj) = (b.velocity[0], b.velocity[1]);
    let (wi, wj) = (b.angular_velocity[0], b.angular_velocity[1]);
    let (delx, dely, delz) = (xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]);
    let rsq = delx * delx + dely * dely + delz * delz;
    let (radi, radj) = (kin.radius_a, kin.radius_b);
    let radsum = radi + radj;
    if rsq >= radsum * radsum {
        return None;
    }
    let r = rsq.sqrt();
    let rinv = 1.0 / r;
    let rsqinv = 1.0 / rsq;
    let (vr1, vr2, vr3) = (vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]);
    let vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
    let (vn1, vn2, vn3) = (delx * vnnr * rsqinv, dely * vnnr * rsqinv, delz * vnnr * rsqinv);
    let (vt1, vt2, vt3) = (vr1 - vn1, vr2 - vn2, vr3 - vn3);
    let wr1 = (radi * wi[0] + radj * wj[0]) * rinv;
    let wr2 = (radi * wi[1] + radj * wj[1]) * rinv;
    let wr3 = (radi * wi[2] + radj * wj[2]) * rinv;
    // Walls are refused by the scene builder, so both masses are finite;
    // LAMMPS's frozen-atom rule (meff = the other mass) has no bondlab
    // counterpart between particles.
    let (mi, mj) = (kin.mass_a, kin.mass_b);
    let meff = mi * mj / (mi + mj);
    let vtr = Vec3::new(
        vt1 - (delz * wr2 - dely * wr3),
        vt2 - (delx * wr3 - delz * wr1),
        vt3 - (dely * wr1 - delx * wr2),
    );
    let vrel = (vtr[0] * vtr[0] + vtr[1] * vtr[1] + vtr[2] * vtr[2]).sqrt();
    Some(Pair {
        del: Vec3::new(delx, dely, delz),
        r,
        rinv,
        rsqinv,
        radi,
        radj,
        radsum,
        vnnr,
        vtr,
        vrel,
        meff,
    })
}

impl Pair {
    /// `ccel`, the normal force over r (N/m) of the hooke styles:
    /// kn (radsum - r) / r - meff gamma_n vnnr / r^2. The caller applies
    /// `limit_damping` (after the hertz factor, for hertz/history).
    #[inline]
    pub fn hooke_ccel(&self, a: &ClassicArgs) -> f64 {
        let damp = self.meff * a.gamma_n * self.vnnr * self.rsqinv;
        a.kn * (self.radsum - self.r) * self.rinv - damp
    }

    /// `ccel = 0` when `limit_damping` and it is tensile.
    #[inline]
    pub fn limited(ccel: f64, a: &ClassicArgs) -> f64 {
        if a.limit_damping && ccel < 0.0 { 0.0 } else { ccel }
    }

    /// The history styles' shear: increment (if `update`), projection on the
    /// tangent plane (if `update`, no rescaling), the tangential force
    /// `-scale (kt shear + meff gamma_t vtr)` (scale 1 for hooke, the hertz
    /// factor for hertz), and the Coulomb rescale of force and shear against
    /// `xmu |ccel r|` (written even at set-up). Returns the tangential force
    /// on i.
    #[inline]
    pub fn shear_force(
        &self,
        a: &ClassicArgs,
        ccel: f64,
        scale: Option<f64>,
        h: &mut ShearHistory,
        update: bool,
        dt: f64,
    ) -> Vec3 {
        let (delx, dely, delz) = (self.del[0], self.del[1], self.del[2]);
        let (vtr1, vtr2, vtr3) = (self.vtr[0], self.vtr[1], self.vtr[2]);
        let mut s = h.shear;
        if update {
            s[0] += vtr1 * dt;
            s[1] += vtr2 * dt;
            s[2] += vtr3 * dt;
        }
        let shrmag = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        let mut rsht = s[0] * delx + s[1] * dely + s[2] * delz;
        rsht *= self.rsqinv;
        if update {
            s[0] -= rsht * delx;
            s[1] -= rsht * dely;
            s[2] -= rsht * delz;
        }
        let (kt, meff, gammat) = (a.kt, self.meff, a.gamma_t);
        let mut fs = match scale {
            None => Vec3::new(
                -(kt * s[0] + meff * gammat * vtr1),
                -(kt * s[1] + meff * gammat * vtr2),
                -(kt * s[2] + meff * gammat * vtr3),
            ),
            Some(p) => Vec3::new(
                -p * (kt * s[0] + meff * gammat * vtr1),
                -p * (kt * s[1] + meff * gammat * vtr2),
                -p * (kt * s[2] + meff * gammat * vtr3),
            ),
        };
        let fsm = (fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2]).sqrt();
        let fn_ = a.xmu * (ccel * self.r).abs();
        if fsm > fn_ {
            if shrmag != 0.0 {
                for k in 0..3 {
                    let v = self.vtr[k];
                    s[k] = (fn_ / fsm) * (s[k] + meff * gammat * v / kt) - meff * gammat * v / kt;
                    fs[k] *= fn_ / fsm;
                }
            } else {
                fs = Vec3::zeros();
            }
        }
        h.shear = s;
        fs
    }

    /// The response with LAMMPS's sums: the force on i is `del ccel + fs`
    /// (j gets minus it), `tor = (del x fs) / r`, the torques `-R_i tor`
    /// on i and `-R_j tor` on j (the full radii). Returns the response on
    /// B (its pure moment the torque on B less its lever-arm part) and the
    /// torques on A and B.
    #[inline]
    pub fn response(&self, kin: &PairKinematics, ccel: f64, fs: Vec3) -> (Response, [Vec3; 2]) {
        let (delx, dely, delz) = (self.del[0], self.del[1], self.del[2]);
        let fi = Vec3::new(delx * ccel + fs[0], dely * ccel + fs[1], delz * ccel + fs[2]);
        let tor = Vec3::new(
            self.rinv * (dely * fs[2] - delz * fs[1]),
            self.rinv * (delz * fs[0] - delx * fs[2]),
            self.rinv * (delx * fs[1] - dely * fs[0]),
        );
        let torque_a = Vec3::new(
            0.0 - self.radi * tor[0],
            0.0 - self.radi * tor[1],
            0.0 - self.radi * tor[2],
        );
        let torque_b = Vec3::new(
            0.0 - self.radj * tor[0],
            0.0 - self.radj * tor[1],
            0.0 - self.radj * tor[2],
        );
        let force_on_b = -fi;
        let moment = torque_b - kin.branch_b.cross(&force_on_b);
        (
            super::liggghts_gran::response(kin, force_on_b, moment),
            [torque_a, torque_b],
        )
    }
}

/// Strain energy of a hooke normal spring and a tangential spring, J.
pub(crate) fn spring_energy(kn: f64, kt: f64, delta: f64, shear: Vec3) -> f64 {
    0.5 * kn * delta * delta + 0.5 * kt * shear.norm_squared()
}
