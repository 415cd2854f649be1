//! IR → Rust tokens. One module per model holding only what is specific to it: the
//! sizes, `INFO` and `Params` (`info`), the eight functions of the IR's tapes
//! (`tapes`), `Coefficients::new`, the fused `dynamics` and `equations` and the
//! one-output-at-a-time methods of `Configuration` (`fused`), the unrolled
//! `MassFactor` (`cholesky`), `DERIVED_LATEX` and `NOTES`, the bodies (`bodies`) and the
//! contact problem of the rolling discs (`contact`). What every model has in
//! common (`Model`, `state_derivative`, `state_derivative_with`, `linearize`, the structs
//! of the fused code) is written once by hand in `twbr-model` (`glue.rs`, the macro
//! `model_glue!`, which each generated module invokes). Output assignments are labelled
//! with their entry name (`labels`). The same numeric code, retyped to f32, is the
//! module's submodule `single`.

mod bodies;
mod cholesky;
mod code;
mod contact;
mod fused;
pub use fused::uses_recursion;
mod info;
mod labels;
mod tapes;

pub(crate) use labels::entry as entry_label;
pub(crate) use tapes::doc as function_doc;

use crate::ir::{Ir, Sizes, Summary};
use proc_macro2::{Group, Ident, Literal, Span, TokenStream, TokenTree};
use quote::quote;

/// The labels of the output assignments of a module, in the order they are emitted.
pub type Labels = Vec<String>;

/// The tokens of one model's module and the labels of its output assignments, in order;
/// [`crate::generate`] writes each label as a comment after its assignment.
pub struct Module {
    pub tokens: TokenStream,
    pub labels: Labels,
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// A float literal that round-trips exactly; negative ones in parentheses so they can
/// stand as operands.
fn float(v: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(v.abs());
    if v.is_sign_negative() {
        quote!((-#lit))
    } else {
        quote!(#lit)
    }
}

/// A float literal standing alone (an assigned value or a struct field).
fn float_plain(v: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(v.abs());
    if v.is_sign_negative() {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

/// The literals of `NQ NK NU NP` (q, q̇r, u and p sizes).
pub fn size_lits(s: Sizes) -> (Literal, Literal, Literal, Literal) {
    (
        usize_lit(s.q),
        usize_lit(s.qr_dot),
        usize_lit(s.u),
        usize_lit(s.p),
    )
}

fn usize_lit(v: usize) -> Literal {
    Literal::usize_unsuffixed(v)
}

/// `text`'s lines (paragraphs), each wrapped at 88 characters, as doc-comment lines.
pub(crate) fn wrap(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    for paragraph in text.split('\n') {
        let mut line = String::new();
        for word in paragraph.split_whitespace() {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > 88 {
                lines.push(std::mem::take(&mut line));
            }
            line.push(' ');
            line.push_str(word);
        }
        lines.push(line);
    }
    lines
}

/// `#[doc]` attributes of `text`, rendered as `///` lines (see [`wrap`]).
fn doc_lines(text: &str) -> TokenStream {
    let lines = wrap(text);
    quote!(#(#[doc = #lines])*)
}

/// The whole module of one model, with its single-precision submodule `single`.
pub fn model_module(ir: &Ir, ir_path: &str) -> Module {
    let mut labels = Labels::new();
    let header = info::header(ir, ir_path);
    let sizes = info::sizes(ir);
    let model_info = info::info(ir);
    let (double, recursive) = numeric(ir, &mut labels);
    let single = retype_f64_as_f32(numeric(ir, &mut labels).0);
    // How the glue's `state_derivative_with` gets q̈r: the module's `forward_dynamics`, or
    // `dynamics` and `MassFactor`.
    let path = if recursive {
        quote!(recursion)
    } else {
        quote!(cholesky)
    };
    let from_double = info::params_from_double(ir);
    let tail = info::latex_and_notes(ir);
    let bodies = bodies::bodies(ir, &code::Args::new(ir), &mut labels);
    let contact = contact::contact(ir, &code::Args::new(ir), &mut labels);
    let tokens = quote! {
        #header
        #sizes
        #model_info
        #double
        crate::glue::model_glue!(#path);

        /// The same functions in single precision (f32), for an FPU without doubles
        /// (Cortex-M4F, M7): the IR's constants rounded to f32, every operation in f32.
        pub mod single {
            pub use super::{INFO, NK, NP, NQ, NU, NX};
            use crate::{math::single as math, ModelError};
            use nalgebra::{SMatrix, SVector};
            type Energy = crate::Energy<f32>;
            #single
            #from_double
            crate::glue::model_glue!(single, #path);
        }
        #tail
        #bodies
        #contact
    };
    Module { tokens, labels }
}

/// What a model's module computes, in f64: `Params`, the tape functions, the fused pass
/// and the unrolled Cholesky factor; and whether the fused program has the
/// articulated-body recursion (`forward_dynamics`).
fn numeric(ir: &Ir, labels: &mut Labels) -> (TokenStream, bool) {
    let args = code::Args::new(ir);
    let params = info::params(ir);
    let functions = tapes::functions(ir, &args, labels);
    let prog = fused::program(ir);
    let fused = fused::fused(ir, &prog, &args, labels);
    let factor = cholesky::mass_factor(ir.sizes.qr_dot, &prog.outputs[0].entries);
    let recursive = fused::recursive(&prog);
    (quote!(#params #functions #fused #factor), recursive)
}

/// `tokens` with the type `f64` written as `f32`. The numeric code names its scalar type
/// only as `f64` and writes its literals unsuffixed, so this is its single-precision
/// version: the compiler rounds each literal to the nearest f32.
fn retype_f64_as_f32(tokens: TokenStream) -> TokenStream {
    tokens
        .into_iter()
        .map(|t| match t {
            TokenTree::Ident(i) if i == "f64" => TokenTree::Ident(Ident::new("f32", i.span())),
            TokenTree::Group(g) => {
                let mut inner = Group::new(g.delimiter(), retype_f64_as_f32(g.stream()));
                inner.set_span(g.span());
                TokenTree::Group(inner)
            }
            other => other,
        })
        .collect()
}

/// `generated/mod.rs`: the model modules and the list of models.
pub fn mod_file(irs: &[Summary]) -> TokenStream {
    // A model with `model.cargo_feature` is compiled only with that feature of twbr-model.
    let gate = |ir: &Summary| match &ir.model.cargo_feature {
        Some(feature) => quote!(#[cfg(feature = #feature)]),
        None => TokenStream::new(),
    };
    let mods = irs.iter().map(|ir| {
        let m = ident(&ir.model.name);
        let doc = match &ir.model.cargo_feature {
            Some(feature) => format!(" {} (feature `{feature}`).", ir.model.title),
            None => format!(" {}.", ir.model.title),
        };
        let cfg = gate(ir);
        quote!(#[doc = #doc] #cfg pub mod #m;)
    });
    let entries = irs.iter().map(|ir| {
        let m = ident(&ir.model.name);
        let (nq, nk, nu, np) = size_lits(ir.sizes);
        let cfg = gate(ir);
        quote!(#cfg &crate::Erased::<#m::Model, #nq, #nk, #nu, #np>::DRAWN)
    });
    quote! {
        #![doc = " The generated models (see `crates/twbr-model/ir/`)."]
        #(#mods)*

        /// Every generated model, as a trait object (feature `std`).
        #[cfg(feature = "std")]
        pub static MODELS: &[&dyn crate::DynModel] = &[#(#entries),*];
    }
}
