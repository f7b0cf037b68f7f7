//! Fuzz-style properties: the decoders never panic, whatever the input, and always answer
//! with a one-line error naming the source.

mod common;

use bugnav_mapio::image::{decode_gray, decode_image};
use bugnav_mapio::mapserver::parse_map_server_yaml;
use bugnav_mapio::{Axes, ImageOptions, WallColor};
use common::*;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

fn options() -> impl Strategy<Value = ImageOptions> {
    (
        proptest::option::of(prop_oneof![
            Just(0.1),
            Just(0.0),
            Just(f64::NAN),
            -1.0f64..1.0
        ]),
        proptest::option::of(prop_oneof![Just([0.0, 0.0]), Just([f64::INFINITY, 0.0])]),
        prop_oneof![Just(Axes::Ros), Just(Axes::RowsAreX)],
        prop_oneof![Just(WallColor::Black), Just(WallColor::White)],
    )
        .prop_map(|(resolution, origin, axes, walls)| ImageOptions {
            resolution,
            origin,
            axes,
            walls,
        })
}

/// Decodes `bytes`; on success the grid is consistent, on failure the error is one line
/// naming the source.
fn check_decode(bytes: &[u8], opts: &ImageOptions) {
    match decode_image(bytes, "fuzz.img", opts) {
        Ok((g, _)) => {
            assert_eq!(g.cells.len(), g.width * g.height);
            assert!(g.width > 0 && g.height > 0);
            assert!(g.resolution.is_finite() && g.resolution > 0.0);
        }
        Err(e) => {
            assert_eq!(e.origin, "fuzz.img");
            assert!(!e.to_string().contains('\n'), "{e}");
            assert!(!e.message.is_empty());
        }
    }
    if let Ok(img) = decode_gray(bytes, "fuzz.img") {
        assert_eq!(img.pixels.len(), img.width * img.height);
    }
}

/// A valid 8-bit grey PNG with bugnav metadata (written by bugnav itself).
fn valid_png() -> Vec<u8> {
    let dir = temp_dir("fuzz-png");
    let mut g = bugnav_mapio::Grid::new(9, 7, 0.25, [-1.0, 2.0]);
    for k in 0..g.cells.len() {
        g.cells[k] = [
            bugnav_mapio::Cell::Free,
            bugnav_mapio::Cell::Occupied,
            bugnav_mapio::Cell::Unknown,
        ][k % 3];
    }
    let ends = bugnav_mapio::Endpoints {
        start: Some(([0.5, 3.0], 1.0)),
        target: Some([0.0, 3.5]),
    };
    bugnav_mapio::image::write_png(&dir.join("v.png"), &g, &ends).unwrap();
    let bytes = std::fs::read(dir.join("v.png")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    bytes
}

fn valid_pgms() -> Vec<Vec<u8>> {
    let mut p5 = b"P5\n# a comment\n5 3\n255\n".to_vec();
    p5.extend((0..15u8).map(|k| k * 17));
    let p2 = b"P2\n5 3 # w h\n15\n0 1 2 3 4\n5 6 7 8 9\n10 11 12 13 14\n".to_vec();
    let mut p5_16 = b"P5 2 2 65535\n".to_vec();
    p5_16.extend([0, 0, 0xcd, 0xcd, 0xff, 0xff, 0x12, 0x34]);
    vec![p5, p2, p5_16]
}

#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Set(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Truncate(usize),
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    let m = prop_oneof![
        4 => (any::<usize>(), 1u8..).prop_map(|(i, b)| Mutation::Flip(i, b)),
        2 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ];
    vec(m, 1..6)
}

fn mutate(bytes: &[u8], ms: &[Mutation]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for m in ms {
        let n = b.len().max(1);
        match *m {
            Mutation::Flip(i, x) => {
                if let Some(v) = b.get_mut(i % n) {
                    *v ^= x;
                }
            }
            Mutation::Set(i, x) => {
                if let Some(v) = b.get_mut(i % n) {
                    *v = x;
                }
            }
            Mutation::Insert(i, x) => b.insert(i % (b.len() + 1), x),
            Mutation::Delete(i) => {
                if !b.is_empty() {
                    b.remove(i % n);
                }
            }
            Mutation::Truncate(i) => b.truncate(i % n),
        }
    }
    b
}

#[test]
fn arbitrary_bytes_never_panic() {
    let prefixes: [&[u8]; 5] = [
        b"",
        b"\x89PNG\r\n\x1a\n",
        b"P5 ",
        b"P2\n",
        b"P5\n3 2\n255\n",
    ];
    runner(2000)
        .run(
            &(0..prefixes.len(), vec(any::<u8>(), 0..300), options()),
            |(p, tail, opts)| {
                let mut bytes = prefixes[p].to_vec();
                bytes.extend(tail);
                check_decode(&bytes, &opts);
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn ascii_pgm_like_text_never_panics() {
    let token = prop_oneof![
        Just("P2".to_string()),
        Just("P5".to_string()),
        Just("#".to_string()),
        Just("\n".to_string()),
        Just(" ".to_string()),
        Just("0".to_string()),
        Just("255".to_string()),
        Just("65535".to_string()),
        Just("70000".to_string()),
        Just("18446744073709551616".to_string()),
        (0u32..300).prop_map(|v| v.to_string()),
        "[a-z0-9# \n-]{0,4}",
    ];
    runner(1000)
        .run(&(vec(token, 0..30), options()), |(tokens, opts)| {
            check_decode(tokens.join(" ").as_bytes(), &opts);
            check_decode(tokens.concat().as_bytes(), &opts);
            Ok(())
        })
        .unwrap();
}

#[test]
fn mutated_pngs_never_panic() {
    let png = valid_png();
    assert!(decode_image(&png, "v.png", &ImageOptions::default()).is_ok());
    runner(1500)
        .run(
            &(mutations(), any::<bool>(), options()),
            |(ms, fix, opts)| {
                let mut bytes = mutate(&png, &ms);
                if fix {
                    // Repair the CRCs, so that the mutation reaches the chunk parsers, the
                    // inflater and the metadata parser.
                    fix_crcs(&mut bytes);
                }
                check_decode(&bytes, &opts);
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn mutated_metadata_never_panics() {
    let text = "resolution=0.25;origin=-1,2;start=0.5,3,1;target=0,3.5";
    let chars = prop_oneof![
        Just(';'),
        Just('='),
        Just(','),
        Just('-'),
        Just('e'),
        Just('.'),
        Just('1'),
        any::<char>()
    ];
    runner(1000)
        .run(
            &(vec((any::<usize>(), chars), 0..6), any::<usize>()),
            |(edits, cut)| {
                let mut t: Vec<char> = text.chars().collect();
                for (i, c) in edits {
                    let n = t.len() + 1;
                    t.insert(i % n, c);
                }
                t.truncate(cut % (t.len() + 1));
                let t: String = t.into_iter().collect();
                let _ = bugnav_mapio::image::Metadata::parse(&t, "m.png");
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn mutated_pgms_never_panic() {
    let pgms = valid_pgms();
    for p in &pgms {
        assert!(decode_image(p, "v.pgm", &ImageOptions::default()).is_ok());
    }
    runner(1500)
        .run(&(0..pgms.len(), mutations(), options()), |(k, ms, opts)| {
            check_decode(&mutate(&pgms[k], &ms), &opts);
            Ok(())
        })
        .unwrap();
}

fn check_yaml(text: &str) {
    match parse_map_server_yaml(text, "fuzz.yaml") {
        Ok(y) => {
            assert!(y.resolution.is_finite() && y.resolution > 0.0);
            assert!(y.origin.iter().all(|v| v.is_finite()));
            assert!(y.free_thresh < y.occupied_thresh);
        }
        Err(e) => {
            assert_eq!(e.origin, "fuzz.yaml");
            assert!(!e.to_string().contains('\n'), "{e:?}");
        }
    }
}

#[test]
fn arbitrary_yaml_text_never_panics() {
    runner(1500)
        .run(&any::<String>(), |s| {
            check_yaml(&s);
            Ok(())
        })
        .unwrap();
}

#[test]
fn structured_yaml_never_panics() {
    let key = prop_oneof![
        Just("image"),
        Just("resolution"),
        Just("origin"),
        Just("negate"),
        Just("occupied_thresh"),
        Just("free_thresh"),
        Just("mode"),
        Just("start"),
        Just("target"),
        Just("other"),
        Just("? complex"),
        Just("<<"),
    ];
    let value = prop_oneof![
        Just("0"),
        Just("1"),
        Just("-1"),
        Just("0.5"),
        Just("1e400"),
        Just("-0.0"),
        Just(".nan"),
        Just(".inf"),
        Just("~"),
        Just(""),
        Just("true"),
        Just("abc"),
        Just("\"0.1\""),
        Just("[]"),
        Just("[1, 2]"),
        Just("[1, 2, 3]"),
        Just("[1, 2, 0.5]"),
        Just("[[1], 2]"),
        Just("{a: 1}"),
        Just("!!str 1"),
        Just("!custom 5"),
        Just("&a [1, 2]"),
        Just("*a"),
        Just("*missing"),
        Just("trinary"),
        Just("raw"),
        Just("|\n  block"),
        Just("[1, 2"),
        Just("x.pgm"),
    ];
    runner(1500)
        .run(&vec((key, value), 0..10), |pairs| {
            let text: String = pairs.iter().map(|(k, v)| format!("{k}: {v}\n")).collect();
            check_yaml(&text);
            Ok(())
        })
        .unwrap();
}

#[test]
fn mutated_yaml_never_panics() {
    let good = "image: map.pgm\nresolution: 0.05\norigin: [-10.0, -10.0, 0.0]\nnegate: 0\n\
                occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\nstart: [1, 2, 0]\n\
                target: [3, 4]\n";
    check_yaml(good);
    assert!(parse_map_server_yaml(good, "g.yaml").is_ok());
    runner(1500)
        .run(&mutations(), |ms| {
            let bytes = mutate(good.as_bytes(), &ms);
            check_yaml(&String::from_utf8_lossy(&bytes));
            Ok(())
        })
        .unwrap();
}

#[test]
fn deeply_nested_yaml_is_an_error_not_a_crash() {
    for depth in [100, 300, 5000] {
        let flow = format!("image: {}1{}\n", "[".repeat(depth), "]".repeat(depth));
        check_yaml(&flow);
        let flow_map = format!("target: {}1{}\n", "{a: ".repeat(depth), "}".repeat(depth));
        check_yaml(&flow_map);
        let block: String = (0..depth)
            .map(|d| format!("{}k{d}:\n", " ".repeat(d)))
            .collect();
        check_yaml(&block);
        let seq: String = (0..depth)
            .map(|d| format!("{}- \n", "  ".repeat(d)))
            .collect();
        check_yaml(&seq);
    }
}
