//! Property: over random chains and random joint trajectories of orders 0 to 8, forward
//! kinematics (Eq. 17) then the closed-form inverse (Algorithm 1) recovers the joints on
//! one branch, and both valid branches reproduce the target.
//!
//! Conditioning. Near the singular branch point (`d -> 0`, Eq. 29) and near the degenerate
//! configuration (`R u3 -> +-u1`, Eq. 22) the inverse map itself is ill-conditioned, and
//! more so the higher the order: the k-th Taylor coefficient of a square-root branch point
//! `sqrt(x)` scales like `x^(1/2 - k)`, and the atan2 recurrences of alpha1 and alpha3
//! divide by `|u1 x R u3|^4` at every order. With `m = min(d / sqrt(a^2 + b^2),
//! |u1 x R u3|)`, the measured joint errors grow roughly like `m^-1` per order, within a
//! small factor of the growth of the inverse map's own sensitivity to perturbations of
//! the target of rounding size; the FK residual of a branch grows with them (order 8,
//! m ~ 0.15-0.2: up to 2e-8 relative).
//! So the FK residual and the joints are checked at 1e-9 where `m >= min_m(K)`, and the
//! rest (counted, a minority) against a tolerance widened by the conditioning factor
//! `10 (min_m(K) / m)^(2n + 2)`. The seed is fixed (override with `HMD_SEED=<u64>`).

mod common;

use common::{angle_diff, conditioning, random_chain, random_joint, scale, Rng};
use hmd_runtime::{Hmd, HyperState};

/// Relative tolerance on recovered joint coefficients and on the forward-kinematics
/// residual of both branches.
const TOL: f64 = 1e-9;

/// The conditioning `m` above which order-`K - 1` joints are checked at [`TOL`].
fn min_m(k: usize) -> f64 {
    0.035 * k as f64
}

/// Relative distance of a recovered joint triple from the true one: angles `re[0]`
/// modulo 2 pi, every other coefficient directly, relative to the truth's largest one.
fn joint_error<const K: usize>(got: &[Hmd<f64, K>; 3], truth: &[Hmd<f64, K>; 3]) -> f64 {
    let s = scale(truth);
    let mut worst = 0.0f64;
    for (g, t) in got.iter().zip(truth) {
        for k in 0..K {
            let e_re = if k == 0 {
                angle_diff(g.re.c[0], t.re.c[0])
            } else {
                g.re.c[k] - t.re.c[k]
            };
            let e_du = g.du.c[k] - t.du.c[k];
            for e in [e_re, e_du] {
                if !e.is_finite() {
                    return f64::INFINITY;
                }
                worst = worst.max(e.abs());
            }
        }
    }
    worst / s
}

struct Stats {
    cases: usize,
    /// Cases with an invalid branch (the order-aware status): not checked.
    invalid: usize,
    /// Valid cases below `min_m(K)`: joints checked only at the widened tolerance.
    skipped: usize,
    worst_joint: f64,
    worst_fk: f64,
}

fn run<const K: usize>(cases: usize, seed: u64) -> Stats {
    let mut rng = Rng::new(seed);
    let mut st = Stats {
        cases: 0,
        invalid: 0,
        skipped: 0,
        worst_joint: 0.0,
        worst_fk: 0.0,
    };
    while st.cases < cases {
        let chain = random_chain(&mut rng, 0.2);
        // Taylor coefficients of an analytic trajectory with radius of convergence 2:
        // angle in [-pi, pi], d in [-1, 1], order-k coefficients in [-2^(1-k), 2^(1-k)].
        let truth: [Hmd<f64, K>; 3] = [0, 1, 2].map(|_| {
            let mut j = random_joint::<K>(&mut rng, 1.0);
            for k in 2..K {
                let f = 0.5f64.powi(k as i32 - 1);
                j.re.c[k] *= f;
                j.du.c[k] *= f;
            }
            j
        });
        let target = chain.forward(&truth);
        let (d, nondeg) = conditioning(&chain, &target.tensor().real());
        let m = d.min(nondeg);
        st.cases += 1;
        // The forward kinematics is an orthogonal HMD tensor: it passes validation.
        let checked = HyperState::from_tensor(*target.tensor())
            .unwrap_or_else(|e| panic!("K = {K}: FK output rejected: {e}"));
        let sol = chain.inverse(&checked);
        let tscale = scale(&target.tensor().0.concat());
        if !sol.branches.iter().all(|b| b.status.is_valid()) {
            // The order-aware status rejects branches whose error estimate exceeds
            // VALID_TOL (tests/status_sweep.rs checks that no accepted branch is
            // inaccurate); those cases are counted, not checked here.
            st.invalid += 1;
            continue;
        }
        let well = m >= min_m(K);
        // Below min_m(K) both checks use a tolerance widened by the conditioning factor.
        let tol = if well {
            TOL
        } else {
            st.skipped += 1;
            10.0 * TOL * (min_m(K) / m).powi(2 * K as i32)
        };
        for (i, b) in sol.branches.iter().enumerate() {
            let rel = b.fk_residual / tscale;
            if well {
                st.worst_fk = st.worst_fk.max(rel);
            }
            assert!(
                rel <= tol,
                "K = {K}, case {}: branch {i} FK residual {rel:e} > {tol:e} (d = {d}, |u1 x R u3| = {nondeg})",
                st.cases
            );
        }
        let e = sol
            .branches
            .iter()
            .map(|b| joint_error(&b.joints, &truth))
            .fold(f64::INFINITY, f64::min);
        if well {
            st.worst_joint = st.worst_joint.max(e);
        }
        assert!(
            e <= tol,
            "K = {K}, case {}: joints not recovered on either branch, error {e:e} > {tol:e} \
             (d = {d}, |u1 x R u3| = {nondeg})\ntruth {truth:?}\ngot {:?}",
            st.cases,
            sol.branches.map(|b| b.joints)
        );
    }
    st
}

macro_rules! roundtrip {
    ($($name:ident: $k:literal, $cases:expr;)*) => {$(
        #[test]
        fn $name() {
            let seed: u64 = std::env::var("HMD_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5EED_0000);
            let st = run::<$k>($cases, seed + $k);
            println!(
                "K = {:2}: {} cases, {} invalid, {} ill-conditioned (m < {:.3}, joints checked \
                 at a widened tolerance), worst joint error {:.1e} (m >= {:.3}), worst FK \
                 residual {:.1e}",
                $k, st.cases, st.invalid, st.skipped, min_m($k), st.worst_joint, min_m($k),
                st.worst_fk
            );
            // Near-singular cases are a small fraction of random targets.
            assert!(
                (st.skipped as f64) < 0.25 * st.cases as f64,
                "K = {}: {} of {} cases ill-conditioned", $k, st.skipped, st.cases
            );
            // The order-aware status accepts 99% of these cases at order 0, 82% at order 3
            // and half at order 8 (a conservative bound, see status_sweep.rs).
            assert!(
                (st.invalid as f64) < 0.6 * st.cases as f64,
                "K = {}: {} of {} cases invalid", $k, st.invalid, st.cases
            );
        }
    )*};
}

roundtrip! {
    order_0: 1, 1000;
    order_1: 2, 800;
    order_2: 3, 600;
    order_3: 4, 600;
    order_4: 5, 400;
    order_5: 6, 400;
    order_6: 7, 300;
    order_7: 8, 300;
    order_8: 9, 300;
}
