//! Broad phase: a cell grid with a skin (Verlet list), the bond list and the
//! sphere-wall candidates. The list is rebuilt only when something may have
//! moved by more than the skin; a pair that stays within reach keeps its
//! history across rebuilds.

use crate::Vec3;
use crate::model::{Particles, Wall};
use crate::periodic::PeriodicCell;
use serde::{Deserialize, Serialize};

/// A candidate frictional contact between two unbonded spheres (a < b).
/// Its history lives in its law's group ([`crate::groups`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Candidate {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Index of the contact law.
    pub law: u16,
}

/// A candidate contact between a wall and a sphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WallCandidate {
    /// Wall index.
    pub wall: u32,
    /// Particle index.
    pub particle: u32,
    /// Index of the contact law.
    pub law: u16,
}

/// Candidate pairs within reach (radii plus skin), kept between rebuilds.
#[derive(Debug, Default)]
pub struct NeighborList {
    /// Extra reach beyond touching, m.
    pub skin: f64,
    /// Sphere-sphere candidates, sorted by (a, b).
    pub pairs: Vec<Candidate>,
    /// Sphere-wall candidates, sorted by (wall, particle).
    pub wall_pairs: Vec<WallCandidate>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    reference: Vec<Vec3>,
    wall_reference: Vec<Vec3>,
    /// Periodic edge lengths at the last rebuild, m.
    cell_reference: Vec3,
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    cell_of: Vec<u32>,
    /// Bonded partners of each particle (CSR), excluded from the list.
    bond_offsets: Vec<u32>,
    bond_partners: Vec<u32>,
}

/// What a [`NeighborList`] carries from one step to the next: the lists
/// and the positions they were built at (the skin test reads them). The
/// cell grid is rebuilt from scratch at each rebuild, so it is not kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NeighborState {
    /// Sphere-sphere candidates.
    pub pairs: Vec<Candidate>,
    /// Sphere-wall candidates.
    pub wall_pairs: Vec<WallCandidate>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    /// Particle positions at the last rebuild, m.
    pub reference: Vec<Vec3>,
    /// Wall points at the last rebuild, m.
    pub wall_reference: Vec<Vec3>,
    /// Periodic edge lengths at the last rebuild, m.
    pub cell_reference: Vec3,
}

/// Which contact law (if any) acts between two materials.
pub trait LawTable {
    /// Contact law index for materials `ma`, `mb` of two spheres.
    fn sphere_law(&self, ma: u16, mb: u16) -> Option<u16>;
    /// Contact law index for a wall of material `mw` and a sphere of `mp`.
    fn wall_law(&self, mw: u16, mp: u16) -> Option<u16>;
}

impl NeighborList {
    /// An empty list with the given skin; the bonded pairs `bonds` (a, b)
    /// are never listed as contacts.
    pub fn new(skin: f64, particle_count: usize, bonds: &[(u32, u32)]) -> Self {
        let mut counts = vec![0u32; particle_count + 1];
        for &(a, b) in bonds {
            counts[a as usize + 1] += 1;
            counts[b as usize + 1] += 1;
        }
        for i in 0..particle_count {
            counts[i + 1] += counts[i];
        }
        let mut fill = counts.clone();
        let mut partners = vec![0u32; counts[particle_count] as usize];
        for &(a, b) in bonds {
            partners[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            partners[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        Self {
            skin,
            bond_offsets: counts,
            bond_partners: partners,
            ..Self::default()
        }
    }

    /// The state carried between steps, for a checkpoint.
    pub fn save(&self) -> NeighborState {
        NeighborState {
            pairs: self.pairs.clone(),
            wall_pairs: self.wall_pairs.clone(),
            rebuilds: self.rebuilds,
            reference: self.reference.clone(),
            wall_reference: self.wall_reference.clone(),
            cell_reference: self.cell_reference,
        }
    }

    /// Puts back what [`NeighborList::save`] took, for `particles`
    /// particles and `walls` walls; refuses a state that names others.
    pub fn restore(&mut self, s: NeighborState, particles: usize, walls: usize) -> Result<(), String> {
        let n = particles as u32;
        if s.pairs.iter().any(|c| c.a >= c.b || c.b >= n) {
            return Err("a neighbour pair names a particle that does not exist".into());
        }
        if s.wall_pairs.iter().any(|c| c.wall as usize >= walls || c.particle >= n) {
            return Err("a wall pair names a wall or particle that does not exist".into());
        }
        if !s.reference.is_empty() && s.reference.len() != particles || s.wall_reference.len() > walls {
            return Err("the neighbour list was built for another number of particles or walls".into());
        }
        self.pairs = s.pairs;
        self.wall_pairs = s.wall_pairs;
        self.rebuilds = s.rebuilds;
        self.reference = s.reference;
        self.wall_reference = s.wall_reference;
        self.cell_reference = s.cell_reference;
        Ok(())
    }

    fn bonded(&self, i: u32, j: u32) -> bool {
        let s = self.bond_offsets[i as usize] as usize;
        let e = self.bond_offsets[i as usize + 1] as usize;
        self.bond_partners[s..e].contains(&j)
    }

    /// Whether anything may have moved far enough since the last rebuild for
    /// a pair to come into contact unseen.
    pub fn needs_rebuild(&self, particles: &Particles, walls: &[Wall]) -> bool {
        self.needs_rebuild_in(particles, walls, None)
    }

    /// [`NeighborList::needs_rebuild`] in a periodic cell: a pair across the
    /// boundary also comes closer by the change of the edge lengths.
    pub fn needs_rebuild_in(&self, particles: &Particles, walls: &[Wall], cell: Option<&PeriodicCell>) -> bool {
        if self.reference.len() != particles.len() || self.wall_reference.len() != walls.len() {
            return true;
        }
        let mut max2 = 0.0f64;
        for (x, r) in particles.position.iter().zip(&self.reference) {
            max2 = max2.max((x - r).norm_squared());
        }
        let max_particle = max2.sqrt();
        let max_wall = walls
            .iter()
            .zip(&self.wall_reference)
            .map(|(w, r)| (w.point - r).dot(&w.normal).abs())
            .fold(0.0, f64::max);
        let max_cell = cell.map_or(0.0, |c| (c.length - self.cell_reference).amax());
        2.0 * max_particle + max_cell > self.skin || max_particle + max_wall > self.skin
    }

    /// Rebuilds the candidate lists (the law groups then carry the history
    /// of the pairs that were already listed).
    pub fn rebuild(&mut self, particles: &Particles, walls: &[Wall], laws: &impl LawTable) {
        self.rebuild_in(particles, walls, laws, None);
    }

    /// [`NeighborList::rebuild`] in a periodic cell: pairs are found on the
    /// folded coordinates and taken at their minimum image.
    pub fn rebuild_in(
        &mut self,
        particles: &Particles,
        walls: &[Wall],
        laws: &impl LawTable,
        cell: Option<&PeriodicCell>,
    ) {
        self.rebuilds += 1;
        if let Some(c) = cell {
            self.cell_reference = c.length;
        }
        self.reference.clear();
        self.reference.extend_from_slice(&particles.position);
        self.wall_reference.clear();
        self.wall_reference.extend(walls.iter().map(|w| w.point));

        self.pairs.clear();
        match cell {
            Some(c) => self.build_periodic_pairs(particles, laws, c),
            None => self.build_sphere_pairs(particles, laws),
        }
        self.pairs.sort_unstable_by_key(|p| ((p.a as u64) << 32) | p.b as u64);

        self.wall_pairs.clear();
        for (w, wall) in walls.iter().enumerate() {
            for i in 0..particles.len() {
                let r = particles.radius[i];
                let dist = (particles.position[i] - wall.point).dot(&wall.normal);
                if dist >= r + self.skin || dist <= -r {
                    continue;
                }
                if let Some(law) = laws.wall_law(wall.material, particles.material[i]) {
                    self.wall_pairs.push(WallCandidate {
                        wall: w as u32,
                        particle: i as u32,
                        law,
                    });
                }
            }
        }
    }

    fn build_sphere_pairs(&mut self, particles: &Particles, laws: &impl LawTable) {
        let n = particles.len();
        if n < 2 {
            return;
        }
        let (mut lo, mut hi) = (particles.position[0], particles.position[0]);
        let mut rmax = 0.0f64;
        for (x, &r) in particles.position.iter().zip(&particles.radius) {
            lo = lo.inf(x);
            hi = hi.sup(x);
            rmax = rmax.max(r);
        }
        let extent = hi - lo;
        let mut h = 2.0 * rmax + self.skin;
        // Keep the grid no larger than a few cells per particle, whatever the
        // spread of the particles. An extent that overflows (centres near
        // +-1e308) gets a single cell: slow but correct.
        let max_cells = (4 * n + 64) as f64;
        let dims = if extent.iter().all(|e| e.is_finite()) {
            while (0..3).map(|k| (extent[k] / h).floor() + 1.0).product::<f64>() > max_cells {
                h *= 1.5;
            }
            [0, 1, 2].map(|k| ((extent[k] / h).floor() as usize) + 1)
        } else {
            h = f64::INFINITY;
            [1, 1, 1]
        };
        let cell_count = dims[0] * dims[1] * dims[2];
        let cell_coord = |x: &Vec3| [0, 1, 2].map(|k| (((x[k] - lo[k]) / h) as usize).min(dims[k] - 1));

        self.cell_start.clear();
        self.cell_start.resize(cell_count + 1, 0);
        self.cell_of.clear();
        for x in &particles.position {
            let c = cell_coord(x);
            let id = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
            self.cell_of.push(id as u32);
            self.cell_start[id + 1] += 1;
        }
        for c in 0..cell_count {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        // Fill from the back of each cell so that the start offsets survive.
        for i in (0..n).rev() {
            let c = self.cell_of[i] as usize;
            self.cell_start[c + 1] -= 1;
            self.cell_items[self.cell_start[c + 1] as usize] = i as u32;
        }
        // cell_start[c+1] now holds the start of cell c: shift back so that
        // cell c spans cell_start[c]..cell_start[c+1].
        for c in 0..cell_count {
            self.cell_start[c] = self.cell_start[c + 1];
        }
        self.cell_start[cell_count] = n as u32;

        for i in 0..n {
            let xi = particles.position[i];
            let ri = particles.radius[i];
            let c = cell_coord(&xi);
            for dz in -1i64..=1 {
                let z = c[2] as i64 + dz;
                if z < 0 || z >= dims[2] as i64 {
                    continue;
                }
                for dy in -1i64..=1 {
                    let y = c[1] as i64 + dy;
                    if y < 0 || y >= dims[1] as i64 {
                        continue;
                    }
                    for dx in -1i64..=1 {
                        let x = c[0] as i64 + dx;
                        if x < 0 || x >= dims[0] as i64 {
                            continue;
                        }
                        let cell = ((z as usize * dims[1]) + y as usize) * dims[0] + x as usize;
                        let (s, e) = (self.cell_start[cell] as usize, self.cell_start[cell + 1] as usize);
                        for k in s..e {
                            let j = self.cell_items[k] as usize;
                            if j <= i {
                                continue;
                            }
                            let reach = ri + particles.radius[j] + self.skin;
                            // Touching exactly (gap zero) counts as within reach.
                            if (particles.position[j] - xi).norm_squared() > reach * reach {
                                continue;
                            }
                            if self.bonded(i as u32, j as u32) {
                                continue;
                            }
                            let Some(law) = laws.sphere_law(particles.material[i], particles.material[j]) else {
                                continue;
                            };
                            self.pairs.push(Candidate {
                                a: i as u32,
                                b: j as u32,
                                law,
                            });
                        }
                    }
                }
            }
        }
    }
}

impl NeighborList {
    /// The cell grid on a periodic domain: along a periodic axis the grid
    /// spans the cell (folded coordinates, cells at least the reach wide,
    /// the last neighbour of the last cell is the first), and a pair is
    /// taken at its minimum image. An axis with fewer than 3 cells gets one,
    /// so that no pair is found twice; the box is at least 2 reaches long
    /// (checked when the scene is read and at every step), so the image is
    /// unique.
    fn build_periodic_pairs(&mut self, particles: &Particles, laws: &impl LawTable, cell: &PeriodicCell) {
        let n = particles.len();
        if n < 2 {
            return;
        }
        let (mut lo, mut hi) = (particles.position[0], particles.position[0]);
        let mut rmax = 0.0f64;
        for (x, &r) in particles.position.iter().zip(&particles.radius) {
            lo = lo.inf(x);
            hi = hi.sup(x);
            rmax = rmax.max(r);
        }
        let mut extent = hi - lo;
        for k in 0..3 {
            if cell.periodic[k] {
                lo[k] = cell.origin[k];
                extent[k] = cell.length[k];
            }
        }
        let grid = |h: f64| -> [usize; 3] {
            [0, 1, 2].map(|k| {
                if !extent[k].is_finite() {
                    1
                } else if cell.periodic[k] {
                    let m = (extent[k] / h).floor() as usize;
                    if m < 3 { 1 } else { m }
                } else {
                    (extent[k] / h).floor() as usize + 1
                }
            })
        };
        let mut h = 2.0 * rmax + self.skin;
        let max_cells = 4 * n + 64;
        let mut dims = grid(h);
        while dims.iter().product::<usize>() > max_cells {
            h *= 1.5;
            dims = grid(h);
        }
        let size = Vec3::from_fn(|k, _| {
            if cell.periodic[k] {
                extent[k] / dims[k] as f64
            } else {
                h
            }
        });
        let cell_count = dims[0] * dims[1] * dims[2];
        let cell_coord = |x: &Vec3| {
            [0, 1, 2].map(|k| {
                let u = if cell.periodic[k] {
                    cell.folded(x[k], k)
                } else {
                    x[k] - lo[k]
                };
                ((u / size[k]) as usize).min(dims[k] - 1)
            })
        };

        self.cell_start.clear();
        self.cell_start.resize(cell_count + 1, 0);
        self.cell_of.clear();
        for x in &particles.position {
            let c = cell_coord(x);
            let id = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
            self.cell_of.push(id as u32);
            self.cell_start[id + 1] += 1;
        }
        for c in 0..cell_count {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        for i in (0..n).rev() {
            let c = self.cell_of[i] as usize;
            self.cell_start[c + 1] -= 1;
            self.cell_items[self.cell_start[c + 1] as usize] = i as u32;
        }
        for c in 0..cell_count {
            self.cell_start[c] = self.cell_start[c + 1];
        }
        self.cell_start[cell_count] = n as u32;

        // The neighbour of cell index `c + d` along axis `k`, if any.
        let step = |k: usize, c: usize, d: i64| -> Option<usize> {
            let m = dims[k] as i64;
            let t = c as i64 + d;
            if cell.periodic[k] {
                (m > 1 || d == 0).then_some(t.rem_euclid(m) as usize)
            } else {
                (0..m).contains(&t).then_some(t as usize)
            }
        };
        for i in 0..n {
            let xi = particles.position[i];
            let ri = particles.radius[i];
            let c = cell_coord(&xi);
            for dz in -1i64..=1 {
                let Some(z) = step(2, c[2], dz) else { continue };
                for dy in -1i64..=1 {
                    let Some(y) = step(1, c[1], dy) else { continue };
                    for dx in -1i64..=1 {
                        let Some(x) = step(0, c[0], dx) else { continue };
                        let id = (z * dims[1] + y) * dims[0] + x;
                        let (s, e) = (self.cell_start[id] as usize, self.cell_start[id + 1] as usize);
                        for k in s..e {
                            let j = self.cell_items[k] as usize;
                            if j <= i {
                                continue;
                            }
                            let reach = ri + particles.radius[j] + self.skin;
                            let d = cell.separation(xi, particles.position[j]);
                            if d.norm_squared() > reach * reach {
                                continue;
                            }
                            if self.bonded(i as u32, j as u32) {
                                continue;
                            }
                            let Some(law) = laws.sphere_law(particles.material[i], particles.material[j]) else {
                                continue;
                            };
                            self.pairs.push(Candidate {
                                a: i as u32,
                                b: j as u32,
                                law,
                            });
                        }
                    }
                }
            }
        }
    }
}

/// Copies history from `old` into `new` for the keys both hold; both sorted.
pub(crate) fn carry_history<T>(old: &[T], new: &mut [T], key: impl Fn(&T) -> u64, copy: impl Fn(&T, &mut T)) {
    let mut k = 0;
    for item in new.iter_mut() {
        let target = key(item);
        while k < old.len() && key(&old[k]) < target {
            k += 1;
        }
        if k < old.len() && key(&old[k]) == target {
            copy(&old[k], item);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct AllLinear;
    impl LawTable for AllLinear {
        fn sphere_law(&self, _: u16, _: u16) -> Option<u16> {
            Some(0)
        }
        fn wall_law(&self, _: u16, _: u16) -> Option<u16> {
            Some(0)
        }
    }

    #[test]
    fn grid_finds_exactly_the_pairs_a_brute_force_search_finds() {
        let mut p = Particles::default();
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..400 {
            let x = Vec3::new(rnd(), rnd(), rnd() * 0.3);
            p.push_sphere(x, 0.01 + 0.02 * rnd(), 1000.0, 0);
        }
        let mut list = NeighborList::new(0.005, p.len(), &[]);
        list.rebuild(&p, &[], &AllLinear);
        let mut brute = vec![];
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let reach = p.radius[i] + p.radius[j] + 0.005;
                if (p.position[j] - p.position[i]).norm_squared() <= reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let found: Vec<_> = list.pairs.iter().map(|c| (c.a, c.b)).collect();
        assert!(!brute.is_empty());
        assert_eq!(found, brute);
    }

    #[test]
    fn periodic_grid_finds_exactly_the_minimum_image_pairs_a_brute_force_search_finds() {
        // 0.15 m: two cells of the reach along z, searched as one.
        for lz in [0.37, 0.15] {
            periodic_case(lz);
        }
    }

    fn periodic_case(lz: f64) {
        let cell = PeriodicCell::new(
            [true, false, true],
            Vec3::new(-0.5, 0.0, 0.0),
            Vec3::new(1.0, 0.0, lz),
            false,
        );
        let mut p = Particles::default();
        let mut seed = 987u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..400 {
            // Unwrapped centres up to two periods outside the cell.
            let x = Vec3::new(-2.5 + 5.0 * rnd(), rnd(), -2.0 * lz + 4.0 * lz * rnd());
            p.push_sphere(x, 0.01 + 0.02 * rnd(), 1000.0, 0);
        }
        let mut list = NeighborList::new(0.005, p.len(), &[]);
        list.rebuild_in(&p, &[], &AllLinear, Some(&cell));
        let mut brute = vec![];
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let reach = p.radius[i] + p.radius[j] + 0.005;
                if cell.separation(p.position[i], p.position[j]).norm_squared() <= reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let found: Vec<_> = list.pairs.iter().map(|c| (c.a, c.b)).collect();
        let across = brute
            .iter()
            .filter(|&&(i, j)| (p.position[j as usize] - p.position[i as usize]).norm() > 0.1)
            .count();
        assert!(across > 10, "only {across} pairs across the boundary");
        assert_eq!(found, brute);
    }
}
