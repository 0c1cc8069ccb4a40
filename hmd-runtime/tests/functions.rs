//! Independent checks of every multidual / HMD function's Theta(n^2) recurrence:
//! (a) against the plain Taylor formula of ERRATA, `f(x) = sum_k f^(k)(a) / k! N^k` with
//!     powers of the nilpotent part `N = x - a` and derivative formulas written here;
//! (b) against finite differences of f64 code composed with a smooth curve x(t);
//! (c) the dual part, `f(A + eps0 B) = f(A) + eps0 B f'(A)`, checked independently;
//! and a smoke test of the same functions over f32.

mod common;

use common::Rng;
use core::f64::consts::FRAC_PI_2;
use hmd_runtime::{Hmd, Multidual};

// ---------------------------------------------------------------------------------------
// Plain series arithmetic, written independently of the crate.

/// Truncated product by the definition `c_k = sum_{i + j = k} a_i b_j`.
fn pmul<const K: usize>(a: &[f64; K], b: &[f64; K]) -> [f64; K] {
    let mut c = [0.0; K];
    for i in 0..K {
        for j in 0..K - i {
            c[i + j] += a[i] * b[j];
        }
    }
    c
}

fn padd<const K: usize>(a: &[f64; K], b: &[f64; K]) -> [f64; K] {
    core::array::from_fn(|k| a[k] + b[k])
}

fn psub<const K: usize>(a: &[f64; K], b: &[f64; K]) -> [f64; K] {
    core::array::from_fn(|k| a[k] - b[k])
}

fn pabs<const K: usize>(a: &[f64; K]) -> [f64; K] {
    a.map(f64::abs)
}

/// `sum_k t(k) N^k` with `N = x - x_0` and powers of N by repeated plain products; also
/// the same sum over absolute values (the scale the rounding errors are relative to).
fn taylor<const K: usize>(x: &[f64; K], t: impl Fn(usize) -> f64) -> ([f64; K], [f64; K]) {
    let mut n = *x;
    n[0] = 0.0;
    let na = pabs(&n);
    let mut p = [0.0; K];
    p[0] = 1.0;
    let mut pa = p;
    let mut sum = [0.0; K];
    let mut abs = [0.0; K];
    for k in 0..K {
        let tk = t(k);
        if tk != 0.0 {
            for i in 0..K {
                sum[i] += tk * p[i];
                abs[i] += tk.abs() * pa[i];
            }
        }
        p = pmul(&p, &n);
        pa = pmul(&pa, &na);
    }
    (sum, abs)
}

/// Generalized binomial coefficient `binom(alpha, k)`.
fn binom(alpha: f64, k: usize) -> f64 {
    (0..k).fold(1.0, |b, j| b * (alpha - j as f64) / (j + 1) as f64)
}

fn factorial(k: usize) -> f64 {
    (1..=k).fold(1.0, |f, j| f * j as f64)
}

/// The Taylor coefficients `f^(k)(a) / k!` of each one-argument function, from the
/// textbook derivative formulas.
#[derive(Clone, Copy, Debug)]
enum F {
    Recip,
    Sqrt,
    Sin,
    Cos,
    Exp,
    Ln,
    Atan,
    Powi(i32),
}

impl F {
    fn coefficient(self, a: f64, k: usize) -> f64 {
        let kf = k as f64;
        match self {
            F::Recip => (-1.0f64).powi(k as i32) * a.powi(-(k as i32) - 1),
            F::Sqrt => binom(0.5, k) * a.powf(0.5 - kf),
            F::Sin => (a + kf * FRAC_PI_2).sin() / factorial(k),
            F::Cos => (a + kf * FRAC_PI_2).cos() / factorial(k),
            F::Exp => a.exp() / factorial(k),
            F::Ln if k == 0 => a.ln(),
            F::Ln => (-1.0f64).powi(k as i32 + 1) / (kf * a.powi(k as i32)),
            F::Atan if k == 0 => a.atan(),
            // atan^(k)(a) = (-1)^(k-1) (k-1)! Im((a - i)^-k), a - i = r e^(i psi).
            F::Atan => {
                let r = (1.0 + a * a).sqrt();
                let psi = (-1.0f64).atan2(a);
                (-1.0f64).powi(k as i32) * r.powi(-(k as i32)) * (kf * psi).sin() / kf
            }
            F::Powi(n) => {
                let b = binom(n as f64, k);
                if b == 0.0 {
                    0.0
                } else {
                    b * a.powi(n - k as i32)
                }
            }
        }
    }

    /// Coefficients of the derivative `f'`: `f'^(k)(a) / k! = (k + 1) t_{k+1}`.
    fn derivative_coefficient(self, a: f64, k: usize) -> f64 {
        (k + 1) as f64 * self.coefficient(a, k + 1)
    }

    fn md<const K: usize>(self, x: &Multidual<f64, K>) -> Multidual<f64, K> {
        match self {
            F::Recip => x.recip(),
            F::Sqrt => x.sqrt(),
            F::Sin => x.sin(),
            F::Cos => x.cos(),
            F::Exp => x.exp(),
            F::Ln => x.ln(),
            F::Atan => x.atan(),
            F::Powi(n) => x.powi(n),
        }
    }

    fn hmd<const K: usize>(self, x: &Hmd<f64, K>) -> Hmd<f64, K> {
        match self {
            F::Recip => x.recip(),
            F::Sqrt => x.sqrt(),
            F::Sin => x.sin(),
            F::Cos => x.cos(),
            F::Exp => x.exp(),
            F::Ln => x.ln(),
            F::Atan => x.atan(),
            F::Powi(n) => x.powi(n),
        }
    }

    fn f64(self, x: f64) -> f64 {
        match self {
            F::Recip => 1.0 / x,
            F::Sqrt => x.sqrt(),
            F::Sin => x.sin(),
            F::Cos => x.cos(),
            F::Exp => x.exp(),
            F::Ln => x.ln(),
            F::Atan => x.atan(),
            F::Powi(n) => x.powi(n),
        }
    }

    /// A real part in the function's domain (away from its singularities).
    fn real_part(self, rng: &mut Rng) -> f64 {
        let sign = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
        match self {
            F::Sqrt | F::Ln => rng.uniform(0.5, 2.0),
            F::Recip | F::Powi(_) => sign * rng.uniform(0.5, 2.0),
            _ => rng.uniform(-3.0, 3.0),
        }
    }
}

const ALL: [F; 12] = [
    F::Recip,
    F::Sqrt,
    F::Sin,
    F::Cos,
    F::Exp,
    F::Ln,
    F::Atan,
    F::Powi(0),
    F::Powi(1),
    F::Powi(3),
    F::Powi(7),
    F::Powi(-2),
];

/// `|got - want| <= tol * scale` entry by entry (`scale` at least `floor`).
fn close<const K: usize>(got: &[f64; K], want: &[f64; K], scale: &[f64; K], tol: f64, what: &str) {
    for k in 0..K {
        let s = scale[k].max(1e-300);
        let e = (got[k] - want[k]).abs();
        assert!(
            e <= tol * s,
            "{what}: coefficient {k}: got {} want {} (error {e:e}, scale {s:e})\n got {got:?}\nwant {want:?}",
            got[k],
            want[k]
        );
    }
}

/// Random coefficients in [-1, 1], the real part in `real` (lo, hi).
fn random_series<const K: usize>(rng: &mut Rng, real: (f64, f64)) -> [f64; K] {
    let mut c: [f64; K] = core::array::from_fn(|_| rng.uniform(-1.0, 1.0));
    c[0] = rng.uniform(real.0, real.1);
    c
}

// ---------------------------------------------------------------------------------------
// (a) and (c): the plain Taylor formula, per order.

fn taylor_checks<const K: usize>(cases: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    const TOL: f64 = 1e-12;
    for case in 0..cases {
        for f in ALL {
            let a0 = f.real_part(&mut rng);
            let x = random_series::<K>(&mut rng, (a0, a0));
            let b = random_series::<K>(&mut rng, (-1.0, 1.0));
            let what = format!("K = {K}, case {case}, {f:?}, x = {x:?}");
            // (a) multidual: the recurrence against the plain Taylor formula.
            let (want, scale) = taylor(&x, |k| f.coefficient(a0, k));
            let got = f.md(&Multidual::from_coefficients(x)).c;
            close(&got, &want, &scale, TOL, &what);
            // (c) HMD: f(A + eps0 B) = f(A) + eps0 B f'(A), f'(A) by its own Taylor formula.
            let (fp, fp_scale) = taylor(&x, |k| f.derivative_coefficient(a0, k));
            let want_du = pmul(&b, &fp);
            let scale_du = pmul(&pabs(&b), &fp_scale);
            let h = f.hmd(&Hmd::from_coefficients(x, b));
            close(&h.re.c, &want, &scale, TOL, &format!("{what} (HMD re)"));
            close(
                &h.du.c,
                &want_du,
                &scale_du,
                TOL,
                &format!("{what} (HMD du)"),
            );
        }

        // Product and quotient: the plain product, and x / y = x * recip(y) with the
        // reciprocal by its Taylor formula.
        let x = random_series::<K>(&mut rng, (-2.0, 2.0));
        let y = {
            let r = F::Recip.real_part(&mut rng);
            random_series::<K>(&mut rng, (r, r))
        };
        let (bx, by) = (
            random_series::<K>(&mut rng, (-1.0, 1.0)),
            random_series::<K>(&mut rng, (-1.0, 1.0)),
        );
        let (mx, my) = (
            Multidual::from_coefficients(x),
            Multidual::from_coefficients(y),
        );
        let what = format!("K = {K}, case {case}, x = {x:?}, y = {y:?}");
        let prod_scale = pmul(&pabs(&x), &pabs(&y));
        close(
            &(mx * my).c,
            &pmul(&x, &y),
            &prod_scale,
            TOL,
            &format!("{what} mul"),
        );
        let (ry, ry_scale) = taylor(&y, |k| F::Recip.coefficient(y[0], k));
        let q = pmul(&x, &ry);
        let q_scale = pmul(&pabs(&x), &ry_scale);
        close(&(mx / my).c, &q, &q_scale, TOL, &format!("{what} div"));
        close(&my.recip().c, &ry, &ry_scale, TOL, &format!("{what} recip"));
        // HMD product and quotient: (A1 + eps0 B1)(A2 + eps0 B2) = A1 A2 + eps0 (A1 B2 + B1 A2),
        // (A + eps0 B) / (C + eps0 D) = A / C + eps0 (B C - A D) / C^2.
        let (hx, hy) = (Hmd::from_coefficients(x, bx), Hmd::from_coefficients(y, by));
        let p = hx * hy;
        close(
            &p.re.c,
            &pmul(&x, &y),
            &prod_scale,
            TOL,
            &format!("{what} HMD mul re"),
        );
        let pdu = padd(&pmul(&x, &by), &pmul(&bx, &y));
        let pdu_scale = padd(&pmul(&pabs(&x), &pabs(&by)), &pmul(&pabs(&bx), &pabs(&y)));
        close(
            &p.du.c,
            &pdu,
            &pdu_scale,
            TOL,
            &format!("{what} HMD mul du"),
        );
        let d = hx / hy;
        close(&d.re.c, &q, &q_scale, TOL, &format!("{what} HMD div re"));
        let ry2 = pmul(&ry, &ry);
        let ry2_scale = pmul(&ry_scale, &ry_scale);
        let ddu = pmul(&psub(&pmul(&bx, &y), &pmul(&x, &by)), &ry2);
        let ddu_scale = pmul(&pdu_scale, &ry2_scale);
        close(
            &d.du.c,
            &ddu,
            &ddu_scale,
            TOL,
            &format!("{what} HMD div du"),
        );

        // atan2 (a two-argument function): the rotation identity of DESIGN.md,
        // atan2(y, x) = theta0 + atan((x0 y - y0 x) / (x0 x + y0 y)), with atan and the
        // reciprocal by their Taylor formulas; and sin(theta) x = cos(theta) y.
        let x = random_series::<K>(&mut rng, (-2.0, 2.0));
        let y = random_series::<K>(&mut rng, (-2.0, 2.0));
        let (x0, y0) = (x[0], y[0]);
        if x0.hypot(y0) < 0.3 {
            continue;
        }
        let num: [f64; K] = core::array::from_fn(|k| x0 * y[k] - y0 * x[k]);
        let den: [f64; K] = core::array::from_fn(|k| x0 * x[k] + y0 * y[k]);
        let (rden, rden_scale) = taylor(&den, |k| F::Recip.coefficient(den[0], k));
        let ratio = pmul(&num, &rden);
        let ratio_scale = pmul(&pabs(&num), &rden_scale);
        let (at, at_scale) = taylor(&ratio, |k| F::Atan.coefficient(ratio[0], k));
        let mut want = at;
        want[0] += y0.atan2(x0) - ratio[0].atan();
        let mut scale = at_scale;
        scale[0] = scale[0].max(want[0].abs());
        for k in 0..K {
            scale[k] = scale[k].max(ratio_scale[k]);
        }
        let (mx, my) = (
            Multidual::from_coefficients(x),
            Multidual::from_coefficients(y),
        );
        let th = my.atan2(&mx);
        let what = format!("K = {K}, case {case}, atan2 y = {y:?}, x = {x:?}");
        close(&th.c, &want, &scale, TOL, &what);
        let (s, s_scale) = taylor(&th.c, |k| F::Sin.coefficient(th.c[0], k));
        let (c, c_scale) = taylor(&th.c, |k| F::Cos.coefficient(th.c[0], k));
        let resid = psub(&pmul(&s, &x), &pmul(&c, &y));
        let resid_scale = padd(&pmul(&s_scale, &pabs(&x)), &pmul(&c_scale, &pabs(&y)));
        close(
            &resid,
            &[0.0; K],
            &resid_scale,
            TOL,
            &format!("{what} sin x = cos y"),
        );
        // HMD atan2: the dual part is the differential (x dy - y dx) / (x^2 + y^2).
        let (bx, by) = (
            random_series::<K>(&mut rng, (-1.0, 1.0)),
            random_series::<K>(&mut rng, (-1.0, 1.0)),
        );
        let h = Hmd::from_coefficients(y, by).atan2(&Hmd::from_coefficients(x, bx));
        close(&h.re.c, &th.c, &scale, TOL, &format!("{what} HMD re"));
        let r2 = padd(&pmul(&x, &x), &pmul(&y, &y));
        let (rr2, rr2_scale) = taylor(&r2, |k| F::Recip.coefficient(r2[0], k));
        let du = pmul(&psub(&pmul(&x, &by), &pmul(&y, &bx)), &rr2);
        let du_scale = pmul(
            &padd(&pmul(&pabs(&x), &pabs(&by)), &pmul(&pabs(&y), &pabs(&bx))),
            &rr2_scale,
        );
        close(&h.du.c, &du, &du_scale, TOL, &format!("{what} HMD du"));
        // sin_cos is sin and cos together.
        let (s, c) = mx.sin_cos();
        assert_eq!((s, c), (mx.sin(), mx.cos()), "{what}: sin_cos");
    }
}

macro_rules! taylor_tests {
    ($($name:ident: $k:literal, $cases:expr;)*) => {$(
        #[test]
        fn $name() {
            taylor_checks::<$k>($cases, 0xF00D + $k);
        }
    )*};
}

taylor_tests! {
    taylor_order_0: 1, 50;
    taylor_order_1: 2, 50;
    taylor_order_2: 3, 50;
    taylor_order_3: 4, 50;
    taylor_order_5: 6, 40;
    taylor_order_8: 9, 40;
}

#[test]
fn powi_extreme_exponents_do_not_panic() {
    let x = Hmd::<f64, 3>::from_coefficients([2.0, 0.5, 0.1], [0.3, 0.0, 0.2]);
    for n in [i32::MIN, i32::MIN + 1, i32::MAX] {
        let p = x.powi(n);
        // 2^(+-2^31) is out of f64 range: 0 or infinite, but computed without a panic.
        assert!(p.re.c[0] == 0.0 || p.re.c[0].is_infinite(), "{n}: {p:?}");
    }
    let p = x.powi(-1);
    let r = x.recip();
    for k in 0..3 {
        assert!((p.re.c[k] - r.re.c[k]).abs() < 1e-15 && (p.du.c[k] - r.du.c[k]).abs() < 1e-15);
    }
}

#[test]
fn powi_at_zero_real_part() {
    // x = eps + 2 eps^2: x^3 = eps^3 + 6 eps^4 + 12 eps^5 + 8 eps^6 (truncated at K = 6).
    let x = Multidual::<f64, 6>::from_coefficients([0.0, 1.0, 2.0, 0.0, 0.0, 0.0]);
    assert_eq!(x.powi(3).c, [0.0, 0.0, 0.0, 1.0, 6.0, 12.0]);
    assert_eq!(x.powi(0).c, Multidual::<f64, 6>::one().c);
    let h = Hmd::new(x, Multidual::one()).powi(2); // (x + eps0)^2 = x^2 + 2 eps0 x
    assert_eq!(h.re.c, [0.0, 0.0, 1.0, 4.0, 4.0, 0.0]);
    assert_eq!(h.du.c, [0.0, 2.0, 4.0, 0.0, 0.0, 0.0]);
}

// ---------------------------------------------------------------------------------------
// (b) finite differences of f64 code along a smooth curve.

/// Derivatives 1..=3 of `g` at `t0` by central differences with one Richardson step.
fn fd_derivatives(g: impl Fn(f64) -> f64, t0: f64) -> [f64; 3] {
    let d1 = |h: f64| (g(t0 + h) - g(t0 - h)) / (2.0 * h);
    let d2 = |h: f64| (g(t0 + h) - 2.0 * g(t0) + g(t0 - h)) / (h * h);
    let d3 = |h: f64| {
        (g(t0 + 2.0 * h) - 2.0 * g(t0 + h) + 2.0 * g(t0 - h) - g(t0 - 2.0 * h)) / (2.0 * h * h * h)
    };
    let rich = |d: &dyn Fn(f64) -> f64, h: f64| (4.0 * d(h / 2.0) - d(h)) / 3.0;
    [rich(&d1, 2e-3), rich(&d2, 1e-2), rich(&d3, 1e-2)]
}

/// A quartic curve through `c[0]` with Taylor coefficients `c` at `t0`, as f64 code.
fn curve(c: [f64; 5], t0: f64) -> impl Fn(f64) -> f64 {
    move |t| {
        let s = t - t0;
        c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * c[4])))
    }
}

/// Exact derivatives 1..=3 against finite differences, relative to the largest derivative.
fn fd_close(got: &[f64; 4], fd: [f64; 3], what: &str) {
    let s = got.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (k, tol) in [(1, 1e-8), (2, 1e-7), (3, 1e-6)] {
        let e = (got[k] - fd[k - 1]).abs();
        assert!(
            e <= tol * s,
            "{what}: derivative {k}: exact {} vs finite difference {} (error {e:e})",
            got[k],
            fd[k - 1]
        );
    }
}

#[test]
fn finite_differences() {
    let mut rng = Rng::new(0xFD);
    let t0 = 0.3;
    for case in 0..20 {
        for f in ALL {
            let a0 = f.real_part(&mut rng);
            let mut c: [f64; 5] = core::array::from_fn(|_| rng.uniform(-0.5, 0.5));
            c[0] = a0;
            let x = Multidual::<f64, 4>::from_coefficients([c[0], c[1], c[2], c[3]]);
            let p = curve(c, t0);
            let fd = fd_derivatives(|t| f.f64(p(t)), t0);
            let what = format!("case {case}, {f:?}, x = {c:?}");
            fd_close(&f.md(&x).derivatives(), fd, &what);
            let h = f.hmd(&Hmd::new(x, Multidual::zero()));
            fd_close(&h.re.derivatives(), fd, &format!("{what} (HMD)"));
        }
        // Two-argument functions: mul, div, atan2 (also at x0 < 0 and near x0 = 0).
        let mut cx: [f64; 5] = core::array::from_fn(|_| rng.uniform(-0.5, 0.5));
        let mut cy: [f64; 5] = core::array::from_fn(|_| rng.uniform(-0.5, 0.5));
        cx[0] = rng.uniform(-2.0, 2.0);
        cy[0] = F::Recip.real_part(&mut rng);
        let (px, py) = (curve(cx, t0), curve(cy, t0));
        let mx = Multidual::<f64, 4>::from_coefficients([cx[0], cx[1], cx[2], cx[3]]);
        let my = Multidual::<f64, 4>::from_coefficients([cy[0], cy[1], cy[2], cy[3]]);
        let what = format!("case {case}, x = {cx:?}, y = {cy:?}");
        fd_close(
            &(mx * my).derivatives(),
            fd_derivatives(|t| px(t) * py(t), t0),
            &what,
        );
        fd_close(
            &(mx / my).derivatives(),
            fd_derivatives(|t| px(t) / py(t), t0),
            &what,
        );
        fd_close(
            &my.atan2(&mx).derivatives(),
            fd_derivatives(|t| py(t).atan2(px(t)), t0),
            &what,
        );
    }
}

// ---------------------------------------------------------------------------------------
// f32: the same code over the other scalar of the trait.

#[test]
fn f32_smoke() {
    let x64 = Hmd::<f64, 4>::from_coefficients([0.7, 0.3, -0.2, 0.1], [0.5, -0.4, 0.3, 0.2]);
    let y64 = Hmd::<f64, 4>::from_coefficients([-1.1, 0.2, 0.4, -0.3], [0.1, 0.2, -0.3, 0.4]);
    let to32 = |h: Hmd<f64, 4>| {
        Hmd::<f32, 4>::from_coefficients(h.re.c.map(|v| v as f32), h.du.c.map(|v| v as f32))
    };
    let (x32, y32) = (to32(x64), to32(y64));
    let pairs: [(Hmd<f32, 4>, Hmd<f64, 4>, &str); 12] = [
        (x32 * y32, x64 * y64, "mul"),
        (x32 / y32, x64 / y64, "div"),
        (x32.recip(), x64.recip(), "recip"),
        (x32.sqrt(), x64.sqrt(), "sqrt"),
        (x32.sin(), x64.sin(), "sin"),
        (x32.cos(), x64.cos(), "cos"),
        (x32.atan(), x64.atan(), "atan"),
        (y32.atan2(&x32), y64.atan2(&x64), "atan2"),
        (x32.exp(), x64.exp(), "exp"),
        (x32.ln(), x64.ln(), "ln"),
        (y32.powi(3), y64.powi(3), "powi"),
        (
            x32 + y32 - x32 * 2.0f32,
            x64 + y64 - x64 * 2.0,
            "add/sub/scale",
        ),
    ];
    for (a, b, what) in pairs {
        for (u, v) in
            a.re.c
                .iter()
                .chain(&a.du.c)
                .zip(b.re.c.iter().chain(&b.du.c))
        {
            assert!(
                (f64::from(*u) - v).abs() <= 1e-5 * v.abs().max(1.0),
                "f32 {what}: {a:?} vs f64 {b:?}"
            );
        }
    }
    assert!(!format!("{}", x32.sin()).is_empty());
}
