//! A model's self-description: the module doc and imports, the sizes, `INFO`, `Params`,
//! `DERIVED_LATEX` and `NOTES`.

use super::{float_plain, ident, usize_lit, wrap};
use crate::ir::{Ir, Quantity};
use proc_macro2::TokenStream;
use quote::quote;

fn names(list: &[Quantity]) -> String {
    list.iter()
        .map(|q| q.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The module doc, lint settings and imports.
pub fn header(ir: &Ir, ir_path: &str) -> TokenStream {
    let m = &ir.model;
    let doc = format!(
        "{}.\n\nGenerated from `{ir_path}` (model source `{}`, SHA-256 `{}`).\n\n\
         Coordinates q = [{}], quasi-velocities q̇r = [{}], inputs u = [{}].\n\n\
         The items every model has in common (`NX`, the structs `Coefficients`, \
         `Dynamics`, `MassFactor` and `Model`, `state_derivative`, \
         `state_derivative_with`, `linearize`) come from `crate::glue::model_glue!`.",
        m.title,
        m.source,
        m.source_sha256,
        names(&ir.coordinates),
        names(&ir.quasi_velocities),
        names(&ir.inputs),
    );
    let doc = wrap(&doc);
    quote! {
        #(#![doc = #doc])*
        #![allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::assign_op_pattern)]

        use crate::{math, Energy, ModelError, ModelInfo};
        use nalgebra::{SMatrix, SVector};
    }
}

/// `NQ NK NU NP`.
pub fn sizes(ir: &Ir) -> TokenStream {
    let (nq, nk, nu, np) = super::size_lits(ir.sizes);
    quote! {
        /// Number of generalized coordinates q.
        pub const NQ: usize = #nq;
        /// Number of independent quasi-velocities q̇r.
        pub const NK: usize = #nk;
        /// Number of inputs u.
        pub const NU: usize = #nu;
        /// Number of parameters.
        pub const NP: usize = #np;
    }
}

fn symbols(list: &[Quantity]) -> TokenStream {
    let items = list.iter().map(|q| {
        let (n, u, m) = (&q.name, &q.unit, &q.meaning);
        quote!(crate::Symbol { name: #n, unit: #u, meaning: #m })
    });
    quote!(&[#(#items),*])
}

/// `INFO`: names, units, meanings and defaults.
pub fn info(ir: &Ir) -> TokenStream {
    let m = &ir.model;
    let (name, title, source, sha) = (&m.name, &m.title, &m.source, &m.source_sha256);
    let version = crate::ir::IR_VERSION;
    let (coords, quasi, inputs) = (
        symbols(&ir.coordinates),
        symbols(&ir.quasi_velocities),
        symbols(&ir.inputs),
    );
    let params = ir.parameters.iter().map(|p| {
        let (n, u, m) = (&p.name, &p.unit, &p.meaning);
        let d = float_plain(p.default.unwrap_or(0.0));
        let pos = p.positive.unwrap_or(false);
        quote!(crate::Parameter { name: #n, unit: #u, meaning: #m, default: #d, positive: #pos })
    });
    quote! {
        /// Names, units, meanings and defaults of this model's quantities.
        pub static INFO: ModelInfo = ModelInfo {
            name: #name,
            title: #title,
            source: #source,
            source_sha256: #sha,
            ir_version: #version,
            coordinates: #coords,
            quasi_velocities: #quasi,
            inputs: #inputs,
            parameters: &[#(#params),*],
        };
    }
}

/// `Params` with its documented defaults and the vector conversions.
pub fn params(ir: &Ir) -> TokenStream {
    let ps = &ir.parameters;
    let fields = ps.iter().map(|p| {
        let f = ident(&p.name);
        let default = p.default.unwrap_or(f64::NAN);
        let doc = format!(" {} [{}], default {default}.", p.meaning, p.unit);
        quote!(#[doc = #doc] pub #f: f64,)
    });
    let defaults = ps.iter().map(|p| {
        let (f, v) = (ident(&p.name), float_plain(p.default.unwrap_or(0.0)));
        quote!(#f: #v,)
    });
    let from_vec = ps.iter().enumerate().map(|(i, p)| {
        let (f, i) = (ident(&p.name), usize_lit(i));
        quote!(#f: p[#i],)
    });
    let to_vec = ps.iter().map(|p| {
        let f = ident(&p.name);
        quote!(self.#f)
    });
    quote! {
        /// Physical parameters (SI units). `Params::default()` gives the documented defaults.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Params {
            #(#fields)*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { #(#defaults)* }
            }
        }

        impl Params {
            /// From a vector in the order of [`INFO`]`.parameters`.
            pub fn from_vector(p: &SVector<f64, NP>) -> Self {
                Params { #(#from_vec)* }
            }

            /// To a vector in the order of [`INFO`]`.parameters`.
            pub fn to_vector(&self) -> SVector<f64, NP> {
                SVector::<f64, NP>::from([#(#to_vec),*])
            }
        }
    }
}

/// The conversion of the double-precision `Params` to the single-precision ones (in
/// the `single` submodule), each value rounded to the nearest f32.
pub fn params_from_double(ir: &Ir) -> TokenStream {
    let fields = ir.parameters.iter().map(|p| {
        let f = ident(&p.name);
        quote!(#f: p.#f as f32,)
    });
    quote! {
        impl From<&super::Params> for Params {
            fn from(p: &super::Params) -> Self {
                Params { #(#fields)* }
            }
        }
    }
}

/// `DERIVED_LATEX` and `NOTES`.
pub fn latex_and_notes(ir: &Ir) -> TokenStream {
    let latex = ir.latex.iter().map(|(k, v)| quote!((#k, #v)));
    let notes = ir.notes.iter();
    quote! {
        /// The derived entries, simplified, in LaTeX: `m11`… (upper triangle of m), `f1`…,
        /// and `se1`… (row i of SE·u).
        pub static DERIVED_LATEX: &[(&str, &str)] = &[#(#latex),*];

        /// How the model reads its source, where the source is ambiguous or misprinted.
        pub static NOTES: &[&str] = &[#(#notes),*];
    }
}
