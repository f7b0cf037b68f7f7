//! Plain occupancy images (PNG, PGM).
//!
//! # Reading
//!
//! [`read_image`] (from a file) and [`decode_image`] (from bytes) turn an 8-bit greyscale
//! image into a [`Grid`]. The format is detected from the first bytes (the PNG signature,
//! or `P5` / `P2` for binary / ASCII PGM), not from the file name. Both go through the one
//! pixel decoder of the crate, [`decode_gray`], which ROS map_server maps
//! ([`crate::mapserver`]) use too.
//!
//! Accepted pixel formats:
//!
//! * PNG greyscale of bit depth 8; also 1, 2 and 4 (values expanded to 0..=255, e.g. a
//!   1-bit pixel is 0 or 255) and 16 (values scaled down to 0..=255 with rounding, so that
//!   `v * 257` reads back as `v`). RGB, RGBA, grey+alpha, indexed (palette) and animated
//!   PNGs are refused, naming the colour type. A `tRNS` chunk is ignored.
//! * PGM `P5` and `P2` with `#` comments in the header and any maxval in 1..=65535
//!   (two bytes per sample, big-endian, in `P5` when maxval > 255). Values are scaled to
//!   0..=255 as `round(v * 255 / maxval)`; a value above maxval is an error. Bytes after the
//!   raster are ignored.
//!
//! Images are limited to [`MAX_PIXELS`] pixels; the dimensions are checked before anything
//! is allocated. Image files must be regular files of at most
//! [`crate::fileio::MAX_IMAGE_FILE_BYTES`], checked before they are read.
//!
//! Pixel values become cells as described in [`cell_of_value`]: 205 ([`UNKNOWN_VALUE`],
//! ROS's grey, as bugnav's own exports write unknown cells) is always [`Cell::Unknown`];
//! otherwise the value is compared with 128 according to [`WallColor`].
//!
//! # Writing
//!
//! [`write_png`] and [`write_pgm`] write 8-bit greyscale in ROS conventions
//! ([`Axes::Ros`] orientation; occupied = [`OCCUPIED_VALUE`] = 0, free = [`FREE_VALUE`] =
//! 254, unknown = [`UNKNOWN_VALUE`] = 205). Files are written atomically: the bytes go to a
//! temporary file in the same directory, which is then renamed into place, so that a file
//! that exists is always complete.
//!
//! # bugnav metadata
//!
//! A PNG written by [`write_png`] carries a `tEXt` chunk with keyword [`METADATA_KEY`]
//! (`bugnav`) holding `key=value` fields separated by `;`:
//!
//! ```text
//! resolution=0.1;origin=-7,-7;start=-5.5,-5.5,0;target=4,4
//! ```
//!
//! `resolution` (m per pixel, finite > 0) and `origin` (x,y of the lower-left corner of
//! cell (0, 0), finite) are required; `start` (x,y,heading in rad) and `target` (x,y) are
//! present only when known. Numbers use Rust's `{}` formatting of `f64`, which parses back
//! to the same bits. Unknown keys are ignored (room for later additions); anything else
//! that does not follow this form is an error naming the file and the key.

use std::fmt::Write as _;
use std::io::Cursor;
use std::path::Path;

use crate::error::EnvError;
use crate::fileio::{MAX_IMAGE_FILE_BYTES, read_regular_file};
use crate::grid::{Cell, Grid};
use crate::options::{Axes, Endpoints, ImageOptions, WallColor};

/// Largest number of pixels (width x height) an image may have: 2^26 (e.g. 8192 x 8192).
pub const MAX_PIXELS: u64 = 1 << 26;

/// Pixel value bugnav writes for [`Cell::Occupied`].
pub const OCCUPIED_VALUE: u8 = 0;

/// Pixel value bugnav writes for [`Cell::Free`] (as ROS map_saver does).
pub const FREE_VALUE: u8 = 254;

/// Pixel value bugnav writes for [`Cell::Unknown`] (ROS's grey); always read back as unknown.
pub const UNKNOWN_VALUE: u8 = 205;

/// Keyword of the PNG `tEXt` chunk holding bugnav's metadata.
pub const METADATA_KEY: &str = "bugnav";

/// Resolution used when neither the options nor the file give one, m per pixel.
pub const DEFAULT_RESOLUTION: f64 = 0.1;

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// A decoded greyscale image: raw 8-bit pixel values, rows top-down.
///
/// ```
/// use bugnav_mapio::image::decode_gray;
/// let img = decode_gray(b"P2 2 1 255 0 254\n", "tiny.pgm").unwrap();
/// assert_eq!((img.width, img.height), (2, 1));
/// assert_eq!(img.pixels, vec![0, 254]);
/// assert_eq!(img.get(0, 1), 254);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GrayImage {
    /// Pixels per row (at least 1).
    pub width: usize,
    /// Number of rows (at least 1).
    pub height: usize,
    /// Pixel values, row by row from the top row: index `row * width + column`.
    pub pixels: Vec<u8>,
    /// Text of the PNG `tEXt` chunk [`METADATA_KEY`], if there is one (never for PGM).
    pub metadata: Option<String>,
}

impl GrayImage {
    /// The value at (row, column), row 0 being the top row. Panics out of bounds.
    pub fn get(&self, row: usize, column: usize) -> u8 {
        self.pixels[row * self.width + column]
    }
}

/// bugnav's PNG metadata (see the [module documentation](self) for the text form).
///
/// ```
/// use bugnav_mapio::image::Metadata;
/// use bugnav_mapio::Endpoints;
/// let m = Metadata {
///     resolution: 0.1,
///     origin: [-7.0, -7.0],
///     endpoints: Endpoints { start: Some(([-5.5, -5.5], 0.0)), target: Some([4.0, 4.0]) },
/// };
/// let text = m.to_text();
/// assert_eq!(text, "resolution=0.1;origin=-7,-7;start=-5.5,-5.5,0;target=4,4");
/// assert_eq!(Metadata::parse(&text, "map.png"), Ok(m));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metadata {
    /// Metres per pixel.
    pub resolution: f64,
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: [f64; 2],
    /// Start and target, when known.
    pub endpoints: Endpoints,
}

impl Metadata {
    /// The text form stored in the PNG chunk.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "resolution={};origin={},{}",
            self.resolution, self.origin[0], self.origin[1]
        );
        if let Some(([x, y], heading)) = self.endpoints.start {
            let _ = write!(s, ";start={x},{y},{heading}");
        }
        if let Some([x, y]) = self.endpoints.target {
            let _ = write!(s, ";target={x},{y}");
        }
        s
    }

    /// Parses the text form; errors name `origin_name` and the [`METADATA_KEY`] chunk.
    pub fn parse(text: &str, origin_name: &str) -> Result<Metadata, EnvError> {
        let bad = |what: String| {
            EnvError::new(
                origin_name,
                format!(
                    "malformed `{METADATA_KEY}` metadata chunk: {what} (in {:?})",
                    truncate_for_message(text)
                ),
            )
        };
        let mut resolution = None;
        let mut origin = None;
        let mut start = None;
        let mut target = None;
        for field in text.split(';') {
            let Some((key, value)) = field.split_once('=') else {
                return Err(bad(format!(
                    "field {:?} is not key=value",
                    truncate_for_message(field)
                )));
            };
            let key = key.trim();
            let slot_taken = match key {
                "resolution" => resolution.is_some(),
                "origin" => origin.is_some(),
                "start" => start.is_some(),
                "target" => target.is_some(),
                _ => continue, // a later addition: ignored
            };
            if slot_taken {
                return Err(bad(format!("key `{key}` appears twice")));
            }
            let numbers = value
                .split(',')
                .map(|t| t.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect::<Option<Vec<f64>>>()
                .ok_or_else(|| {
                    bad(format!(
                        "`{key}` value {:?} is not a list of finite numbers",
                        truncate_for_message(value)
                    ))
                })?;
            let wrong_count = |n: &str| bad(format!("`{key}` needs {n} numbers"));
            match (key, numbers.as_slice()) {
                ("resolution", &[r]) if r > 0.0 => resolution = Some(r),
                ("resolution", &[r]) => {
                    return Err(bad(format!("`resolution` {r} is not positive")));
                }
                ("resolution", _) => return Err(wrong_count("1")),
                ("origin", &[x, y]) => origin = Some([x, y]),
                ("origin", _) => return Err(wrong_count("2 (x,y)")),
                ("start", &[x, y, h]) => start = Some(([x, y], h)),
                ("start", _) => return Err(wrong_count("3 (x,y,heading)")),
                ("target", &[x, y]) => target = Some([x, y]),
                _ => return Err(wrong_count("2 (x,y)")),
            }
        }
        Ok(Metadata {
            resolution: resolution.ok_or_else(|| bad("no `resolution`".into()))?,
            origin: origin.ok_or_else(|| bad("no `origin`".into()))?,
            endpoints: Endpoints { start, target },
        })
    }
}

/// The cell a pixel value stands for in a plain image.
///
/// [`UNKNOWN_VALUE`] (205) is [`Cell::Unknown`] with either wall colour; otherwise, with
/// [`WallColor::Black`] a value below 128 is occupied, and with [`WallColor::White`] a
/// value of 128 or more is occupied; the rest is free.
///
/// ```
/// use bugnav_mapio::image::cell_of_value;
/// use bugnav_mapio::{Cell, WallColor};
/// assert_eq!(cell_of_value(0, WallColor::Black), Cell::Occupied);
/// assert_eq!(cell_of_value(254, WallColor::Black), Cell::Free);
/// assert_eq!(cell_of_value(255, WallColor::White), Cell::Occupied);
/// assert_eq!(cell_of_value(205, WallColor::White), Cell::Unknown);
/// ```
pub fn cell_of_value(v: u8, walls: WallColor) -> Cell {
    let bright = v >= 128;
    match (v, walls) {
        (UNKNOWN_VALUE, _) => Cell::Unknown,
        (_, WallColor::Black) if bright => Cell::Free,
        (_, WallColor::White) if !bright => Cell::Free,
        _ => Cell::Occupied,
    }
}

/// The pixel value bugnav writes for a cell: 0, 254 or 205.
///
/// ```
/// use bugnav_mapio::image::value_of_cell;
/// use bugnav_mapio::Cell;
/// assert_eq!(value_of_cell(Cell::Unknown), 205);
/// ```
pub fn value_of_cell(c: Cell) -> u8 {
    match c {
        Cell::Occupied => OCCUPIED_VALUE,
        Cell::Free => FREE_VALUE,
        Cell::Unknown => UNKNOWN_VALUE,
    }
}

/// Reads a plain occupancy image (PNG or PGM) into a grid and the endpoints of its bugnav
/// metadata (none for PGM or a PNG without it).
///
/// Resolution and origin: `opts` wins, then the file's bugnav metadata, then
/// [`DEFAULT_RESOLUTION`] and an origin that centres the grid on (0, 0).
///
/// ```
/// use bugnav_mapio::image::{read_image, write_pgm};
/// use bugnav_mapio::{Cell, Grid, ImageOptions};
/// let path = std::env::temp_dir().join(format!("bugnav-doc-read-{}.pgm", std::process::id()));
/// let mut g = Grid::new(4, 2, 0.1, [0.0, 0.0]);
/// g.set(3, 1, Cell::Occupied);
/// write_pgm(&path, &g).unwrap();
/// let (back, _) = read_image(&path, &ImageOptions::default()).unwrap();
/// assert_eq!(back.cells, g.cells);
/// assert_eq!((back.resolution, back.origin), (0.1, [-0.2, -0.1])); // centred on (0, 0)
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn read_image(path: &Path, opts: &ImageOptions) -> Result<(Grid, Endpoints), EnvError> {
    let bytes = read_regular_file(path, MAX_IMAGE_FILE_BYTES, "map image")?;
    decode_image(&bytes, &path.display().to_string(), opts)
}

/// [`read_image`] on bytes in memory; `origin_name` names the source in errors.
///
/// ```
/// use bugnav_mapio::image::decode_image;
/// use bugnav_mapio::{Cell, ImageOptions};
/// let (g, ends) = decode_image(b"P2\n# two pixels\n2 1\n255\n0 205\n", "m.pgm",
///                              &ImageOptions::default()).unwrap();
/// assert_eq!(g.cells, vec![Cell::Occupied, Cell::Unknown]);
/// assert_eq!((g.resolution, g.origin), (0.1, [-0.1, -0.05]));
/// assert_eq!(ends, Default::default());
/// assert!(decode_image(b"hello", "m.pgm", &ImageOptions::default()).is_err());
/// ```
pub fn decode_image(
    bytes: &[u8],
    origin_name: &str,
    opts: &ImageOptions,
) -> Result<(Grid, Endpoints), EnvError> {
    let img = decode_gray(bytes, origin_name)?;
    let meta = img
        .metadata
        .as_deref()
        .map(|t| Metadata::parse(t, origin_name))
        .transpose()?;
    let (gw, gh) = match opts.axes {
        Axes::Ros => (img.width, img.height),
        Axes::RowsAreX => (img.height, img.width),
    };
    let resolution = opts
        .resolution
        .or(meta.map(|m| m.resolution))
        .unwrap_or(DEFAULT_RESOLUTION);
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(EnvError::new(
            origin_name,
            format!("resolution {resolution} is not a positive finite number"),
        ));
    }
    let origin = opts.origin.or(meta.map(|m| m.origin)).unwrap_or([
        -(gw as f64) * resolution / 2.0,
        -(gh as f64) * resolution / 2.0,
    ]);
    if !origin.iter().all(|v| v.is_finite()) {
        return Err(EnvError::new(
            origin_name,
            format!("origin [{}, {}] is not finite", origin[0], origin[1]),
        ));
    }
    let mut grid = Grid::new(gw, gh, resolution, origin);
    for (r, row) in img.pixels.chunks_exact(img.width).enumerate() {
        for (c, &v) in row.iter().enumerate() {
            let (i, j) = match opts.axes {
                Axes::Ros => (c, img.height - 1 - r),
                Axes::RowsAreX => (r, c),
            };
            grid.cells[j * gw + i] = cell_of_value(v, opts.walls);
        }
    }
    Ok((grid, meta.map(|m| m.endpoints).unwrap_or_default()))
}

/// Decodes a PNG or PGM image into raw 8-bit grey values (see the
/// [module documentation](self) for the accepted formats). Never panics.
///
/// ```
/// use bugnav_mapio::image::decode_gray;
/// let err = decode_gray(b"P6 1 1 255 abc", "colour.ppm").unwrap_err();
/// assert!(err.to_string().starts_with("colour.ppm: "));
/// assert!(err.message.contains("PPM"));
/// ```
pub fn decode_gray(bytes: &[u8], origin_name: &str) -> Result<GrayImage, EnvError> {
    if bytes.starts_with(&PNG_SIGNATURE) {
        return decode_png(bytes, origin_name);
    }
    let netpbm = |kind: &str| {
        Err(EnvError::new(
            origin_name,
            format!("is a {kind} image; an occupancy map must be an 8-bit greyscale PNG or PGM"),
        ))
    };
    match bytes {
        [b'P', b'5' | b'2', ..] => decode_pgm(bytes, origin_name),
        [b'P', b'1' | b'4', b, ..] if b.is_ascii_whitespace() => netpbm("PBM (bitmap)"),
        [b'P', b'3' | b'6', b, ..] if b.is_ascii_whitespace() => netpbm("PPM (RGB colour)"),
        [b'P', b'7', b, ..] if b.is_ascii_whitespace() => netpbm("PAM"),
        [] => Err(EnvError::new(
            origin_name,
            "is empty; not a PNG or PGM image",
        )),
        _ => Err(EnvError::new(origin_name, "not a PNG or PGM image")),
    }
}

fn check_dimensions(origin_name: &str, width: u64, height: u64) -> Result<(), EnvError> {
    if width == 0 || height == 0 {
        return Err(EnvError::new(
            origin_name,
            format!("image is {width} x {height} pixels; both must be at least 1"),
        ));
    }
    match width.checked_mul(height) {
        Some(n) if n <= MAX_PIXELS => Ok(()),
        _ => Err(EnvError::new(
            origin_name,
            format!("image is {width} x {height} pixels; more than the limit of {MAX_PIXELS}"),
        )),
    }
}

fn png_error(origin_name: &str, e: png::DecodingError) -> EnvError {
    use png::DecodingError as D;
    let message = match e {
        D::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            "truncated PNG (the file ends too early)".to_string()
        }
        D::IoError(e) => format!("cannot read PNG: {e}"),
        D::Format(e) => format!("corrupt or truncated PNG: {e}"),
        D::LimitsExceeded => "PNG needs too much memory to decode".to_string(),
        D::Parameter(e) => format!("cannot decode PNG: {e}"),
    };
    EnvError::new(origin_name, message)
}

fn decode_png(bytes: &[u8], origin_name: &str) -> Result<GrayImage, EnvError> {
    use png::{BitDepth, ColorType};
    let err = |e| png_error(origin_name, e);
    let mut decoder = png::Decoder::new(Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let info = decoder.read_header_info().map_err(err)?;
    let (width, height) = (info.width, info.height);
    let colour = match info.color_type {
        ColorType::Grayscale => None,
        ColorType::Rgb => Some("an RGB"),
        ColorType::Rgba => Some("an RGBA (RGB + alpha)"),
        ColorType::GrayscaleAlpha => Some("a grey+alpha"),
        ColorType::Indexed => Some("an indexed-colour (palette)"),
    };
    if let Some(colour) = colour {
        return Err(EnvError::new(
            origin_name,
            format!(
                "is {colour} PNG image; an occupancy map must be 8-bit greyscale \
                 (no colour, no alpha)"
            ),
        ));
    }
    let depth = info.bit_depth;
    check_dimensions(origin_name, width.into(), height.into())?;
    let mut reader = decoder.read_info().map_err(err)?;
    if reader.info().animation_control.is_some() {
        return Err(EnvError::new(
            origin_name,
            "is an animated PNG (APNG); an occupancy map must be a single image",
        ));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| EnvError::new(origin_name, "PNG needs too much memory to decode"))?;
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(err)?;
    // Chunks after the image data (text may be there), up to IEND.
    reader.finish().map_err(err)?;
    let metadata = {
        let mut texts = reader
            .info()
            .uncompressed_latin1_text
            .iter()
            .filter(|t| t.keyword == METADATA_KEY);
        let first = texts.next().map(|t| t.text.clone());
        if texts.next().is_some() {
            return Err(EnvError::new(
                origin_name,
                format!("has more than one `{METADATA_KEY}` metadata chunk"),
            ));
        }
        first
    };
    // Dimensions were capped above, so these fit.
    let (w, h) = (width as usize, height as usize);
    let line = frame.line_size;
    let mut pixels = Vec::with_capacity(w * h);
    for row in buf.chunks_exact(line.max(1)).take(h) {
        match depth {
            BitDepth::Eight => pixels.extend(row.iter().take(w)),
            BitDepth::Sixteen => pixels.extend(
                row.chunks_exact(2)
                    .take(w)
                    .map(|p| scale_to_u8(u32::from(u16::from_be_bytes([p[0], p[1]])), 65535)),
            ),
            BitDepth::One | BitDepth::Two | BitDepth::Four => {
                let bits = depth as u32;
                let max = (1u32 << bits) - 1;
                let per_byte = (8 / bits) as usize;
                pixels.extend((0..w).map(|c| {
                    let byte = row.get(c / per_byte).copied().unwrap_or(0);
                    let shift = 8 - bits * (c % per_byte + 1) as u32;
                    scale_to_u8((u32::from(byte) >> shift) & max, max)
                }));
            }
        }
    }
    if pixels.len() != w * h {
        return Err(EnvError::new(
            origin_name,
            "corrupt PNG: the decoded image data is shorter than its header says",
        ));
    }
    Ok(GrayImage {
        width: w,
        height: h,
        pixels,
        metadata,
    })
}

/// `round(v * 255 / max)` for `v <= max`, `1 <= max <= 65535`.
fn scale_to_u8(v: u32, max: u32) -> u8 {
    if max == 255 {
        return v.min(255) as u8;
    }
    ((v.min(max) * 255 + max / 2) / max) as u8
}

/// Reads PGM header tokens and ASCII raster values, skipping whitespace and `#` comments.
struct PgmTokens<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl PgmTokens<'_> {
    fn skip_space_and_comments(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'#' {
                while let Some(&b) = self.bytes.get(self.pos) {
                    self.pos += 1;
                    if b == b'\n' || b == b'\r' {
                        break;
                    }
                }
            } else if b.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    /// The next decimal number; `Ok(None)` at the end of the input; `Err(token)` for a
    /// token that is not a number (or does not fit in a u64).
    fn number(&mut self) -> Result<Option<u64>, String> {
        self.skip_space_and_comments();
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|b| !b.is_ascii_whitespace() && *b != b'#')
        {
            self.pos += 1;
        }
        let token = self.bytes.get(start..self.pos).unwrap_or_default();
        if token.is_empty() {
            return Ok(None);
        }
        let text = String::from_utf8_lossy(token);
        if !token.iter().all(u8::is_ascii_digit) {
            return Err(truncate_for_message(&text).to_string());
        }
        text.parse::<u64>()
            .map(Some)
            .map_err(|_| truncate_for_message(&text).to_string())
    }
}

fn decode_pgm(bytes: &[u8], origin_name: &str) -> Result<GrayImage, EnvError> {
    let fail = |m: String| EnvError::new(origin_name, m);
    let binary = bytes.get(1) == Some(&b'5');
    let kind = if binary { "P5" } else { "P2" };
    if !bytes
        .get(2)
        .is_some_and(|b| b.is_ascii_whitespace() || *b == b'#')
    {
        return Err(fail(format!(
            "bad PGM header: the magic number {kind} must be followed by white space"
        )));
    }
    let mut t = PgmTokens { bytes, pos: 2 };
    let mut header = [0u64; 3];
    for (slot, name) in header.iter_mut().zip(["width", "height", "maxval"]) {
        *slot = match t.number() {
            Ok(Some(n)) => n,
            Ok(None) => {
                return Err(fail(format!(
                    "bad PGM header: it ends before the {name} (truncated file?)"
                )));
            }
            Err(token) => {
                return Err(fail(format!(
                    "bad PGM header: the {name} {token:?} is not a number"
                )));
            }
        };
    }
    let [width, height, maxval] = header;
    check_dimensions(origin_name, width, height)?;
    if !(1..=65535).contains(&maxval) {
        return Err(fail(format!(
            "bad PGM header: maxval {maxval} is not within 1..=65535"
        )));
    }
    let maxval = maxval as u32;
    // Dimensions were capped above, so these fit.
    let n = (width * height) as usize;
    // Each value takes at least one byte of the file: no huge allocation for a short file.
    let mut pixels = Vec::with_capacity(n.min(bytes.len()));
    let too_big = |v: u32, k: usize| {
        fail(format!(
            "pixel {k} has value {v}, above the maxval {maxval} of the header"
        ))
    };
    if binary {
        // Exactly one white-space byte separates maxval from the raster.
        if bytes.get(t.pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            return Err(fail(
                "bad PGM header: the maxval must be followed by one white-space character \
                 (a comment cannot follow it in P5)"
                    .into(),
            ));
        }
        let start = t.pos.saturating_add(1);
        let bps = if maxval > 255 { 2 } else { 1 };
        let need = n * bps;
        let available = bytes.len().saturating_sub(start);
        let Some(data) = bytes.get(start..start.saturating_add(need)) else {
            return Err(fail(format!(
                "truncated PGM: {width} x {height} pixels need {need} bytes of data, \
                 the file has {available}"
            )));
        };
        if bps == 1 {
            for (k, &v) in data.iter().enumerate() {
                let v = u32::from(v);
                if v > maxval {
                    return Err(too_big(v, k));
                }
                pixels.push(scale_to_u8(v, maxval));
            }
        } else {
            for (k, p) in data.chunks_exact(2).enumerate() {
                let v = u32::from(u16::from_be_bytes([p[0], p[1]]));
                if v > maxval {
                    return Err(too_big(v, k));
                }
                pixels.push(scale_to_u8(v, maxval));
            }
        }
    } else {
        for k in 0..n {
            let v = match t.number() {
                Ok(Some(v)) => v,
                Ok(None) => {
                    return Err(fail(format!(
                        "truncated PGM: {width} x {height} pixels needed, the data ends \
                         after {k}"
                    )));
                }
                Err(token) => {
                    return Err(fail(format!("P2 pixel {k}: {token:?} is not a number")));
                }
            };
            let v = u32::try_from(v).unwrap_or(u32::MAX);
            if v > maxval {
                return Err(too_big(v, k));
            }
            pixels.push(scale_to_u8(v, maxval));
        }
    }
    Ok(GrayImage {
        width: width as usize,
        height: height as usize,
        pixels,
        metadata: None,
    })
}

/// Checks that a grid can be written as an image; returns its width and height as u32.
pub(crate) fn check_grid(path: &Path, grid: &Grid) -> Result<(u32, u32), EnvError> {
    let fail = |m: String| EnvError::new(path.display(), format!("cannot write the map: {m}"));
    check_dimensions(
        &path.display().to_string(),
        grid.width as u64,
        grid.height as u64,
    )
    .map_err(|e| fail(e.message))?;
    if grid.cells.len() != grid.width * grid.height {
        return Err(fail(format!(
            "the grid has {} cells, not width x height = {} x {}",
            grid.cells.len(),
            grid.width,
            grid.height
        )));
    }
    if !(grid.resolution.is_finite() && grid.resolution > 0.0) {
        return Err(fail(format!(
            "resolution {} is not a positive finite number",
            grid.resolution
        )));
    }
    if !grid.origin.iter().all(|v| v.is_finite()) {
        return Err(fail(format!(
            "origin [{}, {}] is not finite",
            grid.origin[0], grid.origin[1]
        )));
    }
    // Below MAX_PIXELS in total, so each fits a u32.
    Ok((grid.width as u32, grid.height as u32))
}

/// Checks that the endpoints are finite.
pub(crate) fn check_endpoints(path: &Path, e: &Endpoints) -> Result<(), EnvError> {
    let start_ok = e
        .start
        .is_none_or(|([x, y], h)| x.is_finite() && y.is_finite() && h.is_finite());
    let target_ok = e.target.is_none_or(|t| t.iter().all(|v| v.is_finite()));
    if start_ok && target_ok {
        Ok(())
    } else {
        Err(EnvError::new(
            path.display(),
            format!("cannot write the map: start or target is not finite ({e:?})"),
        ))
    }
}

/// Image rows top-down, [`Axes::Ros`] orientation, bugnav's values.
fn image_pixels(grid: &Grid) -> Vec<u8> {
    let mut pixels = Vec::with_capacity(grid.cells.len());
    for r in 0..grid.height {
        let j = grid.height - 1 - r;
        pixels.extend(
            grid.cells[j * grid.width..(j + 1) * grid.width]
                .iter()
                .map(|&c| value_of_cell(c)),
        );
    }
    pixels
}

/// Writes an 8-bit greyscale PNG in ROS conventions with bugnav's metadata chunk (the
/// resolution, origin and endpoints), atomically. [`read_image`] with default options
/// gives back exactly the same grid and endpoints.
///
/// ```
/// use bugnav_mapio::image::{read_image, write_png};
/// use bugnav_mapio::{Cell, Endpoints, Grid, ImageOptions};
/// let path = std::env::temp_dir().join(format!("bugnav-doc-png-{}.png", std::process::id()));
/// let mut g = Grid::new(4, 3, 0.05, [1.5, -2.0]);
/// g.set(0, 0, Cell::Occupied);
/// g.set(3, 2, Cell::Unknown);
/// let ends = Endpoints { start: Some(([1.6, -1.9], 0.5)), target: Some([1.7, -1.9]) };
/// write_png(&path, &g, &ends).unwrap();
/// assert_eq!(read_image(&path, &ImageOptions::default()).unwrap(), (g, ends));
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_png(path: &Path, grid: &Grid, endpoints: &Endpoints) -> Result<(), EnvError> {
    let (w, h) = check_grid(path, grid)?;
    check_endpoints(path, endpoints)?;
    let meta = Metadata {
        resolution: grid.resolution,
        origin: grid.origin,
        endpoints: *endpoints,
    };
    let err = |e: png::EncodingError| {
        EnvError::new(path.display(), format!("cannot encode the PNG: {e}"))
    };
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Eight);
        encoder
            .add_text_chunk(METADATA_KEY.to_string(), meta.to_text())
            .map_err(err)?;
        let mut writer = encoder.write_header().map_err(err)?;
        writer.write_image_data(&image_pixels(grid)).map_err(err)?;
        writer.finish().map_err(err)?;
    }
    write_atomic(path, &out)
}

/// Writes a binary (`P5`) 8-bit PGM in ROS conventions, atomically. PGM has no room for
/// metadata: read it back with the grid's resolution and origin in the options.
///
/// ```
/// use bugnav_mapio::image::{read_image, write_pgm};
/// use bugnav_mapio::{Cell, Grid, ImageOptions};
/// let path = std::env::temp_dir().join(format!("bugnav-doc-pgm-{}.pgm", std::process::id()));
/// let mut g = Grid::new(2, 2, 0.5, [0.0, 0.0]);
/// g.set(1, 0, Cell::Unknown);
/// write_pgm(&path, &g).unwrap();
/// let opts = ImageOptions { resolution: Some(0.5), origin: Some([0.0, 0.0]), ..Default::default() };
/// assert_eq!(read_image(&path, &opts).unwrap().0, g);
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_pgm(path: &Path, grid: &Grid) -> Result<(), EnvError> {
    write_atomic(path, &pgm_bytes(path, grid)?)
}

/// The bytes [`write_pgm`] writes for `grid` (errors name `path`).
pub(crate) fn pgm_bytes(path: &Path, grid: &Grid) -> Result<Vec<u8>, EnvError> {
    let (w, h) = check_grid(path, grid)?;
    let mut out = format!("P5\n# bugnav occupancy map\n{w} {h}\n255\n").into_bytes();
    out.extend(image_pixels(grid));
    Ok(out)
}

/// Writes `bytes` to `path` atomically and durably: to a temporary file in the same
/// directory (`.NAME.PID.N.tmp`), synced, renamed into place, and the directory synced.
/// A crash at any moment leaves the old file or the new one (and perhaps a stale
/// temporary file, which results folders clean up when they are next opened).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), EnvError> {
    write_synced(path, bytes)?.commit()
}

/// [`write_atomic`] short of the rename: `bytes` in a synced temporary file beside
/// `path`, put in place by [`crate::fileio::WrittenFile::commit`] (the file that should
/// appear last can be synced beside the others and renamed after them).
///
/// ```
/// let path = std::env::temp_dir().join(format!("bugnav-doc-synced-{}", std::process::id()));
/// let written = bugnav_mapio::write_synced(&path, b"last").unwrap();
/// assert!(!path.exists());
/// written.commit().unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"last");
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_synced(path: &Path, bytes: &[u8]) -> Result<crate::fileio::WrittenFile, EnvError> {
    let mut written = crate::fileio::write_unsynced(path, bytes)?;
    written.sync()?;
    Ok(written)
}

/// At most 60 characters of `s`, for quoting file content in messages.
pub(crate) fn truncate_for_message(s: &str) -> &str {
    match s.char_indices().nth(60) {
        Some((k, _)) => &s[..k],
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> ImageOptions {
        ImageOptions::default()
    }

    #[test]
    fn scale_is_exact_at_the_ends_and_for_multiples() {
        assert_eq!(scale_to_u8(0, 1), 0);
        assert_eq!(scale_to_u8(1, 1), 255);
        assert_eq!(scale_to_u8(205 * 257, 65535), 205);
        assert_eq!(scale_to_u8(65535, 65535), 255);
        assert_eq!(scale_to_u8(7, 15), 119);
        assert_eq!(scale_to_u8(300, 255), 255);
    }

    #[test]
    fn pgm_with_small_maxval_is_scaled() {
        let img = decode_gray(b"P2\n3 1\n# comment\n1\n0 1 0", "a.pgm").unwrap();
        assert_eq!(img.pixels, vec![0, 255, 0]);
    }

    #[test]
    fn pgm_16_bit_binary() {
        let mut bytes = b"P5 2 1 65535\n".to_vec();
        bytes.extend([0xff, 0xff, 0xcd, 0xcd]);
        let img = decode_gray(&bytes, "a.pgm").unwrap();
        assert_eq!(img.pixels, vec![255, 205]);
    }

    #[test]
    fn pgm_comment_inside_header_and_after_magic() {
        let (g, _) = decode_image(b"P2#c\n1 # w\n#x\n 1 255 0", "a.pgm", &opts()).unwrap();
        assert_eq!(g.cells, vec![Cell::Occupied]);
    }

    #[test]
    fn pgm_errors() {
        for (bytes, needle) in [
            (&b"P5 0 3 255\n"[..], "at least 1"),
            (b"P5 3 x 255\n", "height"),
            (b"P5 3 3", "maxval"),
            (b"P5 3 3 0\n", "maxval 0"),
            (b"P5 3 3 70000\n", "maxval 70000"),
            (b"P5 99999999 99999999 255\n", "limit"),
            (b"P5 99999999999999999999999 1 255\n", "not a number"),
            (b"P5 2 2 255\n\x00\x00", "truncated"),
            (b"P2 2 2 255\n0 0 0", "truncated"),
            (b"P2 2 1 100\n0 101", "above the maxval"),
            (b"P5 2 1 100\n\x00\x65", "above the maxval"),
            (b"P5x 1 1 255\n\x00", "white space"),
            (b"P5 1 1 255#c\n\x00", "white-space character"),
            (b"P6 1 1 255\n\x00\x00\x00", "PPM"),
            (b"", "empty"),
            (b"GIF89a", "not a PNG or PGM"),
        ] {
            let e = decode_gray(bytes, "f.pgm").unwrap_err();
            assert_eq!(e.origin, "f.pgm");
            assert!(e.message.contains(needle), "{e} (wanted {needle:?})");
            assert!(!e.to_string().contains('\n'));
        }
    }

    #[test]
    fn metadata_errors_name_the_key() {
        for (text, needle) in [
            ("resolution=0.1", "origin"),
            ("origin=1,2", "resolution"),
            ("resolution=0.1;origin=1", "origin"),
            ("resolution=-1;origin=1,2", "resolution"),
            ("resolution=abc;origin=1,2", "resolution"),
            ("resolution=NaN;origin=1,2", "resolution"),
            ("resolution=0.1;origin=1,2;start=1,2", "start"),
            ("resolution=0.1;origin=1,2;target=1,2,3", "target"),
            ("resolution=0.1;origin=1,2;origin=1,2", "twice"),
            ("resolution=0.1;origin=1,2;junk", "key=value"),
        ] {
            let e = Metadata::parse(text, "m.png").unwrap_err();
            assert_eq!(e.origin, "m.png");
            assert!(e.message.contains("bugnav"), "{e}");
            assert!(e.message.contains(needle), "{e} (wanted {needle:?})");
        }
        let m = Metadata::parse("resolution=0.5;origin=1,2;later=whatever", "m.png").unwrap();
        assert_eq!(m.resolution, 0.5);
    }

    #[test]
    fn metadata_round_trips_extreme_floats() {
        for v in [-0.0f64, 5e-324, 1e300, -1.7976931348623157e308, 0.1 + 0.2] {
            let m = Metadata {
                resolution: v.abs().max(5e-324),
                origin: [v, -v],
                endpoints: Endpoints {
                    start: Some(([v, v], v)),
                    target: Some([v, 1.0]),
                },
            };
            let back = Metadata::parse(&m.to_text(), "m.png").unwrap();
            assert_eq!(back.origin[0].to_bits(), v.to_bits());
            assert_eq!(format!("{back:?}"), format!("{m:?}"));
        }
    }

    #[test]
    fn rows_are_x_axes_and_white_walls() {
        // 2 rows x 3 columns; pixel (row 1, col 2) is a wall.
        let bytes = b"P2 3 2 255\n0 0 0\n0 0 255\n";
        let o = ImageOptions::AUTHORS;
        let (g, _) = decode_image(bytes, "a.pgm", &o).unwrap();
        assert_eq!((g.width, g.height), (2, 3));
        assert_eq!(g.get(1, 2), Cell::Occupied);
        assert_eq!(g.blocked_count(), 1);
        assert_eq!(g.origin, [-0.1, -0.15000000000000002]);
        let (g, _) = decode_image(bytes, "a.pgm", &opts()).unwrap();
        // Ros: column 2, row 1 (bottom row) is cell (2, 0); black walls: the rest.
        assert_eq!(g.get(2, 0), Cell::Free);
        assert_eq!(g.blocked_count(), 5);
    }

    #[test]
    fn bad_resolution_in_options() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let o = ImageOptions {
                resolution: Some(r),
                ..opts()
            };
            let e = decode_image(b"P2 1 1 255 0", "a.pgm", &o).unwrap_err();
            assert!(e.message.contains("resolution"), "{e}");
        }
        let o = ImageOptions {
            origin: Some([f64::NAN, 0.0]),
            ..opts()
        };
        assert!(decode_image(b"P2 1 1 255 0", "a.pgm", &o).is_err());
    }

    #[test]
    fn writers_refuse_bad_grids() {
        let p = Path::new("/nonexistent-dir/x.png");
        let mut g = Grid::new(2, 2, 0.1, [0.0, 0.0]);
        g.cells.pop();
        assert!(
            write_png(p, &g, &Endpoints::default())
                .unwrap_err()
                .message
                .contains("cells")
        );
        let g = Grid::new(0, 2, 0.1, [0.0, 0.0]);
        assert!(write_pgm(p, &g).is_err());
        let g = Grid::new(1, 1, f64::NAN, [0.0, 0.0]);
        assert!(write_pgm(p, &g).unwrap_err().message.contains("resolution"));
        let g = Grid::new(1, 1, 0.1, [0.0, 0.0]);
        let e = Endpoints {
            target: Some([f64::INFINITY, 0.0]),
            ..Default::default()
        };
        assert!(write_png(p, &g, &e).unwrap_err().message.contains("target"));
        let e = write_png(p, &g, &Endpoints::default()).unwrap_err();
        assert_eq!(e.origin, p.display().to_string());
    }
}
