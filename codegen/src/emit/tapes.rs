//! The separate functions, one per tape of the IR: `mass_matrix`, `forces`,
//! `input_matrix`, `velocity_map`, `energy`, `residual_jacobian`, `velocity_jacobian`,
//! `parameter_jacobian`.
//! Each is bit-identical to the IR interpreter.

use super::code::{body, Args};
use super::{doc_lines, ident, labels, usize_lit, Labels};
use crate::ir::{Function, Instr, Ir};
use proc_macro2::TokenStream;
use quote::quote;

/// Each matrix function's doc, neutral (the model's own equation numbers are appended by
/// [`doc`] where the IR gives them), and its outputs' Rust types.
const MATRIX_FUNCTIONS: [(&str, &str, &[&str]); 7] = [
    (
        "mass_matrix",
        " The reduced mass matrix m(q) = S M Sᵀ, symmetric positive definite.",
        &["SMatrix<f64, NK, NK>"],
    ),
    (
        "forces",
        " The force vector f(q, q̇r) = −S(M Ṡᵀ q̇r + V(q, q̇)), with q̇ = Sᵀ q̇r.",
        &["SVector<f64, NK>"],
    ),
    (
        "input_matrix",
        " The input matrix SE(q): column j is the effect of input u_j on m q̈r.",
        &["SMatrix<f64, NK, NU>"],
    ),
    (
        "velocity_map",
        " The velocity map Sᵀ(q): q̇ = Sᵀ(q) q̇r; S spans the null space of the constraint \
         matrix A(q).",
        &["SMatrix<f64, NQ, NK>"],
    ),
    (
        "residual_jacobian",
        " Jacobians (∂r/∂q, ∂r/∂q̇r) of the residual r(q, q̇r, q̈r, u) = f(q, q̇r) + SE(q)·u − \
         m(q)·q̈r, by automatic differentiation of the derived expressions. At \
         q̈r = m⁻¹(f + SE·u) they give ∂q̈r/∂q = m⁻¹·∂r/∂q and ∂q̈r/∂q̇r = m⁻¹·∂r/∂q̇r.",
        &["SMatrix<f64, NK, NQ>", "SMatrix<f64, NK, NK>"],
    ),
    (
        "velocity_jacobian",
        " Jacobian ∂(Sᵀ(q)·q̇r)/∂q of the velocity map, by automatic differentiation.",
        &["SMatrix<f64, NQ, NQ>"],
    ),
    (
        "parameter_jacobian",
        " Jacobian ∂r/∂p of the residual r(q, q̇r, q̈r, u) = f(q, q̇r) + SE(q)·u − m(q)·q̈r with \
         respect to the parameters, by automatic differentiation of the derived expressions. \
         At q̈r = m⁻¹(f + SE·u) it gives ∂q̈r/∂p = m⁻¹·∂r/∂p (identification, design \
         sensitivity).",
        &["SMatrix<f64, NK, NP>"],
    ),
];

const ENERGY_DOC: &str = " Kinetic energy T, potential energy U and the dissipated power \
    q̇ᵀ ∂D/∂q̇ of the dissipation function D, at q̇ = Sᵀ q̇r.";

/// A function's doc: `base`, then the equation numbers the model file gives, if any.
pub fn doc(ir: &Ir, function: &str, base: &str) -> String {
    match ir.model.equations.get(function) {
        Some(numbers) => {
            let word = if numbers.contains(['–', '-', ',']) {
                "Equations"
            } else {
                "Equation"
            };
            format!("{base}\n\n{word} {numbers} of the model's source.")
        }
        None => base.to_string(),
    }
}

fn uses_arg(f: &Function, arg: &str) -> bool {
    f.tape
        .iter()
        .any(|i| matches!(i, Instr::Input { arg: a, .. } if a == arg))
}

/// `name: &Type, …`; an argument the tape does not read is `_name`.
pub fn arg_list(f: &Function) -> TokenStream {
    let args = f.arguments.iter().map(|a| {
        let name = if uses_arg(f, a) {
            ident(a)
        } else {
            ident(&format!("_{a}"))
        };
        let ty = match a.as_str() {
            "q" => quote!(&SVector<f64, NQ>),
            "qr_dot" | "qr_ddot" => quote!(&SVector<f64, NK>),
            "u" => quote!(&SVector<f64, NU>),
            _ => quote!(&Params),
        };
        quote!(#name: #ty)
    });
    quote!(#(#args),*)
}

/// One matrix function of the IR; `tys` gives each output's Rust type.
fn matrix_fn(
    ir: &Ir,
    args: &Args,
    (fname, base, tys): (&str, &str, &[&str]),
    labels: &mut Labels,
) -> TokenStream {
    let f = ir.function(fname).expect("checked by Ir::parse");
    let tys: Vec<TokenStream> = tys.iter().map(|t| t.parse().expect("a type")).collect();
    let (lets, outs) = body(f, args);
    if fname == "residual_jacobian" {
        let doc = doc_lines(&doc(ir, fname, base));
        return residual_rows_fn(ir, f, lets, &outs, labels, doc);
    }
    let (decls, results) = outputs(ir, fname, &tys, &outs, labels);
    let (arg_list, fid, doc) = (arg_list(f), ident(fname), doc(ir, fname, base));
    let (ty, result) = match (tys.as_slice(), results.as_slice()) {
        ([ty], [result]) => (ty.clone(), result.clone()),
        _ => (quote!((#(#tys),*)), quote!((#(#results),*))),
    };
    let doc = doc_lines(&doc);
    quote! {
        #doc
        #[inline]
        pub fn #fid(#arg_list) -> #ty {
            #lets
            #decls
            #result
        }
    }
}

/// `residual_jacobian_rows`, which writes ∂r/∂q and ∂r/∂q̇r side by side into the rows
/// the linearization solves with m (`MassFactor::solve_rows`), without a matrix between;
/// and `residual_jacobian` (doc `doc`) on top of it. One copy of the tape's code.
fn residual_rows_fn(
    ir: &Ir,
    f: &Function,
    lets: TokenStream,
    outs: &[super::code::Entries],
    labels: &mut Labels,
    doc: TokenStream,
) -> TokenStream {
    let mut sets = Vec::new();
    for (o, entries) in outs.iter().enumerate() {
        for (r, c, v) in entries {
            labels.push(labels::entry(ir, "residual_jacobian", o, *r, *c));
            // ∂r/∂q̇r's columns after ∂r/∂q's NQ.
            let column = if o == 0 { *c } else { ir.sizes.q + *c };
            let (r, column) = (usize_lit(*r), usize_lit(column));
            sets.push(quote!(tw_rows[#r][#column] = #v;));
        }
    }
    let arg_list = arg_list(f);
    let call_args = f.arguments.iter().map(|a| ident(a));
    quote! {
        /// ∂r/∂q and ∂r/∂q̇r of [`residual_jacobian`] written into rows: row i of
        /// [∂r/∂q, ∂r/∂q̇r] into the first NQ + NK entries of `tw_rows[i]`, whose entries
        /// must be zero on entry (structural zeros are not written; C ≥ NQ + NK); the entries after
        /// them are left as they are.
        #[inline]
        pub fn residual_jacobian_rows<const C: usize>(#arg_list, tw_rows: &mut [[f64; C]; NK]) {
            #lets
            #(#sets)*
        }

        #doc
        #[inline]
        pub fn residual_jacobian(
            q: &SVector<f64, NQ>,
            qr_dot: &SVector<f64, NK>,
            qr_ddot: &SVector<f64, NK>,
            u: &SVector<f64, NU>,
            p: &Params,
        ) -> (SMatrix<f64, NK, NQ>, SMatrix<f64, NK, NK>) {
            let mut tw_rows = [[0.0; NX]; NK];
            residual_jacobian_rows(#(#call_args),*, &mut tw_rows);
            (
                SMatrix::from_fn(|i, k| tw_rows[i][k]),
                SMatrix::from_fn(|i, k| tw_rows[i][NQ + k]),
            )
        }
    }
}

/// The output matrices of tape `fname` (types `tys`, entries `outs`): the `let`s that fill
/// them and the expressions that return them. An output with no nonzeros (e.g. SE of a
/// model without inputs, NU = 0) is the zero matrix itself: no binding to return
/// (clippy::let_and_return).
pub fn outputs(
    ir: &Ir,
    fname: &str,
    tys: &[TokenStream],
    outs: &[super::code::Entries],
    labels: &mut Labels,
) -> (TokenStream, Vec<TokenStream>) {
    let mut decls = TokenStream::new();
    let mut results = Vec::new();
    for (o, ty) in tys.iter().enumerate() {
        if outs[o].is_empty() {
            results.push(quote!(<#ty>::zeros()));
            continue;
        }
        let var = ident(&format!("tw_out{o}"));
        let sets: Vec<TokenStream> = outs[o]
            .iter()
            .map(|(r, c, v)| {
                labels.push(labels::entry(ir, fname, o, *r, *c));
                let (r, c) = (usize_lit(*r), usize_lit(*c));
                quote!(#var[(#r, #c)] = #v;)
            })
            .collect();
        decls.extend(quote!(let mut #var = <#ty>::zeros(); #(#sets)*));
        results.push(quote!(#var));
    }
    (decls, results)
}

/// `energy`: T, U and the dissipated power as an `Energy`.
fn energy_fn(ir: &Ir, args: &Args) -> TokenStream {
    let f = ir.function("energy").expect("checked by Ir::parse");
    let (lets, outs) = body(f, args);
    let pick = |o: usize| {
        outs[o]
            .first()
            .map(|(_, _, v)| v.clone())
            .unwrap_or(quote!(0.0))
    };
    let (t, u, d) = (pick(0), pick(1), pick(2));
    let (arg_list, doc) = (arg_list(f), doc(ir, "energy", ENERGY_DOC));
    let doc = doc_lines(&doc);
    quote! {
        #doc
        #[inline]
        pub fn energy(#arg_list) -> Energy {
            #lets
            Energy { kinetic: #t, potential: #u, dissipation: #d }
        }
    }
}

/// All eight functions, in the order of the IR's required functions.
pub fn functions(ir: &Ir, args: &Args, labels: &mut Labels) -> TokenStream {
    let [m, f, se, st, dr, dv, dp] = MATRIX_FUNCTIONS.map(|spec| matrix_fn(ir, args, spec, labels));
    let energy = energy_fn(ir, args);
    quote!(#m #f #se #st #energy #dr #dv #dp)
}
