//! The `[periodic]` table: validation and the cell it gives
//! (docs/scene-format.md, "Periodic cell").

use super::spec::{PeriodicSpec, WallSpec};
use crate::Vec3;
use crate::detect::Bond;
use crate::error::SceneError;
use crate::model::Particles;
use crate::periodic::PeriodicCell;

type R<T> = Result<T, SceneError>;

const AXES: [&str; 3] = ["x", "y", "z"];

/// The cell the table describes, checked against the particles (centres
/// inside it on the periodic axes) and the walls (none with a normal that
/// has a component along a periodic axis). No table: no cell.
pub(crate) fn cell(spec: Option<&PeriodicSpec>, particles: &Particles, walls: &[WallSpec]) -> R<Option<PeriodicCell>> {
    let Some(s) = spec else { return Ok(None) };
    let mut periodic = [false; 3];
    if s.axes.is_empty() {
        return Err(SceneError::new(
            "periodic.axes",
            "name at least one of \"x\", \"y\", \"z\"",
        ));
    }
    for (i, a) in s.axes.iter().enumerate() {
        let Some(k) = AXES.iter().position(|n| n == a) else {
            return Err(SceneError::new(
                format!("periodic.axes[{i}]"),
                format!("must be \"x\", \"y\" or \"z\", got \"{a}\""),
            ));
        };
        if periodic[k] {
            return Err(SceneError::new(
                format!("periodic.axes[{i}]"),
                format!("\"{a}\" is listed twice"),
            ));
        }
        periodic[k] = true;
    }
    let (mut origin, mut length) = (Vec3::zeros(), Vec3::zeros());
    for k in 0..3 {
        if !periodic[k] {
            continue;
        }
        let (lo, hi) = (s.min[k], s.max[k]);
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(SceneError::new(
                format!("periodic.max[{k}]"),
                format!("the {} edge needs finite min < max, got [{lo}, {hi}]", AXES[k]),
            ));
        }
        origin[k] = lo;
        length[k] = hi - lo;
    }
    for k in 0..3 {
        let r = s.strain_rate[k];
        if !r.is_finite() {
            return Err(SceneError::new(
                format!("periodic.strain_rate[{k}]"),
                format!("must be finite, got {r}"),
            ));
        }
        if r != 0.0 && !periodic[k] {
            return Err(SceneError::new(
                format!("periodic.strain_rate[{k}]"),
                format!(
                    "{} is not a periodic axis: only a periodic edge can be strained",
                    AXES[k]
                ),
            ));
        }
    }
    for i in 0..particles.len() {
        let x = particles.position[i];
        for k in 0..3 {
            if periodic[k] && !(x[k] >= s.min[k] && x[k] < s.max[k]) {
                return Err(SceneError::new(
                    "periodic.min",
                    format!(
                        "particle {i} has its centre at {} = {:e} m, outside the cell [{:e}, {:e}) m",
                        AXES[k], x[k], s.min[k], s.max[k]
                    ),
                ));
            }
        }
    }
    for (i, w) in walls.iter().enumerate() {
        if let Some(k) = (0..3).find(|&k| periodic[k] && w.normal[k] != 0.0) {
            return Err(SceneError::new(
                format!("wall[{i}].normal"),
                format!(
                    "has a component along {}, a periodic axis: a wall must be parallel to every periodic axis",
                    AXES[k]
                ),
            ));
        }
    }
    Ok(Some(PeriodicCell::new(periodic, origin, length, s.affine)))
}

/// Sets the shortest edge the cell allows (twice the longest pair reach:
/// a particle diameter plus the skin, or a bond's length plus the skin) and
/// refuses a cell already shorter, naming the axis.
pub(crate) fn check_size(cell: &mut PeriodicCell, particles: &Particles, bonds: &[Bond], skin: f64) -> R<()> {
    let rmax = particles.radius.iter().cloned().fold(0.0, f64::max);
    let longest_bond = bonds
        .iter()
        .map(|b| {
            cell.separation(particles.position[b.a as usize], particles.position[b.b as usize])
                .norm()
        })
        .fold(0.0, f64::max);
    cell.min_length = 2.0 * (2.0 * rmax).max(longest_bond) + 2.0 * skin;
    if let Some((k, l)) = cell.too_short(cell.min_length) {
        return Err(SceneError::new(
            format!("periodic.max[{k}]"),
            format!(
                "the {} edge is {l:e} m, shorter than {:e} m: a periodic edge must be at least twice the longest \
                 pair reach (the largest particle diameter or the longest bond, plus the skin, twice: 2 cell widths \
                 of the grid), so that every pair has one nearest image",
                AXES[k], cell.min_length
            ),
        ));
    }
    Ok(())
}
