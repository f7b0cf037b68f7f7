//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use bugnav_mapio::{Cell, EnvError, Grid};
use proptest::prelude::*;

/// A fresh, empty directory for one test: `<tmp>/bugnav-mapio-<name>-<pid>`.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bugnav-mapio-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the test directory");
    dir
}

/// The names of the files in `dir`, sorted.
pub fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read the test directory")
        .map(|e| {
            e.expect("directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}

/// Asserts that `e` is one line, names `file` and contains every one of `needles`.
pub fn assert_error(e: &EnvError, file: &Path, needles: &[&str]) {
    let text = e.to_string();
    assert!(
        !text.contains('\n') && !text.contains('\r'),
        "not one line: {text:?}"
    );
    let file = file.display().to_string();
    assert!(text.contains(&file), "does not name {file}: {text}");
    for n in needles {
        assert!(text.contains(n), "does not say {n:?}: {text}");
    }
}

/// A PNG of the given colour type and bit depth (rows of `data` top-down), optionally
/// with one tEXt chunk.
pub fn png_bytes(
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
    text: Option<(&str, &str)>,
) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(color);
        enc.set_depth(depth);
        if color == png::ColorType::Indexed {
            enc.set_palette(vec![0u8, 0, 0, 255, 255, 255]);
        }
        if let Some((k, t)) = text {
            enc.add_text_chunk(k.to_string(), t.to_string()).unwrap();
        }
        let mut w = enc.write_header().unwrap();
        w.write_image_data(data).unwrap();
        w.finish().unwrap();
    }
    out
}

/// An 8-bit grey PNG.
pub fn grey_png(width: u32, height: u32, data: &[u8]) -> Vec<u8> {
    png_bytes(
        width,
        height,
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
        data,
        None,
    )
}

/// CRC-32 (ISO-HDLC, as PNG uses) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Byte ranges `(type_start, data_end)` of the chunks of a PNG: the chunk type and data
/// lie in `type_start..data_end`, followed by the 4-byte CRC.
pub fn png_chunks(png: &[u8]) -> Vec<(usize, usize)> {
    let mut chunks = Vec::new();
    let mut pos = 8;
    while pos + 12 <= png.len() {
        let len = u32::from_be_bytes(png[pos..pos + 4].try_into().unwrap()) as usize;
        let data_end = pos + 8 + len;
        if data_end + 4 > png.len() {
            break;
        }
        chunks.push((pos + 4, data_end));
        pos = data_end + 4;
    }
    chunks
}

/// Recomputes the CRC of every chunk, so that mutations reach past the CRC check.
pub fn fix_crcs(png: &mut [u8]) {
    for (start, end) in png_chunks(png) {
        let crc = crc32(&png[start..end]);
        png[end..end + 4].copy_from_slice(&crc.to_be_bytes());
    }
}

/// Any cell.
pub fn cell() -> impl Strategy<Value = Cell> {
    prop_oneof![Just(Cell::Free), Just(Cell::Occupied), Just(Cell::Unknown)]
}

/// Grids of 1..60 x 1..60 random cells, resolution in [0.01, 1], origin in [-50, 50]^2.
pub fn grid() -> impl Strategy<Value = Grid> {
    (1usize..60, 1usize..60).prop_flat_map(|(w, h)| {
        (
            proptest::collection::vec(cell(), w * h),
            0.01f64..=1.0,
            -50.0f64..=50.0,
            -50.0f64..=50.0,
        )
            .prop_map(move |(cells, resolution, x, y)| Grid {
                width: w,
                height: h,
                resolution,
                origin: [x, y],
                cells,
            })
    })
}

/// Finite floats of every magnitude and sign (zeros and subnormals included).
pub fn finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64 as pf;
    prop_oneof![
        -50.0f64..50.0,
        pf::POSITIVE | pf::NEGATIVE | pf::NORMAL | pf::SUBNORMAL | pf::ZERO,
    ]
}

/// Random endpoints (each part present or not).
pub fn endpoints() -> impl Strategy<Value = bugnav_mapio::Endpoints> {
    (
        proptest::option::of((finite(), finite(), finite())),
        proptest::option::of((finite(), finite())),
    )
        .prop_map(|(s, t)| bugnav_mapio::Endpoints {
            start: s.map(|(x, y, h)| ([x, y], h)),
            target: t.map(|(x, y)| [x, y]),
        })
}

/// Bit-exact comparison of two grids (f64 `==` would equate 0.0 and -0.0).
pub fn assert_same_grid(a: &Grid, b: &Grid) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    assert_eq!(a.resolution.to_bits(), b.resolution.to_bits());
    assert_eq!(a.origin[0].to_bits(), b.origin[0].to_bits());
    assert_eq!(a.origin[1].to_bits(), b.origin[1].to_bits());
    assert!(a.cells == b.cells, "cells differ");
}

/// Bit-exact comparison of endpoints.
pub fn assert_same_endpoints(a: &bugnav_mapio::Endpoints, b: &bugnav_mapio::Endpoints) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let bits = |e: &bugnav_mapio::Endpoints| {
        let mut v = Vec::new();
        if let Some(([x, y], h)) = e.start {
            v.extend([x.to_bits(), y.to_bits(), h.to_bits()]);
        }
        if let Some([x, y]) = e.target {
            v.extend([x.to_bits(), y.to_bits()]);
        }
        v
    };
    assert_eq!(bits(a), bits(b));
}
