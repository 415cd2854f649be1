//! The fused pass: m, f, SE and Sᵀ from one merged program (`dynamics`), its
//! parameter-only values hoisted into `Coefficients::new`; the same program restricted
//! to m, f and SE (`equations`), without what only Sᵀ needs; and the same program's
//! outputs one at a time (`Configuration::mass_matrix`, `forces`, `input_matrix`,
//! `velocity_map`), its sines and cosines of coordinates hoisted into
//! `Configuration::new` (once per configuration q, shared by the four).

use super::code::{entries, lets, value, Args, Entries};
use super::tapes::outputs as assemble;
use super::{doc_lines, ident, labels, usize_lit, Labels};
use crate::ir::{Instr, Ir, UnaryOp, FORWARD_DYNAMICS};
use crate::opt::Program;
use proc_macro2::TokenStream;
use quote::quote;

/// The merged program of m, f, SE and Sᵀ (outputs 0–3), with the inexact passes of the
/// fused code; and of a tree model's `forward_dynamics` too (q̈r and the pivots, outputs
/// 4–5) when `state_derivative` is to use it ([`cheaper`]), so that its parameter-only
/// values are hoisted into `Coefficients` with the others.
pub fn program(ir: &Ir) -> Program {
    let f = |name: &str| ir.function(name).expect("checked by Ir::parse");
    let lagrange = [
        f("mass_matrix"),
        f("forces"),
        f("input_matrix"),
        f("velocity_map"),
    ];
    let build = |functions: &[&crate::ir::Function]| {
        Program::merge(functions)
            .expand_trig()
            .reciprocal_parameters("p")
    };
    if let Some(fd) = ir.function(FORWARD_DYNAMICS.0) {
        let with = build(&[lagrange[0], lagrange[1], lagrange[2], lagrange[3], fd]);
        if cheaper(ir, &with) {
            return with;
        }
    }
    build(&lagrange)
}

/// Whether the generated `state_derivative` of the model of `ir` takes q̈r from the
/// articulated-body recursion (`forward_dynamics`) rather than from m and `MassFactor`.
pub fn uses_recursion(ir: &Ir) -> bool {
    recursive(&program(ir))
}

/// Whether `prog` (from [`program`]) has the articulated-body recursion merged in.
pub(super) fn recursive(prog: &Program) -> bool {
    prog.outputs.len() == 6
}

/// Whether the program's articulated-body recursion (outputs 3–5: Sᵀ, q̈r, pivots) has
/// fewer state-side operations than m, f, SE and Sᵀ (outputs 0–3) plus the dense
/// factorisation and solve (k³/3 + 2k² for k = NK): then `state_derivative` uses it.
fn cheaper(ir: &Ir, prog: &Program) -> bool {
    let split = Split::new(prog);
    let ops = |range| {
        let live = prog.live_below(range, &split.param_side);
        (0..live.len())
            .filter(|k| live[*k] && split.state_side[*k])
            .filter(|k| matches!(prog.tape[*k], Instr::Unary(..) | Instr::Binary(..)))
            .count()
    };
    let k = ir.sizes.qr_dot;
    ops(3..6) < ops(0..4) + k * k * k / 3 + 2 * k * k
}

/// The split of a program into its parameter side and its state side.
struct Split {
    /// Live parameter-only instructions (computed in `Coefficients::new`).
    param_side: Vec<bool>,
    /// Live instructions that read the state (computed in `dynamics`).
    state_side: Vec<bool>,
    /// The coefficient slot of each parameter-side value the state side or an output
    /// reads.
    slot: Vec<Option<usize>>,
    /// Number of slots (`NC`).
    n_slots: usize,
}

impl Split {
    fn new(prog: &Program) -> Self {
        let (live, param_only) = (prog.live(), prog.parameter_only("p"));
        let mut needed = vec![false; prog.tape.len()];
        for (k, ins) in prog.tape.iter().enumerate() {
            if !live[k] || param_only[k] {
                continue;
            }
            match ins {
                Instr::Unary(_, a) => needed[*a] |= param_only[*a],
                Instr::Binary(_, a, b) => {
                    needed[*a] |= param_only[*a];
                    needed[*b] |= param_only[*b];
                }
                _ => {}
            }
        }
        for o in &prog.outputs {
            for [_, _, k] in &o.entries {
                needed[*k] |= param_only[*k];
            }
        }
        let mut slot = vec![None; prog.tape.len()];
        let mut n_slots = 0usize;
        for (k, s) in slot.iter_mut().enumerate() {
            if needed[k] {
                *s = Some(n_slots);
                n_slots += 1;
            }
        }
        Split {
            param_side: (0..live.len()).map(|k| live[k] && param_only[k]).collect(),
            state_side: (0..live.len()).map(|k| live[k] && !param_only[k]).collect(),
            slot,
            n_slots,
        }
    }
}

impl Split {
    /// How the state side names each hoisted value: `coefficients.k[i]`.
    fn coefficient_names(&self) -> Vec<Option<TokenStream>> {
        self.slot
            .iter()
            .map(|s| {
                s.map(|i| {
                    let i = usize_lit(i);
                    quote!(coefficients.k[#i])
                })
            })
            .collect()
    }
}

/// `NC` and `Coefficients::new`: the parameter side.
fn coefficients(prog: &Program, args: &Args, split: &Split) -> TokenStream {
    let nc = usize_lit(split.n_slots);
    let none = vec![None; prog.tape.len()];
    let (coef_lets, coef_names) = lets(prog, args, &split.param_side, &none);
    let values = (0..prog.tape.len())
        .filter(|k| split.slot[*k].is_some())
        .map(|k| value(&prog.tape, &coef_names, k));
    quote! {
        /// Number of parameter-only quantities in [`Coefficients`].
        pub const NC: usize = #nc;

        impl Coefficients {
            /// Evaluates the parameter-only subexpressions of m, f, SE and Sᵀ at `p`.
            #[inline]
            pub fn new(p: &Params) -> Self {
                let _ = p;
                #coef_lets
                Coefficients { k: [#(#values),*] }
            }
        }
    }
}

/// The assignments of one output to its field of `tw_d`.
fn sets(ir: &Ir, outs: &[Entries], o: usize, labels: &mut Labels) -> TokenStream {
    let (field, function, output) = [
        ("m", "mass_matrix", 0),
        ("f", "forces", 0),
        ("se", "input_matrix", 0),
        ("s_t", "velocity_map", 0),
        ("qr_ddot", FORWARD_DYNAMICS.0, 0),
        ("pivots", FORWARD_DYNAMICS.0, 1),
    ][o];
    let f = ident(field);
    let sets = outs[o].iter().map(|(r, c, v)| {
        labels.push(labels::entry(ir, function, output, *r, *c));
        let (r, c) = (usize_lit(*r), usize_lit(*c));
        quote!(tw_d.#f[(#r, #c)] = #v;)
    });
    let sets: Vec<TokenStream> = sets.collect();
    quote!(#(#sets)*)
}

/// A fused function of the state side: `dynamics` (m, f, SE and Sᵀ) or `equations` (m, f
/// and SE, the instructions only Sᵀ reads left out), reading the hoisted values from
/// `coefficients`.
#[derive(Clone, Copy)]
enum Pass {
    Dynamics,
    Equations,
    /// Sᵀ, q̈r and the pivots of the articulated-body recursion (`forward_dynamics`).
    Forward,
}

impl Pass {
    /// Which of the program's outputs (m, f, SE, Sᵀ, q̈r, pivots in that order) it
    /// computes.
    fn outputs(self) -> std::ops::Range<usize> {
        match self {
            Pass::Dynamics => 0..4,
            Pass::Equations => 0..3,
            Pass::Forward => 3..6,
        }
    }
}

fn pass(
    ir: &Ir,
    prog: &Program,
    args: &Args,
    split: &Split,
    labels: &mut Labels,
    which: Pass,
) -> TokenStream {
    let range = which.outputs();
    let live = prog.live_below(range.clone(), &vec![false; prog.tape.len()]);
    let emit: Vec<bool> = (0..live.len())
        .map(|k| split.state_side[k] && live[k])
        .collect();
    let hoisted = split.coefficient_names();
    let (dyn_lets, dyn_names) = lets(prog, args, &emit, &hoisted);
    let outs = entries(prog, &dyn_names);
    let reads = |arg: &str| {
        prog.tape
            .iter()
            .enumerate()
            .any(|(k, ins)| emit[k] && matches!(ins, Instr::Input { arg: a, .. } if a == arg))
    };
    let q = ident(if reads("q") { "q" } else { "_q" });
    let qr = ident(if reads("qr_dot") { "qr_dot" } else { "_qr_dot" });
    let u = ident(if reads("u") { "u" } else { "_u" });
    let all: Vec<TokenStream> = range.clone().map(|o| sets(ir, &outs, o, labels)).collect();
    let mutable = if outs[range.clone()].iter().any(|o| !o.is_empty()) {
        quote!(mut)
    } else {
        quote!()
    };
    let (doc, name, ty) = match which {
        Pass::Dynamics => (
            " m, f, SE and Sᵀ in one pass, subexpressions shared between them, parameter-only\n \
             ones read from `coefficients` (divisions by them as multiplications by hoisted\n \
             reciprocals), and sin/cos of 2x and x ± y by the double-angle and addition\n \
             theorems from one `sin_cos` per coordinate: the values of\n \
             [`mass_matrix`], [`forces`], [`input_matrix`] and [`velocity_map`] up to\n \
             rounding.",
            "dynamics",
            "Dynamics",
        ),
        Pass::Equations => (
            " m, f and SE (the model m q̈r = f + SE u) in one pass: [`dynamics`] without Sᵀ\n \
             and without the sines and cosines only Sᵀ needs, the same operations on the\n \
             rest, so the same bits as `dynamics`' m, f and SE. The fast path for a loop\n \
             that needs the model's matrices and not q̇ = Sᵀq̇r (a controller, an\n \
             estimator); [`mass_matrix`], [`forces`] and [`input_matrix`] are the exact\n \
             reference (each recomputes its own sines and parameter terms).",
            "equations",
            "Equations",
        ),
        Pass::Forward => (
            " Sᵀ, q̈r and the pivots of the articulated-body recursion along the model's\n \
             kinematic tree (derive's `articulated.py`): the forward dynamics in O(bodies)\n \
             operations, without forming or factorising m. Its pivots are all positive\n \
             exactly when m(q) is positive definite; q̈r is that of m q̈r = f + SE u up to\n \
             rounding. One pass, parameter-only values read from `coefficients`.",
            "forward_dynamics",
            "Forward",
        ),
    };
    let (name, ty) = (ident(name), ident(ty));
    let fields = ["m", "f", "se", "s_t", "qr_ddot", "pivots"][range]
        .iter()
        .map(|f| {
            let kind = if matches!(*f, "f" | "qr_ddot" | "pivots") {
                quote!(SVector)
            } else {
                quote!(SMatrix)
            };
            let f = ident(f);
            quote!(#f: #kind::zeros(),)
        });
    let doc = doc.lines();
    let u_arg = matches!(which, Pass::Forward).then(|| quote!(#u: &SVector<f64, NU>,));
    quote! {
        #(#[doc = #doc])*
        #[inline]
        pub fn #name(#q: &SVector<f64, NQ>, #qr: &SVector<f64, NK>, #u_arg coefficients: &Coefficients) -> #ty {
            let _ = coefficients;
            #dyn_lets
            let #mutable tw_d = #ty { #(#fields)* };
            #(#all)*
            tw_d
        }
    }
}

/// The sines and cosines of coordinates that m, f or SE read, computed once per
/// configuration by `Configuration::new`: per coordinate (in the order of q), its index
/// in q and the tape instructions of its sine and its cosine, where the program has them.
/// (Those only Sᵀ reads, such as a heading's, are `velocity_map`'s own: a loop over the
/// equations of motion does not pay for them.)
struct Trig {
    coordinates: Vec<(usize, Option<usize>, Option<usize>)>,
}

impl Trig {
    fn new(prog: &Program, split: &Split) -> Self {
        let equations = prog.live_below(0..3, &vec![false; prog.tape.len()]);
        let mut coordinates: Vec<(usize, Option<usize>, Option<usize>)> = Vec::new();
        for (k, ins) in prog.tape.iter().enumerate() {
            let Instr::Unary(op @ (UnaryOp::Sin | UnaryOp::Cos), a) = ins else {
                continue;
            };
            let Instr::Input { arg, index } = &prog.tape[*a] else {
                continue;
            };
            if !(split.state_side[k] && equations[k]) || arg != "q" {
                continue;
            }
            let slot = match coordinates.iter().position(|c| c.0 == *index) {
                Some(j) => j,
                None => {
                    coordinates.push((*index, None, None));
                    coordinates.len() - 1
                }
            };
            match op {
                UnaryOp::Sin => coordinates[slot].1 = Some(k),
                _ => coordinates[slot].2 = Some(k),
            }
        }
        coordinates.sort_by_key(|c| c.0);
        Trig { coordinates }
    }

    /// The names of the hoisted values in a method of `Configuration`: coefficients as
    /// `coefficients.k[i]`, sines and cosines as `self.sin[j]`, `self.cos[j]`.
    fn hoisted(&self, split: &Split) -> Vec<Option<TokenStream>> {
        let mut names = split.coefficient_names();
        for (j, (_, sin, cos)) in self.coordinates.iter().enumerate() {
            let j = usize_lit(j);
            if let Some(k) = sin {
                names[*k] = Some(quote!(self.sin[#j]));
            }
            if let Some(k) = cos {
                names[*k] = Some(quote!(self.cos[#j]));
            }
        }
        names
    }
}

/// `NT`, `Configuration::new` and the four methods of one output each.
fn configuration(
    ir: &Ir,
    prog: &Program,
    args: &Args,
    split: &Split,
    labels: &mut Labels,
) -> TokenStream {
    let trig = Trig::new(prog, split);
    let nt = usize_lit(trig.coordinates.len());
    let mut sc = TokenStream::new();
    let (mut sines, mut cosines) = (Vec::new(), Vec::new());
    for (j, (index, _, _)) in trig.coordinates.iter().enumerate() {
        let (s, c) = (ident(&format!("s{j}")), ident(&format!("c{j}")));
        let i = usize_lit(*index);
        sc.extend(quote!(let (#s, #c) = math::sin_cos(q[#i]);));
        sines.push(s);
        cosines.push(c);
    }
    let hoisted = trig.hoisted(split);
    let leaf: Vec<bool> = hoisted.iter().map(Option::is_some).collect();
    let specs = [
        (
            "mass_matrix",
            quote!(),
            "SMatrix<f64, NK, NK>",
            "The reduced mass matrix m(q) at this configuration: the bits of [`dynamics`]' `m`.",
        ),
        (
            "forces",
            quote!(qr_dot: &SVector<f64, NK>),
            "SVector<f64, NK>",
            "The force vector f(q, q̇r) at this configuration and `qr_dot`: the bits of \
             [`dynamics`]' `f`.",
        ),
        (
            "input_matrix",
            quote!(),
            "SMatrix<f64, NK, NU>",
            "The input matrix SE(q) at this configuration: the bits of [`dynamics`]' `se`.",
        ),
        (
            "velocity_map",
            quote!(),
            "SMatrix<f64, NQ, NK>",
            "The velocity map Sᵀ(q) at this configuration: the bits of [`dynamics`]' `s_t` \
             (the sines and cosines only Sᵀ reads, such as those of a heading, computed \
             here).",
        ),
    ];
    let methods = specs.iter().enumerate().map(|(o, (name, arg, ty, doc))| {
        let live = prog.live_below(o..o + 1, &leaf);
        let emit: Vec<bool> = (0..live.len())
            .map(|k| split.state_side[k] && live[k])
            .collect();
        let (lets, names) = lets(prog, args, &emit, &hoisted);
        let reads = |arg: &str| {
            prog.tape
                .iter()
                .enumerate()
                .any(|(k, ins)| emit[k] && matches!(ins, Instr::Input { arg: a, .. } if a == arg))
        };
        let reads_coefficients = (0..live.len()).any(|k| live[k] && split.slot[k].is_some());
        let outs = entries(prog, &names);
        let ty: TokenStream = ty.parse().expect("a type");
        let (decls, results) = assemble(ir, name, std::slice::from_ref(&ty), &outs[o..=o], labels);
        let result = &results[0];
        let q = reads("q").then(|| quote!(let q = self.q;));
        let c = reads_coefficients.then(|| quote!(let coefficients = self.coefficients;));
        let arg = if *name == "forces" && !reads("qr_dot") {
            quote!(_qr_dot: &SVector<f64, NK>)
        } else {
            arg.clone()
        };
        let (fid, doc) = (ident(name), doc_lines(doc));
        let sep = if arg.is_empty() { quote!() } else { quote!(,) };
        quote! {
            #doc
            #[inline]
            pub fn #fid(&self #sep #arg) -> #ty {
                #q
                #c
                #lets
                #decls
                #result
            }
        }
    });
    let methods: Vec<TokenStream> = methods.collect();
    let (q, q_field) = if trig.coordinates.is_empty() {
        (quote!(_q), quote!(q: _q))
    } else {
        (quote!(q), quote!(q))
    };
    quote! {
        /// Number of coordinates whose sine and cosine m, f or SE read (held by
        /// [`Configuration`]).
        pub const NT: usize = #nt;

        impl<'a> Configuration<'a> {
            /// The configuration `q` at the parameters of `coefficients`: one `sin_cos`
            /// per coordinate that m, f or SE read, shared by the four methods.
            #[inline]
            pub fn new(#q: &'a SVector<f64, NQ>, coefficients: &'a Coefficients) -> Self {
                #sc
                Configuration {
                    #q_field,
                    coefficients,
                    sin: [#(#sines),*],
                    cos: [#(#cosines),*],
                }
            }
            #(#methods)*
        }
    }
}

/// `NC`, `Coefficients::new`, `dynamics`, `equations`, `NT` and `Configuration`; and,
/// where the program has the recursion, `Forward` and `forward_dynamics`, which the glue's
/// `state_derivative_with` then calls (`model_glue!(recursion)`).
pub fn fused(ir: &Ir, prog: &Program, args: &Args, labels: &mut Labels) -> TokenStream {
    let split = Split::new(prog);
    let coefficients = coefficients(prog, args, &split);
    let dynamics = pass(ir, prog, args, &split, labels, Pass::Dynamics);
    let equations = pass(ir, prog, args, &split, labels, Pass::Equations);
    let configuration = configuration(ir, prog, args, &split, labels);
    let forward = recursive(prog).then(|| {
        let f = pass(ir, prog, args, &split, labels, Pass::Forward);
        quote! {
            /// The result of [`forward_dynamics`].
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct Forward {
                /// The velocity map Sᵀ(q).
                pub s_t: SMatrix<f64, NQ, NK>,
                /// The accelerations q̈r of m q̈r = f + SE u.
                pub qr_ddot: SVector<f64, NK>,
                /// The recursion's pivots (the base's LDLᵀ pivots, then each joint's
                /// articulated inertia): all positive exactly when m(q) is positive
                /// definite.
                pub pivots: SVector<f64, NK>,
            }
            #f
        }
    });
    quote! { #coefficients #dynamics #equations #configuration #forward }
}
