//! The material values of YADE's laws: one per law or one per material,
//! each checked and named in the error.

use super::checks::{R, friction_angle, non_negative, positive};
use crate::error::SceneError;
use crate::scene::spec::PerMaterial;

/// error names `field.key` or `field.key[i]`).
pub(super) fn yade_values<T: Copy>(
    field: &str,
    key: &str,
    v: &PerMaterial<T>,
    check: impl Fn(&str, T) -> R<T>,
) -> R<[T; 2]> {
    let pair = v.pair();
    let name = |i: usize| match v {
        PerMaterial::Both(_) => format!("{field}.{key}"),
        PerMaterial::Each(_) => format!("{field}.{key}[{i}]"),
    };
    Ok([check(&name(0), pair[0])?, check(&name(1), pair[1])?])
}

/// YADE's young, poisson, friction angle of both materials (`poisson` is
/// YADE's k_s/k_n ratio: >= 0, or > 0 when `positive_ratio`).
pub(super) fn yade_elastic(
    f: &str,
    young: &PerMaterial<f64>,
    poisson: &PerMaterial<f64>,
    phi: &PerMaterial<f64>,
    positive_ratio: bool,
) -> R<([f64; 2], [f64; 2], [f64; 2])> {
    let ratio = |field: &str, v: f64| {
        if positive_ratio {
            positive(field, v).map_err(|e| {
                SceneError::new(
                    field,
                    format!("{e}: YADE's k_s/k_n ratio must be > 0 here (k_s is 0/0 otherwise)"),
                )
            })
        } else {
            non_negative(field, v)
        }
    };
    Ok((
        yade_values(f, "young", young, positive)?,
        yade_values(f, "poisson", poisson, ratio)?,
        yade_values(f, "friction_angle", phi, friction_angle)?,
    ))
}

/// A YADE law between `materials[0]` and `materials[1]`, and the same law
/// seen from the other side (YADE's Ip2 takes material 1 from the lower
/// id): `make(i, j)` builds it with side A from value index i.
pub(super) fn both_ways<L>(make: impl Fn(usize, usize) -> L) -> (L, L) {
    (make(0, 1), make(1, 0))
}
