//! No heap allocation in OPW forward or inverse kinematics (raw kernel, safe inverse,
//! the running error bound's inverse, conditioning): a counting global allocator that counts only allocations made on the
//! current thread while armed.

use hmd_runtime::{Hmd, HyperState, OpwArm, OpwParameters};
use hmd_test_kit::{allocations, CountingAllocator};
use std::hint::black_box;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn check<const K: usize>() {
    let arm = OpwArm::new(
        OpwParameters {
            a1: 0.100,
            a2: -0.135,
            b: 0.0,
            c1: 0.615,
            c2: 0.705,
            c3: 0.755,
            c4: 0.085,
        },
        [0.0, 0.0, -core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0],
        [1; 6],
    )
    .unwrap();
    let joints: [Hmd<f64, K>; 6] = [0.4, -0.3, 0.9, 0.7, 1.2, -0.5].map(|a| {
        let mut j = Hmd::<f64, K>::constant(a);
        for k in 1..K {
            j.re.c[k] = 0.1 * k as f64 - 0.2;
        }
        j
    });
    let tensor = arm.forward_tensor(&joints);
    let target = HyperState::from_tensor(tensor).unwrap();
    let n = [
        (
            "forward_tensor",
            allocations(|| arm.forward_tensor(black_box(&joints))),
        ),
        ("forward", allocations(|| arm.forward(black_box(&joints)))),
        (
            "inverse_raw",
            allocations(|| arm.inverse_raw(black_box(&tensor))),
        ),
        (
            "inverse_kernel",
            allocations(|| arm.inverse_kernel(black_box(&tensor))),
        ),
        ("inverse", allocations(|| arm.inverse(black_box(&target)))),
        (
            "inverse_tracked",
            allocations(|| arm.inverse_tracked(black_box(&target))),
        ),
        (
            "inverse_tracked_raw",
            allocations(|| arm.inverse_tracked_raw(black_box(&tensor))),
        ),
        (
            "conditioning",
            allocations(|| arm.conditioning(black_box(&target))),
        ),
        (
            "error_estimates_raw",
            allocations(|| arm.error_estimates_raw(black_box(&tensor))),
        ),
    ];
    for (what, count) in n {
        assert_eq!(count, 0, "K = {K}: {what} allocated {count} times");
    }
    // The batch: nothing allocated, every item the single call's solution.
    let targets = vec![target; 5];
    let mut out = vec![hmd_runtime::OpwSolution::placeholder(); 5];
    let count = allocations(|| arm.inverse_many(black_box(&targets), &mut out).unwrap());
    assert_eq!(count, 0, "K = {K}: inverse_many allocated {count} times");
    assert!(
        out.iter().all(|o| *o == arm.inverse(&target)),
        "K = {K}: batch = single"
    );
    #[cfg(feature = "std")]
    {
        let mut par = vec![hmd_runtime::OpwSolution::placeholder(); 5];
        arm.inverse_many_par(2, &targets, &mut par).unwrap();
        assert_eq!(par, out, "K = {K}: inverse_many_par = inverse_many");
    }
    let e = arm.inverse_many(&targets, &mut out[..4]).unwrap_err();
    assert_eq!((e.buffer, e.found, e.expected), ("out", 4, 5));
    // The calls did real work: the generating configuration is among the valid branches.
    assert!(arm.inverse(&target).valid().count() >= 1);
}

#[test]
fn the_counter_counts() {
    assert!(allocations(|| vec![1u8; 64]) >= 1);
}

#[test]
fn no_allocation_in_opw_kinematics() {
    check::<1>();
    check::<2>();
    check::<4>();
    check::<9>();
}
