//! Where a batch block's lanes body moves its items (C and Rust lanes alike): the per-item
//! buffers in groups of elements, a width x width block by shuffles where the buffer's
//! type and the width allow it (else one element, lane by lane), each input group loaded
//! from the items just before the first operation that reads it, each output group
//! stored to the items just after the last operation it waits for.
//!
//! Before, a block transposed every input into an array of vectors on the stack, ran the
//! body on it and transposed an array of outputs back: every input vector was stored
//! and loaded once more, every output too. Moving the groups in the body leaves the
//! spilling to the register allocator: on Zen 5 the C batch of the paper arm took
//! 0.81-0.99 of the time of the block arrays' form at orders 0-8, paired
//! (`scripts/paired_c_batch`; BENCHMARKS.md, "The items moved in the body"). The Rust
//! lanes use it in large bodies only (`rust_lanes::DIRECT_MIN_OPS`).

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
    /// Per output buffer (its index in the signature's parameters): what each element
    /// stores.
    stores: HashMap<usize, Vec<Store>>,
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
            stores: HashMap::new(),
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
                    Role::Output if !real => {
                        moves
                            .stores
                            .entry(param)
                            .or_insert_with(|| stores[p.name()].clone());
                        moves.pending.push(None);
                    }
                    Role::Output => {
                        let values = &stores[p.name()];
                        moves.stores.entry(param).or_insert_with(|| values.clone());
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

    /// What output group `grp` stores, one per element, and the input groups those
    /// values read that are not loaded yet (an output may be an input), now marked loaded.
    pub(crate) fn output(
        &mut self,
        g: &Graph,
        grp: Group,
        width: usize,
    ) -> (Vec<Store>, Vec<Group>) {
        let count = if grp.block { width } else { 1 };
        let elements = self.stores[&grp.param][grp.first..grp.first + count].to_vec();
        let read: Vec<Id> = elements
            .iter()
            .filter_map(|s| match s {
                Store::Value(x) => Some(*x),
                Store::Word(_) => None,
            })
            .collect();
        let due = self.loads(g, read);
        (elements, due)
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

#[cfg(test)]
mod tests {
    use super::BlockMoves;
    use crate::abi::{KernelKind, Role};
    use crate::ir::Node;
    use crate::{kernel, Axes, KernelSpec, ScalarType};
    use std::collections::HashSet;

    /// Walked as the emitters walk it, every plan loads each input group once, before any
    /// operation reads one of its elements, and stores each output element once, after
    /// the operation that computes it: for the 3C and OPW kernels, constant and runtime
    /// axes, every width, with and without shuffles.
    #[test]
    fn inputs_load_before_their_first_read_and_outputs_store_after_their_last_value() {
        let p = hmd_test_kit::paper::example();
        let lines = core::array::from_fn(|i| {
            hmd_runtime::Line::new(p.directions[i], p.moments[i]).expect("unit line")
        });
        for axes in [Axes::Constant(lines), Axes::Runtime, Axes::OpwRuntime] {
            for &kind in KernelKind::for_axes(&axes) {
                for order in [0, 2] {
                    let spec = KernelSpec {
                        name: "moves".into(),
                        order,
                        axes,
                        scalar: ScalarType::F64,
                    };
                    let sig = kind.signature_for(spec.k(), &axes, spec.scalar);
                    if !sig.has_batch() {
                        continue;
                    }
                    let k = kernel(kind, &spec).unwrap();
                    let shared = sig.shared_names();
                    let hoist = k.hoist(&shared);
                    for (width, shuffles) in [(8, true), (4, true), (4, false), (2, false)] {
                        check(
                            &k,
                            &sig,
                            &hoist,
                            width,
                            shuffles,
                            &format!("{kind:?} {order} {width}"),
                        );
                    }
                }
            }
        }
    }

    fn check(
        k: &crate::sym::Kernel,
        sig: &crate::abi::Signature,
        hoist: &crate::sym::Hoist,
        width: usize,
        shuffles: bool,
        what: &str,
    ) {
        let (g, shared) = (k.graph(), sig.shared_names());
        let mut moves = BlockMoves::new(k, sig, hoist, width, shuffles);
        let (mut loaded, mut defined) = (HashSet::new(), HashSet::new());
        let mut stored: Vec<Vec<u32>> = sig.params().iter().map(|p| vec![0; p.len()]).collect();
        let outputs: Vec<&str> = k
            .params()
            .iter()
            .filter(|p| matches!(p, crate::sym::Param::Output { .. }))
            .map(crate::sym::Param::name)
            .collect();
        let stores = k.stores();
        let store =
            |grp: super::Group, defined: &HashSet<crate::ir::Id>, stored: &mut Vec<Vec<u32>>| {
                let p = &sig.params()[grp.param];
                assert_eq!(p.role(), Role::Output, "{what}: a store of an output");
                let n = if grp.block { width } else { 1 };
                let out = outputs.iter().position(|o| *o == p.name()).unwrap();
                for e in grp.first..grp.first + n {
                    stored[grp.param][e] += 1;
                    if let crate::sym::Store::Value(x) = &stores[out][e] {
                        let computed = !hoist.once[x.index()] && g.node(*x).info().is_some();
                        assert!(
                            !computed || defined.contains(x),
                            "{what}: {} {e} stored before its value",
                            p.name()
                        );
                    }
                }
            };
        for id in k.schedule() {
            let node = g.node(id);
            if hoist.once[id.index()] || node.info().is_none() {
                continue;
            }
            for grp in moves.loads(g, node.args().collect::<Vec<_>>()) {
                let p = &sig.params()[grp.param];
                assert_eq!(p.role(), Role::Input, "{what}: a load of an input");
                let n = if grp.block { width } else { 1 };
                for e in grp.first..grp.first + n {
                    assert!(
                        loaded.insert((p.name(), e)),
                        "{what}: {} {e} loaded twice",
                        p.name()
                    );
                }
            }
            for a in node.args() {
                if let Node::Input(n) = g.node(a) {
                    let inp = &g.inputs()[n as usize];
                    if !shared.contains(&inp.array.as_str()) {
                        let e = inp.index.unwrap_or(0);
                        assert!(
                            loaded.contains(&(inp.array.as_str(), e)),
                            "{what}: {inp} read before its load"
                        );
                    }
                }
            }
            defined.insert(id);
            for grp in moves.stores_after(id) {
                store(grp, &defined, &mut stored);
            }
        }
        for grp in moves.rest(sig) {
            store(grp, &defined, &mut stored);
        }
        for (p, counts) in sig.params().iter().zip(&stored) {
            if p.role() == Role::Output && !p.shared_in_batch() {
                assert!(
                    counts.iter().all(|&c| c == 1),
                    "{what}: {} stored once each: {counts:?}",
                    p.name()
                );
            }
        }
    }
}
