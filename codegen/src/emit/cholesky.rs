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

/// L·Y = B (forward), then Lᵀ·X = Y (backward), row by row over `tw_x: &mut [[f64; C]; n]`,
/// each row's update one loop over the C right-hand sides (contiguous, so it vectorises).
fn solve_by_rows(lnz: &[Vec<bool>]) -> TokenStream {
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
            quote!(- #l * tw_x[#kl][tw_c])
        });
        quote! {
            for tw_c in 0..C {
                tw_x[#il][tw_c] = (tw_x[#il][tw_c] #(#terms)*) * self.inv[#il];
            }
        }
    };
    let forward = (0..n).map(|i| step(i, (0..i).filter(|k| lnz[i][*k]).collect(), false));
    let backward = (0..n)
        .rev()
        .map(|i| step(i, (i + 1..n).filter(|k| lnz[*k][i]).collect(), true));
    quote!(#(#forward)* #(#backward)*)
}

/// Above this size `MassFactor::solve_rows` is two loops over the rows of the dense L
/// rather than unrolled over L's pattern: its unrolled form grows as n² loops over the
/// right-hand sides (hundreds of kilobytes of code at n = 32, fetched on every call), the
/// looped one stays a kilobyte and does the same operations in the same order, the
/// products with L's structural zeros aside.
const UNROLLED_ROWS_UP_TO: usize = 12;

/// [`solve_by_rows`] as loops over the rows of a dense L (`n` > [`UNROLLED_ROWS_UP_TO`]):
/// each row's right-hand sides in blocks of eight, a block's running sums held in
/// registers over the whole row of L (the same operations in the same order as the
/// unrolled form, so the same bits).
fn solve_by_rows_looped() -> TokenStream {
    // One triangular sweep: row `tw_i`'s sums over the rows `tw_done` already solved,
    // with the multipliers `$l(k)` for the k-th of them.
    let sweep = |l: TokenStream| {
        quote! {
            let tw_inv = self.inv[tw_i];
            let mut tw_c0 = 0;
            while tw_c0 + 8 <= C {
                let mut tw_acc = [0.0; 8];
                tw_acc.copy_from_slice(&tw_row[tw_c0..tw_c0 + 8]);
                for (tw_k, tw_xk) in tw_done.iter().enumerate() {
                    let tw_l = #l;
                    let tw_xs = &tw_xk[tw_c0..tw_c0 + 8];
                    for tw_j in 0..8 {
                        tw_acc[tw_j] -= tw_l * tw_xs[tw_j];
                    }
                }
                for tw_j in 0..8 {
                    tw_row[tw_c0 + tw_j] = tw_acc[tw_j] * tw_inv;
                }
                tw_c0 += 8;
            }
            for tw_c in tw_c0..C {
                let mut tw_acc = tw_row[tw_c];
                for (tw_k, tw_xk) in tw_done.iter().enumerate() {
                    tw_acc -= #l * tw_xk[tw_c];
                }
                tw_row[tw_c] = tw_acc * tw_inv;
            }
        }
    };
    let forward = sweep(quote!(self.l[(tw_i, tw_k)]));
    let backward = sweep(quote!(self.l[(tw_i + 1 + tw_k, tw_i)]));
    quote! {
        for tw_i in 0..NK {
            let (tw_done, tw_rest) = tw_x.split_at_mut(tw_i);
            let tw_row = &mut tw_rest[0];
            #forward
        }
        for tw_i in (0..NK).rev() {
            let (tw_head, tw_done) = tw_x.split_at_mut(tw_i + 1);
            let tw_row = &mut tw_head[tw_i];
            #backward
        }
    }
}

/// `impl MassFactor` for an `n`×`n` mass matrix with nonzeros `entries`.
pub fn mass_factor(n: usize, entries: &[[usize; 3]]) -> TokenStream {
    let (nz, lnz) = patterns(n, entries);
    let factor = (0..n).map(|j| factor_column(j, &nz, &lnz));
    let solve = solve_column(&lnz);
    let solve_rows = if n > UNROLLED_ROWS_UP_TO {
        solve_by_rows_looped()
    } else {
        solve_by_rows(&lnz)
    };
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

            /// Solves m·X = B for X in place, for many right-hand sides held by rows:
            /// `tw_x[i]` is row i of B on entry and row i of X on return.
            #[inline]
            #[allow(clippy::needless_range_loop)] // each row's update reads other rows too
            pub fn solve_rows<const C: usize>(&self, tw_x: &mut [[f64; C]; NK]) {
                #solve_rows
            }
        }
    }
}
