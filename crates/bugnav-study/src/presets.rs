//! Built-in studies. Their text is the example files in `examples/studies/`, compiled
//! in, so that the preset and the example can never drift apart.

use std::path::Path;

use crate::study::{Study, StudyError};

/// The paper's five experiments (`examples/studies/paper.toml`).
pub const PAPER: &str = include_str!("../../../examples/studies/paper.toml");
/// The smoke study (`examples/studies/smoke.toml`).
pub const SMOKE: &str = include_str!("../../../examples/studies/smoke.toml");

/// The names of the presets.
pub const NAMES: &[&str] = &["paper", "smoke"];

/// A preset study by name.
///
/// ```
/// let paper = bugnav_study::presets::preset("paper").unwrap();
/// assert_eq!(paper.experiments.len(), 5);
/// assert_eq!(paper.episodes(), 10_025);
/// ```
pub fn preset(name: &str) -> Result<Study, StudyError> {
    let text = match name {
        "paper" => PAPER,
        "smoke" => SMOKE,
        _ => {
            return Err(StudyError {
                origin: "bugnav study".into(),
                message: format!("unknown preset '{name}'; presets: {}", NAMES.join(", ")),
            });
        }
    };
    Study::from_toml(text, &format!("preset {name}"), Path::new("."))
}
