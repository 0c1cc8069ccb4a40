//! `#[hmd_macros::kernel]` functions equal the same expressions evaluated with the
//! runtime's types (`hmd_runtime::Hmd`, `DualVector`, `DualTensor`, `Line`).

use hmd_macros::kernel;
use hmd_runtime::{Chain3C, DualTensor, DualVector, Hmd, Line};

/// Several HMD operations of every kind, with every parameter type.
#[kernel(order = 3)]
pub fn mixed(
    a: Hmd,
    b: &Hmd,
    v: DualVector,
    w: &DualVector,
    t: DualTensor,
    l: &Line,
    s: f64,
) -> (Hmd, DualVector, DualTensor, f64) {
    let x = sin(a) * cos(b) + sqrt(a * a + 1.0) / b.exp();
    let y = atan2(a, b) - ln(b * b + 2.0) + a.powi(3) * s;
    let u = cross(v, w) * x + t * v - w / y;
    let r = screw(l, a) * t.transpose() + outer(&v, &w) * s - skew(u);
    (x * y + dot(u, v) + triple(v, w, u), u, r, s * 2.0 - 1.0)
}

fn mixed_runtime(
    a: Hmd<f64, 4>,
    b: &Hmd<f64, 4>,
    v: DualVector<f64, 4>,
    w: &DualVector<f64, 4>,
    t: DualTensor<f64, 4>,
    l: &Line<f64>,
    s: f64,
) -> (Hmd<f64, 4>, DualVector<f64, 4>, DualTensor<f64, 4>, f64) {
    let one = Hmd::constant(1.0);
    let two = Hmd::constant(2.0);
    let x = a.sin() * b.cos() + (a * a + one).sqrt() / b.exp();
    let y = a.atan2(b) - (*b * *b + two).ln() + a.powi(3) * s;
    let u = v
        .cross(w)
        .scale(&x)
        .add(&t.mul_vector(&v))
        .sub(&w.scale(&y.recip()));
    let r = l
        .screw(&a)
        .mul_tensor(&t.transpose())
        .add(&v.outer(w).scale(&Hmd::constant(s)))
        .sub(&u.skew());
    (x * y + u.dot(&v) + v.triple(w, &u), u, r, s * 2.0 - 1.0)
}

/// Lines, indexing, tuples, destructuring, constants and dual constants.
#[kernel(order = 2)]
fn lines_and_parts(l: Line, v: &DualVector, t: &DualTensor, q: Hmd) -> (Hmd, DualVector, f64) {
    let (s, c) = sin_cos(q);
    let along = dot(l, v) * s + t[1][2] * c;
    let turned = cross(l, v) + image(l, t) * hmd(0.5, -0.25) + to_vector(l) * PI;
    let pair = (along, turned);
    let scalar = real(pair.0) * 2.0 + abs(-3.0) + max(1.0, 2.0) - min(1.0, 2.0);
    (pair.0 + v[0] - recip(q) + tan(q) + atan(q), pair.1, scalar)
}

fn lines_and_parts_runtime(
    l: Line<f64>,
    v: &DualVector<f64, 3>,
    t: &DualTensor<f64, 3>,
    q: Hmd<f64, 3>,
) -> (Hmd<f64, 3>, DualVector<f64, 3>, f64) {
    let (s, c) = q.sin_cos();
    let along = l.dot(v) * s + t.0[1][2] * c;
    let turned = l
        .cross(v)
        .add(&l.image(t).scale(&Hmd::from_dual(0.5, -0.25)))
        .add(&l.to_vector().scale(&Hmd::constant(core::f64::consts::PI)));
    let scalar = along.real() * 2.0 + 3.0 + 2.0 - 1.0;
    let tan = q.sin_cos().0.div_hmd(&q.sin_cos().1);
    (along + v.0[0] - q.recip() + tan + q.atan(), turned, scalar)
}

/// The runtime's forward kinematics (Eq. 17) written as a kernel.
#[kernel(order = 4)]
fn forward(l1: &Line, l2: &Line, l3: &Line, q1: Hmd, q2: Hmd, q3: Hmd) -> DualTensor {
    screw(l1, q1) * screw(l2, q2) * screw(l3, q3)
}

/// Order 0 (pose only) with spelled-out types.
#[kernel(order = 0)]
fn order_zero(a: Hmd<f64, 1>, b: Hmd) -> Hmd {
    let c = -(a / b) + exp(a) * 3;
    c - 0.5
}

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

    fn hmd<const K: usize>(&mut self) -> Hmd<f64, K> {
        Hmd::from_coefficients(
            core::array::from_fn(|_| self.next()),
            core::array::from_fn(|_| self.next()),
        )
    }
    fn vector<const K: usize>(&mut self) -> DualVector<f64, K> {
        DualVector(core::array::from_fn(|_| self.hmd()))
    }
    fn tensor<const K: usize>(&mut self) -> DualTensor<f64, K> {
        DualTensor(core::array::from_fn(|_| {
            core::array::from_fn(|_| self.hmd())
        }))
    }
    fn line(&mut self) -> Line<f64> {
        let d = [self.next(), self.next(), self.next()];
        let p = [self.next(), self.next(), self.next()];
        Line::through_point(d, p).expect("random line")
    }
}

fn close(x: f64, y: f64, what: &str) {
    assert!(
        (x - y).abs() <= 1e-13 * y.abs().max(1.0),
        "{what}: kernel {x}, runtime {y}"
    );
}

fn close_hmd<const K: usize>(a: &Hmd<f64, K>, b: &Hmd<f64, K>, what: &str) {
    for k in 0..K {
        close(a.re.c[k], b.re.c[k], what);
        close(a.du.c[k], b.du.c[k], what);
    }
}

#[test]
fn mixed_kernel_equals_runtime_expression() {
    let mut rng = Rng::new(11);
    for _ in 0..20 {
        let (a, mut b) = (rng.hmd::<4>(), rng.hmd::<4>());
        b.re.c[0] = 1.0 + b.re.c[0].abs();
        let (v, w, t) = (rng.vector(), rng.vector(), rng.tensor());
        let (l, s) = (rng.line(), rng.next());
        let got = mixed(a, &b, v, &w, t, &l, s);
        let want = mixed_runtime(a, &b, v, &w, t, &l, s);
        close_hmd(&got.0, &want.0, "scalar result");
        for i in 0..3 {
            close_hmd(&got.1 .0[i], &want.1 .0[i], "vector result");
            for j in 0..3 {
                close_hmd(&got.2 .0[i][j], &want.2 .0[i][j], "tensor result");
            }
        }
        close(got.3, want.3, "f64 result");
    }
}

#[test]
fn line_kernel_equals_runtime_expression() {
    let mut rng = Rng::new(12);
    for _ in 0..20 {
        let (l, v, t, q) = (rng.line(), rng.vector(), rng.tensor(), rng.hmd::<3>());
        let got = lines_and_parts(l, &v, &t, q);
        let want = lines_and_parts_runtime(l, &v, &t, q);
        close_hmd(&got.0, &want.0, "scalar result");
        for i in 0..3 {
            close_hmd(&got.1 .0[i], &want.1 .0[i], "vector result");
        }
        close(got.2, want.2, "f64 result");
    }
}

#[test]
fn forward_kernel_equals_chain_forward() {
    let mut rng = Rng::new(13);
    for _ in 0..10 {
        let lines = [rng.line(), rng.line(), rng.line()];
        let q = [rng.hmd::<5>(), rng.hmd::<5>(), rng.hmd::<5>()];
        let got = forward(&lines[0], &lines[1], &lines[2], q[0], q[1], q[2]);
        let want = Chain3C::new_unchecked(lines).forward_tensor(&q);
        for (x, y) in got.0.iter().flatten().zip(want.0.iter().flatten()) {
            close_hmd(x, y, "forward kinematics");
        }
    }
}

#[test]
fn order_zero_kernel() {
    let a = Hmd::<f64, 1>::from_coefficients([0.3], [0.7]);
    let b = Hmd::<f64, 1>::from_coefficients([1.5], [-0.2]);
    let want = -(a / b) + a.exp().scale(3.0) - Hmd::constant(0.5);
    close_hmd(&order_zero(a, b), &want, "order 0");
    // Independent check of the dual part: d/d(eps0) of -(a/b) + 3 exp(a) - 0.5.
    let (x, dx, y, dy) = (0.3f64, 0.7, 1.5, -0.2);
    let du = -(dx * y - x * dy) / (y * y) + 3.0 * x.exp() * dx;
    close(order_zero(a, b).du.c[0], du, "dual part by hand");
}

/// No parameters: a constant dual number.
#[kernel(order = 1)]
fn constant() -> Hmd {
    hmd(1.5, -2.0) * 2
}

/// Plain f64 parameters and result, by reference, shadowing and a nested block.
#[kernel(order = 1)]
fn plain(a: &f64, b: f64) -> f64 {
    let c = a * b;
    let c = { c + sqrt(b) };
    c / 2.0 - atan2(a, b).powi(2)
}

/// Method syntax on vectors and tensors, rows and entries.
#[kernel(order = 1)]
fn methods(v: DualVector, t: DualTensor) -> (DualVector, Hmd) {
    let w = t.mul_vector(&v).cross(&v);
    let row = t[2];
    (
        w.scale(&row.dot(&v)) + identity() * v - -v,
        t.transpose()[0][1] + t[1][0].sqrt(),
    )
}

#[test]
fn small_kernels() {
    let c = constant();
    assert_eq!(c.re.c, [3.0, 0.0]);
    assert_eq!(c.du.c, [-4.0, 0.0]);
    let (a, b) = (0.7f64, 2.5f64);
    let want = (a * b + b.sqrt()) / 2.0 - a.atan2(b).powi(2);
    close(plain(&a, b), want, "plain f64 kernel");

    let mut rng = Rng::new(14);
    let v: DualVector<f64, 2> = rng.vector();
    let mut t: DualTensor<f64, 2> = rng.tensor();
    t.0[1][0].re.c[0] = 1.0 + t.0[1][0].re.c[0].abs();
    let (got_w, got_s) = methods(v, t);
    let w = t.mul_vector(&v).cross(&v);
    let want_w = w
        .scale(&DualVector(t.0[2]).dot(&v))
        .add(&DualTensor::identity().mul_vector(&v))
        .add(&v);
    let want_s = t.0[1][0] + t.0[1][0].sqrt();
    for i in 0..3 {
        close_hmd(&got_w.0[i], &want_w.0[i], "method kernel vector");
    }
    close_hmd(&got_s, &want_s, "method kernel scalar");
}
