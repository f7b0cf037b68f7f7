//! Built-in studies. Their text is the example files in `examples/studies/`, compiled
//! in, so that the preset and the example can never drift apart.

use std::path::Path;

use crate::study::{Study, StudyError};

/// The paper's five experiments (`examples/studies/paper.toml`).
pub const PAPER: &str = include_str!("../../../examples/studies/paper.toml");
/// The smoke study (`examples/studies/smoke.toml`).
pub const SMOKE: &str = include_str!("../../../examples/studies/smoke.toml");
/// Every behaviour under every noise on 1 000 maps (`examples/studies/survey.toml`).
pub const SURVEY: &str = include_str!("../../../examples/studies/survey.toml");

/// The maps of each experiment of the survey, and of its quick version.
const SURVEY_MAPS: (&str, &str) = ("generated = 1000 }", "generated = 100 }");

/// The names of the presets.
pub const NAMES: &[&str] = &["paper", "smoke", "survey", "survey-quick"];

/// `survey-quick`: the survey on the first 100 of its maps, everything else the same.
/// Made from the survey's text, so that the two cannot drift apart; the results
/// folder's `study.toml` is this text.
///
/// ```
/// use bugnav_study::presets::{preset, survey_quick};
/// let (full, quick) = (preset("survey").unwrap(), preset("survey-quick").unwrap());
/// assert_eq!(quick.file.name, "survey-quick");
/// assert_eq!(10 * quick.episodes(), full.episodes());
/// assert!(survey_quick().contains("generated = 100 }"));
/// ```
pub fn survey_quick() -> String {
    SURVEY
        .replacen("name = \"survey\"", "name = \"survey-quick\"", 1)
        .replacen(
            "description = \"",
            "description = \"The first 100 maps of the survey. ",
            1,
        )
        .replace(SURVEY_MAPS.0, SURVEY_MAPS.1)
}

/// A preset study by name.
///
/// ```
/// let paper = bugnav_study::presets::preset("paper").unwrap();
/// assert_eq!(paper.experiments.len(), 5);
/// assert_eq!(paper.episodes(), 10_025);
/// ```
pub fn preset(name: &str) -> Result<Study, StudyError> {
    preset_scaled(name, 1)
}

/// A preset on `map_sets` independent map sets (`bugnav study NAME --scale K`): the
/// preset's text with `map_sets = K` in front, so that the results folder's copy of the
/// study says how it was run. One set is the preset exactly, text and all.
///
/// ```
/// let five = bugnav_study::presets::preset_scaled("paper", 5).unwrap();
/// assert_eq!(five.episodes(), 5 * 10_025);
/// assert!(five.text.starts_with("map_sets = 5\n"));
/// assert_eq!(bugnav_study::presets::preset_scaled("paper", 1).unwrap().text,
///            bugnav_study::presets::PAPER);
/// ```
pub fn preset_scaled(name: &str, map_sets: u32) -> Result<Study, StudyError> {
    let quick;
    let text = match name {
        "paper" => PAPER,
        "smoke" => SMOKE,
        "survey" => SURVEY,
        "survey-quick" => {
            quick = survey_quick();
            &quick
        }
        _ => {
            return Err(StudyError {
                origin: "bugnav study".into(),
                message: format!("unknown preset '{name}'; presets: {}", NAMES.join(", ")),
            });
        }
    };
    if map_sets == 1 {
        return Study::from_toml(text, &format!("preset {name}"), Path::new("."));
    }
    let scaled = format!("map_sets = {map_sets}\n{text}");
    Study::from_toml(&scaled, &format!("preset {name}"), Path::new("."))
}
