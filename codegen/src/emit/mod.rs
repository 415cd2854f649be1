//! IR → Rust tokens. One module per model holding only what is specific to it: the
//! sizes, `INFO` and `Params` (`info`), the seven functions of the IR's tapes
//! (`tapes`), `Coefficients::new` and the fused `dynamics` (`fused`), the unrolled
//! `MassFactor` (`cholesky`), `DERIVED_LATEX` and `NOTES`. What every model has in
//! common (`Model`, `state_derivative`, `state_derivative_with`, `linearize`, the structs
//! of the fused code) is written once by hand in `twbr-model` (`glue.rs`, the macro
//! `model_glue!`, which each generated module invokes). Output assignments are labelled
//! with their entry name (`labels`).

mod bodies;
mod cholesky;
mod code;
mod fused;
mod info;
mod labels;
mod tapes;

pub(crate) use labels::entry as entry_label;
pub(crate) use tapes::doc as function_doc;

use crate::ir::Ir;
use proc_macro2::{Ident, Literal, Span, TokenStream};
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
pub fn size_lits(ir: &Ir) -> (Literal, Literal, Literal, Literal) {
    let s = ir.sizes;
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

/// The whole module of one model.
pub fn model_module(ir: &Ir, ir_path: &str) -> Module {
    let args = code::Args::new(ir);
    let mut labels = Labels::new();
    let header = info::header(ir, ir_path);
    let sizes = info::sizes(ir);
    let model_info = info::info(ir);
    let params = info::params(ir);
    let functions = tapes::functions(ir, &args, &mut labels);
    let prog = fused::program(ir);
    let fused = fused::fused(ir, &prog, &args, &mut labels);
    let factor = cholesky::mass_factor(ir.sizes.qr_dot, &prog.outputs[0].entries);
    let tail = info::latex_and_notes(ir);
    let bodies = bodies::bodies(ir, &args, &mut labels);
    let tokens = quote! {
        #header
        #sizes
        #model_info
        #params
        #functions
        #fused
        #factor
        crate::glue::model_glue!();
        #tail
        #bodies
    };
    Module { tokens, labels }
}

/// `generated/mod.rs`: the model modules and the list of models.
pub fn mod_file(irs: &[Ir]) -> TokenStream {
    let mods = irs.iter().map(|ir| {
        let m = ident(&ir.model.name);
        let doc = format!(" {}.", ir.model.title);
        quote!(#[doc = #doc] pub mod #m;)
    });
    let entries = irs.iter().map(|ir| {
        let m = ident(&ir.model.name);
        let (nq, nk, nu, np) = size_lits(ir);
        quote!(&crate::Erased::<#m::Model, #nq, #nk, #nu, #np>::DRAWN)
    });
    quote! {
        #![doc = " The generated models (see `crates/twbr-model/ir/`)."]
        #(#mods)*

        /// Every generated model, as a trait object (feature `std`).
        #[cfg(feature = "std")]
        pub static MODELS: &[&dyn crate::DynModel] = &[#(#entries),*];
    }
}
