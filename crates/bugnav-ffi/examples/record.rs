//! Records the firmware's fixture: `cargo run -p bugnav-ffi --example record -- OUT.bin`
//! (the checked-in one is tests/data/episodes.bin; docs/embedded.md says when to
//! re-record it).

#[path = "../tests/record/mod.rs"]
#[allow(dead_code)] // the C test's episode list is not used here
mod record;

fn main() {
    let Some(out) = std::env::args_os().nth(1) else {
        eprintln!("usage: record OUT.bin");
        std::process::exit(2);
    };
    let bytes = record::record(&record::firmware_episodes());
    if let Err(e) = std::fs::write(&out, &bytes) {
        eprintln!("cannot write {}: {e}", out.to_string_lossy());
        std::process::exit(1);
    }
    println!("{} bytes to {}", bytes.len(), out.to_string_lossy());
}
