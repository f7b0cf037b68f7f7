//! `bugnav report`: a report of a small sweep, and clear errors for unusable folders.

mod common;

use common::*;

#[test]
fn report_of_a_small_sweep_has_every_figure_and_table() {
    let out = tmp("report-ok");
    ok(&bugnav(&[
        "sweep",
        &repo("examples/studies/smoke.toml"),
        "--out",
        out.to_str().unwrap(),
    ]));
    let text = ok(&bugnav(&[
        "report",
        out.to_str().unwrap(),
        "--resamples",
        "500",
    ]));
    assert!(text.contains("4 figures, 7 tables"), "{text}");
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("Wilson"));
    for t in [
        "success",
        "lengths",
        "bootstrap",
        "regressions",
        "paper_vs_bugnav",
        "conclusions",
    ] {
        for ext in ["csv", "md"] {
            assert!(
                out.join(format!("report/tables/{t}.{ext}")).exists(),
                "{t}.{ext}"
            );
        }
    }
    // The smoke study has none of the paper's experiments: its conclusions table is empty.
    assert!(
        html.contains("none of its conclusions is tested here"),
        "no conclusions note"
    );
    let conclusions = std::fs::read_to_string(out.join("report/tables/conclusions.csv")).unwrap();
    assert_eq!(
        conclusions,
        "claim,experiment,test,statistic,p_value,verdict\n"
    );
    // The page is self-contained: nothing is fetched from elsewhere.
    assert!(!html.contains("<script src") && !html.contains("<link") && !html.contains("@import"));
    // The regression table has the three models for each algorithm of the swept axis.
    let reg = std::fs::read_to_string(out.join("report/tables/regressions.csv")).unwrap();
    assert_eq!(reg.lines().count(), 1 + 5 * 3, "{reg}");
}

#[test]
fn the_report_is_the_same_on_one_thread_or_many() {
    let out = tmp("report-jobs");
    ok(&bugnav(&[
        "sweep",
        &repo("examples/studies/smoke.toml"),
        "--out",
        out.to_str().unwrap(),
    ]));
    let report = |jobs: &str| {
        ok(&bugnav(&[
            "report",
            out.to_str().unwrap(),
            "--resamples",
            "300",
            "--jobs",
            jobs,
        ]));
        let read = |f: &str| std::fs::read(out.join("report").join(f)).unwrap();
        (read("index.html"), read("tables/bootstrap.csv"))
    };
    let one = report("1");
    assert!(
        String::from_utf8_lossy(&one.1).lines().count() > 10,
        "bootstrap tests were run"
    );
    assert_eq!(one, report("3"), "--jobs 1 and --jobs 3 give other bytes");
    let o = bugnav(&["report", out.to_str().unwrap(), "--jobs", "0"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--jobs"));
}

#[test]
fn missing_empty_and_incompatible_folders_give_clear_errors() {
    let missing = tmp("report-missing");
    let o = bugnav(&["report", missing.to_str().unwrap()]);
    assert!(
        !o.status.success()
            && String::from_utf8_lossy(&o.stderr).contains("no such results folder")
    );
    let empty = tmp("report-empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = bugnav(&["report", empty.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a bugnav results folder"));
    // A folder written by another version.
    let old = tmp("report-old");
    ok(&bugnav(&[
        "sweep",
        &repo("examples/studies/smoke.toml"),
        "--out",
        old.to_str().unwrap(),
    ]));
    let p = old.join("provenance.json");
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace(env!("CARGO_PKG_VERSION"), "0.0.9");
    std::fs::write(&p, text).unwrap();
    let o = bugnav(&["report", old.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("written by bugnav 0.0.9")
            && err.contains("incompatible"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1);
    // An unfinished sweep.
    std::fs::write(
        &p,
        std::fs::read_to_string(&p)
            .unwrap()
            .replace("0.0.9", env!("CARGO_PKG_VERSION")),
    )
    .unwrap();
    std::fs::rename(old.join("runs.csv"), old.join("runs.csv.part")).unwrap();
    let o = bugnav(&["report", old.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("has not finished"));
}

/// A study on two map sets with a noise setting one of its algorithms ignores: the
/// success table gives the spread across the sets and marks the ignored cells, the bar
/// chart draws the set range, and the page lists the ignored setting.
#[test]
fn the_report_shows_map_set_spread_and_ignored_noise() {
    let d = tmp("report-sets");
    std::fs::create_dir_all(&d).unwrap();
    let study = d.join("sets.toml");
    std::fs::write(
        &study,
        "name = \"sets\"\nmap_sets = 2\ntime_limit = 30.0\n[[experiment]]\nname = \"fp\"\n\
         algorithms = [\"bug2\", \"alg2\"]\nenvironments = { generated = 3 }\n\
         noise = { false_positive = [0.0, 0.01] }\n",
    )
    .unwrap();
    let out = d.join("out");
    let o = bugnav(&[
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bug2 ignores false_positive"), "{err}");
    ok(&bugnav(&[
        "report",
        out.to_str().unwrap(),
        "--no-trajectories",
    ]));
    let table = std::fs::read_to_string(out.join("report/tables/success.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (algo, level, sets, ignored, n) = (
        col("algorithm"),
        col("level"),
        col("map sets"),
        col("ignored noise"),
        col("episodes"),
    );
    for line in table.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[sets], "2", "{line}");
        assert_eq!(f[n], "6", "{line}");
        let expect = if f[algo] == "bug2" && f[level] != "0" {
            "false_positive"
        } else {
            ""
        };
        assert_eq!(f[ignored], expect, "{line}");
    }
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    assert!(html.contains("id=\"ignored-noise\"") && html.contains("bug2 ignores false_positive"));
    let chart = std::fs::read_to_string(out.join("report/figures/fp_success.svg")).unwrap();
    assert!(chart.contains("map sets"), "no set range in the bar chart");
    std::fs::remove_dir_all(&d).unwrap();
}
