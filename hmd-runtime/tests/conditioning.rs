//! `Chain3C::conditioning` against an independent computation, and at the singular and
//! degenerate sets.

mod common;
use common::{conditioning, cross, dot, paper_chain, random_chain, random_joint, Rng};
use hmd_runtime::{Chain3C, Hmd, Line};

#[test]
fn conditioning_matches_an_independent_computation() {
    let mut rng = Rng::new(0x5eed_c0d1);
    for _ in 0..300 {
        let chain = random_chain(&mut rng, 0.2);
        let joints: [Hmd<f64, 3>; 3] = core::array::from_fn(|_| random_joint(&mut rng, 1.0));
        let target = chain.forward(&joints);
        let c = chain.conditioning(&target);
        let (d, nondeg) = conditioning(&chain, &target.tensor().real());
        assert!((c.regular - d).abs() < 1e-12, "{c:?} vs {d}");
        assert!(
            (c.nondegenerate - nondeg).abs() < 1e-12,
            "{c:?} vs {nondeg}"
        );
        assert!((0.0..=1.0 + 1e-12).contains(&c.min()));
    }
}

#[test]
fn conditioning_vanishes_at_the_singular_and_degenerate_sets() {
    let chain = paper_chain();
    let [u1, u2, u3] = chain.lines().map(|l| l.direction());
    // Singular: alpha2 at the extremum of a cos + b sin, where c = +-sqrt(a^2 + b^2).
    let alpha2 = dot(u1, cross(u2, u3)).atan2(dot(cross(u2, u1), cross(u2, u3)));
    let j = |a: f64| Hmd::<f64, 2>::from_coefficients([a, 0.3], [0.1, 0.0]);
    let singular = chain.forward(&[j(0.4), j(alpha2), j(-0.2)]);
    let c = chain.conditioning(&singular);
    assert!(c.regular < 1e-7, "{c:?}");
    assert!(c.nondegenerate > 0.1, "{c:?}");
    // Away from it, both are of order one (the paper's target: m ~ 0.5).
    let regular = chain.forward(&[j(0.4), j(alpha2 + 1.0), j(-0.2)]);
    assert!(chain.conditioning(&regular).min() > 0.1);

    // Degenerate: u1 = x, u2 = (x + z)/sqrt 2, u3 = z; a half turn about u2 maps u3 to
    // u1, so R u3 = R1 u1 = u1 at alpha2 = pi.
    let s = core::f64::consts::FRAC_1_SQRT_2;
    let chain = Chain3C::new([
        Line::through_point([1.0, 0.0, 0.0], [0.0, 0.3, 0.0]).unwrap(),
        Line::through_point([s, 0.0, s], [0.0, 0.0, 0.0]).unwrap(),
        Line::through_point([0.0, 0.0, 1.0], [0.2, 0.0, 0.0]).unwrap(),
    ])
    .unwrap();
    let degenerate = chain.forward(&[j(0.4), j(core::f64::consts::PI), j(-0.2)]);
    let c = chain.conditioning(&degenerate);
    assert!(c.nondegenerate < 1e-7, "{c:?}");
    let sol = chain.inverse(&degenerate);
    assert!(!sol.branches[0]
        .status
        .contains(hmd_runtime::Status::NONDEGENERATE));
}
