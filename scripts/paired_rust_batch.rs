//! The program of scripts/paired_rust_batch: the old (o*) and the new (n*) `hmd emit-rust`
//! output of the paper arm in one binary, alternated call by call, so that a change of the
//! guest's clock moves both. Per order: the median ns per target of `ik_many` over 1024
//! targets (301 rounds) and of the single call `ik_flat` (every tenth round), new / old,
//! and whether joints and status words are bit for bit equal.
#![allow(warnings)]
use std::time::Instant;

/// `old` and `new` timed in ns per target of `n`, `old` first where `old_first`.
fn pair(old_first: bool, n: usize, old: &mut dyn FnMut(), new: &mut dyn FnMut()) -> (f64, f64) {
    let mut time = |f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        f();
        t0.elapsed().as_nanos() as f64 / n as f64
    };
    if old_first {
        let o = time(old);
        (o, time(new))
    } else {
        let nn = time(new);
        (time(old), nn)
    }
}

macro_rules! run {
    ($o:ident, $n:ident, $k:expr) => {{
        const K: usize = $k;
        let n = 1024;
        // Targets from the new kernels' FK of random joints in [-1.5, 1.5).
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 3.0 - 1.5
        };
        let mut targets = vec![[0.0f64; 18 * K]; n];
        for t in targets.iter_mut() {
            let mut j = [0.0f64; 6 * K];
            for x in j.iter_mut() {
                *x = rnd();
            }
            $n::fk_flat(&j, t);
        }
        let (mut jo, mut jn) = (vec![[0.0f64; 12 * K]; n], vec![[0.0f64; 12 * K]; n]);
        let (mut so, mut sn) = (vec![[0u32; 2]; n], vec![[0u32; 2]; n]);
        let (mut bo, mut bn, mut s_o, mut s_n) = (vec![], vec![], vec![], vec![]);
        let mut same = true;
        let mut compare = |jo: &[[f64; 12 * K]], jn: &[[f64; 12 * K]], so: &[[u32; 2]], sn: &[[u32; 2]]| {
            same &= so == sn
                && jo.iter().zip(jn).all(|(a, b)| {
                    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
                });
        };
        for r in 0..301 {
            // Old first in even rounds, new first in odd ones, so that neither always
            // finds the other's data in the caches.
            let (to, tn) = pair(r % 2 == 0, n, &mut || {
                $o::ik_many(&targets, &mut jo, &mut so).unwrap();
            }, &mut || {
                $n::ik_many(&targets, &mut jn, &mut sn).unwrap();
            });
            bo.push(to);
            bn.push(tn);
            compare(&jo, &jn, &so, &sn);
            if r % 10 == 0 {
                let (to, tn) = pair(r % 20 == 0, n, &mut || {
                    for i in 0..n {
                        $o::ik_flat(&targets[i], &mut jo[i], &mut so[i]);
                    }
                }, &mut || {
                    for i in 0..n {
                        $n::ik_flat(&targets[i], &mut jn[i], &mut sn[i]);
                    }
                });
                s_o.push(to);
                s_n.push(tn);
                compare(&jo, &jn, &so, &sn);
            }
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(|a, b| a.partial_cmp(b).unwrap());
            v[v.len() / 2]
        };
        let (mut mbo, mut mbn, mut mso, mut msn) = (med(&mut bo), med(&mut bn), med(&mut s_o), med(&mut s_n));
        // SWAPPED (orders.rs): the old build's kernels are in the n slot.
        if SWAPPED {
            (mbo, mbn, mso, msn) = (mbn, mbo, msn, mso);
        }
        println!(
            "order {} batch ns/target: old {:.1} new {:.1} new/old {:.3} || single old {:.1} new {:.1} ({:.3}) | bit-identical {}",
            K - 1, mbo, mbn, mbn / mbo, mso, msn, msn / mso, same
        );
    }};
}

// The modules o<order>, n<order>, `SWAPPED` and `main` (a `run!` per order, two rounds),
// written by scripts/paired_rust_batch for its ORDERS.
include!("orders.rs");
