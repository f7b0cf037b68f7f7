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
