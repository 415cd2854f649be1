//! Entry names for the output assignments of generated code.
//!
//! The scheme: every assignment to an output entry ends with a comment naming the entry,
//! indices 1-based, row first (`tw_out0[(2, 0)] = t10; // m31`):
//!
//! - m (`mass_matrix`, `Dynamics::m`): `m<i><j>`;
//! - f (`forces`, `Dynamics::f`): `f<i>`;
//! - SE (`input_matrix`, `Dynamics::se`): `se<i><j>`;
//! - Sᵀ (`velocity_map`, `Dynamics::s_t`): `st<i><j>`;
//! - ∂r/∂q and ∂r/∂q̇r (`residual_jacobian`): `dr<i>/d<name>`, the name of coordinate or
//!   quasi-velocity j (`dr2/dtheta_b1`, `dr2/dalpha_dot`);
//! - ∂(Sᵀq̇r)/∂q (`velocity_jacobian`): `dqdot<i>/d<name>` (`dqdot1/dalpha`);
//! - ∂r/∂p (`parameter_jacobian`): `dr<i>/d<name>`, the name of parameter j (`dr2/dk`);
//! - `body_poses`: `r<i>/<body>` (centroid), `R<i><k>/<body>` (rotation), `p<i>/contact<j>`,
//!   `m/<body>`, `jxx/<body>`…, `dim<i>/<body>`.
//! - `contact_problem`: `jt<i>/<normal|longitudinal|lateral|moment>/<wheel>`, `ra<i>`.
//! - `forward_dynamics` (`Forward::qr_ddot`, `Forward::pivots`): `qrdd<i>`, `pivot<i>`.
//!
//! As in the IR's LaTeX keys (`m1_10`), the two indices of a matrix with more than 9 rows
//! or columns are separated by `_`.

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
        ("parameter_jacobian", _) => format!("dr{i}/d{}", ir.parameters[c].name),
        ("body_poses", 1) => format!("R{i}{}/{}", c % 3 + 1, body_name(ir, c / 3)),
        ("body_poses", 2) => format!("p{i}/contact{j}"),
        ("body_poses", 3) => {
            let what = ["m", "jxx", "jyy", "jzz"][r];
            format!("{what}/{}", body_name(ir, c))
        }
        ("body_poses", 4) => format!("dim{i}/{}", body_name(ir, c)),
        ("body_poses", _) => format!("r{i}/{}", body_name(ir, c)),
        ("contact_problem", 0) => {
            let what = ["normal", "longitudinal", "lateral", "moment"][c % 4];
            format!("jt{i}/{what}/{}", wheel_name(ir, c / 4))
        }
        ("contact_problem", _) => format!("ra{i}"),
        ("forward_dynamics", 0) => format!("qrdd{i}"),
        ("forward_dynamics", _) => format!("pivot{i}"),
        _ => format!("{function}.{output}[{i}, {j}]"),
    }
}

fn wheel_name(ir: &Ir, i: usize) -> &str {
    ir.contact
        .as_ref()
        .and_then(|c| c.wheels.get(i))
        .map_or("?", String::as_str)
}

fn body_name(ir: &Ir, j: usize) -> &str {
    ir.bodies.get(j).map_or("?", |b| b.name.as_str())
}
