//! Mutation fuzzing of ROS map_server maps (YAML + PGM or PNG image) and of plain PGM and
//! PNG map images, from bugnav's own exports of the generated maps and the example PNGs:
//! every input is refused with one line naming a file, or accepted and driven through a
//! short episode in which the robot never overlaps a wall. See `fuzzing/` for the harness.

mod fuzzing;

use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

use bugnav_env::load::{ExportOptions, ImportOptions, load_map, save_map};
use bugnav_mapio::{Endpoints, ImageOptions};
use bugnav_sim::{Map, World};
use fuzzing::{
    Campaign, Rng, SEED_EVERY, Verdict, mutate, one_line_error, repo_file, safe_episode,
};

const YAML_DICTIONARY: &[&str] = &[
    "image: /dev/zero\n",
    "image: .\n",
    "image: map.png\n",
    "image: map.pgm\n",
    "image: \"\"\n",
    "image: ../../../../../../../../etc/hostname\n",
    "resolution: 5e-324\n",
    "resolution: 1e300\n",
    "resolution: 0.0001\n",
    "origin: [1e300, 0, 0]\n",
    "origin: [-1e5, -1e5, 0.0]\n",
    "origin: [0, 0, 1.5]\n",
    "mode: raw\n",
    "mode: scale\n",
    "negate: 1\n",
    "negate: true\n",
    "occupied_thresh: 0.1\n",
    "free_thresh: 0.99\n",
    "start: [0.5, 0.5, 1e300]\n",
    "target: [1e9, 0]\n",
    "start: [-5.5, -5.5]\n",
    "target: [4, 4]\n",
    "? [a, b]\n: c\n",
    "&a [1, 2]\n",
    "x: *a\n",
    "!!binary aGVsbG8=\n",
    "- - - - - - - - -\n",
    "{",
    "[",
    "'",
    "\t",
    ": ",
    "%YAML 1.2\n---\n",
];

const IMAGE_DICTIONARY: &[&str] = &[
    "P5 140 140 255\n",
    "P2 3 3 1\n",
    "P5 99999 99999 255\n",
    "P5 1 1 65535\n",
    "# comment\n",
    "resolution=1e-300;origin=1e300,0",
    "resolution=0.1;origin=-7,-7;start=1e9,0,0;target=4,4",
    "tEXt",
    "IHDR",
    "IDAT",
    "IEND",
];

struct Seeds {
    /// (YAML naming `map.pgm`, its PGM). The first four are the generated maps at 0.1 m,
    /// whose YAML fits any of the PNGs too.
    map_server: Vec<(Vec<u8>, Vec<u8>)>,
    /// PNGs with bugnav metadata (resolution, origin, start and target).
    pngs: Vec<Vec<u8>>,
    /// PGMs of the same maps (no metadata: endpoints from the options).
    pgms: Vec<Vec<u8>>,
    /// Every seed, for splicing.
    all: Vec<Vec<u8>>,
}

fn seeds() -> &'static Seeds {
    static SEEDS: OnceLock<Seeds> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("bugnav-fuzz-ms-seeds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut s = Seeds {
            map_server: Vec::new(),
            pngs: Vec::new(),
            pgms: Vec::new(),
            all: Vec::new(),
        };
        for seed in 0..4 {
            let map = Map::load(repo_file(&format!("examples/generated/seed_{seed}.toml"))).unwrap();
            save_map(&dir.join("m.yaml"), &map, &ExportOptions::default()).unwrap();
            let yaml = std::fs::read_to_string(dir.join("m.yaml"))
                .unwrap()
                .replace("image: \"m.pgm\"", "image: map.pgm");
            let pgm = std::fs::read(dir.join("m.pgm")).unwrap();
            s.pgms.push(pgm.clone());
            s.map_server.push((yaml.into_bytes(), pgm));
            s.pngs.push(std::fs::read(repo_file(&format!("examples/generated/seed_{seed}.png"))).unwrap());
        }
        // Hand-written variants: other modes, a PNG image, a small ASCII PGM.
        let small = b"P2\n4 4\n255\n254 254 254 254\n254 0 0 254\n254 254 254 254\n254 254 254 254\n".to_vec();
        s.map_server.push((
            b"image: map.pgm\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nmode: raw\nnegate: 1\nstart: [0.5, 0.5]\ntarget: [3.5, 3.5]\n".to_vec(),
            small.clone(),
        ));
        s.map_server.push((
            b"image: map.pgm\nresolution: \"0.5\"\norigin: [-1, -1]\noccupied_thresh: 0.5\nfree_thresh: 0.2\nstart: [-0.7, -0.7, 1.0]\ntarget: [0.7, 0.7]\n".to_vec(),
            small,
        ));
        std::fs::remove_dir_all(&dir).unwrap();
        for (y, p) in &s.map_server {
            s.all.push(y.clone());
            s.all.push(p.clone());
        }
        s.all.extend(s.pngs.iter().cloned());
        s
    })
}

/// CRC-32 (IEEE), to repair PNG chunks after a mutation so that it reaches the decoder.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn fix_png_crcs(png: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= png.len() {
        let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
        let Some(end) = (at + 8).checked_add(len).filter(|&e| e + 4 <= png.len()) else {
            return;
        };
        let crc = crc32(&png[at + 4..end]);
        png[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
}

fn mutate_image(rng: &mut Rng, bytes: &mut Vec<u8>) {
    let s = seeds();
    for _ in 0..1 + rng.below(3) {
        mutate(rng, bytes, &s.all, IMAGE_DICTIONARY);
    }
    if bytes.starts_with(b"\x89PNG") && !rng.one_in(3) {
        fix_png_crcs(bytes);
    }
}

fn input(rng: &mut Rng, index: u64) -> Vec<(String, Vec<u8>)> {
    let s = seeds();
    let pristine = index.is_multiple_of(SEED_EVERY);
    match index % 5 {
        // map_server: YAML + PGM, or + PNG.
        0..=2 => {
            let k = rng.below(s.map_server.len());
            let (mut yaml, mut image) = s.map_server[k].clone();
            let png = k < 4 && rng.one_in(4);
            if png {
                image = rng.pick(&s.pngs).clone();
                yaml = String::from_utf8(yaml)
                    .unwrap()
                    .replace("map.pgm", "map.png")
                    .into_bytes();
            }
            if !pristine {
                match rng.below(10) {
                    0..=4 => {
                        for _ in 0..1 + rng.below(4) {
                            mutate(rng, &mut yaml, &s.all, YAML_DICTIONARY);
                        }
                    }
                    5..=8 => mutate_image(rng, &mut image),
                    _ => {
                        mutate(rng, &mut yaml, &s.all, YAML_DICTIONARY);
                        mutate_image(rng, &mut image);
                    }
                }
            }
            let name = if png { "map.png" } else { "map.pgm" };
            vec![("map.yaml".into(), yaml), (name.into(), image)]
        }
        // A plain PNG with its metadata.
        3 => {
            let mut png = rng.pick(&s.pngs).clone();
            if !pristine {
                mutate_image(rng, &mut png);
            }
            vec![("map.png".into(), png)]
        }
        // A plain PGM, read with the authors' conventions or given ones.
        _ => {
            let mut pgm = rng.pick(&s.pgms).clone();
            if !pristine {
                mutate_image(rng, &mut pgm);
            }
            vec![("map.pgm".into(), pgm)]
        }
    }
}

fn check(dir: &Path, index: u64) -> Verdict {
    let yaml = dir.join("map.yaml");
    let (path, images, opts) = if yaml.exists() {
        (
            yaml,
            vec![dir.join("map.pgm"), dir.join("map.png")],
            ImportOptions::default(),
        )
    } else if dir.join("map.png").exists() {
        (dir.join("map.png"), vec![], ImportOptions::default())
    } else {
        // The seeds are the generated maps at 0.1 m, centred: the authors' convention
        // but for the axes and the wall colour, which vary.
        let image = ImageOptions {
            resolution: Some(0.1),
            axes: if index.is_multiple_of(2) {
                bugnav_mapio::Axes::Ros
            } else {
                bugnav_mapio::Axes::RowsAreX
            },
            ..ImageOptions::default()
        };
        let endpoints = Endpoints {
            start: Some(([-5.5, -5.5], 0.0)),
            target: Some([4.0, 4.0]),
        };
        (
            dir.join("map.pgm"),
            vec![],
            ImportOptions {
                image,
                endpoints,
                wall_thickness: None,
            },
        )
    };
    match load_map(&path, &opts) {
        Err(e) => {
            let text = e.to_string();
            // Decoding errors name the image, wherever the YAML points, and say whose
            // image it is.
            let whose = format!("(the image of {})", path.display());
            let origin = std::iter::once(&path)
                .chain(&images)
                .map(|p| p.display().to_string())
                .find(|o| text.starts_with(&format!("{o}: ")))
                .or_else(|| {
                    let named = text.split(": ").next().filter(|_| text.ends_with(&whose));
                    named.map(str::to_string)
                })
                .unwrap_or_else(|| path.display().to_string());
            let verdict = one_line_error(&text, &origin);
            if index.is_multiple_of(SEED_EVERY) && index % 5 != 4 {
                // A seed as written by bugnav must be read back.
                return Verdict::Violation(format!("a seed is refused: {text}"));
            }
            verdict
        }
        Ok(map) => safe_episode(&World::new(map), index),
    }
}

const CAMPAIGN: Campaign = Campaign {
    name: "map_server-yaml-pgm-png",
    test_name: "fuzz_map_server_and_images",
    inputs: 10_000,
    memory_mib: 1024,
    input_timeout: Duration::from_secs(20),
    input,
    check,
};

#[test]
fn fuzz_map_server_and_images() {
    fuzzing::run(&CAMPAIGN);
}
