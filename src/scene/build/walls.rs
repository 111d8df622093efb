//! The `[[wall]]` tables: rigid planes that only translate.

use super::checks::{R, vec3};
use super::materials::Materials;
use super::motion::schedule;
use crate::Vec3;
use crate::error::SceneError;
use crate::model::Wall;
use crate::scene::spec::WallSpec;

/// Checks and builds the walls (names unique, normals normalised, motions
/// without spin).
pub(super) fn walls(specs: &[WallSpec], mats: &Materials) -> R<Vec<Wall>> {
    let mut walls = Vec::new();
    for (i, w) in specs.iter().enumerate() {
        let f = format!("wall[{i}]");
        if specs[..i].iter().any(|o| o.name == w.name) {
            return Err(SceneError::new(
                format!("{f}.name"),
                format!("wall \"{}\" is defined twice", w.name),
            ));
        }
        let normal = vec3(&format!("{f}.normal"), w.normal)?;
        if normal.norm() == 0.0 {
            return Err(SceneError::new(format!("{f}.normal"), "must not be the zero vector"));
        }
        if !normal.norm().is_finite() {
            return Err(SceneError::new(
                format!("{f}.normal"),
                "is too long to normalise (its length overflows); give a unit vector",
            ));
        }
        if let Some(k) = w
            .motion
            .iter()
            .position(|s| s.angular_velocity.iter().any(|&a| a != 0.0 && a.is_finite()))
        {
            return Err(SceneError::new(
                format!("{f}.motion[{k}].angular_velocity"),
                "walls only translate: a wall's angular velocity must be zero",
            ));
        }
        walls.push(Wall {
            name: w.name.clone(),
            point: vec3(&format!("{f}.point"), w.point)?,
            normal: normal.normalize(),
            material: mats.get(&format!("{f}.material"), &w.material)?,
            schedule: schedule(&format!("{f}.motion"), &w.motion)?,
            velocity: Vec3::zeros(),
            force: Vec3::zeros(),
        });
    }
    Ok(walls)
}
