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

/// The simple cubic lattice with the diagonals of its vertical planes
/// ([`vertical_diagonal_lattice`]), as sites, bonds and a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct DiagonalLattice {
    /// Centres, m: site (i, j, k) at ((i, j, k) + 1/2) a.
    pub position: Vec<[f64; 3]>,
    /// Parity of i + j + k of each site (0 even, 1 odd): the axial bonds
    /// join sites of opposite parity, the diagonals sites of the same one,
    /// so giving the two parities two materials gives the two bond families
    /// two laws.
    pub parity: Vec<u8>,
    /// Axial bonds (1,0,0), (0,1,0), (0,0,1), as (a, b) with a < b.
    pub axial: Vec<[u32; 2]>,
    /// Diagonal bonds (1,0,+-1), (0,1,+-1), as (a, b) with a < b.
    pub diagonal: Vec<[u32; 2]>,
    /// The cell: [0, n a) along each axis.
    pub size: [f64; 3],
}

/// A lattice of `cells` sites along x, y, z at spacing `a`, bonded along
/// (1,0,0), (0,1,0), (0,0,1) and the diagonals of the vertical planes
/// (1,0,+-1), (0,1,+-1), but not (1,1,0): no bond crosses both faces of a
/// vertical edge, so under a uniaxial load along z with free lateral faces
/// the affine field is an exact equilibrium (docs/lab-tests.md, "the
/// periodic column"). Along an axis marked `periodic` the bonds wrap round
/// (the count must then be even, so the parities match across the
/// boundary, and at least 4, so that no pair is bonded twice and the cell
/// is at least 2 bond lengths long).
pub fn vertical_diagonal_lattice(cells: [u32; 3], a: f64, periodic: [bool; 3]) -> Result<DiagonalLattice, SceneError> {
    if !(a.is_finite() && a > 0.0) {
        return Err(SceneError::new("spacing", format!("must be finite and > 0 m, got {a}")));
    }
    for k in 0..3 {
        let n = cells[k];
        if n == 0 || n > 200 {
            return Err(SceneError::new(format!("cells[{k}]"), "must lie in 1..=200"));
        }
        if periodic[k] && (n < 4 || n % 2 == 1) {
            return Err(SceneError::new(
                format!("cells[{k}]"),
                format!("a periodic axis needs an even count of at least 4, got {n}"),
            ));
        }
    }
    let [nx, ny, nz] = cells.map(|c| c as i64);
    let id = |i: i64, j: i64, k: i64| ((k * ny + j) * nx + i) as u32;
    let (mut position, mut parity) = (Vec::new(), Vec::new());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                position.push([i, j, k].map(|c| (c as f64 + 0.5) * a));
                parity.push(((i + j + k) % 2) as u8);
            }
        }
    }
    // The neighbour at an offset, wrapped on periodic axes.
    let at = |s: [i64; 3], o: [i64; 3]| -> Option<u32> {
        let mut t = [0i64; 3];
        for k in 0..3 {
            let n = cells[k] as i64;
            t[k] = s[k] + o[k];
            if periodic[k] {
                t[k] = t[k].rem_euclid(n);
            } else if !(0..n).contains(&t[k]) {
                return None;
            }
        }
        Some(id(t[0], t[1], t[2]))
    };
    let (mut axial, mut diagonal) = (Vec::new(), Vec::new());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let me = id(i, j, k);
                const OFFSETS: [([i64; 3], bool); 7] = [
                    ([1, 0, 0], false),
                    ([0, 1, 0], false),
                    ([0, 0, 1], false),
                    ([1, 0, 1], true),
                    ([1, 0, -1], true),
                    ([0, 1, 1], true),
                    ([0, 1, -1], true),
                ];
                for (o, is_diagonal) in OFFSETS {
                    if let Some(other) = at([i, j, k], o) {
                        let list = if is_diagonal { &mut diagonal } else { &mut axial };
                        list.push([me.min(other), me.max(other)]);
                    }
                }
            }
        }
    }
    axial.sort_unstable();
    diagonal.sort_unstable();
    Ok(DiagonalLattice {
        position,
        parity,
        axial,
        diagonal,
        size: [nx, ny, nz].map(|n| n as f64 * a),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertical_diagonal_lattice_has_seven_bond_directions_per_site_and_no_duplicates() {
        let l = vertical_diagonal_lattice([4, 4, 6], 2.0, [true, true, true]).unwrap();
        let n = 4 * 4 * 6;
        assert_eq!(l.axial.len(), 3 * n);
        assert_eq!(l.diagonal.len(), 4 * n);
        let mut all: Vec<_> = l.axial.iter().chain(&l.diagonal).collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 7 * n);
        for [a, b] in &l.axial {
            assert_ne!(l.parity[*a as usize], l.parity[*b as usize]);
        }
        for [a, b] in &l.diagonal {
            assert_eq!(l.parity[*a as usize], l.parity[*b as usize]);
        }
        // Free lateral faces: the face sites miss their outward bonds.
        let free = vertical_diagonal_lattice([3, 3, 4], 2.0, [false, false, true]).unwrap();
        assert_eq!(free.axial.len(), 2 * (2 * 3 * 4) + 36);
        assert_eq!(free.diagonal.len(), 2 * 2 * (2 * 3 * 4));
        assert!(vertical_diagonal_lattice([3, 3, 5], 2.0, [false, false, true]).is_err());
    }
}
