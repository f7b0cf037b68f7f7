//! `cargo bench -p bugnav-env`: generation and A* time per map (paper-size maps:
//! 14 x 14 m at 0.1 m). Plain `Instant` timing over 200 seeds, one thread.

use std::hint::black_box;
use std::time::Instant;

use bugnav_env::astar::{AStarOptions, shortest_path};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_env::raster::rasterize;

fn main() {
    let p = GeneratorParams::default();
    let seeds = 0..200u64;
    let n = seeds.clone().count() as f64;
    let t = Instant::now();
    let maps: Vec<_> = seeds.map(|s| generate(&p, s).expect("generates")).collect();
    let generation = t.elapsed().as_secs_f64() / n;
    let t = Instant::now();
    for m in &maps {
        black_box(rasterize(m, 0.1).expect("a 0.1 m raster of a generated map is small"));
    }
    let raster = t.elapsed().as_secs_f64() / n;
    let t = Instant::now();
    let mut total = 0.0;
    for m in &maps {
        total += shortest_path(m, &AStarOptions::AS_RUN).expect("connected");
    }
    let astar = t.elapsed().as_secs_f64() / n;
    let walls = maps.iter().map(|m| m.walls.len()).sum::<usize>() as f64 / n;
    println!("200 maps of 14 x 14 m, 0.1 m pixels, {walls:.0} wall boxes on average, one thread");
    println!(
        "generation (raster + boxes), per map:  {:>7.3} ms",
        generation * 1e3
    );
    println!(
        "rasterization at 0.1 m, per map:       {:>7.3} ms",
        raster * 1e3
    );
    println!(
        "A* (rasterize + plan), per map:        {:>7.3} ms (mean optimum {:.2} m)",
        astar * 1e3,
        total / n
    );
}
