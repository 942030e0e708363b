//! Generation of one robot's module: every configuration's bundle function,
//! the head adaptive motion's function, and the `RobotKinematics` impl.

use crate::emit::{OpCounts, Store, statements};
use crate::graph::Graph;
use crate::sym::{Sym, Trace};
use kinematics::bundle::{
    BundleOf, HeadBundleOf, StateOf, StaticsOf, bundle, head_bundle, statics, statics_from_rear,
};
use kinematics::quantities::{BUNDLE, Entries, HEAD, Layout, Quantity, STATICS};
use kinematics::{Config, ForwardAd, Geometry, all_configs};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// Why code was not emitted.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error(
        "{function}: the traced kinematics compared traced values {count} time(s); the emitted code would bake in the branch taken at the trace point. First comparison:\n{backtrace}"
    )]
    Comparison {
        function: String,
        count: usize,
        backtrace: String,
    },
    #[error("{function}: generated code does not parse: {message}")]
    Parse { function: String, message: String },
}

/// What was emitted for one function.
#[derive(Clone, Debug)]
pub struct FunctionReport {
    pub name: String,
    pub counts: OpCounts,
    /// Lines of the function after formatting.
    pub lines: usize,
}

/// A generated robot module.
#[derive(Clone, Debug)]
pub struct RobotModule {
    pub name: String,
    pub type_name: String,
    /// Formatted source of the module.
    pub code: String,
    pub functions: Vec<FunctionReport>,
}

/// Input slots of a traced state, and their expressions in emitted code
/// (`s` is the `&State<NJ>` argument).
struct Inputs {
    state: StateOf<Sym>,
    tokens: Vec<TokenStream>,
}

fn trace_inputs(trace: &Trace, g: &Geometry) -> Inputs {
    let mut tokens = Vec::new();
    // Values at the trace point: any generic state (only comparisons would read them).
    let mut input = |tok: TokenStream, value: f64| {
        let s = trace.input(tokens.len() as u32, value);
        tokens.push(tok);
        s
    };
    let arr3 = |input: &mut dyn FnMut(TokenStream, f64) -> Sym, field: &str, base: [f64; 3]| {
        let f = Ident::new(field, Span::call_site());
        std::array::from_fn(|i| {
            let k = Literal::usize_unsuffixed(i);
            input(quote!(s.#f[#k]), base[i])
        })
    };
    let w_h = arr3(&mut input, "w_h", [0.31, 0.12, 2.9]);
    let psi = (0..g.joints())
        .map(|j| {
            let k = Literal::usize_unsuffixed(j);
            input(
                quote!(s.psi[#k]),
                0.1 + 0.037 * j as f64 * if j % 2 == 0 { 1.0 } else { -1.0 },
            )
        })
        .collect();
    let p_front = arr3(&mut input, "p_front", [0.6, 0.14, 0.09]);
    let theta_front = arr3(&mut input, "theta_front", [-0.1, 0.05, 0.02]);
    let redundancy = kinematics::model::REDUNDANCY_PARAMS
        .iter()
        .zip([0.27, 0.25, 0.7, 0.3])
        .map(|(f, v)| {
            let f = Ident::new(f, Span::call_site());
            input(quote!(s.redundancy.#f), v)
        })
        .collect::<Vec<_>>();
    let w_r = arr3(&mut input, "w_r", [0.05, -0.02, 3.0]);
    Inputs {
        state: StateOf {
            w_h,
            psi,
            p_front,
            theta_front,
            redundancy: [redundancy[0], redundancy[1], redundancy[2], redundancy[3]],
            w_r,
        },
        tokens,
    }
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// The store of every entry of every quantity of `list` (in its shape at
/// `arg`), as `out.field[i]`, `out.field[(i, j)]` or `out.field`.
fn stores<A: Copy>(list: &[Quantity<A>], entries: &[&dyn Entries<Sym>], arg: A) -> Vec<Store> {
    let mut st = Vec::new();
    for (q, values) in list.iter().zip(entries) {
        let f = ident(q.field);
        let (rows, cols) = (q.shape)(arg);
        for i in 0..rows {
            for j in 0..cols {
                let target = match q.layout {
                    Layout::Vector | Layout::Row => {
                        let k = Literal::usize_unsuffixed(i + j);
                        quote!(out.#f[#k])
                    }
                    Layout::Matrix => {
                        let (a, b) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
                        quote!(out.#f[(#a, #b)])
                    }
                    Layout::Scalar => quote!(out.#f),
                };
                st.push(Store {
                    target,
                    node: values.entry(i, j).0,
                });
            }
        }
    }
    st
}

fn bundle_stores(b: &BundleOf<Sym>) -> Vec<Store> {
    stores(&BUNDLE, &b.entries(), b.dims)
}

fn head_stores(h: &HeadBundleOf<Sym>) -> Vec<Store> {
    stores(&HEAD, &h.entries(), h.n_h)
}

fn statics_stores(s: &StaticsOf<Sym>, wheels: usize) -> Vec<Store> {
    stores(&STATICS, &s.entries(), wheels)
}

fn check_comparisons(function: &str, graph: &Graph) -> Result<(), GenerateError> {
    match graph.comparisons.first() {
        None => Ok(()),
        Some(c) => Err(GenerateError::Comparison {
            function: function.to_string(),
            count: graph.comparisons.len(),
            backtrace: c.backtrace.clone(),
        }),
    }
}

/// Trace `f` on a fresh state and emit the statements storing what it returns.
pub fn trace_function<R>(
    name: &str,
    g: &Geometry,
    f: impl FnOnce(&StateOf<Sym>) -> R,
    stores: impl FnOnce(&R) -> Vec<Store>,
) -> Result<(TokenStream, OpCounts), GenerateError> {
    let trace = Trace::start();
    let inputs = trace_inputs(&trace, g);
    let result = f(&inputs.state);
    let st = stores(&result);
    let graph = trace.finish();
    check_comparisons(name, &graph)?;
    Ok(statements(&graph, &inputs.tokens, &st))
}

fn config_tokens(c: Config) -> TokenStream {
    match c {
        Config::Straddle { i_fe, n_c } => {
            let (a, b) = (
                Literal::usize_unsuffixed(i_fe),
                Literal::usize_unsuffixed(n_c),
            );
            quote!(Config::Straddle { i_fe: #a, n_c: #b })
        }
        Config::FreeTail { i_fe } => {
            let a = Literal::usize_unsuffixed(i_fe);
            quote!(Config::FreeTail { i_fe: #a })
        }
        Config::Flat => quote!(Config::Flat),
    }
}

fn counts_doc(c: &OpCounts) -> String {
    format!(
        " Operations: {} traced, {} after simplification, {} live; {} shared values, {} stores.",
        c.traced, c.simplified, c.live, c.lets, c.stores
    )
}

/// `paper` -> `Paper`, `n5_unequal` -> `N5Unequal`.
pub fn type_name(name: &str) -> String {
    name.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut c = p.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

/// Command that regenerates the code of robot file `source`: the
/// generator takes robot files in `robots/` only, so a file elsewhere is
/// copied there first.
pub fn regenerate_command(source: &str) -> String {
    let path = std::path::Path::new(source);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    match name {
        Some(name) if path.parent() != Some(std::path::Path::new(crate::ROBOTS_DIR)) => format!(
            "cp {source} {dir}/ && cargo run --release -p codegen -- {dir}/{name}",
            dir = crate::ROBOTS_DIR
        ),
        _ => format!("cargo run --release -p codegen -- {source}"),
    }
}

fn describe(c: Config, n: usize) -> String {
    let d = c.dims(n);
    match c {
        Config::Straddle { .. } => format!(
            " {c}: n_f = {}, m_c = {}, n_r = {}{}.",
            d.n_f,
            d.m_c,
            d.n_r,
            if c.is_tail(n) {
                " (tail: r has no l_phi)"
            } else {
                ""
            }
        ),
        Config::FreeTail { .. } => format!(
            " {c}: no wheel on the rear plane ((36)); n_f = {}, m_c = {}.",
            d.n_f, d.m_c
        ),
        Config::Flat => {
            " Whole robot on one plane: A1, B1 with n_f = n (the flat-plane law).".to_string()
        }
    }
}

/// Sizes as literals: `N` wheels, `NJ` joints, `MC` connection joints.
struct Sizes {
    n: Literal,
    nj: Literal,
    mc: Literal,
}

impl Sizes {
    fn of(g: &Geometry) -> Sizes {
        Sizes {
            n: Literal::usize_unsuffixed(g.wheels),
            nj: Literal::usize_unsuffixed(g.joints()),
            mc: Literal::usize_unsuffixed(g.max_connection_joints()),
        }
    }
}

/// The functions of a module, the `evaluate` match arms that call them, and their reports.
#[derive(Default)]
struct Functions {
    items: TokenStream,
    arms: TokenStream,
    reports: Vec<FunctionReport>,
}

/// One bundle function per configuration the robot can be in.
fn configuration_functions(
    g: &Geometry,
    sizes: &Sizes,
    out: &mut Functions,
) -> Result<(), GenerateError> {
    let Sizes { n, nj, mc } = sizes;
    for config in all_configs(g) {
        let name = config.fn_name();
        let (body, counts) = trace_function(
            &name,
            g,
            |s| bundle(g, config, s, &ForwardAd),
            bundle_stores,
        )?;
        let f = ident(&name);
        let cfg = config_tokens(config);
        let doc1 = describe(config, g.wheels);
        let doc2 = counts_doc(&counts);
        out.items.extend(quote! {
            #[doc = #doc1]
            #[doc = ""]
            #[doc = #doc2]
            pub fn #f(s: &State<#nj>, out: &mut Bundle<#n, #mc>) {
                out.begin(#cfg);
                #body
            }
        });
        out.arms.extend(quote!(#cfg => #f(state, out),));
        out.reports.push(FunctionReport {
            name,
            counts,
            lines: 0,
        });
    }
    Ok(())
}

/// A function that fills a whole `Out` (cleared first) from the traced
/// `body`, documented by `doc`, into `out`; returns its name.
fn whole_output_function(
    name: String,
    doc: &str,
    out_type: TokenStream,
    (body, counts): (TokenStream, OpCounts),
    sizes: &Sizes,
    out: &mut Functions,
) -> Ident {
    let nj = &sizes.nj;
    let f = ident(&name);
    let doc2 = counts_doc(&counts);
    out.items.extend(quote! {
        #[doc = #doc]
        #[doc = ""]
        #[doc = #doc2]
        pub fn #f(s: &State<#nj>, out: &mut #out_type) {
            *out = Default::default();
            #body
        }
    });
    out.reports.push(FunctionReport {
        name,
        counts,
        lines: 0,
    });
    f
}

/// The head adaptive motion's function; returns its name.
fn head_function(g: &Geometry, sizes: &Sizes, out: &mut Functions) -> Result<Ident, GenerateError> {
    let Sizes { n, nj, .. } = sizes;
    let n_h = g.head_adaptive_wheels;
    let name = format!("head_nh{n_h}");
    let traced = trace_function(
        &name,
        g,
        |s| head_bundle(g, n_h, s, &ForwardAd),
        head_stores,
    )?;
    let doc = format!(
        " Head adaptive motion with n_h = {n_h}: r_h, J_h (joints 1..={}), wheel heights, V and its gradient.",
        2 * n_h
    );
    let out_type = quote!(HeadBundle<#n, #nj>);
    Ok(whole_output_function(
        name, &doc, out_type, traced, sizes, out,
    ))
}

/// The statics' function (centre of mass and its Jacobian, wheel centres
/// and axles); returns its name.
fn statics_function(
    g: &Geometry,
    sizes: &Sizes,
    out: &mut Functions,
) -> Result<Ident, GenerateError> {
    let Sizes { n, nj, .. } = sizes;
    let name = "statics".to_string();
    let traced = trace_function(
        &name,
        g,
        |s| statics(g, s, &ForwardAd),
        |st| statics_stores(st, g.wheels),
    )?;
    let doc = " Statics: the centre of mass with its Jacobian in [w_h, psi] (the head on the plane of p_front, theta_front), every axle centre and axle.";
    let out_type = quote!(Statics<#n, #nj>);
    Ok(whole_output_function(
        name, doc, out_type, traced, sizes, out,
    ))
}

/// The statics' function with wheel `n_h` on the rear plane (the head
/// adaptive motion's); returns its name.
fn statics_from_rear_function(
    g: &Geometry,
    sizes: &Sizes,
    out: &mut Functions,
) -> Result<Ident, GenerateError> {
    let Sizes { n, nj, .. } = sizes;
    let n_h = g.head_adaptive_wheels;
    let name = format!("statics_from_rear_nh{n_h}");
    let traced = trace_function(
        &name,
        g,
        |s| statics_from_rear(g, n_h, s, &ForwardAd),
        |st| statics_stores(st, g.wheels),
    )?;
    let doc = format!(
        " Statics with wheel n_h = {n_h} at w_r on the rear plane: the centre of mass with its Jacobian in [w_r, psi], every axle centre and axle."
    );
    let out_type = quote!(Statics<#n, #nj>);
    Ok(whole_output_function(
        name, &doc, out_type, traced, sizes, out,
    ))
}

/// The module's constants, its geometry, its type and the `RobotKinematics` impl.
fn robot_items(
    g: &Geometry,
    source: &str,
    sizes: &Sizes,
    arms: &TokenStream,
    [hf, sf, rf]: [&Ident; 3],
) -> TokenStream {
    let Sizes {
        n: nl,
        nj: njl,
        mc: mcl,
    } = sizes;
    let n_h = g.head_adaptive_wheels;
    let tn = type_name(&g.name);
    let ty = ident(&tn);
    let name_lit = &g.name;
    let links = g.link_lengths.iter().map(|&l| Literal::f64_unsuffixed(l));
    let masses = g.link_masses.iter().map(|&m| Literal::f64_unsuffixed(m));
    let (wheel_mass, track) = (
        Literal::f64_unsuffixed(g.wheel_mass),
        Literal::f64_unsuffixed(g.wheel_track),
    );
    let (rw, lim, speed) = (
        Literal::f64_unsuffixed(g.wheel_radius),
        Literal::f64_unsuffixed(g.joint_limit),
        Literal::f64_unsuffixed(g.joint_speed_limit),
    );
    let (ncm, nh) = (
        Literal::usize_unsuffixed(g.max_connection_wheels),
        Literal::usize_unsuffixed(n_h),
    );
    let type_doc = format!(
        " Generated kinematics of robot `{}` (from `{source}`).",
        g.name
    );
    quote! {
        use kinematics::{Bundle, Config, Geometry, HeadBundle, RobotKinematics, State, Statics, UnsupportedConfig};

        /// Number of wheels `n`.
        pub const WHEELS: usize = #nl;
        /// Number of joints `2n - 1`.
        pub const JOINTS: usize = #njl;
        /// Capacity for `m_c`: `2 n_c_max - 1`.
        pub const MAX_CONNECTION_JOINTS: usize = #mcl;
        /// The robot file this module was generated from.
        pub const SOURCE: &str = #source;

        /// The geometry baked into this module.
        pub fn geometry() -> Geometry {
            Geometry {
                name: #name_lit.to_string(),
                wheels: #nl,
                link_lengths: vec![#(#links),*],
                wheel_radius: #rw,
                joint_limit: #lim,
                joint_speed_limit: #speed,
                max_connection_wheels: #ncm,
                head_adaptive_wheels: #nh,
                link_masses: vec![#(#masses),*],
                wheel_mass: #wheel_mass,
                wheel_track: #track,
            }
        }

        #[doc = #type_doc]
        #[derive(Clone, Debug)]
        pub struct #ty {
            geometry: Geometry,
        }

        impl #ty {
            pub fn new() -> Self {
                #ty { geometry: geometry() }
            }
        }

        impl Default for #ty {
            fn default() -> Self {
                Self::new()
            }
        }

        impl RobotKinematics<#nl, #njl, #mcl> for #ty {
            fn geometry(&self) -> &Geometry {
                &self.geometry
            }

            fn evaluate(&self, config: Config, state: &State<#njl>, out: &mut Bundle<#nl, #mcl>) -> Result<(), UnsupportedConfig> {
                match config {
                    #arms
                    _ => {
                        return Err(UnsupportedConfig {
                            config,
                            wheels: #nl,
                            max_connection_wheels: #ncm,
                        })
                    }
                }
                Ok(())
            }

            fn evaluate_head(&self, state: &State<#njl>, out: &mut HeadBundle<#nl, #njl>) {
                #hf(state, out)
            }

            fn evaluate_statics(&self, state: &State<#njl>, out: &mut Statics<#nl, #njl>) {
                #sf(state, out)
            }

            fn evaluate_statics_from_rear(&self, state: &State<#njl>, out: &mut Statics<#nl, #njl>) {
                #rf(state, out)
            }
        }

    }
}

/// Generate the module for geometry `g` read from robot file `source`.
pub fn generate_robot(g: &Geometry, source: &str) -> Result<RobotModule, GenerateError> {
    let sizes = Sizes::of(g);
    let mut functions = Functions::default();
    configuration_functions(g, &sizes, &mut functions)?;
    let hf = head_function(g, &sizes, &mut functions)?;
    let sf = statics_function(g, &sizes, &mut functions)?;
    let rf = statics_from_rear_function(g, &sizes, &mut functions)?;
    let robot = robot_items(g, source, &sizes, &functions.arms, [&hf, &sf, &rf]);
    let Functions {
        items, mut reports, ..
    } = functions;
    let module = quote! {
        #robot
        #items
    };
    let file: syn::File = syn::parse2(module).map_err(|e| GenerateError::Parse {
        function: g.name.clone(),
        message: e.to_string(),
    })?;
    let body = prettyplease::unparse(&file);
    for r in &mut reports {
        r.lines = function_lines(&body, &r.name);
    }
    let total = total_counts(&reports);
    let header = format!(
        "// @generated by the kinematics generator (crate `codegen`) from `{source}`.\n\
         // Do not edit by hand. Regenerate with:\n\
         //     {}\n\
         // {} functions; operations: {} traced, {} after simplification, {} live.\n\
         #![allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]\n\n",
        regenerate_command(source),
        reports.len(),
        total.traced,
        total.simplified,
        total.live
    );
    Ok(RobotModule {
        name: g.name.clone(),
        type_name: type_name(&g.name),
        code: header + &body,
        functions: reports,
    })
}

/// Operation counts summed over a module's functions.
pub fn total_counts(functions: &[FunctionReport]) -> OpCounts {
    functions.iter().fold(OpCounts::default(), |mut a, f| {
        a += f.counts;
        a
    })
}

impl RobotModule {
    /// Operation counts summed over the module's functions.
    pub fn total_counts(&self) -> OpCounts {
        total_counts(&self.functions)
    }
}

/// Lines of function `name` in formatted `code`.
fn function_lines(code: &str, name: &str) -> usize {
    let sig = format!("pub fn {name}(");
    let mut lines = code.lines().skip_while(|l| !l.starts_with(&sig));
    let mut count = 0;
    for l in lines.by_ref() {
        count += 1;
        if l == "}" {
            break;
        }
    }
    count
}

/// One entry of the generated crate's index.
pub struct IndexEntry {
    pub name: String,
    pub type_name: String,
    pub source: String,
}

/// The generated crate's `lib.rs`: modules, and dispatch by robot name.
pub fn generate_index(entries: &[IndexEntry]) -> String {
    let mods = entries.iter().map(|e| {
        let m = ident(&e.name);
        let t = ident(&e.type_name);
        quote! {
            #[rustfmt::skip]
            pub mod #m;
            pub use #m::#t;
        }
    });
    let list = entries.iter().map(|e| {
        let (n, s) = (&e.name, &e.source);
        quote!((#n, #s))
    });
    let arms = entries.iter().map(|e| {
        let n = &e.name;
        let m = ident(&e.name);
        let t = ident(&e.type_name);
        quote!(#n => Some(visitor.visit(&#m::#t::new())),)
    });
    let file = quote! {
        //! Kinematics generated by crate `codegen` from the robot files in
        //! `robots/`: one module per robot. Never edited by hand: a test
        //! regenerates everything in memory and fails on any difference.

        use kinematics::interface::RobotVisitor;

        #(#mods)*

        /// Every generated robot: its name and the robot file it came from.
        pub const ROBOTS: &[(&str, &str)] = &[#(#list),*];

        /// Call `visitor` with the generated robot named `name`, if there is one.
        pub fn visit<V: RobotVisitor>(name: &str, visitor: V) -> Option<V::Output> {
            match name {
                #(#arms)*
                _ => None,
            }
        }
    };
    let file: syn::File = syn::parse2(file).expect("index parses");
    format!(
        "// @generated by the kinematics generator (crate `codegen`). Do not edit by hand.\n\
         // Regenerate with: cargo run --release -p codegen\n\n{}",
        prettyplease::unparse(&file)
    )
}
