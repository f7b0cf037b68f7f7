//! The C interface, driven from C: episodes recorded in the simulator at test time are
//! replayed by tests/c/replay.c, compiled with the host's C compiler (`CC`, else `cc`)
//! against include/bugnav.h and the static library, and every command must equal the
//! simulator's bit for bit (the program also checks that bad calls get their status).

// Each user of the recorder takes one of its two episode lists.
#[allow(dead_code)]
mod record;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The static library cargo built beside this test (`libbugnav_ffi.a` in the profile's
/// directory or its `deps`) with this test's features: of those whose symbols name this
/// build's precision (`BUGNAV_FFI_BUILT_F64` or `_F32`), the newest. (A target directory
/// can hold the library built both ways, the newer not always this test's.)
fn static_library() -> PathBuf {
    let marker: &[u8] = if cfg!(feature = "f32") {
        b"BUGNAV_FFI_BUILT_F32"
    } else {
        b"BUGNAV_FFI_BUILT_F64"
    };
    let exe = std::env::current_exe().expect("the test's path");
    let deps = exe.parent().expect("deps");
    let mut found: Vec<PathBuf> = [deps, deps.parent().expect("the profile's directory")]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
        .map(|e| e.path())
        .filter(|p| {
            let n = p.file_name().unwrap_or_default().to_string_lossy();
            n.starts_with("libbugnav_ffi") && n.ends_with(".a")
        })
        .filter(|p| {
            std::fs::read(p).is_ok_and(|bytes| bytes.windows(marker.len()).any(|w| w == marker))
        })
        .collect();
    found.sort_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
    found
        .pop()
        .expect("libbugnav_ffi.a next to the test (the crate's staticlib)")
}

/// A fresh temporary directory for the test `name`.
fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bugnav-ffi-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("a temporary directory");
    d
}

fn compile(source: &Path, out: &Path) {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let status = Command::new(&cc)
        .args([
            "-std=c11",
            "-O1",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg("-I")
        .arg(manifest.join("include"))
        .arg(source)
        .arg(static_library())
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(out)
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler '{cc}': {e}"));
    assert!(status.success(), "{cc} failed on {}", source.display());
}

#[test]
fn recorded_episodes_replay_through_c_bit_for_bit() {
    let dir = out_dir("c-api");
    let episodes = dir.join("episodes.bin");
    std::fs::write(&episodes, record::record(&record::c_test_episodes())).expect("write");
    let exe = dir.join("replay");
    compile(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/replay.c"),
        &exe,
    );
    let out = Command::new(&exe)
        .arg(&episodes)
        .output()
        .expect("run replay");
    let stdout = String::from_utf8_lossy(&out.stdout);
    print!("{stdout}");
    eprint!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "the C replay failed");
    let equal = stdout.matches("equal bit for bit").count();
    assert_eq!(
        equal,
        record::c_test_episodes().len(),
        "one line per episode"
    );
    assert!(stdout.contains(", 0 failed"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_header_whose_struct_drifted_does_not_compile() {
    // The header's _Static_asserts are what catches a C declaration that no longer
    // matches the library: widen a field of bugnav_observation in a copy and compile it.
    let dir = out_dir("drift");
    std::fs::create_dir_all(dir.join("include")).expect("mkdir");
    let header = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/bugnav.h"))
        .expect("read the header");
    let drifted = header.replacen("    uint32_t ring_len;", "    uint64_t ring_len;", 1);
    assert_ne!(drifted, header, "the header declares ring_len");
    std::fs::write(dir.join("include/bugnav.h"), drifted).expect("write");
    let src = dir.join("t.c");
    std::fs::write(
        &src,
        "#include \"bugnav.h\"\nint main(void) { return 0; }\n",
    )
    .expect("write");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(&cc)
        .args(["-std=c11", "-fsyntax-only", "-I"])
        .arg(dir.join("include"))
        .arg(&src)
        .output()
        .expect("run the C compiler");
    assert!(!out.status.success(), "a drifted header compiled");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("differs from the Rust library"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}
