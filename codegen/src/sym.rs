//! `Sym`: a `Copy` scalar that records every operation into the active
//! [`Trace`]'s graph. It implements `num_dual::DualNum<Primitive = f64>`, so the
//! generic kinematics run on `DualSVec<Sym, K>` and the derivatives num-dual
//! computes are recorded as well.
//!
//! Each node carries its value at the trace point because num-dual's
//! `re()` must return an `f64`. Comparisons (`PartialOrd`, `is_positive`, ...)
//! are answered from those values and recorded: code emitted from a trace that
//! compared would have one branch baked in, so the generator refuses it.
//! `==` is structural (the same node), as nalgebra's `Scalar` requires.

use crate::graph::{Bin, Comparison, Fun, Graph, Id, Node};
use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
use std::cell::RefCell;
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

thread_local! {
    static ACTIVE: RefCell<Option<Graph>> = const { RefCell::new(None) };
}

fn with_graph<R>(f: impl FnOnce(&mut Graph) -> R) -> R {
    ACTIVE.with(|g| {
        let mut g = g.borrow_mut();
        let graph = g
            .as_mut()
            .expect("a Sym was used outside a Trace: start one with Trace::start()");
        f(graph)
    })
}

/// The recording session of one thread. Start it, build inputs with
/// [`Trace::input`], run the generic code, then [`Trace::finish`] to take the graph.
pub struct Trace {
    _not_send: std::marker::PhantomData<*const ()>,
}

impl Trace {
    /// Start recording on this thread.
    ///
    /// # Panics
    /// If a trace is already active on this thread.
    pub fn start() -> Trace {
        ACTIVE.with(|g| {
            let mut g = g.borrow_mut();
            assert!(g.is_none(), "a Trace is already active on this thread");
            *g = Some(Graph::default());
        });
        Trace {
            _not_send: std::marker::PhantomData,
        }
    }

    /// Independent input number `slot`, with its value at the trace point.
    pub fn input(&self, slot: u32, value: f64) -> Sym {
        Sym(with_graph(|g| g.input(slot, value)))
    }

    /// Stop recording and take the graph.
    pub fn finish(self) -> Graph {
        let graph = ACTIVE.with(|g| g.borrow_mut().take());
        std::mem::forget(self);
        graph.expect("trace graph present")
    }
}

impl Drop for Trace {
    fn drop(&mut self) {
        ACTIVE.with(|g| g.borrow_mut().take());
    }
}

/// A traced scalar: a node of the active graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sym(pub Id);

impl Sym {
    pub fn constant(v: f64) -> Sym {
        Sym(with_graph(|g| g.konst(v)))
    }
    /// Value at the trace point.
    pub fn value(self) -> f64 {
        with_graph(|g| g.value(self.0))
    }
    /// The constant this node holds, if it is one.
    pub fn as_constant(self) -> Option<f64> {
        with_graph(|g| g.constant(self.0))
    }
    fn op(node: Node) -> Sym {
        Sym(with_graph(|g| g.op(node)))
    }
    fn un(f: Fun, a: Sym) -> Sym {
        Sym::op(Node::Un(f, a.0))
    }
    fn bin(op: Bin, a: Sym, b: Sym) -> Sym {
        Sym::op(Node::Bin(op, a.0, b.0))
    }
    fn compared() {
        let backtrace = std::backtrace::Backtrace::force_capture().to_string();
        with_graph(|g| g.comparisons.push(Comparison { backtrace }));
    }
}

macro_rules! binary_op {
    ($tr:ident, $m:ident, $atr:ident, $am:ident, $op:expr) => {
        impl $tr for Sym {
            type Output = Sym;
            fn $m(self, o: Sym) -> Sym {
                Sym::bin($op, self, o)
            }
        }
        impl $tr<&Sym> for Sym {
            type Output = Sym;
            fn $m(self, o: &Sym) -> Sym {
                Sym::bin($op, self, *o)
            }
        }
        impl $tr<Sym> for &Sym {
            type Output = Sym;
            fn $m(self, o: Sym) -> Sym {
                Sym::bin($op, *self, o)
            }
        }
        impl $tr<&Sym> for &Sym {
            type Output = Sym;
            fn $m(self, o: &Sym) -> Sym {
                Sym::bin($op, *self, *o)
            }
        }
        impl $tr<f64> for Sym {
            type Output = Sym;
            fn $m(self, o: f64) -> Sym {
                Sym::bin($op, self, Sym::constant(o))
            }
        }
        impl $tr<Sym> for f64 {
            type Output = Sym;
            fn $m(self, o: Sym) -> Sym {
                Sym::bin($op, Sym::constant(self), o)
            }
        }
        impl $atr for Sym {
            fn $am(&mut self, o: Sym) {
                *self = Sym::bin($op, *self, o)
            }
        }
        impl $atr<&Sym> for Sym {
            fn $am(&mut self, o: &Sym) {
                *self = Sym::bin($op, *self, *o)
            }
        }
        impl $atr<f64> for Sym {
            fn $am(&mut self, o: f64) {
                *self = Sym::bin($op, *self, Sym::constant(o))
            }
        }
    };
}
binary_op!(Add, add, AddAssign, add_assign, Bin::Add);
binary_op!(Sub, sub, SubAssign, sub_assign, Bin::Sub);
binary_op!(Mul, mul, MulAssign, mul_assign, Bin::Mul);
binary_op!(Div, div, DivAssign, div_assign, Bin::Div);
binary_op!(Rem, rem, RemAssign, rem_assign, Bin::Rem);

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym::un(Fun::Neg, self)
    }
}
impl Neg for &Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym::un(Fun::Neg, *self)
    }
}

impl Zero for Sym {
    fn zero() -> Sym {
        Sym::constant(0.0)
    }
    /// Structural: true only for the constant zero (never a traced comparison).
    fn is_zero(&self) -> bool {
        self.as_constant() == Some(0.0)
    }
}
impl One for Sym {
    fn one() -> Sym {
        Sym::constant(1.0)
    }
}
impl Num for Sym {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    fn from_str_radix(s: &str, radix: u32) -> Result<Sym, Self::FromStrRadixErr> {
        f64::from_str_radix(s, radix).map(Sym::constant)
    }
}
impl Signed for Sym {
    fn abs(&self) -> Sym {
        Sym::un(Fun::Abs, *self)
    }
    fn abs_sub(&self, o: &Sym) -> Sym {
        if *self <= *o { Sym::zero() } else { *self - *o }
    }
    fn signum(&self) -> Sym {
        Sym::un(Fun::Signum, *self)
    }
    fn is_positive(&self) -> bool {
        Sym::compared();
        self.value() > 0.0
    }
    fn is_negative(&self) -> bool {
        Sym::compared();
        self.value() < 0.0
    }
}
impl Inv for Sym {
    type Output = Sym;
    fn inv(self) -> Sym {
        Sym::un(Fun::Recip, self)
    }
}
impl Sum for Sym {
    fn sum<I: Iterator<Item = Sym>>(it: I) -> Sym {
        it.fold(Sym::zero(), |a, b| a + b)
    }
}
impl<'a> Sum<&'a Sym> for Sym {
    fn sum<I: Iterator<Item = &'a Sym>>(it: I) -> Sym {
        it.fold(Sym::zero(), |a, b| a + *b)
    }
}
impl Product for Sym {
    fn product<I: Iterator<Item = Sym>>(it: I) -> Sym {
        it.fold(Sym::one(), |a, b| a * b)
    }
}
impl FromPrimitive for Sym {
    fn from_i64(n: i64) -> Option<Sym> {
        Some(Sym::constant(n as f64))
    }
    fn from_u64(n: u64) -> Option<Sym> {
        Some(Sym::constant(n as f64))
    }
    fn from_f64(n: f64) -> Option<Sym> {
        Some(Sym::constant(n))
    }
}
impl From<f64> for Sym {
    fn from(v: f64) -> Sym {
        Sym::constant(v)
    }
}

impl PartialOrd for Sym {
    fn partial_cmp(&self, o: &Sym) -> Option<std::cmp::Ordering> {
        Sym::compared();
        self.value().partial_cmp(&o.value())
    }
}
impl PartialEq<f64> for Sym {
    fn eq(&self, o: &f64) -> bool {
        self.as_constant() == Some(*o)
    }
}
impl PartialOrd<f64> for Sym {
    fn partial_cmp(&self, o: &f64) -> Option<std::cmp::Ordering> {
        Sym::compared();
        self.value().partial_cmp(o)
    }
}
impl fmt::Display for Sym {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "n{}", self.0)
    }
}

impl DualStruct for Sym {
    type Real = f64;
    type Inner = Sym;
    fn re(&self) -> f64 {
        self.value()
    }
    fn from_inner(inner: &Sym) -> Sym {
        *inner
    }
}
impl Mappable<Sym> for Sym {
    type Output<O> = O;
    fn map_dual<M: Fn(Sym) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

macro_rules! unary {
    ($($m:ident => $f:ident),*) => { $(fn $m(&self) -> Sym { Sym::un(Fun::$f, *self) })* };
}

impl DualNum for Sym {
    type Primitive = f64;
    const NDERIV: usize = 0;
    type InnerDual = Sym;
    fn from_re(re: Sym) -> Sym {
        re
    }
    fn scale(self, factor: &Sym) -> Sym {
        self * *factor
    }
    unary!(recip => Recip, sqrt => Sqrt, cbrt => Cbrt, exp => Exp, exp2 => Exp2,
           exp_m1 => ExpM1, ln => Ln, log2 => Log2, log10 => Log10, ln_1p => Ln1p,
           sin => Sin, cos => Cos, tan => Tan, asin => Asin, acos => Acos, atan => Atan,
           sinh => Sinh, cosh => Cosh, tanh => Tanh, asinh => Asinh, acosh => Acosh,
           atanh => Atanh);
    fn powi(&self, n: i32) -> Sym {
        Sym::op(Node::Powi(self.0, n))
    }
    fn powf(&self, n: f64) -> Sym {
        Sym::op(Node::Powf(self.0, n.to_bits()))
    }
    fn log(&self, base: f64) -> Sym {
        self.ln() / base.ln()
    }
    fn sin_cos(&self) -> (Sym, Sym) {
        (self.sin(), self.cos())
    }
    fn atan2(&self, other: Sym) -> Sym {
        Sym::bin(Bin::Atan2, *self, other)
    }
    // Spherical Bessel functions by their closed forms (the kinematics never use them).
    fn sph_j0(&self) -> Sym {
        self.sin() / *self
    }
    fn sph_j1(&self) -> Sym {
        let r = self.recip();
        (self.sin() * r - self.cos()) * r
    }
    fn sph_j2(&self) -> Sym {
        let s2 = *self * *self;
        ((3.0 - s2) * self.sin() - 3.0 * *self * self.cos()) / (*self * s2)
    }
}

impl kinematics::Real for Sym {
    fn angle(y: Sym, x: Sym) -> Sym {
        Sym::bin(Bin::Atan2, y, x)
    }
}
