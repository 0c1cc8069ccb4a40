//! The printed forms (`Display`) are written straight into the formatter since the crate
//! became `no_std`. These tests compare them with the earlier allocating implementation,
//! kept here as the reference (it builds `String`s, which a test binary may; since
//! 2026-12-24 with the exponent form from 1e10 on, which printed every digit before),
//! over random coefficients and the edge cases (-0, rounding to zero, carries, huge values,
//! infinities, NaN), check the status words' printed form against its definition, and
//! that printing allocates nothing (counting global allocator of the test kit).

mod common;

use common::Rng;
use core::fmt::Write;
use hmd_runtime::{Hmd, Multidual, Status};
use hmd_test_kit::{allocations, allocator_is_counting, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

// ---------------------------------------------------------------------------------------
// The reference: the String-based printer the crate had before it became no_std.

fn coefficient(x: f64) -> String {
    // Since 2026-12-24: from 1e10 on in magnitude, 10 significant digits and an exponent.
    if x.is_finite() && x.abs() >= 1e10 {
        let s = format!("{:.9e}", x);
        let (m, e) = s.split_once('e').unwrap();
        return format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'));
    }
    let s = format!("{:.9}", x);
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}

fn series(c: &[f64]) -> Option<String> {
    let mut out = String::new();
    for (k, &x) in c.iter().enumerate() {
        let v = coefficient(x);
        if v == "0" {
            continue;
        }
        let (neg, mag) = match v.strip_prefix('-') {
            Some(m) => (true, m.to_string()),
            None => (false, v),
        };
        let term = match k {
            0 => mag,
            1 => format!("{mag}*eps"),
            _ => format!("{mag}*eps^{k}"),
        };
        if out.is_empty() {
            if neg {
                out.push('-');
            }
        } else {
            out.push_str(if neg { " - " } else { " + " });
        }
        out.push_str(&term);
    }
    (!out.is_empty()).then_some(out)
}

fn reference_hmd(re: &[f64], du: &[f64]) -> String {
    match (series(re), series(du)) {
        (None, None) => "0".to_string(),
        (Some(r), None) => r,
        (None, Some(d)) => format!("eps0*({d})"),
        (Some(r), Some(d)) => format!("({r}) + eps0*({d})"),
    }
}

fn reference_multidual(c: &[f64]) -> String {
    series(c).unwrap_or_else(|| "0".to_string())
}

// ---------------------------------------------------------------------------------------

/// A coefficient that exercises the printer: random magnitudes over the whole f64 range,
/// values that round to 0 or to a carry at the 9th decimal, signed zeros, non-finite.
fn tricky(rng: &mut Rng) -> f64 {
    let sign = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
    match rng.next_u64() % 12 {
        0 => 0.0,
        1 => -0.0,
        2 => sign * 4e-10 * rng.unit(), // prints as 0 or -0
        3 => sign * (5e-10 + 1e-12 * rng.signed()), // the rounding edge of the 9th decimal
        4 => sign * (rng.uniform(1.0, 10.0).floor() - 4e-10), // carries to an integer
        5 => sign * 10f64.powi((rng.next_u64() % 600) as i32 - 300) * rng.uniform(1.0, 10.0),
        6 => [f64::INFINITY, f64::NEG_INFINITY, f64::NAN][(rng.next_u64() % 3) as usize],
        7 => sign * f64::MAX,
        8 => sign * rng.uniform(0.0, 1.0),
        9 => sign * (rng.next_u64() % 100) as f64,
        _ => sign * rng.uniform(0.0, 1e6),
    }
}

#[test]
fn hmd_prints_as_before() {
    let mut rng = Rng::new(14);
    for _ in 0..4000 {
        let re: [f64; 4] = core::array::from_fn(|_| tricky(&mut rng));
        let du: [f64; 4] = core::array::from_fn(|_| tricky(&mut rng));
        let h = Hmd::<f64, 4>::from_coefficients(re, du);
        assert_eq!(h.to_string(), reference_hmd(&re, &du), "{re:?} {du:?}");
        let m = Multidual::<f64, 4> { c: re };
        assert_eq!(m.to_string(), reference_multidual(&re), "{re:?}");
    }
}

#[test]
fn hmd_f32_prints_as_before() {
    let mut rng = Rng::new(32);
    for _ in 0..2000 {
        let re: [f32; 3] = core::array::from_fn(|_| tricky(&mut rng) as f32);
        let du: [f32; 3] = core::array::from_fn(|_| tricky(&mut rng) as f32);
        let h = Hmd::<f32, 3>::from_coefficients(re, du);
        assert_eq!(
            h.to_string(),
            reference_hmd(&re.map(f64::from), &du.map(f64::from)),
            "{re:?} {du:?}"
        );
    }
}

#[test]
fn edge_cases_print_as_before() {
    let cases: [[f64; 2]; 8] = [
        [0.0, 0.0],
        [-0.0, -0.0],
        [-4e-10, 4e-10],
        [f64::MAX, -f64::MAX],
        [f64::NAN, f64::NEG_INFINITY],
        [f64::MIN_POSITIVE, -1e-300],
        [0.9999999996, -1.0000000004],
        [123456789.125, -5e-10],
    ];
    for re in cases {
        for du in cases {
            let h = Hmd::<f64, 2>::from_coefficients(re, du);
            assert_eq!(h.to_string(), reference_hmd(&re, &du), "{re:?} {du:?}");
        }
    }
    // Spot values read off the format's definition, not from either printer.
    let h = Hmd::<f64, 2>::from_coefficients([f64::MAX, f64::NAN], [-0.0, -f64::INFINITY]);
    assert_eq!(
        h.to_string(),
        "(1.797693135e308 + NaN*eps) + eps0*(-inf*eps)"
    );
    // Either side of 1e10: 9 decimals below, the exponent form from it on.
    assert_eq!(
        Hmd::<f64, 2>::from_coefficients([9999999999.5, -1e10], [0.0; 2]).to_string(),
        "9999999999.5 - 1e10*eps"
    );
    assert_eq!(
        Hmd::<f64, 2>::from_coefficients([-0.0, 0.9999999996], [0.0; 2]).to_string(),
        "1*eps"
    );
}

#[test]
fn status_prints_its_bits_and_names() {
    let names = ["REACHABLE", "REGULAR", "NONDEGENERATE", "FINITE"];
    for bits in 0..16u32 {
        let set: Vec<&str> = (0..4)
            .filter(|i| bits & (1 << i) != 0)
            .map(|i| names[i])
            .collect();
        let list = if set.is_empty() {
            "none".to_string()
        } else {
            set.join(" | ")
        };
        let binary = format!("0b{:04b}", bits);
        assert_eq!(Status(bits).to_string(), format!("{binary} ({list})"));
    }
    assert_eq!(Status(0).to_string(), "0b0000 (none)");
    assert_eq!(
        Status::VALID.to_string(),
        "0b1111 (REACHABLE | REGULAR | NONDEGENERATE | FINITE)"
    );
    assert_eq!(Status(5).to_string(), "0b0101 (REACHABLE | NONDEGENERATE)");
}

/// A fixed-capacity text buffer on the stack (so that writing into it cannot allocate).
struct StackText {
    bytes: [u8; 4096],
    len: usize,
}

impl Write for StackText {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        self.bytes
            .get_mut(self.len..end)
            .ok_or(core::fmt::Error)?
            .copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[test]
fn printing_does_not_allocate() {
    assert!(allocator_is_counting());
    let h = Hmd::<f64, 4>::from_coefficients(
        [core::f64::consts::PI, 6.0, -1.0, f64::MAX],
        [-1.0, -12.0, 4.828427125, f64::NAN],
    );
    let h32 = Hmd::<f32, 3>::from_coefficients([0.5, -0.0, 3.0], [1.0, 2.0, -4e-10]);
    let m = Multidual::<f64, 4> {
        c: [0.0, -2.5, 1e-300, 7.0],
    };
    let mut out = StackText {
        bytes: [0; 4096],
        len: 0,
    };
    let n = allocations(|| {
        write!(out, "{h}|{h32}|{m}|{}|{}", Status::VALID, Status(0)).unwrap();
    });
    assert_eq!(n, 0, "printing allocated {n} times");
    let text = core::str::from_utf8(&out.bytes[..out.len]).unwrap();
    let want = format!(
        "{}|{}|{}|0b1111 (REACHABLE | REGULAR | NONDEGENERATE | FINITE)|0b0000 (none)",
        reference_hmd(&h.re.c, &h.du.c),
        reference_hmd(&h32.re.c.map(f64::from), &h32.du.c.map(f64::from)),
        reference_multidual(&m.c)
    );
    assert_eq!(text, want);
}
