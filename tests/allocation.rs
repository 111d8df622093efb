//! The step loop does not allocate once warmed up: neighbour rebuilds, the
//! parallel pair loops and the integrator reuse their buffers. Counted with
//! a global allocator, over steps that rebuild the neighbour list, with the
//! stepping thread inside rayon's pool as the `bondlab` binary runs it (a
//! caller outside the pool hands every parallel loop to rayon's injector
//! queue, which allocates a block every few dozen loops: rayon's, not ours).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A bonded hcp block (more than one chunk of pairs, so the parallel path
/// runs) whose top is pushed down, under an unbonded hcp layer of another
/// material (its next three layers, from 10 x sqrt(2/3) x 2 mm up) in which two grains
/// are driven into the block, so contacts carry load and the neighbour list
/// is rebuilt.
const SCENE: &str = r#"
[simulation]
steps = 1
time_step = "auto"
safety_factor = 0.5
skin = 2e-5
gravity = [0.0, 0.0, -9.81]
local_damping = 0.3

[[material]]
name = "rock"
density = 2600.0

[[material]]
name = "grain"
density = 2600.0

[[lattice]]
kind = "hexagonal_close_packed"
origin = [0.0, 0.0, 0.0]
count = [12, 12, 10]
radius = 1e-3
material = "rock"

[[lattice]]
kind = "hexagonal_close_packed"
origin = [0.0, 0.0, 0.016329931618554522]
count = [12, 12, 3]
radius = 1e-3
material = "grain"

[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5

[[contact_law]]
law = "linear"
materials = ["rock", "grain"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5

[[contact_law]]
law = "linear"
materials = ["grain", "grain"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5

[[bond_law]]
law = "ding_zhang"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
tensile_strength = 5e6
cohesion = 10e6
friction_angle_deg = 30.0
beta_n = 0.5
beta_s = 0.5

[bonds]
create = "gap"
gap_tolerance = 1e-8

[[motion]]
select = { min = [-1.0, -1.0, -1e-4], max = [1.0, 1.0, 1e-4] }
segments = [{ velocity = [0.0, 0.0, 0.0] }]

[[motion]]
select = { min = [-1.0, -1.0, 0.0145], max = [1.0, 1.0, 0.0150] }
segments = [{ velocity = [0.0, 0.0, -0.5] }]

[[motion]]
particles = [1440, 1455]
segments = [{ velocity = [0.0, 0.0, -0.2] }]
"#;

#[test]
fn stepping_allocates_nothing_once_warmed_up() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    pool.install(stepping_in_the_pool);
}

fn stepping_in_the_pool() {
    let mut b = bondlab::scene::Scene::parse(SCENE).unwrap().build(false).unwrap();
    assert!(
        b.sim.bond_count() > 2048,
        "want several chunks of bonds, got {}",
        b.sim.bond_count()
    );
    // Warm up: buffers reach their working sizes.
    for _ in 0..300 {
        b.sim.advance().unwrap();
    }
    let rebuilds_before = b.sim.neighbors.rebuilds;
    let pairs_before = b.sim.neighbors.pairs.len();
    ALLOCATIONS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    for _ in 0..300 {
        b.sim.advance().unwrap();
        b.sim.breaks.clear();
    }
    COUNTING.store(false, Ordering::Relaxed);
    let allocations = ALLOCATIONS.load(Ordering::Relaxed);
    let rebuilds = b.sim.neighbors.rebuilds - rebuilds_before;
    println!(
        "300 steps: {allocations} allocations, {rebuilds} rebuilds, candidates {pairs_before} -> {}",
        b.sim.neighbors.pairs.len()
    );
    assert!(
        rebuilds >= 2,
        "the neighbour list must be rebuilt while counting, was {rebuilds} times"
    );
    let touching = b
        .sim
        .neighbors
        .pairs
        .iter()
        .filter(|c| b.sim.pair_kinematics(c.a as usize, c.b as usize).overlap > 0.0)
        .count();
    assert!(
        touching > 0 && pairs_before > 1024,
        "contacts must be in play: {touching} touching of {pairs_before}"
    );
    assert_eq!(allocations, 0);
}
