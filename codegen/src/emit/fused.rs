//! The fused pass: m, f, SE and Sᵀ from one merged program (`dynamics`), its
//! parameter-only values hoisted into `Coefficients::new`; and the same program restricted
//! to m, f and SE (`equations`), without what only Sᵀ needs.

use super::code::{entries, lets, value, Args, Entries};
use super::{ident, labels, usize_lit, Labels};
use crate::ir::{Instr, Ir};
use crate::opt::Program;
use proc_macro2::TokenStream;
use quote::quote;

/// The merged program of m, f, SE and Sᵀ, with the inexact passes of the fused code.
pub fn program(ir: &Ir) -> Program {
    let f = |name: &str| ir.function(name).expect("checked by Ir::parse");
    Program::merge(&[
        f("mass_matrix"),
        f("forces"),
        f("input_matrix"),
        f("velocity_map"),
    ])
    .expand_trig()
    .reciprocal_parameters("p")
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
    let (field, function) = [
        ("m", "mass_matrix"),
        ("f", "forces"),
        ("se", "input_matrix"),
        ("s_t", "velocity_map"),
    ][o];
    let f = ident(field);
    let sets = outs[o].iter().map(|(r, c, v)| {
        labels.push(labels::entry(ir, function, 0, *r, *c));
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
}

impl Pass {
    /// How many of the program's outputs (m, f, SE, Sᵀ in that order) it computes.
    fn outputs(self) -> usize {
        match self {
            Pass::Dynamics => 4,
            Pass::Equations => 3,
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
    let n_out = which.outputs();
    let live = Program {
        tape: prog.tape.clone(),
        outputs: prog.outputs[..n_out].to_vec(),
    }
    .live();
    let emit: Vec<bool> = (0..live.len())
        .map(|k| split.state_side[k] && live[k])
        .collect();
    let hoisted: Vec<Option<TokenStream>> = split
        .slot
        .iter()
        .map(|s| {
            s.map(|i| {
                let i = usize_lit(i);
                quote!(coefficients.k[#i])
            })
        })
        .collect();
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
    let all: Vec<TokenStream> = (0..n_out).map(|o| sets(ir, &outs, o, labels)).collect();
    let mutable = if outs[..n_out].iter().any(|o| !o.is_empty()) {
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
    };
    let (name, ty) = (ident(name), ident(ty));
    let fields = ["m", "f", "se", "s_t"][..n_out].iter().map(|f| {
        let kind = if *f == "f" {
            quote!(SVector)
        } else {
            quote!(SMatrix)
        };
        let f = ident(f);
        quote!(#f: #kind::zeros(),)
    });
    let doc = doc.lines();
    quote! {
        #(#[doc = #doc])*
        #[inline]
        pub fn #name(#q: &SVector<f64, NQ>, #qr: &SVector<f64, NK>, coefficients: &Coefficients) -> #ty {
            let _ = coefficients;
            #dyn_lets
            let #mutable tw_d = #ty { #(#fields)* };
            #(#all)*
            tw_d
        }
    }
}

/// `NC`, `Coefficients::new`, `dynamics` and `equations`.
pub fn fused(ir: &Ir, prog: &Program, args: &Args, labels: &mut Labels) -> TokenStream {
    let split = Split::new(prog);
    let coefficients = coefficients(prog, args, &split);
    let dynamics = pass(ir, prog, args, &split, labels, Pass::Dynamics);
    let equations = pass(ir, prog, args, &split, labels, Pass::Equations);
    quote!(#coefficients #dynamics #equations)
}
