//! The rolling discs' contact forces: `WHEELS`, `CONTACT_REFUSED` and, when the IR has
//! the tape, `contact_problem(q, q̇r, q̈r, u, p)`, and the `crate::Contact` impl of the
//! module's `Model` (feature `std`), through which `twbr_model::contact::solve` gives
//! the forces. Double precision only: the `single` module and the C library have none.

use super::code::{body, Args};
use super::{doc_lines, usize_lit, Labels};
use crate::ir::{Ir, CONTACT_PROBLEM, CONTACT_UNKNOWNS, PERTURBATIONS};
use proc_macro2::TokenStream;
use quote::quote;

const DOC: &str = " The contact problem of the rolling discs: with ξ six coordinates of a rigid \
    motion of the whole system (about the first disc's contact point), `jt` (NQ + 6 rows) \
    has per disc the columns Jᵀe_z, Jᵀf, Jᵀl (J the Jacobian of the velocity of the \
    disc's material point at its contact point, f its heading, l = e_z × f) and the \
    moment about its axle, and `residual` is Lagrange's residual of the lifted system at \
    ξ = 0, q̇ = Sᵀq̇r, q̈ = Sᵀq̈r + Ṡᵀq̇r: `residual` = `jt` · (N, L, T, M per disc). \
    `twbr_model::contact::solve` solves it.";

/// `WHEELS`, `CONTACT_REFUSED`, `contact_problem` and `impl crate::Contact for Model`.
pub fn contact(ir: &Ir, args: &Args, labels: &mut Labels) -> TokenStream {
    let wheels: Vec<&str> = ir
        .contact
        .as_ref()
        .map(|c| c.wheels.iter().map(String::as_str).collect())
        .unwrap_or_default();
    let refused = match ir.contact.as_ref().and_then(|c| c.refused.as_deref()) {
        Some(r) => quote!(Some(#r)),
        None => quote!(None),
    };
    let head = quote! {
        /// The bodies declared as rolling discs, in body order (the wheels of the contact
        /// forces).
        pub static WHEELS: &[&str] = &[#(#wheels),*];
        /// Why this model has no contact forces, if it has rolling discs but none.
        pub const CONTACT_REFUSED: Option<&str> = #refused;
    };
    let impl_head = quote! {
        const WHEELS: &'static [&'static str] = WHEELS;
        const REFUSED: Option<&'static str> = CONTACT_REFUSED;
    };
    let Some(f) = ir.function(CONTACT_PROBLEM.0) else {
        return quote! {
            #head
            #[cfg(feature = "std")]
            impl crate::Contact<NQ, NK, NU, NP> for Model {
                #impl_head
                fn contact_problem(
                    _q: &SVector<f64, NQ>,
                    _qr_dot: &SVector<f64, NK>,
                    _qr_ddot: &SVector<f64, NK>,
                    _u: &SVector<f64, NU>,
                    _p: &SVector<f64, NP>,
                ) -> Option<crate::ContactProblem> {
                    None
                }
            }
        };
    };
    let rows = usize_lit(ir.sizes.q + PERTURBATIONS);
    let cols = usize_lit(CONTACT_UNKNOWNS * wheels.len());
    let tys = [
        quote!(SMatrix<f64, #rows, #cols>),
        quote!(SVector<f64, #rows>),
    ];
    let (lets, outs) = body(f, args);
    let (decls, results) = super::tapes::outputs(ir, CONTACT_PROBLEM.0, &tys, &outs, labels);
    let arg_list = super::tapes::arg_list(f);
    let doc = doc_lines(DOC);
    let [jt_ty, r_ty] = tys;
    quote! {
        #head
        #doc
        #[inline]
        pub fn contact_problem(#arg_list) -> (#jt_ty, #r_ty) {
            #lets
            #decls
            (#(#results),*)
        }

        #[cfg(feature = "std")]
        impl crate::Contact<NQ, NK, NU, NP> for Model {
            #impl_head
            fn contact_problem(
                q: &SVector<f64, NQ>,
                qr_dot: &SVector<f64, NK>,
                qr_ddot: &SVector<f64, NK>,
                u: &SVector<f64, NU>,
                p: &SVector<f64, NP>,
            ) -> Option<crate::ContactProblem> {
                let (jt, residual) = contact_problem(q, qr_dot, qr_ddot, u, &Params::from_vector(p));
                Some(crate::ContactProblem::new(NQ, jt.as_slice(), residual.as_slice()))
            }
        }
    }
}
