//! What exists in a scene: particles (structure of arrays), walls, materials
//! and prescribed motions. No physics here.

use crate::{Quat, Vec3};

/// A set of degrees of freedom: bits 0..3 are translations x, y, z and bits
/// 3..6 rotations about x, y, z.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DofMask(pub u8);

impl DofMask {
    /// No degree of freedom.
    pub const NONE: DofMask = DofMask(0);
    /// All six degrees of freedom.
    pub const ALL: DofMask = DofMask(0b11_1111);

    /// Whether translation along `axis` (0, 1, 2) is in the set.
    #[inline]
    pub fn translation(self, axis: usize) -> bool {
        self.0 & (1 << axis) != 0
    }
    /// Whether rotation about `axis` (0, 1, 2) is in the set.
    #[inline]
    pub fn rotation(self, axis: usize) -> bool {
        self.0 & (1 << (axis + 3)) != 0
    }
    /// Whether the set is empty.
    #[inline]
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// Parses one name: `x`, `y`, `z`, `rx`, `ry`, `rz`.
    pub fn from_name(name: &str) -> Option<DofMask> {
        let bit = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            "rx" => 3,
            "ry" => 4,
            "rz" => 5,
            _ => return None,
        };
        Some(DofMask(1 << bit))
    }
}

impl std::ops::BitOr for DofMask {
    type Output = DofMask;
    fn bitor(self, rhs: DofMask) -> DofMask {
        DofMask(self.0 | rhs.0)
    }
}

/// Mass properties and identity of a material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name used in the scene.
    pub name: String,
    /// Density, kg/m^3.
    pub density: f64,
}

/// One segment of a prescribed motion: constant velocity and angular velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionSegment {
    /// Time at which the segment ends, s (infinite for the last one if open).
    pub end_time: f64,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec3,
}

/// A piecewise-constant velocity history. After the last segment the body is
/// held still.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Schedule {
    /// Segments in time order.
    pub segments: Vec<MotionSegment>,
    /// Driven by mass rather than held: the particles are integrated as
    /// free ones, and their velocity and spin are only set to a segment's
    /// when it starts (a peer's `set` of the velocity on a very massive
    /// particle, as LAMMPS's cases drive their atoms).
    pub set_at_segment_start: bool,
    /// How the driven translations are placed.
    pub placement: Placement,
}

/// How a schedule places the translations it drives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Placement {
    /// x += v dt each step (the drift).
    #[default]
    Integrated,
    /// x(n) = x(n0) + v ((n - n0) dt), n0 the segment's first step:
    /// LIGGGHTS's and LAMMPS's `fix move linear`, made afresh for each run.
    FromSegmentStart,
    /// x stays where it started while the laws see the velocity and spin:
    /// a LIGGGHTS atom given a velocity but in no integrating fix.
    Frozen,
}

impl Placement {
    /// Name used in scenes.
    pub fn name(self) -> &'static str {
        match self {
            Placement::Integrated => "integrated",
            Placement::FromSegmentStart => "from_segment_start",
            Placement::Frozen => "frozen",
        }
    }
}

impl Schedule {
    /// The segment that holds time `t` (the number of segments once over).
    pub fn segment_index(&self, t: f64) -> usize {
        self.segments
            .iter()
            .position(|s| t < s.end_time)
            .unwrap_or(self.segments.len())
    }
    /// Velocity and angular velocity at time `t`.
    pub fn at(&self, t: f64) -> (Vec3, Vec3) {
        for s in &self.segments {
            if t < s.end_time {
                return (s.velocity, s.angular_velocity);
            }
        }
        (Vec3::zeros(), Vec3::zeros())
    }
}

/// All particles, as a structure of arrays indexed by particle id.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Moment of inertia of the sphere (2/5 m r^2), kg m^2.
    pub inertia: Vec<f64>,
    /// Index into the scene's materials.
    pub material: Vec<u16>,
    /// Centre position, m.
    pub position: Vec<Vec3>,
    /// Velocity, m/s (leap-frog: at the half step before the current one).
    pub velocity: Vec<Vec3>,
    /// Orientation, body to global.
    pub orientation: Vec<Quat>,
    /// Angular velocity, rad/s (same time convention as `velocity`).
    pub angular_velocity: Vec<Vec3>,
    /// Force from contacts, bonds and gravity at the current step, N.
    pub force: Vec<Vec3>,
    /// Torque about the centre from contacts and bonds, N m.
    pub torque: Vec<Vec3>,
    /// Degrees of freedom not integrated from forces: their velocity is kept
    /// as set, or as the particle's schedule says.
    pub fixed: Vec<DofMask>,
    /// Index into [`crate::engine::Simulation::schedules`] of the motion that
    /// drives the fixed degrees of freedom, if any.
    pub schedule: Vec<Option<u32>>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.radius.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }
    /// Adds a sphere at rest with the given radius and density; returns its id.
    pub fn push_sphere(&mut self, position: Vec3, radius: f64, density: f64, material: u16) -> usize {
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * radius * radius);
        self.material.push(material);
        self.position.push(position);
        self.velocity.push(Vec3::zeros());
        self.orientation.push(Quat::identity());
        self.angular_velocity.push(Vec3::zeros());
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.fixed.push(DofMask::NONE);
        self.schedule.push(None);
        self.len() - 1
    }
}

/// A rigid infinite plane. Particles touch it from the side its normal
/// points to.
#[derive(Clone, Debug)]
pub struct Wall {
    /// Name from the scene, used in `walls.csv`.
    pub name: String,
    /// A point on the plane, m (moves with the wall).
    pub point: Vec3,
    /// Unit normal pointing to the particles' side.
    pub normal: Vec3,
    /// Index into the scene's materials.
    pub material: u16,
    /// Prescribed velocity history.
    pub schedule: Schedule,
    /// Velocity over the step that brought the wall where it is, m/s.
    pub velocity: Vec3,
    /// Force the particles apply on the wall at the current step, N.
    pub force: Vec3,
}
