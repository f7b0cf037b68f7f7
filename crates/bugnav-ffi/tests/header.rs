//! include/bugnav.h is rendered from the Rust definitions (src/abi.rs); this test keeps
//! the checked-in file equal to the rendering. `BUGNAV_BLESS=1` rewrites the file instead
//! (after a deliberate change of the interface). The C compiler then checks the
//! header's structs against the Rust layout through its `_Static_assert`s (tests/c_api.rs).

use bugnav_ffi::abi::{TYPE_PAIRS, write_header};
use bugnav_ffi::{CONSTANTS, FUNCTIONS, STRUCTS};

fn rendered() -> String {
    let mut h = String::new();
    write_header(&mut h).expect("writing to a String cannot fail");
    h
}

#[test]
fn the_checked_in_header_is_the_rendering_of_the_rust_definitions() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/include/bugnav.h");
    let want = rendered();
    if std::env::var_os("BUGNAV_BLESS").is_some() {
        std::fs::write(path, &want).expect("write include/bugnav.h");
    }
    let got = std::fs::read_to_string(path).expect("read include/bugnav.h");
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(got.lines().count().min(want.lines().count()));
        panic!(
            "include/bugnav.h differs from the Rust definitions from line {}; \
             regenerate it with `BUGNAV_BLESS=1 cargo test -p bugnav-ffi --test header`",
            line + 1
        );
    }
}

#[test]
fn every_rust_type_of_the_interface_has_its_c_type() {
    let ok = |rust: &str, c: &str| TYPE_PAIRS.contains(&(rust, c));
    for c in CONSTANTS {
        assert!(
            ok(c.rust_type, c.c_type),
            "{}: Rust {} is not C {}",
            c.name,
            c.rust_type,
            c.c_type
        );
    }
    for s in STRUCTS {
        for f in s.fields {
            assert!(
                ok(f.rust_type, f.c_type),
                "{}.{}: Rust {} is not C {}",
                s.name,
                f.name,
                f.rust_type,
                f.c_type
            );
        }
    }
    for f in FUNCTIONS {
        assert!(
            ok(f.rust_return, f.c_return),
            "{} returns Rust {}, not C {}",
            f.name,
            f.rust_return,
            f.c_return
        );
        for p in f.params {
            assert!(
                ok(p.rust_type, p.c_type),
                "{}({}): Rust {} is not C {}",
                f.name,
                p.name,
                p.rust_type,
                p.c_type
            );
        }
    }
}

#[test]
fn the_layout_is_the_same_with_4_and_8_byte_pointers() {
    // The header's _Static_asserts hold a 64-bit host's numbers; they hold for a 32-bit
    // microcontroller too only if no field after a pointer moves with its width.
    for s in STRUCTS {
        for (i, f) in s.fields.iter().enumerate() {
            if f.c_type.ends_with('*') {
                assert_eq!(
                    i,
                    s.fields.len() - 1,
                    "{}.{}: a pointer must come last",
                    s.name,
                    f.name
                );
                assert_eq!(
                    s.size,
                    f.offset + 8,
                    "{}: the pointer's slot must end the struct",
                    s.name
                );
            }
        }
    }
}
