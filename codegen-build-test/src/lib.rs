//! Kernels generated at build time by `hmd-codegen` (see build.rs): C through FFI, Rust by
//! `include!`. The tests compare them with the generic kernels of `hmd-runtime`.

#![warn(missing_docs)]

/// C kernels compiled from headers emitted by `hmd_codegen::write_c_header` in build.rs.
pub mod ffi {
    extern "C" {
        /// Paper arm, order 3, constant axes: inverse kinematics.
        pub fn hmd_paper3_ik(target: *const f64, joints: *mut f64, status: *mut u32);
        /// Paper arm, order 3, constant axes: forward kinematics.
        pub fn hmd_paper3_fk(joints: *const f64, target: *mut f64);
        /// Order 2, runtime axes: inverse kinematics.
        pub fn hmd_rt2_ik(axes: *const f64, target: *const f64, joints: *mut f64, status: *mut u32);
        /// Order 2, runtime axes: forward kinematics.
        pub fn hmd_rt2_fk(axes: *const f64, joints: *const f64, target: *mut f64);
    }

    /// Safe wrapper of [`hmd_paper3_ik`] (lengths fixed by the array types).
    pub fn paper3_ik(target: &[f64; 72], joints: &mut [f64; 48], status: &mut [u32; 2]) {
        // SAFETY: the arrays have the lengths the header's PAPER3_*_LEN macros state.
        unsafe { hmd_paper3_ik(target.as_ptr(), joints.as_mut_ptr(), status.as_mut_ptr()) }
    }

    /// Safe wrapper of [`hmd_paper3_fk`].
    pub fn paper3_fk(joints: &[f64; 24], target: &mut [f64; 72]) {
        // SAFETY: lengths as in the header.
        unsafe { hmd_paper3_fk(joints.as_ptr(), target.as_mut_ptr()) }
    }

    /// Safe wrapper of [`hmd_rt2_ik`].
    pub fn rt2_ik(
        axes: &[f64; 18],
        target: &[f64; 54],
        joints: &mut [f64; 36],
        status: &mut [u32; 2],
    ) {
        // SAFETY: lengths as in the header.
        unsafe {
            hmd_rt2_ik(
                axes.as_ptr(),
                target.as_ptr(),
                joints.as_mut_ptr(),
                status.as_mut_ptr(),
            )
        }
    }

    /// Safe wrapper of [`hmd_rt2_fk`].
    pub fn rt2_fk(axes: &[f64; 18], joints: &[f64; 18], target: &mut [f64; 54]) {
        // SAFETY: lengths as in the header.
        unsafe { hmd_rt2_fk(axes.as_ptr(), joints.as_ptr(), target.as_mut_ptr()) }
    }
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
