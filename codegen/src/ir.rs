//! The scalar IR: an arena of nodes in topological order with hash-consing, constant
//! folding and algebraic identities applied when a node is added, dead-code elimination
//! from the outputs and a deterministic schedule.
//!
//! Text form (s-expressions, used by the unit tests): constants are numbers (`0`, `-1.5`,
//! `1e-12`, `inf`, `-inf`, `nan`), inputs are symbols (`x`, `target[3]`), and operations are
//! `(+ a b)`, `(- a b)`, `(* a b)`, `(/ a b)`, `(neg a)`, `(sqrt a)`, `(sin a)`, `(cos a)`,
//! `(atan2 y x)`, `(exp a)`, `(ln a)`, `(abs a)`, `(max a b)`, `(min a b)`, `(< a b)`,
//! `(<= a b)`, `(finite a)` and `(select c a b)` (`a` where `c != 0`, else `b`).
//!
//! ```
//! use hmd_codegen::ir::simplify;
//! assert_eq!(simplify("(+ x 0)").unwrap(), "x");
//! assert_eq!(simplify("(* (sqrt 4) y)").unwrap(), "(* 2 y)");
//! ```

use std::collections::HashMap;
use std::fmt;

/// A node of the arena, an index smaller than the index of every node that uses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    /// The arena index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One scalar operation. Constants are stored as `f64` bits so nodes hash exactly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant (`f64::to_bits`; NaN canonicalized).
    Const(u64),
    /// The `n`-th input scalar of the graph (see [`Graph::inputs`]).
    Input(u32),
    /// `a + b`.
    Add(Id, Id),
    /// `a - b`.
    Sub(Id, Id),
    /// `a * b`.
    Mul(Id, Id),
    /// `a / b`.
    Div(Id, Id),
    /// `-a`.
    Neg(Id),
    /// `sqrt(a)`.
    Sqrt(Id),
    /// `sin(a)`.
    Sin(Id),
    /// `cos(a)`.
    Cos(Id),
    /// `atan2(y, x)`.
    Atan2(Id, Id),
    /// `exp(a)`.
    Exp(Id),
    /// `ln(a)`.
    Ln(Id),
    /// `|a|`.
    Abs(Id),
    /// `max(a, b)` (IEEE maxNum: a NaN operand yields the other one, like `f64::max`).
    Max(Id, Id),
    /// `min(a, b)` (IEEE minNum).
    Min(Id, Id),
    /// `1` if `a < b`, else `0`.
    Lt(Id, Id),
    /// `1` if `a <= b`, else `0`.
    Le(Id, Id),
    /// `1` if `a` is neither infinite nor NaN, else `0`.
    Finite(Id),
    /// `a` where `c != 0`, else `b` (compiled to a bit mask, never a branch).
    Select(Id, Id, Id),
}

/// The kind of an operation, for operation counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OpKind {
    /// Addition.
    Add,
    /// Subtraction.
    Sub,
    /// Multiplication.
    Mul,
    /// Division.
    Div,
    /// Negation.
    Neg,
    /// Square root.
    Sqrt,
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Two-argument arctangent.
    Atan2,
    /// Exponential.
    Exp,
    /// Logarithm.
    Ln,
    /// Absolute value.
    Abs,
    /// Maximum or minimum.
    MinMax,
    /// Comparison (`<`, `<=`, finite).
    Cmp,
    /// Select.
    Select,
}

impl OpKind {
    /// Every kind, in the order of the count tables.
    pub const ALL: [OpKind; 15] = [
        OpKind::Add,
        OpKind::Sub,
        OpKind::Mul,
        OpKind::Div,
        OpKind::Neg,
        OpKind::Sqrt,
        OpKind::Sin,
        OpKind::Cos,
        OpKind::Atan2,
        OpKind::Exp,
        OpKind::Ln,
        OpKind::Abs,
        OpKind::MinMax,
        OpKind::Cmp,
        OpKind::Select,
    ];

    /// Short lower-case name (`add`, `mul`, `sqrt`, ...).
    pub fn name(self) -> &'static str {
        match self {
            OpKind::Add => "add",
            OpKind::Sub => "sub",
            OpKind::Mul => "mul",
            OpKind::Div => "div",
            OpKind::Neg => "neg",
            OpKind::Sqrt => "sqrt",
            OpKind::Sin => "sin",
            OpKind::Cos => "cos",
            OpKind::Atan2 => "atan2",
            OpKind::Exp => "exp",
            OpKind::Ln => "ln",
            OpKind::Abs => "abs",
            OpKind::MinMax => "minmax",
            OpKind::Cmp => "cmp",
            OpKind::Select => "select",
        }
    }
}

/// Operation counts by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts(pub [u64; 15]);

impl Counts {
    /// The count of one kind.
    pub fn get(&self, kind: OpKind) -> u64 {
        self.0[kind as usize]
    }

    /// Adds one operation of `kind`.
    pub fn bump(&mut self, kind: OpKind) {
        self.0[kind as usize] += 1;
    }

    /// Total number of operations.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }

    /// Element-wise sum.
    pub fn plus(&self, other: &Counts) -> Counts {
        let mut c = *self;
        for (a, b) in c.0.iter_mut().zip(other.0) {
            *a += b;
        }
        c
    }
}

impl fmt::Display for Counts {
    /// `total N: add A, mul M, ...` listing the non-zero kinds.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "total {}", self.total())?;
        let mut first = true;
        for k in OpKind::ALL {
            let n = self.get(k);
            if n > 0 {
                write!(f, "{} {} {}", if first { ":" } else { "," }, k.name(), n)?;
                first = false;
            }
        }
        Ok(())
    }
}

impl Node {
    /// The operands, in order.
    pub fn args(&self) -> impl Iterator<Item = Id> {
        let (n, a) = match *self {
            Node::Const(_) | Node::Input(_) => (0, [Id(0); 3]),
            Node::Neg(a)
            | Node::Sqrt(a)
            | Node::Sin(a)
            | Node::Cos(a)
            | Node::Exp(a)
            | Node::Ln(a)
            | Node::Abs(a)
            | Node::Finite(a) => (1, [a, Id(0), Id(0)]),
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Atan2(a, b)
            | Node::Max(a, b)
            | Node::Min(a, b)
            | Node::Lt(a, b)
            | Node::Le(a, b) => (2, [a, b, Id(0)]),
            Node::Select(c, a, b) => (3, [c, a, b]),
        };
        a.into_iter().take(n)
    }

    /// The kind of operation (`None` for constants and inputs).
    pub fn kind(&self) -> Option<OpKind> {
        Some(match self {
            Node::Const(_) | Node::Input(_) => return None,
            Node::Add(..) => OpKind::Add,
            Node::Sub(..) => OpKind::Sub,
            Node::Mul(..) => OpKind::Mul,
            Node::Div(..) => OpKind::Div,
            Node::Neg(..) => OpKind::Neg,
            Node::Sqrt(..) => OpKind::Sqrt,
            Node::Sin(..) => OpKind::Sin,
            Node::Cos(..) => OpKind::Cos,
            Node::Atan2(..) => OpKind::Atan2,
            Node::Exp(..) => OpKind::Exp,
            Node::Ln(..) => OpKind::Ln,
            Node::Abs(..) => OpKind::Abs,
            Node::Max(..) | Node::Min(..) => OpKind::MinMax,
            Node::Lt(..) | Node::Le(..) | Node::Finite(..) => OpKind::Cmp,
            Node::Select(..) => OpKind::Select,
        })
    }

    /// The s-expression head (`+`, `sqrt`, ...), `None` for constants and inputs.
    pub fn head(&self) -> Option<&'static str> {
        Some(match self {
            Node::Const(_) | Node::Input(_) => return None,
            Node::Add(..) => "+",
            Node::Sub(..) => "-",
            Node::Mul(..) => "*",
            Node::Div(..) => "/",
            Node::Neg(..) => "neg",
            Node::Sqrt(..) => "sqrt",
            Node::Sin(..) => "sin",
            Node::Cos(..) => "cos",
            Node::Atan2(..) => "atan2",
            Node::Exp(..) => "exp",
            Node::Ln(..) => "ln",
            Node::Abs(..) => "abs",
            Node::Max(..) => "max",
            Node::Min(..) => "min",
            Node::Lt(..) => "<",
            Node::Le(..) => "<=",
            Node::Finite(..) => "finite",
            Node::Select(..) => "select",
        })
    }
}

/// The name of an input scalar: an array element `target[3]` or a plain scalar `x`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct InputName {
    /// Array (or scalar) name.
    pub array: String,
    /// Element index, `None` for a plain scalar.
    pub index: Option<usize>,
}

impl fmt::Display for InputName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "{}[{}]", self.array, i),
            None => write!(f, "{}", self.array),
        }
    }
}

/// The arena. Nodes are only ever appended, and every operand precedes its user, so the
/// arena order is a topological order and a deterministic schedule.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
    inputs: Vec<InputName>,
    input_ids: HashMap<InputName, Id>,
    /// Operations requested before folding, CSE and DCE: what the traced generic code
    /// executes (the "before" count).
    requested: Counts,
}

fn canon(x: f64) -> u64 {
    if x.is_nan() {
        f64::NAN.to_bits()
    } else {
        x.to_bits()
    }
}

fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes in the arena (live or not).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena is empty.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    /// The input scalars, indexed by [`Node::Input`].
    pub fn inputs(&self) -> &[InputName] {
        &self.inputs
    }

    /// Operation counts requested by the traced code, before any optimization.
    pub fn requested(&self) -> Counts {
        self.requested
    }

    /// The constant value of a node, if it is a constant.
    pub fn constant_value(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    /// The constant `x`.
    pub fn constant(&mut self, x: f64) -> Id {
        self.intern(Node::Const(canon(x)))
    }

    /// The input scalar with this name (the same id for the same name).
    pub fn input(&mut self, name: InputName) -> Id {
        if let Some(&id) = self.input_ids.get(&name) {
            return id;
        }
        let n = self.inputs.len() as u32;
        self.inputs.push(name.clone());
        let id = self.intern(Node::Input(n));
        self.input_ids.insert(name, id);
        id
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("IR arena exceeds u32::MAX nodes"));
        self.nodes.push(node);
        self.memo.insert(node, id);
        id
    }

    /// Adds an operation (counting it as requested), folding constants and applying the
    /// algebraic identities first; returns an existing node when one is equal.
    pub fn add(&mut self, node: Node) -> Id {
        if let Some(k) = node.kind() {
            self.requested.bump(k);
        }
        self.add_folded(node)
    }

    fn c(&self, id: Id) -> Option<f64> {
        self.constant_value(id)
    }

    fn is(&self, id: Id, v: f64) -> bool {
        self.c(id)
            .is_some_and(|x| x == v && x.is_sign_negative() == v.is_sign_negative())
    }

    /// Whether `id` is the constant zero of either sign.
    fn is_zero(&self, id: Id) -> bool {
        self.c(id) == Some(0.0)
    }

    fn add_folded(&mut self, node: Node) -> Id {
        use Node::*;
        // Constant subtrees: evaluate with the same f64 semantics as the runtime.
        if !matches!(node, Const(_) | Input(_)) {
            let vals: Vec<Option<f64>> = node.args().map(|a| self.c(a)).collect();
            if vals.iter().all(|v| v.is_some()) {
                let v: Vec<f64> = vals.into_iter().map(Option::unwrap).collect();
                let x = match node {
                    Add(..) => v[0] + v[1],
                    Sub(..) => v[0] - v[1],
                    Mul(..) => v[0] * v[1],
                    Div(..) => v[0] / v[1],
                    Neg(..) => -v[0],
                    Sqrt(..) => v[0].sqrt(),
                    Sin(..) => v[0].sin(),
                    Cos(..) => v[0].cos(),
                    Atan2(..) => v[0].atan2(v[1]),
                    Exp(..) => v[0].exp(),
                    Ln(..) => v[0].ln(),
                    Abs(..) => v[0].abs(),
                    Max(..) => v[0].max(v[1]),
                    Min(..) => v[0].min(v[1]),
                    Lt(..) => flag(v[0] < v[1]),
                    Le(..) => flag(v[0] <= v[1]),
                    Finite(..) => flag(v[0].is_finite()),
                    Select(..) => {
                        if v[0] != 0.0 {
                            v[1]
                        } else {
                            v[2]
                        }
                    }
                    Const(_) | Input(_) => unreachable!(),
                };
                return self.constant(x);
            }
        }
        match node {
            // x + 0 = x, 0 + x = x, x + (-y) = x - y, (-x) + y = y - x.
            Add(a, b) => {
                if self.is_zero(b) {
                    return a;
                }
                if self.is_zero(a) {
                    return b;
                }
                if let Neg(y) = self.node(b) {
                    return self.add_folded(Sub(a, y));
                }
                if let Neg(x) = self.node(a) {
                    return self.add_folded(Sub(b, x));
                }
                // x + (-c) = x - c (exact), so constants print positive.
                let (x, c) = if self.c(a).is_some() { (b, a) } else { (a, b) };
                if let Some(cv) = self.c(c).filter(|v| *v < 0.0) {
                    let pos = self.constant(-cv);
                    return self.intern(Sub(x, pos));
                }
                let (a, b) = (a.min(b), a.max(b));
                self.intern(Add(a, b))
            }
            // x - 0 = x, 0 - x = -x, x - (-y) = x + y, (-x) - y = -(x + y).
            Sub(a, b) => {
                if self.is_zero(b) {
                    return a;
                }
                if self.is_zero(a) {
                    return self.add_folded(Neg(b));
                }
                if let Neg(y) = self.node(b) {
                    return self.add_folded(Add(a, y));
                }
                if let Neg(x) = self.node(a) {
                    let s = self.add_folded(Add(x, b));
                    return self.add_folded(Neg(s));
                }
                // x - (-c) = x + c (exact).
                if let Some(cv) = self.c(b).filter(|v| *v < 0.0) {
                    let pos = self.constant(-cv);
                    return self.add_folded(Add(a, pos));
                }
                self.intern(Sub(a, b))
            }
            // x * 0 = 0, x * 1 = x, x * -1 = -x, (-x) * (-y) = x y, (-x) * y = -(x y).
            Mul(a, b) => {
                let (a, b) = if self.c(a).is_some() { (b, a) } else { (a, b) };
                if self.is_zero(b) {
                    return self.constant(0.0);
                }
                if self.is(b, 1.0) {
                    return a;
                }
                if self.is(b, -1.0) {
                    return self.add_folded(Neg(a));
                }
                match (self.node(a), self.node(b)) {
                    (Neg(x), Neg(y)) => return self.add_folded(Mul(x, y)),
                    (Neg(x), _) => {
                        let p = self.add_folded(Mul(x, b));
                        return self.add_folded(Neg(p));
                    }
                    (_, Neg(y)) => {
                        let p = self.add_folded(Mul(a, y));
                        return self.add_folded(Neg(p));
                    }
                    (_, Const(_)) => {
                        // (-c) * x = -(c x) keeps constants positive, so CSE sees more.
                        let cv = self.c(b).unwrap();
                        if cv < 0.0 {
                            let pos = self.constant(-cv);
                            let p = self.add_folded(Mul(a, pos));
                            return self.add_folded(Neg(p));
                        }
                    }
                    _ => {}
                }
                let (a, b) = (a.min(b), a.max(b));
                self.intern(Mul(a, b))
            }
            // x / 1 = x, x / -1 = -x, 0 / x = 0, x / 2^k = x * 2^-k (exact).
            Div(a, b) => {
                if self.is(b, 1.0) {
                    return a;
                }
                if self.is(b, -1.0) {
                    return self.add_folded(Neg(a));
                }
                if self.is_zero(a) {
                    return self.constant(0.0);
                }
                if let Some(cv) = self.c(b) {
                    let r = 1.0 / cv;
                    if cv != 0.0 && r.is_finite() && r * cv == 1.0 && is_power_of_two(cv) {
                        let r = self.constant(r);
                        return self.add_folded(Mul(a, r));
                    }
                }
                match (self.node(a), self.node(b)) {
                    (Neg(x), Neg(y)) => return self.add_folded(Div(x, y)),
                    (Neg(x), _) => {
                        let q = self.add_folded(Div(x, b));
                        return self.add_folded(Neg(q));
                    }
                    (_, Neg(y)) => {
                        let q = self.add_folded(Div(a, y));
                        return self.add_folded(Neg(q));
                    }
                    _ => {}
                }
                self.intern(Div(a, b))
            }
            // -(-x) = x, -(a - b) = b - a.
            Neg(a) => match self.node(a) {
                Neg(x) => x,
                Sub(x, y) => self.add_folded(Sub(y, x)),
                _ => self.intern(Neg(a)),
            },
            // abs(-x) = abs(x), abs(abs(x)) = abs(x).
            Abs(a) => match self.node(a) {
                Neg(x) => self.add_folded(Abs(x)),
                Abs(_) => a,
                _ => self.intern(Abs(a)),
            },
            // cos(-x) = cos(x), sin(-x) = -sin(x) (exact in IEEE and libm).
            Cos(a) => match self.node(a) {
                Neg(x) => self.add_folded(Cos(x)),
                _ => self.intern(Cos(a)),
            },
            Sin(a) => match self.node(a) {
                Neg(x) => {
                    let s = self.add_folded(Sin(x));
                    self.add_folded(Neg(s))
                }
                _ => self.intern(Sin(a)),
            },
            Max(a, b) | Min(a, b) => {
                if a == b {
                    return a;
                }
                let (x, y) = (a.min(b), a.max(b));
                self.intern(if matches!(node, Max(..)) {
                    Max(x, y)
                } else {
                    Min(x, y)
                })
            }
            // x < x is 0 also for NaN.
            Lt(a, b) if a == b => self.constant(0.0),
            Select(c, a, b) => {
                if let Some(cv) = self.c(c) {
                    return if cv != 0.0 { a } else { b };
                }
                if a == b {
                    return a;
                }
                self.intern(Select(c, a, b))
            }
            // finite(x) stays a node unless x is a constant: no IEEE-unsafe rewriting.
            other => self.intern(other),
        }
    }

    /// The live nodes (reachable from `outputs`) in arena order: the schedule.
    pub fn schedule(&self, outputs: &[Id]) -> Vec<Id> {
        let live = self.live(outputs);
        (0..self.nodes.len())
            .filter(|&i| live[i])
            .map(|i| Id(i as u32))
            .collect()
    }

    /// Liveness of every arena node with respect to `outputs` (dead-code elimination).
    pub fn live(&self, outputs: &[Id]) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        for o in outputs {
            live[o.index()] = true;
        }
        for i in (0..self.nodes.len()).rev() {
            if live[i] {
                for a in self.nodes[i].args() {
                    live[a.index()] = true;
                }
            }
        }
        live
    }

    /// Operation counts of the live nodes (after folding, CSE and DCE).
    pub fn counts(&self, outputs: &[Id]) -> Counts {
        let mut c = Counts::default();
        for id in self.schedule(outputs) {
            if let Some(k) = self.node(id).kind() {
                c.bump(k);
            }
        }
        c
    }

    /// The s-expression of `id` (shared subterms written out in full).
    pub fn to_sexpr(&self, id: Id) -> String {
        let mut s = String::new();
        self.write_sexpr(id, &mut s);
        s
    }

    fn write_sexpr(&self, id: Id, out: &mut String) {
        match self.node(id) {
            Node::Const(b) => out.push_str(&fmt_number(f64::from_bits(b))),
            Node::Input(n) => out.push_str(&self.inputs[n as usize].to_string()),
            node => {
                out.push('(');
                out.push_str(node.head().unwrap());
                for a in node.args() {
                    out.push(' ');
                    self.write_sexpr(a, out);
                }
                out.push(')');
            }
        }
    }

    /// Parses an s-expression (module docs) into the graph, with folding; symbols become
    /// inputs (`x`, or `a[3]` for an array element).
    pub fn parse(&mut self, text: &str) -> Result<Id, ParseError> {
        let tokens = tokenize(text);
        let mut pos = 0;
        let id = self.parse_expr(&tokens, &mut pos)?;
        if pos != tokens.len() {
            return Err(ParseError(format!(
                "unexpected `{}` after the expression",
                tokens[pos]
            )));
        }
        Ok(id)
    }

    fn parse_expr(&mut self, t: &[String], pos: &mut usize) -> Result<Id, ParseError> {
        let tok = t
            .get(*pos)
            .ok_or_else(|| ParseError("unexpected end of input".into()))?
            .clone();
        *pos += 1;
        if tok == ")" {
            return Err(ParseError("unexpected `)`".into()));
        }
        if tok != "(" {
            return Ok(self.parse_atom(&tok));
        }
        let head = t
            .get(*pos)
            .ok_or_else(|| ParseError("missing operator after `(`".into()))?
            .clone();
        *pos += 1;
        let mut args = Vec::new();
        while t.get(*pos).map(String::as_str) != Some(")") {
            if *pos >= t.len() {
                return Err(ParseError(format!("missing `)` for `({head}`")));
            }
            args.push(self.parse_expr(t, pos)?);
        }
        *pos += 1;
        let arity = |n: usize| -> Result<(), ParseError> {
            if args.len() == n {
                Ok(())
            } else {
                Err(ParseError(format!(
                    "`{head}` takes {n} operands, got {}",
                    args.len()
                )))
            }
        };
        use Node::*;
        let node = match head.as_str() {
            "+" | "-" | "*" | "/" | "atan2" | "max" | "min" | "<" | "<=" => {
                arity(2)?;
                let (a, b) = (args[0], args[1]);
                match head.as_str() {
                    "+" => Add(a, b),
                    "-" => Sub(a, b),
                    "*" => Mul(a, b),
                    "/" => Div(a, b),
                    "atan2" => Atan2(a, b),
                    "max" => Max(a, b),
                    "min" => Min(a, b),
                    "<" => Lt(a, b),
                    _ => Le(a, b),
                }
            }
            "neg" | "sqrt" | "sin" | "cos" | "exp" | "ln" | "abs" | "finite" => {
                arity(1)?;
                let a = args[0];
                match head.as_str() {
                    "neg" => Neg(a),
                    "sqrt" => Sqrt(a),
                    "sin" => Sin(a),
                    "cos" => Cos(a),
                    "exp" => Exp(a),
                    "ln" => Ln(a),
                    "abs" => Abs(a),
                    _ => Finite(a),
                }
            }
            "select" => {
                arity(3)?;
                Select(args[0], args[1], args[2])
            }
            other => return Err(ParseError(format!("unknown operator `{other}`"))),
        };
        Ok(self.add(node))
    }

    fn parse_atom(&mut self, tok: &str) -> Id {
        match tok {
            "inf" => return self.constant(f64::INFINITY),
            "-inf" => return self.constant(f64::NEG_INFINITY),
            "nan" => return self.constant(f64::NAN),
            _ => {}
        }
        if let Ok(x) = tok.parse::<f64>() {
            return self.constant(x);
        }
        if let Some(open) = tok.find('[') {
            if let Some(Ok(i)) = tok[open + 1..].strip_suffix(']').map(str::parse::<usize>) {
                return self.input(InputName {
                    array: tok[..open].to_string(),
                    index: Some(i),
                });
            }
        }
        self.input(InputName {
            array: tok.to_string(),
            index: None,
        })
    }
}

fn is_power_of_two(x: f64) -> bool {
    let a = x.abs();
    a.is_normal() && (a.to_bits() & ((1u64 << 52) - 1)) == 0
}

/// A number in the text form: shortest round-trip digits, integers without `.0`.
pub fn fmt_number(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        let s = format!("{x:?}");
        s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
    }
}

fn tokenize(text: &str) -> Vec<String> {
    text.replace('(', " ( ")
        .replace(')', " ) ")
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

/// An s-expression that does not parse.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("IR text: {0}")]
pub struct ParseError(pub String);

/// Parses `text` into a fresh graph (folding at insertion) and prints the result.
pub fn simplify(text: &str) -> Result<String, ParseError> {
    let mut g = Graph::new();
    let id = g.parse(text)?;
    Ok(g.to_sexpr(id))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(t: &str) -> String {
        simplify(t).unwrap()
    }

    #[test]
    fn identities() {
        assert_eq!(s("(+ x 0)"), "x");
        assert_eq!(s("(+ 0 x)"), "x");
        assert_eq!(s("(* x 1)"), "x");
        assert_eq!(s("(* 0 x)"), "0");
        assert_eq!(s("(- x 0)"), "x");
        assert_eq!(s("(- 0 x)"), "(neg x)");
        assert_eq!(s("(neg (neg x))"), "x");
        assert_eq!(s("(/ x 1)"), "x");
        assert_eq!(s("(/ x 4)"), "(* x 0.25)");
        assert_eq!(s("(/ x 3)"), "(/ x 3)");
        assert_eq!(s("(* x -1)"), "(neg x)");
    }

    #[test]
    fn finite_is_kept() {
        assert_eq!(s("(finite (* x 1))"), "(finite x)");
        assert_eq!(s("(finite (- x x))"), "(finite (- x x))");
        assert_eq!(s("(finite 3)"), "1");
        assert_eq!(s("(finite (/ 1 0))"), "0");
    }

    #[test]
    fn parse_errors() {
        assert!(simplify("(+ x)").is_err());
        assert!(simplify("(foo x)").is_err());
        assert!(simplify("(+ x y").is_err());
        assert!(simplify("x y").is_err());
    }
}
