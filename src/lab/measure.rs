//! What is read off a test's curve: the peak, Young's modulus and Poisson's
//! ratio (tangents at 50% of the peak), and the Mohr-Coulomb envelope of a
//! triaxial series.

use super::CurvePoint;
use serde::{Deserialize, Serialize};

/// Least-squares slope and intercept of y against x (None with fewer than
/// two distinct x).
pub fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for i in 0..n {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
    }
    if sxx <= 0.0 || !sxx.is_finite() {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// The moduli read at 50% of the peak.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Moduli {
    /// Tangent Young's modulus: slope of stress against axial strain over the
    /// recorded points of the pre-peak branch between 40% and 60% of the
    /// peak stress, Pa.
    pub young_modulus: f64,
    /// Poisson's ratio: minus the slope of lateral against axial strain over
    /// the same points.
    pub poisson_ratio: f64,
    /// Secant modulus at 50% of the peak: stress over strain at the first
    /// recorded point that reaches half the peak, Pa.
    pub secant_modulus_50: f64,
    /// Recorded points the tangents were fitted on.
    pub points: usize,
}

/// Reads the moduli off the pre-peak branch. `sign` is +1 for compression
/// tests and -1 for tension (the curve is read as `sign * stress` against
/// `sign * strain`). `deviatoric` subtracts the lateral stress (triaxial).
pub fn moduli(curve: &[CurvePoint], peak_index: usize, sign: f64, deviatoric: bool) -> Option<Moduli> {
    let stress = |p: &CurvePoint| sign * (p.axial_stress - if deviatoric { p.lateral_stress } else { 0.0 });
    let pre = &curve[..=peak_index.min(curve.len().checked_sub(1)?)];
    let peak = stress(pre.last()?);
    if peak.is_nan() || peak <= 0.0 {
        return None;
    }
    for (lo, hi) in [(0.4, 0.6), (0.3, 0.7), (0.2, 0.8)] {
        let window: Vec<&CurvePoint> = pre
            .iter()
            .filter(|p| {
                let s = stress(p);
                s >= lo * peak && s <= hi * peak
            })
            .collect();
        if window.len() < 3 {
            continue;
        }
        let ax: Vec<f64> = window.iter().map(|p| sign * p.axial_strain).collect();
        let st: Vec<f64> = window.iter().map(|p| stress(p)).collect();
        let lat: Vec<f64> = window.iter().map(|p| sign * p.lateral_strain).collect();
        let (e, _) = linear_fit(&ax, &st)?;
        let nu = linear_fit(&ax, &lat).map(|(s, _)| -s).unwrap_or(f64::NAN);
        let half = pre.iter().find(|p| stress(p) >= 0.5 * peak)?;
        let secant = stress(half) / (sign * half.axial_strain);
        return Some(Moduli {
            young_modulus: e,
            poisson_ratio: nu,
            secant_modulus_50: secant,
            points: window.len(),
        });
    }
    None
}

/// The mean stress tensor (Love-Weber) in a cylinder of `radius` about the
/// line through `centre` along `axis` (unit), spanning the whole specimen
/// along it: (1 / V) sum over the pairs whose contact point lies inside of
/// the force on the second grain times the branch vector from the first,
/// symmetrised; V is the cylinder's volume within `length`. Compression
/// positive, Pa, global components.
pub fn region_stress(
    sim: &crate::engine::Simulation,
    centre: crate::Vec3,
    axis: crate::Vec3,
    radius: f64,
    length: f64,
) -> nalgebra::Matrix3<f64> {
    let p = &sim.particles;
    let mut s = nalgebra::Matrix3::zeros();
    for (a, b) in sim.active_pairs() {
        let l = p.position[b] - p.position[a];
        let d = l.norm();
        if d == 0.0 {
            continue;
        }
        let n = l / d;
        let at = p.position[a] + n * (p.radius[a] + 0.5 * (d - p.radius[a] - p.radius[b]));
        let r = at - centre;
        let off_axis = r - axis * r.dot(&axis);
        if off_axis.norm() > radius || r.dot(&axis).abs() > 0.5 * length {
            continue;
        }
        let f = sim.pair_report(a, b).1.force_on_b;
        s += f * l.transpose();
    }
    let volume = std::f64::consts::PI * radius * radius * length;
    0.5 * (s + s.transpose()) / volume
}

/// The Mohr-Coulomb envelope fitted to the peaks of a triaxial series:
/// sigma_1 = ucs + q sigma_3, with q = (1 + sin phi) / (1 - sin phi).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// The fitted unconfined strength (intercept), Pa.
    pub intercept: f64,
    /// The slope q.
    pub slope: f64,
    /// Friction angle, degrees.
    pub friction_angle_deg: f64,
    /// Cohesion, Pa.
    pub cohesion: f64,
    /// Largest |residual| of the fit over the peaks, Pa.
    pub max_residual: f64,
}

/// Fits the envelope to (confining stress, peak axial stress) pairs, Pa.
pub fn envelope(points: &[(f64, f64)]) -> Option<Envelope> {
    let s3: Vec<f64> = points.iter().map(|p| p.0).collect();
    let s1: Vec<f64> = points.iter().map(|p| p.1).collect();
    let (q, a) = linear_fit(&s3, &s1)?;
    if q <= 1.0 {
        return None;
    }
    let sin_phi = (q - 1.0) / (q + 1.0);
    let phi = sin_phi.asin();
    let max_residual = points.iter().map(|p| (p.1 - a - q * p.0).abs()).fold(0.0, f64::max);
    Some(Envelope {
        intercept: a,
        slope: q,
        friction_angle_deg: phi.to_degrees(),
        cohesion: a * (1.0 - sin_phi) / (2.0 * phi.cos()),
        max_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_fit_recovers_a_line() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|v| 2.5 * v - 1.0).collect();
        let (s, i) = linear_fit(&x, &y).unwrap();
        assert!((s - 2.5).abs() < 1e-12 && (i + 1.0).abs() < 1e-12);
        assert!(linear_fit(&[1.0, 1.0], &[0.0, 2.0]).is_none());
    }

    #[test]
    fn envelope_recovers_friction_angle_and_cohesion() {
        let (c, phi) = (20e6_f64, 35f64.to_radians());
        let q = (1.0 + phi.sin()) / (1.0 - phi.sin());
        let ucs = 2.0 * c * phi.cos() / (1.0 - phi.sin());
        let pts: Vec<(f64, f64)> = [0.0, 5e6, 10e6, 20e6].iter().map(|&s3| (s3, ucs + q * s3)).collect();
        let e = envelope(&pts).unwrap();
        assert!((e.friction_angle_deg - 35.0).abs() < 1e-9, "{e:?}");
        assert!((e.cohesion - c).abs() < 1e-3, "{e:?}");
    }

    #[test]
    fn moduli_of_a_linear_curve_are_its_slopes() {
        let curve: Vec<CurvePoint> = (0..=100)
            .map(|i| {
                let e = i as f64 * 1e-5;
                CurvePoint {
                    axial_strain: e,
                    lateral_strain: -0.25 * e,
                    axial_stress: 40e9 * e,
                    ..CurvePoint::default()
                }
            })
            .collect();
        let m = moduli(&curve, 100, 1.0, false).unwrap();
        assert!((m.young_modulus / 40e9 - 1.0).abs() < 1e-12);
        assert!((m.poisson_ratio - 0.25).abs() < 1e-12);
        assert!((m.secant_modulus_50 / 40e9 - 1.0).abs() < 1e-12);
    }
}
