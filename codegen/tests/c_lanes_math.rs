//! The C batch lanes' own vector `sin`, `cos` and `atan2` against the C library (glibc):
//! the largest error in ulps over random arguments (|x| < 20, |x| < 5e-4, |x| < 1e6 for
//! sin and cos; quotients over 600 decades for atan2), and the special values (signed
//! zeros, infinities, NaN, subnormals) equal to the library's. The vector `sqrt` of every
//! width this CPU runs (one instruction on x86) equals the library's bit for bit.

mod common;
use common::*;
use hmd_codegen::{c_header, Axes};
use std::process::Command;

const PROGRAM: &str = r#"
#define K_IMPLEMENTATION
#include "k.h"
#include <stdio.h>
#include <string.h>
static double ulps(double a, double b) {
    long long ia, ib;
    double d;
    if (a == b || (a != a && b != b)) return 0;
    if (a != a || b != b) return 1e30;
    memcpy(&ia, &a, 8); memcpy(&ib, &b, 8);
    if (ia < 0) ia = (long long)0x8000000000000000ULL - ia;
    if (ib < 0) ib = (long long)0x8000000000000000ULL - ib;
    d = (double)(ia - ib);
    return d < 0 ? -d : d;
}
static unsigned long long s = 88172645463325252ULL;
static double rnd(void) { s ^= s << 13; s ^= s >> 7; s ^= s << 17; return (double)(s >> 11) * (1.0 / 9007199254740992.0); }
static int same_zero(double a, double b) { return a != 0 || b != 0 || signbit(a) == signbit(b); }
/* Lanes whose vector sqrt differs from the library's (bits; any NaN for a NaN). */
static int sqrt_bad(const double *x, const double *r, int n) {
    int l, bad = 0;
    for (l = 0; l < n; l++) {
        double w = sqrt(x[l]);
        if (!((w != w && r[l] != r[l]) || memcmp(&w, &r[l], 8) == 0)) {
            printf("sqrt(%a) = %a, libm %a\n", x[l], r[l], w);
            bad = 1;
        }
    }
    return bad;
}
#if K_LANES_X86
static K_TARGET_V4 int sqrt8(const double *x) {
    K8_v v, r;
    memcpy(&v, x, sizeof v);
    K8_vsqrt(&r, &v);
    return sqrt_bad(x, (const double *)&r, 8);
}
static K_TARGET_V3 int sqrt4(const double *x) {
    K4_v v, r;
    memcpy(&v, x, sizeof v);
    K4_vsqrt(&r, &v);
    return sqrt_bad(x, (const double *)&r, 4);
}
#endif
static int sqrt_all(const double *x) {
    int bad = 0;
    K2_v v, r;
    memcpy(&v, x, sizeof v);
    K2_vsqrt(&r, &v);
    bad |= sqrt_bad(x, (const double *)&r, 2);
#if K_LANES_X86
    if (K_CPU_V4) bad |= sqrt8(x);
    if (K_CPU_V3) bad |= sqrt4(x);
#endif
    return bad;
}
int main(void) {
    double ws = 0, wc = 0, wa = 0;
    int i, j, l, bad = 0;
    const double sp[] = {0.0, -0.0, 1.0, -1.0, 0.5, HUGE_VAL, -HUGE_VAL, NAN, 1e-310, -1e-310, 1e300};
    const int ns = (int)(sizeof sp / sizeof sp[0]);
    for (i = 0; i < 1000000; i++) {
        K2_v x, sv, cv, y, xx, av;
        for (l = 0; l < 2; l++) {
            double r = rnd() - 0.5, a = rnd() - 0.5, b = rnd() - 0.5;
            x[l] = i % 3 == 0 ? r * 2e6 : i % 3 == 1 ? r * 1e-3 : r * 40;
            y[l] = i % 5 == 0 ? a * 1e-300 : i % 5 == 1 ? a * 1e300 : a;
            xx[l] = i % 5 == 2 ? b * 1e-5 : b;
        }
        K2_vsincos(&sv, &cv, &x);
        K2_vatan2(&av, &y, &xx);
        if (i % 100 == 0) {
            double q[8];
            for (l = 0; l < 8; l++) q[l] = (rnd() - 0.25) * (l % 2 ? 1e300 : l % 3 ? 1e-300 : 10.0);
            bad |= sqrt_all(q);
        }
        for (l = 0; l < 2; l++) {
            double u = ulps(sv[l], sin(x[l]));
            ws = u > ws ? u : ws;
            u = ulps(cv[l], cos(x[l]));
            wc = u > wc ? u : wc;
            u = ulps(av[l], atan2(y[l], xx[l]));
            wa = u > wa ? u : wa;
        }
    }
    for (i = 0; i + 8 <= ns + 8; i++) {
        double q[8];
        for (l = 0; l < 8; l++) q[l] = sp[(i + l) % ns];
        bad |= sqrt_all(q);
    }
    for (i = 0; i < ns; i++) {
        K2_v x = {sp[i], sp[i]}, sv, cv;
        K2_vsincos(&sv, &cv, &x);
        if (ulps(sv[0], sin(sp[i])) > 2 || ulps(cv[0], cos(sp[i])) > 2 || !same_zero(sv[0], sin(sp[i]))) {
            printf("sincos(%a) = %a %a, libm %a %a\n", sp[i], sv[0], cv[0], sin(sp[i]), cos(sp[i]));
            bad = 1;
        }
        for (j = 0; j < ns; j++) {
            K2_v y = {sp[i], sp[i]}, xx = {sp[j], sp[j]}, a;
            double r = atan2(sp[i], sp[j]);
            K2_vatan2(&a, &y, &xx);
            if (ulps(a[0], r) > 2 || !same_zero(a[0], r)) {
                printf("atan2(%a, %a) = %a, libm %a\n", sp[i], sp[j], a[0], r);
                bad = 1;
            }
        }
    }
    printf("ULPS %g %g %g\n", ws, wc, wa);
    printf("%s\n", bad ? "BAD" : "OK");
    return bad;
}
"#;

#[test]
fn vector_sin_cos_atan2_are_within_two_ulps_of_the_c_library_and_sqrt_equal() {
    let dir = std::env::temp_dir().join(format!("hmd-lanes-math-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let header = c_header(&spec(0, Axes::Constant(paper_lines())), "k").unwrap();
    std::fs::write(dir.join("k.h"), header).unwrap();
    std::fs::write(dir.join("m.c"), PROGRAM).unwrap();
    let exe = dir.join("m");
    let out = Command::new("gcc")
        .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(&dir)
        .arg(dir.join("m.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .expect("gcc runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(&exe).output().expect("the program runs");
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}");
    assert!(text.ends_with("OK\n"), "{text}");
    let ulps: Vec<f64> = text
        .lines()
        .find_map(|l| l.strip_prefix("ULPS "))
        .expect("the ulp line")
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    for (what, u) in ["sin", "cos", "atan2"].iter().zip(&ulps) {
        assert!(*u <= 2.0, "{what}: {u} ulps");
    }
    std::fs::remove_dir_all(&dir).ok();
}
