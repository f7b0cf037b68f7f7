//! Puts memory.x where cortex-m-rt's link.x finds it, and the episodes to embed in
//! OUT_DIR: the file named by `BUGNAV_EPISODES` (.ci/firmware-test.sh records a fresh,
//! longer set in the simulator), else the checked-in fixture of bugnav-ffi; and the
//! behaviour the footprint program measures, `BUGNAV_ONLY`.

use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    let episodes = std::env::var("BUGNAV_EPISODES")
        .unwrap_or_else(|_| "../crates/bugnav-ffi/tests/data/episodes.bin".to_string());
    if let Err(e) = std::fs::copy(&episodes, out.join("episodes.bin")) {
        panic!("cannot read the episodes to embed, {episodes}: {e}");
    }
    println!("cargo:rerun-if-env-changed=BUGNAV_EPISODES");
    // The behaviour the footprint program links alone (src/bin/footprint.rs).
    let only = std::env::var("BUGNAV_ONLY").unwrap_or_default();
    std::fs::write(
        out.join("only.rs"),
        format!(
            "/// The behaviour this build links (`BUGNAV_ONLY`).\nconst ONLY: &str = {only:?};\n"
        ),
    )
    .expect("write only.rs");
    println!("cargo:rerun-if-env-changed=BUGNAV_ONLY");
    println!("cargo:rerun-if-changed={episodes}");
}
