//! A counting global allocator shows that the generated kernels (flat and typed) and a
//! `#[kernel]` function allocate nothing.

use hmd_runtime::{DualVector, Hmd};
use hmd_test_kit::{allocations, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[hmd_macros::chain3c(
    order = 3,
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.35355339059327373, 0.0, -0.35355339059327373]),
    joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], point = [0.0, 0.0, 1.4142135623730951]),
)]
pub struct PaperArm;

#[hmd_macros::chain3c(order = 3, axes = runtime)]
pub struct Calibrated;

#[hmd_macros::kernel(order = 3)]
fn speed(v: &DualVector, gain: f64) -> (Hmd, DualVector) {
    let s = norm(v);
    (s * gain, v / s)
}

#[test]
fn the_counter_counts() {
    let n = allocations(|| {
        let v = vec![1.0f64; 16];
        std::hint::black_box(&v);
    });
    assert!(
        n >= 1,
        "the counting allocator saw {n} allocations of a Vec"
    );
}

#[test]
fn generated_kernels_do_not_allocate() {
    let h = |x: f64| Hmd::<f64, 4>::from_coefficients([x, 0.3, -0.1, 0.05], [0.2, -0.1, 0.0, 0.1]);
    let joints = [h(0.4), h(-1.1), h(0.8)];
    let lines = PaperArm::lines();
    let axes = Calibrated::axes_flat(&lines);
    let mut flat_joints = [0.0; 24];
    for (j, x) in joints.iter().enumerate() {
        flat_joints[8 * j..8 * j + 4].copy_from_slice(&x.re.c);
        flat_joints[8 * j + 4..8 * j + 8].copy_from_slice(&x.du.c);
    }
    let mut target = [0.0; 72];
    let mut out = [0.0; 48];
    let mut status = [0u32; 2];
    let n = allocations(|| {
        PaperArm::fk_flat(&flat_joints, &mut target);
        PaperArm::ik_flat(&target, &mut out, &mut status);
        Calibrated::fk_flat(&axes, &flat_joints, &mut target);
        Calibrated::ik_flat(&axes, &target, &mut out, &mut status);
        let t = PaperArm::fk(&joints);
        let solution = PaperArm::ik(&t);
        let raw = PaperArm::ik_raw(&t);
        let t2 = Calibrated::fk(&lines, &joints);
        let solution2 = Calibrated::ik(&lines, &t2);
        let v = DualVector([h(3.0), h(4.0), h(0.5)]);
        let r = speed(&v, 2.0);
        std::hint::black_box((&target, &out, &status, &solution, &raw, &solution2, &r));
    });
    assert_eq!(n, 0, "the generated kernels allocated {n} times");
    // The kernels ran: their status words are the runtime's for the same target.
    let tensor = hmd_runtime::DualTensor::<f64, 4>::from_flat(&target).unwrap();
    assert_eq!(status, PaperArm::chain().inverse_kernel(&tensor).1);
    assert!(
        status.iter().all(|s| s & 9 == 9),
        "reachable and finite: {status:?}"
    );
}

#[hmd_macros::opw(
    order = 3,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0],
    sign_corrections = [-1, 1, 1, -1, 1, -1],
)]
pub struct Kr6;

#[hmd_macros::opw(order = 3, params = runtime)]
pub struct OpwCalibrated;

#[hmd_macros::opw(order = 1, params = runtime, tracked = true)]
pub struct OpwTracked1;

#[test]
fn generated_opw_kernels_do_not_allocate() {
    let q: [Hmd<f64, 4>; 6] = [0.3, -0.5, 0.7, 0.2, 0.9, -1.1]
        .map(|a| Hmd::from_coefficients([a, 0.2, -0.05, 0.01], [0.0; 4]));
    let arm = Kr6::arm();
    let state = arm.forward(&q);
    let params = OpwCalibrated::params_flat(&arm);
    let mut flat_q = [0.0; 24];
    for (j, x) in q.iter().enumerate() {
        flat_q[4 * j..4 * j + 4].copy_from_slice(&x.re.c);
    }
    let mut target = [0.0; 72];
    let mut joints = [0.0; 192];
    let mut status = [0u32; 8];
    let mut many_j = [[0.0; 192]; 2];
    let mut many_s = [[0u32; 8]; 2];
    let mut error = [0.0; 8];
    let mut many_e = [[0.0; 8]; 2];
    let n = allocations(|| {
        Kr6::fk_flat(&flat_q, &mut target);
        Kr6::ik_flat(&target, &mut joints, &mut status);
        OpwCalibrated::ik_flat(&params, &target, &mut joints, &mut status);
        let targets = [target; 2];
        Kr6::ik_many(&targets, &mut many_j, &mut many_s).unwrap();
        OpwCalibrated::ik_many(&params, &targets, &mut many_j, &mut many_s).unwrap();
        Kr6::ik_error_flat(&target, &mut error);
        Kr6::ik_error_many(&targets, &mut many_e).unwrap();
        OpwCalibrated::ik_error_many(&params, &targets, &mut many_e).unwrap();
        let t = Kr6::fk(&q);
        let raw = Kr6::ik_raw(&t);
        let solution = Kr6::ik(&state);
        let solution2 = OpwCalibrated::ik(&arm, &state);
        std::hint::black_box((
            &target, &joints, &status, &raw, &solution, &solution2, &many_j, &error, &many_e,
        ));
    });
    assert_eq!(n, 0, "the generated OPW kernels allocated {n} times");
    // They ran: the status words are the runtime's for the same target.
    let tensor = hmd_runtime::DualTensor::<f64, 4>::from_flat(&target).unwrap();
    assert_eq!(status, arm.inverse_kernel(&tensor).1);
    assert_eq!(
        status[0], 15,
        "the generating configuration is valid: {status:?}"
    );
    assert!(error[0] <= 1e-9 && many_e[1][0] <= 1e-9, "{error:?}");

    // The running-bound kernel (`tracked = true`), order 1.
    let q1: [Hmd<f64, 2>; 6] = q.map(|j| Hmd::from_coefficients([j.re.c[0], j.re.c[1]], [0.0; 2]));
    let state = arm.forward(&q1);
    let mut target = [0.0; 36];
    state.tensor().to_flat(&mut target).unwrap();
    let targets = [target; 3];
    let mut joints = [0.0; 96];
    let mut many_j = [[0.0; 96]; 3];
    let mut many_s = [[0u32; 8]; 3];
    let mut many_e = [[0.0; 8]; 3];
    let n = allocations(|| {
        OpwTracked1::ik_tracked_flat(&params, &target, &mut joints, &mut status, &mut error);
        OpwTracked1::ik_tracked_many(&params, &targets, &mut many_j, &mut many_s, &mut many_e)
            .unwrap();
        let solution = OpwTracked1::ik_tracked(&arm, &state);
        std::hint::black_box((&joints, &status, &error, &many_j, &solution));
    });
    assert_eq!(n, 0, "the generated OPW ik_tracked allocated {n} times");
    let (raw, bounds) = arm.inverse_tracked_raw(state.tensor());
    assert_eq!(status, raw.status_bits());
    assert_eq!(many_s[2], status);
    assert!(
        status[0] == 15 && error[0] <= 1e-9 && bounds[0] <= 1e-9,
        "{status:?} {error:?}"
    );
}
