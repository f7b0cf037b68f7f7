//! A* against an independent brute-force Dijkstra, and against geometry.

use bugnav_core::geometry::double::Vec2;
use bugnav_env::astar::{AStarOptions, grid_path_length, path_between, shortest_path};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_mapio::{Cell, Grid};
use proptest::prelude::*;

/// Textbook Dijkstra with a linear scan for the minimum and its own neighbour rules.
fn dijkstra(
    grid: &Grid,
    from: (usize, usize),
    to: (usize, usize),
    corner_cutting: bool,
) -> Option<f64> {
    let (w, h) = (grid.width as i64, grid.height as i64);
    let free = |i: i64, j: i64| {
        i >= 0 && j >= 0 && i < w && j < h && grid.get(i as usize, j as usize) == Cell::Free
    };
    let n = grid.cells.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    if !free(from.0 as i64, from.1 as i64) || !free(to.0 as i64, to.1 as i64) {
        return None;
    }
    dist[from.1 * grid.width + from.0] = 0.0;
    loop {
        let u = (0..n)
            .filter(|&k| !done[k] && dist[k].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))?;
        if u == to.1 * grid.width + to.0 {
            return Some(dist[u]);
        }
        done[u] = true;
        let (i, j) = ((u % grid.width) as i64, (u / grid.width) as i64);
        for di in -1..=1i64 {
            for dj in -1..=1i64 {
                if (di, dj) == (0, 0) || !free(i + di, j + dj) {
                    continue;
                }
                if di != 0 && dj != 0 && !corner_cutting && !free(i + di, j) && !free(i, j + dj) {
                    continue;
                }
                let v = ((j + dj) * w + i + di) as usize;
                let cost = if di != 0 && dj != 0 { 2f64.sqrt() } else { 1.0 };
                if dist[u] + cost < dist[v] {
                    dist[v] = dist[u] + cost;
                }
            }
        }
    }
}

fn arb_grid() -> impl Strategy<Value = Grid> {
    (2usize..25, 2usize..25).prop_flat_map(|(w, h)| {
        prop::collection::vec(prop::bool::weighted(0.3), w * h).prop_map(move |bits| {
            let mut g = Grid::new(w, h, 0.1, [0.0, 0.0]);
            for (k, b) in bits.into_iter().enumerate() {
                if b {
                    g.cells[k] = Cell::Occupied;
                }
            }
            g
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]
    #[test]
    fn astar_equals_brute_force_dijkstra(g in arb_grid(), a in (0usize..25, 0usize..25), b in (0usize..25, 0usize..25), cut in any::<bool>()) {
        let from = (a.0 % g.width, a.1 % g.height);
        let to = (b.0 % g.width, b.1 % g.height);
        let x = grid_path_length(&g, from, to, cut);
        let y = dijkstra(&g, from, to, cut);
        match (x, y) {
            (Some(x), Some(y)) => prop_assert!((x - y).abs() < 1e-9, "A* {} vs Dijkstra {}", x, y),
            (None, None) => {}
            _ => prop_assert!(false, "A* {:?} vs Dijkstra {:?}", x, y),
        }
    }
}

#[test]
fn empty_map_gives_the_straight_line_up_to_the_grid() {
    let g = Grid::new(100, 100, 0.1, [0.0, 0.0]);
    let opts = AStarOptions::AS_RUN;
    let at = |x: f64, y: f64| Vec2::new(x, y);
    // Along an axis and along the diagonal, 8-connected paths are straight.
    assert!((path_between(&g, at(0.55, 0.55), at(8.55, 0.55), &opts).unwrap() - 8.0).abs() < 1e-9);
    assert!(
        (path_between(&g, at(0.55, 0.55), at(8.55, 8.55), &opts).unwrap() - 8.0 * 2f64.sqrt())
            .abs()
            < 1e-9
    );
    // In general within the 8-connected detour (at most 8.24 %) and one cell.
    for (x, y) in [(9.0, 2.0), (3.3, 7.7), (9.9, 9.1), (0.2, 5.0)] {
        let d = path_between(&g, at(0.05, 0.05), at(x, y), &opts).unwrap();
        let (dx, dy) = (x - 0.05f64, y - 0.05f64);
        let e = (dx * dx + dy * dy).sqrt();
        assert!(
            d >= e - 0.15 && d <= e * 1.0824 + 0.15,
            "({x}, {y}): A* {d} vs straight {e}"
        );
    }
}

#[test]
fn padding_only_lengthens_paths() {
    for seed in 0..10 {
        let map = generate(&GeneratorParams::default(), seed).unwrap();
        let as_run = shortest_path(&map, &AStarOptions::AS_RUN).unwrap();
        let padded = shortest_path(&map, &AStarOptions::PAPER).unwrap();
        assert!(
            padded >= as_run - 1e-9,
            "seed {seed}: padded {padded} < {as_run}"
        );
    }
}
