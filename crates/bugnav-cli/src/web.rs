//! `bugnav web`: writes the browser simulator (docs/web.md), one self-contained page:
//! `web/index.html` with the example maps and the WebAssembly module inlined, so that it
//! opens from a file or any static host, offline.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use bugnav_mapio::write_atomic;

/// The page, with `{{WASM}}` (the module, base64) and `{{MAPS}}` (name -> TOML) to fill.
const PAGE: &str = include_str!("../../../web/index.html");

/// The example maps offered by the page.
const MAPS: [(&str, &str); 9] = [
    (
        "alternation.toml",
        include_str!("../../../examples/maps/alternation.toml"),
    ),
    (
        "com_trap.toml",
        include_str!("../../../examples/maps/com_trap.toml"),
    ),
    (
        "mirrored_g.toml",
        include_str!("../../../examples/maps/mirrored_g.toml"),
    ),
    (
        "one_wall.toml",
        include_str!("../../../examples/maps/one_wall.toml"),
    ),
    (
        "reversal.toml",
        include_str!("../../../examples/maps/reversal.toml"),
    ),
    (
        "ring.toml",
        include_str!("../../../examples/maps/ring.toml"),
    ),
    (
        "room_box.toml",
        include_str!("../../../examples/maps/room_box.toml"),
    ),
    (
        "spiral.toml",
        include_str!("../../../examples/maps/spiral.toml"),
    ),
    (
        "u_trap.toml",
        include_str!("../../../examples/maps/u_trap.toml"),
    ),
];

/// Where `cargo build --release --target wasm32-unknown-unknown -p bugnav-wasm` puts the
/// module, in this clone.
const WASM_BUILT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../target/wasm32-unknown-unknown/release/bugnav_wasm.wasm"
);

/// Flags of `bugnav web`.
#[derive(Debug, Args)]
pub struct WebArgs {
    /// Folder to write index.html into (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/web")]
    out: PathBuf,
    /// The simulator's WebAssembly module [default: the clone's build, from `cargo build
    /// --release --target wasm32-unknown-unknown -p bugnav-wasm`].
    #[arg(long, value_name = "FILE")]
    wasm: Option<PathBuf>,
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The page with `wasm` (the module's bytes) inlined.
pub fn page(wasm: &[u8]) -> String {
    let maps: serde_json::Map<String, serde_json::Value> = MAPS
        .iter()
        .map(|(name, text)| (name.to_string(), serde_json::Value::from(*text)))
        .collect();
    // `<` only occurs inside JSON strings: written as \u003c, no map text can end the
    // script.
    let maps = serde_json::Value::Object(maps)
        .to_string()
        .replace('<', "\\u003c");
    bugnav_viz::replay::fill(PAGE, &[("{{WASM}}", &base64(wasm)), ("{{MAPS}}", &maps)])
}

/// Runs `bugnav web`.
pub fn web(args: &WebArgs) -> Result<()> {
    let wasm_path = args
        .wasm
        .clone()
        .unwrap_or_else(|| PathBuf::from(WASM_BUILT));
    let wasm = match std::fs::read(&wasm_path) {
        Ok(b) => b,
        Err(_) if args.wasm.is_none() => bail!(
            "the simulator's WebAssembly module is not built: run `rustup target add wasm32-unknown-unknown` and `cargo build --release --target wasm32-unknown-unknown -p bugnav-wasm`, or pass --wasm FILE"
        ),
        Err(e) => bail!("--wasm {}: {e}", wasm_path.display()),
    };
    if !wasm.starts_with(b"\0asm") {
        bail!("--wasm {}: not a WebAssembly module", wasm_path.display());
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create --out {}", args.out.display()))?;
    let index = Path::new(&args.out).join("index.html");
    let html = page(&wasm);
    write_atomic(&index, html.as_bytes())?;
    println!(
        "wrote {} ({} KB, the simulator {} KB); open it in a browser",
        index.display(),
        html.len() / 1024,
        wasm.len() / 1024
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_is_the_standard_alphabet_with_padding() {
        assert_eq!(super::base64(b""), "");
        assert_eq!(super::base64(b"f"), "Zg==");
        assert_eq!(super::base64(b"fo"), "Zm8=");
        assert_eq!(super::base64(b"foo"), "Zm9v");
        assert_eq!(super::base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(super::base64(&[0xff, 0xfe, 0x00]), "//4A");
    }
}
