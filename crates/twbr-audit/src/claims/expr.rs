//! The plain-math expressions of a claims file: a small hand-written
//! recursive-descent parser, the tree it builds, its evaluation and its
//! LaTeX.
//!
//! Grammar (no implicit multiplication; `^` is right-associative and binds
//! tighter than unary minus, so `-x^2` is `-(x^2)` and `2^-1` is ½):
//!
//! ```text
//! sum     := product (('+' | '-') product)*
//! product := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := atom ('^' unary)?
//! atom    := number | symbol | function '(' sum ')' | '(' sum ')'
//! function:= sin | cos | tan | sqrt | exp
//! number  := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits]   (also '.5')
//! symbol  := letter or '_', then letters, digits or '_'
//! ```
//!
//! `pi` is π unless the claims file maps a symbol called `pi`. Every error
//! names a 1-based column (in characters) of the expression.
//!
//! A run of `+ -` (or of `* /`) is one n-ary node ([`Node::Sum`],
//! [`Node::Product`]) built by a loop and evaluated by a loop, so sums and
//! products of any length parse, evaluate and print without recursing per
//! operand. Only nesting recurses — parentheses, signs, powers and function
//! calls — and it is capped at [`MAX_DEPTH`] levels with its own message.

use std::fmt;

/// How deep an expression may nest (parentheses, signs, powers and function
/// calls inside each other); deeper input is rejected, so parsing, evaluating
/// or dropping a tree never exhausts the stack. The length of a sum or a
/// product is not nesting and has no limit.
pub const MAX_DEPTH: usize = 200;

/// The message for input nested deeper than [`MAX_DEPTH`].
fn too_deep(column: usize) -> SyntaxError {
    SyntaxError {
        message: format!(
            "expression nested too deeply (more than {MAX_DEPTH} levels of parentheses, signs, powers or function calls)"
        ),
        column,
    }
}

/// A function of the expression language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// sqrt
    Sqrt,
    /// exp
    Exp,
}

impl Func {
    /// The known function names, for messages.
    pub const NAMES: &'static str = "sin, cos, tan, sqrt, exp";

    fn of(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "sqrt" => Func::Sqrt,
            "exp" => Func::Exp,
            _ => return None,
        })
    }

    /// Whether `name` is a function name (so it cannot be a symbol).
    pub fn is_name(name: &str) -> bool {
        Func::of(name).is_some()
    }

    fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
        }
    }
}

/// An operation of a [`Node::Sum`] (`+`, `-`) or a [`Node::Product`] (`*`, `/`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// A parsed expression. `V` is what a symbol is: its name and column after
/// parsing ([`Ast`]), an index into a sample after resolution ([`Expr`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Node<V> {
    /// A number.
    Num(f64),
    /// A symbol.
    Var(V),
    /// π.
    Pi,
    /// Unary minus.
    Neg(Box<Node<V>>),
    /// `a ± b ± …`: the first operand, then each `+` or `-` with its operand,
    /// evaluated left to right (((a ± b) ± c) …).
    Sum(Box<Node<V>>, Vec<(Op, Node<V>)>),
    /// `a */ b */ …`: the first operand, then each `*` or `/` with its
    /// operand, evaluated left to right.
    Product(Box<Node<V>>, Vec<(Op, Node<V>)>),
    /// `base ^ exponent`.
    Pow(Box<Node<V>>, Box<Node<V>>),
    /// A function call.
    Call(Func, Box<Node<V>>),
}

/// A symbol as written: its name and 1-based column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sym {
    /// The name.
    pub name: String,
    /// Where it starts.
    pub column: usize,
}

/// A parsed, unresolved expression.
pub type Ast = Node<Sym>;

/// A resolved symbol: its index in a sample, and how it was written (for LaTeX).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Slot {
    /// Index in the sample.
    pub index: usize,
    /// The symbol as written in the claims file.
    pub written: String,
}

/// A resolved expression: every symbol is an index into a sample.
pub type Expr = Node<Slot>;

/// A syntax error: what, and at which 1-based column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// What is wrong, e.g. `expected an operand`.
    pub message: String,
    /// 1-based column in characters.
    pub column: usize,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at column {}", self.message, self.column)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Open,
    Close,
    End,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(x) => format!("the number {x}"),
        Tok::Ident(s) => format!("'{s}'"),
        Tok::Plus => "'+'".into(),
        Tok::Minus => "'-'".into(),
        Tok::Star => "'*'".into(),
        Tok::Slash => "'/'".into(),
        Tok::Caret => "'^'".into(),
        Tok::Open => "'('".into(),
        Tok::Close => "')'".into(),
        Tok::End => "the end".into(),
    }
}

/// Splits the text into tokens with their 1-based columns.
fn tokens(text: &str) -> Result<Vec<(Tok, usize)>, SyntaxError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let err = |message: String, i: usize| SyntaxError {
        message,
        column: i + 1,
    };
    while i < chars.len() {
        let c = chars[i];
        let start = i;
        let single = match c {
            ' ' | '\t' | '\n' | '\r' => {
                i += 1;
                continue;
            }
            '+' => Some(Tok::Plus),
            '-' => Some(Tok::Minus),
            '*' => Some(Tok::Star),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' => Some(Tok::Open),
            ')' => Some(Tok::Close),
            _ => None,
        };
        if let Some(t) = single {
            out.push((t, start + 1));
            i += 1;
            continue;
        }
        if c.is_ascii_digit() || c == '.' {
            let digits = |i: &mut usize| {
                let s = *i;
                while *i < chars.len() && chars[*i].is_ascii_digit() {
                    *i += 1;
                }
                *i - s
            };
            let mut n = digits(&mut i);
            if i < chars.len() && chars[i] == '.' {
                i += 1;
                n += digits(&mut i);
            }
            let mut ok = n > 0;
            if ok && i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                i += 1;
                if i < chars.len() && (chars[i] == '+' || chars[i] == '-') {
                    i += 1;
                }
                ok = digits(&mut i) > 0;
            }
            let s: String = chars[start..i].iter().collect();
            let value = s.parse::<f64>().ok().filter(|_| ok);
            match value {
                Some(v) if v.is_finite() => out.push((Tok::Num(v), start + 1)),
                Some(_) => return Err(err(format!("the number '{s}' is too large"), start)),
                None => return Err(err(format!("malformed number '{s}'"), start)),
            }
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(chars[start..i].iter().collect()), start + 1));
            continue;
        }
        return Err(err(format!("unexpected character '{c}'"), start));
    }
    out.push((Tok::End, chars.len() + 1));
    Ok(out)
}

struct Parser {
    toks: Vec<(Tok, usize)>,
    pos: usize,
    /// Columns of the open parentheses not yet closed.
    open: Vec<usize>,
    /// Nested rules being parsed.
    level: usize,
}

/// A node and its depth.
type Built = (Ast, usize);

/// A run of operands of one precedence level, as read.
struct Chain {
    first: Built,
    rest: Vec<(Op, Ast)>,
    /// The deepest operand's depth.
    depth: usize,
    /// The column of the first operation.
    column: usize,
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }
    fn column(&self) -> usize {
        self.toks[self.pos].1
    }
    fn bump(&mut self) -> (Tok, usize) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }
    fn error(&self, message: impl Into<String>) -> SyntaxError {
        SyntaxError {
            message: message.into(),
            column: self.column(),
        }
    }
    fn node(&self, n: Ast, depth: usize, column: usize) -> Result<Built, SyntaxError> {
        if depth > MAX_DEPTH {
            return Err(too_deep(column));
        }
        Ok((n, depth))
    }

    /// A run of operands joined by the operations `ops` picks from the next
    /// token (`+ -` or `* /`), read by a loop (not by recursion).
    fn chain(
        &mut self,
        operand: fn(&mut Self) -> Result<Built, SyntaxError>,
        ops: fn(&Tok) -> Option<Op>,
    ) -> Result<Chain, SyntaxError> {
        let first = operand(self)?;
        let mut c = Chain {
            depth: first.1,
            first,
            rest: Vec::new(),
            column: 0,
        };
        while let Some(op) = ops(self.peek()) {
            let (_, col) = self.bump();
            if c.rest.is_empty() {
                c.column = col;
            }
            let (n, d) = operand(self)?;
            c.depth = c.depth.max(d);
            c.rest.push((op, n));
        }
        Ok(c)
    }

    fn sum_op(t: &Tok) -> Option<Op> {
        match t {
            Tok::Plus => Some(Op::Add),
            Tok::Minus => Some(Op::Sub),
            _ => None,
        }
    }

    fn product_op(t: &Tok) -> Option<Op> {
        match t {
            Tok::Star => Some(Op::Mul),
            Tok::Slash => Some(Op::Div),
            _ => None,
        }
    }

    /// A chain as one node: its only operand when there is no operation.
    fn joined(
        &self,
        c: Chain,
        make: fn(Box<Ast>, Vec<(Op, Ast)>) -> Ast,
    ) -> Result<Built, SyntaxError> {
        if c.rest.is_empty() {
            return Ok(c.first);
        }
        self.node(make(Box::new(c.first.0), c.rest), c.depth + 1, c.column)
    }

    fn sum(&mut self) -> Result<Built, SyntaxError> {
        let c = self.chain(Self::product, Self::sum_op)?;
        self.joined(c, Node::Sum)
    }

    /// The top level of a sum: its summands, a subtraction's sign moved into
    /// the summand (`a - b` gives `a` and `-b`, which sum to the same number
    /// bit for bit), and the whole sum.
    fn summands(&mut self) -> Result<(Vec<Ast>, Built), SyntaxError> {
        let c = self.chain(Self::product, Self::sum_op)?;
        let mut parts = Vec::with_capacity(c.rest.len() + 1);
        parts.push(c.first.0.clone());
        parts.extend(c.rest.iter().map(|(op, n)| match op {
            Op::Sub => Node::Neg(Box::new(n.clone())),
            _ => n.clone(),
        }));
        Ok((parts, self.joined(c, Node::Sum)?))
    }

    fn product(&mut self) -> Result<Built, SyntaxError> {
        let c = self.chain(Self::unary, Self::product_op)?;
        self.joined(c, Node::Product)
    }

    fn unary(&mut self) -> Result<Built, SyntaxError> {
        match self.peek() {
            Tok::Minus => {
                let (_, col) = self.bump();
                let (n, d) = self.guarded(col, Self::unary)?;
                self.node(Node::Neg(Box::new(n)), d + 1, col)
            }
            Tok::Plus => {
                let (_, col) = self.bump();
                self.guarded(col, Self::unary)
            }
            _ => self.power(),
        }
    }

    /// Runs a nested rule, refusing to recurse more than [`MAX_DEPTH`]
    /// levels (a long run of `-` or `(` would otherwise recurse once per
    /// character).
    fn guarded(
        &mut self,
        column: usize,
        rule: fn(&mut Self) -> Result<Built, SyntaxError>,
    ) -> Result<Built, SyntaxError> {
        self.level += 1;
        if self.level > MAX_DEPTH {
            return Err(too_deep(column));
        }
        let r = rule(self);
        self.level -= 1;
        r
    }

    fn power(&mut self) -> Result<Built, SyntaxError> {
        let base = self.atom()?;
        if *self.peek() == Tok::Caret {
            let (_, col) = self.bump();
            let exp = self.guarded(col, Self::unary)?;
            let depth = base.1.max(exp.1) + 1;
            return self.node(Node::Pow(Box::new(base.0), Box::new(exp.0)), depth, col);
        }
        Ok(base)
    }

    fn operand_expected(&self) -> SyntaxError {
        match self.peek() {
            Tok::End => self.error("expected an operand"),
            Tok::Close if self.open.is_empty() => self.error("unmatched ')'"),
            t => self.error(format!("expected an operand, found {}", describe(t))),
        }
    }

    fn group(&mut self, open_col: usize) -> Result<Built, SyntaxError> {
        self.open.push(open_col);
        let inner = self.guarded(open_col, Self::sum)?;
        match self.peek() {
            Tok::Close => {
                self.bump();
                self.open.pop();
                Ok(inner)
            }
            Tok::End => Err(SyntaxError {
                message: "unclosed '(': it is never closed".into(),
                column: open_col,
            }),
            t => Err(self.error(format!(
                "expected an operator or ')', found {}",
                describe(t)
            ))),
        }
    }

    fn atom(&mut self) -> Result<Built, SyntaxError> {
        let col = self.column();
        match self.peek().clone() {
            Tok::Num(x) => {
                self.bump();
                Ok((Node::Num(x), 0))
            }
            Tok::Open => {
                self.bump();
                self.group(col)
            }
            Tok::Ident(name) => {
                self.bump();
                if let Some(f) = Func::of(&name) {
                    if *self.peek() != Tok::Open {
                        return Err(self.error(format!("expected '(' after {name}")));
                    }
                    let open = self.column();
                    self.bump();
                    let (arg, d) = self.group(open)?;
                    return self.node(Node::Call(f, Box::new(arg)), d + 1, col);
                }
                if *self.peek() == Tok::Open {
                    return Err(SyntaxError {
                        message: format!(
                            "'{name}' is not a function (known: {}); for a product write {name}*(…)",
                            Func::NAMES
                        ),
                        column: col,
                    });
                }
                Ok((Node::Var(Sym { name, column: col }), 0))
            }
            _ => Err(self.operand_expected()),
        }
    }
}

/// Parses an expression.
pub fn parse(text: &str) -> Result<Ast, SyntaxError> {
    parse_summands(text).map(|(_, whole)| whole)
}

/// Parses an expression into its top-level summands (a parenthesised group
/// is one summand) and the whole.
pub fn parse_summands(text: &str) -> Result<(Vec<Ast>, Ast), SyntaxError> {
    let toks = tokens(text)?;
    if toks.len() == 1 {
        return Err(SyntaxError {
            message: "empty expression".into(),
            column: 1,
        });
    }
    let mut p = Parser {
        toks,
        pos: 0,
        open: Vec::new(),
        level: 0,
    };
    let (parts, (whole, _)) = p.summands()?;
    match p.peek() {
        Tok::End => Ok((parts, whole)),
        Tok::Close => Err(p.error("unmatched ')'")),
        t => Err(p.error(format!(
            "expected an operator, found {} (there is no implicit multiplication: write a*b)",
            describe(t)
        ))),
    }
}

impl<V> Node<V> {
    /// Whether the expression is the number 0 (an entry printed as 0).
    pub fn is_zero_literal(&self) -> bool {
        matches!(self, Node::Num(x) if *x == 0.0)
    }

    /// The same tree with every symbol mapped by `f`, or the first error.
    pub fn resolve<W, E>(self, f: &mut impl FnMut(V) -> Result<W, E>) -> Result<Node<W>, E> {
        self.resolve_to_nodes(&mut |v| f(v).map(Node::Var))
    }

    /// The same tree with every symbol replaced by the node `f` gives (a
    /// symbol, or e.g. [`Node::Pi`]), or the first error.
    pub fn resolve_to_nodes<W, E>(
        self,
        f: &mut impl FnMut(V) -> Result<Node<W>, E>,
    ) -> Result<Node<W>, E> {
        let chain = |first: Box<Node<V>>, rest: Vec<(Op, Node<V>)>, f: &mut _| {
            let first = Box::new(first.resolve_to_nodes(f)?);
            let rest = rest
                .into_iter()
                .map(|(op, n)| Ok((op, n.resolve_to_nodes(f)?)))
                .collect::<Result<Vec<_>, E>>()?;
            Ok::<_, E>((first, rest))
        };
        Ok(match self {
            Node::Num(x) => Node::Num(x),
            Node::Pi => Node::Pi,
            Node::Var(v) => f(v)?,
            Node::Neg(a) => Node::Neg(Box::new(a.resolve_to_nodes(f)?)),
            Node::Sum(a, rest) => {
                let (a, rest) = chain(a, rest, f)?;
                Node::Sum(a, rest)
            }
            Node::Product(a, rest) => {
                let (a, rest) = chain(a, rest, f)?;
                Node::Product(a, rest)
            }
            Node::Pow(a, b) => {
                let a = a.resolve_to_nodes(f)?;
                Node::Pow(Box::new(a), Box::new(b.resolve_to_nodes(f)?))
            }
            Node::Call(func, a) => Node::Call(func, Box::new(a.resolve_to_nodes(f)?)),
        })
    }
}

impl Expr {
    /// The value at a sample. A sum or a product is evaluated left to right
    /// (as `((a + b) - c) …`). `x^n` with an integer n (|n| ≤ 64) is `powi`
    /// (for n = 2 that is exactly x·x), any other power `powf`.
    pub fn eval(&self, v: &[f64]) -> f64 {
        match self {
            Node::Num(x) => *x,
            Node::Pi => std::f64::consts::PI,
            Node::Var(s) => v[s.index],
            Node::Neg(a) => -a.eval(v),
            Node::Sum(a, rest) | Node::Product(a, rest) => {
                rest.iter().fold(a.eval(v), |x, (op, b)| match op {
                    Op::Add => x + b.eval(v),
                    Op::Sub => x - b.eval(v),
                    Op::Mul => x * b.eval(v),
                    Op::Div => x / b.eval(v),
                })
            }
            Node::Pow(a, b) => {
                let x = a.eval(v);
                let y = b.eval(v);
                if y.fract() == 0.0 && y.abs() <= 64.0 {
                    x.powi(y as i32)
                } else {
                    x.powf(y)
                }
            }
            Node::Call(f, a) => f.apply(a.eval(v)),
        }
    }

    /// The expression in LaTeX (symbols as written, `_` read as a subscript,
    /// Greek names as Greek letters).
    pub fn latex(&self) -> String {
        latex_of(self)
    }
}

/// A symbol as LaTeX: `theta_b1` → `\theta_{b1}`, `M_b` → `M_{b}`.
pub fn symbol_latex(name: &str) -> String {
    const GREEK: &[&str] = &[
        "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
        "lambda", "mu", "nu", "xi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega",
        "Gamma", "Delta", "Theta", "Lambda", "Xi", "Sigma", "Phi", "Psi", "Omega",
    ];
    let (head, sub) = match name.split_once('_') {
        Some((h, s)) if !h.is_empty() && !s.is_empty() => (h, Some(s)),
        _ => (name, None),
    };
    let head = if GREEK.contains(&head) {
        format!("\\{}", if head == "phi" { "varphi" } else { head })
    } else {
        head.replace('_', "\\_")
    };
    match sub {
        Some(s) => format!("{head}_{{{}}}", s.replace('_', "\\_")),
        None => head,
    }
}

fn number_latex(x: f64) -> String {
    format!("{x}")
}

/// An operand in LaTeX, in parentheses when it is a sum or a negation.
fn wrapped(n: &Expr) -> String {
    match n {
        Node::Sum(..) | Node::Neg(_) => format!("\\left({}\\right)", latex_of(n)),
        _ => latex_of(n),
    }
}

fn latex_of(n: &Expr) -> String {
    match n {
        Node::Num(x) => number_latex(*x),
        Node::Pi => "\\pi".into(),
        Node::Var(s) => symbol_latex(&s.written),
        Node::Neg(a) => format!("-{}", wrapped(a)),
        Node::Sum(a, rest) => {
            let mut s = latex_of(a);
            for (op, b) in rest {
                match op {
                    Op::Sub => {
                        s.push_str(" - ");
                        s.push_str(&wrapped(b));
                    }
                    _ => {
                        s.push_str(" + ");
                        s.push_str(&latex_of(b));
                    }
                }
            }
            s
        }
        Node::Product(a, rest) => product_latex(a, rest),
        Node::Pow(a, b) => {
            let base = match **a {
                Node::Num(_) | Node::Var(_) | Node::Pi => latex_of(a),
                _ => format!("\\left({}\\right)", latex_of(a)),
            };
            format!("{base}^{{{}}}", latex_of(b))
        }
        Node::Call(Func::Sqrt, a) => format!("\\sqrt{{{}}}", latex_of(a)),
        Node::Call(f, a) => format!("\\{}\\left({}\\right)", f.name(), latex_of(a)),
    }
}

/// A product left to right: `a b` (with `\cdot` before a number or a
/// negation), and `\frac{everything so far}{b}` for a division. Every
/// `\frac{` opens before the first operand, so the text is built in one pass.
fn product_latex(first: &Expr, rest: &[(Op, Expr)]) -> String {
    let divisions = rest.iter().filter(|(op, _)| *op == Op::Div).count();
    let mut s = "\\frac{".repeat(divisions);
    // The first operand alone is parenthesised as a factor but not as a numerator.
    match rest.first() {
        Some((Op::Div, _)) | None => s.push_str(&latex_of(first)),
        Some(_) => s.push_str(&wrapped(first)),
    }
    for (op, b) in rest {
        match op {
            Op::Div => {
                s.push_str("}{");
                s.push_str(&latex_of(b));
                s.push('}');
            }
            _ => {
                s.push_str(if matches!(b, Node::Num(_) | Node::Neg(_)) {
                    " \\cdot "
                } else {
                    " "
                });
                s.push_str(&wrapped(b));
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resolved(text: &str, names: &[&str]) -> Expr {
        parse(text)
            .unwrap()
            .resolve(&mut |s: Sym| -> Result<Slot, ()> {
                Ok(Slot {
                    index: names.iter().position(|n| *n == s.name).unwrap(),
                    written: s.name,
                })
            })
            .unwrap()
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn precedence_and_associativity() {
        let v = [2.0, 3.0];
        let e = |t: &str| resolved(t, &["a", "b"]).eval(&v);
        assert_eq!(e("a + b*a"), 8.0);
        assert_eq!(e("-a^2"), -4.0);
        assert_eq!(e("a^b^0"), 2.0);
        assert_eq!(e("2^-1"), 0.5);
        assert_eq!(e("a/b/a"), 2.0 / 3.0 / 2.0);
        assert_eq!(e("a - b - a"), -3.0);
        assert_eq!(e("--a"), 2.0);
        assert_eq!(e("+a"), 2.0);
        assert_eq!(e("sqrt(a*8)"), 4.0);
        assert_eq!(e("cos(0) + exp(0) + sin(0) + tan(0)"), 2.0);
        assert_eq!(e("1.5e1 + .5"), 15.5);
        assert_eq!(e("a^0.5"), 2f64.sqrt());
    }

    #[test]
    fn squares_are_exact_products() {
        let x = 0.123456789f64;
        assert_eq!(resolved("a^2", &["a"]).eval(&[x]), x * x);
    }

    #[test]
    fn summands_carry_the_sign() {
        let (terms, _) = parse_summands("a - b*c + (d - e) - -f").unwrap();
        assert_eq!(terms.len(), 4);
        assert!(matches!(terms[1], Node::Neg(_)));
        assert!(matches!(terms[2], Node::Sum(..)), "a group stays one term");
    }

    #[test]
    fn messages_name_the_column() {
        assert_eq!(err("a*b + c*"), "expected an operand at column 9");
        assert_eq!(err("a + * b"), "expected an operand, found '*' at column 5");
        assert_eq!(
            err("(a + b"),
            "unclosed '(': it is never closed at column 1"
        );
        assert_eq!(err("a + b)"), "unmatched ')' at column 6");
        assert_eq!(err("2 a"), "expected an operator, found 'a' (there is no implicit multiplication: write a*b) at column 3");
        assert_eq!(err("a # b"), "unexpected character '#' at column 3");
        assert_eq!(err("1e+"), "malformed number '1e+' at column 1");
        assert_eq!(err("sin a"), "expected '(' after sin at column 5");
        assert!(err("f(x)").starts_with("'f' is not a function"));
        assert_eq!(err("  "), "empty expression at column 1");
        assert_eq!(err("()"), "expected an operand, found ')' at column 2");
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let deep = format!("{}a{}", "(".repeat(10_000), ")".repeat(10_000));
        assert_eq!(
            err(&deep),
            "expression nested too deeply (more than 200 levels of parentheses, signs, powers or function calls) at column 201"
        );
        let minus = format!("{}a", "-".repeat(5000));
        assert!(err(&minus).contains("nested too deeply"));
        let pow = vec!["a"; 5000].join("^");
        assert!(err(&pow).contains("nested too deeply"));
        let calls = format!("{}a{}", "sin(".repeat(5000), ")".repeat(5000));
        assert!(err(&calls).contains("nested too deeply"));
        // 200 levels are fine.
        let ok = format!(
            "{}a{}",
            "(".repeat(MAX_DEPTH - 1),
            ")".repeat(MAX_DEPTH - 1)
        );
        assert_eq!(resolved(&ok, &["a"]).eval(&[3.0]), 3.0);
    }

    #[test]
    fn long_sums_and_products_are_not_nesting() {
        let n = 100_000;
        let sum = vec!["a"; n].join(" + ");
        let e = resolved(&sum, &["a"]);
        assert_eq!(e.eval(&[0.5]), n as f64 * 0.5);
        assert_eq!(e.latex().len(), sum.len());
        let product = vec!["a"; n].join("*");
        let e = resolved(&product, &["a"]);
        assert_eq!(e.eval(&[1.0]), 1.0);
        assert_eq!(e.latex().len(), 2 * n - 1);
        let quotient = vec!["a"; n].join("/");
        let e = resolved(&quotient, &["a"]);
        assert_eq!(e.eval(&[1.0]), 1.0);
        assert!(e.latex().starts_with("\\frac{\\frac{"));
        let (terms, _) = parse_summands(&vec!["a*b/2"; n].join(" - ")).unwrap();
        assert_eq!(terms.len(), n);
        let mixed = vec!["(a - b*a/b)"; 1000].join("*");
        assert_eq!(resolved(&mixed, &["a", "b"]).eval(&[2.0, 3.0]), 0.0);
    }

    #[test]
    fn chains_evaluate_left_to_right_bit_for_bit() {
        let v = [0.1, 0.7, 1e-17];
        let e = |t: &str| resolved(t, &["a", "b", "c"]).eval(&v);
        assert_eq!(e("a + b - c + a"), ((0.1 + 0.7) - 1e-17) + 0.1);
        assert_eq!(e("a * b / c * a"), ((0.1 * 0.7) / 1e-17) * 0.1);
        assert_eq!(e("a - b*c/a + c"), (0.1 - (0.7 * 1e-17) / 0.1) + 1e-17);
    }

    #[test]
    fn latex_of_a_term() {
        let e = resolved("M_b*H_b/2*cos(theta)", &["M_b", "H_b", "theta"]);
        assert_eq!(
            e.latex(),
            "\\frac{M_{b} H_{b}}{2} \\cos\\left(\\theta\\right)"
        );
        let e = resolved("-(a - b)^2", &["a", "b"]);
        assert_eq!(e.latex(), "-\\left(a - b\\right)^{2}");
        let e = resolved("(a + b)*c/d*-a - (b - c) + 2*a", &["a", "b", "c", "d"]);
        assert_eq!(
            e.latex(),
            "\\frac{\\left(a + b\\right) c}{d} \\cdot \\left(-a\\right) - \\left(b - c\\right) + 2 a"
        );
        let e = resolved("(a + b)/c", &["a", "b", "c"]);
        assert_eq!(e.latex(), "\\frac{a + b}{c}");
    }
}
