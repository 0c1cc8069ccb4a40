//! The symbolic scalar [`Sym`] and the [`Tracer`] that records a function into a [`Kernel`].
//!
//! `Sym` is `Copy` and holds only an [`Id`]; its operations append nodes to a thread-local
//! [`Graph`] installed by [`Tracer::new`] and taken back by [`Tracer::finish`]. Using a
//! `Sym` with no tracer active on the thread is a programming error and panics with a
//! message saying so; a `Sym` is meaningful only inside the tracer that made it (its id
//! would name another node in a later graph).

use crate::ir::{Graph, Id, InputName, Node};
use hmd_runtime::Real;
use std::cell::RefCell;
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

thread_local! {
    static GRAPH: RefCell<Option<Graph>> = const { RefCell::new(None) };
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
pub struct Sym(pub Id);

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
        write!(f, "Sym({})", self.0 .0)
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
}

/// Scalar type of a kernel parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarType {
    /// `f64` / `double`.
    F64,
    /// `u32` / `uint32_t`: the traced value is converted (`as u32`, `(uint32_t)`); meant
    /// for status words, small non-negative integers.
    U32,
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

/// A traced function: its graph and its parameters in signature order.
#[derive(Clone, Debug)]
pub struct Kernel {
    /// The graph (folded and hash-consed; dead nodes are dropped by the emitters).
    pub graph: Graph,
    /// Parameters in signature order.
    pub params: Vec<Param>,
}

impl Kernel {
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

    /// The live nodes in arena (topological) order: the deterministic schedule.
    pub fn schedule(&self) -> Vec<Id> {
        self.graph.schedule(&self.outputs())
    }

    /// Operation counts after folding, CSE and dead-code elimination.
    pub fn counts_after(&self) -> crate::ir::Counts {
        self.graph.counts(&self.outputs())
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
        for id in self.schedule() {
            use Node::*;
            let a = |i: Id| v[i.index()];
            let flag = |b: bool| if b { 1.0 } else { 0.0 };
            let x = match g.node(id) {
                Const(b) => f64::from_bits(b),
                Input(n) => {
                    let inp = &g.inputs()[n as usize];
                    let p = decl
                        .iter()
                        .position(|(name, _)| *name == inp.array)
                        .unwrap();
                    inputs[p][inp.index.unwrap_or(0)]
                }
                Add(x, y) => a(x) + a(y),
                Sub(x, y) => a(x) - a(y),
                Mul(x, y) => a(x) * a(y),
                Div(x, y) => a(x) / a(y),
                Neg(x) => -a(x),
                Sqrt(x) => a(x).sqrt(),
                Sin(x) => a(x).sin(),
                Cos(x) => a(x).cos(),
                Atan2(x, y) => a(x).atan2(a(y)),
                Exp(x) => a(x).exp(),
                Ln(x) => a(x).ln(),
                Abs(x) => a(x).abs(),
                Max(x, y) => a(x).max(a(y)),
                Min(x, y) => a(x).min(a(y)),
                Lt(x, y) => flag(a(x) < a(y)),
                Le(x, y) => flag(a(x) <= a(y)),
                Finite(x) => flag(a(x).is_finite()),
                Select(c, x, y) => {
                    if a(c) != 0.0 {
                        a(x)
                    } else {
                        a(y)
                    }
                }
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
/// assert_eq!(kernel.graph.to_sexpr(kernel.outputs()[0]), "(sqrt (* x[0] x[1]))");
/// ```
pub struct Tracer {
    params: Vec<Param>,
    active: bool,
}

/// A tracer is already active on this thread (tracers do not nest).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("a hmd_codegen::Tracer is already active on this thread (tracers do not nest)")]
pub struct TracerBusy;

impl Tracer {
    /// Installs a fresh graph on this thread; fails if a tracer is already active.
    pub fn new() -> Result<Tracer, TracerBusy> {
        GRAPH.with(|g| {
            let mut g = g.borrow_mut();
            if g.is_some() {
                return Err(TracerBusy);
            }
            *g = Some(Graph::new());
            Ok(Tracer {
                params: Vec::new(),
                active: true,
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
    pub fn output(&mut self, name: &str, ty: ScalarType, values: &[Sym]) {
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
        Kernel {
            graph,
            params: std::mem::take(&mut self.params),
        }
    }
}

impl Drop for Tracer {
    fn drop(&mut self) {
        if self.active {
            GRAPH.with(|g| g.borrow_mut().take());
        }
    }
}
