//! The cell-list neighbour search finds exactly the pairs a brute-force search finds, with
//! and without periodic axes.

mod common;

use glam::DVec2;
use tangent::cpu::neighbours::NeighbourLists;
use tangent::sph::domain::Domain;
use tangent::sph::mbt::within;

fn points(n: usize, domain: &Domain, seed: u64) -> Vec<DVec2> {
    let mut rand = common::uniform(seed);
    (0..n)
        .map(|_| domain.min + DVec2::new(rand(), rand()) * domain.size())
        .collect()
}

#[test]
fn cell_lists_equal_brute_force() {
    for periodic in [[false, false], [true, false], [false, true], [true, true]] {
        let domain = Domain {
            min: DVec2::new(-0.3, 0.1),
            max: DVec2::new(0.7, 0.6),
            periodic,
        };
        let radius = 0.061;
        let p = points(
            1500,
            &domain,
            7 + periodic[0] as u64 * 2 + periodic[1] as u64,
        );
        let nl = NeighbourLists::build(&domain, radius, &p, 128).expect("capacity");
        for i in 0..p.len() {
            let brute: Vec<u32> = (0..p.len())
                .filter(|&j| j != i && within(domain.min_image(p[i] - p[j]), radius))
                .map(|j| j as u32)
                .collect();
            assert_eq!(nl.of(i), &brute[..], "periodic {periodic:?}, particle {i}");
        }
    }
}

#[test]
fn overflow_is_reported() {
    let domain = Domain {
        min: DVec2::ZERO,
        max: DVec2::ONE,
        periodic: [false; 2],
    };
    let p = vec![DVec2::splat(0.5); 40];
    let err = NeighbourLists::build(&domain, 0.1, &p, 16).unwrap_err();
    assert_eq!((err.particle, err.found, err.capacity), (0, 39, 16));
}
