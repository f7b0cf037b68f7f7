//! The one description of the C interface: every struct, constant and function that
//! `include/bugnav.h` declares is defined here through the macros below, which emit the
//! Rust definition and its C description from the same tokens. The header is rendered
//! from that description ([`write_header`]), and a test keeps the checked-in file equal
//! to the rendering; the rendered header carries `_Static_assert`s of every struct's
//! size and field offsets as Rust lays them out, so a C compiler refuses a header whose
//! structs drifted from the library it is linked with.

use core::fmt::{self, Write};

/// A field of a `#[repr(C)]` struct, as C declares it.
#[derive(Clone, Copy, Debug)]
pub struct CField {
    /// The field's name (the same in Rust and C).
    pub name: &'static str,
    /// Its Rust type, as written (checked against [`CField::c_type`] by a test).
    pub rust_type: &'static str,
    /// Its C type (`double`, `uint32_t`, `const double *`).
    pub c_type: &'static str,
    /// The array length, or 0 for a scalar.
    pub array: usize,
    /// Its offset in the Rust struct, bytes.
    pub offset: usize,
    /// Its doc comment, line by line.
    pub doc: &'static [&'static str],
}

/// A `#[repr(C)]` struct of the interface.
#[derive(Clone, Copy, Debug)]
pub struct CStruct {
    /// The C name (`bugnav_observation`).
    pub name: &'static str,
    /// The doc comment, line by line.
    pub doc: &'static [&'static str],
    /// `size_of` of the Rust struct.
    pub size: usize,
    /// `align_of` of the Rust struct.
    pub align: usize,
    /// The fields, in order.
    pub fields: &'static [CField],
}

/// A parameter of an exported function.
#[derive(Clone, Copy, Debug)]
pub struct CParam {
    /// Its name.
    pub name: &'static str,
    /// Its Rust type, as written.
    pub rust_type: &'static str,
    /// Its C type.
    pub c_type: &'static str,
}

/// An exported function.
#[derive(Clone, Copy, Debug)]
pub struct CFunction {
    /// Its symbol.
    pub name: &'static str,
    /// The doc comment, line by line.
    pub doc: &'static [&'static str],
    /// The return type in Rust, as written.
    pub rust_return: &'static str,
    /// The return type in C.
    pub c_return: &'static str,
    /// The parameters.
    pub params: &'static [CParam],
}

/// An integer constant of the header (`#define NAME ((TYPE)VALUE)`).
#[derive(Clone, Copy, Debug)]
pub struct CConst {
    /// The macro's name, the Rust constant's.
    pub name: &'static str,
    /// Its value.
    pub value: i64,
    /// Its Rust type, as written.
    pub rust_type: &'static str,
    /// Its C type, for the cast (`int32_t`, `uint32_t`).
    pub c_type: &'static str,
    /// One line saying what it is.
    pub doc: &'static str,
}

/// Defines a `#[repr(C)]` struct and its [`CStruct`] description (`$name::C`).
macro_rules! c_struct {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident as $cname:literal {
            $(
                $(#[doc = $fdoc:literal])*
                pub $field:ident : $ty:ty as $cty:literal $([$n:literal])?
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug)]
        pub struct $name {
            $( $(#[doc = $fdoc])* pub $field: $ty, )*
        }

        impl $name {
            /// This struct as `bugnav.h` declares it.
            pub const C: $crate::abi::CStruct = $crate::abi::CStruct {
                name: $cname,
                doc: &[$($sdoc),*],
                size: core::mem::size_of::<$name>(),
                align: core::mem::align_of::<$name>(),
                fields: &[$(
                    $crate::abi::CField {
                        name: stringify!($field),
                        rust_type: stringify!($ty),
                        c_type: $cty,
                        array: c_struct!(@len $($n)?),
                        offset: core::mem::offset_of!($name, $field),
                        doc: &[$($fdoc),*],
                    }
                ),*],
            };
        }
    };
    (@len) => { 0 };
    (@len $n:literal) => { $n };
}

/// Defines the exported `extern "C"` functions and [`crate::FUNCTIONS`], their
/// descriptions, from the same signatures.
macro_rules! c_functions {
    ($(
        $(#[doc = $doc:literal])*
        pub unsafe fn $name:ident( $( $arg:ident : $ty:ty as $cty:literal ),* $(,)? )
            -> $ret:ty as $cret:literal
        $body:block
    )*) => {
        $(
            $(#[doc = $doc])*
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name( $( $arg: $ty ),* ) -> $ret $body
        )*

        /// Every exported function, in the header's order.
        pub const FUNCTIONS: &[$crate::abi::CFunction] = &[$(
            $crate::abi::CFunction {
                name: stringify!($name),
                doc: &[$($doc),*],
                rust_return: stringify!($ret),
                c_return: $cret,
                params: &[$(
                    $crate::abi::CParam {
                        name: stringify!($arg),
                        rust_type: stringify!($ty),
                        c_type: $cty,
                    }
                ),*],
            }
        ),*];
    };
}

/// Defines integer constants and [`crate::CONSTANTS`], their descriptions for the
/// header, from the same definitions.
macro_rules! c_consts {
    ($(
        #[doc = $doc:literal]
        pub const $name:ident : $ty:ty as $cty:literal = $value:expr;
    )*) => {
        $(
            #[doc = $doc]
            pub const $name: $ty = $value;
        )*

        /// The integer constants of the header, in its order.
        pub const CONSTANTS: &[$crate::abi::CConst] = &[$(
            $crate::abi::CConst {
                name: stringify!($name),
                value: $name as i64,
                rust_type: stringify!($ty),
                c_type: $cty,
                doc: $doc,
            }
        ),*];
    };
}

pub(crate) use {c_consts, c_functions, c_struct};

/// The C types the interface uses, each with the one Rust type that matches it (the
/// spelling `stringify!` gives). A test checks every field, parameter and return type
/// against this list, so a Rust type changed without its C type fails.
pub const TYPE_PAIRS: &[(&str, &str)] = &[
    ("u32", "uint32_t"),
    ("i32", "int32_t"),
    ("u64", "uint64_t"),
    ("usize", "size_t"),
    ("f64", "double"),
    ("[f64; NUM_RAYS]", "double"),
    ("*const f64", "const double *"),
    ("*mut f64", "double *"),
    ("*const c_char", "const char *"),
    ("*mut c_char", "char *"),
    ("*mut u32", "uint32_t *"),
    ("*mut c_void", "void *"),
    ("*mut BugnavController", "bugnav_controller *"),
    ("*const BugnavController", "const bugnav_controller *"),
    ("*mut *mut BugnavController", "bugnav_controller **"),
    ("*const Observation", "const bugnav_observation *"),
    ("*mut Twist", "bugnav_twist *"),
    ("*const Params", "const bugnav_params *"),
];

fn comment(w: &mut dyn Write, indent: &str, lines: &[&str]) -> fmt::Result {
    if lines.is_empty() {
        return Ok(());
    }
    writeln!(w, "{indent}/**")?;
    for l in lines {
        let l = l.strip_prefix(' ').unwrap_or(l);
        if l.is_empty() {
            writeln!(w, "{indent} *")?;
        } else {
            writeln!(w, "{indent} * {l}")?;
        }
    }
    writeln!(w, "{indent} */")
}

/// `c_type name`, the pointer star next to the name (`const double *ring`).
fn declare(w: &mut dyn Write, c_type: &str, name: &str) -> fmt::Result {
    if c_type.ends_with('*') {
        write!(w, "{c_type}{name}")
    } else {
        write!(w, "{c_type} {name}")
    }
}

/// Writes `bugnav.h`: the constants, the structs (with `_Static_assert`s of their Rust
/// layout) and the functions, from [`crate::CONSTANTS`], [`crate::STRUCTS`] and
/// [`crate::FUNCTIONS`].
///
/// ```
/// let mut h = String::new();
/// bugnav_ffi::abi::write_header(&mut h).unwrap();
/// assert!(h.contains("int32_t bugnav_controller_step("));
/// ```
pub fn write_header(w: &mut dyn Write) -> fmt::Result {
    writeln!(
        w,
        "/* bugnav.h: the C interface of bugnav's controllers (crate bugnav-ffi).\n *\n * Generated from crates/bugnav-ffi/src/abi.rs and lib.rs by the test\n * `BUGNAV_BLESS=1 cargo test -p bugnav-ffi --test header`; do not edit by hand\n * (the test fails when this file and the Rust definitions differ).\n * docs/embedded.md describes the interface and how to build and link it.\n */"
    )?;
    writeln!(w, "#ifndef BUGNAV_H\n#define BUGNAV_H\n")?;
    writeln!(
        w,
        "#include <stddef.h>\n#include <stdint.h>\n\n#ifdef __cplusplus\nextern \"C\" {{\n#define BUGNAV_STATIC_ASSERT static_assert\n#define BUGNAV_ALIGNOF alignof\n#else\n#define BUGNAV_STATIC_ASSERT _Static_assert\n#define BUGNAV_ALIGNOF _Alignof\n#endif\n"
    )?;
    for c in crate::CONSTANTS {
        writeln!(w, "/** {} */", c.doc.trim())?;
        writeln!(w, "#define {} (({}){})", c.name, c.c_type, c.value)?;
    }
    writeln!(w)?;
    for a in bugnav_core::algorithms::behaviour::Algorithm::ALL {
        writeln!(w, "/** The behaviour registered as \"{}\". */", a.name())?;
        write!(w, "#define BUGNAV_ALGO_")?;
        for c in a.name().chars() {
            w.write_char(if c == '-' {
                '_'
            } else {
                c.to_ascii_uppercase()
            })?;
        }
        writeln!(w, " ((uint32_t){})", a as u32)?;
    }
    writeln!(w)?;
    comment(
        w,
        "",
        &[
            "A controller: opaque, it lives in the memory the caller gave",
            "bugnav_controller_init (bugnav_controller_size bytes, aligned to",
            "bugnav_controller_align).",
        ],
    )?;
    writeln!(w, "typedef struct bugnav_controller bugnav_controller;\n")?;
    for s in crate::STRUCTS {
        comment(w, "", s.doc)?;
        writeln!(w, "typedef struct {} {{", s.name)?;
        for f in s.fields {
            comment(w, "    ", f.doc)?;
            write!(w, "    ")?;
            declare(w, f.c_type, f.name)?;
            if f.array > 0 {
                write!(w, "[{}]", f.array)?;
            }
            writeln!(w, ";")?;
        }
        writeln!(w, "}} {};", s.name)?;
        writeln!(
            w,
            "BUGNAV_STATIC_ASSERT(sizeof({0}) == {1}, \"{0}: size differs from the Rust library's\");",
            s.name, s.size
        )?;
        writeln!(
            w,
            "BUGNAV_STATIC_ASSERT(BUGNAV_ALIGNOF({0}) == {1}, \"{0}: alignment differs from the Rust library's\");",
            s.name, s.align
        )?;
        for f in s.fields {
            writeln!(
                w,
                "BUGNAV_STATIC_ASSERT(offsetof({0}, {1}) == {2}, \"{0}.{1}: offset differs from the Rust library's\");",
                s.name, f.name, f.offset
            )?;
        }
        writeln!(w)?;
    }
    for f in crate::FUNCTIONS {
        comment(w, "", f.doc)?;
        write!(
            w,
            "{}{}{}(",
            f.c_return,
            if f.c_return.ends_with('*') { "" } else { " " },
            f.name
        )?;
        if f.params.is_empty() {
            write!(w, "void")?;
        }
        for (i, p) in f.params.iter().enumerate() {
            if i > 0 {
                write!(w, ", ")?;
            }
            declare(w, p.c_type, p.name)?;
        }
        writeln!(w, ");\n")?;
    }
    writeln!(w, "#ifdef __cplusplus\n}}\n#endif\n\n#endif /* BUGNAV_H */")
}
