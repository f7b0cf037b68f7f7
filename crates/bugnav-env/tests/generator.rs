//! Acceptance tests of the environment generator (issue 4).

use bugnav_env::astar::{AStarOptions, shortest_path};
use bugnav_env::generator::{GeneratorError, GeneratorParams, generate, layout};
use bugnav_sim::World;
use bugnav_sim::seeds::fnv1a;

#[test]
fn a_thousand_consecutive_seeds_give_connected_maps_with_clear_endpoints() {
    let p = GeneratorParams::default();
    let mut lengths = Vec::new();
    for seed in 0..1000 {
        let map = generate(&p, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let len = shortest_path(&map, &AStarOptions::AS_RUN)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        lengths.push(len);
        let world = World::new(map);
        for (what, p) in [
            ("start", world.map.start_position()),
            ("target", world.map.target_position()),
        ] {
            let clearance = world.wall_clearance(p);
            assert!(
                clearance >= 1.0,
                "seed {seed}: {what} only {clearance:.2} m from a wall"
            );
        }
    }
    // The straight line from start to target is 13.4 m; A* paths are at least that.
    assert!(lengths.iter().all(|l| *l >= 13.4), "{lengths:?}");
    let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
    assert!(mean > 14.0 && mean < 25.0, "mean A* length {mean}");
}

#[test]
fn generation_is_deterministic_and_pinned() {
    let p = GeneratorParams::default();
    let hashes: Vec<u64> = (0..3)
        .map(|s| fnv1a(generate(&p, s).unwrap().to_toml().as_bytes()))
        .collect();
    assert_eq!(
        hashes,
        (0..3)
            .map(|s| fnv1a(generate(&p, s).unwrap().to_toml().as_bytes()))
            .collect::<Vec<_>>()
    );
    // Pinned: a change here changes every generated study. Update only on purpose.
    assert_eq!(hashes, PINNED, "generator output changed");
    assert_ne!(hashes[0], hashes[1]);
}
const PINNED: [u64; 3] = [
    17_529_444_251_135_471_816,
    11_726_552_683_053_205_323,
    764_542_869_907_129_210,
];

#[test]
fn corridor_walls_sit_on_the_papers_lattice() {
    // Corridor cells are 20 px, dilated by 4 px: their walls lie on pixel rows/columns
    // 16 and 3 (mod 20), 27 px (2.7 m) apart centre to centre, i.e. corridors 2.3-2.5 m
    // wide once the walls are 0.2-0.4 m thick (as-run 6.1, verified there on the
    // authors' 209 images). The clearance squares (41 px around the cell centres 20k + 10)
    // add walls on 10 (mod 20).
    let p = GeneratorParams::default();
    for seed in 0..50 {
        let l = layout(&p, seed).unwrap();
        let ring = &l.corridor_walls;
        assert!(ring.blocked_count() > 100, "seed {seed}: no corridor walls");
        let lattice = |k: usize| matches!(k % 20, 16 | 3 | 10) || k == 0 || k == 139;
        for j in 0..ring.height {
            for i in 0..ring.width {
                if ring.get(i, j).blocked() {
                    assert!(
                        lattice(i) || lattice(j),
                        "seed {seed}: corridor wall pixel ({i}, {j}) off the lattice"
                    );
                }
            }
        }
        // Rooms, doors and the border only add to or cut these walls.
        assert!(l.walls.blocked_count() > 0);
        let corridors = l.corridor_cells.iter().filter(|c| **c).count();
        assert!(
            corridors as f64 / 49.0 > 0.4 && corridors <= 49,
            "seed {seed}: {corridors} corridor cells"
        );
    }
}

#[test]
fn rooms_and_doors_appear() {
    // Over 50 maps: doors cut the corridor walls (some ring pixels end up free) and large
    // rooms get dividers (wall pixels that are neither ring nor border).
    let p = GeneratorParams::default();
    let (mut with_doors, mut with_dividers) = (0, 0);
    for seed in 0..50 {
        let l = layout(&p, seed).unwrap();
        let (ring, walls) = (&l.corridor_walls, &l.walls);
        let inner = |i: usize, j: usize| i >= 3 && j >= 3 && i < 137 && j < 137;
        let cut = (0..140)
            .flat_map(|j| (0..140).map(move |i| (i, j)))
            .any(|(i, j)| inner(i, j) && ring.get(i, j).blocked() && !walls.get(i, j).blocked());
        let divider = (0..140)
            .flat_map(|j| (0..140).map(move |i| (i, j)))
            .any(|(i, j)| inner(i, j) && walls.get(i, j).blocked() && !ring.get(i, j).blocked());
        with_doors += usize::from(cut);
        with_dividers += usize::from(divider);
    }
    assert!(with_doors >= 45, "only {with_doors} of 50 maps have doors");
    assert!(
        with_dividers >= 25,
        "only {with_dividers} of 50 maps have room dividers"
    );
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let bad = GeneratorParams {
        corridor_density: 1.5,
        ..GeneratorParams::default()
    };
    let e = generate(&bad, 0).unwrap_err();
    assert!(
        matches!(e, GeneratorError::Parameter("corridor_density", _)),
        "{e}"
    );
    let bad = GeneratorParams {
        start: ([-9.0, 0.0], 0.0),
        ..GeneratorParams::default()
    };
    assert!(generate(&bad, 0).unwrap_err().to_string().contains("start"));
}
