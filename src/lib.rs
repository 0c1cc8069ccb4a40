//! Root package of the hmd workspace: it only hosts integration tests (`tests/`)
//! and benchmarks (`benches/`). The library lives in `hmd-runtime`.
