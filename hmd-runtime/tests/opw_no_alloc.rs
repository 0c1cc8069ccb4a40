//! No heap allocation in OPW forward or inverse kinematics (raw kernel, safe inverse,
//! conditioning): a counting global allocator that counts only allocations made on the
//! current thread while armed.

use hmd_runtime::{Hmd, HyperState, OpwArm, OpwParameters};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            COUNT.with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: forwards every call unchanged to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations<R>(f: impl FnOnce() -> R) -> usize {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    black_box(f());
    ARMED.with(|a| a.set(false));
    COUNT.with(|c| c.get())
}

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
            "conditioning",
            allocations(|| arm.conditioning(black_box(&target))),
        ),
    ];
    for (what, count) in n {
        assert_eq!(count, 0, "K = {K}: {what} allocated {count} times");
    }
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
