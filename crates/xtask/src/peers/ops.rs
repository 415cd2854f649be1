//! Operation counts of straight-line code, C or Rust, read from the source of one function:
//! binary `+ − × ÷` (and their compound assignments), negations, and calls of sin, cos,
//! sincos / `sin_cos`, sqrt and pow. What a compiler folds without changing the result is
//! not counted: an operation between two literals (`1.0/2.0`) and a negated literal;
//! `casadi_sq(x)` and `pow(x, 2)` count as one multiplication (gcc emits x·x).

use anyhow::{bail, Context, Result};
use std::ops::Add;

/// The operations of a piece of code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ops {
    pub add: u64,
    pub sub: u64,
    pub mul: u64,
    pub div: u64,
    pub neg: u64,
    pub sin: u64,
    pub cos: u64,
    pub sincos: u64,
    pub sqrt: u64,
    pub pow: u64,
}

impl Ops {
    /// Additions, subtractions, multiplications, divisions and negations.
    pub fn arithmetic(&self) -> u64 {
        self.add + self.sub + self.mul + self.div + self.neg
    }

    /// sin, cos and sincos calls, e.g. "41 sin, 41 cos" or "5 sincos" ("–" for none).
    pub fn trig(&self) -> String {
        let parts: Vec<String> = [
            ("sin", self.sin),
            ("cos", self.cos),
            ("sincos", self.sincos),
        ]
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(name, n)| format!("{n} {name}"))
        .collect();
        if parts.is_empty() {
            "–".into()
        } else {
            parts.join(", ")
        }
    }

    /// sqrt and pow calls ("–" for none).
    pub fn other_calls(&self) -> String {
        let parts: Vec<String> = [("sqrt", self.sqrt), ("pow", self.pow)]
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(name, n)| format!("{n} {name}"))
            .collect();
        if parts.is_empty() {
            "–".into()
        } else {
            parts.join(", ")
        }
    }
}

impl Add for Ops {
    type Output = Ops;
    fn add(self, o: Ops) -> Ops {
        Ops {
            add: self.add + o.add,
            sub: self.sub + o.sub,
            mul: self.mul + o.mul,
            div: self.div + o.div,
            neg: self.neg + o.neg,
            sin: self.sin + o.sin,
            cos: self.cos + o.cos,
            sincos: self.sincos + o.sincos,
            sqrt: self.sqrt + o.sqrt,
            pow: self.pow + o.pow,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Punct(String),
}

/// Removes `//` and `/* */` comments (the generated sources have no such text in strings).
fn strip_comments(src: &str) -> String {
    let mut out = String::with_capacity(src.len());
    let mut rest = src;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.find('\n').map_or("", |i| &r[i..]);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.find("*/").map_or("", |i| &r[i + 2..]);
            out.push(' ');
        } else {
            let c = rest.chars().next().expect("not empty");
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

const TWO_CHAR: &[&str] = &[
    "::", "->", "=>", "==", "!=", "<=", ">=", "&&", "||", "+=", "-=", "*=", "/=", "++", "--",
];

fn tokens(src: &str) -> Vec<Tok> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            let mut end = i;
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    while j < b.len() && b[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                    end = j;
                }
            }
            // Suffixes: 1.0f, 2.0_f64, 1L.
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Tok::Num(src[start..end].parse().unwrap_or(f64::NAN)));
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Tok::Ident(src[start..i].to_string()));
        } else if let Some(op) = TWO_CHAR.iter().find(|op| src[i..].starts_with(**op)) {
            out.push(Tok::Punct(op.to_string()));
            i += 2;
        } else {
            let ch = src[i..].chars().next().expect("not at the end");
            out.push(Tok::Punct(ch.to_string()));
            i += ch.len_utf8();
        }
    }
    out
}

fn is(t: Option<&Tok>, p: &str) -> bool {
    matches!(t, Some(Tok::Punct(x)) if x == p)
}

/// The index of the token that closes the bracket opened at `open`.
fn closing(t: &[Tok], open: usize, (o, c): (&str, &str)) -> Option<usize> {
    let mut depth = 0usize;
    for (k, tok) in t.iter().enumerate().skip(open) {
        if is(Some(tok), o) {
            depth += 1;
        } else if is(Some(tok), c) {
            depth -= 1;
            if depth == 0 {
                return Some(k);
            }
        }
    }
    None
}

/// The tokens of the body of the first function named `name` that has a body: a C
/// definition `NAME(…) {…}` or a Rust `fn NAME(…) -> T {…}` (also `fn NAME<…>(…)`).
/// `Type::name` finds `name` after the first `impl Type` (also `impl<…> Type`).
fn body(t: &[Tok], name: &str) -> Option<Vec<Tok>> {
    let (start, name) = match name.split_once("::") {
        Some((ty, f)) => {
            let names_ty = |k: usize| {
                let mut j = k + 1;
                if is(t.get(j), "<") {
                    j += t[j..].iter().position(|x| is(Some(x), ">"))? + 1;
                }
                Some(t.get(j) == Some(&Tok::Ident(ty.into())))
            };
            let at = (0..t.len())
                .position(|k| t[k] == Tok::Ident("impl".into()) && names_ty(k) == Some(true))?;
            (at, f)
        }
        None => (0, name),
    };
    let mut k = start;
    while k < t.len() {
        if t[k] == Tok::Ident(name.into()) && !is(k.checked_sub(1).map(|j| &t[j]), ".") {
            let mut open = k + 1;
            if is(t.get(open), "<") {
                let mut depth = 0usize;
                while open < t.len() {
                    if is(t.get(open), "<") {
                        depth += 1;
                    } else if is(t.get(open), ">") {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    open += 1;
                }
                open += 1;
            }
            if is(t.get(open), "(") {
                let close = closing(t, open, ("(", ")"))?;
                let next = t[close + 1..]
                    .iter()
                    .position(|x| is(Some(x), "{") || is(Some(x), ";"))
                    .map(|j| close + 1 + j)?;
                if is(t.get(next), "{") {
                    let end = closing(t, next, ("{", "}"))?;
                    return Some(t[next + 1..end].to_vec());
                }
            }
        }
        k += 1;
    }
    None
}

/// Keywords after which an operator is unary.
const KEYWORDS: &[&str] = &["return", "let", "in", "if", "else", "mut", "match", "while"];

/// Whether the token ends an operand (so that an operator after it is binary).
fn ends_operand(t: Option<&Tok>) -> bool {
    match t {
        Some(Tok::Num(_)) => true,
        Some(Tok::Ident(s)) => !KEYWORDS.contains(&s.as_str()),
        Some(Tok::Punct(p)) => p == ")" || p == "]",
        None => false,
    }
}

/// The literal value of the second argument of a call whose `(` is at `open`, if it is one
/// (possibly negated) literal.
fn second_literal(t: &[Tok], open: usize) -> Option<f64> {
    let close = closing(t, open, ("(", ")"))?;
    let mut depth = 0usize;
    let comma = (open + 1..close).find(|&k| {
        match &t[k] {
            Tok::Punct(p) if p == "(" || p == "[" => depth += 1,
            Tok::Punct(p) if p == ")" || p == "]" => depth -= 1,
            Tok::Punct(p) if p == "," && depth == 0 => return true,
            _ => {}
        }
        false
    })?;
    match &t[comma + 1..close] {
        [Tok::Num(v)] => Some(*v),
        [Tok::Punct(m), Tok::Num(v)] if m == "-" => Some(-v),
        _ => None,
    }
}

/// Counts the operations of a body's tokens.
fn count_tokens(t: &[Tok]) -> Ops {
    let mut ops = Ops::default();
    // Whether the operator at each index is unary (for the literal folding rule).
    let mut unary = vec![false; t.len()];
    for k in 0..t.len() {
        match &t[k] {
            Tok::Ident(name) if is(t.get(k + 1), "(") => match name.as_str() {
                "sin" => ops.sin += 1,
                "cos" => ops.cos += 1,
                "sincos" | "sin_cos" => ops.sincos += 1,
                "sqrt" => ops.sqrt += 1,
                "casadi_sq" => ops.mul += 1,
                "pow" => match second_literal(t, k + 1) {
                    Some(2.0) => ops.mul += 1,
                    _ => ops.pow += 1,
                },
                _ => {}
            },
            Tok::Punct(p) if ["+", "-", "*", "/", "+=", "-=", "*=", "/="].contains(&p.as_str()) => {
                let prev = k.checked_sub(1).map(|j| &t[j]);
                let binary = p.len() == 2 || ends_operand(prev);
                if !binary {
                    unary[k] = true;
                    if p == "-" && !matches!(t.get(k + 1), Some(Tok::Num(_))) {
                        ops.neg += 1;
                    }
                    continue;
                }
                // An operation between two literals that the compiler folds: its left
                // operand is the literal alone (after `(`, `=`, `,`, a unary sign, or for
                // × and ÷ a binary + or −) and, for + and −, its right one too.
                let high = p == "*" || p == "/";
                let left_alone = k >= 2
                    && (unary[k - 2]
                        || ["(", "=", ",", "["].iter().any(|s| is(Some(&t[k - 2]), s))
                        || (high && (is(Some(&t[k - 2]), "+") || is(Some(&t[k - 2]), "-"))));
                let right_alone = high || !(is(t.get(k + 2), "*") || is(t.get(k + 2), "/"));
                let folded = matches!(prev, Some(Tok::Num(_)))
                    && matches!(t.get(k + 1), Some(Tok::Num(_)))
                    && left_alone
                    && right_alone;
                if folded {
                    continue;
                }
                match &p[..1] {
                    "+" => ops.add += 1,
                    "-" => ops.sub += 1,
                    "*" => ops.mul += 1,
                    _ => ops.div += 1,
                }
            }
            _ => {}
        }
    }
    ops
}

/// The operations of the function `name` in `source` (C or Rust; `Type::name` for a method
/// of the first `impl Type`).
pub fn count(source: &str, name: &str) -> Result<Ops> {
    let t = tokens(&strip_comments(source));
    let b = body(&t, name).with_context(|| format!("no function {name} with a body"))?;
    Ok(count_tokens(&b))
}

/// The sum of the operations of several functions of one source.
pub fn count_all(source: &str, names: &[&str]) -> Result<Ops> {
    if names.is_empty() {
        bail!("no functions to count");
    }
    names
        .iter()
        .try_fold(Ops::default(), |acc, n| Ok(acc + count(source, n)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_c_as_casadi_writes_it() {
        let src = "#define casadi_f0 CASADI_PREFIX(f0)\n\
            casadi_real casadi_sq(casadi_real x) { return x*x;}\n\
            /* f:(i0[2])->(o0) */\n\
            static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, \
            casadi_real* w, int mem) {\n\
              casadi_real a0, a1, a2;\n\
              a0=arg[0]? arg[0][1] : 0;\n\
              a1=sin(a0);\n\
              a2=1.0000000000000000e-01;\n\
              a2=(a2*a1);\n\
              a1=casadi_sq(a1);\n\
              a1=(-a1);\n\
              a0=cos(a0);\n\
              a0=(a0-a2);\n\
              a0=(a0/a1);\n\
              if (res[0]!=0) res[0][0]=a0;\n\
              return 0;\n\
            }\n\
            int f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, \
            int mem){\n  return casadi_f0(arg, res, iw, w, mem);\n}\n";
        let ops = count(src, "casadi_f0").unwrap();
        assert_eq!(
            ops,
            Ops {
                sub: 1,
                mul: 2,
                div: 1,
                neg: 1,
                sin: 1,
                cos: 1,
                ..Ops::default()
            }
        );
        assert_eq!(ops.arithmetic(), 5);
        assert_eq!(ops.trig(), "1 sin, 1 cos");
        assert_eq!(ops.other_calls(), "–");
    }

    #[test]
    fn counts_c_as_sympy_writes_it() {
        let src = "void g(const double *q, double *m) {\n\
              const double x0 = pow(q[0], 2);\n\
              const double x1 = pow(x0, -2) + pow(q[1], 3);\n\
              m[0] = (1.0/2.0)*x0 - 1.0/2.0*x1 + 2*x1 + 1.5e-3;\n\
              m[1] = -x0*x1 + sqrt(x0);\n\
            }\n";
        let ops = count(src, "g").unwrap();
        // x0: 1 mul (pow 2); x1: 2 pow, 1 add; m[0]: 3 mul, 1 sub, 2 add (1.0/2.0 folded
        // twice); m[1]: 1 neg, 1 mul, 1 add, 1 sqrt.
        assert_eq!(
            ops,
            Ops {
                add: 4,
                sub: 1,
                mul: 5,
                neg: 1,
                sqrt: 1,
                pow: 2,
                ..Ops::default()
            }
        );
    }

    #[test]
    fn counts_rust_as_twbr_and_the_transcription_write_it() {
        let src = "/// doc with a - b\n\
            pub fn mass_matrix(q: &SVector<f64, NQ>, p: &Params) -> SMatrix<f64, NK, NK> {\n\
                let (t0, t1) = math::sin_cos(q[3]); // m11 - x\n\
                let t2 = coefficients.k[3] * t1;\n\
                let t3 = -t2 + (2.0 * q[1]).sin();\n\
                let t4 = 2.0 * 3.0 * t3 / 4.0;\n\
                m[(0, 0)] = -1.0;\n\
                m\n\
            }\n\
            impl MassFactor {\n\
                pub fn solve<const C: usize>(&self, b: &SMatrix<f64, NK, C>) -> SMatrix<f64, NK, C> {\n\
                    let mut x = *b;\n\
                    x[(0, 0)] = (x[(0, 0)] - self.l[(1, 0)]) * self.inv[0];\n\
                    x\n\
                }\n\
            }\n";
        let m = count(src, "mass_matrix").unwrap();
        // t2: 1 mul; t3: 1 neg, 1 add, 1 mul, 1 sin; t4: 2.0*3.0 folded, 1 mul, 1 div.
        assert_eq!(
            m,
            Ops {
                add: 1,
                mul: 3,
                div: 1,
                neg: 1,
                sin: 1,
                sincos: 1,
                ..Ops::default()
            }
        );
        let s = count(src, "MassFactor::solve").unwrap();
        assert_eq!(
            s,
            Ops {
                sub: 1,
                mul: 1,
                ..Ops::default()
            }
        );
        assert_eq!(
            count_all(src, &["mass_matrix", "MassFactor::solve"]).unwrap(),
            m + s
        );
        assert!(count(src, "forces").is_err());
    }

    #[test]
    fn finds_a_method_of_an_impl_with_generics() {
        let src = "pub fn forces(q: &Q) -> V { let t0 = q[0] * q[1]; t0 }\n\
            impl<'a> Configuration<'a> {\n\
                pub fn forces(&self, qr_dot: &V) -> V { let t0 = self.sin[0] + qr_dot[0]; t0 }\n\
            }\n";
        let free = count(src, "forces").unwrap();
        let method = count(src, "Configuration::forces").unwrap();
        assert_eq!((free.mul, free.add), (1, 0));
        assert_eq!((method.mul, method.add), (0, 1));
    }
}
