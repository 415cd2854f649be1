//! `MassFactor::new` and `MassFactor::solve`: the Cholesky factorisation m = L·Lᵀ and its
//! two triangular solves, unrolled over m's zero pattern (with fill-in).

use super::usize_lit;
use proc_macro2::TokenStream;
use quote::quote;

/// The zero patterns of an `n`×`n` symmetric matrix with nonzeros `entries` and of its
/// Cholesky factor L: `(nz, lnz)`, `lnz[i][j]` for i ≥ j.
fn patterns(n: usize, entries: &[[usize; 3]]) -> (Vec<Vec<bool>>, Vec<Vec<bool>>) {
    let mut nz = vec![vec![false; n]; n];
    for [r, c, _] in entries {
        nz[*r][*c] = true;
        nz[*c][*r] = true;
    }
    let mut lnz = vec![vec![false; n]; n];
    for j in 0..n {
        lnz[j][j] = true;
        for i in j + 1..n {
            lnz[i][j] = nz[i][j] || (0..j).any(|k| lnz[i][k] && lnz[j][k]);
        }
    }
    (nz, lnz)
}

/// Column j of L: its pivot, then the entries below it.
fn factor_column(j: usize, nz: &[Vec<bool>], lnz: &[Vec<bool>]) -> TokenStream {
    let jl = usize_lit(j);
    let terms = (0..j).filter(|k| lnz[j][*k]).map(|k| {
        let k = usize_lit(k);
        quote!(- tw_l[(#jl, #k)] * tw_l[(#jl, #k)])
    });
    let mut code = quote! {
        let tw_pivot = m[(#jl, #jl)] #(#terms)*;
        if !(tw_pivot > 0.0 && tw_pivot.is_finite()) {
            return Err(ModelError::SingularMassMatrix);
        }
        let tw_root = math::sqrt(tw_pivot);
        tw_l[(#jl, #jl)] = tw_root;
        tw_inv[#jl] = 1.0 / tw_root;
    };
    for i in (j + 1..nz.len()).filter(|i| lnz[*i][j]) {
        let il = usize_lit(i);
        let head = if nz[i][j] {
            quote!(m[(#il, #jl)])
        } else {
            quote!(0.0)
        };
        let terms = (0..j).filter(|k| lnz[i][*k] && lnz[j][*k]).map(|k| {
            let k = usize_lit(k);
            quote!(- tw_l[(#il, #k)] * tw_l[(#jl, #k)])
        });
        code.extend(quote! {
            tw_l[(#il, #jl)] = (#head #(#terms)*) * tw_inv[#jl];
        });
    }
    code
}

/// L·y = b (forward), then Lᵀ·x = y (backward), on column `tw_c` of `tw_x`.
fn solve_column(lnz: &[Vec<bool>]) -> TokenStream {
    let n = lnz.len();
    let step = |i: usize, ks: Vec<usize>, transposed: bool| {
        let il = usize_lit(i);
        let terms = ks.into_iter().map(|k| {
            let kl = usize_lit(k);
            let l = if transposed {
                quote!(self.l[(#kl, #il)])
            } else {
                quote!(self.l[(#il, #kl)])
            };
            quote!(- #l * tw_x[(#kl, tw_c)])
        });
        quote!(tw_x[(#il, tw_c)] = (tw_x[(#il, tw_c)] #(#terms)*) * self.inv[#il];)
    };
    let forward = (0..n).map(|i| step(i, (0..i).filter(|k| lnz[i][*k]).collect(), false));
    let backward = (0..n)
        .rev()
        .map(|i| step(i, (i + 1..n).filter(|k| lnz[*k][i]).collect(), true));
    quote!(#(#forward)* #(#backward)*)
}

/// `impl MassFactor` for an `n`×`n` mass matrix with nonzeros `entries`.
pub fn mass_factor(n: usize, entries: &[[usize; 3]]) -> TokenStream {
    let (nz, lnz) = patterns(n, entries);
    let factor = (0..n).map(|j| factor_column(j, &nz, &lnz));
    let solve = solve_column(&lnz);
    quote! {
        impl MassFactor {
            /// Factorises m; an error when m is not positive definite (or not finite).
            #[inline]
            pub fn new(m: &SMatrix<f64, NK, NK>) -> Result<Self, ModelError> {
                let mut tw_l = SMatrix::<f64, NK, NK>::zeros();
                let mut tw_inv = SVector::<f64, NK>::zeros();
                #(#factor)*
                Ok(MassFactor { l: tw_l, inv: tw_inv })
            }

            /// Solves m·X = B for X, column by column.
            #[inline]
            pub fn solve<const C: usize>(&self, b: &SMatrix<f64, NK, C>) -> SMatrix<f64, NK, C> {
                let mut tw_x = *b;
                for tw_c in 0..C {
                    #solve
                }
                tw_x
            }
        }
    }
}
