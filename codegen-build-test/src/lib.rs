//! Kernels generated at build time by `hmd-codegen` (see build.rs): C through FFI, Rust by
//! `include!`. The tests compare them with the generic kernels of `hmd-runtime`.

#![warn(missing_docs)]

/// C kernels compiled from headers emitted by `hmd_codegen::write_c_header` in build.rs
/// (implementation mode), through the bindings `hmd_codegen::rust_c_bindings` prints.
pub mod ffi {
    /// Paper arm, order 3, constant axes: `paper3_ik`, `paper3_fk`.
    pub mod paper3 {
        include!(concat!(env!("OUT_DIR"), "/paper3_ffi.rs"));
    }
    /// Order 2, runtime axes: `rt2_ik`, `rt2_fk`, `rt2_check_axes`.
    pub mod rt2 {
        include!(concat!(env!("OUT_DIR"), "/rt2_ffi.rs"));
    }
    pub use paper3::{paper3_fk, paper3_fk_many, paper3_ik, paper3_ik_many};
    pub use rt2::{rt2_check_axes, rt2_fk, rt2_fk_many, rt2_ik, rt2_ik_many};
}

macro_rules! generated {
    ($($m:ident => $file:literal),* $(,)?) => {
        $(
            #[doc = concat!("Rust kernels `ik_flat` / `fk_flat` generated into OUT_DIR/", $file, ".")]
            pub mod $m {
                include!(concat!(env!("OUT_DIR"), "/", $file));
            }
        )*
    };
}

generated!(
    o0c => "o0c.rs", o0r => "o0r.rs", o1c => "o1c.rs", o1r => "o1r.rs",
    o2c => "o2c.rs", o2r => "o2r.rs", o3c => "o3c.rs", o3r => "o3r.rs",
    o4c => "o4c.rs", o4r => "o4r.rs", o5c => "o5c.rs", o5r => "o5r.rs",
    o6c => "o6c.rs", o6r => "o6r.rs",
);

/// The lanes test's kernels: constant axes, emitted with `EmitOptions::lanes_in_debug`, so
/// that the lanes are compiled and called in this crate's debug tests too.
pub mod lanes {
    generated!(
        o0c => "lanes_o0c.rs", o1c => "lanes_o1c.rs", o3c => "lanes_o3c.rs",
        o6c => "lanes_o6c.rs",
    );
}
