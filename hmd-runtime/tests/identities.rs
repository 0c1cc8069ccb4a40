//! Algebraic identities of the HMD functions, as proptest properties (fixed seed):
//! inverse pairs and the Pythagorean identity hold coefficient by coefficient.

use hmd_runtime::Hmd;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

const K: usize = 5;

fn hmd(real: std::ops::Range<f64>) -> impl Strategy<Value = Hmd<f64, K>> {
    (
        real,
        prop::array::uniform4(-1.0..1.0f64),
        prop::array::uniform5(-1.0..1.0f64),
    )
        .prop_map(|(r0, re, du)| Hmd::from_coefficients([r0, re[0], re[1], re[2], re[3]], du))
}

fn assert_close(a: &Hmd<f64, K>, b: &Hmd<f64, K>, tol: f64) -> Result<(), TestCaseError> {
    let s =
        a.re.c
            .iter()
            .chain(&a.du.c)
            .fold(1.0f64, |m, v| m.max(v.abs()));
    for (x, y) in
        a.re.c
            .iter()
            .chain(&a.du.c)
            .zip(b.re.c.iter().chain(&b.du.c))
    {
        prop_assert!((x - y).abs() <= tol * s, "{:?}\nvs {:?}", a, b);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: RngSeed::Fixed(0x1D_E471),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn sin_squared_plus_cos_squared(x in hmd(-4.0..4.0)) {
        let (s, c) = x.sin_cos();
        assert_close(&(s * s + c * c), &Hmd::one(), 1e-13)?;
    }

    #[test]
    fn exp_of_ln(x in hmd(0.3..3.0)) {
        assert_close(&x.ln().exp(), &x, 1e-12)?;
    }

    #[test]
    fn sqrt_squared(x in hmd(0.3..3.0)) {
        let s = x.sqrt();
        assert_close(&(s * s), &x, 1e-12)?;
    }

    #[test]
    fn recip_and_division(x in hmd(0.5..2.0), y in hmd(-2.0..2.0)) {
        assert_close(&(x * x.recip()), &Hmd::one(), 1e-12)?;
        assert_close(&((y / x) * x), &y, 1e-12)?;
    }

    #[test]
    fn atan2_of_sin_cos(theta in hmd(-3.0..3.0), r in hmd(0.5..2.0)) {
        // atan2(r sin theta, r cos theta) = theta for |Re theta| < pi, any positive r.
        let (s, c) = theta.sin_cos();
        assert_close(&(s * r).atan2(&(c * r)), &theta, 1e-12)?;
        assert_close(&s.atan2(&c), &theta, 1e-12)?;
    }

    #[test]
    fn powi_is_repeated_product(x in hmd(-2.0..2.0), n in 0i32..6) {
        let mut p = Hmd::one();
        for _ in 0..n {
            p *= x;
        }
        assert_close(&x.powi(n), &p, 1e-13)?;
    }
}
