//! Helpers shared by the test suites of the hmd workspace (dev-only, never published):
//!
//! - [`Rng`]: a small deterministic generator (xorshift64*), so random cases are the same on
//!   every run and machine;
//! - [`CountingAllocator`] and [`allocations`]: a global allocator that counts the
//!   allocations made on the current thread while a closure runs (the no-allocation tests);
//! - [`straight_line`]: the scan of generated Rust tokens and of disassembly for branches,
//!   loops, heap types and calls; [`calls_c_function`], whether generated C calls a
//!   function;
//! - [`c_lane_widths`], [`c_widest_lanes`]: which widths of the emitted C batch this CPU
//!   runs;
//! - [`opw_params`]: runtime OPW parameter vectors, good and bad, with the check bits
//!   they must get;
//! - [`paper`]: the paper's example (`examples/paper_example.json`, a copy of
//!   `shared/vectors/paper_example.json`) as plain numbers, independent of the crates
//!   under test.
//!
//! ```
//! let mut rng = hmd_test_kit::Rng::new(7);
//! let x = rng.uniform(-1.0, 1.0);
//! assert!((-1.0..1.0).contains(&x));
//! let paper = hmd_test_kit::paper::example();
//! assert_eq!(paper.order, 3);
//! ```

#![warn(missing_docs)]

pub mod opw_params;
pub mod paper;
pub mod straight_line;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The lane widths of the emitted C batch and whether this CPU runs each, widest first, as
/// the header's `P_CPU_V4` / `P_CPU_V3` decide: 8 (x86-64-v4: AVX-512 F, DQ, VL and BW),
/// 4 (AVX2 and FMA), 2 (the SSE2 baseline, and NEON elsewhere).
pub fn c_lane_widths() -> [(usize, bool); 3] {
    #[cfg(target_arch = "x86_64")]
    {
        let v4 = std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
            && std::is_x86_feature_detected!("avx512bw");
        let v3 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        [(8, v4), (4, v3), (2, true)]
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [(8, false), (4, false), (2, true)]
    }
}

/// The widest lanes of the emitted C batch that this CPU runs (see [`c_lane_widths`]).
pub fn c_widest_lanes() -> usize {
    c_lane_widths()
        .into_iter()
        .find(|&(_, runs)| runs)
        .map_or(2, |(w, _)| w)
}

/// Whether the C text `c` calls the function `f`: `f(` not preceded by an identifier
/// character, so `sqrt` is not found in `sqrtf(` nor in a helper such as `K8_vsqrt(`.
pub fn calls_c_function(c: &str, f: &str) -> bool {
    let pat = format!("{f}(");
    c.match_indices(&pat).any(|(i, _)| {
        c[..i]
            .chars()
            .next_back()
            .is_none_or(|ch| !(ch.is_ascii_alphanumeric() || ch == '_'))
    })
}

/// xorshift64*: a small deterministic pseudo-random generator.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed (0, which xorshift cannot leave, is replaced by a constant).
    pub fn new(seed: u64) -> Self {
        Rng(if seed == 0 {
            0x9E37_79B9_7F4A_7C15
        } else {
            seed
        })
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        self.unit() * 2.0 - 1.0
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.unit(); // (0, 1]
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A uniformly distributed unit vector (rejection from the unit ball).
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let v = [0, 1, 2].map(|_| self.signed());
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                return v.map(|x| x / n);
            }
        }
    }

    /// A point in the cube [-s, s]^3.
    pub fn point(&mut self, s: f64) -> [f64; 3] {
        [0, 1, 2].map(|_| self.uniform(-s, s))
    }
}

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // try_with: the allocator may run while thread-locals are being torn down.
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

/// A global allocator that forwards to the system allocator and counts the allocations
/// (alloc, alloc_zeroed, realloc) made on a thread inside [`allocations`]. Install it in a
/// test binary with
/// `#[global_allocator] static A: hmd_test_kit::CountingAllocator = hmd_test_kit::CountingAllocator;`.
pub struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to the system allocator; it only counts.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

/// A line made a unit line again in f64: the direction normalized, the moment projected
/// orthogonal to it. For references computed on lines rounded to f32 (unit to ~1e-7 only,
/// which the f64 inverse rejects: it wants 1e-9); it moves them by ~1e-7.
pub fn unit_line(direction: [f64; 3], moment: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let n = dot(direction, direction).sqrt();
    let u = direction.map(|x| x / n);
    let um = dot(u, moment);
    (u, [0, 1, 2].map(|i| moment[i] - um * u[i]))
}

/// Runs `f` and returns how many allocations it made on this thread (0 unless the test
/// binary installed [`CountingAllocator`]; see [`allocator_is_counting`]).
pub fn allocations<R>(f: impl FnOnce() -> R) -> usize {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    std::hint::black_box(f());
    ARMED.with(|a| a.set(false));
    COUNT.with(|c| c.get())
}

/// Whether the counter sees an allocation (so that a 0 from [`allocations`] means something):
/// call it in each no-allocation test binary.
pub fn allocator_is_counting() -> bool {
    allocations(|| std::hint::black_box(vec![1u8; 16])) >= 1
}

/// Checks a batch item against the single call when the batch runs on SIMD lanes (whose
/// `sin`, `cos` and `atan2` may differ from the C library's in the last two bits): the
/// status words equal, and on every branch whose status is `valid` each value within
/// `tol * max(1, |x|)` (invalid branches may be ill-conditioned: not compared). `single`
/// and `batch` hold one equal-length run of values per status word. Panics naming `what`,
/// the branch and the value.
pub fn assert_batch_item(
    single: (&[f64], &[u32]),
    batch: (&[f64], &[u32]),
    valid: u32,
    tol: f64,
    what: &str,
) {
    let ((a, sa), (b, sb)) = (single, batch);
    assert_eq!(sa, sb, "{what}: status words");
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let per = a.len() / sa.len().max(1);
    for (e, (x, y)) in a.iter().zip(b).enumerate() {
        if sa[e / per] == valid {
            assert!(
                (x - y).abs() <= tol * x.abs().max(1.0),
                "{what}: branch {} value {}: single {x:e}, batch {y:e}",
                e / per,
                e % per
            );
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn calls_c_function_matches_whole_names() {
        use super::calls_c_function as calls;
        assert!(calls("y = sqrt(x);", "sqrt"));
        assert!(calls("sqrt(x)", "sqrt"));
        assert!(!calls("y = sqrtf(x);", "sqrt"));
        assert!(!calls("K8_vsqrt(&t, &a);", "sqrt"));
        assert!(!calls("_mm_sqrt_pd(a)", "sqrt"));
    }
}
