//! `#[chain3c(scalar = f32, ...)]`: single-precision kernels with `f32` buffers and the
//! runtime's `f32` types; every branch they report valid is within `VALID_TOL_F32` of the
//! f64 runtime's solution for the same target.

use hmd_runtime::{Chain3C, DualTensor, Hmd, Line, Status, VALID_TOL, VALID_TOL_F32};
use hmd_test_kit::Rng;

#[hmd_macros::chain3c(
    order = 3,
    scalar = f32,
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.35355339059327373, 0.0, -0.35355339059327373]),
    joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], point = [0.0, 0.0, 1.4142135623730951]),
)]
pub struct PaperArm32;

#[hmd_macros::chain3c(order = 2, scalar = f32, axes = runtime)]
pub struct Calibrated32;

fn paper_lines() -> [Line<f64>; 3] {
    let p = hmd_test_kit::paper::example();
    core::array::from_fn(|i| Line::new(p.directions[i], p.moments[i]).unwrap())
}

/// Random joints (coefficient k in +-1.5 * 0.5^k), their f64 target rounded to f32.
fn target<const K: usize>(chain: &Chain3C<f64>, rng: &mut Rng) -> DualTensor<f32, K> {
    let h = |rng: &mut Rng| {
        let mut c = [[0.0; K]; 2];
        for p in &mut c {
            for (k, x) in p.iter_mut().enumerate() {
                *x = rng.uniform(-1.5, 1.5) * 0.5f64.powi(k as i32);
            }
        }
        Hmd::from_coefficients(c[0], c[1])
    };
    let joints = [h(rng), h(rng), h(rng)];
    let t = chain.forward_tensor(&joints);
    DualTensor(t.0.map(|row| {
        row.map(|x| Hmd::from_coefficients(x.re.c.map(|v| v as f32), x.du.c.map(|v| v as f32)))
    }))
}

fn widen<const K: usize>(t: &DualTensor<f32, K>) -> DualTensor<f64, K> {
    DualTensor(t.0.map(|row| {
        row.map(|x| Hmd::from_coefficients(x.re.c.map(f64::from), x.du.c.map(f64::from)))
    }))
}

/// Checks the valid f32 branches against the f64 runtime; returns how many were valid.
fn check<const K: usize>(
    chain64: &Chain3C<f64>,
    t32: &DualTensor<f32, K>,
    (joints, status): ([[Hmd<f32, K>; 3]; 2], [Status; 2]),
) -> usize {
    let reference = chain64.inverse_raw(&widen(t32));
    let s64 = reference.status_bits();
    let mut valid = 0;
    for b in 0..2 {
        if !status[b].is_valid() {
            continue;
        }
        valid += 1;
        assert_eq!(s64[b], 15, "f32 valid, f64 not");
        for (h32, h64) in joints[b].iter().zip(&reference.joints[b]) {
            for k in 0..K {
                for (x, y) in [(h32.re.c[k], h64.re.c[k]), (h32.du.c[k], h64.du.c[k])] {
                    let e = (f64::from(x) - y).abs();
                    assert!(
                        e <= (VALID_TOL_F32 - VALID_TOL) * y.abs().max(1.0),
                        "coefficient {k}: f32 {x}, f64 {y}"
                    );
                }
            }
        }
    }
    valid
}

#[test]
fn f32_macro_types_and_constants() {
    let axes: [[f32; 6]; 3] = PaperArm32::AXES;
    let lines = paper_lines();
    for (row, l) in axes.iter().zip(&lines) {
        for c in 0..3 {
            assert_eq!(row[c], l.direction()[c] as f32);
            assert_eq!(row[3 + c], l.moment()[c] as f32);
        }
    }
    let _: fn(&[f32; 72], &mut [f32; 48], &mut [u32; 2]) = PaperArm32::ik_flat;
    let _: fn(&[f32; 24], &mut [f32; 72]) = PaperArm32::fk_flat;
    let _: fn(&[f32; 72], &mut [f32; 2]) = PaperArm32::ik_error_flat;
    type RuntimeIk = fn(&[f32; 18], &[f32; 54], &mut [f32; 36], &mut [u32; 2]);
    let _: RuntimeIk = Calibrated32::ik_flat;
    let _: Chain3C<f32> = PaperArm32::chain();
}

#[test]
fn f32_macro_valid_branches_match_the_f64_runtime() {
    let chain = Chain3C::new(paper_lines()).unwrap();
    let mut rng = Rng::new(32);
    let mut valid = 0;
    for _ in 0..100 {
        let t = target::<4>(&chain, &mut rng);
        valid += check(&chain, &t, PaperArm32::ik_raw(&t));
        // The error estimate is the one the status was decided on.
        let flat: Vec<f32> =
            t.0.iter()
                .flatten()
                .flat_map(|h| h.re.c.iter().chain(&h.du.c).copied())
                .collect();
        let mut e = [0.0f32; 2];
        PaperArm32::ik_error_flat(flat.as_slice().try_into().unwrap(), &mut e);
        let (_, s) = PaperArm32::ik_raw(&t);
        for b in 0..2 {
            if s[b].is_valid() {
                assert!(f64::from(e[b]) <= VALID_TOL_F32);
            }
        }
    }
    assert!(valid >= 50, "only {valid} of 200 branches valid");
}

#[test]
fn f32_macro_runtime_axes_and_fk() {
    let mut rng = Rng::new(33);
    let lines = paper_lines();
    let chain = Chain3C::new(lines).unwrap();
    let lines32: [Line<f32>; 3] = lines.map(|l| {
        Line::new_unchecked(
            l.direction().map(|x| x as f32),
            l.moment().map(|x| x as f32),
        )
    });
    assert!(Calibrated32::axes_valid(&lines32));
    // The f64 reference on the f32-rounded lines, made unit lines again (the f64 inverse
    // wants them unit to 1e-9; this moves them by ~1e-7, far below the f32 tolerance).
    let chain_r = Chain3C::new_unchecked(lines32.map(|l| {
        let (u, m) =
            hmd_test_kit::unit_line(l.direction().map(f64::from), l.moment().map(f64::from));
        Line::new_unchecked(u, m)
    }));
    let mut valid = 0;
    for _ in 0..100 {
        let t = target::<3>(&chain, &mut rng);
        let (joints, status) = Calibrated32::ik_raw(&lines32, &t);
        valid += check(&chain_r, &t, (joints, status));
        // FK of a valid branch reproduces the target to f32 accuracy.
        for b in 0..2 {
            if status[b].is_valid() {
                let fk = Calibrated32::fk(&lines32, &joints[b]);
                for (x, y) in fk.0.iter().flatten().zip(t.0.iter().flatten()) {
                    for k in 0..3 {
                        assert!((x.re.c[k] - y.re.c[k]).abs() <= 1e-3 * y.re.c[k].abs().max(1.0));
                        assert!((x.du.c[k] - y.du.c[k]).abs() <= 1e-3 * y.du.c[k].abs().max(1.0));
                    }
                }
            }
        }
    }
    assert!(valid >= 50, "only {valid} of 200 branches valid");
}
