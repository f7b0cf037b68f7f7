//! End-to-end tests of `bugnav env` and of `bugnav run` on imported maps.

mod common;

use common::*;

/// A fresh scratch folder, created.
fn scratch(name: &str) -> std::path::PathBuf {
    let d = tmp(&format!("env-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn generate_writes_identical_files_for_the_same_seed() {
    let d = scratch("gen");
    for k in ["a", "b"] {
        let (toml, png, svg) = (
            d.join(format!("{k}.toml")),
            d.join(format!("{k}.png")),
            d.join(format!("{k}.svg")),
        );
        let line = ok(&bugnav(&[
            "env",
            "generate",
            "--seed",
            "11",
            "--out",
            toml.to_str().unwrap(),
            "--png",
            png.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ]));
        assert!(line.contains("seed 11") && line.contains("A*"), "{line}");
    }
    for ext in ["toml", "png", "svg"] {
        let (a, b) = (
            std::fs::read(d.join(format!("a.{ext}"))).unwrap(),
            std::fs::read(d.join(format!("b.{ext}"))).unwrap(),
        );
        assert!(
            !a.is_empty() && a == b,
            ".{ext} differs between two runs with the same seed"
        );
    }
    // The generated map runs.
    let out = d.join("run");
    ok(&bugnav(&[
        "run",
        "--map",
        d.join("a.toml").to_str().unwrap(),
        "--algo",
        "alg2",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(out.join("summary.json").exists());
}

#[test]
fn convert_and_astar_across_formats() {
    let d = scratch("conv");
    let src = repo("examples/maps/one_wall.toml");
    let a_native: f64 = ok(&bugnav(&["env", "astar", &src])).trim().parse().unwrap();
    for ext in ["yaml", "png", "pgm", "argos", "svg"] {
        let out = d.join(format!("m.{ext}"));
        ok(&bugnav(&["env", "convert", &src, out.to_str().unwrap()]));
        assert!(out.exists(), ".{ext} not written");
        if ext == "yaml" {
            // Checked before the .pgm conversion below writes a file of the same name.
            assert!(d.join("m.pgm").exists(), "map_server image beside the YAML");
        }
    }
    let xml = std::fs::read_to_string(d.join("m.argos")).unwrap();
    assert!(xml.contains("<argos-configuration>") && xml.contains("foot-bot"));
    // The map_server copy has the same optimum; the PGM has no start or target.
    let a_yaml: f64 = ok(&bugnav(&[
        "env",
        "astar",
        d.join("m.yaml").to_str().unwrap(),
    ]))
    .trim()
    .parse()
    .unwrap();
    assert!((a_yaml - a_native).abs() < 1e-9, "{a_yaml} vs {a_native}");
    let o = bugnav(&[
        "env",
        "astar",
        d.join("m.pgm").to_str().unwrap(),
        "--resolution",
        "0.1",
    ]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--start"));
    let a_pgm: f64 = ok(&bugnav(&[
        "env",
        "astar",
        d.join("m.pgm").to_str().unwrap(),
        "--start",
        "-4,-4",
        "--target",
        "4,4",
    ]))
    .trim()
    .parse()
    .unwrap();
    assert!((a_pgm - a_native).abs() < 1e-9);
    // Padding lengthens the optimum.
    let padded: f64 = ok(&bugnav(&["env", "astar", &src, "--padded"]))
        .trim()
        .parse()
        .unwrap();
    assert!(padded > a_native);
}

#[test]
fn authors_png_convention_reads_rows_as_x() {
    // A 140 x 140 image in the authors' convention (255 = wall, rows are world X): a
    // wall across row 100 (world x = 3.0 .. 3.1) between columns 20 and 120.
    let d = scratch("authors");
    let path = d.join("authors.pgm");
    let mut img = vec![0u8; 140 * 140];
    for c in 20..120 {
        img[100 * 140 + c] = 255;
    }
    let mut bytes = b"P5\n140 140\n255\n".to_vec();
    bytes.extend_from_slice(&img);
    std::fs::write(&path, bytes).unwrap();
    let toml = d.join("authors.toml");
    ok(&bugnav(&[
        "env",
        "convert",
        path.to_str().unwrap(),
        toml.to_str().unwrap(),
        "--authors",
    ]));
    let text = std::fs::read_to_string(&toml).unwrap();
    assert!(text.contains("center = [3.05"), "{text}");
    assert!(
        text.contains("position = [-5.5, -5.5]") && text.contains("position = [4.0, 4.0]"),
        "{text}"
    );
}

#[test]
fn bad_map_files_give_one_line_errors() {
    let d = scratch("bad");
    let yaml = d.join("lab.yaml");
    std::fs::write(
        &yaml,
        "image: missing.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let notpng = d.join("fake.png");
    std::fs::write(&notpng, "this is not an image").unwrap();
    for (path, expect) in [(&yaml, "missing.pgm"), (&notpng, "fake.png")] {
        let o = bugnav(&["env", "astar", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(expect) && !err.contains("panicked"), "{err}");
    }
    let o = bugnav(&[
        "env",
        "convert",
        &repo("examples/maps/one_wall.toml"),
        d.join("x.docx").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown map format"));
}
