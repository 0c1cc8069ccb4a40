//! `Chain3C::inverse_many` / `forward_many` and their `_par` variants: every item equal to
//! the single call (the same code: compared with `==` on the whole solution, NaN-free
//! fixtures), n = 0, 1, 7, 8, 9, 1000, lengths checked with an error naming the buffer.

#![cfg(feature = "std")]

use hmd_runtime::{BatchLengthError, Chain3C, DualTensor, Hmd, HyperState, Line, Solution};
use hmd_test_kit::Rng;

fn chain() -> Chain3C<f64> {
    let p = hmd_test_kit::paper::example();
    Chain3C::new(core::array::from_fn(|i| {
        Line::new(p.directions[i], p.moments[i]).unwrap()
    }))
    .unwrap()
}

fn joints<const K: usize>(rng: &mut Rng) -> [Hmd<f64, K>; 3] {
    core::array::from_fn(|_| {
        let mut h = Hmd::zero();
        for k in 0..K {
            h.re.c[k] = rng.uniform(-1.5, 1.5);
            h.du.c[k] = rng.uniform(-1.5, 1.5);
        }
        h
    })
}

#[test]
fn batches_equal_single_calls() {
    const K: usize = 4;
    let c = chain();
    let mut rng = Rng::new(5);
    for n in [0, 1, 7, 8, 9, 1000] {
        let js: Vec<[Hmd<f64, K>; 3]> = (0..n).map(|_| joints(&mut rng)).collect();
        let mut tensors = vec![DualTensor::zero(); n];
        c.forward_many(&js, &mut tensors).unwrap();
        let mut par = vec![DualTensor::zero(); n];
        c.forward_many_par(3, &js, &mut par).unwrap();
        for i in 0..n {
            assert_eq!(
                tensors[i],
                c.forward_tensor(&js[i]),
                "forward_many item {i}"
            );
            assert_eq!(par[i], tensors[i], "forward_many_par item {i}");
        }
        let states: Vec<HyperState<K>> = (0..n).map(|i| c.forward(&js[i])).collect();
        let mut sols = vec![Solution::placeholder(); n];
        c.inverse_many(&states, &mut sols).unwrap();
        let mut par = vec![Solution::placeholder(); n];
        c.inverse_many_par(0, &states, &mut par).unwrap();
        let mut valid = 0;
        for i in 0..n {
            let one = c.inverse(&states[i]);
            assert_eq!(sols[i], one, "inverse_many item {i} of {n}");
            assert_eq!(par[i], one, "inverse_many_par item {i} of {n}");
            valid += one.valid().count();
        }
        assert!(n == 0 || valid > 0, "n = {n}: some branch is valid");
    }
}

#[test]
fn batch_lengths_are_checked() {
    let c = chain();
    let mut rng = Rng::new(6);
    let js: Vec<[Hmd<f64, 2>; 3]> = (0..3).map(|_| joints(&mut rng)).collect();
    let mut out = vec![DualTensor::zero(); 2];
    let e = c.forward_many(&js, &mut out).unwrap_err();
    assert_eq!(
        e,
        BatchLengthError {
            buffer: "out",
            found: 2,
            leader: "joints",
            expected: 3
        }
    );
    assert_eq!(
        e.to_string(),
        "batch length mismatch: `out` has 2 entries, but `joints` has 3 (one entry per item is needed)"
    );
    assert!(
        out.iter().all(|t| *t == DualTensor::zero()),
        "nothing written"
    );
    assert!(c.forward_many_par(2, &js, &mut out).is_err());
    let states: Vec<HyperState<2>> = js.iter().map(|j| c.forward(j)).collect();
    let mut sols = vec![Solution::placeholder(); 4];
    let e = c.inverse_many(&states, &mut sols).unwrap_err();
    assert_eq!(
        (e.buffer, e.found, e.leader, e.expected),
        ("out", 4, "targets", 3)
    );
    let e = c.inverse_many_par(2, &states, &mut sols).unwrap_err();
    assert_eq!((e.found, e.expected), (4, 3));
}
