//! The value parsers of the CLI's flags: one place for what a valid number is, so every
//! flag says the same thing about a bad value.

fn number(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("not a finite number: '{s}'")),
    }
}

/// A probability in [0, 1].
pub fn probability(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(format!("must be a probability in [0, 1], found {x}"))
    }
}

/// A number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("must be a positive number, found {x}"))
    }
}

/// A number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("must be a number >= 0, found {x}"))
    }
}

/// A whole number >= 1 (threads).
pub fn count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("must be a whole number >= 1, found '{s}'")),
    }
}

/// "X,Y" or "X,Y,HEADING": a position and a heading (0 if not given).
pub fn pose(s: &str) -> Result<([f64; 2], f64), String> {
    let v: Result<Vec<f64>, String> = s.split(',').map(number).collect();
    match v.as_deref() {
        Ok([x, y]) => Ok(([*x, *y], 0.0)),
        Ok([x, y, h]) => Ok(([*x, *y], *h)),
        _ => Err(format!(
            "expected X,Y or X,Y,HEADING (finite numbers), found '{s}'"
        )),
    }
}

/// "X,Y": a position.
pub fn pair(s: &str) -> Result<[f64; 2], String> {
    match pose(s) {
        Ok((p, _)) if s.split(',').count() == 2 => Ok(p),
        _ => Err(format!("expected X,Y (finite numbers), found '{s}'")),
    }
}

/// `bugnav run --noise`: `KEY=VALUE` pairs, comma-separated, with the keys of a study's
/// `noise` table except the recognition failures (which have flags of their own), checked
/// as a study checks its levels.
pub fn noise(s: &str) -> Result<bugnav_study::study::NoiseLevels, String> {
    use bugnav_study::study::{AXES, NoiseLevels};
    let mut values = [0.0; AXES.len()];
    let mut seen = [false; AXES.len()];
    for pair in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((key, value)) = pair.split_once('=') else {
            return Err(format!("expected KEY=VALUE, found '{pair}'"));
        };
        let key = key.trim();
        let Some(k) = AXES.iter().position(|a| *a == key) else {
            return Err(format!(
                "unknown noise '{key}' (one of {})",
                AXES.join(", ")
            ));
        };
        if matches!(key, "false_positive" | "false_negative") {
            return Err(format!("{key}: use --{}", key.replace('_', "-")));
        }
        if std::mem::replace(&mut seen[k], true) {
            return Err(format!("{key} is given twice"));
        }
        values[k] = number(value).map_err(|e| format!("{key}: {e}"))?;
    }
    let levels = NoiseLevels::from_values(values);
    levels.check("noise")?;
    Ok(levels)
}

/// The report's figure formats (SVG is always written: the page embeds it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Formats {
    /// Also PDF.
    pub pdf: bool,
}

/// The report's figure formats: a comma-separated list of `svg` and `pdf`.
pub fn formats(s: &str) -> Result<Formats, String> {
    let mut pdf = false;
    for f in s.split(',').map(str::trim) {
        match f {
            "svg" => {}
            "pdf" => pdf = true,
            _ => {
                return Err(format!(
                    "unknown format '{f}'; formats: svg, pdf (comma-separated)"
                ));
            }
        }
    }
    Ok(Formats { pdf })
}
