//! Properties that must hold for any input, checked on random ones
//! (proptest shrinks a failure to a small counter-example).

use bondlab::Vec3;
use bondlab::detect::{LawTable, NeighborList};
use bondlab::geometry::FrameTransport;
use bondlab::model::Particles;
use proptest::prelude::*;

fn unit(v: [f64; 3]) -> Option<Vec3> {
    let v = Vec3::from(v);
    (v.norm() > 1e-3).then(|| v.normalize())
}

struct Everything;
impl LawTable for Everything {
    fn sphere_law(&self, _: u16, _: u16) -> Option<u16> {
        Some(0)
    }
    fn wall_law(&self, _: u16, _: u16) -> Option<u16> {
        None
    }
}

proptest! {
    // A fixed seed: CI sees the same cases every run (failures found while
    // developing are kept in proptest-regressions/ and replayed first).
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261213),
        cases: 512,
        ..ProptestConfig::default()
    })]

    /// The frame transport is a rotation: it keeps lengths, carries the old
    /// normal onto the new one, and keeps in-plane vectors in the plane.
    #[test]
    fn frame_transport_is_a_rotation_onto_the_new_normal(
        old in prop::array::uniform3(-1.0f64..1.0),
        new in prop::array::uniform3(-1.0f64..1.0),
        v in prop::array::uniform3(-10.0f64..10.0),
        twist in -0.5f64..0.5,
    ) {
        let (Some(old), Some(new)) = (unit(old), unit(new)) else { return Ok(()) };
        // A normal turning by more than ~150 degrees in one step is far from
        // any DEM step, and near 180 degrees the smallest rotation is not
        // well defined (its formula divides by 1 + cos).
        prop_assume!(old.dot(&new) > -0.85);
        let t = FrameTransport::new(old, new, twist);
        let v = Vec3::from(v);
        // A few roundings of eps on each of a handful of products.
        let tol = 1e-14 * (1.0 + v.norm());
        prop_assert!((t.apply(v).norm() - v.norm()).abs() <= tol);
        // The division by 1 + cos >= 0.15 amplifies the roundings up to ~7x.
        prop_assert!((t.apply(old) - new).norm() <= 1e-14);
        let in_plane = v - old * old.dot(&v);
        prop_assert!(t.apply_tangential(in_plane).dot(&new).abs() <= tol);
    }

    /// The cell grid lists exactly the pairs a brute-force search finds,
    /// whatever the spread of positions and radii.
    #[test]
    fn the_cell_grid_finds_exactly_the_pairs_within_reach(
        spheres in prop::collection::vec(
            (prop::array::uniform3(-0.02f64..0.02), 0.0005f64..0.003), 2..60),
        skin in 0.0f64..0.002,
    ) {
        let mut p = Particles::default();
        for (x, r) in &spheres {
            p.push_sphere(Vec3::from(*x), *r, 1000.0, 0);
        }
        let mut list = NeighborList::new(skin, p.len(), &[]);
        list.rebuild(&p, &[], &Everything);
        let found: Vec<(u32, u32)> = list.pairs.iter().map(|c| (c.a, c.b)).collect();
        let mut brute = Vec::new();
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let reach = p.radius[i] + p.radius[j] + skin;
                if (p.position[j] - p.position[i]).norm_squared() <= reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        prop_assert_eq!(found, brute);
    }
}
