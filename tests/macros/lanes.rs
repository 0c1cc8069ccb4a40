//! `#[chain3c(lanes_in_debug = true)]`: the batch kernels' SIMD lanes compiled and called in
//! this debug test too (by default only optimized builds have them), where the CPU has
//! AVX2 or AVX-512: every item equals the single call (status words identical, valid
//! coefficients within 1e-10 relative), for n = 0, 1 and 11 (a full block and a partial
//! one at either width); with constant axes, and with runtime axes (whose operations on the
//! axes alone the batch hoists out of the items: computed once per call).

use hmd_runtime::{Hmd, Status};

#[hmd_macros::chain3c(
    order = 1,
    lanes_in_debug = true,
    joint(direction = [0.3, -0.5, 0.8], point = [0.1, 0.2, -0.3]),
    joint(direction = [-0.6, 0.2, 0.4], point = [0.5, -0.1, 0.7]),
    joint(direction = [0.1, 0.9, -0.2], point = [-0.4, 0.6, 1.1]),
)]
pub struct Lanes1;

#[hmd_macros::chain3c(order = 1, axes = runtime, lanes_in_debug = true)]
pub struct LanesRuntime1;

type Target = [f64; Lanes1::TARGET_LEN];
type Joints = [f64; Lanes1::JOINTS_LEN];

/// 11 targets of `Lanes1`'s chain (FK of random joints).
fn targets() -> Vec<Target> {
    let mut rng = hmd_test_kit::Rng::new(0x1a9e5);
    let chain = Lanes1::chain();
    (0..11)
        .map(|_| {
            let q: [Hmd<f64, 2>; 3] = core::array::from_fn(|_| {
                let re = core::array::from_fn(|_| rng.uniform(-1.5, 1.5));
                let du = core::array::from_fn(|_| rng.uniform(-1.0, 1.0));
                Hmd::from_coefficients(re, du)
            });
            let t = chain.forward(&q);
            core::array::from_fn(|i| {
                let (entry, c) = (i / 4, i % 4);
                let h = t.tensor().0[entry / 3][entry % 3];
                if c < 2 {
                    h.re.c[c]
                } else {
                    h.du.c[c - 2]
                }
            })
        })
        .collect()
}

/// `many` on the first n targets against `single` on each, n = 0, 1, 11; the number of
/// valid branches seen.
fn check_batch(
    targets: &[Target],
    many: impl Fn(&[Target], &mut [Joints], &mut [[u32; 2]]),
    single: impl Fn(&Target, &mut Joints, &mut [u32; 2]),
) -> usize {
    let mut valid = 0;
    for n in [0, 1, 11] {
        let mut j = vec![[0.0; Lanes1::JOINTS_LEN]; n];
        let mut s = vec![[0u32; 2]; n];
        many(&targets[..n], &mut j, &mut s);
        for i in 0..n {
            let (mut j1, mut s1) = ([0.0; Lanes1::JOINTS_LEN], [0u32; 2]);
            single(&targets[i], &mut j1, &mut s1);
            let what = format!("n = {n}, item {i}");
            hmd_test_kit::assert_batch_item((&j1, &s1), (&j[i], &s[i]), 15, 1e-10, &what);
            valid += s1.iter().filter(|&&w| w == Status::VALID.0).count();
        }
    }
    valid
}

#[test]
fn lanes_in_debug_batch_equals_single_calls() {
    let valid = check_batch(
        &targets(),
        |t, j, s| Lanes1::ik_many(t, j, s).unwrap(),
        Lanes1::ik_flat,
    );
    assert!(valid > 0, "no valid branch: the comparison proves little");
}

#[test]
fn lanes_in_debug_runtime_axes_batch_equals_single_calls() {
    let axes = LanesRuntime1::axes_flat(&Lanes1::lines());
    let valid = check_batch(
        &targets(),
        |t, j, s| LanesRuntime1::ik_many(&axes, t, j, s).unwrap(),
        |t, j, s| LanesRuntime1::ik_flat(&axes, t, j, s),
    );
    assert!(valid > 0, "no valid branch: the comparison proves little");
}
