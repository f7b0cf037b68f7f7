//! Which figures of the paper a report's figure corresponds to, and whether it does at
//! all: a caption cites the paper's figure numbers only for the paper's own study (the
//! built-in `paper` preset, i.e. `examples/studies/paper.toml`), since for any other
//! study "cf. Fig. 13" would claim a correspondence that is not there.

use bugnav_study::presets;
use bugnav_study::study::{Study, StudyFile};

/// The kinds of figure the report draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Success-rate bars.
    Success,
    /// Length / A* box plots.
    Length,
    /// Trajectory small multiples.
    Trajectories,
}

/// Whether `study` is the paper's: its study file says the same as the preset's
/// (compared parsed, so comments, key order and layout do not matter, nor do the
/// description and the `[report]` choices, which change no episode, nor `map_sets`:
/// `study paper --scale K` runs the paper's experiments on more maps). A copy with any
/// other change (fewer environments, another seed) is a study of its own.
pub(crate) fn is_paper_study(study: &Study) -> bool {
    let Ok(paper) = presets::preset("paper") else {
        return false;
    };
    let essence = |f: &StudyFile| {
        let mut f = f.clone();
        f.description.clear();
        f.report = None;
        f.map_sets = 1;
        f
    };
    essence(&study.file) == essence(&paper.file)
}

/// The paper's figure for an experiment's figure of this kind, if the study is the
/// paper's and the paper has one (numbers as in `data/paper_figures.toml`).
pub(crate) fn figure(is_paper: bool, experiment: &str, kind: Kind) -> Option<&'static str> {
    if !is_paper {
        return None;
    }
    Some(match (experiment, kind) {
        ("perfect", Kind::Success) => "Fig. 12a",
        ("perfect", Kind::Length) => "Fig. 12b",
        ("perfect", Kind::Trajectories) => "Fig. 13",
        ("odometry", Kind::Success) => "Fig. 14a",
        ("odometry", Kind::Trajectories) => "Fig. 15",
        ("false_positive", Kind::Success) => "Fig. 16b",
        ("false_negative", Kind::Success) => "Fig. 16d",
        ("false_positive" | "false_negative", Kind::Trajectories) => "Fig. 17",
        ("distance_noise", Kind::Success) => "Fig. 18b",
        ("distance_noise", Kind::Trajectories) => "Fig. 19",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_preset_is_the_paper_and_a_changed_copy_is_not() {
        let paper = presets::preset("paper").unwrap();
        assert!(is_paper_study(&paper));
        let with_report = format!("{}\n[report]\nenv = 3\n", presets::PAPER);
        let s = Study::from_toml(&with_report, "copy", std::path::Path::new(".")).unwrap();
        assert!(is_paper_study(&s));
        assert!(is_paper_study(&presets::preset_scaled("paper", 5).unwrap()));
        let other = presets::PAPER.replace("seed = 2018", "seed = 2019");
        let s = Study::from_toml(&other, "copy", std::path::Path::new(".")).unwrap();
        assert!(!is_paper_study(&s));
        assert!(!is_paper_study(&presets::preset("smoke").unwrap()));
        assert_eq!(figure(false, "perfect", Kind::Trajectories), None);
    }

    /// The success figures cited are the ones the published data names.
    #[test]
    fn success_figures_match_the_paper_data() {
        let data: toml::Table = toml::from_str(include_str!("../data/paper_figures.toml")).unwrap();
        let success = data["success"].as_array().unwrap();
        for e in [
            "perfect",
            "odometry",
            "false_positive",
            "false_negative",
            "distance_noise",
        ] {
            let f = figure(true, e, Kind::Success).unwrap();
            assert!(
                success
                    .iter()
                    .any(|s| s["figure"].as_str() == Some(f) && s["experiment"].as_str() == Some(e)),
                "{e}: {f}"
            );
        }
    }
}
