//! Entry names for the output assignments of generated code.
//!
//! Every assignment to an output entry ends with a comment naming the entry, 1-based:
//!
//! | output                      | entry (i, j)  | label            |
//! |-----------------------------|---------------|------------------|
//! | m (`mass_matrix`, `Dynamics::m`)    | m[i][j]  | `m<i><j>`     |
//! | f (`forces`, `Dynamics::f`)         | f[i]     | `f<i>`        |
//! | SE (`input_matrix`, `Dynamics::se`) | SE[i][j] | `se<i><j>`    |
//! | Sᵀ (`velocity_map`, `Dynamics::s_t`)| Sᵀ[i][j] | `st<i><j>`    |
//! | ∂r/∂q (`residual_jacobian`, 1st)    | row i, coordinate j       | `dr<i>/d<q_j>`   |
//! | ∂r/∂q̇r (`residual_jacobian`, 2nd)   | row i, quasi-velocity j   | `dr<i>/d<q̇r_j>`  |
//! | ∂(Sᵀq̇r)/∂q (`velocity_jacobian`)    | row i, coordinate j       | `dqdot<i>/d<q_j>` |
//!
//! where `<q_j>` and `<q̇r_j>` are the names of coordinate j and quasi-velocity j (e.g.
//! `dr2/dtheta_b1`, `dr2/dalpha_dot`). As in the IR's LaTeX keys, the two indices of a
//! matrix with more than 9 rows or columns are separated by `_` (`m10_11`).

use crate::ir::Ir;

/// The label of entry (`r`, `c`) (0-based) of output `output` of function `function`.
pub fn entry(ir: &Ir, function: &str, output: usize, r: usize, c: usize) -> String {
    let (i, j) = (r + 1, c + 1);
    let s = ir.sizes;
    let pair = |head: &str, rows: usize, cols: usize| {
        let sep = if rows.max(cols) > 9 { "_" } else { "" };
        format!("{head}{i}{sep}{j}")
    };
    match (function, output) {
        ("mass_matrix", _) => pair("m", s.qr_dot, s.qr_dot),
        ("forces", _) => format!("f{i}"),
        ("input_matrix", _) => pair("se", s.qr_dot, s.u),
        ("velocity_map", _) => pair("st", s.q, s.qr_dot),
        ("residual_jacobian", 0) => format!("dr{i}/d{}", ir.coordinates[c].name),
        ("residual_jacobian", _) => format!("dr{i}/d{}", ir.quasi_velocities[c].name),
        ("velocity_jacobian", _) => format!("dqdot{i}/d{}", ir.coordinates[c].name),
        _ => format!("{function}.{output}[{i}, {j}]"),
    }
}
