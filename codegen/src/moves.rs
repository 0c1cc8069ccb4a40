//! Where a batch block's lanes body moves its items (C and Rust lanes alike): the per-item
//! buffers in groups of elements, a width x width block by shuffles where the buffer's
//! type and the width allow it (else one element, lane by lane), each input group loaded
//! from the items just before the first operation that reads it, each output group
//! stored to the items just after the last operation it waits for.
//!
//! Before, a block transposed every input into an array of vectors on the stack, ran the
//! body on it and transposed an array of outputs back: every input vector was stored
//! and loaded once more, every output too. Moving the groups in the body leaves the
//! spilling to the register allocator: on Zen 5 the 8-lane C batch of the paper arm took
//! 0.75-0.88 of the time of the block arrays' form at orders 0-8 (BENCHMARKS.md).

use crate::abi::{Role, Signature};
use crate::ir::{Graph, Id, Node};
use crate::sym::{Hoist, Kernel, Param, ScalarType, Store};
use std::collections::HashMap;

/// `width` consecutive elements of a per-item buffer moved by one transposition
/// (`block`), or one element.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Group {
    /// The buffer: its index in the signature's parameters.
    pub(crate) param: usize,
    /// Its first element.
    pub(crate) first: usize,
    /// Whether `width` elements move together (by shuffles), else one.
    pub(crate) block: bool,
}

/// The groups of a lanes body's buffers and which of them are due, as the emitter walks
/// the body's schedule: [`BlockMoves::loads`] before an operation, [`BlockMoves::stores_after`]
/// after it, [`BlockMoves::rest`] at the end.
pub(crate) struct BlockMoves {
    groups: Vec<Group>,
    /// (input array, element) -> the index of its group.
    input_group: HashMap<(String, usize), usize>,
    done: Vec<bool>,
    /// Per output group: its operand slots whose operation is not yet written (`None`:
    /// written at the end, status words).
    pending: Vec<Option<usize>>,
    /// Per operation: the output groups it fills a slot of (once per slot).
    waiting: HashMap<Id, Vec<usize>>,
}

impl BlockMoves {
    /// The groups of `sig`'s per-item buffers for the items part of `kernel`'s lanes body
    /// (`hoist`: the operations computed once per call, not in the body): blocks of
    /// `width` elements of the kernel's real buffers where `shuffles`, single elements
    /// for the rest and for status words.
    pub(crate) fn new(
        kernel: &Kernel,
        sig: &Signature,
        hoist: &Hoist,
        width: usize,
        shuffles: bool,
    ) -> BlockMoves {
        let g = kernel.graph();
        let written: Vec<bool> = {
            let mut w = vec![false; g.len()];
            for id in kernel.schedule() {
                w[id.index()] = !hoist.once[id.index()] && g.node(id).info().is_some();
            }
            w
        };
        let stores: HashMap<&str, Vec<Store>> = kernel
            .params()
            .iter()
            .filter(|p| matches!(p, Param::Output { .. }))
            .map(Param::name)
            .zip(kernel.stores())
            .collect();
        let mut moves = BlockMoves {
            groups: Vec::new(),
            input_group: HashMap::new(),
            done: Vec::new(),
            pending: Vec::new(),
            waiting: HashMap::new(),
        };
        for (param, p) in sig.params().iter().enumerate() {
            if p.shared_in_batch() {
                continue;
            }
            let real = p.scalar() != ScalarType::U32;
            let blocks = if shuffles && real {
                p.len() / width * width
            } else {
                0
            };
            let mut first = 0;
            while first < p.len() {
                let block = first < blocks;
                let count = if block { width } else { 1 };
                let k = moves.groups.len();
                moves.groups.push(Group {
                    param,
                    first,
                    block,
                });
                moves.done.push(false);
                match p.role() {
                    Role::Input => {
                        for e in first..first + count {
                            moves.input_group.insert((p.name().to_string(), e), k);
                        }
                        moves.pending.push(None);
                    }
                    Role::Output if !real => moves.pending.push(None),
                    Role::Output => {
                        let values = &stores[p.name()];
                        let mut n = 0;
                        for s in &values[first..first + count] {
                            if let Store::Value(x) = s {
                                if written[x.index()] {
                                    moves.waiting.entry(*x).or_default().push(k);
                                    n += 1;
                                }
                            }
                        }
                        moves.pending.push(Some(n));
                    }
                }
                first += count;
            }
        }
        // Output groups of values the body does not compute (constants, inputs, hoisted
        // values) wait on nothing: `rest` stores them at the end.
        moves
    }

    /// The input groups that `ids` read and that are not loaded yet, now marked loaded.
    pub(crate) fn loads(&mut self, g: &Graph, ids: impl IntoIterator<Item = Id>) -> Vec<Group> {
        let mut due = Vec::new();
        for id in ids {
            if let Node::Input(n) = g.node(id) {
                let inp = &g.inputs()[n as usize];
                let key = (inp.array.clone(), inp.index.unwrap_or(0));
                if let Some(&k) = self.input_group.get(&key) {
                    if !self.done[k] {
                        self.done[k] = true;
                        due.push(self.groups[k]);
                    }
                }
            }
        }
        due
    }

    /// The output groups whose last operation is `id`, now marked stored.
    pub(crate) fn stores_after(&mut self, id: Id) -> Vec<Group> {
        let mut due = Vec::new();
        for &k in self.waiting.get(&id).map_or(&[][..], Vec::as_slice) {
            if let Some(n) = &mut self.pending[k] {
                *n -= 1;
                if *n == 0 && !self.done[k] {
                    self.done[k] = true;
                    due.push(self.groups[k]);
                }
            }
        }
        due
    }

    /// The output groups not stored yet (status words, values the body does not
    /// compute), now marked stored.
    pub(crate) fn rest(&mut self, sig: &Signature) -> Vec<Group> {
        let mut due = Vec::new();
        for (k, grp) in self.groups.iter().enumerate() {
            if !self.done[k] && sig.params()[grp.param].role() == Role::Output {
                self.done[k] = true;
                due.push(*grp);
            }
        }
        due
    }
}
