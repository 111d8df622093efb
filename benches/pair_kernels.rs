//! Criterion benchmarks of the per-pair kernels the step loops spend their
//! time in (docs/performance.md): the sphere-sphere kinematics, the linear
//! contact law and the Ding & Zhang bond law, each on a fixed, loaded pair.
//! Written against the public API only (`bondlab::geometry`,
//! the `bondlab::laws::{ContactLaw, BondLaw}` traits), so that it ports as the
//! laws' interface changes.
//!
//!     cargo bench --bench pair_kernels            # all
//!     cargo bench --bench pair_kernels -- linear  # one group

use std::hint::black_box;

use bondlab::Vec3;
use bondlab::geometry::{BodyState, PairKinematics, YadeGeometry, sphere_sphere};
use bondlab::laws::parallel_bond::BondElastic;
use bondlab::laws::{
    BondLaw, BondState, ContactLaw, DingZhang, Linear, LinearState, NormalStressForShear, NormalUpdate,
};
use criterion::{Criterion, criterion_group, criterion_main};

/// Two 1 mm spheres of the benchmark scenes, overlapping by 1 um, sliding
/// and spinning relative to each other.
fn pair() -> (BodyState, BodyState) {
    let a = BodyState {
        position: Vec3::zeros(),
        velocity: Vec3::new(0.01, 0.0, -0.02),
        angular_velocity: Vec3::new(0.0, 3.0, 1.0),
        radius: 1.0e-3,
        mass: 1.1e-5,
    };
    let b = BodyState {
        position: Vec3::new(1.999e-3, 1.0e-6, 0.0),
        velocity: Vec3::new(-0.01, 0.02, 0.0),
        angular_velocity: Vec3::new(2.0, 0.0, -1.0),
        radius: 1.0e-3,
        mass: 1.1e-5,
    };
    (a, b)
}

fn kinematics(dt: f64) -> PairKinematics<'static> {
    let (a, b) = pair();
    sphere_sphere(&a, &b, Some(Vec3::new(1.0, 0.0, 1.0e-4).normalize()), dt, true)
}

fn bench_kinematics(c: &mut Criterion) {
    let (a, b) = pair();
    let old = Some(Vec3::new(1.0, 0.0, 1.0e-4).normalize());
    c.bench_function("kinematics/sphere_sphere", |bench| {
        bench.iter(|| sphere_sphere(black_box(&a), black_box(&b), black_box(old), black_box(1.0e-7), true))
    });
}

fn bench_linear(c: &mut Criterion) {
    let law = Linear {
        modulus: 1.0e8,
        stiffness_ratio: 2.5,
        friction: 0.5,
    };
    let kin = kinematics(1.2e-6);
    let start = LinearState {
        shear_force: Vec3::new(0.0, 1.0e-3, 2.0e-3),
    };
    c.bench_function("linear/apply", |bench| {
        bench.iter(|| {
            let mut state = start;
            black_box(law.apply(black_box(&kin), &YadeGeometry::IDENTITY, &mut state))
        })
    });
}

fn bench_ding_zhang(c: &mut Criterion) {
    let law = DingZhang {
        elastic: BondElastic {
            modulus: 10.0e9,
            stiffness_ratio: 2.5,
            radius_multiplier: 1.0,
            normal_update: NormalUpdate::Incremental,
        },
        beta_n: 0.4,
        beta_s: 0.4,
        tan_friction: 30.0_f64.to_radians().tan(),
        normal_stress: NormalStressForShear::Mean,
        tension_cap: true,
    };
    let kin = kinematics(7.5e-8);
    // a loaded, intact bond: strengths far above its stresses
    let mut start = BondState::new(2.0e-3, 10.0e6, 20.0e6);
    start.normal_force = -5.0;
    start.shear_force = Vec3::new(0.0, 0.5, -0.2);
    start.bending_moment = Vec3::new(0.0, 1.0e-4, 0.0);
    start.twist_moment = 2.0e-5;
    c.bench_function("ding_zhang/apply", |bench| {
        bench.iter(|| {
            let mut state = start;
            black_box(law.apply(black_box(&kin), &YadeGeometry::IDENTITY, &mut state))
        })
    });
}

criterion_group!(kernels, bench_kinematics, bench_linear, bench_ding_zhang);
criterion_main!(kernels);
