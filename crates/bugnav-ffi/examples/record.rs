//! Records episodes in the simulator: `cargo run -p bugnav-ffi --example record --
//! OUT.bin` writes the firmware's short fixture (the checked-in one is
//! tests/data/episodes.bin; docs/embedded.md says when to re-record it), and `--long
//! OUT.bin` the C test's longer set, which .ci/firmware-test.sh embeds in the firmware.

#[path = "../tests/record/mod.rs"]
mod record;

fn main() {
    let args: Vec<_> = std::env::args_os().skip(1).collect();
    let (specs, out) = match args.as_slice() {
        [out] => (record::firmware_episodes(), out),
        [flag, out] if flag == "--long" => (record::c_test_episodes(), out),
        _ => {
            eprintln!("usage: record [--long] OUT.bin");
            std::process::exit(2);
        }
    };
    let bytes = record::record(&specs);
    if let Err(e) = std::fs::write(out, &bytes) {
        eprintln!("cannot write {}: {e}", out.to_string_lossy());
        std::process::exit(1);
    }
    println!("{} bytes to {}", bytes.len(), out.to_string_lossy());
}
