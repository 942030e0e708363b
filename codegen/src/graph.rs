//! The expression graph a trace records, and the simplifications applied as
//! each node is added: constant folding, algebraic identities, canonical
//! operand order and hash-consing (common subexpressions are shared).
//!
//! Simplifications depend only on the structure of the graph (which nodes
//! are constants), never on the numeric values carried for the trace point,
//! so the graph is the same whatever state the trace was taken at.

use Bin::{Add, Div, Mul, Sub};
use Fun::{Cos, Neg, Recip, Sin};
use std::collections::HashMap;

/// Index of a node.
pub type Id = u32;

/// Unary functions (f64 methods in emitted code, `Neg` as a prefix).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fun {
    Neg,
    Recip,
    Sqrt,
    Cbrt,
    Exp,
    Exp2,
    ExpM1,
    Ln,
    Log2,
    Log10,
    Ln1p,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Abs,
    Signum,
}

impl Fun {
    pub fn eval(self, x: f64) -> f64 {
        use Fun::*;
        match self {
            Neg => -x,
            Recip => x.recip(),
            Sqrt => x.sqrt(),
            Cbrt => x.cbrt(),
            Exp => x.exp(),
            Exp2 => x.exp2(),
            ExpM1 => x.exp_m1(),
            Ln => x.ln(),
            Log2 => x.log2(),
            Log10 => x.log10(),
            Ln1p => x.ln_1p(),
            Sin => x.sin(),
            Cos => x.cos(),
            Tan => x.tan(),
            Asin => x.asin(),
            Acos => x.acos(),
            Atan => x.atan(),
            Sinh => x.sinh(),
            Cosh => x.cosh(),
            Tanh => x.tanh(),
            Asinh => x.asinh(),
            Acosh => x.acosh(),
            Atanh => x.atanh(),
            Abs => x.abs(),
            Signum => x.signum(),
        }
    }

    /// Name of the `f64` method in emitted code.
    pub fn method(self) -> &'static str {
        use Fun::*;
        match self {
            Neg => "neg",
            Recip => "recip",
            Sqrt => "sqrt",
            Cbrt => "cbrt",
            Exp => "exp",
            Exp2 => "exp2",
            ExpM1 => "exp_m1",
            Ln => "ln",
            Log2 => "log2",
            Log10 => "log10",
            Ln1p => "ln_1p",
            Sin => "sin",
            Cos => "cos",
            Tan => "tan",
            Asin => "asin",
            Acos => "acos",
            Atan => "atan",
            Sinh => "sinh",
            Cosh => "cosh",
            Tanh => "tanh",
            Asinh => "asinh",
            Acosh => "acosh",
            Atanh => "atanh",
            Abs => "abs",
            Signum => "signum",
        }
    }
}

/// Binary operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Atan2,
}

impl Bin {
    pub fn eval(self, a: f64, b: f64) -> f64 {
        match self {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Rem => a % b,
            Bin::Atan2 => a.atan2(b),
        }
    }
}

/// One node. Constants are kept as bit patterns so nodes hash.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    Const(u64),
    Input(u32),
    Un(Fun, Id),
    Bin(Bin, Id, Id),
    Powi(Id, i32),
    Powf(Id, u64),
}

impl Node {
    /// Operands of the node.
    pub fn operands(self) -> impl Iterator<Item = Id> {
        let (a, b) = match self {
            Node::Const(_) | Node::Input(_) => (None, None),
            Node::Un(_, a) | Node::Powi(a, _) | Node::Powf(a, _) => (Some(a), None),
            Node::Bin(_, a, b) => (Some(a), Some(b)),
        };
        a.into_iter().chain(b)
    }

    /// Is this an operation (not a constant or an input)?
    pub fn is_op(self) -> bool {
        !matches!(self, Node::Const(_) | Node::Input(_))
    }
}

/// Where a comparison of traced values happened: the generated code would
/// bake in the branch taken at the trace point.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub backtrace: String,
}

/// The recorded graph, in topological order (operands before their users).
#[derive(Default)]
pub struct Graph {
    pub nodes: Vec<Node>,
    /// Value of each node at the trace point.
    pub values: Vec<f64>,
    index: HashMap<Node, Id>,
    /// Operations requested by the traced code, before any simplification.
    pub requested: usize,
    /// Comparisons of traced values (must be none for code to be emitted).
    pub comparisons: Vec<Comparison>,
}

impl Graph {
    pub fn value(&self, i: Id) -> f64 {
        self.values[i as usize]
    }

    pub fn node(&self, i: Id) -> Node {
        self.nodes[i as usize]
    }

    /// The constant held by node `i`, if it is one.
    pub fn constant(&self, i: Id) -> Option<f64> {
        match self.nodes[i as usize] {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    fn is(&self, i: Id, v: f64) -> bool {
        self.constant(i) == Some(v)
    }

    pub fn konst(&mut self, v: f64) -> Id {
        let v = if v == 0.0 { 0.0 } else { v }; // one zero: -0.0 folds to 0.0
        self.intern(Node::Const(v.to_bits()), v)
    }

    pub fn input(&mut self, slot: u32, value: f64) -> Id {
        self.intern(Node::Input(slot), value)
    }

    fn intern(&mut self, node: Node, value: f64) -> Id {
        if let Some(&i) = self.index.get(&node) {
            return i;
        }
        let i = Id::try_from(self.nodes.len()).expect("graph exceeds 2^32 nodes");
        self.nodes.push(node);
        self.values.push(value);
        self.index.insert(node, i);
        i
    }

    fn eval(&self, node: Node) -> f64 {
        let v = |i: Id| self.values[i as usize];
        match node {
            Node::Const(b) => f64::from_bits(b),
            Node::Input(_) => unreachable!("inputs are added with their value"),
            Node::Un(f, a) => f.eval(v(a)),
            Node::Bin(op, a, b) => op.eval(v(a), v(b)),
            Node::Powi(a, n) => v(a).powi(n),
            Node::Powf(a, n) => v(a).powf(f64::from_bits(n)),
        }
    }

    fn negated(&self, i: Id) -> Option<Id> {
        match self.nodes[i as usize] {
            Node::Un(Fun::Neg, x) => Some(x),
            _ => None,
        }
    }

    /// Add an operation requested by traced code, simplified.
    pub fn op(&mut self, node: Node) -> Id {
        self.requested += 1;
        self.simplify(node)
    }

    fn un(&mut self, f: Fun, a: Id) -> Id {
        self.simplify(Node::Un(f, a))
    }

    fn bin(&mut self, op: Bin, a: Id, b: Id) -> Id {
        self.simplify(Node::Bin(op, a, b))
    }

    /// `a + b` with a zero or a negated operand.
    fn rewrite_add(&mut self, a: Id, b: Id) -> Option<Id> {
        if self.is(a, 0.0) {
            return Some(b);
        }
        if self.is(b, 0.0) {
            return Some(a);
        }
        if let Some(nb) = self.negated(b) {
            return Some(self.bin(Sub, a, nb));
        }
        if let Some(na) = self.negated(a) {
            return Some(self.bin(Sub, b, na));
        }
        None
    }

    /// `a - b` of equal operands, with a zero or a negated operand.
    fn rewrite_sub(&mut self, a: Id, b: Id) -> Option<Id> {
        if a == b {
            return Some(self.konst(0.0));
        }
        if self.is(b, 0.0) {
            return Some(a);
        }
        if self.is(a, 0.0) {
            return Some(self.un(Neg, b));
        }
        if let Some(nb) = self.negated(b) {
            return Some(self.bin(Add, a, nb));
        }
        if let Some(na) = self.negated(a) {
            // -x - b = -(x + b)
            let s = self.bin(Add, na, b);
            return Some(self.un(Neg, s));
        }
        None
    }

    /// `a * b` with a 0, 1, -1 or negated operand; constants first and folded.
    fn rewrite_mul(&mut self, a: Id, b: Id) -> Option<Id> {
        if self.is(a, 0.0) || self.is(b, 0.0) {
            return Some(self.konst(0.0));
        }
        if self.is(a, 1.0) {
            return Some(b);
        }
        if self.is(b, 1.0) {
            return Some(a);
        }
        if self.is(a, -1.0) {
            return Some(self.un(Neg, b));
        }
        if self.is(b, -1.0) {
            return Some(self.un(Neg, a));
        }
        if let Some(na) = self.negated(a) {
            let m = self.bin(Mul, na, b);
            return Some(self.un(Neg, m));
        }
        if let Some(nb) = self.negated(b) {
            let m = self.bin(Mul, a, nb);
            return Some(self.un(Neg, m));
        }
        // constants first, so that c1 * (c2 * x) can fold
        if self.constant(b).is_some() {
            return Some(self.bin(Mul, b, a));
        }
        if let (Some(ca), Node::Bin(Mul, c2, x)) = (self.constant(a), self.node(b))
            && let Some(cb) = self.constant(c2)
        {
            let k = self.konst(ca * cb);
            return Some(self.bin(Mul, k, x));
        }
        None
    }

    /// `a / b` with a 0, 1, -1, equal or negated operand.
    fn rewrite_div(&mut self, a: Id, b: Id) -> Option<Id> {
        if self.is(a, 0.0) {
            return Some(self.konst(0.0));
        }
        if self.is(b, 1.0) {
            return Some(a);
        }
        if self.is(b, -1.0) {
            return Some(self.un(Neg, a));
        }
        if a == b {
            return Some(self.konst(1.0));
        }
        if let Some(na) = self.negated(a) {
            let m = self.bin(Div, na, b);
            return Some(self.un(Neg, m));
        }
        if let Some(nb) = self.negated(b) {
            let m = self.bin(Div, a, nb);
            return Some(self.un(Neg, m));
        }
        None
    }

    /// `-a` of a negation, a constant multiple or a difference.
    fn rewrite_neg(&mut self, a: Id) -> Option<Id> {
        if let Some(x) = self.negated(a) {
            return Some(x);
        }
        if let Node::Bin(Mul, c, x) = self.node(a)
            && let Some(cv) = self.constant(c)
        {
            let k = self.konst(-cv);
            return Some(self.bin(Mul, k, x));
        }
        if let Node::Bin(Sub, x, y) = self.node(a) {
            return Some(self.bin(Sub, y, x));
        }
        None
    }

    /// `1 / a` of a reciprocal.
    fn rewrite_recip(&mut self, a: Id) -> Option<Id> {
        if let Node::Un(Recip, x) = self.node(a) {
            return Some(x);
        }
        None
    }

    /// `sin(-x) = -sin(x)`: odd functions share the node of the argument.
    fn rewrite_sin(&mut self, a: Id) -> Option<Id> {
        if let Some(x) = self.negated(a) {
            let s = self.un(Sin, x);
            return Some(self.un(Neg, s));
        }
        None
    }

    /// `cos(-x) = cos(x)`: even functions share the node of the argument.
    fn rewrite_cos(&mut self, a: Id) -> Option<Id> {
        if let Some(x) = self.negated(a) {
            return Some(self.un(Cos, x));
        }
        None
    }

    fn simplify(&mut self, node: Node) -> Id {
        // constant folding
        if node.is_op() && node.operands().all(|i| self.constant(i).is_some()) {
            let v = self.eval(node);
            return self.konst(v);
        }
        let rewritten = match node {
            Node::Bin(Add, a, b) => self.rewrite_add(a, b),
            Node::Bin(Sub, a, b) => self.rewrite_sub(a, b),
            Node::Bin(Mul, a, b) => self.rewrite_mul(a, b),
            Node::Bin(Div, a, b) => self.rewrite_div(a, b),
            Node::Un(Neg, a) => self.rewrite_neg(a),
            Node::Un(Recip, a) => self.rewrite_recip(a),
            Node::Un(Sin, a) => self.rewrite_sin(a),
            Node::Un(Cos, a) => self.rewrite_cos(a),
            Node::Powi(a, n) => match n {
                0 => Some(self.konst(1.0)),
                1 => Some(a),
                2 => Some(self.bin(Mul, a, a)),
                -1 => Some(self.un(Recip, a)),
                _ => None,
            },
            _ => None,
        };
        if let Some(id) = rewritten {
            return id;
        }
        // canonical operand order for commutative operations (more sharing)
        let node = match node {
            Node::Bin(op @ (Add | Mul), a, b)
                if a > b && !(op == Mul && self.constant(a).is_some()) =>
            {
                Node::Bin(op, b, a)
            }
            other => other,
        };
        let v = self.eval(node);
        self.intern(node, v)
    }

    /// Mark the nodes the roots depend on; return the mark per node.
    pub fn live(&self, roots: impl IntoIterator<Item = Id>) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.into_iter().collect();
        while let Some(i) = stack.pop() {
            if std::mem::replace(&mut live[i as usize], true) {
                continue;
            }
            stack.extend(self.nodes[i as usize].operands());
        }
        live
    }

    /// Evaluate the live part of the graph at new input values (`inputs[slot]`):
    /// the generator's own check that the graph computes what was traced.
    pub fn evaluate(&self, inputs: &[f64]) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.nodes.len());
        for &node in &self.nodes {
            let x = match node {
                Node::Input(slot) => inputs[slot as usize],
                Node::Const(b) => f64::from_bits(b),
                Node::Un(f, a) => f.eval(v[a as usize]),
                Node::Bin(op, a, b) => op.eval(v[a as usize], v[b as usize]),
                Node::Powi(a, n) => f64::powi(v[a as usize], n),
                Node::Powf(a, n) => f64::powf(v[a as usize], f64::from_bits(n)),
            };
            v.push(x);
        }
        v
    }
}
