//! Runtime OPW parameter vectors `[a1, a2, b, c1, c2, c3, c4, offset[6],
//! sign_correction[6]]`, good and bad, with the check bits they must get, decided here
//! in plain f64 from the documented conditions of `OpwArm::new` (independent of the
//! crates under test).

/// The KUKA KR6 R700 sixx (metres), as published.
pub const KR6: [f64; 19] = [
    0.025,
    -0.035,
    0.0,
    0.400,
    0.315,
    0.365,
    0.080,
    0.0,
    -core::f64::consts::FRAC_PI_2,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.0,
    1.0,
    1.0,
    -1.0,
    1.0,
    -1.0,
];

/// The bits the check must give (1 finite, 2 c2, 4 forearm, 8 signs): every value finite
/// and the seven lengths' magnitudes summing to at most 1e50;
/// `c2` and `hypot(a2, c3)` above 1e-9 times the sum of the seven lengths' magnitudes;
/// every sign exactly +1 or -1.
pub fn expected_bits(p: &[f64; 19]) -> u32 {
    let finite =
        p.iter().all(|x| x.is_finite()) && p[..7].iter().map(|x| x.abs()).sum::<f64>() <= 1e50;
    let min = 1e-9 * p[..7].iter().map(|x| x.abs()).sum::<f64>();
    let mut bits = 0;
    if finite {
        bits |= 1;
    }
    if p[4] > min {
        bits |= 2;
    }
    if p[1].hypot(p[5]) > min {
        bits |= 4;
    }
    if p[13..].iter().all(|&s| s == 1.0 || s == -1.0) {
        bits |= 8;
    }
    bits
}

/// Good and bad parameter vectors, each with a name: every condition failing alone, some
/// together, values at the length threshold, non-finite values in every group.
pub fn cases() -> Vec<(String, [f64; 19])> {
    let mut out = vec![("KR6".to_string(), KR6)];
    let with = |name: &str, edits: &[(usize, f64)]| {
        let mut p = KR6;
        for &(i, v) in edits {
            p[i] = v;
        }
        (name.to_string(), p)
    };
    let total: f64 = KR6[..7].iter().map(|x| x.abs()).sum();
    out.extend([
        with("c2 = 0", &[(4, 0.0)]),
        with("c2 < 0", &[(4, -0.315)]),
        with("c2 below the threshold", &[(4, 0.5e-9 * total)]),
        with("c2 above the threshold", &[(4, 2e-9 * total)]),
        with("a2 = c3 = 0", &[(1, 0.0), (5, 0.0)]),
        with("forearm below the threshold", &[(1, 1e-12), (5, -1e-11)]),
        with("negative c3", &[(5, -0.365)]),
        with("sign 0", &[(13, 0.0)]),
        with("sign 0.5", &[(16, 0.5)]),
        with("sign 2", &[(18, 2.0)]),
        with("sign just off -1", &[(17, -1.0 - 1e-15)]),
        with("sign NaN", &[(14, f64::NAN)]),
        with("offset NaN", &[(8, f64::NAN)]),
        with("offset infinite", &[(10, f64::INFINITY)]),
        with("offset outside (-pi, pi]", &[(7, 4.0)]),
        with("c4 infinite", &[(6, f64::INFINITY)]),
        with("c2 NaN", &[(4, f64::NAN)]),
        with(
            "lengths scaled by 1e52",
            &(0..7).map(|i| (i, KR6[i] * 1e52)).collect::<Vec<_>>(),
        ),
        with(
            "lengths scaled by 1e49",
            &(0..7).map(|i| (i, KR6[i] * 1e49)).collect::<Vec<_>>(),
        ),
        with("a1 -infinite", &[(0, f64::NEG_INFINITY)]),
        with("c2 = 0 and sign 0", &[(4, 0.0), (15, 0.0)]),
        with(
            "everything zero",
            &[(0, 0.0), (1, 0.0), (3, 0.0), (4, 0.0), (5, 0.0), (6, 0.0)],
        ),
        with(
            "millimetres",
            &KR6[..7]
                .iter()
                .enumerate()
                .map(|(i, x)| (i, x * 1000.0))
                .collect::<Vec<_>>(),
        ),
    ]);
    out
}
