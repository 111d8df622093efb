//! The checks the stages share: each refusal names the field and the
//! reason.

use crate::Vec3;
use crate::detect::LawTable;
use crate::error::SceneError;

/// A stage's result: the value, or the refusal naming the field.
pub(super) type R<T> = Result<T, SceneError>;

/// A finite number.
pub(super) fn finite(field: &str, v: f64) -> R<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must be a finite number, got {v}")))
    }
}
/// A finite number above zero.
pub(super) fn positive(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must be positive, got {v}")))
    }
}
/// A finite number, zero or above.
pub(super) fn non_negative(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must not be negative, got {v}")))
    }
}
/// A finite number in [0, 1].
pub(super) fn unit_interval(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must lie in [0, 1], got {v}")))
    }
}
/// A vector of finite components (the error names the component).
pub(super) fn vec3(field: &str, v: [f64; 3]) -> R<Vec3> {
    for (k, c) in v.iter().enumerate() {
        finite(&format!("{field}[{k}]"), *c)?;
    }
    Ok(Vec3::from(v))
}

/// An angle in [0, pi/2) rad.
pub(super) fn friction_angle(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if (0.0..std::f64::consts::FRAC_PI_2).contains(&v) {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must lie in [0, pi/2) rad, got {v}")))
    }
}

/// Any finite number.
pub(super) fn any_number(field: &str, v: f64) -> R<f64> {
    finite(field, v)
}

/// Checks that `id` names one of the `n` particles.
pub(super) fn particle_id(field: &str, id: u32, n: usize) -> R<usize> {
    if (id as usize) < n {
        Ok(id as usize)
    } else {
        Err(SceneError::new(
            field,
            format!("particle {id} does not exist (there are {n})"),
        ))
    }
}

/// Checks a pair of particle ids: both exist and they differ.
pub(super) fn particle_pair(field: &str, pair: [u32; 2], n: usize, same: &str) -> R<(u32, u32)> {
    for id in pair {
        particle_id(field, id, n)?;
    }
    if pair[0] == pair[1] {
        return Err(SceneError::new(field, same));
    }
    Ok((pair[0], pair[1]))
}

/// Law table that pairs every material with every other, for the geometric
/// searches done while building (overlaps, gap bonds).
pub(super) struct Everything;
impl LawTable for Everything {
    fn sphere_law(&self, _: u16, _: u16) -> Option<u16> {
        Some(0)
    }
    fn wall_law(&self, _: u16, _: u16) -> Option<u16> {
        None
    }
}
