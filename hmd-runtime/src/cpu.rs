//! Run-time instruction-set detection for the generated kernels' dispatch.

/// The x86-64 instruction-set level this CPU runs, for the dispatch of the generated Rust
/// kernels: 4 with AVX-512 (F, DQ, VL, BW) besides AVX2 and FMA, 3 with AVX2 and FMA,
/// else 0; always 0 on other architectures and without the `std` feature (no run-time
/// detection there). Detected once by std's `is_x86_feature_detected!`, then cached.
///
/// ```
/// let level = hmd_runtime::x86_level();
/// assert!(level == 0 || level == 3 || level == 4);
/// ```
#[inline]
pub fn x86_level() -> u8 {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        use core::sync::atomic::{AtomicU8, Ordering};
        /// 255: not detected yet.
        static LEVEL: AtomicU8 = AtomicU8::new(255);
        let cached = LEVEL.load(Ordering::Relaxed);
        if cached != 255 {
            return cached;
        }
        let level = detect();
        LEVEL.store(level, Ordering::Relaxed);
        level
    }
    #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
    {
        0
    }
}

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
