//! Model-agnostic tape optimisation before emission, all of it exact (the optimised
//! program computes the same bits as the IR interpreter on the original tapes):
//!
//! - several functions merged into one [`Program`] with common subexpressions shared
//!   across them (hash-consing on operation and operands), so e.g. m, f, SE and Sᵀ are
//!   computed in one pass;
//! - constant folding (an operation on literals becomes a literal, computed by the same
//!   `f64` operation the interpreter uses);
//! - which instructions depend on the parameters only ([`Program::parameter_only`]), so
//!   they can be computed once per parameter set;
//! - which `sin(a)` has a `cos(a)` of the same operand ([`Program::sin_cos_pairs`]), so both
//!   come from one `sin_cos` call.

use crate::ir::{integer_exponent, BinaryOp, Function, Instr, Output, UnaryOp};
use std::collections::HashMap;

/// A merged, folded, deduplicated tape with the outputs of every merged function.
#[derive(Debug, Clone)]
pub struct Program {
    /// Instructions; operands refer to earlier ones.
    pub tape: Vec<Instr>,
    /// The outputs of the merged functions, in order, entries referring to `tape`.
    pub outputs: Vec<Output>,
}

#[derive(Hash, PartialEq, Eq)]
enum Key {
    Input(String, usize),
    Const(u64),
    Unary(UnaryOp, usize),
    Binary(BinaryOp, usize, usize),
}

/// Appends instructions with constant folding and hash-consing.
#[derive(Default)]
struct Builder {
    tape: Vec<Instr>,
    seen: HashMap<Key, usize>,
}

impl Builder {
    fn push(&mut self, ins: Instr) -> usize {
        let tape = &self.tape;
        let ins = match ins {
            Instr::Unary(op, a) => match tape[a] {
                Instr::Const(c) => Instr::Const(op.apply(c)),
                _ => Instr::Unary(op, a),
            },
            Instr::Binary(op, a, b) => match (&tape[a], &tape[b], op) {
                (Instr::Const(x), Instr::Const(y), BinaryOp::Pow) => {
                    Instr::Const(match integer_exponent(tape, b) {
                        Some(n) => x.powi(n),
                        None => x.powf(*y),
                    })
                }
                (Instr::Const(x), Instr::Const(y), _) => Instr::Const(op.apply(*x, *y)),
                // Addition and multiplication commute exactly in IEEE arithmetic: one
                // operand order, so that a·b and b·a are shared.
                (_, _, BinaryOp::Add | BinaryOp::Mul) if a > b => Instr::Binary(op, b, a),
                _ => Instr::Binary(op, a, b),
            },
            other => other,
        };
        let key = match &ins {
            Instr::Input { arg, index } => Key::Input(arg.clone(), *index),
            Instr::Const(c) => Key::Const(c.to_bits()),
            Instr::Unary(op, a) => Key::Unary(*op, *a),
            Instr::Binary(op, a, b) => Key::Binary(*op, *a, *b),
        };
        let tape = &mut self.tape;
        *self.seen.entry(key).or_insert_with(|| {
            tape.push(ins);
            tape.len() - 1
        })
    }
}

fn remap(outputs: &[Output], map: &[usize], tape: &[Instr]) -> Vec<Output> {
    outputs
        .iter()
        .map(|o| Output {
            name: o.name.clone(),
            rows: o.rows,
            cols: o.cols,
            entries: o
                .entries
                .iter()
                .map(|[r, c, k]| [*r, *c, map[*k]])
                .filter(|[_, _, k]| !matches!(tape[*k], Instr::Const(v) if v == 0.0))
                .collect(),
        })
        .collect()
}

impl Program {
    /// Merges the tapes of `functions` (outputs concatenated in order).
    pub fn merge(functions: &[&Function]) -> Program {
        let mut b = Builder::default();
        let mut outputs = Vec::new();
        for f in functions {
            let map: Vec<usize> = f
                .tape
                .iter()
                .scan(Vec::new(), |map: &mut Vec<usize>, ins| {
                    let ins = match ins {
                        Instr::Unary(op, a) => Instr::Unary(*op, map[*a]),
                        Instr::Binary(op, a, c) => Instr::Binary(*op, map[*a], map[*c]),
                        other => other.clone(),
                    };
                    let k = b.push(ins);
                    map.push(k);
                    Some(k)
                })
                .collect();
            outputs.extend(remap(&f.outputs, &map, &b.tape));
        }
        Program {
            tape: b.tape,
            outputs,
        }
    }

    /// Rewrites sin and cos of 2x, x + y and x − y (x, y arguments, e.g. coordinates) by
    /// the double-angle and addition theorems into products of sin x, cos x, sin y, cos y,
    /// so that each coordinate needs one `sin_cos` call. Not bit-exact: rounding differs
    /// from evaluating sin(x − y) directly by a few ulps of the terms.
    pub fn expand_trig(&self) -> Program {
        let mut b = Builder::default();
        let mut map: Vec<usize> = Vec::with_capacity(self.tape.len());
        let old = &self.tape;
        let is_input = |k: usize| matches!(old[k], Instr::Input { .. });
        let is_two = |k: usize| matches!(old[k], Instr::Const(c) if c == 2.0);
        for ins in old {
            let k = match ins {
                Instr::Unary(op @ (UnaryOp::Sin | UnaryOp::Cos), a) => {
                    let pattern = match old[*a] {
                        Instr::Unary(UnaryOp::Twice, x) if is_input(x) => Some((x, x, true)),
                        Instr::Binary(BinaryOp::Mul, c, x) if is_two(c) && is_input(x) => {
                            Some((x, x, true))
                        }
                        Instr::Binary(BinaryOp::Mul, x, c) if is_two(c) && is_input(x) => {
                            Some((x, x, true))
                        }
                        Instr::Binary(BinaryOp::Add, x, y) if is_input(x) && is_input(y) => {
                            Some((x, y, true))
                        }
                        Instr::Binary(BinaryOp::Sub, x, y) if is_input(x) && is_input(y) => {
                            Some((x, y, false))
                        }
                        _ => None,
                    };
                    match pattern {
                        Some((x, y, plus)) => {
                            let (x, y) = (map[x], map[y]);
                            if x == y && plus {
                                // sin 2x = 2·sx·cx, cos 2x = cx² − sx²
                                let sx = b.push(Instr::Unary(UnaryOp::Sin, x));
                                let cx = b.push(Instr::Unary(UnaryOp::Cos, x));
                                let k = if *op == UnaryOp::Sin {
                                    let p = b.push(Instr::Binary(BinaryOp::Mul, sx, cx));
                                    b.push(Instr::Unary(UnaryOp::Twice, p))
                                } else {
                                    let c2 = b.push(Instr::Unary(UnaryOp::Sq, cx));
                                    let s2 = b.push(Instr::Unary(UnaryOp::Sq, sx));
                                    b.push(Instr::Binary(BinaryOp::Sub, c2, s2))
                                };
                                map.push(k);
                                continue;
                            }
                            let sx = b.push(Instr::Unary(UnaryOp::Sin, x));
                            let cx = b.push(Instr::Unary(UnaryOp::Cos, x));
                            let sy = b.push(Instr::Unary(UnaryOp::Sin, y));
                            let cy = b.push(Instr::Unary(UnaryOp::Cos, y));
                            let mul =
                                |b: &mut Builder, p, q| b.push(Instr::Binary(BinaryOp::Mul, p, q));
                            if *op == UnaryOp::Sin {
                                // sin(x ± y) = sx·cy ± cx·sy
                                let (l, r) = (mul(&mut b, sx, cy), mul(&mut b, cx, sy));
                                let o = if plus { BinaryOp::Add } else { BinaryOp::Sub };
                                b.push(Instr::Binary(o, l, r))
                            } else {
                                // cos(x ± y) = cx·cy ∓ sx·sy
                                let (l, r) = (mul(&mut b, cx, cy), mul(&mut b, sx, sy));
                                let o = if plus { BinaryOp::Sub } else { BinaryOp::Add };
                                b.push(Instr::Binary(o, l, r))
                            }
                        }
                        None => b.push(Instr::Unary(*op, map[*a])),
                    }
                }
                Instr::Unary(op, a) => b.push(Instr::Unary(*op, map[*a])),
                Instr::Binary(op, a, c) => b.push(Instr::Binary(*op, map[*a], map[*c])),
                other => b.push(other.clone()),
            };
            map.push(k);
        }
        let outputs = remap(&self.outputs, &map, &b.tape);
        Program {
            tape: b.tape,
            outputs,
        }
    }

    /// Rewrites a division by a parameter-only value (argument `p`) into a multiplication
    /// by its reciprocal, which is then parameter-only too and computed once per parameter
    /// set. Not bit-exact (one more rounding).
    pub fn reciprocal_parameters(&self, p: &str) -> Program {
        let param_only = self.parameter_only(p);
        let mut b = Builder::default();
        let mut map: Vec<usize> = Vec::with_capacity(self.tape.len());
        for ins in &self.tape {
            let n = match ins {
                Instr::Binary(BinaryOp::Div, x, y) if param_only[*y] && !param_only[*x] => {
                    let r = b.push(Instr::Unary(UnaryOp::Inv, map[*y]));
                    b.push(Instr::Binary(BinaryOp::Mul, map[*x], r))
                }
                Instr::Unary(op, a) => b.push(Instr::Unary(*op, map[*a])),
                Instr::Binary(op, a, c) => b.push(Instr::Binary(*op, map[*a], map[*c])),
                other => b.push(other.clone()),
            };
            map.push(n);
        }
        let outputs = remap(&self.outputs, &map, &b.tape);
        Program {
            tape: b.tape,
            outputs,
        }
    }

    /// Instructions that depend on the argument `p` only (literals excluded: they are
    /// inlined). Inputs of `p` count as parameter-only.
    pub fn parameter_only(&self, p: &str) -> Vec<bool> {
        let mut out: Vec<bool> = Vec::with_capacity(self.tape.len());
        let side = |out: &[bool], a: usize| out[a] || matches!(self.tape[a], Instr::Const(_));
        for ins in &self.tape {
            let v = match ins {
                Instr::Input { arg, .. } => arg == p,
                Instr::Const(_) => false,
                Instr::Unary(_, a) => out[*a],
                Instr::Binary(_, a, b) => (out[*a] || out[*b]) && side(&out, *a) && side(&out, *b),
            };
            out.push(v);
        }
        out
    }

    /// For each `sin(a)` (or `cos(a)`), the index of the `cos(a)` (or `sin(a)`) of the same
    /// operand, if the program has one.
    pub fn sin_cos_pairs(&self) -> Vec<Option<usize>> {
        let mut sin: HashMap<usize, usize> = HashMap::new();
        let mut cos: HashMap<usize, usize> = HashMap::new();
        for (k, ins) in self.tape.iter().enumerate() {
            match ins {
                Instr::Unary(UnaryOp::Sin, a) => {
                    sin.insert(*a, k);
                }
                Instr::Unary(UnaryOp::Cos, a) => {
                    cos.insert(*a, k);
                }
                _ => {}
            }
        }
        self.tape
            .iter()
            .map(|ins| match ins {
                Instr::Unary(UnaryOp::Sin, a) => cos.get(a).copied(),
                Instr::Unary(UnaryOp::Cos, a) => sin.get(a).copied(),
                _ => None,
            })
            .collect()
    }

    /// Which instructions are needed by the outputs (dead code is not emitted).
    pub fn live(&self) -> Vec<bool> {
        self.live_below(0..self.outputs.len(), &vec![false; self.tape.len()])
    }

    /// Which instructions the outputs `outputs` need, an instruction marked in `leaf`
    /// (a value computed elsewhere) needing none of its operands.
    pub fn live_below(&self, outputs: std::ops::Range<usize>, leaf: &[bool]) -> Vec<bool> {
        let mut live = vec![false; self.tape.len()];
        for o in &self.outputs[outputs] {
            for [_, _, k] in &o.entries {
                live[*k] = true;
            }
        }
        for k in (0..self.tape.len()).rev() {
            if !live[k] || leaf[k] {
                continue;
            }
            match self.tape[k] {
                Instr::Unary(_, a) => live[a] = true,
                Instr::Binary(_, a, b) => {
                    live[a] = true;
                    live[b] = true;
                }
                _ => {}
            }
        }
        live
    }

    /// Arithmetic and function operations (inputs and literals not counted).
    pub fn operation_count(&self) -> usize {
        let live = self.live();
        self.tape
            .iter()
            .zip(&live)
            .filter(|(i, l)| **l && matches!(i, Instr::Unary(..) | Instr::Binary(..)))
            .count()
    }
}
