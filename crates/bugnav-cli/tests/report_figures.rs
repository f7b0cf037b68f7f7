//! `bugnav report`'s figures: small multiples, `--env` and `[report] env`, PDFs whose
//! text is text, neutral captions for a study that is not the paper's, the contents.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

/// Three algorithms, no noise axis, two environments: one panel per algorithm.
const STUDY: &str = r#"
name = "figures"
seed = 5
time_limit = 20.0

[[experiment]]
name = "three"
algorithms = ["bug2", "alg1", "alg2"]
environments = { generated = 2 }
"#;

fn report(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["report", out.to_str().unwrap(), "--resamples", "50"];
    args.extend_from_slice(extra);
    bugnav(&args)
}

fn figure(out: &Path, name: &str) -> String {
    std::fs::read_to_string(out.join("report/figures").join(name)).unwrap()
}

/// A PDF tool's output, or `None` if the tool is not installed (`.ci/run` installs them
/// and sets BUGNAV_REQUIRE_PDF_TOOLS, so there a missing tool fails the test).
fn tool(name: &str, args: &[&str]) -> Option<std::process::Output> {
    match Command::new(name).args(args).output() {
        Ok(o) => Some(o),
        Err(_) if std::env::var_os("BUGNAV_REQUIRE_PDF_TOOLS").is_none() => {
            eprintln!("{name} not installed: skipping its check");
            None
        }
        Err(e) => panic!("{name}: {e}"),
    }
}

#[test]
fn one_panel_per_algorithm_of_the_chosen_environment_and_valid_pdfs() {
    let out = sweep_text("figures-panels", STUDY);
    ok(&report(&out, &["--env", "1", "--format", "svg,pdf"]));
    let svg = figure(&out, "three_trajectories.svg");
    assert_eq!(svg.matches(r#"class="panel""#).count(), 3, "{svg}");
    assert!(svg.contains("three: trajectories in generated:1 (environment 1)"));
    for label in [
        "x (m)",
        "y (m)",
        "bug2",
        "alg1",
        "alg2",
        "hit point",
        "leave point",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    // Deterministic: the same report again gives the same bytes.
    ok(&report(&out, &["--env", "1", "--format", "svg,pdf"]));
    assert_eq!(svg, figure(&out, "three_trajectories.svg"));
    let figures = out.join("report/figures");
    let mut pdfs = 0;
    for entry in std::fs::read_dir(&figures).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "svg") {
            let pdf = p.with_extension("pdf");
            let bytes = std::fs::read(&pdf).unwrap_or_else(|e| panic!("{}: {e}", pdf.display()));
            bugnav_viz::pdf::check_structure(&bytes)
                .unwrap_or_else(|e| panic!("{}: {e}", pdf.display()));
            pdfs += 1;
            if let Some(o) = tool("qpdf", &["--check", pdf.to_str().unwrap()]) {
                assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
            }
        }
    }
    assert_eq!(pdfs, 4);
    // The text is text: the title and an axis label come out of the PDF.
    let pdf = figures.join("three_trajectories.pdf");
    if let Some(o) = tool("pdftotext", &[pdf.to_str().unwrap(), "-"]) {
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success());
        assert!(
            text.contains("x (m)") && text.contains("generated:1 (environment 1)"),
            "{text}"
        );
    }
    let raw = String::from_utf8_lossy(&std::fs::read(&pdf).unwrap()).into_owned();
    assert!(raw.contains(r"(x \(m\)) Tj"));
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    assert!(html.contains("figures/three_trajectories.pdf"));
}

#[test]
fn a_study_of_ones_own_gets_neutral_captions_and_a_table_of_contents() {
    let out = sweep_text("figures-captions", STUDY);
    ok(&report(&out, &[]));
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    let captions: Vec<&str> = html
        .split("<figcaption>")
        .skip(1)
        .map(|c| c.split("</figcaption>").next().unwrap())
        .collect();
    assert_eq!(captions.len(), 4, "{html}");
    for c in &captions {
        assert!(!c.contains("Fig."), "{c}");
    }
    assert!(!out.join("report/figures/three_success.pdf").exists());
    // The contents come first and link every section and figure.
    let nav = html.find("<nav id=\"contents\">").expect("contents");
    assert!(nav < html.find("<h2 id=\"figures\">").unwrap());
    for target in ["#figures", "#three_trajectories.svg", "#table-success"] {
        assert!(html.contains(&format!("href=\"{target}\"")), "{target}");
    }
}

#[test]
fn env_comes_from_the_study_unless_the_flag_says_otherwise_and_must_exist() {
    let out = sweep_text(
        "figures-env",
        &STUDY.replace("[[experiment]]", "[report]\nenv = 1\n\n[[experiment]]"),
    );
    ok(&report(&out, &["--no-trajectories"]));
    ok(&report(&out, &[]));
    assert!(figure(&out, "three_trajectories.svg").contains("(environment 1)"));
    ok(&report(&out, &["--env", "0"]));
    assert!(figure(&out, "three_trajectories.svg").contains("(environment 0)"));
    for bad in [
        &["--env", "2"][..],
        &["--env", "2", "--no-trajectories"][..],
    ] {
        let o = report(&out, bad);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{err}");
        assert!(
            err.contains("--env 2 is out of range") && err.contains("0 to 1"),
            "{err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    let o = report(&out, &["--format", "svg,png"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--format") && err.contains("png"),
        "{err}"
    );
}
