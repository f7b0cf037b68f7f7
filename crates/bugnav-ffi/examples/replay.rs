//! Replays a recorded-episodes file through the C interface on this machine and prints
//! the lines the firmware prints under QEMU (bugnav_ffi::replay), for .ci/firmware-test.sh
//! to compare: `cargo run -p bugnav-ffi --example replay -- EPISODES.bin`.

use bugnav_ffi::episodes::Episodes;
use bugnav_ffi::replay::{algorithms_for, run, write_line};

fn main() {
    let Some(path) = std::env::args_os().nth(1) else {
        eprintln!("usage: replay EPISODES.bin");
        std::process::exit(2);
    };
    let bytes = std::fs::read(&path).unwrap_or_else(|e| {
        eprintln!("cannot read {}: {e}", path.to_string_lossy());
        std::process::exit(1)
    });
    let episodes = Episodes::parse(&bytes).unwrap_or_else(|e| {
        eprintln!("{}: {e}", path.to_string_lossy());
        std::process::exit(1)
    });
    let mut text = String::new();
    let mut mem = vec![0u64; 1 << 14];
    for (i, e) in episodes.iter().enumerate() {
        let mut ring = vec![0.0; e.ring_len as usize];
        for a in algorithms_for(&e) {
            match run(&e, a, &mut mem, &mut ring) {
                Ok(o) => write_line(&mut text, i, &e, a, &o).expect("a String"),
                Err(err) => {
                    eprintln!("episode {i}, {}: {err}", a.name());
                    std::process::exit(1);
                }
            }
        }
    }
    print!("{text}");
}
