//! The survey's report pages (`[report] baseline`): the survey study itself, on two maps
//! and 20 s episodes, swept and reported by the command.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::*;

/// The survey preset's own text, on two maps and 20 s episodes.
fn tiny_survey() -> String {
    let text = std::fs::read_to_string(repo("examples/studies/survey.toml")).unwrap();
    assert!(text.contains("generated = 1000 }") && text.contains("time_limit = 300.0"));
    text.replace("generated = 1000 }", "generated = 2 }")
        .replace("time_limit = 300.0", "time_limit = 20.0")
}

fn swept(name: &str) -> PathBuf {
    let out = sweep_text(name, &tiny_survey());
    ok(&bugnav(&["report", out.to_str().unwrap()]));
    out
}

fn csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let split = |l: &str| -> Vec<String> {
        // The survey tables quote fields with commas; none holds a quote.
        let mut out = Vec::new();
        let (mut field, mut quoted) = (String::new(), false);
        for c in l.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => out.push(std::mem::take(&mut field)),
                c => field.push(c),
            }
        }
        out.push(field);
        out
    };
    let header = split(lines.next().unwrap());
    lines
        .map(|l| header.iter().cloned().zip(split(l)).collect())
        .collect()
}

#[test]
fn the_survey_report_ranks_groups_profiles_and_tabulates_the_family() {
    let out = swept("survey-report");
    let every: Vec<&str> = bugnav_sim::registry::ALGORITHMS
        .iter()
        .map(|a| a.name)
        .collect();
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    for id in [
        "id=\"survey\"",
        "id=\"survey-ranking\"",
        "id=\"survey-family\"",
        "id=\"survey-conclusions\"",
        "id=\"survey_profiles.svg\"",
        "id=\"survey_memory.svg\"",
    ] {
        assert!(html.contains(id), "{id} missing from the page");
    }
    // Many algorithms: no pairwise bootstrap table, the McNemar pairs instead.
    assert!(!out.join("report/tables/bootstrap.csv").exists());
    assert!(out.join("report/tables/survey_pairs.csv").exists());

    // The ranking: every algorithm in every condition (26: the baseline and 25 levels).
    let ranking = csv(&out.join("report/tables/survey_ranking.csv"));
    assert_eq!(ranking.len(), 26 * every.len());
    let runs = csv(&out.join("runs.csv"));
    let successes = |experiment: &str, algorithm: &str, axis: &str, level: &str| {
        runs.iter()
            .filter(|r| {
                r["experiment"] == experiment
                    && r["algorithm"] == algorithm
                    && (axis == "none" || r["noise_axis"] == axis)
                    && (axis == "none" || r["noise_level"].parse::<f64>() == level.parse::<f64>())
            })
            .filter(|r| r["success"] == "true")
            .count()
    };
    for row in &ranking {
        let (experiment, algorithm) = (&row["experiment"], &row["algorithm"]);
        let carried = row["noise-free runs carried over"] == "yes";
        let ran = runs
            .iter()
            .any(|r| &r["experiment"] == experiment && &r["algorithm"] == algorithm);
        // Carried over exactly when the algorithm was not run under this noise ...
        assert_eq!(carried, !ran, "{experiment} {algorithm}");
        // ... and then with its noise-free successes; else with its own.
        let expected = if carried {
            successes("perfect", algorithm, "none", "0")
        } else {
            successes(experiment, algorithm, &row["axis"], &row["level"])
        };
        assert_eq!(
            row["successes"].parse::<usize>().unwrap(),
            expected,
            "{row:?}"
        );
        assert_eq!(row["episodes"], "2", "{row:?}");
        assert!(!row["group"].is_empty());
        if row["rank"] == "1" {
            assert!(row["group"].starts_with('a'), "{row:?}");
        }
    }
    // Odometry drift cannot reach the three behaviours that do not read odometry.
    for a in ["pledge", "random-walk", "ibug"] {
        assert!(
            ranking
                .iter()
                .filter(|r| r["experiment"] == "odometry" && r["algorithm"] == a)
                .all(|r| r["noise-free runs carried over"] == "yes")
        );
    }

    // The family: every algorithm, with its state size, sensor and origin.
    let family = csv(&out.join("report/tables/survey_family.csv"));
    assert_eq!(family.len(), every.len());
    for row in &family {
        let name = row["algorithm"].as_str();
        let info = bugnav_sim::registry::find(name).unwrap();
        assert_eq!(
            row["state bytes"],
            bugnav_core::algorithms::state_bytes(name)
                .unwrap()
                .to_string()
        );
        assert_eq!(row["sensor"], info.robot.default_sensor().to_string());
        assert_eq!(row["origin"], info.origin().describe());
        assert_eq!(row["category"], info.category);
    }

    // The profiles: a panel per noise axis, every algorithm in the legend; the scatter:
    // a point per algorithm.
    let profiles = std::fs::read_to_string(out.join("report/figures/survey_profiles.svg")).unwrap();
    for axis in [
        "odometry sigma",
        "distance sigma",
        "false positive",
        "false negative",
        "range sigma",
        "range dropout",
    ] {
        assert!(profiles.contains(&format!(">{axis}</text>")), "{axis}");
    }
    let memory = std::fs::read_to_string(out.join("report/figures/survey_memory.svg")).unwrap();
    for a in &every {
        assert!(profiles.contains(&format!(">{a}</text>")), "{a}");
        assert!(memory.contains(&format!(">{a}</text>")), "{a}");
    }

    // The conclusions: one per condition and one per axis, each naming its test.
    let words = csv(&out.join("report/tables/survey_conclusions.csv"));
    assert_eq!(words.len(), 26 + 6);
    assert!(words.iter().all(|w| w["conclusion"].contains("McNemar")));

    // The same folder reported again gives the same bytes.
    let before = std::fs::read(out.join("report/tables/survey_pairs.csv")).unwrap();
    ok(&bugnav(&["report", out.to_str().unwrap()]));
    assert_eq!(
        before,
        std::fs::read(out.join("report/tables/survey_pairs.csv")).unwrap()
    );
}
