//! Helpers shared by the CLI's integration tests.
#![allow(dead_code)] // each test binary uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `bugnav` binary under test.
pub fn bugnav(args: &[&str]) -> Output {
    bugnav_with_env(args, &[])
}

/// [`bugnav`] with environment variables set.
pub fn bugnav_with_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bugnav"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("bugnav runs")
}

/// A path in the repository, as a string.
pub fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(p)
        .display()
        .to_string()
}

/// A fresh, empty scratch folder unique to this test process and `name` (not created).
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bugnav-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The parsed summary.json of a run folder.
pub fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap()
}

/// Asserts success and returns stdout.
pub fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Writes the study `text` into a fresh scratch folder for `name`, sweeps it with the
/// command and returns the results folder.
pub fn sweep_text(name: &str, text: &str) -> PathBuf {
    let dir = tmp(name);
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("study-in.toml");
    std::fs::write(&study, text).unwrap();
    let out = dir.join("out");
    ok(&bugnav(&[
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    out
}
