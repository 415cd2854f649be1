//! Straight-line C for one or several tapes: one `const T tN = …;` per live instruction of
//! their merged [`Program`] (common subexpressions shared and literals folded, both exact),
//! the arguments read as `q[i]`, `qr_dot[i]`, `qr_ddot[i]`, `u[i]` and `p[i]`.

use super::Precision;
use crate::ir::{BinaryOp, Function, Instr, UnaryOp};
use crate::opt::Program;
use std::collections::BTreeSet;

/// The statements of one function and the values of its outputs.
pub struct Body {
    /// `const T tN = …;` lines, in order.
    pub lines: Vec<String>,
    /// Each output, dense and row-major: the expression of every entry (`0` for the
    /// structural zeros).
    pub outputs: Vec<Vec<String>>,
    /// The arguments the statements read.
    pub reads: BTreeSet<String>,
}

fn unary(prec: Precision, op: UnaryOp, a: &str) -> String {
    let call = |name: &str| format!("{}({a})", prec.math(name));
    match op {
        UnaryOp::Neg => format!("-{a}"),
        UnaryOp::Sq => format!("{a} * {a}"),
        UnaryOp::Twice => format!("{} * {a}", prec.literal(2.0)),
        UnaryOp::Inv => format!("{} / {a}", prec.literal(1.0)),
        UnaryOp::Sqrt => call("sqrt"),
        UnaryOp::Sin => call("sin"),
        UnaryOp::Cos => call("cos"),
        UnaryOp::Tan => call("tan"),
        UnaryOp::Atan => call("atan"),
        UnaryOp::Tanh => call("tanh"),
        UnaryOp::Exp => call("exp"),
        UnaryOp::Log => call("log"),
        UnaryOp::Abs => call("fabs"),
    }
}

fn binary(prec: Precision, op: BinaryOp, a: &str, b: &str) -> String {
    match op {
        BinaryOp::Add => format!("{a} + {b}"),
        BinaryOp::Sub => format!("{a} - {b}"),
        BinaryOp::Mul => format!("{a} * {b}"),
        BinaryOp::Div => format!("{a} / {b}"),
        BinaryOp::Pow => format!("{}({a}, {b})", prec.math("pow")),
        BinaryOp::Atan2 => format!("{}({a}, {b})", prec.math("atan2")),
    }
}

/// The C expression naming instruction `k`'s value once it has been emitted.
fn operand(prog: &Program, names: &[String], k: usize, prec: Precision) -> String {
    match prog.tape[k] {
        Instr::Const(c) => prec.operand(c),
        _ => names[k].clone(),
    }
}

/// Straight-line C for `functions`, merged into one [`Program`], in precision `prec`.
pub fn body(functions: &[&Function], prec: Precision) -> Body {
    let prog = Program::merge(functions);
    let live = prog.live();
    let mut names = vec![String::new(); prog.tape.len()];
    let (mut lines, mut reads) = (Vec::new(), BTreeSet::new());
    for (k, ins) in prog.tape.iter().enumerate() {
        if !live[k] {
            continue;
        }
        let e = match ins {
            Instr::Input { arg, index } => {
                reads.insert(arg.clone());
                names[k] = format!("{arg}[{index}]");
                continue;
            }
            Instr::Const(_) => continue,
            Instr::Unary(op, a) => unary(prec, *op, &operand(&prog, &names, *a, prec)),
            Instr::Binary(op, a, b) => {
                let (ea, eb) = (
                    operand(&prog, &names, *a, prec),
                    operand(&prog, &names, *b, prec),
                );
                binary(prec, *op, &ea, &eb)
            }
        };
        names[k] = format!("t{}", lines.len());
        lines.push(format!("const {} {} = {e};", prec.ty(), names[k]));
    }
    let outputs = prog
        .outputs
        .iter()
        .map(|o| {
            let mut dense = vec![prec.literal(0.0); o.rows * o.cols];
            for [r, c, k] in &o.entries {
                dense[r * o.cols + c] = match prog.tape[*k] {
                    Instr::Const(v) => prec.literal(v),
                    _ => names[*k].clone(),
                };
            }
            dense
        })
        .collect();
    Body {
        lines,
        outputs,
        reads,
    }
}
