//! The IR (version 1): a self-describing JSON expression tape per model, written by
//! `derive/` and read here. [`Ir::parse`] checks everything codegen relies on, so a
//! malformed file gives an error naming what and where, never a panic.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;

/// The IR version this codegen reads.
pub const IR_VERSION: u32 = 1;

/// The functions every model's IR must provide, with their arguments.
pub const FUNCTIONS: [(&str, &[&str]); 8] = [
    ("mass_matrix", &["q", "p"]),
    ("forces", &["q", "qr_dot", "p"]),
    ("input_matrix", &["q", "p"]),
    ("velocity_map", &["q", "p"]),
    ("energy", &["q", "qr_dot", "p"]),
    // ∂r/∂q and ∂r/∂q̇r of r = f + SE·u − m·q̈r (24), for the exact linearization.
    ("residual_jacobian", &["q", "qr_dot", "qr_ddot", "u", "p"]),
    // ∂(Sᵀ(q)·q̇r)/∂q (21).
    ("velocity_jacobian", &["q", "qr_dot", "p"]),
    // ∂r/∂p of the same residual, for identification and design sensitivity.
    ("parameter_jacobian", &["q", "qr_dot", "qr_ddot", "u", "p"]),
];

/// The optional function of the IR: the bodies' poses for drawing (see [`BodyDecl`]);
/// present together with the IR's `bodies`.
pub const BODY_POSES: (&str, &[&str]) = ("body_poses", &["q", "p"]);

/// The optional function of the IR: the contact problem of the rolling discs (see
/// [`ContactDecl`]); present when the IR's `contact` is and does not refuse.
pub const CONTACT_PROBLEM: (&str, &[&str]) =
    ("contact_problem", &["q", "qr_dot", "qr_ddot", "u", "p"]);

/// The optional function of the IR: the forward dynamics q̈r(q, q̇r, u) of a model whose
/// bodies form a kinematic tree, by the articulated-body recursion (derive's
/// `articulated.py`), with its pivots (all positive exactly when m(q) is positive
/// definite).
pub const FORWARD_DYNAMICS: (&str, &[&str]) = ("forward_dynamics", &["q", "qr_dot", "u", "p"]);

/// The number of perturbation coordinates ξ (a rigid motion of the whole system) of the
/// contact problem: rows NQ…NQ+5 of its outputs.
pub const PERTURBATIONS: usize = 6;

/// The unknowns of each rolling disc in the contact problem: the normal, longitudinal and
/// lateral forces and the ground's moment about the axle.
pub const CONTACT_UNKNOWNS: usize = 4;

/// The rolling discs' contact forces, from the IR's optional `contact` (models with
/// `mdl.rolling_disc`): the discs in body order, and why their forces are not derived,
/// if they are not.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactDecl {
    /// The bodies declared as rolling discs, in body order.
    pub wheels: Vec<String>,
    /// One line: why the model has no contact forces (then there is no `contact_problem`).
    pub refused: Option<String>,
}

/// How a body is drawn, from the IR's optional `bodies` (drawing only: nothing of it
/// enters the equations).
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDecl {
    /// The body's name in the model file.
    pub name: String,
    /// `disc` (a rolling disc), `box`, `cylinder`, `sphere` (a declared shape) or
    /// `inertia` (the box of its mass and principal inertias).
    pub drawn_as: String,
    /// The body-frame axis of a disc's axle or of a cylinder (`x`, `y`, `z`), else null.
    pub axis: Option<String>,
    /// `#rrggbb`, or null.
    pub colour: Option<String>,
}

/// The `drawn_as` values of [`BodyDecl`].
pub const DRAWN_AS: [&str; 5] = ["disc", "box", "cylinder", "sphere", "inertia"];

/// Why an IR file was rejected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IrError {
    /// Where in the file (e.g. `functions[1] (forces).tape[17]`).
    pub location: String,
    /// What is wrong.
    pub problem: String,
}

impl fmt::Display for IrError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location, self.problem)
    }
}

impl std::error::Error for IrError {}

fn err(location: impl Into<String>, problem: impl Into<String>) -> IrError {
    IrError {
        location: location.into(),
        problem: problem.into(),
    }
}

/// `f`'s outputs must be `want` (name, rows, cols), in that order.
fn check_outputs(
    f: &Function,
    want: &[(&str, usize, usize)],
    location: String,
) -> Result<(), IrError> {
    let got: Vec<(&str, usize, usize)> = f
        .outputs
        .iter()
        .map(|o| (o.name.as_str(), o.rows, o.cols))
        .collect();
    if got != want {
        return Err(err(
            location,
            format!("outputs must be {want:?} (name, rows, cols), got {got:?}"),
        ));
    }
    Ok(())
}

/// Model identity and provenance.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMeta {
    pub name: String,
    pub title: String,
    pub description: String,
    pub source: String,
    pub source_sha256: String,
    /// The equation numbers the model file gives for a function (function name → e.g.
    /// `"(28)–(29)"`); empty when it gives none. Generated docs cite only these.
    #[serde(default)]
    pub equations: BTreeMap<String, String>,
    /// The non-default Cargo feature of twbr-model that compiles this model's module in
    /// (`#[cfg(feature = "…")]` on the module and its `MODELS` entry); `None`: always.
    #[serde(default)]
    pub cargo_feature: Option<String>,
}

/// Sizes of the arguments.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sizes {
    pub q: usize,
    pub qr_dot: usize,
    pub u: usize,
    pub p: usize,
}

/// A named quantity (coordinate, quasi-velocity, input, parameter).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    pub name: String,
    pub unit: String,
    pub meaning: String,
    pub latex: String,
    #[serde(default)]
    pub default: Option<f64>,
    #[serde(default)]
    pub positive: Option<bool>,
}

/// One output matrix of a function; entries not listed are structural zeros.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    pub name: String,
    pub rows: usize,
    pub cols: usize,
    /// `[row, col, tape index]`.
    pub entries: Vec<[usize; 3]>,
}

/// One instruction of a tape.
#[derive(Debug, Clone, PartialEq)]
pub enum Instr {
    /// Element `index` of argument `arg`.
    Input { arg: String, index: usize },
    /// A literal.
    Const(f64),
    /// A unary operation on an earlier instruction.
    Unary(UnaryOp, usize),
    /// A binary operation on two earlier instructions.
    Binary(BinaryOp, usize, usize),
}

/// Unary operations of the IR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    Neg,
    Sq,
    Twice,
    Inv,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Atan,
    Tanh,
    Exp,
    Log,
    Abs,
}

/// Binary operations of the IR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Atan2,
}

impl UnaryOp {
    fn from_name(s: &str) -> Option<Self> {
        use UnaryOp::*;
        Some(match s {
            "neg" => Neg,
            "sq" => Sq,
            "twice" => Twice,
            "inv" => Inv,
            "sqrt" => Sqrt,
            "sin" => Sin,
            "cos" => Cos,
            "tan" => Tan,
            "atan" => Atan,
            "tanh" => Tanh,
            "exp" => Exp,
            "log" => Log,
            "abs" => Abs,
            _ => return None,
        })
    }

    /// Evaluates the operation (used by the reference interpreter).
    pub fn apply(self, a: f64) -> f64 {
        use UnaryOp::*;
        match self {
            Neg => -a,
            Sq => a * a,
            Twice => 2.0 * a,
            Inv => 1.0 / a,
            Sqrt => a.sqrt(),
            // libm, as the generated code calls it (twbr_model::math).
            Sin => libm::sin(a),
            Cos => libm::cos(a),
            Tan => libm::tan(a),
            Atan => libm::atan(a),
            Tanh => libm::tanh(a),
            Exp => libm::exp(a),
            Log => libm::log(a),
            Abs => a.abs(),
        }
    }
}

impl BinaryOp {
    fn from_name(s: &str) -> Option<Self> {
        use BinaryOp::*;
        Some(match s {
            "add" => Add,
            "sub" => Sub,
            "mul" => Mul,
            "div" => Div,
            "pow" => Pow,
            "atan2" => Atan2,
            _ => return None,
        })
    }

    /// Evaluates the operation (used by the reference interpreter).
    pub fn apply(self, a: f64, b: f64) -> f64 {
        use BinaryOp::*;
        match self {
            Add => a + b,
            Sub => a - b,
            Mul => a * b,
            Div => a / b,
            Pow => libm::pow(a, b),
            Atan2 => libm::atan2(a, b),
        }
    }
}

/// One generated function: arguments, tape, outputs.
#[derive(Debug, Clone)]
pub struct Function {
    pub name: String,
    pub arguments: Vec<String>,
    pub tape: Vec<Instr>,
    pub outputs: Vec<Output>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFunction {
    name: String,
    arguments: Vec<String>,
    tape: Vec<Vec<serde_json::Value>>,
    outputs: Vec<Output>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIr {
    ir_version: u32,
    model: ModelMeta,
    generator: serde_json::Map<String, serde_json::Value>,
    sizes: Sizes,
    coordinates: Vec<Quantity>,
    quasi_velocities: Vec<Quantity>,
    inputs: Vec<Quantity>,
    parameters: Vec<Quantity>,
    notes: Vec<String>,
    functions: Vec<RawFunction>,
    #[serde(default)]
    bodies: Option<Vec<BodyDecl>>,
    #[serde(default)]
    contact: Option<ContactDecl>,
    latex: serde_json::Map<String, serde_json::Value>,
}

/// What `generated/mod.rs` needs of one IR document (its model's name, title, feature and
/// sizes), read without its tapes ([`Summary::parse`]), so that the list of models is
/// written again cheaply when one model changes.
#[derive(Debug, Clone)]
pub struct Summary {
    pub model: ModelMeta,
    pub sizes: Sizes,
}

#[derive(Deserialize)]
struct RawSummary {
    model: ModelMeta,
    sizes: Sizes,
}

/// The document's `ir_version` must be this codegen's: the messages of [`Ir::parse`] and
/// [`Summary::parse`].
fn check_version(file: &str, version: Option<u64>) -> Result<(), IrError> {
    match version {
        Some(v) if v == u64::from(IR_VERSION) => Ok(()),
        Some(v) => Err(err(
            format!("{file}: ir_version"),
            format!("version {v} is not supported (this codegen reads {IR_VERSION})"),
        )),
        None => Err(err(file, "no ir_version field")),
    }
}

impl Summary {
    /// Reads the summary of the IR text of `file`: the version, the model's name (an
    /// identifier, matching the file name `<name>.json`) and feature are checked; the rest
    /// of the document is skipped, not checked ([`Ir::parse`] checks it).
    pub fn parse(file: &str, text: &str) -> Result<Summary, IrError> {
        /// The version alone, every other field skipped.
        #[derive(Deserialize)]
        struct Version {
            ir_version: Option<serde_json::Value>,
        }
        let version: Version =
            serde_json::from_str(text).map_err(|e| err(file, format!("not valid JSON: {e}")))?;
        check_version(file, version.ir_version.and_then(|v| v.as_u64()))?;
        let raw: RawSummary = serde_json::from_str(text)
            .map_err(|e| err(file, format!("does not match IR version {IR_VERSION}: {e}")))?;
        if !is_ident(&raw.model.name) {
            return Err(err(
                format!("{file}: model.name"),
                format!("'{}' is not a lower_snake_case identifier", raw.model.name),
            ));
        }
        check_file_name(file, &raw.model.name)?;
        check_cargo_feature(file, &raw.model)?;
        Ok(Summary {
            model: raw.model,
            sizes: raw.sizes,
        })
    }
}

/// An IR file must be named after the model it holds.
pub fn check_file_name(file: &str, name: &str) -> Result<(), IrError> {
    let expected = format!("{name}.json");
    let base = file.rsplit('/').next().unwrap_or(file);
    if base != expected {
        return Err(err(
            file,
            format!("holds model {name} and must be named {expected}"),
        ));
    }
    Ok(())
}

/// A parsed and checked IR document.
#[derive(Debug, Clone)]
pub struct Ir {
    pub model: ModelMeta,
    pub sizes: Sizes,
    pub coordinates: Vec<Quantity>,
    pub quasi_velocities: Vec<Quantity>,
    pub inputs: Vec<Quantity>,
    pub parameters: Vec<Quantity>,
    pub notes: Vec<String>,
    pub functions: Vec<Function>,
    /// How each body is drawn, in the order of `body_poses`' columns; empty when the IR
    /// has no `bodies` (and then no `body_poses`).
    pub bodies: Vec<BodyDecl>,
    /// The rolling discs' contact forces; `None` for a model without rolling discs.
    pub contact: Option<ContactDecl>,
    /// Derived entries in LaTeX, keyed `m11`, `f1`, `se1`, …
    pub latex: Vec<(String, String)>,
}

fn is_ident(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && syn::parse_str::<syn::Ident>(s).is_ok()
}

fn parse_instr(loc: &str, raw: &[serde_json::Value], len: usize) -> Result<Instr, IrError> {
    let op = raw
        .first()
        .and_then(|v| v.as_str())
        .ok_or_else(|| err(loc, "an instruction must start with an operation name"))?;
    let refs = |n: usize| -> Result<Vec<usize>, IrError> {
        if raw.len() != n + 1 {
            return Err(err(
                loc,
                format!("'{op}' takes {n} operand(s), got {}", raw.len() - 1),
            ));
        }
        raw[1..]
            .iter()
            .map(|v| {
                let r = v
                    .as_u64()
                    .ok_or_else(|| err(loc, format!("operand {v} is not an instruction index")))?
                    as usize;
                if r >= len {
                    return Err(err(
                        loc,
                        format!("operand {r} refers to a later instruction or beyond the tape"),
                    ));
                }
                Ok(r)
            })
            .collect()
    };
    match op {
        "input" => {
            if raw.len() != 3 {
                return Err(err(loc, "'input' takes an argument name and an index"));
            }
            let arg = raw[1]
                .as_str()
                .ok_or_else(|| err(loc, "input argument must be a name"))?;
            let index = raw[2]
                .as_u64()
                .ok_or_else(|| err(loc, "input index must be a non-negative integer"))?;
            Ok(Instr::Input {
                arg: arg.to_string(),
                index: index as usize,
            })
        }
        "const" => {
            if raw.len() != 2 {
                return Err(err(loc, "'const' takes one number"));
            }
            let v = raw[1]
                .as_f64()
                .ok_or_else(|| err(loc, "'const' value must be a number"))?;
            if !v.is_finite() {
                return Err(err(loc, "'const' value must be finite"));
            }
            Ok(Instr::Const(v))
        }
        _ => {
            if let Some(u) = UnaryOp::from_name(op) {
                Ok(Instr::Unary(u, refs(1)?[0]))
            } else if let Some(b) = BinaryOp::from_name(op) {
                let r = refs(2)?;
                Ok(Instr::Binary(b, r[0], r[1]))
            } else {
                Err(err(loc, format!("unknown operation '{op}'")))
            }
        }
    }
}

/// `model.equations` names functions of the IR, each with one line of numbers.
fn check_equations(file: &str, model: &ModelMeta) -> Result<(), IrError> {
    for (function, numbers) in &model.equations {
        let loc = || format!("{file}: model.equations.{function}");
        if !FUNCTIONS.iter().any(|(name, _)| name == function) {
            let names: Vec<&str> = FUNCTIONS.iter().map(|(name, _)| *name).collect();
            return Err(err(
                loc(),
                format!("not a function of the IR (one of {})", names.join(", ")),
            ));
        }
        if numbers.trim().is_empty() || numbers.contains(['\n', '\r']) {
            return Err(err(loc(), "must be one line of equation numbers"));
        }
    }
    Ok(())
}

/// `model.cargo_feature`, when given, is a kebab-case Cargo feature name other than the
/// default ones (`std`, `default`).
fn check_cargo_feature(file: &str, model: &ModelMeta) -> Result<(), IrError> {
    let Some(name) = &model.cargo_feature else {
        return Ok(());
    };
    let kebab = name.split('-').all(|part| {
        !part.is_empty()
            && part
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
    }) && name.starts_with(|c: char| c.is_ascii_lowercase());
    if !kebab || name == "std" || name == "default" {
        return Err(err(
            format!("{file}: model.cargo_feature"),
            format!("'{name}' must be a kebab-case name other than std and default"),
        ));
    }
    Ok(())
}

/// The model's and the quantities' names are identifiers, the lists have their sizes, and
/// every parameter has a finite default.
fn check_quantities(file: &str, raw: &RawIr) -> Result<(), IrError> {
    let (sizes, here) = (raw.sizes, |what: &str| format!("{file}: {what}"));
    if !is_ident(&raw.model.name) {
        return Err(err(
            here("model.name"),
            "must be a lower_snake_case identifier",
        ));
    }
    for (what, list, n) in [
        ("coordinates", &raw.coordinates, sizes.q),
        ("quasi_velocities", &raw.quasi_velocities, sizes.qr_dot),
        ("inputs", &raw.inputs, sizes.u),
        ("parameters", &raw.parameters, sizes.p),
    ] {
        if list.len() != n {
            return Err(err(
                here(what),
                format!("{} listed but sizes say {n}", list.len()),
            ));
        }
        for (i, q) in list.iter().enumerate() {
            if !is_ident(&q.name) {
                return Err(err(
                    here(&format!("{what}[{i}].name")),
                    format!("'{}' is not a lower_snake_case identifier", q.name),
                ));
            }
        }
    }
    for (i, p) in raw.parameters.iter().enumerate() {
        if !p.default.is_some_and(f64::is_finite) {
            return Err(err(
                here(&format!("parameters[{i}] ({})", p.name)),
                "needs a finite default",
            ));
        }
    }
    Ok(())
}

/// One function: its tape's instructions and inputs, its outputs' entries in range.
fn parse_function(
    file: &str,
    fi: usize,
    rf: RawFunction,
    sizes: Sizes,
) -> Result<Function, IrError> {
    let arg_size = |a: &str| match a {
        "q" => Some(sizes.q),
        "qr_dot" | "qr_ddot" => Some(sizes.qr_dot),
        "u" => Some(sizes.u),
        "p" => Some(sizes.p),
        _ => None,
    };
    let floc = format!("{file}: functions[{fi}] ({})", rf.name);
    let mut tape = Vec::with_capacity(rf.tape.len());
    for (k, ins) in rf.tape.iter().enumerate() {
        let loc = format!("{floc}.tape[{k}]");
        let ins = parse_instr(&loc, ins, k)?;
        if let Instr::Input { arg, index } = &ins {
            if !rf.arguments.contains(arg) {
                return Err(err(loc, format!("input from '{arg}', not an argument")));
            }
            let n = arg_size(arg).ok_or_else(|| err(&loc, format!("unknown argument '{arg}'")))?;
            if *index >= n {
                return Err(err(
                    loc,
                    format!("{arg}[{index}] is out of range ({arg} has {n} entries)"),
                ));
            }
        }
        tape.push(ins);
    }
    for (oi, o) in rf.outputs.iter().enumerate() {
        for (ei, [r, c, refi]) in o.entries.iter().enumerate() {
            let loc = format!("{floc}.outputs[{oi}] ({}).entries[{ei}]", o.name);
            if r >= &o.rows || c >= &o.cols {
                return Err(err(
                    loc,
                    format!("({r}, {c}) is outside {}×{}", o.rows, o.cols),
                ));
            }
            if refi >= &tape.len() {
                return Err(err(loc, format!("refers to tape[{refi}], beyond the tape")));
            }
        }
    }
    Ok(Function {
        name: rf.name,
        arguments: rf.arguments,
        tape,
        outputs: rf.outputs,
    })
}

/// The eight required functions are there, once each, with their arguments and outputs.
fn check_required(file: &str, functions: &[Function], sizes: Sizes) -> Result<(), IrError> {
    let here = |what: &str| format!("{file}: {what}");
    let (nq, nk, nu, np) = (sizes.q, sizes.qr_dot, sizes.u, sizes.p);
    for (name, args) in FUNCTIONS {
        let f = functions
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| err(here("functions"), format!("function '{name}' is missing")))?;
        if f.arguments != args {
            return Err(err(
                here(&format!("function {name}")),
                format!("arguments must be {args:?}, got {:?}", f.arguments),
            ));
        }
        let want: &[(&str, usize, usize)] = match name {
            "mass_matrix" => &[("m", nk, nk)],
            "forces" => &[("f", nk, 1)],
            "input_matrix" => &[("se", nk, nu)],
            "velocity_map" => &[("s_t", nq, nk)],
            "residual_jacobian" => &[("dr_dq", nk, nq), ("dr_dqr", nk, nk)],
            "velocity_jacobian" => &[("dqdot_dq", nq, nq)],
            "parameter_jacobian" => &[("dr_dp", nk, np)],
            _ => &[
                ("kinetic", 1, 1),
                ("potential", 1, 1),
                ("dissipation", 1, 1),
            ],
        };
        check_outputs(f, want, here(&format!("function {name}")))?;
    }
    if let Some(f) = functions.iter().find(|f| f.name == FORWARD_DYNAMICS.0) {
        let here = here(&format!("function {}", FORWARD_DYNAMICS.0));
        if f.arguments != FORWARD_DYNAMICS.1 {
            return Err(err(
                here,
                format!(
                    "arguments must be {:?}, got {:?}",
                    FORWARD_DYNAMICS.1, f.arguments
                ),
            ));
        }
        check_outputs(f, &[("qr_ddot", nk, 1), ("pivots", nk, 1)], here)?;
    }
    let optional = [BODY_POSES.0, CONTACT_PROBLEM.0, FORWARD_DYNAMICS.0]
        .iter()
        .filter(|name| functions.iter().any(|f| f.name == **name))
        .count();
    if functions.len() != FUNCTIONS.len() + optional {
        return Err(err(
            here("functions"),
            format!(
                "expected exactly {} functions (and optionally {}, {} and {})",
                FUNCTIONS.len(),
                BODY_POSES.0,
                CONTACT_PROBLEM.0,
                FORWARD_DYNAMICS.0
            ),
        ));
    }
    Ok(())
}

/// `bodies` and `body_poses` come together; each body's drawing is one of [`DRAWN_AS`]
/// with an axis where it needs one; `body_poses` has the outputs of its bodies.
fn check_bodies(file: &str, functions: &[Function], bodies: &[BodyDecl]) -> Result<(), IrError> {
    let here = |what: &str| format!("{file}: {what}");
    let f = functions.iter().find(|f| f.name == BODY_POSES.0);
    let Some(f) = f else {
        if bodies.is_empty() {
            return Ok(());
        }
        return Err(err(
            here("bodies"),
            "listed without the function body_poses",
        ));
    };
    for (i, b) in bodies.iter().enumerate() {
        let loc = || here(&format!("bodies[{i}] ({})", b.name));
        if b.name.is_empty() || !b.name.chars().all(|c| c.is_ascii_graphic()) {
            return Err(err(
                loc(),
                "the name must be printable ASCII without spaces",
            ));
        }
        if !DRAWN_AS.contains(&b.drawn_as.as_str()) {
            return Err(err(
                loc(),
                format!(
                    "drawn_as '{}' is not one of {}",
                    b.drawn_as,
                    DRAWN_AS.join(", ")
                ),
            ));
        }
        let needs_axis = matches!(b.drawn_as.as_str(), "disc" | "cylinder");
        match (&b.axis, needs_axis) {
            (Some(a), true) if ["x", "y", "z"].contains(&a.as_str()) => {}
            (None, false) => {}
            _ => {
                return Err(err(
                    loc(),
                    "axis must be x, y or z for a disc or cylinder, null otherwise",
                ))
            }
        }
        if let Some(c) = &b.colour {
            let hex = c.len() == 7
                && c.starts_with('#')
                && c[1..]
                    .chars()
                    .all(|d| d.is_ascii_hexdigit() && !d.is_ascii_uppercase());
            if !hex {
                return Err(err(loc(), format!("colour '{c}' is not #rrggbb")));
            }
        }
    }
    if f.arguments != BODY_POSES.1 {
        return Err(err(
            here("function body_poses"),
            format!(
                "arguments must be {:?}, got {:?}",
                BODY_POSES.1, f.arguments
            ),
        ));
    }
    let (nb, nd) = (
        bodies.len(),
        bodies.iter().filter(|b| b.drawn_as == "disc").count(),
    );
    let want = [
        ("positions", 3, nb),
        ("rotations", 3, 3 * nb),
        ("contacts", 3, nd),
        ("inertias", 4, nb),
        ("dims", 3, nb),
    ];
    check_outputs(f, &want, here("function body_poses"))?;
    Ok(())
}

/// `contact` names the discs of `bodies` in order and, unless it refuses (one non-empty
/// line), comes with `contact_problem` of arguments [`CONTACT_PROBLEM`] and outputs `jt`
/// (NQ + 6) × 4·discs and `residual` (NQ + 6) × 1; no `contact_problem` without it.
fn check_contact(
    file: &str,
    functions: &[Function],
    bodies: &[BodyDecl],
    contact: Option<&ContactDecl>,
    sizes: Sizes,
) -> Result<(), IrError> {
    let here = |what: &str| format!("{file}: {what}");
    let f = functions.iter().find(|f| f.name == CONTACT_PROBLEM.0);
    let Some(c) = contact else {
        return match f {
            Some(_) => Err(err(
                here("function contact_problem"),
                "present without the IR's contact",
            )),
            None => Ok(()),
        };
    };
    let discs: Vec<&str> = bodies
        .iter()
        .filter(|b| b.drawn_as == "disc")
        .map(|b| b.name.as_str())
        .collect();
    let wheels: Vec<&str> = c.wheels.iter().map(String::as_str).collect();
    if wheels.is_empty() || wheels != discs {
        return Err(err(
            here("contact.wheels"),
            format!("must name the rolling discs of bodies in order, {discs:?}, got {wheels:?}"),
        ));
    }
    match (&c.refused, f) {
        (Some(reason), None) => {
            if reason.trim().is_empty() || reason.contains('\n') {
                return Err(err(here("contact.refused"), "must be one non-empty line"));
            }
            Ok(())
        }
        (Some(_), Some(_)) => Err(err(
            here("function contact_problem"),
            "present although contact.refused gives a reason",
        )),
        (None, None) => Err(err(
            here("contact"),
            "neither refused nor with the function contact_problem",
        )),
        (None, Some(f)) => {
            if f.arguments != CONTACT_PROBLEM.1 {
                return Err(err(
                    here("function contact_problem"),
                    format!(
                        "arguments must be {:?}, got {:?}",
                        CONTACT_PROBLEM.1, f.arguments
                    ),
                ));
            }
            let rows = sizes.q + PERTURBATIONS;
            let want = [
                ("jt", rows, CONTACT_UNKNOWNS * wheels.len()),
                ("residual", rows, 1),
            ];
            check_outputs(f, &want, here("function contact_problem"))?;
            Ok(())
        }
    }
}

impl Ir {
    /// Parses and checks an IR document; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Ir, IrError> {
        let version: serde_json::Value =
            serde_json::from_str(text).map_err(|e| err(file, format!("not valid JSON: {e}")))?;
        check_version(file, version.get("ir_version").and_then(|v| v.as_u64()))?;
        let raw: RawIr = serde_json::from_value(version)
            .map_err(|e| err(file, format!("does not match IR version {IR_VERSION}: {e}")))?;
        let _ = (raw.ir_version, &raw.generator);
        check_quantities(file, &raw)?;
        check_equations(file, &raw.model)?;
        check_cargo_feature(file, &raw.model)?;
        let functions = raw
            .functions
            .into_iter()
            .enumerate()
            .map(|(fi, rf)| parse_function(file, fi, rf, raw.sizes))
            .collect::<Result<Vec<_>, _>>()?;
        check_required(file, &functions, raw.sizes)?;
        let bodies = raw.bodies.unwrap_or_default();
        check_bodies(file, &functions, &bodies)?;
        check_contact(file, &functions, &bodies, raw.contact.as_ref(), raw.sizes)?;
        let latex = raw
            .latex
            .into_iter()
            .map(|(k, v)| match v {
                serde_json::Value::String(s) => Ok((k, s)),
                _ => Err(err(format!("{file}: latex.{k}"), "must be a string")),
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Ir {
            model: raw.model,
            sizes: raw.sizes,
            coordinates: raw.coordinates,
            quasi_velocities: raw.quasi_velocities,
            inputs: raw.inputs,
            parameters: raw.parameters,
            notes: raw.notes,
            functions,
            bodies,
            contact: raw.contact,
            latex,
        })
    }

    /// The function with this name (present after [`Ir::parse`]).
    pub fn function(&self, name: &str) -> Option<&Function> {
        self.functions.iter().find(|f| f.name == name)
    }
}

/// The exponent of `pow` when it is a literal integer (generated as `powi`).
pub fn integer_exponent(tape: &[Instr], b: usize) -> Option<i32> {
    match tape.get(b) {
        Some(Instr::Const(c)) if c.fract() == 0.0 && c.abs() <= 64.0 => Some(*c as i32),
        _ => None,
    }
}

/// Evaluates a function's outputs by interpreting its tape (column-major dense matrices).
/// A reference for tests: the generated code must agree with it bit for bit.
pub fn interpret(f: &Function, args: &[(&str, &[f64])]) -> Vec<Vec<f64>> {
    let mut v = Vec::with_capacity(f.tape.len());
    for ins in &f.tape {
        let x = match ins {
            Instr::Input { arg, index } => args
                .iter()
                .find(|(a, _)| a == arg)
                .and_then(|(_, vals)| vals.get(*index).copied())
                .unwrap_or(f64::NAN),
            Instr::Const(c) => *c,
            Instr::Unary(op, a) => op.apply(v[*a]),
            Instr::Binary(BinaryOp::Pow, a, b) => match integer_exponent(&f.tape, *b) {
                Some(n) => v[*a].powi(n),
                None => v[*a].powf(v[*b]),
            },
            Instr::Binary(op, a, b) => op.apply(v[*a], v[*b]),
        };
        v.push(x);
    }
    f.outputs
        .iter()
        .map(|o| {
            let mut out = vec![0.0; o.rows * o.cols];
            for [r, c, k] in &o.entries {
                out[c * o.rows + r] = v[*k];
            }
            out
        })
        .collect()
}
