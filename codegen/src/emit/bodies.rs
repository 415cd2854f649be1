//! The bodies, for drawing: `NB`, `ND`, `BODIES` (how each body is drawn) and
//! `body_poses(q, p)` from the IR's optional `body_poses` tape, and the `crate::Bodies`
//! impl of the module's `Model` (feature `std`). Without `bodies` in the IR, a model has
//! no bodies (`NB = 0`). Drawing only: nothing here enters the equations.

use super::code::{body, Args};
use super::{doc_lines, ident, usize_lit, Labels};
use crate::ir::{BodyDecl, Ir, BODY_POSES};
use proc_macro2::TokenStream;
use quote::quote;

const DOC: &str = " Every body's centroid r(q) and rotation R(q) (the product of its chain of \
    elementary rotations, body frame → {OXYZ}), its mass and principal inertias, the dims \
    it is drawn with, and the contact point of each rolling disc with the ground; columns \
    in the order of `BODIES`. For drawing only.";

fn info(b: &BodyDecl) -> TokenStream {
    let name = &b.name;
    let drawn = ident(match b.drawn_as.as_str() {
        "disc" => "Disc",
        "box" => "Box",
        "cylinder" => "Cylinder",
        "sphere" => "Sphere",
        _ => "Inertia",
    });
    let axis = usize_lit(match b.axis.as_deref() {
        Some("x") => 0,
        Some("y") => 1,
        _ => 2,
    });
    let colour = match &b.colour {
        Some(c) => quote!(Some(#c)),
        None => quote!(None),
    };
    quote!(crate::BodyInfo { name: #name, drawn_as: crate::DrawnAs::#drawn, axis: #axis, colour: #colour })
}

/// `NB`, `ND`, `BODIES`, `body_poses` and `impl crate::Bodies for Model`.
pub fn bodies(ir: &Ir, args: &Args, labels: &mut Labels) -> TokenStream {
    let nb = ir.bodies.len();
    let nd = ir.bodies.iter().filter(|b| b.drawn_as == "disc").count();
    let (nb_lit, nr_lit, nd_lit) = (usize_lit(nb), usize_lit(3 * nb), usize_lit(nd));
    let infos = ir.bodies.iter().map(info);
    let head = quote! {
        /// Number of bodies.
        pub const NB: usize = #nb_lit;
        /// Number of rolling discs (contact points).
        pub const ND: usize = #nd_lit;
        /// How each body is drawn, in the order of `body_poses`' columns.
        pub static BODIES: &[crate::BodyInfo] = &[#(#infos),*];
    };
    let ty = quote!(crate::BodyFrames<NB, #nr_lit, ND>);
    let Some(f) = ir.function(BODY_POSES.0) else {
        return quote! {
            #head
            #[cfg(feature = "std")]
            impl crate::Bodies<NQ, NP> for Model {
                const BODIES: &'static [crate::BodyInfo] = BODIES;
                fn body_poses(_q: &SVector<f64, NQ>, _p: &SVector<f64, NP>) -> crate::BodyPoses {
                    crate::BodyPoses::default()
                }
            }
        };
    };
    let (lets, outs) = body(f, args);
    let mut decls = TokenStream::new();
    let mut fields = Vec::new();
    for (o, out) in f.outputs.iter().enumerate() {
        let field = ident(&out.name);
        let (rows, cols) = (usize_lit(out.rows), usize_lit(out.cols));
        let mty = quote!(SMatrix<f64, #rows, #cols>);
        if outs[o].is_empty() {
            fields.push(quote!(#field: <#mty>::zeros()));
            continue;
        }
        let var = ident(&format!("tw_out{o}"));
        let sets: Vec<TokenStream> = outs[o]
            .iter()
            .map(|(r, c, v)| {
                labels.push(super::labels::entry(ir, BODY_POSES.0, o, *r, *c));
                let (r, c) = (usize_lit(*r), usize_lit(*c));
                quote!(#var[(#r, #c)] = #v;)
            })
            .collect();
        decls.extend(quote!(let mut #var = <#mty>::zeros(); #(#sets)*));
        fields.push(quote!(#field: #var));
    }
    let arg_list = super::tapes::arg_list(f);
    let doc = doc_lines(DOC);
    quote! {
        #head
        #doc
        #[inline]
        pub fn body_poses(#arg_list) -> #ty {
            #lets
            #decls
            crate::BodyFrames { #(#fields),* }
        }

        #[cfg(feature = "std")]
        impl crate::Bodies<NQ, NP> for Model {
            const BODIES: &'static [crate::BodyInfo] = BODIES;
            fn body_poses(q: &SVector<f64, NQ>, p: &SVector<f64, NP>) -> crate::BodyPoses {
                body_poses(q, &Params::from_vector(p)).to_poses()
            }
        }
    }
}
