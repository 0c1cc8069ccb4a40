//! Kernels generated at build time (C through FFI, Rust by include!) equal the runtime's
//! generic `Chain3C::<f64>::inverse_kernel` and `forward_tensor`.

use codegen_build_test::*;
use hmd_runtime::{Chain3C, DualTensor, Hmd, Line};

use hmd_test_kit::Rng;

fn paper_lines() -> [Line<f64>; 3] {
    let p = hmd_test_kit::paper::example();
    core::array::from_fn(|i| Line::new(p.directions[i], p.moments[i]).unwrap())
}

fn paper_target() -> Vec<f64> {
    hmd_test_kit::paper::example().target_flat()
}

fn random_lines(rng: &mut Rng) -> [Line<f64>; 3] {
    loop {
        let lines: [Line<f64>; 3] = core::array::from_fn(|_| {
            let d = [0; 3].map(|_| rng.uniform(-1.5, 1.5));
            let p = [0; 3].map(|_| rng.uniform(-1.5, 1.5));
            Line::through_point(d, p)
                .unwrap_or_else(|_| Line::new([0.0, 0.0, 1.0], [0.0; 3]).unwrap())
        });
        if Chain3C::new(lines).is_ok() {
            return lines;
        }
    }
}

fn axes_flat(lines: &[Line<f64>; 3]) -> [f64; 18] {
    let mut a = [0.0; 18];
    for (i, l) in lines.iter().enumerate() {
        a[6 * i..6 * i + 3].copy_from_slice(&l.direction());
        a[6 * i + 3..6 * i + 6].copy_from_slice(&l.moment());
    }
    a
}

fn close(what: &str, got: &[f64], want: &[f64], k: usize) {
    assert_eq!(got.len(), want.len());
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        let _ = k;
        let diff = (g - w).abs();
        let scale = 1.0f64.max(g.abs()).max(w.abs());
        assert!(
            diff <= 1e-13 * scale || g == w,
            "{what}[{i}]: got {g:e}, want {w:e}"
        );
    }
}

/// Runtime reference for K coefficients: (fk target, ik joints, status).
fn reference<const K: usize>(
    lines: &[Line<f64>; 3],
    joints: &[f64],
    target: &[f64],
) -> (Vec<f64>, Vec<f64>, [u32; 2]) {
    let chain = Chain3C::new(*lines).unwrap();
    let h = |f: &[f64]| {
        let mut re = [0.0; K];
        let mut du = [0.0; K];
        re.copy_from_slice(&f[..K]);
        du.copy_from_slice(&f[K..2 * K]);
        Hmd::<f64, K>::from_coefficients(re, du)
    };
    let j = [0, 1, 2].map(|i| h(&joints[i * 2 * K..]));
    let mut fk = vec![0.0; 18 * K];
    chain.forward_tensor(&j).to_flat(&mut fk).unwrap();
    let (sol, status) = chain.inverse_kernel(&DualTensor::<f64, K>::from_flat(target).unwrap());
    let mut ik = Vec::new();
    for b in &sol {
        for x in b {
            ik.extend_from_slice(&x.re.c);
            ik.extend_from_slice(&x.du.c);
        }
    }
    (fk, ik, status)
}

macro_rules! check_rust {
    ($($m:ident, $k:literal, $runtime:tt);* $(;)?) => {$({
        const K: usize = $k;
        let mut rng = Rng::new(0x5eed_0000 + K as u64 * 2 + $runtime as u64);
        let paper = paper_lines();
        let mut chains = vec![paper];
        if $runtime {
            chains.push(random_lines(&mut rng));
        }
        for lines in chains {
            let mut targets: Vec<[f64; 18 * K]> = Vec::new();
            if K <= 4 {
                let full = paper_target();
                let t: Vec<f64> = full.chunks(4).flat_map(|p| p[..K].to_vec()).collect();
                targets.push(t.try_into().unwrap());
            }
            for _ in 0..3 {
                let joints: Vec<f64> = (0..6 * K).map(|_| rng.uniform(-1.5, 1.5)).collect();
                let (fk, _, _) = reference::<K>(&lines, &joints, &[0.0; 18 * K]);
                targets.push(fk.try_into().unwrap());
            }
            for target in &targets {
                let joints: [f64; 6 * K] = core::array::from_fn(|_| rng.uniform(-1.5, 1.5));
                let (fk_want, ik_want, status_want) = reference::<K>(&lines, &joints, target);
                let mut fk = [0.0; 18 * K];
                let mut ik = [0.0; 12 * K];
                let mut status = [0u32; 2];
                rust_call!($m, $runtime, lines, joints, fk, target, ik, status);
                let what = concat!("Rust ", stringify!($m));
                close(&format!("{what} fk"), &fk, &fk_want, 0);
                close(&format!("{what} ik"), &ik, &ik_want, K);
                assert_eq!(status, status_want, "{what} status");
            }
        }
    })*};
}

macro_rules! rust_call {
    ($m:ident, true, $lines:expr, $j:expr, $fk:expr, $t:expr, $ik:expr, $s:expr) => {{
        let axes = axes_flat(&$lines);
        $m::fk_flat(&axes, &$j, &mut $fk);
        $m::ik_flat(&axes, $t, &mut $ik, &mut $s);
    }};
    ($m:ident, false, $lines:expr, $j:expr, $fk:expr, $t:expr, $ik:expr, $s:expr) => {{
        $m::fk_flat(&$j, &mut $fk);
        $m::ik_flat($t, &mut $ik, &mut $s);
    }};
}

#[test]
fn generated_rust_matches_runtime_orders_0_to_6() {
    check_rust!(
        o0c, 1, false; o0r, 1, true; o1c, 2, false; o1r, 2, true;
        o2c, 3, false; o2r, 3, true; o3c, 4, false; o3r, 4, true;
        o4c, 5, false; o4r, 5, true; o5c, 6, false; o5r, 6, true;
        o6c, 7, false; o6r, 7, true;
    );
}

#[test]
fn build_time_c_header_through_ffi_matches_runtime() {
    let lines = paper_lines();
    // Paper arm, order 3, constant axes: the paper's own target (Fig. 1).
    let target: [f64; 72] = paper_target().try_into().unwrap();
    let mut joints = [0.0; 48];
    let mut status = [0u32; 2];
    ffi::paper3_ik(&target, &mut joints, &mut status);
    let fk_in: [f64; 24] = core::array::from_fn(|i| 0.1 * i as f64 - 1.0);
    let (fk_want, ik_want, status_want) = reference::<4>(&lines, &fk_in, &target);
    close("C paper3 ik", &joints, &ik_want, 4);
    assert_eq!(status, status_want);
    assert_eq!(
        status,
        [15, 15],
        "both branches of the paper's example are valid"
    );
    // Fig. 2: alpha2 = -1.910633236 + 4.242640687 eps^3 on the primary branch.
    assert!((joints[8] + 1.910633236).abs() < 1e-9 && (joints[11] - 4.242640687).abs() < 1e-9);
    let mut fk = [0.0; 72];
    ffi::paper3_fk(&fk_in, &mut fk);
    close("C paper3 fk", &fk, &fk_want, 0);

    // Order 2, runtime axes, a random chain: target = FK of random joints.
    let mut rng = Rng::new(77);
    for _ in 0..5 {
        let lines = random_lines(&mut rng);
        let axes = axes_flat(&lines);
        let j: [f64; 18] = core::array::from_fn(|_| rng.uniform(-1.5, 1.5));
        let mut target = [0.0; 54];
        ffi::rt2_fk(&axes, &j, &mut target);
        let (fk_want, ik_want, status_want) = reference::<3>(&lines, &j, &target);
        close("C rt2 fk", &target, &fk_want, 0);
        let mut joints = [0.0; 36];
        ffi::rt2_ik(&axes, &target, &mut joints, &mut status);
        close("C rt2 ik", &joints, &ik_want, 3);
        assert_eq!(status, status_want);
    }
}

#[test]
fn generated_rust_axis_check() {
    let lines = paper_lines();
    let mut flags = [0u32; 1];
    o2r::check_axes_flat(&axes_flat(&lines), &mut flags);
    assert_eq!(flags, [7]);
    let mut parallel = axes_flat(&lines);
    parallel.copy_within(12..18, 6); // u2 = u3
    o2r::check_axes_flat(&parallel, &mut flags);
    assert_eq!(flags[0] & 4, 0);
    assert!(Chain3C::new([lines[0], lines[2], lines[2]]).is_err());
}
