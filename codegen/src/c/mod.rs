//! IR → a C99 library per model: `twbr_<model>.h` (sizes, prototypes, docs) and
//! `twbr_<model>.c` (the tapes as straight-line C, `expr`, and m, f, SE, Sᵀ merged into one
//! static `dynamics` with subexpressions shared; the Cholesky solve,
//! `state_derivative` and `linearize`, `algorithms`), each function in `double` and, with
//! the suffix `_f32`, in `float`. Matrices are row-major; no allocation, no global state,
//! only `<math.h>`.

mod algorithms;
mod expr;
#[cfg(test)]
mod tests;

use crate::ir::{Function, Ir, Output, Quantity};
use crate::HEADER;

/// Where the C files go, relative to the repository root.
pub const C_DIR: &str = "crates/twbr-model/c";

/// The floating-point type of one variant of the library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// `double`, the libm functions `sin`, `cos`, …; no suffix.
    F64,
    /// `float`, `sinf`, `cosf`, …, `f` literals; suffix `_f32`.
    F32,
}

impl Precision {
    /// Both variants, in the order they are written.
    pub const ALL: [Precision; 2] = [Precision::F64, Precision::F32];

    /// The C type.
    pub fn ty(self) -> &'static str {
        match self {
            Precision::F64 => "double",
            Precision::F32 => "float",
        }
    }

    /// The suffix of the function names.
    pub fn suffix(self) -> &'static str {
        match self {
            Precision::F64 => "",
            Precision::F32 => "_f32",
        }
    }

    /// The `<math.h>` function `name` of this type (`sin` or `sinf`).
    pub fn math(self, name: &str) -> String {
        match self {
            Precision::F64 => name.to_string(),
            Precision::F32 => format!("{name}f"),
        }
    }

    /// A literal standing alone: the shortest text that reads back as `v` in this type.
    pub fn literal(self, v: f64) -> String {
        match self {
            Precision::F64 => format!("{v:?}"),
            // A literal beyond float's range rounds to ±infinity, as the conversion would.
            Precision::F32 if !(v as f32).is_finite() => {
                format!("{}HUGE_VALF", if v < 0.0 { "-" } else { "" })
            }
            Precision::F32 => format!("{:?}f", v as f32),
        }
    }

    /// A literal as an operand (negative ones in parentheses).
    pub fn operand(self, v: f64) -> String {
        if v.is_sign_negative() {
            format!("({})", self.literal(v))
        } else {
            self.literal(v)
        }
    }
}

/// The public tape functions: name, neutral doc, and the layout of each output.
const TAPE_FUNCTIONS: [(&str, &str); 5] = [
    (
        "mass_matrix",
        "The reduced mass matrix m(q) = S M S^T (NK x NK), symmetric positive definite.",
    ),
    (
        "forces",
        "The force vector f(q, qr_dot) = -S (M dS^T/dt qr_dot + V(q, q_dot)) (NK), with \
         q_dot = S^T qr_dot.",
    ),
    (
        "input_matrix",
        "The input matrix SE(q) (NK x NU): column j is the effect of input u_j on \
         m qr_ddot. Writes nothing when NU = 0.",
    ),
    (
        "velocity_map",
        "The velocity map S^T(q) (NQ x NK): q_dot = S^T(q) qr_dot; S spans the null space \
         of the constraint matrix A(q).",
    ),
    (
        "energy",
        "Kinetic energy T, potential energy U and the dissipated power q_dot^T dD/dq_dot of \
         the dissipation function D, at q_dot = S^T qr_dot (one value each).",
    ),
];

/// The tapes of the static `dynamics`: m, f, SE and Sᵀ in one pass, subexpressions shared.
const DYNAMICS: [&str; 4] = ["mass_matrix", "forces", "input_matrix", "velocity_map"];

const STATE_DERIVATIVE_DOC: &str = "Forward dynamics: q_dot = S^T qr_dot (NQ) and qr_ddot \
    (NK) from m qr_ddot = f + SE u, by a Cholesky factorisation of m. Returns 0; 1 when m(q) \
    is not positive definite, 2 when a result is not finite (the outputs are then not \
    meaningful).";

const LINEARIZE_DOC: &str = "The exact linearization of x_dot = [S^T qr_dot, qr_ddot] at \
    x = [q, qr_dot] and u: A = dx_dot/dx (NX x NX) = [[d(S^T qr_dot)/dq, S^T], \
    [m^-1 dr/dq, m^-1 dr/dqr_dot]] and B = dx_dot/du (NX x NU) = [[0], [m^-1 SE]], from the \
    Jacobians of the residual r = f + SE u - m qr_ddot at qr_ddot = m^-1 (f + SE u). \
    Returns as the state derivative.";

/// The names used in one model's C: function prefix `twbr_<model>`, macro prefix
/// `TWBR_<MODEL>`.
struct Names {
    model: String,
    prefix: String,
    macros: String,
}

impl Names {
    fn new(ir: &Ir) -> Self {
        let model = ir.model.name.clone();
        Names {
            prefix: format!("twbr_{model}"),
            macros: format!("TWBR_{}", model.to_ascii_uppercase()),
            model,
        }
    }
}

/// `text` as a C block comment, wrapped at 88 characters, `*/` defused.
fn comment(text: &str) -> String {
    let mut out = String::from("/**\n");
    for line in crate::emit::wrap(&text.replace("*/", "* /")) {
        out.push_str(&format!(" *{line}\n"));
    }
    out.push_str(" */\n");
    out
}

/// A function's doc: `base`, then the model's own equation numbers if the IR gives them.
fn function_doc(ir: &Ir, function: &str, base: &str) -> String {
    crate::emit::function_doc(ir, function, base)
}

/// `const T *q, const T *p, T *m`: the tape's arguments, then its outputs.
fn tape_params(ir: &Ir, function: &str, prec: Precision) -> String {
    let f = ir.function(function).expect("checked by Ir::parse");
    let ty = prec.ty();
    let inputs = f.arguments.iter().map(|a| format!("const {ty} *{a}"));
    let outputs = f.outputs.iter().map(|o| format!("{ty} *{}", o.name));
    inputs.chain(outputs).collect::<Vec<_>>().join(", ")
}

/// The C function computing the outputs of `functions` (merged into one program),
/// `static` unless it is one of the public tape functions.
fn c_function(ir: &Ir, names: &Names, name: &str, functions: &[&str], prec: Precision) -> String {
    let fs: Vec<&Function> = functions
        .iter()
        .map(|f| ir.function(f).expect("checked by Ir::parse"))
        .collect();
    let body = expr::body(&fs, prec);
    let public = TAPE_FUNCTIONS.iter().any(|(n, _)| *n == name);
    // The arguments of any of the tapes, in the IR's order.
    let args: Vec<&str> = ["q", "qr_dot", "qr_ddot", "u", "p"]
        .into_iter()
        .filter(|a| fs.iter().any(|f| f.arguments.iter().any(|b| b == a)))
        .collect();
    // Each output with its function and its index there (for the entry labels).
    let outputs: Vec<(&str, usize, &Output)> = fs
        .iter()
        .flat_map(|f| {
            f.outputs
                .iter()
                .enumerate()
                .map(|(i, o)| (f.name.as_str(), i, o))
        })
        .collect();
    let ty = prec.ty();
    let params: Vec<String> = args
        .iter()
        .map(|a| format!("const {ty} *{a}"))
        .chain(outputs.iter().map(|(_, _, o)| format!("{ty} *{}", o.name)))
        .collect();
    let mut out = format!(
        "\n{}void {}_{name}{}({})\n{{\n",
        if public { "" } else { "static " },
        names.prefix,
        prec.suffix(),
        params.join(", ")
    );
    for a in &args {
        if !body.reads.contains(*a) {
            out.push_str(&format!("    (void){a};\n"));
        }
    }
    for line in &body.lines {
        out.push_str(&format!("    {line}\n"));
    }
    for ((function, oi, o), values) in outputs.iter().zip(&body.outputs) {
        if values.is_empty() {
            out.push_str(&format!("    (void){};\n", o.name));
        }
        for (i, v) in values.iter().enumerate() {
            let label = match *function {
                "energy" => o.name.clone(),
                _ => crate::emit::entry_label(ir, function, *oi, i / o.cols, i % o.cols),
            };
            out.push_str(&format!("    {}[{i}] = {v}; /* {label} */\n", o.name));
        }
    }
    out.push_str("}\n");
    out
}

fn default_params(ir: &Ir, names: &Names, prec: Precision) -> String {
    let mut out = format!(
        "\nvoid {}_default_params{}({} *p)\n{{\n",
        names.prefix,
        prec.suffix(),
        prec.ty()
    );
    for (i, q) in ir.parameters.iter().enumerate() {
        let v = q.default.expect("checked by Ir::parse");
        out.push_str(&format!(
            "    p[{i}] = {}; /* {} [{}] */\n",
            prec.literal(v),
            q.name,
            q.unit
        ));
    }
    out.push_str("}\n");
    out
}

/// The prototypes of one precision, each with its doc.
fn prototypes(ir: &Ir, names: &Names, prec: Precision) -> String {
    let (p, s, t) = (&names.prefix, prec.suffix(), prec.ty());
    let state = format!("const {t} *q, const {t} *qr_dot, const {t} *u, const {t} *p");
    let mut decls: Vec<(String, String)> = vec![(
        "The default parameters, in the order listed above (NP).".into(),
        format!("void {p}_default_params{s}({t} *p);"),
    )];
    for (name, base) in TAPE_FUNCTIONS {
        decls.push((
            function_doc(ir, name, base),
            format!("void {p}_{name}{s}({});", tape_params(ir, name, prec)),
        ));
    }
    decls.push((
        STATE_DERIVATIVE_DOC.into(),
        format!("int {p}_state_derivative{s}({state}, {t} *q_dot, {t} *qr_ddot);"),
    ));
    decls.push((
        LINEARIZE_DOC.into(),
        format!("int {p}_linearize{s}({state}, {t} *a, {t} *b);"),
    ));
    let mut out = String::new();
    for (doc, decl) in decls {
        let doc = match prec {
            Precision::F64 => doc,
            Precision::F32 => format!("{doc} In single precision (float)."),
        };
        out.push('\n');
        out.push_str(&comment(&doc));
        out.push_str(&decl);
        out.push('\n');
    }
    out
}

fn quantity_list(list: &[Quantity]) -> String {
    if list.is_empty() {
        return "none".into();
    }
    let items: Vec<String> = list
        .iter()
        .enumerate()
        .map(|(i, q)| format!("{i} {} [{}]", q.name, q.unit))
        .collect();
    items.join(", ")
}

/// `twbr_<model>.h`.
pub fn header(ir: &Ir) -> String {
    let names = Names::new(ir);
    let (m, s) = (&names.macros, ir.sizes);
    let about = format!(
        "{}: {}.\n\nC99 library generated from the model's IR, the same expressions as the \
         Rust crate twbr-model. Each function exists in double and, with the suffix _f32, in \
         float. Matrices are row-major; nothing is allocated; link with -lm.\n\nq (NQ): {}.\n\
         qr_dot (NK): {}.\nu (NU): {}.\np (NP): {}.",
        ir.model.title,
        ir.model.description.trim_end_matches('.'),
        quantity_list(&ir.coordinates),
        quantity_list(&ir.quasi_velocities),
        quantity_list(&ir.inputs),
        quantity_list(&ir.parameters),
    );
    let mut out = format!("{HEADER}\n{}", comment(&about));
    out.push_str(&format!("\n#ifndef {m}_H\n#define {m}_H\n\n"));
    for (what, n) in [
        ("NQ", s.q),
        ("NK", s.qr_dot),
        ("NU", s.u),
        ("NP", s.p),
        ("NX", s.q + s.qr_dot),
    ] {
        out.push_str(&format!("#define {m}_{what} {n}\n"));
    }
    out.push_str("\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n");
    for prec in Precision::ALL {
        out.push_str(&prototypes(ir, &names, prec));
    }
    out.push_str(&format!(
        "\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {m}_H */\n"
    ));
    out
}

/// `twbr_<model>.c`.
pub fn source(ir: &Ir) -> String {
    let names = Names::new(ir);
    let se = (ir.sizes.qr_dot * ir.sizes.u).max(1);
    let mut out = format!(
        "{HEADER}\n#include <math.h>\n\n#include \"twbr_{}.h\"\n",
        names.model
    );
    for prec in Precision::ALL {
        out.push_str(&default_params(ir, &names, prec));
        for function in [
            "mass_matrix",
            "forces",
            "input_matrix",
            "velocity_map",
            "energy",
            "residual_jacobian",
            "velocity_jacobian",
        ] {
            out.push_str(&c_function(ir, &names, function, &[function], prec));
        }
        out.push_str(&c_function(ir, &names, "dynamics", &DYNAMICS, prec));
        out.push_str(&algorithms::helpers(&names.prefix, &names.macros, prec));
        out.push_str(&algorithms::public(&names.prefix, &names.macros, prec, se));
    }
    out
}

/// The paths of a model's header and source, relative to the root.
pub fn paths(model: &str) -> [String; 2] {
    let base = format!("{C_DIR}/twbr_{model}");
    [format!("{base}.h"), format!("{base}.c")]
}

/// The two files of one model: `(path relative to the root, contents)`.
pub fn files(ir: &Ir) -> [(String, String); 2] {
    let [h, c] = paths(&ir.model.name);
    [(h, header(ir)), (c, source(ir))]
}
