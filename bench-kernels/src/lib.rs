//! The unrolled kernels of the `chain3c` macro that the benchmarks time (`benches/batch.rs`,
//! `benches/kernels.rs`) and `tests/bench_kernels_alloc.rs` checks: one invocation per order
//! per chain with the axes fixed (the lines of `benches/common/fixtures.rs`'s
//! `fixtures::chain`, printed exactly), and one per order with runtime axes (the
//! calibrated-robot variant, chain-independent). One crate, so that they are type-checked
//! and compiled once, not once per bench and test.
//!
//! The literal lines below are `fixtures::chain(id).lines()` printed with `{:?}` (exact
//! round trip); `tests/bench_kernels_alloc.rs` checks that they equal the fixtures'.

/// Constant-axes kernels of the `paper` chain.
pub mod paper {
    /// Order 0, constant axes.
    #[hmd_macros::chain3c(
        order = 0,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O0;

    /// Order 1, constant axes.
    #[hmd_macros::chain3c(
        order = 1,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O1;

    /// Order 2, constant axes.
    #[hmd_macros::chain3c(
        order = 2,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O2;

    /// Order 3, constant axes.
    #[hmd_macros::chain3c(
        order = 3,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O3;

    /// Order 4, constant axes.
    #[hmd_macros::chain3c(
        order = 4,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O4;

    /// Order 6, constant axes.
    #[hmd_macros::chain3c(
        order = 6,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O6;

    /// Order 8, constant axes.
    #[hmd_macros::chain3c(
        order = 8,
        joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
        joint(direction = [0.7071067811865476, 0.0, 0.7071067811865476], moment = [0.3535533905932738, 0.0, -0.3535533905932738]),
        joint(direction = [-0.7071067811865476, -0.7071067811865476, 0.0], moment = [0.9999999999999993, -0.9999999999999993, 0.0]),
    )]
    pub struct O8;
}

/// Constant-axes kernels of the `generic_lines` chain.
pub mod generic_lines {
    /// Order 0, constant axes.
    #[hmd_macros::chain3c(
        order = 0,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O0;

    /// Order 1, constant axes.
    #[hmd_macros::chain3c(
        order = 1,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O1;

    /// Order 2, constant axes.
    #[hmd_macros::chain3c(
        order = 2,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O2;

    /// Order 3, constant axes.
    #[hmd_macros::chain3c(
        order = 3,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O3;

    /// Order 4, constant axes.
    #[hmd_macros::chain3c(
        order = 4,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O4;

    /// Order 6, constant axes.
    #[hmd_macros::chain3c(
        order = 6,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O6;

    /// Order 8, constant axes.
    #[hmd_macros::chain3c(
        order = 8,
        joint(direction = [0.6203412815831297, -0.31017064079156487, 0.7203963269997635], moment = [-0.05102807316248324, 0.11406275177496257, 0.09305119223746945]),
        joint(direction = [-0.27008103646823456, 0.8102431094047037, 0.5201560702351185], moment = [-0.38321498174437285, -0.33059919463982046, 0.3159948126678344]),
        joint(direction = [0.5822166428971478, 0.4416815911633535, -0.6825988227070009], moment = [-0.6484688815716508, 0.32423444078582536, -0.34330705494969743]),
    )]
    pub struct O8;
}

/// Runtime-axes kernels (the lines are an argument).
pub mod runtime_axes {
    /// Order 0, runtime axes.
    #[hmd_macros::chain3c(order = 0, axes = runtime)]
    pub struct O0;

    /// Order 1, runtime axes.
    #[hmd_macros::chain3c(order = 1, axes = runtime)]
    pub struct O1;

    /// Order 2, runtime axes.
    #[hmd_macros::chain3c(order = 2, axes = runtime)]
    pub struct O2;

    /// Order 3, runtime axes.
    #[hmd_macros::chain3c(order = 3, axes = runtime)]
    pub struct O3;

    /// Order 4, runtime axes.
    #[hmd_macros::chain3c(order = 4, axes = runtime)]
    pub struct O4;

    /// Order 6, runtime axes.
    #[hmd_macros::chain3c(order = 6, axes = runtime)]
    pub struct O6;

    /// Order 8, runtime axes.
    #[hmd_macros::chain3c(order = 8, axes = runtime)]
    pub struct O8;
}
