//! Straight-line Rust for a [`Program`]: one `let` per instruction, the arguments read by
//! name, and the nonzeros of each output.

use super::{float, float_plain, ident, usize_lit};
use crate::ir::{integer_exponent, BinaryOp, Function, Instr, Ir, UnaryOp};
use crate::opt::Program;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The nonzeros of one output: `(row, col, value)`.
pub type Entries = Vec<(usize, usize, TokenStream)>;

/// How an argument element is read: the expression naming it, and a `let` that binds a
/// coordinate or quasi-velocity to its own name (so the code reads like the model).
pub struct Input {
    name: TokenStream,
    binding: Option<TokenStream>,
}

/// How a model's arguments are named in generated code: `q[i]`, `qr_dot[i]` (bound to the
/// coordinate's or quasi-velocity's own name where that is free), `qr_ddot[i]`, `u[i]`
/// and the parameter fields `p.name`.
pub struct Args<'a> {
    /// Coordinates, then quasi-velocities.
    state: Vec<&'a str>,
    nq: usize,
    params: Vec<&'a str>,
    can_bind: Vec<bool>,
}

impl<'a> Args<'a> {
    pub fn new(ir: &'a Ir) -> Self {
        let state: Vec<&str> = ir
            .coordinates
            .iter()
            .chain(&ir.quasi_velocities)
            .map(|q| q.name.as_str())
            .collect();
        Args {
            can_bind: bindable(&state),
            state,
            nq: ir.coordinates.len(),
            params: ir.parameters.iter().map(|p| p.name.as_str()).collect(),
        }
    }

    /// Element `i` of argument `arg`.
    fn input(&self, arg: &str, i: usize) -> Input {
        let i_lit = usize_lit(i);
        let (read, slot) = match arg {
            "q" => (quote!(q[#i_lit]), i),
            "qr_dot" => (quote!(qr_dot[#i_lit]), self.nq + i),
            "qr_ddot" | "u" => {
                let a = ident(arg);
                let name = quote!(#a[#i_lit]);
                return Input {
                    name,
                    binding: None,
                };
            }
            _ => {
                let f = ident(self.params[i]);
                let name = quote!(p.#f);
                return Input {
                    name,
                    binding: None,
                };
            }
        };
        if !self.can_bind[slot] {
            return Input {
                name: read,
                binding: None,
            };
        }
        let v = ident(self.state[slot]);
        Input {
            name: quote!(#v),
            binding: Some(quote!(let #v = #read;)),
        }
    }
}

/// Names a coordinate or quasi-velocity may be bound to: unique, and clear of the
/// function arguments, the output and the temporaries `t0, t1, …`.
fn bindable(names: &[&str]) -> Vec<bool> {
    names
        .iter()
        .map(|n| {
            let reserved = matches!(
                *n,
                "q" | "qr_dot" | "qr_ddot" | "p" | "out" | "u" | "coefficients" | "math"
            ) || n.starts_with("tw_")
                || (n.starts_with('t')
                    && n.len() > 1
                    && n[1..].chars().all(|c| c.is_ascii_digit()));
            !reserved && names.iter().filter(|m| *m == n).count() == 1
        })
        .collect()
}

/// The Rust expression of one instruction's value, given how earlier ones are named.
pub fn value(tape: &[Instr], names: &[Option<TokenStream>], k: usize) -> TokenStream {
    match &tape[k] {
        Instr::Const(c) => float(*c),
        _ => names[k].clone().unwrap_or_else(|| quote!(0.0)),
    }
}

fn unary(op: UnaryOp, a: TokenStream) -> TokenStream {
    match op {
        UnaryOp::Neg => quote!(-#a),
        UnaryOp::Sq => quote!(#a * #a),
        UnaryOp::Twice => quote!(2.0 * #a),
        UnaryOp::Inv => quote!(1.0 / #a),
        UnaryOp::Sqrt => quote!(math::sqrt(#a)),
        UnaryOp::Sin => quote!(math::sin(#a)),
        UnaryOp::Cos => quote!(math::cos(#a)),
        UnaryOp::Tan => quote!(math::tan(#a)),
        UnaryOp::Atan => quote!(math::atan(#a)),
        UnaryOp::Tanh => quote!(math::tanh(#a)),
        UnaryOp::Exp => quote!(math::exp(#a)),
        UnaryOp::Log => quote!(math::ln(#a)),
        UnaryOp::Abs => quote!(math::abs(#a)),
    }
}

fn binary(tape: &[Instr], op: BinaryOp, b: usize, ea: TokenStream, eb: TokenStream) -> TokenStream {
    match op {
        BinaryOp::Add => quote!(#ea + #eb),
        BinaryOp::Sub => quote!(#ea - #eb),
        BinaryOp::Mul => quote!(#ea * #eb),
        BinaryOp::Div => quote!(#ea / #eb),
        BinaryOp::Atan2 => quote!(math::atan2(#ea, #eb)),
        BinaryOp::Pow => match integer_exponent(tape, b) {
            Some(n) => {
                let n = Literal::i32_unsuffixed(n);
                quote!(math::powi(#ea, #n))
            }
            None => quote!(math::powf(#ea, #eb)),
        },
    }
}

/// Straight-line Rust for a [`Program`]: `let` bindings of the instructions selected by
/// `emit` (values already named in `named` are not recomputed), and the names of all.
/// `sin(a)` and `cos(a)` of the same operand come from one `sin_cos` call. Temporaries are
/// `t0, t1, …`.
pub fn lets(
    prog: &Program,
    args: &Args,
    emit: &[bool],
    named: &[Option<TokenStream>],
) -> (TokenStream, Vec<Option<TokenStream>>) {
    let tape = &prog.tape;
    let pairs = prog.sin_cos_pairs();
    let mut out = TokenStream::new();
    let mut names: Vec<Option<TokenStream>> = named.to_vec();
    let mut t = 0usize;
    let mut fresh = || {
        let v = ident(&format!("t{t}"));
        t += 1;
        v
    };
    for (k, ins) in tape.iter().enumerate() {
        if names[k].is_some() || !emit[k] {
            continue;
        }
        let e = match ins {
            Instr::Input { arg, index } => {
                let input = args.input(arg, *index);
                out.extend(input.binding);
                names[k] = Some(input.name);
                continue;
            }
            Instr::Const(_) => continue,
            Instr::Unary(op, a) => {
                let a = value(tape, &names, *a);
                if let (UnaryOp::Sin | UnaryOp::Cos, Some(j)) = (op, pairs[k]) {
                    if emit[j] && names[j].is_none() {
                        let (s, c) = (fresh(), fresh());
                        out.extend(quote!(let (#s, #c) = math::sin_cos(#a);));
                        let (mine, other) = match op {
                            UnaryOp::Sin => (s, c),
                            _ => (c, s),
                        };
                        names[k] = Some(quote!(#mine));
                        names[j] = Some(quote!(#other));
                        continue;
                    }
                }
                unary(*op, a)
            }
            Instr::Binary(op, a, b) => {
                let (ea, eb) = (value(tape, &names, *a), value(tape, &names, *b));
                binary(tape, *op, *b, ea, eb)
            }
        };
        let v = fresh();
        out.extend(quote!(let #v = #e;));
        names[k] = Some(quote!(#v));
    }
    (out, names)
}

/// The entries of each output of a program, as expressions over `names`.
pub fn entries(prog: &Program, names: &[Option<TokenStream>]) -> Vec<Entries> {
    prog.outputs
        .iter()
        .map(|o| {
            o.entries
                .iter()
                .map(|[r, c, k]| match prog.tape[*k] {
                    Instr::Const(v) => (*r, *c, float_plain(v)),
                    _ => (*r, *c, value(&prog.tape, names, *k)),
                })
                .collect()
        })
        .collect()
}

/// Straight-line Rust for one function: `let` bindings, and each output's nonzeros.
pub fn body(f: &Function, args: &Args) -> (TokenStream, Vec<Entries>) {
    let prog = Program::merge(&[f]);
    let none = vec![None; prog.tape.len()];
    let (l, names) = lets(&prog, args, &prog.live(), &none);
    (l, entries(&prog, &names))
}
