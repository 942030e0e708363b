//! Emission of a recorded graph as straight-line Rust: dead nodes pruned,
//! nodes used more than once bound with `let`, single-use nodes inlined, and
//! parentheses only where precedence needs them.

use crate::graph::{Bin, Fun, Graph, Id, Node};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// Operation counts of one emitted function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Operations the traced code requested (before any simplification).
    pub traced: usize,
    /// Operation nodes after folding, identities and sharing.
    pub simplified: usize,
    /// Operation nodes the outputs depend on (after dead-node pruning): what runs.
    pub live: usize,
    /// `let` bindings emitted.
    pub lets: usize,
    /// Output entries written (structural zeros are not written).
    pub stores: usize,
}

impl std::ops::AddAssign for OpCounts {
    fn add_assign(&mut self, o: OpCounts) {
        self.traced += o.traced;
        self.simplified += o.simplified;
        self.live += o.live;
        self.lets += o.lets;
        self.stores += o.stores;
    }
}

/// One output: where to store it, and which node holds it.
pub struct Store {
    pub target: TokenStream,
    pub node: Id,
}

const ATOM: u8 = 10;
const UNARY: u8 = 9;
const MUL: u8 = 8;
const ADD: u8 = 7;

fn literal(v: f64) -> (TokenStream, u8) {
    if v.is_nan() {
        (quote!(f64::NAN), ATOM)
    } else if v.is_infinite() {
        if v > 0.0 {
            (quote!(f64::INFINITY), ATOM)
        } else {
            (quote!(f64::NEG_INFINITY), ATOM)
        }
    } else if v.is_sign_negative() {
        let l = Literal::f64_unsuffixed(-v);
        (quote!(-#l), UNARY)
    } else {
        let l = Literal::f64_unsuffixed(v);
        (quote!(#l), ATOM)
    }
}

struct Printer<'a> {
    graph: &'a Graph,
    inputs: &'a [TokenStream],
    bound: Vec<bool>,
}

impl Printer<'_> {
    fn var(i: Id) -> Ident {
        Ident::new(&format!("v{i}"), Span::call_site())
    }

    /// Node `i` as an operand: its variable if bound, else its expression.
    fn operand(&self, i: Id) -> (TokenStream, u8) {
        match self.graph.node(i) {
            Node::Const(b) => literal(f64::from_bits(b)),
            Node::Input(slot) => (self.inputs[slot as usize].clone(), ATOM),
            _ if self.bound[i as usize] => {
                let v = Self::var(i);
                (quote!(#v), ATOM)
            }
            _ => self.expr(i),
        }
    }

    fn wrapped(&self, i: Id, min: u8) -> TokenStream {
        let (t, p) = self.operand(i);
        if p < min { quote!((#t)) } else { t }
    }

    /// The defining expression of node `i`.
    fn expr(&self, i: Id) -> (TokenStream, u8) {
        match self.graph.node(i) {
            Node::Const(_) | Node::Input(_) => self.operand(i),
            Node::Un(Fun::Neg, a) => {
                let a = self.wrapped(a, UNARY);
                (quote!(-#a), UNARY)
            }
            Node::Un(f, a) => {
                let a = self.wrapped(a, ATOM);
                let m = Ident::new(f.method(), Span::call_site());
                (quote!(#a.#m()), ATOM)
            }
            Node::Powi(a, n) => {
                let a = self.wrapped(a, ATOM);
                let n = Literal::i32_unsuffixed(n);
                (quote!(#a.powi(#n)), ATOM)
            }
            Node::Powf(a, n) => {
                let a = self.wrapped(a, ATOM);
                let (n, _) = literal(f64::from_bits(n));
                (quote!(#a.powf(#n)), ATOM)
            }
            Node::Bin(Bin::Atan2, a, b) => {
                let a = self.wrapped(a, ATOM);
                let (b, _) = self.operand(b);
                (quote!(#a.atan2(#b)), ATOM)
            }
            Node::Bin(op, a, b) => {
                let p = if matches!(op, Bin::Add | Bin::Sub) {
                    ADD
                } else {
                    MUL
                };
                let l = self.wrapped(a, p);
                let r = self.wrapped(b, p + 1);
                let t = match op {
                    Bin::Add => quote!(#l + #r),
                    Bin::Sub => quote!(#l - #r),
                    Bin::Mul => quote!(#l * #r),
                    Bin::Div => quote!(#l / #r),
                    Bin::Rem => quote!(#l % #r),
                    Bin::Atan2 => unreachable!("handled above"),
                };
                (t, p)
            }
        }
    }
}

/// Statements computing `stores` from the graph. `inputs[slot]` is the
/// expression of input `slot`. Stores of the constant zero are left out:
/// the caller guarantees the destination is already zero.
pub fn statements(
    graph: &Graph,
    inputs: &[TokenStream],
    stores: &[Store],
) -> (TokenStream, OpCounts) {
    let stores: Vec<&Store> = stores
        .iter()
        .filter(|s| graph.constant(s.node) != Some(0.0))
        .collect();
    let live = graph.live(stores.iter().map(|s| s.node));
    let n = graph.nodes.len();
    let mut uses = vec![0u32; n];
    for s in &stores {
        uses[s.node as usize] += 1;
    }
    for (node, _) in graph.nodes.iter().zip(&live).filter(|(_, l)| **l) {
        for a in node.operands() {
            uses[a as usize] += 1;
        }
    }
    let is_op = |i: usize| graph.nodes[i].is_op();
    let bound: Vec<bool> = (0..n)
        .map(|i| live[i] && is_op(i) && uses[i] >= 2)
        .collect();
    let printer = Printer {
        graph,
        inputs,
        bound,
    };
    let mut body = TokenStream::new();
    let mut lets = 0;
    for i in 0..n {
        if printer.bound[i] {
            let v = Printer::var(i as Id);
            let (e, _) = printer.expr(i as Id);
            body.extend(quote!(let #v = #e;));
            lets += 1;
        }
    }
    for s in &stores {
        let target = &s.target;
        let (e, _) = printer.operand(s.node);
        body.extend(quote!(#target = #e;));
    }
    let counts = OpCounts {
        traced: graph.requested,
        simplified: (0..n).filter(|&i| is_op(i)).count(),
        live: (0..n).filter(|&i| live[i] && is_op(i)).count(),
        lets,
        stores: stores.len(),
    };
    (body, counts)
}
