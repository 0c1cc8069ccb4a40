//! The symbolic scalar [`Sym`] and the [`Tracer`] that records a function into a [`Kernel`].
//!
//! `Sym` is `Copy` and holds only an [`Id`]; its operations append nodes to a thread-local
//! [`Graph`] installed by [`Tracer::new`] and taken back by [`Tracer::finish`]. Using a
//! `Sym` with no tracer active on the thread is a programming error and panics with a
//! message saying so; a `Sym` is meaningful only inside the tracer that made it (its id
//! would name another node in a later graph).

use crate::ir::{BitWord, Graph, Id, InputName, Node, OpKind};
use hmd_runtime::Real;
use std::cell::RefCell;
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

thread_local! {
    static GRAPH: RefCell<Option<Graph>> = const { RefCell::new(None) };
    /// The floating-point format of the kernel being traced (`Real::epsilon` of `Sym`).
    static REAL: std::cell::Cell<ScalarType> = const { std::cell::Cell::new(ScalarType::F64) };
}

fn with_graph<R>(f: impl FnOnce(&mut Graph) -> R) -> R {
    GRAPH.with(|g| {
        let mut g = g.borrow_mut();
        let g = g
            .as_mut()
            .expect("hmd_codegen::Sym used with no hmd_codegen::Tracer active on this thread");
        f(g)
    })
}

/// A symbolic scalar: every operation on it is recorded as an IR node (folded and
/// hash-consed on insertion). Implements [`hmd_runtime::Real`], so `Hmd<Sym, K>`,
/// `Chain3C<Sym>` and every generic algorithm of the runtime can be traced.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sym(Id);

impl Sym {
    /// The node this scalar stands for.
    pub fn id(self) -> Id {
        self.0
    }

    fn op(node: Node) -> Sym {
        Sym(with_graph(|g| g.add(node)))
    }

    /// The constant value, if this scalar folded to a constant.
    pub fn constant_value(self) -> Option<f64> {
        with_graph(|g| g.constant_value(self.0))
    }
}

impl fmt::Debug for Sym {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Sym({})", self.0.index())
    }
}

macro_rules! binop {
    ($tr:ident, $m:ident, $atr:ident, $am:ident, $node:ident) => {
        impl $tr for Sym {
            type Output = Sym;
            fn $m(self, b: Sym) -> Sym {
                Sym::op(Node::$node(self.0, b.0))
            }
        }
        impl $atr for Sym {
            fn $am(&mut self, b: Sym) {
                *self = Sym::op(Node::$node(self.0, b.0));
            }
        }
    };
}

binop!(Add, add, AddAssign, add_assign, Add);
binop!(Sub, sub, SubAssign, sub_assign, Sub);
binop!(Mul, mul, MulAssign, mul_assign, Mul);
binop!(Div, div, DivAssign, div_assign, Div);

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym::op(Node::Neg(self.0))
    }
}

impl Real for Sym {
    fn from_f64(x: f64) -> Self {
        Sym(with_graph(|g| g.constant(x)))
    }
    fn sqrt(self) -> Self {
        Sym::op(Node::Sqrt(self.0))
    }
    fn sin_cos(self) -> (Self, Self) {
        (Sym::op(Node::Sin(self.0)), Sym::op(Node::Cos(self.0)))
    }
    fn atan2(self, x: Self) -> Self {
        Sym::op(Node::Atan2(self.0, x.0))
    }
    fn exp(self) -> Self {
        Sym::op(Node::Exp(self.0))
    }
    fn ln(self) -> Self {
        Sym::op(Node::Ln(self.0))
    }
    fn abs(self) -> Self {
        Sym::op(Node::Abs(self.0))
    }
    fn max(self, other: Self) -> Self {
        Sym::op(Node::Max(self.0, other.0))
    }
    fn min(self, other: Self) -> Self {
        Sym::op(Node::Min(self.0, other.0))
    }
    fn lt_flag(self, other: Self) -> Self {
        Sym::op(Node::Lt(self.0, other.0))
    }
    fn le_flag(self, other: Self) -> Self {
        Sym::op(Node::Le(self.0, other.0))
    }
    fn finite_flag(self) -> Self {
        Sym::op(Node::Finite(self.0))
    }
    fn select(self, if_true: Self, if_false: Self) -> Self {
        Sym::op(Node::Select(self.0, if_true.0, if_false.0))
    }
    fn sin(self) -> Self {
        Sym::op(Node::Sin(self.0))
    }
    fn cos(self) -> Self {
        Sym::op(Node::Cos(self.0))
    }
    /// The epsilon of the format the active tracer emits ([`Tracer::new_for`]), so the
    /// traced status tolerances are those of the emitted arithmetic.
    fn epsilon() -> f64 {
        match REAL.with(|r| r.get()) {
            ScalarType::F32 => f32::EPSILON as f64,
            _ => f64::EPSILON,
        }
    }
}

/// Scalar type of a kernel parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarType {
    /// `f64` / `double`.
    F64,
    /// `f32` / `float`: single precision kernels (constants folded in `f64` and rounded
    /// once to `f32` at emission).
    F32,
    /// `u32` / `uint32_t`: the traced value is converted (`as u32`, `(uint32_t)`); meant
    /// for status words, small non-negative integers.
    U32,
}

impl ScalarType {
    /// Whether this is a floating-point type (`F64` or `F32`).
    pub fn is_float(self) -> bool {
        matches!(self, ScalarType::F64 | ScalarType::F32)
    }

    /// The type from its Rust (`f64`, `f32`, `u32`) or C (`double`, `float`, `uint32_t`)
    /// name.
    pub fn parse(name: &str) -> Option<ScalarType> {
        match name {
            "f64" | "double" => Some(ScalarType::F64),
            "f32" | "float" => Some(ScalarType::F32),
            "u32" | "uint32_t" => Some(ScalarType::U32),
            _ => None,
        }
    }
}

/// One parameter of a traced kernel, in signature order.
#[derive(Clone, Debug, PartialEq)]
pub enum Param {
    /// An input array `name: &[f64; len]` (`const double *name`).
    InputArray {
        /// Parameter name.
        name: String,
        /// Number of scalars.
        len: usize,
    },
    /// A scalar input `name: f64` (`double name`).
    InputScalar {
        /// Parameter name.
        name: String,
    },
    /// An output array `name: &mut [T; values.len()]` written element by element.
    Output {
        /// Parameter name.
        name: String,
        /// Scalar type of the elements.
        ty: ScalarType,
        /// The traced value of each element.
        values: Vec<Id>,
    },
}

impl Param {
    /// The parameter name.
    pub fn name(&self) -> &str {
        match self {
            Param::InputArray { name, .. }
            | Param::InputScalar { name }
            | Param::Output { name, .. } => name,
        }
    }
}

/// A traced function: its graph and its parameters in signature order. Made only by a
/// [`Tracer`], so every id it holds names a node of its own graph.
#[derive(Clone, Debug)]
pub struct Kernel {
    graph: Graph,
    params: Vec<Param>,
    real: ScalarType,
}

/// One element of an output as the emitters write it: a value, or a `u32` word built with
/// integer operations from comparison flags.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Store {
    /// The value of a node (`as u32` for a `U32` output that is not a [`BitWord`]).
    Value(Id),
    /// A status word.
    Word(BitWord),
}

/// The shared part of a batch kernel ([`Kernel::hoist`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct Hoist {
    /// Whether each node (by index) is computed once per call.
    pub(crate) once: Vec<bool>,
    /// The hoisted values that per-item operations or outputs read, in schedule order:
    /// element k of the call's `hoisted` buffer.
    pub(crate) values: Vec<Id>,
    /// Each node's position in `values`.
    slots: Vec<Option<usize>>,
}

impl Hoist {
    /// The nothing-hoisted split (kernels without shared inputs).
    pub(crate) fn none(nodes: usize) -> Hoist {
        Hoist {
            once: vec![false; nodes],
            values: Vec::new(),
            slots: vec![None; nodes],
        }
    }

    /// The position of `id` in the `hoisted` buffer, if it is read from there.
    pub(crate) fn slot(&self, id: Id) -> Option<usize> {
        self.slots[id.index()]
    }
}

impl Kernel {
    /// The graph (folded and hash-consed; dead nodes are dropped by the emitters).
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// Parameters in signature order.
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// The floating-point type of the emitted arithmetic, inputs and temporaries (`F64`
    /// or `F32`, from [`Tracer::new_for`]).
    pub fn real(&self) -> ScalarType {
        self.real
    }

    /// What the emitters store in each element of each output parameter (in parameter
    /// order): `U32` outputs that are sums of flags become [`Store::Word`]s.
    pub(crate) fn stores(&self) -> Vec<Vec<Store>> {
        self.params
            .iter()
            .filter_map(|p| match p {
                Param::Output { ty, values, .. } => Some(
                    values
                        .iter()
                        .map(|&v| match ty {
                            ScalarType::U32 => {
                                self.graph.bit_word(v).map_or(Store::Value(v), Store::Word)
                            }
                            ScalarType::F64 | ScalarType::F32 => Store::Value(v),
                        })
                        .collect(),
                ),
                _ => None,
            })
            .collect()
    }

    /// The number of each operation's temporary: its position among the operations of the
    /// schedule of the output values, before status words are lowered to integer
    /// operations (so the lowering leaves the names of the other temporaries unchanged).
    pub(crate) fn temp_numbers(&self) -> Vec<u32> {
        let mut t = vec![u32::MAX; self.graph.len()];
        let mut n = 0;
        for id in self.graph.schedule(&self.outputs()) {
            if self.graph.node(id).info().is_some() {
                t[id.index()] = n;
                n += 1;
            }
        }
        t
    }

    /// The operations of a batch call that read only the inputs shared by all its items
    /// (`shared`: the runtime `axes` or `params`) and constants, computed once per call
    /// instead of once per item. Comparisons and selects stay per item (the lanes keep
    /// flags as masks); everything they do not need is hoisted.
    pub(crate) fn hoist(&self, shared: &[&str]) -> Hoist {
        let g = &self.graph;
        if shared.is_empty() {
            return Hoist::none(g.len());
        }
        let schedule = self.schedule();
        let mut once = vec![false; g.len()];
        for &id in &schedule {
            let node = g.node(id);
            if matches!(node.kind(), None | Some(OpKind::Cmp | OpKind::Select)) {
                continue;
            }
            once[id.index()] = node.args().all(|a| match g.node(a) {
                Node::Const(_) => true,
                Node::Input(n) => shared.contains(&g.inputs()[n as usize].array.as_str()),
                _ => once[a.index()],
            });
        }
        let mut read = vec![false; g.len()];
        for &id in &schedule {
            if !once[id.index()] {
                for a in g.node(id).args() {
                    read[a.index()] |= once[a.index()];
                }
            }
        }
        for s in self.stores().into_iter().flatten() {
            if let Store::Value(v) = s {
                read[v.index()] |= once[v.index()];
            }
        }
        let values: Vec<Id> = schedule.into_iter().filter(|id| read[id.index()]).collect();
        let mut slots = vec![None; g.len()];
        for (k, v) in values.iter().enumerate() {
            slots[v.index()] = Some(k);
        }
        Hoist {
            once,
            values,
            slots,
        }
    }

    /// The nodes the emitted code needs: output values, and the flags of status words.
    fn roots(&self) -> Vec<Id> {
        let mut r = Vec::new();
        for s in self.stores().into_iter().flatten() {
            match s {
                Store::Value(v) => r.push(v),
                Store::Word(w) => r.extend(w.flags()),
            }
        }
        r
    }

    /// Every output value, in parameter then element order.
    pub fn outputs(&self) -> Vec<Id> {
        self.params
            .iter()
            .filter_map(|p| match p {
                Param::Output { values, .. } => Some(values.iter().copied()),
                _ => None,
            })
            .flatten()
            .collect()
    }

    /// The live nodes in arena (topological) order: the deterministic schedule of the
    /// emitted code (status words are built from their flags with integer operations).
    pub fn schedule(&self) -> Vec<Id> {
        self.graph.schedule(&self.roots())
    }

    /// Operation counts of the emitted code: after folding, CSE and dead-code elimination
    /// (floating-point operations; the integer or/shift of status words are not counted).
    pub fn counts_after(&self) -> crate::ir::Counts {
        self.graph.counts(&self.roots())
    }

    /// Interprets the live graph over `f64` (for tests and tools): `inputs` holds one slice
    /// per input parameter in signature order (a scalar input is a slice of length 1);
    /// returns one vector per output parameter (U32 outputs as their `f64` value before
    /// conversion). Fails if the number or length of the inputs does not match.
    pub fn eval(&self, inputs: &[&[f64]]) -> Result<Vec<Vec<f64>>, String> {
        let decl: Vec<(&str, usize)> = self
            .params
            .iter()
            .filter_map(|p| match p {
                Param::InputArray { name, len } => Some((name.as_str(), *len)),
                Param::InputScalar { name } => Some((name.as_str(), 1)),
                Param::Output { .. } => None,
            })
            .collect();
        if decl.len() != inputs.len() {
            return Err(format!(
                "kernel takes {} inputs, got {}",
                decl.len(),
                inputs.len()
            ));
        }
        for ((name, len), x) in decl.iter().zip(inputs) {
            if *len != x.len() {
                return Err(format!(
                    "input `{name}` needs {len} values, got {}",
                    x.len()
                ));
            }
        }
        let g = &self.graph;
        let mut v = vec![0.0f64; g.len()];
        for id in g.schedule(&self.outputs()) {
            let x = match g.node(id) {
                Node::Const(b) => f64::from_bits(b),
                Node::Input(n) => {
                    let inp = &g.inputs()[n as usize];
                    let p = decl
                        .iter()
                        .position(|(name, _)| *name == inp.array)
                        .expect("every input scalar belongs to a declared parameter");
                    inputs[p][inp.index.unwrap_or(0)]
                }
                node => node.eval(|a| v[a.index()]).expect("an operation"),
            };
            v[id.index()] = x;
        }
        Ok(self
            .params
            .iter()
            .filter_map(|p| match p {
                Param::Output { values, .. } => Some(values.iter().map(|i| v[i.index()]).collect()),
                _ => None,
            })
            .collect())
    }

    /// Operation counts of the traced code before optimization (every operation the
    /// generic code executed on the symbolic scalar).
    pub fn counts_before(&self) -> crate::ir::Counts {
        self.graph.requested()
    }
}

/// Records a function of [`Sym`] values into a [`Kernel`].
///
/// ```
/// use hmd_codegen::{Tracer, Sym, ScalarType};
/// use hmd_runtime::Real;
/// let mut t = Tracer::new().unwrap();
/// let x = t.input_array("x", 2);
/// let y = (x[0] * x[1] + Sym::from_f64(0.0)).sqrt();
/// t.output("y", ScalarType::F64, &[y]);
/// let kernel = t.finish();
/// assert_eq!(kernel.graph().to_sexpr(kernel.outputs()[0]), "(sqrt (* x[0] x[1]))");
/// ```
pub struct Tracer {
    params: Vec<Param>,
    active: bool,
    real: ScalarType,
}

/// A tracer is already active on this thread (tracers do not nest).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("a hmd_codegen::Tracer is already active on this thread (tracers do not nest)")]
pub struct TracerBusy;

impl Tracer {
    /// Installs a fresh graph on this thread; fails if a tracer is already active. The
    /// kernel computes in `f64` ([`Tracer::new_for`] chooses).
    pub fn new() -> Result<Tracer, TracerBusy> {
        Tracer::new_for(ScalarType::F64)
    }

    /// [`Tracer::new`] for a kernel computing in `real` (`F64` or `F32`; `U32` is taken
    /// as `F64`): `Sym`'s `Real::epsilon` is that format's while the tracer is active, so
    /// the runtime's precision-dependent tolerances are traced for it. The graph still
    /// folds constants in `f64`; the emitters round each constant once to `real`.
    pub fn new_for(real: ScalarType) -> Result<Tracer, TracerBusy> {
        let real = if real == ScalarType::F32 {
            ScalarType::F32
        } else {
            ScalarType::F64
        };
        GRAPH.with(|g| {
            let mut g = g.borrow_mut();
            if g.is_some() {
                return Err(TracerBusy);
            }
            *g = Some(Graph::new());
            REAL.with(|r| r.set(real));
            Ok(Tracer {
                params: Vec::new(),
                active: true,
                real,
            })
        })
    }

    /// Declares the next parameter as an input array of `len` scalars `name[0..len]`.
    pub fn input_array(&mut self, name: &str, len: usize) -> Vec<Sym> {
        self.params.push(Param::InputArray {
            name: name.to_string(),
            len,
        });
        (0..len)
            .map(|i| {
                Sym(with_graph(|g| {
                    g.input(InputName {
                        array: name.to_string(),
                        index: Some(i),
                    })
                }))
            })
            .collect()
    }

    /// Declares the next parameter as a scalar input `name`.
    pub fn input_scalar(&mut self, name: &str) -> Sym {
        self.params.push(Param::InputScalar {
            name: name.to_string(),
        });
        Sym(with_graph(|g| {
            g.input(InputName {
                array: name.to_string(),
                index: None,
            })
        }))
    }

    /// Declares the next parameter as an output array holding `values`.
    ///
    /// # Panics
    /// If a value was made by another tracer (a `Sym` is meaningful only in its own).
    pub fn output(&mut self, name: &str, ty: ScalarType, values: &[Sym]) {
        let len = with_graph(|g| g.len());
        assert!(
            values.iter().all(|s| s.0.index() < len),
            "hmd_codegen::Tracer::output: output `{name}` holds a Sym of another tracer"
        );
        self.params.push(Param::Output {
            name: name.to_string(),
            ty,
            values: values.iter().map(|s| s.0).collect(),
        });
    }

    /// Ends tracing and returns the kernel.
    pub fn finish(mut self) -> Kernel {
        self.active = false;
        let graph = GRAPH.with(|g| g.borrow_mut().take()).unwrap_or_default();
        REAL.with(|r| r.set(ScalarType::F64));
        Kernel {
            graph,
            params: std::mem::take(&mut self.params),
            real: self.real,
        }
    }
}

impl Drop for Tracer {
    fn drop(&mut self) {
        if self.active {
            GRAPH.with(|g| g.borrow_mut().take());
            REAL.with(|r| r.set(ScalarType::F64));
        }
    }
}

#[cfg(test)]
mod hoist_tests {
    use crate::ir::{Node, OpKind};
    use crate::{ik_kernel, Axes, KernelSpec, ScalarType};

    fn spec(order: usize, axes: Axes) -> KernelSpec {
        KernelSpec {
            name: "hoist".into(),
            order,
            axes,
            scalar: ScalarType::F64,
        }
    }

    /// The hoisted set is closed (every hoisted operation reads constants, shared inputs and
    /// hoisted values only) and maximal (every other arithmetic operation reads a per-item
    /// value), and the hoisted buffer holds exactly the hoisted values read per item.
    #[test]
    fn hoisting_takes_every_operation_on_the_shared_inputs_alone_and_nothing_else() {
        let p = hmd_test_kit::paper::example();
        let lines = core::array::from_fn(|i| {
            hmd_runtime::Line::new(p.directions[i], p.moments[i]).expect("unit line")
        });
        for (axes, shared, least) in [
            (Axes::Runtime, "axes", 400),
            (Axes::OpwRuntime, "params", 10),
            (Axes::Constant(lines), "axes", 0),
        ] {
            for order in [0, 3] {
                let k = ik_kernel(&spec(order, axes)).unwrap();
                let g = k.graph();
                let h = k.hoist(&[shared]);
                let avail = |a: crate::ir::Id| match g.node(a) {
                    Node::Const(_) => true,
                    Node::Input(n) => g.inputs()[n as usize].array == shared,
                    _ => h.once[a.index()],
                };
                let mut once = 0;
                let mut read = std::collections::HashSet::new();
                for &id in &k.schedule() {
                    let node = g.node(id);
                    let arithmetic =
                        !matches!(node.kind(), None | Some(OpKind::Cmp | OpKind::Select));
                    if h.once[id.index()] {
                        once += 1;
                        assert!(arithmetic && node.args().all(avail), "{node:?} hoisted");
                    } else {
                        assert!(
                            !arithmetic || !node.args().all(avail),
                            "{node:?} not hoisted"
                        );
                        read.extend(node.args().filter(|a| h.once[a.index()]));
                    }
                }
                assert!(once >= least, "{shared} order {order}: {once} hoisted");
                if least == 0 {
                    assert_eq!(once, 0, "constant axes: nothing to hoist");
                }
                for (i, &v) in h.values.iter().enumerate() {
                    assert_eq!(h.slot(v), Some(i));
                }
                // The values read by per-item operations are in the buffer (the others in it
                // are outputs).
                assert!(read.iter().all(|&a| h.slot(a).is_some()));
            }
        }
    }
}
