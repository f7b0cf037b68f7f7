//! Error cases: every error is one line, names the file and says what is wrong.

mod common;

use std::path::Path;

use bugnav_mapio::image::{read_image, write_png};
use bugnav_mapio::mapserver::read_map_server;
use bugnav_mapio::{Endpoints, Grid, ImageOptions};
use common::*;
use png::{BitDepth, ColorType};

const GOOD_YAML: &str = "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n";

/// A directory with a valid 2 x 2 `map.pgm`.
fn map_dir(name: &str) -> std::path::PathBuf {
    let dir = temp_dir(name);
    std::fs::write(dir.join("map.pgm"), b"P5\n2 2\n255\n\x00\xfe\xcd\x00").unwrap();
    dir
}

fn yaml_error(dir: &Path, name: &str, yaml: &str) -> bugnav_mapio::EnvError {
    let path = dir.join(name);
    std::fs::write(&path, yaml).unwrap();
    read_map_server(&path).expect_err(yaml)
}

fn image_error(dir: &Path, name: &str, bytes: &[u8]) -> bugnav_mapio::EnvError {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    read_image(&path, &ImageOptions::default()).expect_err(name)
}

#[test]
fn the_good_yaml_reads() {
    let dir = map_dir("good-yaml");
    std::fs::write(dir.join("m.yaml"), GOOD_YAML).unwrap();
    let (g, _) = read_map_server(&dir.join("m.yaml")).unwrap();
    assert_eq!(g.blocked_count(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_missing_image() {
    let dir = map_dir("missing-image");
    let yaml = GOOD_YAML.replace("map.pgm", "nowhere/gone.pgm");
    let e = yaml_error(&dir, "m.yaml", &yaml);
    let missing = dir.join("nowhere/gone.pgm");
    assert_error(
        &e,
        &dir.join("m.yaml"),
        &[&missing.display().to_string(), "image"],
    );
    assert_eq!(e.origin, dir.join("m.yaml").display().to_string());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_missing_yaml() {
    let dir = temp_dir("missing-yaml");
    let path = dir.join("absent.yaml");
    let e = read_map_server(&path).unwrap_err();
    assert_error(&e, &path, &["cannot read"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_bad_resolution() {
    let dir = map_dir("bad-resolution");
    for (value, shown) in [
        ("-0.05", "-0.05"),
        ("0", "0"),
        ("0.0", "0"),
        ("abc", "\"abc\""),
        (".nan", "NaN"),
        ("-.inf", "-inf"),
        ("[0.1]", "a list"),
        ("", "missing key `resolution`"),
    ] {
        let yaml = GOOD_YAML.replace("0.1", value);
        let e = yaml_error(&dir, "m.yaml", &yaml);
        assert_error(&e, &dir.join("m.yaml"), &["resolution", shown]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_thresholds_out_of_range() {
    let dir = map_dir("thresholds");
    for (extra, needles) in [
        (
            "occupied_thresh: 1.5\n",
            &["occupied_thresh", "1.5", "[0, 1]"][..],
        ),
        ("free_thresh: -0.1\n", &["free_thresh", "-0.1", "[0, 1]"]),
        ("occupied_thresh: .nan\n", &["occupied_thresh", "NaN"]),
        ("free_thresh: high\n", &["free_thresh", "\"high\""]),
        (
            "free_thresh: 0.7\n",
            &["free_thresh 0.7 must be below occupied_thresh 0.65"],
        ),
        (
            "free_thresh: 0.5\noccupied_thresh: 0.5\n",
            &["free_thresh 0.5 must be below occupied_thresh 0.5"],
        ),
        ("negate: 2\n", &["negate", "2"]),
        ("mode: ternary\n", &["mode", "ternary"]),
        ("start: [1, 2, 3, 4]\n", &["start", "found 4 values"]),
        ("target: [1, nope]\n", &["target", "nope"]),
    ] {
        let e = yaml_error(&dir, "m.yaml", &format!("{GOOD_YAML}{extra}"));
        assert_error(&e, &dir.join("m.yaml"), needles);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_rotated_origin() {
    let dir = map_dir("yaw");
    let e = yaml_error(
        &dir,
        "m.yaml",
        &GOOD_YAML.replace("0.0, 0.0, 0.0", "1.0, 2.0, 0.7854"),
    );
    assert_error(&e, &dir.join("m.yaml"), &["origin", "yaw 0.7854"]);
    // Yaw left out: fine.
    std::fs::write(
        dir.join("ok.yaml"),
        GOOD_YAML.replace("0.0, 0.0, 0.0", "1.0, 2.0"),
    )
    .unwrap();
    assert_eq!(
        read_map_server(&dir.join("ok.yaml")).unwrap().0.origin,
        [1.0, 2.0]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_server_malformed_yaml() {
    let dir = map_dir("malformed-yaml");
    for yaml in [
        "image: map.pgm\nresolution: [0.1\norigin: [0, 0, 0]\n",
        "image: map.pgm\n  resolution: 0.1\n bad: indentation\n",
        "image: \"unterminated\nresolution: 0.1\n",
        "{image: map.pgm, resolution: 0.1,, ]",
        "image: map.pgm\nimage: other.pgm\nresolution: 0.1\norigin: [0, 0]\n",
    ] {
        let e = yaml_error(&dir, "m.yaml", yaml);
        assert_error(&e, &dir.join("m.yaml"), &["YAML"]);
    }
    for (yaml, needle) in [
        ("", "empty"),
        ("just some text", "not a mapping"),
        ("- image\n- resolution\n", "not a mapping"),
        ("resolution: 0.1\norigin: [0, 0]\n", "missing key `image`"),
        ("image: map.pgm\nresolution: 0.1\n", "missing key `origin`"),
    ] {
        let e = yaml_error(&dir, "m.yaml", yaml);
        assert_error(&e, &dir.join("m.yaml"), &[needle]);
    }
    let path = dir.join("latin1.yaml");
    std::fs::write(&path, b"image: caf\xe9.pgm\n").unwrap();
    assert_error(&read_map_server(&path).unwrap_err(), &path, &["UTF-8"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn colour_pngs() -> Vec<(&'static str, Vec<u8>, &'static str)> {
    vec![
        (
            "rgb.png",
            png_bytes(2, 1, ColorType::Rgb, BitDepth::Eight, &[0; 6], None),
            "an RGB PNG image",
        ),
        (
            "rgba.png",
            png_bytes(2, 1, ColorType::Rgba, BitDepth::Eight, &[0; 8], None),
            "an RGBA (RGB + alpha) PNG image",
        ),
        (
            "grey-alpha.png",
            png_bytes(
                2,
                1,
                ColorType::GrayscaleAlpha,
                BitDepth::Eight,
                &[0; 4],
                None,
            ),
            "a grey+alpha PNG image",
        ),
        (
            "indexed.png",
            png_bytes(2, 1, ColorType::Indexed, BitDepth::Eight, &[0, 1], None),
            "an indexed-colour (palette) PNG image",
        ),
        (
            "rgb16.png",
            png_bytes(1, 1, ColorType::Rgb, BitDepth::Sixteen, &[0; 6], None),
            "an RGB PNG image",
        ),
    ]
}

#[test]
fn colour_and_alpha_pngs_are_refused() {
    let dir = temp_dir("colour-pngs");
    for (name, bytes, colour) in colour_pngs() {
        let e = image_error(&dir, name, &bytes);
        assert_error(&e, &dir.join(name), &[colour, "8-bit greyscale"]);
        // The same image named by a map_server YAML: the error names the image file, the
        // colour type and the YAML.
        let yaml = dir.join(format!("{name}.yaml"));
        std::fs::write(&yaml, GOOD_YAML.replace("map.pgm", name)).unwrap();
        let e = read_map_server(&yaml).unwrap_err();
        assert_error(&e, &dir.join(name), &[colour, &yaml.display().to_string()]);
        assert_eq!(e.origin, dir.join(name).display().to_string());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn files_that_are_not_images() {
    let dir = temp_dir("not-images");
    let mut noise = Vec::new();
    let mut x = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..1000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        noise.push((x >> 56) as u8);
    }
    for (name, bytes, needle) in [
        ("noise.png", &noise[..], "not a PNG or PGM image"),
        (
            "notes.png",
            b"These are my notes, not a map.\n",
            "not a PNG or PGM image",
        ),
        ("empty.png", b"", "empty"),
        ("colour.pgm", b"P6\n1 1\n255\n\x00\x00\x00", "PPM"),
        ("bitmap.pgm", b"P4\n8 1\n\x00", "PBM"),
    ] {
        let e = image_error(&dir, name, bytes);
        assert_error(&e, &dir.join(name), &[needle]);
    }
    // The file itself missing.
    let e = read_image(&dir.join("absent.png"), &ImageOptions::default()).unwrap_err();
    assert_error(&e, &dir.join("absent.png"), &["cannot read"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn truncated_and_corrupt_pngs() {
    let dir = temp_dir("truncated-png");
    let mut data = vec![0u8; 40 * 30];
    for (k, v) in data.iter_mut().enumerate() {
        *v = (k * 7 % 256) as u8;
    }
    let good = grey_png(40, 30, &data);
    assert!(bugnav_mapio::image::decode_gray(&good, "good.png").is_ok());
    for len in [
        8,
        12,
        20,
        33,
        40,
        good.len() / 2,
        good.len() - 13,
        good.len() - 1,
    ] {
        let e = image_error(&dir, "cut.png", &good[..len]);
        assert_error(&e, &dir.join("cut.png"), &["PNG"]);
        assert!(
            e.message.contains("truncated") || e.message.contains("corrupt"),
            "{e}"
        );
    }
    // A flipped bit in the image data: the CRC check fails.
    let mut bad = good.clone();
    let (start, end) = png_chunks(&bad)[1];
    bad[(start + end) / 2] ^= 0x10;
    let e = image_error(&dir, "crc.png", &bad);
    assert_error(&e, &dir.join("crc.png"), &["corrupt"]);
    // Dimensions beyond the limit (with a valid CRC).
    let mut huge = good.clone();
    huge[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    huge[20..24].copy_from_slice(&100_000u32.to_be_bytes());
    fix_crcs(&mut huge);
    let e = image_error(&dir, "huge.png", &huge);
    assert_error(&e, &dir.join("huge.png"), &["100000 x 100000", "limit"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_bugnav_metadata() {
    let dir = temp_dir("bad-metadata");
    for text in [
        "garbage",
        "resolution=0.1",
        "resolution=x;origin=0,0",
        "resolution=0.1;origin=0,0;start=1,2",
        "resolution=0;origin=0,0",
    ] {
        let bytes = png_bytes(
            1,
            1,
            ColorType::Grayscale,
            BitDepth::Eight,
            &[0],
            Some(("bugnav", text)),
        );
        let e = image_error(&dir, "meta.png", &bytes);
        assert_error(&e, &dir.join("meta.png"), &["`bugnav` metadata"]);
    }
    // Other text chunks are ignored.
    let bytes = png_bytes(
        1,
        1,
        ColorType::Grayscale,
        BitDepth::Eight,
        &[0],
        Some(("Comment", "made by hand")),
    );
    std::fs::write(dir.join("ok.png"), bytes).unwrap();
    assert!(read_image(&dir.join("ok.png"), &ImageOptions::default()).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn truncated_and_malformed_pgms() {
    let dir = temp_dir("bad-pgm");
    for (bytes, needles) in [
        (
            &b"P5\n4 4\n255\n\x00\x00\x00"[..],
            &["truncated", "16 bytes", "has 3"][..],
        ),
        (b"P2\n2 2\n255\n0 0 0\n", &["truncated"]),
        (b"P5\n4 4\n", &["bad PGM header", "maxval"]),
        (b"P5\n4", &["bad PGM header", "height"]),
        (
            b"P5\nfour 4 255\n",
            &["bad PGM header", "width", "\"four\""],
        ),
        (b"P5\n4 4 -255\n", &["bad PGM header", "maxval"]),
        (b"P5\n4 4 0\n", &["maxval 0"]),
        (b"P5\n0 4 255\n", &["0 x 4", "at least 1"]),
        (b"P5\n4 0 255\n", &["4 x 0"]),
        (b"P5\n70000 70000 255\n", &["70000 x 70000", "limit"]),
        (
            b"P5\n99999999999999999999999 1 255\n",
            &["bad PGM header", "width"],
        ),
        (b"P2\n2 1\n255\n0 x\n", &["\"x\" is not a number"]),
        (b"P2\n2 1\n7\n0 8\n", &["value 8", "maxval 7"]),
        (b"P5junk\n", &["bad PGM header"]),
    ] {
        let e = image_error(&dir, "bad.pgm", bytes);
        assert_error(&e, &dir.join("bad.pgm"), needles);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn writer_errors_name_the_file() {
    let dir = temp_dir("writer-errors");
    let g = Grid::new(2, 2, 0.1, [0.0, 0.0]);
    let path = dir.join("no-such-dir").join("m.png");
    let e = write_png(&path, &g, &Endpoints::default()).unwrap_err();
    assert_error(&e, &path, &["cannot write"]);
    let bad = Grid::new(2, 2, -1.0, [0.0, 0.0]);
    let e = write_png(&dir.join("m.png"), &bad, &Endpoints::default()).unwrap_err();
    assert_error(&e, &dir.join("m.png"), &["resolution -1"]);
    let e =
        bugnav_mapio::mapserver::write_map_server(&dir.join("m.yaml"), &bad, &Endpoints::default())
            .unwrap_err();
    assert_error(&e, &dir.join("m.yaml"), &["resolution -1"]);
    // Nothing half-written is left behind.
    assert!(file_names(&dir).is_empty(), "{:?}", file_names(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}
