//! Round trips (PNG, PGM, map_server) over random grids, and the authors' image convention.

mod common;

use bugnav_core::geometry::double::Vec2;
use bugnav_mapio::image::{read_image, write_pgm, write_png};
use bugnav_mapio::mapserver::{read_map_server, write_map_server};
use bugnav_mapio::{Cell, Endpoints, Grid, ImageOptions};
use common::*;
use proptest::test_runner::{Config, TestRunner};

fn runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

#[test]
fn png_round_trip_is_exact() {
    let dir = temp_dir("png-round-trip");
    let path = dir.join("map.png");
    runner(64)
        .run(&(grid(), endpoints()), |(g, ends)| {
            write_png(&path, &g, &ends).unwrap();
            let (back, back_ends) = read_image(&path, &ImageOptions::default()).unwrap();
            assert_same_grid(&back, &g);
            assert_same_endpoints(&back_ends, &ends);
            Ok(())
        })
        .unwrap();
    // Atomic writes leave no temporary file behind.
    assert_eq!(file_names(&dir), ["map.png"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pgm_round_trip_with_resolution_and_origin_given() {
    let dir = temp_dir("pgm-round-trip");
    let path = dir.join("map.pgm");
    runner(64)
        .run(&grid(), |g| {
            write_pgm(&path, &g).unwrap();
            let opts = ImageOptions {
                resolution: Some(g.resolution),
                origin: Some(g.origin),
                ..ImageOptions::default()
            };
            let (back, ends) = read_image(&path, &opts).unwrap();
            assert_same_grid(&back, &g);
            assert_eq!(ends, Endpoints::default());
            Ok(())
        })
        .unwrap();
    assert_eq!(file_names(&dir), ["map.pgm"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_round_trip_is_exact() {
    let dir = temp_dir("map-server-round-trip");
    let path = dir.join("map.yaml");
    runner(64)
        .run(&(grid(), endpoints()), |(g, ends)| {
            write_map_server(&path, &g, &ends).unwrap();
            let (back, back_ends) = read_map_server(&path).unwrap();
            assert_same_grid(&back, &g);
            assert_same_endpoints(&back_ends, &ends);
            Ok(())
        })
        .unwrap();
    assert_eq!(file_names(&dir), ["map.pgm", "map.yaml"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn round_trips_with_extreme_floats() {
    let dir = temp_dir("extreme-floats");
    let ends = Endpoints {
        start: Some(([-0.0, 5e-324], -1e300)),
        target: Some([f64::MAX, f64::MIN_POSITIVE]),
    };
    for (resolution, origin) in [
        (5e-324, [-0.0, 0.0]),
        (1e300, [-1e300, 1e-300]),
        (0.1 + 0.2, [f64::MIN, f64::MAX]),
    ] {
        let mut g = Grid::new(3, 2, resolution, origin);
        g.set(0, 1, Cell::Unknown);
        g.set(2, 0, Cell::Occupied);
        write_png(&dir.join("m.png"), &g, &ends).unwrap();
        let (back, back_ends) = read_image(&dir.join("m.png"), &ImageOptions::default()).unwrap();
        assert_same_grid(&back, &g);
        assert_same_endpoints(&back_ends, &ends);
        write_map_server(&dir.join("m.yaml"), &g, &ends).unwrap();
        let (back, back_ends) = read_map_server(&dir.join("m.yaml")).unwrap();
        assert_same_grid(&back, &g);
        assert_same_endpoints(&back_ends, &ends);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn png_and_pgm_are_written_in_ros_conventions() {
    let dir = temp_dir("ros-conventions");
    // 2 x 2: (0, 0) bottom-left occupied, (1, 1) top-right unknown.
    let mut g = Grid::new(2, 2, 0.05, [1.0, 2.0]);
    g.set(0, 0, Cell::Occupied);
    g.set(1, 1, Cell::Unknown);
    write_png(&dir.join("m.png"), &g, &Endpoints::default()).unwrap();
    let bytes = std::fs::read(dir.join("m.png")).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    assert_eq!(
        (reader.info().color_type, reader.info().bit_depth),
        (png::ColorType::Grayscale, png::BitDepth::Eight)
    );
    let text = &reader.info().uncompressed_latin1_text;
    assert_eq!(text.len(), 1);
    assert_eq!(text[0].keyword, "bugnav");
    assert_eq!(text[0].text, "resolution=0.05;origin=1,2");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut buf).unwrap();
    // Rows top-down: top row is j = 1.
    assert_eq!(buf, [254, 205, 0, 254]);

    write_pgm(&dir.join("m.pgm"), &g).unwrap();
    let bytes = std::fs::read(dir.join("m.pgm")).unwrap();
    assert!(bytes.starts_with(b"P5"));
    assert!(bytes.ends_with(&[254, 205, 0, 254]));

    write_map_server(&dir.join("m.yaml"), &g, &Endpoints::default()).unwrap();
    let yaml = std::fs::read_to_string(dir.join("m.yaml")).unwrap();
    for line in [
        "image: \"m.pgm\"",
        "mode: trinary",
        "resolution: 0.05",
        "origin: [1.0, 2.0, 0.0]",
        "negate: 0",
        "occupied_thresh: 0.65",
        "free_thresh: 0.196",
    ] {
        assert!(
            yaml.lines().any(|l| l == line),
            "no line {line:?} in\n{yaml}"
        );
    }
    assert!(!yaml.contains("start") && !yaml.contains("target"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn writers_replace_existing_files() {
    let dir = temp_dir("replace");
    let path = dir.join("m.png");
    std::fs::write(&path, b"old content").unwrap();
    let g = Grid::new(4, 4, 0.1, [0.0, 0.0]);
    write_png(&path, &g, &Endpoints::default()).unwrap();
    assert_eq!(read_image(&path, &ImageOptions::default()).unwrap().0, g);
    assert_eq!(file_names(&dir), ["m.png"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn default_resolution_and_centred_origin_without_metadata() {
    let dir = temp_dir("defaults");
    let path = dir.join("plain.png");
    std::fs::write(&path, grey_png(4, 2, &[0; 8])).unwrap();
    let (g, ends) = read_image(&path, &ImageOptions::default()).unwrap();
    assert_eq!((g.width, g.height, g.resolution), (4, 2, 0.1));
    assert_eq!(g.origin, [-0.2, -0.1]);
    assert_eq!(g.blocked_count(), 8);
    assert_eq!(ends, Endpoints::default());
    // Explicit options win over the bugnav metadata.
    let mut g = Grid::new(2, 2, 0.5, [3.0, 4.0]);
    g.set(1, 0, Cell::Occupied);
    write_png(&path, &g, &Endpoints::default()).unwrap();
    let opts = ImageOptions {
        resolution: Some(0.25),
        origin: Some([-1.0, -1.0]),
        ..ImageOptions::default()
    };
    let (back, _) = read_image(&path, &opts).unwrap();
    assert_eq!((back.resolution, back.origin), (0.25, [-1.0, -1.0]));
    assert_eq!(back.cells, g.cells);
    // Only the resolution given: the origin still comes from the metadata.
    let opts = ImageOptions {
        resolution: Some(0.25),
        ..ImageOptions::default()
    };
    assert_eq!(read_image(&path, &opts).unwrap().0.origin, [3.0, 4.0]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The authors' maps: 140 x 140, 255 = wall, rows are world X, 0.1 m, centred.
#[test]
fn authors_convention() {
    let dir = temp_dir("authors");
    let path = dir.join("authors.png");
    let (wall_row, wall_col, col_rows) = (20usize, 100usize, 30usize..60);
    let mut data = vec![0u8; 140 * 140];
    for c in 0..140 {
        data[wall_row * 140 + c] = 255;
    }
    for r in col_rows.clone() {
        data[r * 140 + wall_col] = 255;
    }
    std::fs::write(&path, grey_png(140, 140, &data)).unwrap();
    let (g, ends) = read_image(&path, &ImageOptions::AUTHORS).unwrap();
    assert_eq!((g.width, g.height), (140, 140));
    assert_eq!(g.resolution, 0.1);
    assert_eq!(g.origin, [-7.0, -7.0]);
    assert_eq!(ends, Endpoints::default());
    for r in 0..140 {
        for c in 0..140 {
            let wall = r == wall_row || (c == wall_col && col_rows.contains(&r));
            let want = if wall { Cell::Occupied } else { Cell::Free };
            assert_eq!(g.get(r, c), want, "cell ({r}, {c})");
        }
    }
    assert_eq!(
        g.blocked_count(),
        140 + col_rows.len() - usize::from(col_rows.contains(&wall_row))
    );
    // The wall at row r lies at world x in [(r - 70) / 10, (r - 69) / 10].
    let lo = (wall_row as f64 - 70.0) / 10.0;
    let hi = (wall_row as f64 - 69.0) / 10.0;
    for c in [0usize, 70, 139] {
        let centre = g.center(wall_row, c);
        assert!(lo < centre.x && centre.x < hi, "{centre:?}");
        assert!((centre.x - (-7.0 + (wall_row as f64 + 0.5) * 0.1)).abs() < 1e-12);
        assert_eq!(g.cell_of(centre), Some((wall_row, c)));
    }
    assert_eq!(g.cell_of(Vec2::new(lo + 0.05, 0.05)), Some((wall_row, 70)));
    // The same image read in ROS conventions (black walls) is the negative, flipped.
    let (ros, _) = read_image(&path, &ImageOptions::default()).unwrap();
    assert_eq!(ros.get(0, 139 - wall_row), Cell::Free);
    assert_eq!(ros.get(0, 0), Cell::Occupied);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn low_and_high_bit_depth_grey_pngs() {
    use png::{BitDepth, ColorType};
    let dir = temp_dir("bit-depths");
    let path = dir.join("d.png");
    // 1 bit, 10 x 1: 1010000011 -> bytes 0b1010_0000, 0b11_000000.
    std::fs::write(
        &path,
        png_bytes(
            10,
            1,
            ColorType::Grayscale,
            BitDepth::One,
            &[0b1010_0000, 0b1100_0000],
            None,
        ),
    )
    .unwrap();
    let (g, _) = read_image(&path, &ImageOptions::default()).unwrap();
    let free: Vec<bool> = g.cells.iter().map(|c| *c == Cell::Free).collect();
    assert_eq!(
        free,
        [
            true, false, true, false, false, false, false, false, true, true
        ]
    );
    // 4 bit: 0x0 -> 0, 0x7 -> 119 (occupied), 0x8 -> 136 (free), 0xf -> 255.
    std::fs::write(
        &path,
        png_bytes(
            4,
            1,
            ColorType::Grayscale,
            BitDepth::Four,
            &[0x07, 0x8f],
            None,
        ),
    )
    .unwrap();
    let (g, _) = read_image(&path, &ImageOptions::default()).unwrap();
    assert_eq!(
        g.cells,
        [Cell::Occupied, Cell::Occupied, Cell::Free, Cell::Free]
    );
    // 16 bit, scaled down: 205 * 257 is bugnav's unknown grey.
    let v = (205u16 * 257).to_be_bytes();
    std::fs::write(
        &path,
        png_bytes(
            3,
            1,
            ColorType::Grayscale,
            BitDepth::Sixteen,
            &[0, 0, v[0], v[1], 255, 255],
            None,
        ),
    )
    .unwrap();
    let (g, _) = read_image(&path, &ImageOptions::default()).unwrap();
    assert_eq!(g.cells, [Cell::Occupied, Cell::Unknown, Cell::Free]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_semantics_on_a_foreign_map() {
    let dir = temp_dir("foreign-map");
    // 3 x 2 PNG, rows top-down: [0 100 205] / [230 254 255].
    std::fs::write(
        dir.join("lab.png"),
        grey_png(3, 2, &[0, 100, 205, 230, 254, 255]),
    )
    .unwrap();
    let yaml = "image: lab.png\nresolution: 0.050000\norigin: [-10.0, -5.0, 0.0]\n\
                occupied_thresh: 0.6\nfree_thresh: 0.1\nfree_ext: 7\nnegate: 0\n";
    std::fs::write(dir.join("lab.yaml"), yaml).unwrap();
    let (g, ends) = read_map_server(&dir.join("lab.yaml")).unwrap();
    assert_eq!(
        (g.width, g.height, g.resolution, g.origin),
        (3, 2, 0.05, [-10.0, -5.0])
    );
    assert_eq!(ends, Endpoints::default());
    // Bottom row (j = 0) is the last image row.
    // p: 230 -> 0.098 free; 254 free; 255 free; 0 -> 1 occ; 100 -> 0.608 occ; 205 -> 0.196 unknown.
    assert_eq!(
        g.cells,
        [
            Cell::Free,
            Cell::Free,
            Cell::Free,
            Cell::Occupied,
            Cell::Occupied,
            Cell::Unknown
        ]
    );
    // Negated, with endpoints and an absolute image path.
    let yaml = format!(
        "image: {}\nresolution: 1\norigin: [0, 0]\nnegate: 1\nstart: [0.5, 0.5]\ntarget: [2.5, 1.5]\n",
        dir.join("lab.png").display()
    );
    std::fs::write(dir.join("sub.yaml"), yaml).unwrap();
    let (g, ends) = read_map_server(&dir.join("sub.yaml")).unwrap();
    assert_eq!(g.get(0, 1), Cell::Free); // 0 negated: p = 0
    assert_eq!(g.get(2, 0), Cell::Occupied); // 255 negated: p = 1
    assert_eq!(ends.start, Some(([0.5, 0.5], 0.0)));
    assert_eq!(ends.target, Some([2.5, 1.5]));
    std::fs::remove_dir_all(&dir).unwrap();
}
