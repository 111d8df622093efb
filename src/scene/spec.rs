//! The typed form of a scene file, one struct per table. Every struct refuses
//! unknown keys.

use serde::Deserialize;

/// A whole scene.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Run length, time step, integrator, damping, gravity.
    pub simulation: SimulationSpec,
    /// Materials (mass properties), referred to by name.
    #[serde(default)]
    pub material: Vec<MaterialSpec>,
    /// Particles listed one by one.
    #[serde(default)]
    pub particle: Vec<ParticleSpec>,
    /// Particles generated on lattices.
    #[serde(default)]
    pub lattice: Vec<LatticeSpec>,
    /// Rigid planar walls.
    #[serde(default)]
    pub wall: Vec<WallSpec>,
    /// Frictional contact law for each pair of materials.
    #[serde(default)]
    pub contact_law: Vec<ContactLawSpec>,
    /// Bond law for each pair of materials that bonds.
    #[serde(default)]
    pub bond_law: Vec<BondLawSpec>,
    /// Which pairs are bonded.
    #[serde(default)]
    pub bonds: BondsSpec,
    /// Prescribed motions of particles.
    #[serde(default)]
    pub motion: Vec<MotionSpec>,
    /// What to record.
    #[serde(default)]
    pub output: OutputSpec,
    /// A periodic cell (any of the three axes), optionally deforming.
    #[serde(default)]
    pub periodic: Option<PeriodicSpec>,
}

/// The `[periodic]` table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicSpec {
    /// Which axes repeat: any of "x", "y", "z".
    pub axes: Vec<String>,
    /// Lower corner of the cell, m (components of non-periodic axes unused).
    pub min: [f64; 3],
    /// Upper corner of the cell, m.
    pub max: [f64; 3],
    /// Engineering strain rate of each periodic edge, 1/s: dL/dt = rate L0.
    #[serde(default)]
    pub strain_rate: [f64; 3],
    /// Whether the particles are given the homogeneous velocity field of the
    /// rate at the start, so the specimen follows the cell.
    #[serde(default = "yes")]
    pub affine: bool,
}

/// `[simulation]`. A key left out takes its value from
/// [`SimulationSpec::default`], the one place the defaults are written.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulationSpec {
    /// Number of steps (give this or `duration`).
    pub steps: Option<u64>,
    /// Simulated time, s (give this or `steps`).
    pub duration: Option<f64>,
    /// Time step, s, or "auto".
    pub time_step: TimeStepSpec,
    /// Fraction of the critical estimate used by "auto".
    pub safety_factor: f64,
    /// Accept a fixed time step above the critical estimate.
    pub allow_supercritical: bool,
    /// "velocity_verlet" (default) or "leapfrog".
    pub integrator: IntegratorSpec,
    /// Gravitational acceleration, m/s^2.
    #[serde(deserialize_with = "super::strict::array")]
    pub gravity: [f64; 3],
    /// Local damping coefficient in [0, 1).
    pub local_damping: f64,
    /// Whether local damping acts on gravity too.
    pub damp_gravity: bool,
    /// Where the increments of a step are measured: "current" (default),
    /// "midstep", "yade_scgeom" or "yade_scgeom_contact_point".
    pub increment_geometry: IncrementGeometrySpec,
    /// The forces of step 0 advance the histories by one increment from the
    /// velocities at step 0 (YADE's iteration 0).
    pub increment_at_setup: bool,
    /// Whether gravity enters the force of fixed degrees of freedom (YADE:
    /// no).
    pub gravity_on_fixed_dofs: bool,
    /// Steps at whose positions the neighbour list is rebuilt whatever the
    /// skin says (LIGGGHTS rebuilds at every `run` set-up).
    pub rebuild_at_steps: Vec<u64>,
    /// Steps at which a peer's `run` set-up is mirrored (LAMMPS: velocities
    /// set, forces recomputed without advancing histories).
    pub setup_at_steps: Vec<u64>,
    /// Steps at which a YADE stage starts: the step's forces see the coming
    /// interval's prescribed velocities.
    #[serde(default)]
    pub stage_at_steps: Vec<u64>,
    /// How orientations follow the spin: "exact" (default) or "richardson".
    pub orientation_update: OrientationUpdateSpec,
    /// The arithmetic of the velocity-Verlet kicks: "bondlab" (default),
    /// "lammps_sphere" or "lammps_bpm_sphere".
    pub kick_arithmetic: KickArithmeticSpec,
    /// The order in which the bond loads are added to the particles:
    /// "list" (default) or "lammps".
    pub bond_sum_order: BondSumOrderSpec,
    /// Neighbour-list skin, m (default: 0.2 times the smallest radius).
    pub skin: Option<f64>,
    /// Largest overlap allowed between generated particles, as a fraction of
    /// the smaller radius.
    pub max_initial_overlap: f64,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        SimulationSpec {
            steps: None,
            duration: None,
            time_step: TimeStepSpec::default(),
            safety_factor: 0.8,
            allow_supercritical: false,
            integrator: IntegratorSpec::default(),
            gravity: [0.0; 3],
            local_damping: 0.0,
            damp_gravity: true,
            increment_geometry: IncrementGeometrySpec::default(),
            increment_at_setup: false,
            gravity_on_fixed_dofs: true,
            rebuild_at_steps: Vec::new(),
            setup_at_steps: Vec::new(),
            stage_at_steps: Vec::new(),
            orientation_update: OrientationUpdateSpec::default(),
            kick_arithmetic: KickArithmeticSpec::default(),
            bond_sum_order: BondSumOrderSpec::default(),
            skin: None,
            max_initial_overlap: 1e-6,
        }
    }
}

fn yes() -> bool {
    true
}
fn one() -> f64 {
    1.0
}
fn none_name() -> String {
    "none".into()
}

/// A time step: a number of seconds or "auto".
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum TimeStepSpec {
    /// Fixed, s.
    Fixed(f64),
    /// "auto".
    Named(String),
}

impl Default for TimeStepSpec {
    fn default() -> Self {
        TimeStepSpec::Named("auto".into())
    }
}

/// Integrator names.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// Velocity Verlet.
    #[default]
    VelocityVerlet,
    /// Kick-drift leap-frog.
    Leapfrog,
}

/// LIGGGHTS's rolling friction models.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RollingSpec {
    /// None.
    #[default]
    None,
    /// epsd2.
    Epsd2,
    /// cdt.
    Cdt,
}

/// Names of [`crate::integrate::OrientationUpdate`].
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum OrientationUpdateSpec {
    /// exp(w dt).
    #[default]
    Exact,
    /// LAMMPS's Richardson update (fix nve/bpm/sphere).
    Richardson,
}

/// Names of [`crate::integrate::KickArithmetic`].
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum KickArithmeticSpec {
    /// v += (f / m) h dt.
    #[default]
    Bondlab,
    /// LAMMPS's fix nve/sphere order.
    LammpsSphere,
    /// LAMMPS's fix nve/bpm/sphere order.
    LammpsBpmSphere,
}

/// Names of [`crate::peers::lammps::BondSumOrder`].
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BondSumOrderSpec {
    /// bondlab's bond list.
    #[default]
    List,
    /// LAMMPS's bond list, reordered by its breaks.
    Lammps,
}

/// Names of [`crate::geometry::IncrementGeometry`].
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum IncrementGeometrySpec {
    /// End-of-step geometry (PFC, LIGGGHTS, LAMMPS).
    #[default]
    Current,
    /// Mid-step geometry.
    Midstep,
    /// YADE's ScGeom with `avoidGranularRatcheting`.
    YadeScgeom,
    /// YADE's ScGeom without it (contact-point velocities).
    YadeScgeomContactPoint,
}

/// A YADE material value: one for both materials of the law, or
/// `[first, second]` in the order of `materials`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum PerMaterial<T> {
    /// The same for both materials.
    Both(T),
    /// For `materials[0]` and `materials[1]`.
    Each([T; 2]),
}

impl<T: Copy> PerMaterial<T> {
    /// The values for `materials[0]` and `materials[1]`.
    pub fn pair(&self) -> [T; 2] {
        match *self {
            PerMaterial::Both(v) => [v, v],
            PerMaterial::Each(v) => v,
        }
    }
}

fn minus_one() -> PerMaterial<f64> {
    PerMaterial::Both(-1.0)
}
fn two() -> PerMaterial<f64> {
    PerMaterial::Both(2.0)
}
fn both_true() -> PerMaterial<bool> {
    PerMaterial::Both(true)
}
fn type_zero() -> PerMaterial<i64> {
    PerMaterial::Both(0)
}

/// `[[material]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name.
    pub name: String,
    /// Density, kg/m^3.
    pub density: f64,
}

/// Degrees of freedom: "all", "none", or a list of "x", "y", "z", "rx", "ry", "rz".
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum DofSpec {
    /// "all" or "none".
    Named(String),
    /// A list of names.
    List(Vec<String>),
}

/// `[[particle]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Centre, m.
    #[serde(deserialize_with = "super::strict::array")]
    pub position: [f64; 3],
    /// Radius, m.
    pub radius: f64,
    /// Material name.
    pub material: String,
    /// Initial velocity, m/s.
    #[serde(default, deserialize_with = "super::strict::array")]
    pub velocity: [f64; 3],
    /// Initial angular velocity, rad/s.
    #[serde(default, deserialize_with = "super::strict::array")]
    pub angular_velocity: [f64; 3],
    /// Fixed degrees of freedom.
    pub fixed: Option<DofSpec>,
}

/// Lattice kinds.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LatticeKind {
    /// Simple cubic: 6 neighbours.
    SimpleCubic,
    /// Face-centred cubic (cubic cells of four spheres): 12 neighbours.
    FaceCentredCubic,
    /// Hexagonal close packed (ABAB layers): 12 neighbours.
    HexagonalClosePacked,
}

/// `[[lattice]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Lattice kind.
    pub kind: LatticeKind,
    /// Centre of the first sphere, m.
    #[serde(deserialize_with = "super::strict::array")]
    pub origin: [f64; 3],
    /// Number of sites along x, y, z (for fcc: of cubic cells).
    #[serde(deserialize_with = "super::strict::array")]
    pub count: [u32; 3],
    /// Sphere radius, m.
    pub radius: f64,
    /// Distance between nearest centres, m (default: twice the radius).
    pub spacing: Option<f64>,
    /// Material name.
    pub material: String,
    /// Radii drawn uniformly in [radius (1 - spread), radius].
    #[serde(default)]
    pub radius_spread: f64,
    /// Seed of the radius draw.
    #[serde(default)]
    pub seed: u64,
}

/// One segment of prescribed motion.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Length of the segment, s (may be left out on the last: it then lasts forever).
    pub duration: Option<f64>,
    /// Velocity, m/s.
    #[serde(default, deserialize_with = "super::strict::array")]
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    #[serde(default, deserialize_with = "super::strict::array")]
    pub angular_velocity: [f64; 3],
}

/// `[[wall]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Name, used in `walls.csv`.
    pub name: String,
    /// A point on the plane, m.
    #[serde(deserialize_with = "super::strict::array")]
    pub point: [f64; 3],
    /// Normal, pointing to the particles' side (normalised on reading).
    #[serde(deserialize_with = "super::strict::array")]
    pub normal: [f64; 3],
    /// Material name.
    pub material: String,
    /// Velocity history; the wall is still after it ends.
    #[serde(default)]
    pub motion: Vec<SegmentSpec>,
}

/// `[[contact_law]]`: the frictional contact between two materials.
/// (Read once per scene: the size of the LAMMPS variant does not matter.)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactLawSpec {
    /// The linear contact.
    Linear {
        /// The two materials (order does not matter).
        materials: [String; 2],
        /// Effective modulus E*, Pa.
        modulus: f64,
        /// k_n / k_s.
        stiffness_ratio: f64,
        /// Friction coefficient.
        friction: f64,
    },
    /// LIGGGHTS 3.8.0 `model hooke tangential history` (optionally `cohesion sjkr`).
    LiggghtsHooke {
        /// The two materials.
        materials: [String; 2],
        /// Young's modulus Y of both materials, Pa.
        young: f64,
        /// Poisson's ratio nu of both materials.
        poisson: f64,
        /// Coefficient of restitution e, in (0, 1].
        restitution: f64,
        /// Friction coefficient.
        friction: f64,
        /// LIGGGHTS's `characteristicVelocity`, m/s.
        characteristic_velocity: f64,
        /// sjkr cohesion energy density, J/m^3 (0: no cohesion).
        #[serde(default)]
        cohesion_energy_density: f64,
        /// Rolling friction: "none" (default), "epsd2" or "cdt".
        #[serde(default)]
        rolling: RollingSpec,
        /// Rolling friction coefficient mu_r (with epsd2 or cdt).
        #[serde(default)]
        rolling_friction: f64,
        /// `limitForce on`: no tensile normal force.
        #[serde(default)]
        limit_force: bool,
        /// `tangential_damping` (on by default).
        #[serde(default = "yes")]
        tangential_damping: bool,
        /// `ktToKnUser on`: k_t = 2/7 k_n.
        #[serde(default)]
        kt_to_kn: bool,
    },
    /// LIGGGHTS 3.8.0 `model hertz tangential history` (optionally `cohesion sjkr`).
    LiggghtsHertz {
        /// The two materials.
        materials: [String; 2],
        /// Young's modulus Y of both materials, Pa.
        young: f64,
        /// Poisson's ratio nu of both materials.
        poisson: f64,
        /// Coefficient of restitution e, in (0, 1].
        restitution: f64,
        /// Friction coefficient.
        friction: f64,
        /// sjkr cohesion energy density, J/m^3 (0: no cohesion).
        #[serde(default)]
        cohesion_energy_density: f64,
        /// Rolling friction: "none" (default), "epsd2" or "cdt".
        #[serde(default)]
        rolling: RollingSpec,
        /// Rolling friction coefficient mu_r (with epsd2 or cdt).
        #[serde(default)]
        rolling_friction: f64,
        /// `limitForce on`: no tensile normal force.
        #[serde(default)]
        limit_force: bool,
        /// `tangential_damping` (on by default).
        #[serde(default = "yes")]
        tangential_damping: bool,
    },
    /// YADE 2023.02a FrictMat with `Law2_ScGeom_FrictPhys_CundallStrack`.
    YadeFrict {
        /// The two materials.
        materials: [String; 2],
        /// `young`, Pa.
        young: PerMaterial<f64>,
        /// `poisson`: YADE's k_s/k_n ratio, > 0.
        poisson: PerMaterial<f64>,
        /// `frictionAngle`, rad.
        friction_angle: PerMaterial<f64>,
    },
    /// YADE 2023.02a JCFpm, the frictional interaction (never cohesive: the
    /// cohesive one is the bond law).
    YadeJcfpm {
        /// The two materials.
        materials: [String; 2],
        /// `young`, Pa.
        young: PerMaterial<f64>,
        /// `poisson`: YADE's k_s/k_n ratio.
        poisson: PerMaterial<f64>,
        /// `frictionAngle`, rad.
        friction_angle: PerMaterial<f64>,
        /// `residualFrictionAngle`, rad (negative: the friction angle).
        #[serde(default = "minus_one")]
        residual_friction_angle: PerMaterial<f64>,
        /// Law2's `neverErase`: an interaction YADE would erase stays, with
        /// its initD.
        #[serde(default)]
        never_erase: bool,
    },
    /// LAMMPS (22 Jul 2025) `pair_style granular` with one `pair_coeff`.
    LammpsGranular {
        /// The two materials.
        materials: [String; 2],
        /// "hooke", "hertz" or "hertz/material".
        normal: String,
        /// k of hooke (N/m) or hertz (N/m^2).
        normal_stiffness: Option<f64>,
        /// E of hertz/material, Pa.
        young: Option<f64>,
        /// nu of hertz/material.
        poisson: Option<f64>,
        /// "velocity", "mass_velocity", "viscoelastic", "tsuji" or "coeff_restitution".
        damping: String,
        /// The normal model's damping coefficient.
        normal_damping: f64,
        /// "linear_nohistory", "linear_history" or "mindlin".
        tangential: String,
        /// k_t (N/m; mindlin: absent for LAMMPS's NULL, 8 G*).
        tangential_stiffness: Option<f64>,
        /// xt: the tangential damping is xt eta.
        tangential_damping: f64,
        /// mu.
        friction: f64,
        /// "none" (default) or "sds".
        #[serde(default = "none_name")]
        rolling: String,
        /// sds k_r, N/m.
        rolling_stiffness: Option<f64>,
        /// sds gamma_r.
        rolling_damping: Option<f64>,
        /// sds mu_r.
        rolling_friction: Option<f64>,
        /// "none" (default), "marshall" or "sds".
        #[serde(default = "none_name")]
        twisting: String,
        /// sds k_t, N m/rad.
        twisting_stiffness: Option<f64>,
        /// sds gamma_t.
        twisting_damping: Option<f64>,
        /// sds mu_t, m.
        twisting_friction: Option<f64>,
        /// `limit_damping`.
        #[serde(default)]
        limit_damping: bool,
    },
    /// LAMMPS (22 Jul 2025) classic `pair_style gran/hooke` (no history).
    LammpsGranHooke(ClassicSpec),
    /// LAMMPS (22 Jul 2025) classic `pair_style gran/hooke/history`.
    LammpsGranHookeHistory(ClassicSpec),
    /// LAMMPS (22 Jul 2025) classic `pair_style gran/hertz/history`.
    LammpsGranHertzHistory(ClassicSpec),
    /// No interaction: the materials pass through each other.
    None {
        /// The two materials.
        materials: [String; 2],
    },
}

/// The argument list of LAMMPS's classic granular pair styles, `pair_style
/// gran/... kn kt gamma_n gamma_t xmu dampflag [limit_damping]`, key by key.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassicSpec {
    /// The two materials.
    pub materials: [String; 2],
    /// kn: N/m (gran/hooke, gran/hooke/history) or N/m^2 (gran/hertz/history).
    pub kn: f64,
    /// kt, in kn's units; absent for LAMMPS's `NULL` (2/7 kn).
    pub kt: Option<f64>,
    /// gamma_n, 1/s.
    pub gamma_n: f64,
    /// gamma_t, 1/s; absent for LAMMPS's `NULL` (gamma_n / 2).
    pub gamma_t: Option<f64>,
    /// xmu, the friction coefficient.
    pub xmu: f64,
    /// dampflag: 1 (tangential damping on) or 0 (gamma_t = 0).
    pub dampflag: i64,
    /// The optional `limit_damping` keyword.
    #[serde(default)]
    pub limit_damping: bool,
}

/// A strength: a value, or a normal distribution drawn per bond.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum StrengthSpec {
    /// The same for every bond, Pa.
    Value(f64),
    /// Drawn per bond, truncated to positive values.
    Normal(NormalSpec),
}

/// A normal distribution.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// Mean, Pa.
    pub mean: f64,
    /// Standard deviation, Pa.
    pub std: f64,
}

/// Normal-force update of a bond.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum NormalUpdateSpec {
    /// Incremental (PFC).
    #[default]
    Incremental,
    /// From the distance at bonding.
    Absolute,
}

/// Which normal stress enters Mohr-Coulomb.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MohrCoulombStressSpec {
    /// Mean stress -F_n / A.
    #[default]
    Mean,
    /// Peripheral stress including beta_n's bending term.
    Peripheral,
}

/// `[[bond_law]]`: the bond between two materials. The elastic keys are
/// repeated in each variant rather than flattened into a shared struct,
/// because serde cannot refuse unknown keys through `flatten`.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum BondLawSpec {
    /// Potyondy & Cundall (2004).
    ParallelBond {
        /// The two materials.
        materials: [String; 2],
        /// Bond modulus E_b, Pa.
        modulus: f64,
        /// k_n / k_s of the bond.
        stiffness_ratio: f64,
        /// lambda: R_b = lambda min(R_A, R_B).
        #[serde(default = "one")]
        radius_multiplier: f64,
        /// Normal update.
        #[serde(default)]
        normal_update: NormalUpdateSpec,
        /// sigma_c, Pa.
        tensile_strength: StrengthSpec,
        /// tau_c, Pa.
        shear_strength: StrengthSpec,
    },
    /// Ding & Zhang (2014).
    DingZhang {
        /// The two materials.
        materials: [String; 2],
        /// Bond modulus E_b, Pa.
        modulus: f64,
        /// k_n / k_s of the bond.
        stiffness_ratio: f64,
        /// lambda.
        #[serde(default = "one")]
        radius_multiplier: f64,
        /// Normal update.
        #[serde(default)]
        normal_update: NormalUpdateSpec,
        /// sigma_t, Pa.
        tensile_strength: StrengthSpec,
        /// Cohesion c, Pa.
        cohesion: StrengthSpec,
        /// Bond friction angle, degrees, in [0, 90).
        friction_angle_deg: f64,
        /// Moment contribution to the normal stress, [0, 1].
        beta_n: f64,
        /// Moment contribution to the shear stress, [0, 1].
        beta_s: f64,
        /// Normal stress in Mohr-Coulomb.
        #[serde(default)]
        mohr_coulomb_stress: MohrCoulombStressSpec,
        /// Cap the Mohr-Coulomb normal stress at -sigma_t.
        #[serde(default = "yes")]
        tension_cap: bool,
    },
    /// YADE 2023.02a CohFrictMat with `Law2_ScGeom6D_CohFrictPhys_CohesionMoment`.
    YadeCohfrict {
        /// The two materials.
        materials: [String; 2],
        /// `young`, Pa.
        young: PerMaterial<f64>,
        /// `poisson`: YADE's k_s/k_n ratio.
        poisson: PerMaterial<f64>,
        /// `frictionAngle`, rad.
        friction_angle: PerMaterial<f64>,
        /// `normalCohesion`, Pa (adhesion = min * min(R)^2).
        normal_cohesion: PerMaterial<f64>,
        /// `shearCohesion`, Pa.
        shear_cohesion: PerMaterial<f64>,
        /// `alphaKr`.
        #[serde(default = "two")]
        alpha_kr: PerMaterial<f64>,
        /// `alphaKtw`.
        #[serde(default = "two")]
        alpha_ktw: PerMaterial<f64>,
        /// `etaRoll` (negative: elastic).
        #[serde(default = "minus_one")]
        eta_roll: PerMaterial<f64>,
        /// `etaTwist` (negative: elastic).
        #[serde(default = "minus_one")]
        eta_twist: PerMaterial<f64>,
        /// `fragile`.
        #[serde(default = "both_true")]
        fragile: PerMaterial<bool>,
        /// `momentRotationLaw`.
        moment_rotation_law: PerMaterial<bool>,
        /// Law2 `useIncrementalForm`.
        #[serde(default)]
        incremental_form: bool,
        /// `phys.unpMax` of the bonds, m (negative: no limit).
        #[serde(default)]
        unp_max: f64,
    },
    /// YADE 2023.02a JCFpm, the cohesive interaction made at step 0.
    YadeJcfpm {
        /// The two materials.
        materials: [String; 2],
        /// `young`, Pa.
        young: PerMaterial<f64>,
        /// `poisson`: YADE's k_s/k_n ratio.
        poisson: PerMaterial<f64>,
        /// `frictionAngle`, rad.
        friction_angle: PerMaterial<f64>,
        /// `residualFrictionAngle`, rad (negative: the friction angle).
        #[serde(default = "minus_one")]
        residual_friction_angle: PerMaterial<f64>,
        /// `tensileStrength`, Pa.
        tensile_strength: PerMaterial<f64>,
        /// `cohesion`, Pa.
        cohesion: PerMaterial<f64>,
        /// The materials' `type` (bonds only between equal types).
        #[serde(default = "type_zero", rename = "type")]
        material_type: PerMaterial<i64>,
        /// Law2's `neverErase`: a broken bond's interaction stays, with its
        /// initD, however far the spheres part.
        #[serde(default)]
        never_erase: bool,
    },
    /// LAMMPS (22 Jul 2025) `bond_style bpm/rotational` with `bond_coeff`.
    LammpsBpmRotational {
        /// The two materials.
        materials: [String; 2],
        /// Kr, N/m.
        kr: f64,
        /// Ks, N/m.
        ks: f64,
        /// Kt, N m/rad.
        kt: f64,
        /// Kb, N m/rad.
        kb: f64,
        /// Fcr, N.
        fcr: f64,
        /// Fcs, N.
        fcs: f64,
        /// Tct, N m.
        tct: f64,
        /// Tcb, N m.
        tcb: f64,
        /// gamma_n.
        #[serde(default)]
        gamma_n: f64,
        /// gamma_s.
        #[serde(default)]
        gamma_s: f64,
        /// gamma_r.
        #[serde(default)]
        gamma_r: f64,
        /// gamma_t.
        #[serde(default)]
        gamma_t: f64,
        /// `smooth` (LAMMPS's default: yes).
        #[serde(default = "yes")]
        smooth: bool,
        /// `normalize` (default: no).
        #[serde(default)]
        normalize: bool,
        /// `break` (default: yes).
        #[serde(default = "yes", rename = "break")]
        breaks: bool,
        /// `overlay/pair` (default: no).
        #[serde(default)]
        overlay_pair: bool,
    },
}

/// How bonds are made.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BondCreation {
    /// No bonds.
    #[default]
    None,
    /// Every pair whose gap is at most `gap_tolerance` and whose materials have a bond law.
    Gap,
    /// The pairs listed in `pairs`.
    Listed,
    /// Every pair closer than `detection_factor` (R_A + R_B) whose materials
    /// have a bond law: YADE's `interactionDetectionFactor` at iteration 0.
    DetectionFactor,
}

/// `[bonds]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondsSpec {
    /// How bonds are made.
    #[serde(default)]
    pub create: BondCreation,
    /// Largest gap d - R_A - R_B that is bonded, m.
    #[serde(default)]
    pub gap_tolerance: f64,
    /// For `"detection_factor"`: pairs with d <= factor (R_A + R_B) are
    /// bonded (YADE's test, on squares).
    pub detection_factor: Option<f64>,
    /// Listed pairs of particle ids.
    #[serde(default, deserialize_with = "super::strict::arrays")]
    pub pairs: Vec<[u32; 2]>,
    /// Seed of the per-bond strength draws.
    #[serde(default)]
    pub seed: u64,
}

/// A box of centres.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Lower corner, m.
    #[serde(deserialize_with = "super::strict::array")]
    pub min: [f64; 3],
    /// Upper corner, m.
    #[serde(deserialize_with = "super::strict::array")]
    pub max: [f64; 3],
}

/// `[[motion]]`: prescribed velocity of some particles.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Particle ids.
    #[serde(default)]
    pub particles: Vec<u32>,
    /// Or every particle whose centre lies in this box.
    pub select: Option<BoxSpec>,
    /// Driven degrees of freedom (default "all").
    pub dofs: Option<DofSpec>,
    /// Velocity history; still after it ends.
    pub segments: Vec<SegmentSpec>,
    /// Drive by mass instead of holding the velocity: the particles get this
    /// mass (kg) and are integrated as free ones, their velocity and spin set
    /// to each segment's when it starts (LAMMPS's `set atom ... vx ...
    /// omega ...` on atoms of mass 1e23).
    pub mass: Option<f64>,
    /// How the driven translations are placed: "integrated" (default,
    /// x += v dt each step), "from_segment_start" (x = x0 + v (n - n0) dt
    /// from the segment's first step n0, as `fix move linear` made for each
    /// LIGGGHTS or LAMMPS run) or "frozen" (x stays; the laws still see the
    /// velocity and spin).
    pub positions: Option<String>,
}

/// Pairs to record: "all", "bonds", "none" or a list.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum PairsSpec {
    /// "all", "bonds" or "none".
    Named(String),
    /// Pairs of ids.
    List(Vec<[u32; 2]>),
}

/// Particles to record: "all", "none" or a list.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ParticlesSpec {
    /// "all" or "none".
    Named(String),
    /// Ids.
    List(Vec<u32>),
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Record every this many steps (step 0 and the last step are always recorded).
    #[serde(default = "default_every")]
    pub every: u64,
    /// Pairs for `contacts.csv`.
    #[serde(default = "default_pairs")]
    pub pairs: PairsSpec,
    /// Particles for `particles.csv`.
    #[serde(default = "default_particles")]
    pub particles: ParticlesSpec,
    /// Write `energy.csv`.
    #[serde(default)]
    pub energy: bool,
}

fn default_every() -> u64 {
    100
}
fn default_pairs() -> PairsSpec {
    PairsSpec::Named("none".into())
}
fn default_particles() -> ParticlesSpec {
    ParticlesSpec::Named("none".into())
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            every: default_every(),
            pairs: default_pairs(),
            particles: default_particles(),
            energy: false,
        }
    }
}
