//! The scalar IR: an arena of nodes in topological order with hash-consing, constant
//! folding and algebraic identities applied when a node is added, dead-code elimination
//! from the outputs and a deterministic schedule.
//!
//! Text form (s-expressions, used by the unit tests): constants are numbers (`0`, `-1.5`,
//! `1e-12`, `inf`, `-inf`, `nan`), inputs are symbols (`x`, `target[3]`), and operations are
//! `(head operand...)` with the heads of the operation table ([`OPS`], module `ops`):
//! `(+ a b)`, `(- a b)`, `(* a b)`, `(/ a b)`, `(neg a)`, `(sqrt a)`, `(sin a)`, `(cos a)`,
//! `(atan2 y x)`, `(exp a)`, `(ln a)`, `(abs a)`, `(max a b)`, `(min a b)`, `(< a b)`,
//! `(<= a b)`, `(finite a)` and `(select c a b)` (`a` where `c != 0`, else `b`).
//!
//! ```
//! use hmd_codegen::ir::simplify;
//! assert_eq!(simplify("(+ x 0)").unwrap(), "x");
//! assert_eq!(simplify("(* (sqrt 4) y)").unwrap(), "(* 2 y)");
//! ```

mod ops;

pub(crate) use ops::fill;
pub use ops::{c_f32, rust_f32, Node, OpInfo, Spelling, OPS};
use std::cell::Cell;
use std::collections::HashMap;
use std::fmt;

/// A node of the arena, an index smaller than the index of every node that uses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(u32);

impl Id {
    /// The arena index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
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
pub struct Counts([u64; 15]);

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
    /// The counting category (`None` for constants and inputs).
    pub fn kind(&self) -> Option<OpKind> {
        self.info().map(|i| i.kind)
    }

    /// The s-expression head (`+`, `sqrt`, ...), `None` for constants and inputs.
    pub fn head(&self) -> Option<&'static str> {
        self.info().map(|i| i.head)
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
        if node.info().is_some() && node.args().all(|a| self.c(a).is_some()) {
            let x = node
                .eval(|a| self.c(a).expect("checked constant"))
                .expect("an operation");
            return self.constant(x);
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

    /// Whether each arena node (by index) is never NaN, whatever the inputs: constants
    /// other than NaN, comparison and finiteness flags (0 or 1), `max`/`min` with such an
    /// operand (IEEE maxNum yields the other operand of a NaN), and `abs`, `neg` and
    /// `select` of such values. Arithmetic is never counted (`inf - inf`, `0 * inf`).
    ///
    /// The emitters read it to drop the NaN test of `max`/`min` where one operand is
    /// never NaN: the status bound's maxima all have one (a constant floor, or a running
    /// maximum that starts at 0), 167 of them in the paper arm's order-3 IK.
    pub fn never_nan(&self) -> Vec<bool> {
        let mut never = vec![false; self.nodes.len()];
        for (i, node) in self.nodes.iter().enumerate() {
            // Operands precede their users in the arena (topological order).
            let nn = |a: Id| never[a.index()];
            never[i] = match *node {
                Node::Const(b) => !f64::from_bits(b).is_nan(),
                Node::Lt(..) | Node::Le(..) | Node::Finite(_) => true,
                Node::Max(a, b) | Node::Min(a, b) => nn(a) || nn(b),
                Node::Abs(a) | Node::Neg(a) => nn(a),
                Node::Select(_, a, b) => nn(a) && nn(b),
                _ => false,
            };
        }
        never
    }

    /// The operands of a `max` or `min` node with one that is never NaN first (`never`
    /// from [`Graph::never_nan`]), or `None` where neither is known to be: then
    /// `max(a, b)` is one compare of `b` with `a` that keeps `a` where unordered (x86's
    /// `maxsd b, a`), without a NaN test.
    pub fn ordered_first(&self, never: &[bool], id: Id) -> Option<(Id, Id)> {
        match self.node(id) {
            Node::Max(a, b) | Node::Min(a, b) => {
                if never[a.index()] {
                    Some((a, b))
                } else if never[b.index()] {
                    Some((b, a))
                } else {
                    None
                }
            }
            _ => None,
        }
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
        let node = match Node::from_head(&head, &args) {
            Some(Ok(node)) => node,
            Some(Err(n)) => {
                return Err(ParseError(format!(
                    "`{head}` takes {n} operands, got {}",
                    args.len()
                )))
            }
            None => return Err(ParseError(format!("unknown operator `{head}`"))),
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

/// A status word written with integer operations: `constant | bit << shift | ...` where
/// every bit is a [`Bool`] of comparison nodes (value `0` or `1`). See [`Graph::bit_word`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BitWord {
    /// Bits that are always set.
    pub constant: u32,
    /// `(shift, bit)`: bit `shift` is set when `bit` is `1`.
    pub bits: Vec<(u32, Bool)>,
}

/// A value that is `0` or `1` by its construction from comparison flags, in the arithmetic
/// the runtime assembles its status bits with (see [`Graph::bit_word`]).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Bool {
    /// A comparison or finiteness node.
    Flag(Id),
    /// `1 - x`.
    Not(Box<Bool>),
    /// `x y ...`, a product of at least two factors, none of them an `And`.
    And(Vec<Bool>),
    /// `x + (1 - x) y` (either order of the product's operands).
    Or(Box<Bool>, Box<Bool>),
}

impl Bool {
    /// Every flag the value reads, in order of appearance (repeats kept).
    pub fn flags(&self, out: &mut Vec<Id>) {
        match self {
            Bool::Flag(f) => out.push(*f),
            Bool::Not(x) => x.flags(out),
            Bool::And(xs) => xs.iter().for_each(|x| x.flags(out)),
            Bool::Or(a, b) => {
                a.flags(out);
                b.flags(out);
            }
        }
    }

    /// The value for flags valued by `flag`.
    pub fn eval(&self, flag: &impl Fn(Id) -> bool) -> bool {
        match self {
            Bool::Flag(f) => flag(*f),
            Bool::Not(x) => !x.eval(flag),
            Bool::And(xs) => xs.iter().all(|x| x.eval(flag)),
            Bool::Or(a, b) => a.eval(flag) || b.eval(flag),
        }
    }

    /// The value as an expression of integer operations on `0` / `1` values: `flag(f)`
    /// spells a flag, `lit(n)` a literal; `&`, `|`, and `^ 1` for the negation.
    pub fn render(&self, flag: &impl Fn(Id) -> String, lit: &impl Fn(u32) -> String) -> String {
        match self {
            Bool::Flag(f) => flag(*f),
            Bool::Not(x) => format!("({} ^ {})", x.render(flag, lit), lit(1)),
            Bool::And(xs) => {
                let xs: Vec<String> = xs.iter().map(|x| x.render(flag, lit)).collect();
                format!("({})", xs.join(" & "))
            }
            Bool::Or(a, b) => format!("({} | {})", a.render(flag, lit), b.render(flag, lit)),
        }
    }

    /// A product of `factors` (flattened by [`Graph::flag_product`]): the factor itself
    /// where there is one.
    fn and(mut factors: Vec<Bool>) -> Bool {
        if factors.len() == 1 {
            factors.pop().expect("one factor")
        } else {
            Bool::And(factors)
        }
    }
}

impl BitWord {
    /// The word as an expression of integer operations: `flag(f)` spells the `u32` value
    /// (0 or 1) of a flag, `lit(n)` a `u32` literal; terms are joined by `|` (each bit
    /// by [`Bool::render`]), and bits above the first shifted with `<<`.
    pub fn render(&self, flag: impl Fn(Id) -> String, lit: impl Fn(u32) -> String) -> String {
        let mut terms = Vec::new();
        for (shift, bit) in &self.bits {
            let x = bit.render(&flag, &lit);
            terms.push(if *shift == 0 {
                x
            } else {
                format!("({x} << {shift})")
            });
        }
        if self.constant != 0 || terms.is_empty() {
            terms.push(lit(self.constant));
        }
        terms.join(" | ")
    }

    /// Every flag the word reads (repeats kept).
    pub fn flags(&self) -> Vec<Id> {
        let mut out = Vec::new();
        for (_, bit) in &self.bits {
            bit.flags(&mut out);
        }
        out
    }
}

impl Graph {
    /// The value `id` as a [`BitWord`] when it is a sum of powers of two, each times a
    /// [`Bool`] and each with a different bit (so that the sum is the bitwise or): the form
    /// of the runtime's status words, `reachable + 2 regular (accurate + (1 - accurate)
    /// near) + ...`. Exact: on values 0 and 1, `1 - x`, products and `x + (1 - x) y` are
    /// the negation, the and and the or. `None` for any other value.
    pub fn bit_word(&self, id: Id) -> Option<BitWord> {
        let mut word = BitWord {
            constant: 0,
            bits: Vec::new(),
        };
        let mut used = 0u64;
        // Each step of the recognition spends one unit: a DAG of shared products (f2 = f1
        // f1, f3 = f2 f2, ...) would otherwise unfold into a tree of exponential size.
        let budget = Cell::new(WORD_BUDGET);
        self.word_terms(id, &mut word, &mut used, &budget)?;
        Some(word)
    }

    fn word_terms(
        &self,
        id: Id,
        word: &mut BitWord,
        used: &mut u64,
        budget: &Cell<usize>,
    ) -> Option<()> {
        spend(budget)?;
        let mask = if let Some(v) = self.c(id) {
            let bits = small_word(v)?;
            word.constant |= bits;
            u64::from(bits)
        } else {
            // A sum is one bit when it is an or, else a sum of terms.
            let (shift, factors) = match self.node(id) {
                Node::Add(a, b) => match self.bool_of(id, budget) {
                    Some(bit) => (0, vec![bit]),
                    None => {
                        self.word_terms(a, word, used, budget)?;
                        return self.word_terms(b, word, used, budget);
                    }
                },
                _ => self.flag_product(id, budget)?,
            };
            let mask = 1u64 << shift;
            if factors.is_empty() {
                word.constant |= 1 << shift;
            } else {
                word.bits.push((shift, Bool::and(factors)));
            }
            mask
        };
        if *used & mask != 0 {
            return None;
        }
        *used |= mask;
        Some(())
    }

    /// `(shift, factors)` when `id` is `2^shift` times a product of [`Bool`]s (none of
    /// them an `And`: products are flattened).
    fn flag_product(&self, id: Id, budget: &Cell<usize>) -> Option<(u32, Vec<Bool>)> {
        spend(budget)?;
        match self.node(id) {
            Node::Const(_) => {
                let v = self.c(id)?;
                let bits = small_word(v)?;
                (bits.is_power_of_two()).then(|| (bits.trailing_zeros(), Vec::new()))
            }
            Node::Mul(a, b) => {
                let (sa, mut fa) = self.flag_product(a, budget)?;
                let (sb, fb) = self.flag_product(b, budget)?;
                fa.extend(fb);
                let shift = sa + sb;
                (shift < 32).then_some((shift, fa))
            }
            _ => Some((0, vec![self.bool_of(id, budget)?])),
        }
    }

    /// `id` as a [`Bool`]: a flag, `1 - x`, a product of such values, or `x + (1 - x) y`.
    fn bool_of(&self, id: Id, budget: &Cell<usize>) -> Option<Bool> {
        spend(budget)?;
        match self.node(id) {
            n if matches!(n.info().map(|i| i.c), Some(Spelling::Flag(_))) => Some(Bool::Flag(id)),
            Node::Sub(one, x) if self.is(one, 1.0) => {
                Some(Bool::Not(Box::new(self.bool_of(x, budget)?)))
            }
            Node::Mul(..) => match self.flag_product(id, budget)? {
                (0, factors) if !factors.is_empty() => Some(Bool::and(factors)),
                _ => None,
            },
            Node::Add(a, b) => self
                .or_of(a, b, budget)
                .or_else(|| self.or_of(b, a, budget)),
            _ => None,
        }
    }

    /// `a + rest` as `a | y` when `rest` is `(1 - a) y` (either order), `a` and `y`
    /// [`Bool`]s.
    fn or_of(&self, a: Id, rest: Id, budget: &Cell<usize>) -> Option<Bool> {
        spend(budget)?;
        let Node::Mul(p, q) = self.node(rest) else {
            return None;
        };
        let not_a =
            |x: Id| matches!(self.node(x), Node::Sub(one, y) if y == a && self.is(one, 1.0));
        let y = match (not_a(p), not_a(q)) {
            (true, _) => q,
            (_, true) => p,
            _ => return None,
        };
        Some(Bool::Or(
            Box::new(self.bool_of(a, budget)?),
            Box::new(self.bool_of(y, budget)?),
        ))
    }
}

/// Steps [`Graph::bit_word`] may take on one word (the 3C and OPW status words take at most
/// 96, with runtime axes or parameters).
const WORD_BUDGET: usize = 4096;

/// One step of [`Graph::bit_word`]'s budget: `None` once it is spent.
fn spend(budget: &Cell<usize>) -> Option<()> {
    let left = budget.get().checked_sub(1)?;
    budget.set(left);
    Some(())
}

/// `v` as a `u32` when it is a non-negative integer below `2^32`.
fn small_word(v: f64) -> Option<u32> {
    ((0.0..4_294_967_296.0).contains(&v) && v.fract() == 0.0).then_some(v as u32)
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

    /// The never-NaN analysis against evaluation: for every node of a graph mixing the
    /// operations, a node called never NaN is not NaN for inputs that include NaN,
    /// infinities and zeros of both signs; and the analysis finds what it should.
    #[test]
    fn never_nan_holds_for_every_input() {
        let mut g = Graph::new();
        let exprs = [
            "(max (abs x) 1)",
            "(min (max 0 (abs y)) (max (abs x) 1))",
            "(max x y)",
            "(max (* x y) (< x y))",
            "(select (< x y) (max x 2) (neg (min y 0)))",
            "(select (< x y) x 2)",
            "(abs (- (max x 0) (max y 0)))",
            "(max (/ 1 x) (finite y))",
            "(neg (sqrt (max x 0)))",
        ];
        let roots: Vec<Id> = exprs.iter().map(|e| g.parse(e).unwrap()).collect();
        let never = g.never_nan();
        let expect = [true, true, false, true, true, false, false, true, false];
        for ((e, r), want) in exprs.iter().zip(&roots).zip(expect) {
            assert_eq!(never[r.index()], want, "{e}");
        }
        let specials = [
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            0.0,
            -0.0,
            1.5,
            -2.0,
        ];
        for &x in &specials {
            for &y in &specials {
                let mut v = vec![0.0; g.len()];
                for i in 0..g.len() {
                    let id = Id(i as u32);
                    v[i] = match g.node(id) {
                        Node::Const(b) => f64::from_bits(b),
                        Node::Input(n) => [x, y][n as usize],
                        node => node.eval(|a| v[a.index()]).unwrap(),
                    };
                    if never[i] {
                        assert!(!v[i].is_nan(), "{} at x = {x}, y = {y}", g.to_sexpr(id));
                    }
                }
            }
        }
        // The operand order for the emitters: the never-NaN one first.
        let m = g.parse("(max x (max (abs y) 1))").unwrap();
        let both = g.parse("(max x y)").unwrap();
        let never = g.never_nan();
        let x = g.parse("x").unwrap();
        let floor = g.parse("(max (abs y) 1)").unwrap();
        assert_eq!(g.ordered_first(&never, m), Some((floor, x)));
        assert_eq!(g.ordered_first(&never, both), None);
        assert_eq!(g.ordered_first(&never, x), None);
    }

    #[test]
    fn finite_is_kept() {
        assert_eq!(s("(finite (* x 1))"), "(finite x)");
        assert_eq!(s("(finite (- x x))"), "(finite (- x x))");
        assert_eq!(s("(finite 3)"), "1");
        assert_eq!(s("(finite (/ 1 0))"), "0");
    }

    /// Every row of the operation table prints and parses back to the same node, and its
    /// head and arity are those the table states.
    #[test]
    fn op_table_round_trips_text_form() {
        for op in OPS {
            let mut g = Graph::new();
            let args: Vec<Id> = ["x", "y", "z"][..op.arity]
                .iter()
                .map(|n| {
                    g.input(InputName {
                        array: n.to_string(),
                        index: None,
                    })
                })
                .collect();
            let node = Node::from_head(op.head, &args).unwrap().unwrap();
            assert_eq!(node.info(), Some(op));
            assert_eq!(node.args().collect::<Vec<_>>(), args);
            let id = g.add(node);
            let text = g.to_sexpr(id);
            assert_eq!(
                text,
                format!("({} {})", op.head, ["x", "y", "z"][..op.arity].join(" "))
            );
            let back = g.parse(&text).unwrap();
            assert_eq!(back, id, "{text}");
            assert_eq!(g.node(back), node);
            // A wrong arity is refused with the table's arity.
            assert_eq!(
                Node::from_head(op.head, &args[..op.arity - 1]),
                Some(Err(op.arity))
            );
        }
        assert_eq!(Node::from_head("nope", &[]), None);
    }

    #[test]
    fn status_sums_are_bit_words() {
        let mut g = Graph::new();
        let w = g
            .parse("(+ (+ (< x 1) (* 2 (<= y 1))) (* 8 (* (finite x) (finite y))))")
            .unwrap();
        let flags: Vec<Id> = ["(< x 1)", "(<= y 1)", "(finite x)", "(finite y)"]
            .iter()
            .map(|t| g.parse(t).unwrap())
            .collect();
        let word = g.bit_word(w).unwrap();
        assert_eq!(word.constant, 0);
        let mut bits = word.bits.clone();
        bits.sort();
        let f = |i: usize| Bool::Flag(flags[i]);
        assert_eq!(
            bits,
            vec![(0, f(0)), (1, f(1)), (3, Bool::And(vec![f(2), f(3)]))]
        );
        // A constant bit, and sums that are not bitwise ors.
        let c = g.parse("(+ 4 (< x 1))").unwrap();
        assert_eq!(g.bit_word(c).unwrap().constant, 4);
        for t in [
            "(+ (< x 1) (< y 1))",
            "(* 3 (< x 1))",
            "(+ x (< x 1))",
            "(+ 0.5 (< x 1))",
        ] {
            let id = g.parse(t).unwrap();
            assert_eq!(g.bit_word(id), None, "{t}");
        }
    }

    #[test]
    fn status_words_with_or_and_not_are_bit_words() {
        // The runtime's 3C status word: regular unless inaccurate and nearer the
        // singular set, nondegenerate unless inaccurate and nearer the degenerate set.
        let names = ["r", "g", "a", "n", "d", "f"];
        let flag = |x: &str| format!("(< {x} 1)");
        let [r, gr, a, n, d, f] = names.map(flag);
        let t = format!(
            "(+ (+ (+ {r} (* 2 (* {gr} (+ {a} (* {n} (- 1 {a})))))) \
             (* 4 (* {d} (+ {a} (* (- 1 {a}) (- 1 {n})))))) (* 8 {f}))"
        );
        let mut g = Graph::new();
        let w = g.parse(&t).unwrap();
        let word = g.bit_word(w).unwrap_or_else(|| panic!("not a word: {t}"));
        let ids: Vec<Id> = names.iter().map(|x| g.parse(&flag(x)).unwrap()).collect();
        assert_eq!(word.flags().len(), 8, "{word:?}");
        // Every assignment of the six flags: the word's bits equal the graph's value.
        for m in 0u32..64 {
            let on = |id: Id| m >> ids.iter().position(|&x| x == id).unwrap() & 1 == 1;
            let mut bits = word.constant;
            for (shift, bit) in &word.bits {
                bits |= u32::from(bit.eval(&on)) << shift;
            }
            // Flag i is `(< x_i 1)`: x_i = 0 sets it, 2 clears it.
            let mut v = vec![0.0; g.len()];
            for i in 0..=w.index() {
                v[i] = match g.node(Id(i as u32)) {
                    Node::Const(b) => f64::from_bits(b),
                    Node::Input(n) => {
                        let name = &g.inputs()[n as usize].array;
                        let k = names.iter().position(|x| x == name).unwrap();
                        if m >> k & 1 == 1 {
                            0.0
                        } else {
                            2.0
                        }
                    }
                    node => node.eval(|a| v[a.index()]).unwrap(),
                };
            }
            assert_eq!(f64::from(bits), v[w.index()], "flags {m:06b}");
        }
        // A product shared at every level (f2 = f1 f1, f3 = f2 f2, ...) would unfold
        // into 2^40 factors: the recognition gives up on its budget instead.
        let mut p = g.parse("(< x 1)").unwrap();
        for _ in 0..40 {
            p = g.add(Node::Mul(p, p));
        }
        assert_eq!(g.bit_word(p), None);
        // Sums that look like an or but are not one.
        for t in [
            "(+ (< x 1) (* (- 1 (< y 1)) (< z 1)))",
            "(+ (< x 1) (* (- 2 (< x 1)) (< z 1)))",
            "(+ (< x 1) (* (- 1 (< x 1)) z))",
            "(- 1 x)",
        ] {
            let id = g.parse(t).unwrap();
            assert_eq!(g.bit_word(id), None, "{t}");
        }
    }

    #[test]
    fn parse_errors() {
        assert!(simplify("(+ x)").is_err());
        assert!(simplify("(foo x)").is_err());
        assert!(simplify("(+ x y").is_err());
        assert!(simplify("x y").is_err());
    }
}
