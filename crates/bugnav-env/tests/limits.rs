//! Resource limits of rasters, A* and conversions: refused before allocating, linear work
//! where the old code was quadratic, and the same results as before on ordinary inputs.

use bugnav_core::rng::Pcg32;
use std::path::{Path, PathBuf};
use std::time::Instant;

use bugnav_env::astar::{AStarError, AStarOptions, MAX_ASTAR_CELLS, shortest_path};
use bugnav_env::load::{ExportOptions, ImportOptions, input_files, load_map, save_map_to};
use bugnav_env::raster::{inflate, inflate_brute, map_from_grid, rasterize, walls_from_grid};
use bugnav_mapio::grid::MAX_GRID_CELLS;
use bugnav_mapio::{Cell, Endpoints, Grid};
use bugnav_sim::Map;
use bugnav_sim::map::{MAX_WALLS, Wall};

/// A bound that only a hang exceeds (the refusals take milliseconds; what they replace
/// ran for hours or ran out of memory): a hang detector, not a speed target, so generous
/// enough for a loaded machine.
const HANG: std::time::Duration = std::time::Duration::from_secs(60);

fn example(name: &str) -> Map {
    Map::load(format!(
        "{}/../../examples/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bugnav-env-limits-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn random_grid(rng: &mut Pcg32, w: usize, h: usize, density: u64) -> Grid {
    let mut g = Grid::new(w, h, 0.1, [-1.0, 2.0]);
    for c in g.cells.iter_mut() {
        *c = match rng.below(100) as u64 {
            x if x < density => Cell::Occupied,
            x if x < density + 3 => Cell::Unknown,
            _ => Cell::Free,
        };
    }
    g
}

#[test]
fn inflation_equals_stamping_every_disc() {
    let mut rng = Pcg32::new(11);
    for case in 0..300 {
        let (w, h) = (1 + rng.below(40) as usize, 1 + rng.below(40) as usize);
        let g = random_grid(&mut rng, w, h, [0, 1, 2, 10, 40][case % 5]);
        // Radii on and around whole and diagonal cell distances, and beyond the raster.
        let base = [
            0.0,
            0.05,
            0.1,
            0.3,
            0.5,
            std::f64::consts::SQRT_2,
            5f64.sqrt(),
            3.7,
        ];
        let k = base[case % base.len()] + [0.0, 1e-12, -1e-12, 0.1][case / 8 % 4];
        // (The reference's work grows with the radius squared: at most past the
        // diagonal of these 4 x 4 m rasters.)
        for r in [k * 0.1, k, 10.0 * k, 6.0] {
            assert_eq!(
                inflate(&g, r),
                inflate_brute(&g, r),
                "case {case}, radius {r}"
            );
        }
        assert_eq!(inflate(&g, 1e300), inflate_brute(&g, 6.0), "case {case}");
    }
}

#[test]
fn a_huge_inflation_blocks_everything_at_once() {
    let map = example("generated/seed_0.toml");
    let g = rasterize(&map, 0.1).unwrap();
    let t = Instant::now();
    let all = inflate(&g, 1e300);
    assert!(t.elapsed() < HANG);
    assert_eq!(all.blocked_count(), all.cells.len());
    assert_eq!(all, inflate_brute(&g, 30.0)); // beyond the 14 m raster's diagonal
    let opts = AStarOptions {
        inflation: 1e300,
        ..AStarOptions::AS_RUN
    };
    assert!(matches!(
        shortest_path(&map, &opts),
        Err(AStarError::Blocked("start", ..))
    ));
}

/// The decomposition as it was written first (quadratic in the runs of a row): the
/// reference the linear one must equal, box for box.
fn walls_reference(grid: &Grid, thickness: Option<f64>) -> Vec<Wall> {
    let runs_of = |j: usize| {
        let mut runs = Vec::new();
        let mut i = 0;
        while i < grid.width {
            if grid.get(i, j).blocked() {
                let start = i;
                while i < grid.width && grid.get(i, j).blocked() {
                    i += 1;
                }
                runs.push((start, i));
            } else {
                i += 1;
            }
        }
        runs
    };
    let mut open: Vec<(usize, usize, usize)> = Vec::new();
    let mut rects = Vec::new();
    for j in 0..=grid.height {
        let runs = if j < grid.height {
            runs_of(j)
        } else {
            Vec::new()
        };
        let mut next = Vec::new();
        for &(i0, i1, j0) in &open {
            if runs.contains(&(i0, i1)) {
                next.push((i0, i1, j0));
            } else {
                rects.push((i0, i1, j0, j));
            }
        }
        for &(i0, i1) in &runs {
            if !next.iter().any(|&(a, b, _)| (a, b) == (i0, i1)) {
                next.push((i0, i1, j));
            }
        }
        open = next;
    }
    rects.sort_by_key(|&(i0, _, j0, _)| (j0, i0));
    let r = grid.resolution;
    rects
        .into_iter()
        .map(|(i0, i1, j0, j1)| {
            let (w, h) = ((i1 - i0) as f64 * r, (j1 - j0) as f64 * r);
            let center = [
                grid.origin[0] + (i0 as f64) * r + w / 2.0,
                grid.origin[1] + (j0 as f64) * r + h / 2.0,
            ];
            let t = thickness.unwrap_or(0.0);
            Wall::Box {
                center,
                size: [w.max(t), h.max(t)],
                angle: 0.0,
            }
        })
        .collect()
}

#[test]
fn linear_decomposition_equals_the_first_one() {
    let mut rng = Pcg32::new(5);
    for case in 0..400 {
        let (w, h) = (1 + rng.below(30) as usize, 1 + rng.below(30) as usize);
        let g = random_grid(&mut rng, w, h, [5, 30, 60, 97][case % 4]);
        let t = [None, Some(0.25)][case % 2];
        assert_eq!(
            walls_from_grid(&g, t),
            walls_reference(&g, t),
            "case {case}"
        );
    }
    for seed in 0..4 {
        let g = rasterize(&example(&format!("generated/seed_{seed}.toml")), 0.1).unwrap();
        assert_eq!(walls_from_grid(&g, None), walls_reference(&g, None));
    }
}

#[test]
fn a_raster_of_too_many_boxes_is_refused_quickly() {
    // A 2000 x 2000 checkerboard: 2 million boxes, beyond MAX_WALLS.
    let mut g = Grid::new(2000, 2000, 0.01, [-10.0, -10.0]);
    for j in 0..2000 {
        for i in 0..2000 {
            if (i + j) % 2 == 0 {
                g.set(i, j, Cell::Occupied);
            }
        }
    }
    let ends = Endpoints {
        start: Some(([0.0, 0.0], 0.0)),
        target: Some([1.0, 1.0]),
    };
    let t = Instant::now();
    let e = map_from_grid(&g, &ends, None, "board", "board.pgm").unwrap_err();
    assert!(t.elapsed() < HANG);
    assert_eq!(e.origin, "board.pgm");
    assert!(e.message.contains(&MAX_WALLS.to_string()), "{e}");
    // The linear decomposition itself copes with the whole board.
    let t = Instant::now();
    assert_eq!(walls_from_grid(&g, None).len(), 2_000_000);
    assert!(t.elapsed() < HANG);
}

#[test]
fn rasters_beyond_the_coordinate_limit_are_refused() {
    let ends = Endpoints {
        start: Some(([0.05, 0.05], 0.0)),
        target: Some([0.5, 0.5]),
    };
    for (origin, res) in [
        ([1e300, 0.0], 0.1),
        ([0.0, 0.0], 1e300),
        ([-99_999.0, 0.0], 2e4),
    ] {
        let g = Grid::new(10, 10, res, origin);
        let e = map_from_grid(&g, &ends, None, "m", "m.yaml").unwrap_err();
        assert!(e.message.contains("limit of +-100000"), "{e}");
    }
}

#[test]
fn a_star_refuses_huge_rasters_before_allocating() {
    let map = example("maps/one_wall.toml");
    for res in [5e-324, 1e-5, 1e-300] {
        let opts = AStarOptions {
            resolution: res,
            ..AStarOptions::AS_RUN
        };
        let t = Instant::now();
        let e = shortest_path(&map, &opts).unwrap_err();
        assert!(t.elapsed() < HANG);
        assert!(
            matches!(
                e,
                AStarError::TooLarge {
                    limit: MAX_ASTAR_CELLS,
                    ..
                }
            ),
            "{e:?}"
        );
        let text = e.to_string();
        assert!(
            text.contains(&MAX_ASTAR_CELLS.to_string()) && !text.contains('\n'),
            "{text}"
        );
        assert!(text.len() < 200, "{text}");
    }
    // Just within the limit it plans (the arena is 10 x 10 m: 1024^2 < 2^22 cells).
    let opts = AStarOptions {
        resolution: 10.0 / 1024.0,
        ..AStarOptions::AS_RUN
    };
    assert!(shortest_path(&map, &opts).is_ok());
}

#[test]
fn exports_refuse_huge_rasters_and_their_inputs() {
    let d = tmp("export");
    let map = example("maps/room_box.toml");
    let opts = ExportOptions {
        resolution: 1e-5,
        ..ExportOptions::default()
    };
    for ext in ["png", "pgm", "yaml"] {
        let out = d.join(format!("m.{ext}"));
        let e = save_map_to(&out, &map, &opts, &[]).unwrap_err();
        assert_eq!(e.origin, out.display().to_string());
        assert!(e.message.contains(&MAX_GRID_CELLS.to_string()), "{e}");
        assert!(!out.exists());
    }
    // An input is never written over, however it is spelled.
    let input = d.join("in.toml");
    std::fs::write(&input, map.to_toml()).unwrap();
    let spelled = d.join(".").join("in.toml");
    let e = save_map_to(&spelled, &map, &ExportOptions::default(), &[&input]).unwrap_err();
    assert!(e.message.contains("never overwritten"), "{e}");
    // A YAML output next to a PGM input gets another image name.
    let pgm = d.join("room.pgm");
    save_map_to(&pgm, &map, &ExportOptions::default(), &[]).unwrap();
    let before = std::fs::read(&pgm).unwrap();
    let opts = ImportOptions {
        endpoints: bugnav_env::load::endpoints_of(&map),
        ..ImportOptions::default()
    };
    let from_pgm = load_map(&pgm, &opts).unwrap();
    let inputs = input_files(&pgm).unwrap();
    let protected: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let written = save_map_to(
        &d.join("room.yaml"),
        &from_pgm,
        &ExportOptions {
            resolution: 0.05,
            ..ExportOptions::default()
        },
        &protected,
    )
    .unwrap();
    assert_eq!(written, [d.join("room.yaml"), d.join("room-1.pgm")]);
    assert_eq!(std::fs::read(&pgm).unwrap(), before);
    // The YAML's inputs are the YAML and its image.
    assert_eq!(
        input_files(&d.join("room.yaml")).unwrap(),
        [d.join("room.yaml"), d.join("room-1.pgm")]
    );
    std::fs::remove_dir_all(&d).unwrap();
}

// A* rasters are rasters.
const _: () = assert!(MAX_ASTAR_CELLS <= MAX_GRID_CELLS);

#[test]
fn the_limits_agree_across_crates() {
    assert_eq!(MAX_GRID_CELLS, bugnav_mapio::image::MAX_PIXELS);
}
