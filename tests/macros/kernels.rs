//! `#[chain3c]` kernels of orders 0 to 6, constant and runtime axes, equal the runtime's
//! generic kernel `Chain3C::<f64>::inverse_kernel` (relative 1e-13) on random targets
//! (forward kinematics of random joints), and their FK equals the runtime's FK.

use hmd_runtime::{Chain3C, DualTensor, Hmd, Line};

// A skew arm with no special directions, so that few constants fold away.
macro_rules! skew_arm {
    ($name:ident, $order:literal) => {
        #[hmd_macros::chain3c(
                                    order = $order,
                                    joint(direction = [0.3, -0.5, 0.8], point = [0.1, 0.2, -0.3]),
                                    joint(direction = [-0.6, 0.2, 0.4], point = [0.5, -0.1, 0.7]),
                                    joint(direction = [0.1, 0.9, -0.2], point = [-0.4, 0.6, 1.1]),
                                )]
        pub struct $name;
    };
}

macro_rules! calibrated {
    ($name:ident, $order:literal) => {
        #[hmd_macros::chain3c(order = $order, axes = runtime)]
        pub struct $name;
    };
}

skew_arm!(Skew0, 0);
skew_arm!(Skew1, 1);
skew_arm!(Skew2, 2);
skew_arm!(Skew3, 3);
skew_arm!(Skew4, 4);
skew_arm!(Skew5, 5);
skew_arm!(Skew6, 6);
calibrated!(Runtime0, 0);
calibrated!(Runtime1, 1);
calibrated!(Runtime2, 2);
calibrated!(Runtime3, 3);
calibrated!(Runtime4, 4);
calibrated!(Runtime5, 5);
calibrated!(Runtime6, 6);

/// The test kit's generator, with this suite's random values.
struct Rng(hmd_test_kit::Rng);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(hmd_test_kit::Rng::new(seed))
    }

    /// Uniform in [-1, 1).
    fn next(&mut self) -> f64 {
        self.0.signed()
    }

    fn hmd<const K: usize>(&mut self, scale0: f64) -> Hmd<f64, K> {
        let mut re = [0.0; K];
        let mut du = [0.0; K];
        for k in 0..K {
            let s = if k == 0 { scale0 } else { 0.5 };
            re[k] = s * self.next();
            du[k] = s * self.next();
        }
        Hmd::from_coefficients(re, du)
    }

    fn line(&mut self) -> Line<f64> {
        let d = [self.next(), self.next(), self.next()];
        let p = [self.next(), self.next(), self.next()];
        Line::through_point(d, p).expect("random line")
    }
}

fn assert_hmd_close<const K: usize>(a: &Hmd<f64, K>, b: &Hmd<f64, K>, what: &str) {
    for k in 0..K {
        for (x, y) in [(a.re.c[k], b.re.c[k]), (a.du.c[k], b.du.c[k])] {
            assert!(
                (x - y).abs() <= 1e-13 * y.abs().max(1.0),
                "{what}, coefficient {k}: generated {x}, runtime {y}"
            );
        }
    }
}

fn assert_tensor_close<const K: usize>(a: &DualTensor<f64, K>, b: &DualTensor<f64, K>) {
    for (x, y) in a.0.iter().flatten().zip(b.0.iter().flatten()) {
        assert_hmd_close(x, y, "fk entry");
    }
}

/// Compares generated IK/FK with the runtime on `samples` random joint hyper-states.
fn compare<const K: usize>(
    chain: &Chain3C<f64>,
    rng: &mut Rng,
    samples: usize,
    ik: impl Fn(&DualTensor<f64, K>) -> ([[Hmd<f64, K>; 3]; 2], [hmd_runtime::Status; 2]),
    fk: impl Fn(&[Hmd<f64, K>; 3]) -> DualTensor<f64, K>,
) {
    let mut valid = 0;
    for s in 0..samples {
        let joints = [rng.hmd::<K>(3.0), rng.hmd::<K>(3.0), rng.hmd::<K>(3.0)];
        let target = chain.forward_tensor(&joints);
        assert_tensor_close(&fk(&joints), &target);
        let (want, want_status) = chain.inverse_kernel(&target);
        let (got, got_status) = ik(&target);
        assert_eq!(
            got_status.map(|s| s.0),
            want_status,
            "sample {s}: status words"
        );
        // Compared wherever both branches are reachable and finite: the generated code and
        // the runtime run the same algorithm, valid or not (the status words, compared
        // above, say where the order's accuracy is lost).
        let (r, f) = (
            hmd_runtime::Status::REACHABLE.0,
            hmd_runtime::Status::FINITE.0,
        );
        if want_status.iter().any(|s| s & (r | f) != r | f) {
            continue;
        }
        valid += 1;
        for b in 0..2 {
            for j in 0..3 {
                let what = format!("order {} sample {s} branch {b} joint {}", K - 1, j + 1);
                assert_hmd_close(&got[b][j], &want[b][j], &what);
            }
        }
    }
    assert!(
        valid * 2 >= samples,
        "too few reachable samples: {valid} of {samples}"
    );
}

const SAMPLES: usize = 20;

macro_rules! constant_case {
    ($test:ident, $arm:ident) => {
        #[test]
        fn $test() {
            let mut rng = Rng::new(0x9E37_79B9_7F4A_7C15 ^ $arm::ORDER as u64);
            let chain = Chain3C::new($arm::lines()).expect("valid chain");
            compare(
                &chain,
                &mut rng,
                SAMPLES,
                |t| $arm::ik_raw(t),
                |j| $arm::fk(j),
            );
        }
    };
}

macro_rules! runtime_case {
    ($test:ident, $arm:ident) => {
        #[test]
        fn $test() {
            let mut rng = Rng::new(0xD1B5_4A32_D192_ED03 ^ $arm::ORDER as u64);
            for _ in 0..4 {
                let Ok(chain) = Chain3C::new([rng.line(), rng.line(), rng.line()]) else {
                    continue;
                };
                let lines = *chain.lines();
                assert!($arm::axes_valid(&lines), "lines accepted by Chain3C::new");
                compare(
                    &chain,
                    &mut rng,
                    SAMPLES / 4,
                    |t| $arm::ik_raw(&lines, t),
                    |j| $arm::fk(&lines, j),
                );
            }
        }
    };
}

constant_case!(constant_axes_order_0, Skew0);
constant_case!(constant_axes_order_1, Skew1);
constant_case!(constant_axes_order_2, Skew2);
constant_case!(constant_axes_order_3, Skew3);
constant_case!(constant_axes_order_4, Skew4);
constant_case!(constant_axes_order_5, Skew5);
constant_case!(constant_axes_order_6, Skew6);
runtime_case!(runtime_axes_order_0, Runtime0);
runtime_case!(runtime_axes_order_1, Runtime1);
runtime_case!(runtime_axes_order_2, Runtime2);
runtime_case!(runtime_axes_order_3, Runtime3);
runtime_case!(runtime_axes_order_4, Runtime4);
runtime_case!(runtime_axes_order_5, Runtime5);
runtime_case!(runtime_axes_order_6, Runtime6);

#[test]
fn typed_ik_matches_flat_and_runtime_solution() {
    let mut rng = Rng::new(7);
    let chain = Chain3C::new(Skew3::lines()).expect("valid chain");
    let joints = [rng.hmd::<4>(2.0), rng.hmd::<4>(2.0), rng.hmd::<4>(2.0)];
    let target = chain.forward_tensor(&joints);
    let solution = Skew3::ik(&target);
    let (raw, status) = chain.inverse_kernel(&target);
    for b in 0..2 {
        assert_eq!(solution.branches[b].status.0, status[b]);
        assert!(solution.branches[b].fk_residual < 1e-9);
        for (got, want) in solution.branches[b].joints.iter().zip(&raw[b]) {
            assert_hmd_close(got, want, "typed ik");
        }
    }
    // One branch is the joints we started from (angles modulo 2 pi).
    let tau = core::f64::consts::TAU;
    let matches = solution.branches.iter().any(|br| {
        br.joints.iter().zip(&joints).all(|(a, b)| {
            let d0 = a.re.c[0] - b.re.c[0];
            (d0 - (d0 / tau).round() * tau).abs() < 1e-9
                && (1..4).all(|k| (a.re.c[k] - b.re.c[k]).abs() < 1e-8)
                && (0..4).all(|k| (a.du.c[k] - b.du.c[k]).abs() < 1e-8)
        })
    });
    assert!(matches, "neither branch recovers the joints");
}

#[test]
fn runtime_axis_check_rejects_parallel_axes() {
    let u1 = Line::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap();
    let u2 = Line::through_point([0.0, 1.0, 0.0], [0.5, 0.0, 0.0]).unwrap();
    let u3 = Line::new([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]).unwrap();
    let parallel = Line::through_point([-2.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap();
    assert!(Chain3C::new([u1, u2, u3]).is_ok());
    assert!(Runtime3::axes_valid(&[u1, u2, u3]));
    for lines in [
        [u1, parallel, u3],
        [u1, u2, Line::new([0.0, 1.0, 0.0], [0.0; 3]).unwrap()],
    ] {
        assert!(Chain3C::new(lines).is_err());
        assert!(!Runtime3::axes_valid(&lines));
    }
}
