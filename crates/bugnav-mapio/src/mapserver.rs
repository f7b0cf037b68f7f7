//! ROS map_server maps: a YAML file naming a PGM or PNG image (<http://wiki.ros.org/map_server>).
//!
//! # Keys
//!
//! | key | meaning | default |
//! |-----|---------|---------|
//! | `image` | image path, relative to the YAML file's directory unless absolute | required |
//! | `resolution` | metres per pixel, finite > 0 | required |
//! | `origin` | `[x, y, yaw]` of the lower-left pixel; yaw must be 0 (or left out) | required |
//! | `negate` | 0 or 1 (`false` / `true` also accepted): swap black and white | 0 |
//! | `occupied_thresh` | within [0, 1], above `free_thresh` | 0.65 |
//! | `free_thresh` | within [0, 1] | 0.196 |
//! | `mode` | `trinary`, `scale` or `raw` | `trinary` |
//! | `start` | bugnav extension: `[x, y]` or `[x, y, heading]` (heading 0 if left out) | none |
//! | `target` | bugnav extension: `[x, y]` | none |
//!
//! Other keys are ignored (real files sometimes carry extras). A key given the YAML null
//! (e.g. `mode:` with nothing after it) counts as absent. Numbers may also be written as
//! quoted strings (`"0.05"`), which yaml-cpp (and so map_server) accepts too.
//!
//! # Pixel semantics
//!
//! The image must be 8-bit greyscale (see [`crate::image`] for the accepted PNG and PGM
//! variants; an RGB or alpha image is refused). Image rows are top-down: the last row is
//! the bottom of the map, at `origin.y` ([`crate::Axes::Ros`] orientation). For a pixel
//! value `v`, as map_server does:
//!
//! * `trinary` and `scale`: `p = (255 - v) / 255`, or `v / 255` with `negate: 1`;
//!   `p > occupied_thresh` is [`Cell::Occupied`], `p < free_thresh` is [`Cell::Free`],
//!   anything else [`Cell::Unknown`]. (`scale` differs from `trinary` in map_server only
//!   by grading the cells in between, which a three-state grid cannot hold.)
//! * `raw`: map_server copies the value (`255 - v` with `negate: 1`) into the occupancy
//!   grid, where 0..=100 is an occupancy percentage and 255 (-1 as a signed byte) is
//!   unknown. bugnav's choice: a value `r` in 0..=100 is the probability `p = r / 100`,
//!   classified with the same thresholds as above (so 0 is free, 100 occupied); a value
//!   above 100, ROS's 255 = unknown included, is [`Cell::Unknown`].
//!
//! # Writing
//!
//! [`write_map_server`] writes the YAML and a PGM beside it (same stem, `.pgm`) in
//! `trinary` mode with ROS's values (0 occupied, 254 free, 205 unknown), so that
//! [`read_map_server`] gives back exactly the same grid and endpoints.

use std::path::{Path, PathBuf};

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::error::EnvError;
use crate::fileio::{
    MAX_IMAGE_FILE_BYTES, MAX_YAML_FILE_BYTES, read_capped, read_regular_file, same_file,
};
use crate::grid::{Cell, Grid};
use crate::image::{
    self, GrayImage, check_endpoints, check_grid, decode_gray, truncate_for_message, write_atomic,
};
use crate::options::Endpoints;

/// map_server's default `occupied_thresh`.
pub const DEFAULT_OCCUPIED_THRESH: f64 = 0.65;

/// map_server's default `free_thresh`.
pub const DEFAULT_FREE_THRESH: f64 = 0.196;

/// How pixel values are interpreted (map_server's `mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MapMode {
    /// Occupied / free / unknown by thresholds.
    #[default]
    Trinary,
    /// map_server's graded occupancy; for a three-state grid the same as `Trinary`.
    Scale,
    /// Pixel values are occupancy percentages (see the [module documentation](self)).
    Raw,
}

/// The content of a map_server YAML file, validated.
///
/// ```
/// use bugnav_mapio::mapserver::{MapMode, parse_map_server_yaml};
/// let y = parse_map_server_yaml("image: m.pgm\nresolution: 0.05\norigin: [-1, -2, 0]\n",
///                               "m.yaml").unwrap();
/// assert_eq!(y.image, std::path::PathBuf::from("m.pgm"));
/// assert_eq!((y.resolution, y.origin), (0.05, [-1.0, -2.0]));
/// assert_eq!((y.mode, y.negate, y.occupied_thresh, y.free_thresh),
///            (MapMode::Trinary, false, 0.65, 0.196));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct MapServerYaml {
    /// The `image` key as written (relative paths are relative to the YAML's directory).
    pub image: PathBuf,
    /// Metres per pixel.
    pub resolution: f64,
    /// World position of the lower-left corner of the lower-left pixel (yaw is always 0).
    pub origin: [f64; 2],
    /// Whether black and white are swapped.
    pub negate: bool,
    /// Occupancy probability above which a pixel is occupied.
    pub occupied_thresh: f64,
    /// Occupancy probability below which a pixel is free.
    pub free_thresh: f64,
    /// How pixel values are interpreted.
    pub mode: MapMode,
    /// The bugnav `start` and `target` keys.
    pub endpoints: Endpoints,
}

impl MapServerYaml {
    /// The cell a pixel value stands for (see the [module documentation](self)).
    ///
    /// ```
    /// use bugnav_mapio::mapserver::parse_map_server_yaml;
    /// use bugnav_mapio::Cell;
    /// let y = parse_map_server_yaml("image: a.png\nresolution: 1\norigin: [0, 0]", "a.yaml").unwrap();
    /// assert_eq!([y.cell(0), y.cell(205), y.cell(254)], [Cell::Occupied, Cell::Unknown, Cell::Free]);
    /// ```
    pub fn cell(&self, v: u8) -> Cell {
        let v = if self.negate { 255 - v } else { v };
        let p = match self.mode {
            MapMode::Trinary | MapMode::Scale => f64::from(255 - v) / 255.0,
            MapMode::Raw if v <= 100 => f64::from(v) / 100.0,
            MapMode::Raw => return Cell::Unknown,
        };
        if p > self.occupied_thresh {
            Cell::Occupied
        } else if p < self.free_thresh {
            Cell::Free
        } else {
            Cell::Unknown
        }
    }

    /// The grid of a decoded image under these settings (rows top-down, the last row at
    /// `origin.y`). `img` is meant to be as [`decode_gray`] returns it, with `width x
    /// height` pixels; missing pixels are left free, extra ones ignored.
    ///
    /// ```
    /// use bugnav_mapio::image::decode_gray;
    /// use bugnav_mapio::mapserver::parse_map_server_yaml;
    /// use bugnav_mapio::Cell;
    /// let y = parse_map_server_yaml("image: a.pgm\nresolution: 1\norigin: [0, 0, 0]", "a.yaml").unwrap();
    /// let img = decode_gray(b"P2 2 2 255\n0 254\n254 205\n", "a.pgm").unwrap();
    /// let g = y.grid(&img);
    /// assert_eq!(g.get(0, 1), Cell::Occupied); // top-left pixel
    /// assert_eq!(g.get(1, 0), Cell::Unknown); // bottom-right pixel
    /// ```
    pub fn grid(&self, img: &GrayImage) -> Grid {
        let mut g = Grid::new(img.width, img.height, self.resolution, self.origin);
        let mut lut = [Cell::Free; 256];
        for (v, c) in lut.iter_mut().enumerate() {
            *c = self.cell(v as u8);
        }
        let rows = img.pixels.chunks(img.width.max(1)).take(img.height);
        for (r, row) in rows.enumerate() {
            let j = img.height - 1 - r;
            for (i, &v) in row.iter().enumerate() {
                g.cells[j * img.width + i] = lut[usize::from(v)];
            }
        }
        g
    }
}

/// A YAML value, as much of it as map_server files need.
#[derive(Clone, Debug, PartialEq)]
enum Yv {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Seq(Vec<Yv>),
    Map(Vec<(Yv, Yv)>),
}

impl Yv {
    fn describe(&self) -> String {
        match self {
            Yv::Null => "null".into(),
            Yv::Bool(b) => format!("{b}"),
            Yv::Num(v) => format!("{v}"),
            Yv::Str(s) => format!("{:?}", truncate_for_message(s)),
            Yv::Seq(v) => format!("a list of {}", v.len()),
            Yv::Map(_) => "a mapping".into(),
        }
    }
}

impl<'de> Deserialize<'de> for Yv {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Yv;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a YAML value")
            }
            fn visit_bool<E>(self, v: bool) -> Result<Yv, E> {
                Ok(Yv::Bool(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Yv, E> {
                Ok(Yv::Num(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Yv, E> {
                Ok(Yv::Num(v as f64))
            }
            fn visit_i128<E>(self, v: i128) -> Result<Yv, E> {
                Ok(Yv::Num(v as f64))
            }
            fn visit_u128<E>(self, v: u128) -> Result<Yv, E> {
                Ok(Yv::Num(v as f64))
            }
            fn visit_f64<E>(self, v: f64) -> Result<Yv, E> {
                Ok(Yv::Num(v))
            }
            fn visit_str<E>(self, v: &str) -> Result<Yv, E> {
                Ok(Yv::Str(v.to_owned()))
            }
            fn visit_string<E>(self, v: String) -> Result<Yv, E> {
                Ok(Yv::Str(v))
            }
            fn visit_bytes<E>(self, v: &[u8]) -> Result<Yv, E> {
                Ok(Yv::Str(String::from_utf8_lossy(v).into_owned()))
            }
            fn visit_unit<E>(self) -> Result<Yv, E> {
                Ok(Yv::Null)
            }
            fn visit_none<E>(self) -> Result<Yv, E> {
                Ok(Yv::Null)
            }
            fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Yv, D::Error> {
                Yv::deserialize(d)
            }
            fn visit_newtype_struct<D: Deserializer<'de>>(self, d: D) -> Result<Yv, D::Error> {
                Yv::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Yv, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element()? {
                    v.push(x);
                }
                Ok(Yv::Seq(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Yv, A::Error> {
                let mut v = Vec::new();
                while let Some(k) = a.next_key::<Yv>()? {
                    v.push((k, a.next_value()?));
                }
                Ok(Yv::Map(v))
            }
            fn visit_enum<A: de::EnumAccess<'de>>(self, a: A) -> Result<Yv, A::Error> {
                // A tagged value (`!tag x`): keep nothing usable of it.
                let (_, variant): (IgnoredAny, _) = a.variant()?;
                de::VariantAccess::newtype_variant::<IgnoredAny>(variant)?;
                Ok(Yv::Str("(tagged value)".into()))
            }
        }
        d.deserialize_any(V)
    }
}

/// Parser options: non-finite numbers reach the key checks, which name the key.
fn yaml_options() -> serde_saphyr::Options {
    serde_saphyr::options! {
        non_finite_float_policy: serde_saphyr::NonFiniteFloatPolicy::PassThrough,
        with_snippet: false,
    }
}

/// serde-saphyr's message on one line.
fn yaml_message(e: &serde_saphyr::Error) -> String {
    let text = e.render_with_options(serde_saphyr::render_options! {
        formatter: &serde_saphyr::UserMessageFormatter,
        snippets: serde_saphyr::SnippetMode::Off,
    });
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Parses and validates the text of a map_server YAML file; errors name `origin_name`.
/// Never panics, whatever the text.
///
/// ```
/// use bugnav_mapio::mapserver::parse_map_server_yaml;
/// let e = parse_map_server_yaml("image: m.pgm\nresolution: 0\norigin: [0, 0, 0]", "m.yaml")
///     .unwrap_err();
/// assert_eq!(e.to_string(), "m.yaml: resolution: 0 is not a positive finite number");
/// let e = parse_map_server_yaml("image: m.pgm\nresolution: 1\norigin: [0, 0, 0.5]", "m.yaml")
///     .unwrap_err();
/// assert!(e.message.contains("yaw"));
/// ```
pub fn parse_map_server_yaml(text: &str, origin_name: &str) -> Result<MapServerYaml, EnvError> {
    let fail = |m: String| EnvError::new(origin_name, m);
    let root: Yv = serde_saphyr::from_str_with_options(text, yaml_options())
        .map_err(|e| fail(format!("not valid YAML: {}", yaml_message(&e))))?;
    let entries = match root {
        Yv::Map(entries) => entries,
        Yv::Null => {
            return Err(fail(
                "is empty; expected map_server keys (image, resolution, origin, ...)".into(),
            ));
        }
        other => {
            return Err(fail(format!(
                "is {}, not a mapping of map_server keys (image, resolution, origin, ...)",
                other.describe()
            )));
        }
    };
    const KEYS: [&str; 9] = [
        "image",
        "resolution",
        "origin",
        "negate",
        "occupied_thresh",
        "free_thresh",
        "mode",
        "start",
        "target",
    ];
    let mut found: [Option<&Yv>; 9] = [None; 9];
    for (k, v) in &entries {
        let Yv::Str(k) = k else { continue };
        let Some(slot) = KEYS.iter().position(|key| key == k) else {
            continue;
        };
        if found[slot].is_some() {
            return Err(fail(format!("key `{k}` appears more than once")));
        }
        if *v != Yv::Null {
            found[slot] = Some(v);
        }
    }
    let [
        image,
        resolution,
        origin,
        negate,
        occ,
        free,
        mode,
        start,
        target,
    ] = found;

    let number = |key: &str, v: &Yv| -> Result<f64, EnvError> {
        let x = match v {
            Yv::Num(x) => Some(*x),
            Yv::Str(s) => s.trim().parse::<f64>().ok(),
            _ => None,
        };
        let x = x.ok_or_else(|| fail(format!("{key}: {} is not a number", v.describe())))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(fail(format!("{key}: {x} is not a finite number")))
        }
    };
    let numbers = |key: &str, v: &Yv, counts: &[usize], shape: &str| {
        let Yv::Seq(items) = v else {
            return Err(fail(format!(
                "{key}: expected a list {shape}, found {}",
                v.describe()
            )));
        };
        if !counts.contains(&items.len()) {
            return Err(fail(format!(
                "{key}: expected a list {shape}, found {} values",
                items.len()
            )));
        }
        items
            .iter()
            .map(|x| number(key, x))
            .collect::<Result<Vec<f64>, EnvError>>()
    };
    fn required<'a>(origin_name: &str, key: &str, v: Option<&'a Yv>) -> Result<&'a Yv, EnvError> {
        v.ok_or_else(|| EnvError::new(origin_name, format!("missing key `{key}`")))
    }

    let image = match required(origin_name, "image", image)? {
        Yv::Str(s) if !s.is_empty() => PathBuf::from(s),
        // A plain scalar that YAML reads as a number or boolean (`image: 0.10`): the file
        // name is its text as written.
        Yv::Num(_) | Yv::Bool(_) => {
            #[derive(serde::Deserialize)]
            struct ImageText {
                image: String,
            }
            let t: ImageText = serde_saphyr::from_str_with_options(text, yaml_options())
                .map_err(|e| fail(format!("image: {}", yaml_message(&e))))?;
            PathBuf::from(t.image)
        }
        v => {
            return Err(fail(format!(
                "image: expected a file name, found {}",
                v.describe()
            )));
        }
    };
    let resolution = number(
        "resolution",
        required(origin_name, "resolution", resolution)?,
    )
    .map_err(|e| fail(e.message.replace("finite number", "positive finite number")))?;
    if resolution <= 0.0 {
        return Err(fail(format!(
            "resolution: {resolution} is not a positive finite number"
        )));
    }
    let o = numbers(
        "origin",
        required(origin_name, "origin", origin)?,
        &[2, 3],
        "[x, y, yaw]",
    )?;
    if let Some(&yaw) = o.get(2)
        && yaw != 0.0
    {
        return Err(fail(format!(
            "origin: yaw {yaw} is not 0; bugnav grids are axis-aligned (rotate the image \
             instead)"
        )));
    }
    let origin = [o[0], o[1]];
    let negate = match negate {
        None | Some(Yv::Bool(false)) => false,
        Some(Yv::Bool(true)) => true,
        Some(Yv::Num(x)) if *x == 0.0 => false,
        Some(Yv::Num(x)) if *x == 1.0 => true,
        Some(v) => {
            return Err(fail(format!("negate: {} is not 0 or 1", v.describe())));
        }
    };
    let thresh = |key: &str, v: Option<&Yv>, default: f64| -> Result<f64, EnvError> {
        let Some(v) = v else { return Ok(default) };
        let t = number(key, v)?;
        if (0.0..=1.0).contains(&t) {
            Ok(t)
        } else {
            Err(fail(format!("{key}: {t} is not within [0, 1]")))
        }
    };
    let occupied_thresh = thresh("occupied_thresh", occ, DEFAULT_OCCUPIED_THRESH)?;
    let free_thresh = thresh("free_thresh", free, DEFAULT_FREE_THRESH)?;
    if free_thresh >= occupied_thresh {
        return Err(fail(format!(
            "free_thresh {free_thresh} must be below occupied_thresh {occupied_thresh}"
        )));
    }
    let mode = match mode {
        None => MapMode::Trinary,
        Some(Yv::Str(s)) if s == "trinary" => MapMode::Trinary,
        Some(Yv::Str(s)) if s == "scale" => MapMode::Scale,
        Some(Yv::Str(s)) if s == "raw" => MapMode::Raw,
        Some(v) => {
            return Err(fail(format!(
                "mode: {} is not trinary, scale or raw",
                v.describe()
            )));
        }
    };
    let start = start
        .map(|v| numbers("start", v, &[2, 3], "[x, y] or [x, y, heading]"))
        .transpose()?
        .map(|s| ([s[0], s[1]], s.get(2).copied().unwrap_or(0.0)));
    let target = target
        .map(|v| numbers("target", v, &[2], "[x, y]"))
        .transpose()?
        .map(|t| [t[0], t[1]]);
    Ok(MapServerYaml {
        image,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
        endpoints: Endpoints { start, target },
    })
}

/// Reads a ROS map_server map: the YAML file and the image it names.
///
/// ```
/// use bugnav_mapio::mapserver::{read_map_server, write_map_server};
/// use bugnav_mapio::{Cell, Endpoints, Grid};
/// let dir = std::env::temp_dir().join(format!("bugnav-doc-ms-read-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// std::fs::write(dir.join("room.pgm"), b"P2 2 1 255\n0 254\n").unwrap();
/// std::fs::write(dir.join("room.yaml"),
///                "image: room.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n").unwrap();
/// let (g, ends) = read_map_server(&dir.join("room.yaml")).unwrap();
/// assert_eq!(g.cells, vec![Cell::Occupied, Cell::Free]);
/// assert_eq!((g.resolution, g.origin), (0.5, [1.0, 2.0]));
/// assert_eq!(ends, Endpoints::default());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn read_map_server(yaml_path: &Path) -> Result<(Grid, Endpoints), EnvError> {
    let bytes = read_regular_file(yaml_path, MAX_YAML_FILE_BYTES, "map_server YAML file")?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| EnvError::new(yaml_path.display(), format!("is not UTF-8 text: {e}")))?;
    let yaml = parse_map_server_yaml(text, &yaml_path.display().to_string())?;
    let dir = yaml_path.parent().unwrap_or(Path::new(""));
    let image_path = dir.join(&yaml.image);
    let image_bytes = read_capped(&image_path, MAX_IMAGE_FILE_BYTES, "map image").map_err(|e| {
        EnvError::new(
            yaml_path.display(),
            format!(
                "cannot read its image {} (key `image`): {}",
                image_path.display(),
                e.trim_start_matches("cannot read: ")
            ),
        )
    })?;
    let img = decode_gray(&image_bytes, &image_path.display().to_string()).map_err(|e| {
        EnvError::new(
            e.origin,
            format!("{} (the image of {})", e.message, yaml_path.display()),
        )
    })?;
    Ok((yaml.grid(&img), yaml.endpoints))
}

/// A float in YAML: Rust's `{}` (exact round trip), with `.0` added to integral values so
/// that YAML reads a float (and `-0` keeps its sign).
fn yaml_float(x: f64) -> String {
    let s = format!("{x}");
    if s.bytes().all(|b| b.is_ascii_digit() || b == b'-') {
        s + ".0"
    } else {
        s
    }
}

/// A YAML double-quoted string.
fn yaml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Writes a ROS map_server map: the YAML at `yaml_path` and a PGM beside it (same stem,
/// `.pgm`, written first), both atomically. The YAML has `mode: trinary`, `negate: 0`,
/// the default thresholds, `origin: [x, y, 0.0]`, the resolution and the bugnav `start`
/// and `target` keys when known; [`read_map_server`] gives back the same grid and
/// endpoints.
///
/// ```
/// use bugnav_mapio::mapserver::{read_map_server, write_map_server};
/// use bugnav_mapio::{Cell, Endpoints, Grid};
/// let dir = std::env::temp_dir().join(format!("bugnav-doc-ms-write-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mut g = Grid::new(3, 2, 0.05, [-0.5, 0.25]);
/// g.set(1, 1, Cell::Occupied);
/// g.set(2, 0, Cell::Unknown);
/// let ends = Endpoints { start: Some(([-0.4, 0.3], 1.5)), target: None };
/// write_map_server(&dir.join("lab.yaml"), &g, &ends).unwrap();
/// assert!(dir.join("lab.pgm").exists());
/// assert_eq!(read_map_server(&dir.join("lab.yaml")).unwrap(), (g, ends));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_map_server(
    yaml_path: &Path,
    grid: &Grid,
    endpoints: &Endpoints,
) -> Result<(), EnvError> {
    check_grid(yaml_path, grid)?;
    check_endpoints(yaml_path, endpoints)?;
    let image_path = default_image_path(yaml_path)?;
    write_pair(
        yaml_path,
        &image_path,
        &image::pgm_bytes(&image_path, grid)?,
        grid,
        endpoints,
    )
}

/// The image [`write_map_server`] writes beside `yaml_path`: the same stem, `.pgm`.
fn default_image_path(yaml_path: &Path) -> Result<PathBuf, EnvError> {
    let image_path = yaml_path.with_extension("pgm");
    if image_path == yaml_path {
        return Err(EnvError::new(
            yaml_path.display(),
            "cannot write the map: the YAML path ends in .pgm, the name of its image",
        ));
    }
    Ok(image_path)
}

/// How many image names [`write_map_server_safely`] tries (`STEM.pgm`, `STEM-1.pgm`, ...).
pub const IMAGE_NAME_TRIES: u32 = 100;

/// [`write_map_server`] that never replaces a file it was not asked to write: not a file
/// in `protected` (the inputs of a conversion, compared as files, not as spellings, see
/// [`same_file`]), and not an unrelated file that happens to have the image's name. The
/// image is the first of `STEM.pgm`, `STEM-1.pgm`, ... `STEM-99.pgm` that is not
/// protected and either does not exist, or is the image the YAML already at
/// `yaml_path` references (a previous output of the same command), or already holds
/// exactly the bytes to be written. Returns the image's path. Refuses (one line) when
/// the YAML itself is protected or no name is free.
///
/// Why a fresh name rather than an error: `bugnav env convert room.pgm room.yaml`
/// should just work, writing `room-1.pgm` beside `room.yaml` instead of destroying its
/// own input. The image is written first, then the YAML, each atomically; a kill in
/// between leaves the new image (which the next run recognises by its bytes and reuses)
/// and the old YAML.
///
/// ```
/// use bugnav_mapio::mapserver::{read_map_server, write_map_server_safely};
/// use bugnav_mapio::{Endpoints, Grid};
/// let dir = std::env::temp_dir().join(format!("bugnav-doc-ms-safe-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// std::fs::write(dir.join("lab.pgm"), b"someone else's file").unwrap();
/// let g = Grid::new(3, 2, 0.05, [0.0, 0.0]);
/// let image = write_map_server_safely(&dir.join("lab.yaml"), &g, &Endpoints::default(), &[]).unwrap();
/// assert_eq!(image, dir.join("lab-1.pgm"));
/// assert_eq!(std::fs::read(dir.join("lab.pgm")).unwrap(), b"someone else's file");
/// assert_eq!(read_map_server(&dir.join("lab.yaml")).unwrap().0, g);
/// // Again: the YAML's own image is replaced, no third file appears.
/// let again = write_map_server_safely(&dir.join("lab.yaml"), &g, &Endpoints::default(), &[]).unwrap();
/// assert_eq!(again, image);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_map_server_safely(
    yaml_path: &Path,
    grid: &Grid,
    endpoints: &Endpoints,
    protected: &[&Path],
) -> Result<PathBuf, EnvError> {
    check_grid(yaml_path, grid)?;
    check_endpoints(yaml_path, endpoints)?;
    let fail = |m: String| EnvError::new(yaml_path.display(), format!("cannot write the map: {m}"));
    if let Some(p) = protected.iter().find(|p| same_file(yaml_path, p)) {
        return Err(fail(format!(
            "it is the input {}, which is never overwritten",
            p.display()
        )));
    }
    let default = default_image_path(yaml_path)?;
    let bytes = image::pgm_bytes(&default, grid)?;
    // The image the YAML already there references, if it is one of ours to replace.
    let referenced = read_capped(yaml_path, MAX_YAML_FILE_BYTES, "map_server YAML file")
        .ok()
        .and_then(|b| String::from_utf8(b).ok())
        .and_then(|t| parse_map_server_yaml(&t, "").ok())
        .map(|y| yaml_path.parent().unwrap_or(Path::new("")).join(y.image));
    let stem = default.file_stem().unwrap_or_default().to_os_string();
    let candidates = (0..IMAGE_NAME_TRIES).map(|k| {
        if k == 0 {
            default.clone()
        } else {
            let mut name = stem.clone();
            name.push(format!("-{k}.pgm"));
            default.with_file_name(name)
        }
    });
    let allowed = |c: &PathBuf| !protected.iter().any(|p| same_file(c, p)) && c != yaml_path;
    // The YAML's own image first (a re-run replaces it, leaving no orphan), else the
    // first name that is free or already holds these very bytes.
    let own = candidates
        .clone()
        .find(|c| referenced.as_deref().is_some_and(|r| same_file(c, r)))
        .filter(allowed);
    let chosen = own.or_else(|| {
        candidates.filter(allowed).find(|c| {
            std::fs::symlink_metadata(c).is_err()
                || read_capped(c, bytes.len() as u64, "map image").is_ok_and(|old| old == bytes)
        })
    });
    if let Some(image_path) = chosen {
        write_pair(yaml_path, &image_path, &bytes, grid, endpoints)?;
        return Ok(image_path);
    }
    Err(fail(format!(
        "{} and the next {} names for its image exist and are not this map's: \
         move them or choose another name",
        default.display(),
        IMAGE_NAME_TRIES - 1
    )))
}

/// Writes the PGM `image_bytes` to `image_path` (beside `yaml_path`), then the YAML
/// naming it, both atomically.
fn write_pair(
    yaml_path: &Path,
    image_path: &Path,
    image_bytes: &[u8],
    grid: &Grid,
    endpoints: &Endpoints,
) -> Result<(), EnvError> {
    let fail = |m: &str| EnvError::new(yaml_path.display(), format!("cannot write the map: {m}"));
    let image_name = image_path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| fail("the file name is not valid UTF-8"))?;
    let mut yaml = format!(
        "# ROS map_server map written by bugnav\n\
         image: {}\n\
         mode: trinary\n\
         resolution: {}\n\
         origin: [{}, {}, 0.0]\n\
         negate: 0\n\
         occupied_thresh: {DEFAULT_OCCUPIED_THRESH}\n\
         free_thresh: {DEFAULT_FREE_THRESH}\n",
        yaml_string(image_name),
        yaml_float(grid.resolution),
        yaml_float(grid.origin[0]),
        yaml_float(grid.origin[1]),
    );
    if let Some(([x, y], h)) = endpoints.start {
        yaml += &format!(
            "start: [{}, {}, {}]\n",
            yaml_float(x),
            yaml_float(y),
            yaml_float(h)
        );
    }
    if let Some([x, y]) = endpoints.target {
        yaml += &format!("target: [{}, {}]\n", yaml_float(x), yaml_float(y));
    }
    write_atomic(image_path, image_bytes)?;
    write_atomic(yaml_path, yaml.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n";

    fn parse(extra: &str) -> Result<MapServerYaml, EnvError> {
        parse_map_server_yaml(&format!("{BASE}{extra}"), "m.yaml")
    }

    #[test]
    fn floats_round_trip_through_yaml() {
        for x in [
            -0.0,
            0.0,
            -7.0,
            0.1,
            0.1 + 0.2,
            1e300,
            -1e300,
            5e-324,
            1e-7,
            123456789.123,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            let text = format!(
                "image: m.pgm\nresolution: 1\norigin: [{}, {}]\n",
                yaml_float(x),
                yaml_float(x)
            );
            let y = parse_map_server_yaml(&text, "m.yaml").unwrap();
            assert_eq!(
                y.origin[0].to_bits(),
                x.to_bits(),
                "{x} as {}",
                yaml_float(x)
            );
        }
    }

    #[test]
    fn numeric_image_names_keep_their_text() {
        for (written, name) in [
            ("0.10", "0.10"),
            ("12", "12"),
            ("true", "true"),
            ("1e3", "1e3"),
        ] {
            let text = format!("image: {written}\nresolution: 1\norigin: [0, 0]\n");
            let y = parse_map_server_yaml(&text, "m.yaml").unwrap();
            assert_eq!(y.image, PathBuf::from(name));
        }
    }

    #[test]
    fn quoted_image_names() {
        for name in [
            "a b.pgm",
            "x: y.pgm",
            "#hash.pgm",
            "q\"uote\\.pgm",
            "tab\t.pgm",
        ] {
            let text = format!(
                "image: {}\nresolution: 1\norigin: [0, 0]\n",
                yaml_string(name)
            );
            let y = parse_map_server_yaml(&text, "m.yaml").unwrap();
            assert_eq!(y.image, PathBuf::from(name));
        }
    }

    #[test]
    fn defaults_and_options() {
        let y = parse("").unwrap();
        assert_eq!(y.endpoints, Endpoints::default());
        let y =
            parse("negate: 1\nmode: raw\nstart: [1, 2]\ntarget: [3, 4]\nextra: {a: 1}\n").unwrap();
        assert!(y.negate);
        assert_eq!(y.mode, MapMode::Raw);
        assert_eq!(y.endpoints.start, Some(([1.0, 2.0], 0.0)));
        assert_eq!(y.endpoints.target, Some([3.0, 4.0]));
        let y = parse("mode: scale\nnegate: true\nstart: [1, 2, 3]\nfree_thresh:\n").unwrap();
        assert_eq!(y.mode, MapMode::Scale);
        assert_eq!(y.endpoints.start, Some(([1.0, 2.0], 3.0)));
        assert_eq!(y.free_thresh, DEFAULT_FREE_THRESH);
        let y = parse_map_server_yaml(
            "image: m.pgm\nresolution: \"0.05\"\norigin: [1, 2]\n",
            "m.yaml",
        )
        .unwrap();
        assert_eq!(y.resolution, 0.05);
    }

    #[test]
    fn validation_errors_name_the_key_and_value() {
        for (extra, needle) in [
            ("negate: 2\n", "negate: 2"),
            ("mode: fancy\n", "mode: \"fancy\""),
            ("occupied_thresh: 1.5\n", "occupied_thresh: 1.5"),
            ("free_thresh: -0.1\n", "free_thresh: -0.1"),
            (
                "free_thresh: 0.7\n",
                "free_thresh 0.7 must be below occupied_thresh 0.65",
            ),
            ("free_thresh: 0.65\n", "free_thresh 0.65"),
            ("start: [1]\n", "start"),
            ("target: [1, 2, 3]\n", "target"),
            ("target: 5\n", "target"),
            ("start: [1, x]\n", "start: \"x\" is not a number"),
            ("resolution: 2\n", "duplicate"),
        ] {
            let e = parse(extra).unwrap_err();
            assert_eq!(e.origin, "m.yaml");
            assert!(e.message.contains(needle), "{e} (wanted {needle:?})");
        }
        for (text, needle) in [
            ("", "empty"),
            ("- 1\n- 2\n", "not a mapping"),
            ("hello", "not a mapping"),
            ("resolution: 1\norigin: [0, 0]", "missing key `image`"),
            ("image: a\norigin: [0, 0]", "missing key `resolution`"),
            ("image: a\nresolution: 1", "missing key `origin`"),
            ("image: a\nresolution: 1\norigin: [0]", "origin"),
            ("image: a\nresolution: 1\norigin: [0, .nan]", "origin"),
            ("image: a\nresolution: .inf\norigin: [0, 0]", "resolution"),
            ("image: [a]\nresolution: 1\norigin: [0, 0]", "image"),
            ("image: a\nresolution: 1\norigin: [0, 0, -0.1]", "yaw -0.1"),
            ("image: a\nresolution: [1\n", "not valid YAML"),
        ] {
            let e = parse_map_server_yaml(text, "m.yaml").unwrap_err();
            assert!(e.message.contains(needle), "{e} (wanted {needle:?})");
            assert!(!e.to_string().contains('\n'), "{e}");
        }
        // A yaw of -0 is 0.
        assert!(
            parse_map_server_yaml("image: a\nresolution: 1\norigin: [0, 0, -0.0]", "m").is_ok()
        );
    }

    #[test]
    fn pixel_semantics() {
        let y = parse("").unwrap();
        assert_eq!(y.cell(0), Cell::Occupied);
        assert_eq!(y.cell(89), Cell::Occupied); // p = 0.651
        assert_eq!(y.cell(90), Cell::Unknown); // p = 0.647
        assert_eq!(y.cell(205), Cell::Unknown); // p = 0.196078 > 0.196
        assert_eq!(y.cell(206), Cell::Free);
        assert_eq!(y.cell(255), Cell::Free);
        let n = parse("negate: 1\n").unwrap();
        assert_eq!(n.cell(255), Cell::Occupied);
        assert_eq!(n.cell(0), Cell::Free);
        assert_eq!(n.cell(50), Cell::Unknown);
        let r = parse("mode: raw\n").unwrap();
        assert_eq!(r.cell(0), Cell::Free);
        assert_eq!(r.cell(19), Cell::Free);
        assert_eq!(r.cell(20), Cell::Unknown);
        assert_eq!(r.cell(65), Cell::Unknown);
        assert_eq!(r.cell(66), Cell::Occupied);
        assert_eq!(r.cell(100), Cell::Occupied);
        assert_eq!(r.cell(101), Cell::Unknown);
        assert_eq!(r.cell(255), Cell::Unknown);
        let rn = parse("mode: raw\nnegate: 1\n").unwrap();
        assert_eq!(rn.cell(255), Cell::Free);
        assert_eq!(rn.cell(155), Cell::Occupied);
        assert_eq!(rn.cell(0), Cell::Unknown);
    }

    #[test]
    fn writer_refuses_a_pgm_yaml_path() {
        let g = Grid::new(1, 1, 0.1, [0.0, 0.0]);
        let e = write_map_server(Path::new("/tmp/x.pgm"), &g, &Endpoints::default()).unwrap_err();
        assert!(e.message.contains(".pgm"), "{e}");
    }
}
