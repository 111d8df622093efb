//! Periodic boundaries: a box that repeats along any of the three axes, the
//! minimum-image convention for pairs, and a deforming cell (a prescribed
//! rate of change of each periodic edge).
//!
//! Positions are never wrapped (as YADE's periodic cell keeps them): a pair
//! is taken between A and the image of B nearest to A, found from the
//! current centres, so a bond or a contact that crosses the boundary keeps
//! its image for as long as its length stays under half the box. The image
//! of B moves with the box: its velocity is B's plus the image count times
//! the edge's rate, so the increment (v_B' - v_A) dt is exactly the change of
//! the image separation over the step.
//!
//! A rate of deformation is a constant engineering strain rate of each
//! periodic edge, dL/dt = rate L0 (L0 the edge length when the rate was set),
//! as LAMMPS's `fix deform erate`. With `affine`, setting a rate adds the
//! homogeneous velocity field dL/dt (x - origin)/L to every free particle,
//! so a specimen deforms with its cell from the start instead of being
//! loaded only through the boundary; afterwards, as in YADE's cell
//! (`homoDeform`), the particles carry that field by their own momentum.

use crate::Vec3;
use crate::engine::Simulation;
use crate::error::RunError;
use crate::geometry::BodyState;
use crate::model::{DofMask, Particles};

/// The periodic cell of a simulation.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicCell {
    /// Which of x, y, z repeat.
    pub periodic: [bool; 3],
    /// Lower corner of the cell, m; the cell deforms about it.
    pub origin: Vec3,
    /// Current edge lengths, m (only the periodic axes' are used).
    pub length: Vec3,
    /// Rate of change of each periodic edge, m/s.
    pub length_rate: Vec3,
    /// Whether a change of rate also changes the particles' velocities by the
    /// homogeneous field of the change.
    pub affine: bool,
    /// The shortest a periodic edge may become, m: twice the longest pair
    /// reach (2 R_max + skin, or the longest bond plus the skin), so that
    /// every pair has one nearest image. Checked at every step.
    pub min_length: f64,
}

impl PeriodicCell {
    /// A cell from its lower and upper corners on the periodic axes, at rest.
    pub fn new(periodic: [bool; 3], origin: Vec3, length: Vec3, affine: bool) -> Self {
        Self {
            periodic,
            origin,
            length,
            length_rate: Vec3::zeros(),
            affine,
            min_length: 0.0,
        }
    }

    /// Image counts (as numbers) that take the separation `d` = x_B - x_A to
    /// its minimum image: d + s L is the shortest.
    #[inline]
    pub fn image(&self, d: Vec3) -> Vec3 {
        let mut s = Vec3::zeros();
        for k in 0..3 {
            if self.periodic[k] {
                s[k] = -(d[k] / self.length[k]).round();
            }
        }
        s
    }

    /// The shortest separation from `a` to an image of `b`, m.
    #[inline]
    pub fn separation(&self, a: Vec3, b: Vec3) -> Vec3 {
        let d = b - a;
        d + self.image(d).component_mul(&self.length)
    }

    /// Replaces `b` by its image nearest to `a`: position and velocity.
    #[inline]
    pub fn to_image_of(&self, a: &BodyState, b: &mut BodyState) {
        let s = self.image(b.position - a.position);
        b.position += s.component_mul(&self.length);
        b.velocity += s.component_mul(&self.length_rate);
    }

    /// The coordinate of `x` along the periodic axis `k` folded into
    /// [0, L), m from the origin.
    #[inline]
    pub fn folded(&self, x: f64, k: usize) -> f64 {
        let u = (x - self.origin[k]).rem_euclid(self.length[k]);
        // rem_euclid can return L itself for a tiny negative value.
        if u >= self.length[k] { 0.0 } else { u }
    }

    /// Advances the edges by one step of `dt`, s.
    pub fn advance(&mut self, dt: f64) {
        for k in 0..3 {
            if self.periodic[k] {
                self.length[k] += self.length_rate[k] * dt;
            }
        }
    }

    /// The first periodic axis shorter than `min_length`, m, if any, as
    /// (axis, length).
    pub fn too_short(&self, min_length: f64) -> Option<(usize, f64)> {
        (0..3)
            .find(|&k| self.periodic[k] && (self.length[k] < min_length || self.length[k].is_nan()))
            .map(|k| (k, self.length[k]))
    }

    /// Sets the engineering strain rate of each periodic edge, 1/s
    /// (dL/dt = rate L now). With `affine`, every particle's free
    /// translations gain the change of the homogeneous velocity field,
    /// d(dL/dt) (x - origin)/L, so the specimen follows the cell; particles
    /// held or driven keep theirs.
    pub fn set_strain_rate(&mut self, rate: Vec3, particles: &mut Particles) {
        let new_rate = Vec3::from_fn(|k, _| {
            if self.periodic[k] {
                rate[k] * self.length[k]
            } else {
                0.0
            }
        });
        let change = new_rate - self.length_rate;
        self.length_rate = new_rate;
        if !self.affine || change == Vec3::zeros() {
            return;
        }
        for i in 0..particles.len() {
            if particles.schedule[i].is_some() {
                continue;
            }
            let fixed: DofMask = particles.fixed[i];
            for k in 0..3 {
                if self.periodic[k] && !fixed.translation(k) {
                    particles.velocity[i][k] +=
                        change[k] * (particles.position[i][k] - self.origin[k]) / self.length[k];
                }
            }
        }
    }
}

impl Simulation {
    /// Sets the engineering strain rate of the cell's periodic edges, 1/s
    /// ([`PeriodicCell::set_strain_rate`]); nothing without a cell.
    pub fn set_cell_strain_rate(&mut self, rate: Vec3) {
        if let Some(c) = &mut self.periodic {
            c.set_strain_rate(rate, &mut self.particles);
        }
    }

    /// The error to stop a run with if the cell has become too short for a
    /// unique image ([`PeriodicCell::min_length`]).
    pub fn periodic_too_short(&self) -> Option<RunError> {
        let cell = self.periodic.as_ref()?;
        let (axis, length) = cell.too_short(cell.min_length)?;
        Some(RunError::CellTooShort {
            step: self.step,
            axis,
            length,
            minimum: cell.min_length,
        })
    }

    /// The force carried across the periodic boundary normal to `axis`, N:
    /// the sum over the bonds and contacts that cross it of the force the
    /// side of the lower image exerts on the upper one, so a component along
    /// `axis` is positive in tension. Zero without a cell or if the axis
    /// does not repeat. Divided by the cell's cross-section it is the mean
    /// stress component sigma_(axis, i) over the cell (tension positive).
    pub fn boundary_force(&self, axis: usize) -> Vec3 {
        let Some(cell) = self.periodic.as_ref().filter(|c| c.periodic[axis]) else {
            return Vec3::zeros();
        };
        let pairs = self
            .bonds()
            .map(|b| (b.a as usize, b.b as usize))
            .chain(self.neighbors.pairs.iter().map(|c| (c.a as usize, c.b as usize)));
        let mut total = Vec3::zeros();
        for (a, b) in pairs {
            let p = &self.particles;
            let s = cell.image(p.position[b] - p.position[a])[axis];
            if s == 0.0 {
                continue;
            }
            // With s = +1 B's image sits one period above: the force on it
            // is what the lower side (A) exerts on the upper one, tension
            // pulling it down.
            let (_, r) = self.pair_report(a, b);
            total -= r.force_on_b * s;
        }
        total
    }
}

/// Replaces `b` by its image nearest to `a` when there is a cell.
#[inline]
pub fn pair_states(cell: Option<&PeriodicCell>, a: BodyState, mut b: BodyState) -> (BodyState, BodyState) {
    if let Some(c) = cell {
        c.to_image_of(&a, &mut b);
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell() -> PeriodicCell {
        PeriodicCell::new(
            [true, false, true],
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(2.0, 0.0, 4.0),
            true,
        )
    }

    #[test]
    fn minimum_image_is_the_shortest_separation_on_periodic_axes_only() {
        let c = cell();
        let d = c.separation(Vec3::new(0.1, 0.0, -0.9), Vec3::new(1.9, 5.0, 2.9));
        assert!((d - Vec3::new(-0.2, 5.0, -0.2)).norm() < 1e-12, "{d}");
        // Unwrapped centres several periods away give the same image.
        let d2 = c.separation(Vec3::new(0.1, 0.0, -0.9), Vec3::new(1.9 + 6.0, 5.0, 2.9 - 8.0));
        assert!((d2 - d).norm() < 1e-12, "{d2}");
    }

    #[test]
    fn image_moves_with_the_deforming_cell() {
        let mut c = cell();
        let mut p = Particles::default();
        p.push_sphere(Vec3::new(0.1, 0.0, -0.9), 0.05, 1000.0, 0);
        p.push_sphere(Vec3::new(1.9, 0.0, 2.9), 0.05, 1000.0, 0);
        c.affine = false;
        c.set_strain_rate(Vec3::new(0.5, 7.0, -0.25), &mut p);
        assert_eq!(c.length_rate, Vec3::new(1.0, 0.0, -1.0));
        let state = |i: usize| BodyState {
            position: p.position[i],
            velocity: p.velocity[i],
            angular_velocity: Vec3::zeros(),
            radius: 0.05,
            mass: 1.0,
        };
        let (a, b) = pair_states(Some(&c), state(0), state(1));
        // B's nearest image is one period below along x and z.
        assert!((b.position - Vec3::new(-0.1, 0.0, -1.1)).norm() < 1e-12);
        assert_eq!(b.velocity, Vec3::new(-1.0, 0.0, 1.0));
        let before = b.position - a.position;
        c.advance(0.01);
        let (a, b2) = pair_states(Some(&c), state(0), state(1));
        assert!(((b2.position - a.position) - (before + b.velocity * 0.01)).norm() < 1e-15);
    }

    #[test]
    fn affine_rate_gives_the_homogeneous_velocity_field_to_free_particles_only() {
        let mut c = cell();
        let mut p = Particles::default();
        p.push_sphere(Vec3::new(1.0, 0.0, 1.0), 0.05, 1000.0, 0);
        p.push_sphere(Vec3::new(1.0, 0.0, 1.0), 0.05, 1000.0, 0);
        p.fixed[1] = DofMask::ALL;
        c.set_strain_rate(Vec3::new(0.0, 0.0, -0.1), &mut p);
        assert_eq!(p.velocity[0], Vec3::new(0.0, 0.0, -0.4 * 2.0 / 4.0));
        assert_eq!(p.velocity[1], Vec3::zeros());
        c.set_strain_rate(Vec3::zeros(), &mut p);
        assert_eq!(p.velocity[0], Vec3::zeros());
    }

    #[test]
    fn folded_coordinates_lie_in_the_cell() {
        let c = cell();
        for x in [-1.0, -1e-300, 0.0, 3.999_999, 4.0, 11.5, -7.25] {
            let u = c.folded(x - 1.0, 2);
            assert!((0.0..4.0).contains(&u), "{x} -> {u}");
        }
    }
}
