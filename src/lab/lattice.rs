//! Regular lattice specimens: the ones whose moduli are known in closed
//! form, for verifying the tests themselves.

use super::specimen::{GenesisReport, Specimen, Vessel};
use crate::error::SceneError;
use serde::{Deserialize, Serialize};

/// Lattice kinds with flat faces on all six sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lattice {
    /// Simple cubic, spacing 2R: 6 bonds per interior grain.
    SimpleCubic,
    /// Face-centred cubic, cube edge 2 sqrt(2) R, closed by its face planes:
    /// 12 bonds per interior grain.
    FaceCentredCubic,
}

/// A lattice block of equal spheres of `radius`, `cells` cubic cells along
/// x, y, z (simple cubic: sites), centred at the origin, bonded between
/// every touching pair. Its vessel is the spheres' bounding box.
pub fn lattice_specimen(kind: Lattice, cells: [u32; 3], radius: f64) -> Result<Specimen, SceneError> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(SceneError::new(
            "radius",
            format!("must be finite and > 0 m, got {radius}"),
        ));
    }
    if cells.iter().any(|&c| c == 0 || c > 200) {
        return Err(SceneError::new("cells", "each count must lie in 1..=200"));
    }
    let mut sites: Vec<[i64; 3]> = Vec::new();
    let (unit, limits) = match kind {
        Lattice::SimpleCubic => {
            for i in 0..cells[0] as i64 {
                for j in 0..cells[1] as i64 {
                    for k in 0..cells[2] as i64 {
                        sites.push([i, j, k]);
                    }
                }
            }
            (
                2.0 * radius,
                [cells[0] as i64 - 1, cells[1] as i64 - 1, cells[2] as i64 - 1],
            )
        }
        Lattice::FaceCentredCubic => {
            // Half-cell integer coordinates with an even sum.
            let l = [2 * cells[0] as i64, 2 * cells[1] as i64, 2 * cells[2] as i64];
            for i in 0..=l[0] {
                for j in 0..=l[1] {
                    for k in 0..=l[2] {
                        if (i + j + k) % 2 == 0 {
                            sites.push([i, j, k]);
                        }
                    }
                }
            }
            (std::f64::consts::SQRT_2 * radius, l)
        }
    };
    let centre = [0.5 * limits[0] as f64, 0.5 * limits[1] as f64, 0.5 * limits[2] as f64];
    let position: Vec<[f64; 3]> = sites
        .iter()
        .map(|s| [0, 1, 2].map(|k| (s[k] as f64 - centre[k]) * unit))
        .collect();
    // Neighbours: integer offsets of the nearest sites.
    let offsets: Vec<[i64; 3]> = match kind {
        Lattice::SimpleCubic => vec![[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        Lattice::FaceCentredCubic => vec![[1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1], [0, 1, 1], [0, 1, -1]],
    };
    let index: std::collections::HashMap<[i64; 3], u32> =
        sites.iter().enumerate().map(|(i, s)| (*s, i as u32)).collect();
    let mut bonds = Vec::new();
    for (i, s) in sites.iter().enumerate() {
        for o in &offsets {
            for sign in [1, -1] {
                let t = [s[0] + sign * o[0], s[1] + sign * o[1], s[2] + sign * o[2]];
                if let Some(&j) = index.get(&t)
                    && (i as u32) < j
                {
                    bonds.push([i as u32, j]);
                }
            }
        }
    }
    bonds.sort_unstable();
    bonds.dedup();
    let size = [0, 1, 2].map(|k| limits[k] as f64 * unit + 2.0 * radius);
    let n = position.len();
    let volume = n as f64 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let report = GenesisReport {
        method: format!("{kind:?} lattice"),
        particles: n,
        bonds: bonds.len(),
        porosity: 1.0 - volume / (size[0] * size[1] * size[2]),
        coordination_all: 2.0 * bonds.len() as f64 / n as f64,
        coordination_bonded: 2.0 * bonds.len() as f64 / n as f64,
        radius_min: radius,
        radius_max: radius,
        radius_mean: radius,
        particles_across: size.iter().cloned().fold(f64::INFINITY, f64::min) / (2.0 * radius),
        ..GenesisReport::default()
    };
    let genesis = serde_json::json!({"lattice": kind, "cells": cells, "radius": radius});
    Ok(Specimen::new(
        genesis,
        Vessel::Prism { size },
        vec![radius; n],
        position,
        bonds,
        report,
    ))
}
