//! Run-time instruction-set detection for the generated kernels' dispatch.

/// The x86-64 instruction-set level the generated Rust kernels dispatch on: 4 with AVX-512
/// (F, DQ, VL, BW) besides AVX2 and FMA, 3 with AVX2 and FMA, else 0; always 0 on other
/// architectures and without the `std` feature (no run-time detection there). Detected
/// once by std's `is_x86_feature_detected!`, then cached; never above
/// [`limit_x86_level`]'s limit.
///
/// ```
/// let level = hmd_runtime::x86_level();
/// assert!(level == 0 || level == 3 || level == 4);
/// ```
#[inline]
pub fn x86_level() -> u8 {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        let detected = match LEVEL.load(Ordering::Relaxed) {
            UNKNOWN => {
                let level = detect();
                LEVEL.store(level, Ordering::Relaxed);
                level
            }
            level => level,
        };
        detected.min(LIMIT.load(Ordering::Relaxed))
    }
    #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
    {
        0
    }
}

/// Caps [`x86_level`] at `max` for the whole process from now on (the last call wins;
/// `u8::MAX` lifts the cap): `limit_x86_level(3)` keeps the kernels off AVX-512 (8 lanes)
/// and on AVX2 + FMA (4 lanes, and the single call's AVX2 copy), for example on CPUs that
/// lower their clock for AVX-512 code; `limit_x86_level(0)` runs the baseline code
/// everywhere. It can only lower the level: the CPU's own level is the ceiling. Calls
/// already running finish on the level they read.
///
/// ```
/// let cpu = hmd_runtime::x86_level();
/// hmd_runtime::limit_x86_level(3);
/// assert_eq!(hmd_runtime::x86_level(), cpu.min(3));
/// hmd_runtime::limit_x86_level(u8::MAX);
/// assert_eq!(hmd_runtime::x86_level(), cpu);
/// ```
pub fn limit_x86_level(max: u8) {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    LIMIT.store(max, Ordering::Relaxed);
    #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
    let _ = max;
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
use core::sync::atomic::{AtomicU8, Ordering};
/// `LEVEL` before detection.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
const UNKNOWN: u8 = 255;
/// The detected level, or `UNKNOWN`.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
static LEVEL: AtomicU8 = AtomicU8::new(UNKNOWN);
/// [`limit_x86_level`]'s cap (`u8::MAX`: none).
#[cfg(all(feature = "std", target_arch = "x86_64"))]
static LIMIT: AtomicU8 = AtomicU8::new(u8::MAX);

#[cfg(all(feature = "std", target_arch = "x86_64"))]
fn detect() -> u8 {
    use std::is_x86_feature_detected as has;
    let v3 = has!("avx2") && has!("fma");
    if v3 && has!("avx512f") && has!("avx512dq") && has!("avx512vl") && has!("avx512bw") {
        4
    } else if v3 {
        3
    } else {
        0
    }
}
