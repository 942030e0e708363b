//! The tracer and its simplifications, on small hand-checked expressions.

use codegen::emit::{Store, statements};
use codegen::graph::{Bin, Fun, Node};
use codegen::robot::trace_function;
use codegen::{GenerateError, Sym, Trace};
use num_dual::{DualNum, DualSVec};
use num_traits::{Signed, Zero};
use quote::quote;

fn emitted(f: impl FnOnce(&Trace) -> Vec<Sym>) -> (String, codegen::OpCounts) {
    let t = Trace::start();
    let outs = f(&t);
    let g = t.finish();
    let inputs = vec![quote!(x[0]), quote!(x[1]), quote!(x[2])];
    let stores: Vec<Store> = outs
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let k = proc_macro2::Literal::usize_unsuffixed(i);
            Store {
                target: quote!(y[#k]),
                node: s.0,
            }
        })
        .collect();
    let (ts, counts) = statements(&g, &inputs, &stores);
    (ts.to_string(), counts)
}

#[test]
fn identities_fold_away() {
    let t = Trace::start();
    let x = t.input(0, 0.3);
    let (zero, one) = (Sym::constant(0.0), Sym::constant(1.0));
    assert_eq!(x * one, x);
    assert_eq!(one * x, x);
    assert_eq!(x + zero, x);
    assert_eq!(zero + x, x);
    assert_eq!(x - zero, x);
    assert_eq!(x / one, x);
    assert!((x * zero).is_zero());
    assert!((zero / x).is_zero());
    assert!((x - x).is_zero());
    assert_eq!(-(-x), x);
    assert_eq!((x / x).as_constant(), Some(1.0));
    // constants fold
    assert_eq!(
        (Sym::constant(2.0) * Sym::constant(3.0) + 1.0).as_constant(),
        Some(7.0)
    );
    assert_eq!(Sym::constant(0.5).sin().as_constant(), Some(0.5f64.sin()));
    // scaling constants combine: 2 * (3 * x) = 6 * x
    assert_eq!(2.0 * (3.0 * x), 6.0 * x);
    // odd/even functions of -x share the nodes of x
    assert_eq!((-x).cos(), x.cos());
    assert_eq!((-x).sin(), -(x.sin()));
    let g = t.finish();
    assert_eq!(g.comparisons.len(), 0);
}

#[test]
fn common_subexpressions_are_shared_and_commutative_operands_canonical() {
    let t = Trace::start();
    let (x, y) = (t.input(0, 0.3), t.input(1, 0.4));
    assert_eq!(x * y, y * x);
    assert_eq!(x + y, y + x);
    assert_eq!(x.sin() * y, x.sin() * y);
    let before = t.input(2, 0.0).0;
    let _ = x.sin() * y; // already there: no new node
    let g = t.finish();
    assert_eq!(g.nodes.len() as u32, before + 1);
}

#[test]
fn dead_nodes_are_pruned_and_shared_values_bound_once() {
    let (code, counts) = emitted(|t| {
        let (x, y) = (t.input(0, 0.3), t.input(1, 0.4));
        let _unused = (x * y).exp() + y.ln();
        let s = x.sin();
        vec![s * y, s + y, x * 0.0]
    });
    assert_eq!(code.matches("sin").count(), 1, "{code}");
    assert!(!code.contains("exp") && !code.contains("ln"), "{code}");
    assert!(
        !code.contains("y [2]"),
        "a zero output is not stored: {code}"
    );
    assert_eq!(counts.live, 3); // sin, mul, add
    assert_eq!(counts.lets, 1);
    assert_eq!(counts.stores, 2);
}

#[test]
fn precedence_is_kept_in_emitted_expressions() {
    let (code, _) = emitted(|t| {
        let (x, y, z) = (t.input(0, 0.3), t.input(1, 0.4), t.input(2, 0.5));
        vec![(x + y) * z, x - (y - z), x / (y * z), -(x - z).sin()]
    });
    let code = code.replace(' ', "");
    assert!(code.contains("y[0]=x[2]*(x[0]+x[1]);"), "{code}");
    assert!(code.contains("y[1]=x[0]-(x[1]-x[2]);"), "{code}");
    assert!(code.contains("y[2]=x[0]/(x[1]*x[2]);"), "{code}");
    assert!(code.contains("y[3]=-(x[0]-x[2]).sin();"), "{code}");
}

#[test]
fn derivatives_through_num_dual_duals_are_recorded() {
    // d/dx sin(x) y = cos(x) y; d/dy = sin(x)
    let t = Trace::start();
    let x = DualSVec::<Sym, 2>::from_re(t.input(0, 0.3)).derivative(0);
    let y = DualSVec::<Sym, 2>::from_re(t.input(1, 0.4)).derivative(1);
    let f = x.sin() * y;
    let e = f.eps.unwrap_generic(nalgebra::Const::<2>, nalgebra::U1);
    let g = t.finish();
    let v = g.evaluate(&[0.7, -1.1]);
    assert!((v[f.re.0 as usize] - 0.7f64.sin() * -1.1).abs() < 1e-15);
    assert!((v[e[0].0 as usize] - 0.7f64.cos() * -1.1).abs() < 1e-15);
    assert!((v[e[1].0 as usize] - 0.7f64.sin()).abs() < 1e-15);
    // no comparisons were needed
    assert!(g.comparisons.is_empty());
    assert!(matches!(g.node(e[1].0), Node::Un(Fun::Sin, _)));
    let _ = Bin::Add;
}

#[test]
fn a_comparison_of_traced_values_is_refused() {
    let g = kinematics::Geometry::from_toml(
        include_str!("../../robots/n5_unequal.toml"),
        "robots/n5_unequal.toml",
    )
    .unwrap();
    // abs() of a dual asks whether the value is positive: a branch
    let r = trace_function(
        "branchy",
        &g,
        |s| DualSVec::<Sym, 1>::from_re(s.psi[0]).derivative(0).abs(),
        |_| vec![],
    );
    match r {
        Err(GenerateError::Comparison {
            function, count, ..
        }) => {
            assert_eq!(function, "branchy");
            assert_eq!(count, 1);
        }
        other => panic!(
            "expected a refusal, got {:?}",
            other.map(|(t, _)| t.to_string())
        ),
    }
    let r = trace_function(
        "branchy2",
        &g,
        |s| {
            if s.psi[0] > s.psi[1] {
                s.psi[0]
            } else {
                s.psi[1]
            }
        },
        |_| vec![],
    );
    assert!(matches!(r, Err(GenerateError::Comparison { .. })));
    // the kinematics themselves compare nothing
    let ok = trace_function(
        "bundle",
        &g,
        |s| {
            kinematics::bundle::bundle(
                &g,
                kinematics::Config::Straddle { i_fe: 2, n_c: 3 },
                s,
                &kinematics::ForwardAd,
            )
        },
        |_| vec![],
    );
    assert!(ok.is_ok());
    let _ = Signed::is_positive(&1.0f64);
}

#[test]
#[should_panic(expected = "already active")]
fn nested_traces_are_refused() {
    let _a = Trace::start();
    let _b = Trace::start();
}
