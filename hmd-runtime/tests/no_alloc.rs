//! No heap allocation in forward or inverse kinematics: a counting global allocator that
//! counts only allocations made on the current thread between start and stop markers.

use hmd_runtime::{Chain3C, Hmd, HyperState, Status};
use hmd_test_kit::{allocations, CountingAllocator};
use std::hint::black_box;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

mod common;

fn chain() -> Chain3C<f64> {
    common::paper_chain()
}

fn check<const K: usize>() {
    let chain = chain();
    let joints: [Hmd<f64, K>; 3] = [0.4, -1.1, 2.0].map(|a| {
        let mut j = Hmd::<f64, K>::from_dual(a, 0.3 * a);
        for k in 1..K {
            j.re.c[k] = 0.1 * k as f64;
            j.du.c[k] = -0.05 * k as f64;
        }
        j
    });
    let tensor = chain.forward_tensor(&joints);
    let target = HyperState::from_tensor(tensor).unwrap();
    let n = [
        (
            "forward_tensor",
            allocations(|| chain.forward_tensor(black_box(&joints))),
        ),
        ("forward", allocations(|| chain.forward(black_box(&joints)))),
        (
            "inverse_raw",
            allocations(|| chain.inverse_raw(black_box(&tensor))),
        ),
        (
            "inverse_kernel",
            allocations(|| chain.inverse_kernel(black_box(&tensor))),
        ),
        ("inverse", allocations(|| chain.inverse(black_box(&target)))),
        (
            "from_tensor",
            allocations(|| HyperState::from_tensor(black_box(tensor))),
        ),
        (
            "invariants",
            allocations(|| black_box(&target).invariants()),
        ),
        (
            "status check",
            allocations(|| chain.inverse(&target).branches[0].status.check()),
        ),
    ];
    for (what, count) in n {
        assert_eq!(count, 0, "K = {K}: {what} allocated {count} times");
    }
    // The solution is a real one (the calls did work). Not `valid()`: at m1 = 0.14 the
    // order-aware status rejects orders >= 3 (its bound is conservative there).
    for b in chain.inverse(&target).branches {
        assert!(
            b.status.contains(Status::FINITE) && b.fk_residual < 1e-10,
            "{b:?}"
        );
    }
}

#[test]
fn the_counter_counts() {
    assert!(allocations(|| vec![1u8; 64]) >= 1);
    assert_eq!(allocations(|| [1u8; 64]), 0);
}

#[test]
fn no_allocation_in_kinematics() {
    check::<1>();
    check::<2>();
    check::<4>();
    check::<9>();
}
