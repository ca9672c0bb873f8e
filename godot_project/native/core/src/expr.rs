//! Gait and adjuster expressions: the JSON AST of `docs/expression-json.md`, its text form (to
//! check that a library's `expression` and `ast` agree, as the Python reader does), the
//! reference evaluation, and a compiled form as a sum of sinusoids for fast posing.
//!
//! Reference evaluation (`Expr::eval`) walks the tree in the documented order: `add` and `mul`
//! chains strictly left to right, IEEE-754 doubles, division by zero gives inf/NaN.

use crate::doc::{DocResult, Node};

/// Deepest nesting the text parser accepts (`motion/expr.py` MAX_DEPTH); JSON nodes may nest
/// four times as deep.
pub const MAX_DEPTH: usize = 64;

#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Num(f64),
    /// The cycle phase `t`.
    T,
    /// The Froude number `Fr` (adjusters only).
    Fr,
    Pi,
    Neg(Box<Expr>),
    /// `args[0] ops[0] args[1] ...`; an op is `true` for `-`.
    Add(Vec<Expr>, Vec<bool>),
    /// `args[0] ops[0] args[1] ...`; an op is `true` for `/`.
    Mul(Vec<Expr>, Vec<bool>),
    Sin(Box<Expr>),
    Cos(Box<Expr>),
}

impl Expr {
    /// The reference evaluation at phase `t` and Froude number `fr`.
    pub fn eval(&self, t: f64, fr: f64) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::T => t,
            Expr::Fr => fr,
            Expr::Pi => std::f64::consts::PI,
            Expr::Neg(a) => -a.eval(t, fr),
            Expr::Sin(a) => a.eval(t, fr).sin(),
            Expr::Cos(a) => a.eval(t, fr).cos(),
            Expr::Add(args, minus) => {
                let mut acc = args[0].eval(t, fr);
                for (m, a) in minus.iter().zip(&args[1..]) {
                    let v = a.eval(t, fr);
                    acc = if *m { acc - v } else { acc + v };
                }
                acc
            }
            Expr::Mul(args, divide) => {
                let mut acc = args[0].eval(t, fr);
                for (d, a) in divide.iter().zip(&args[1..]) {
                    let v = a.eval(t, fr);
                    acc = if *d { acc / v } else { acc * v };
                }
                acc
            }
        }
    }

    pub fn uses_fr(&self) -> bool {
        match self {
            Expr::Fr => true,
            Expr::Num(_) | Expr::T | Expr::Pi => false,
            Expr::Neg(a) | Expr::Sin(a) | Expr::Cos(a) => a.uses_fr(),
            Expr::Add(args, _) | Expr::Mul(args, _) => args.iter().any(Expr::uses_fr),
        }
    }

    /// Reads a JSON AST node (docs/expression-json.md); `allow_fr`: adjusters may use `Fr`,
    /// gait curves only `t`. Errors name the node's path.
    pub fn from_json(node: &Node, allow_fr: bool) -> DocResult<Expr> {
        from_json(node, allow_fr, 0)
    }

    /// Parses the text form (`motion/expr.py`'s grammar), giving the same tree as the Python
    /// parser. Errors say the column.
    pub fn parse(text: &str, allow_fr: bool) -> Result<Expr, String> {
        Parser::new(text, allow_fr).parse()
    }
}

fn from_json(node: &Node, allow_fr: bool, depth: usize) -> DocResult<Expr> {
    if depth > 4 * MAX_DEPTH {
        return Err(node.error("expression nested too deeply"));
    }
    let map = node.open_object(&["type"])?;
    let kind = node
        .at("type")?
        .one_of(&["num", "var", "const", "neg", "add", "mul", "call"])?;
    let fields: &[&str] = match kind {
        "num" => &["value"],
        "var" | "const" => &["name"],
        "neg" => &["arg"],
        "add" | "mul" => &["args", "ops"],
        _ => &["fn", "arg"],
    };
    let mut required = vec!["type"];
    required.extend_from_slice(fields);
    let _ = map;
    node.object(&required, &[])?;
    match kind {
        "num" => Ok(Expr::Num(node.at("value")?.number()?)),
        "var" => {
            let allowed: &[&str] = if allow_fr { &["t", "Fr"] } else { &["t"] };
            match node.at("name")?.one_of(allowed)? {
                "t" => Ok(Expr::T),
                _ => Ok(Expr::Fr),
            }
        }
        "const" => {
            node.at("name")?.one_of(&["PI"])?;
            Ok(Expr::Pi)
        }
        "neg" => Ok(Expr::Neg(Box::new(from_json(
            &node.at("arg")?,
            allow_fr,
            depth + 1,
        )?))),
        "call" => {
            let f = node.at("fn")?.one_of(&["sin", "cos"])?;
            let arg = Box::new(from_json(&node.at("arg")?, allow_fr, depth + 1)?);
            Ok(if f == "sin" {
                Expr::Sin(arg)
            } else {
                Expr::Cos(arg)
            })
        }
        _ => {
            let args_node = node.at("args")?;
            let ops_node = node.at("ops")?;
            let args = args_node.items(2, None)?;
            let ops = ops_node.items(1, None)?;
            let allowed: &[&str] = if kind == "add" {
                &["+", "-"]
            } else {
                &["*", "/"]
            };
            let mut flags = Vec::with_capacity(ops.len());
            for op in &ops {
                let o = op.one_of(allowed)?;
                flags.push(o == "-" || o == "/");
            }
            if flags.len() != args.len() - 1 {
                return Err(ops_node.error(format!(
                    "has {} operators for {} operands (needs {})",
                    flags.len(),
                    args.len(),
                    args.len() - 1
                )));
            }
            let mut nodes = Vec::with_capacity(args.len());
            for a in &args {
                nodes.push(from_json(a, allow_fr, depth + 1)?);
            }
            Ok(if kind == "add" {
                Expr::Add(nodes, flags)
            } else {
                Expr::Mul(nodes, flags)
            })
        }
    }
}

// ------------------------------------------------------------------------------ text parser

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Number(f64),
    Name(String),
    Op(char),
    /// any other character
    Other(char),
    End,
}

struct Parser {
    toks: Vec<(Tok, usize)>,
    i: usize,
    depth: usize,
    allow_fr: bool,
}

fn lex(text: &str) -> Vec<(Tok, usize)> {
    // the Python lexer: (?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[A-Za-z_][A-Za-z_0-9]*|\S
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if (c as char).is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let digits = |mut j: usize| {
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            j
        };
        let number_end = if c.is_ascii_digit() {
            let mut j = digits(i);
            if j < b.len() && b[j] == b'.' {
                j = digits(j + 1);
            }
            Some(j)
        } else if c == b'.' && i + 1 < b.len() && b[i + 1].is_ascii_digit() {
            Some(digits(i + 1))
        } else {
            None
        };
        if let Some(mut j) = number_end {
            if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
                let mut k = j + 1;
                if k < b.len() && (b[k] == b'+' || b[k] == b'-') {
                    k += 1;
                }
                if k < b.len() && b[k].is_ascii_digit() {
                    j = digits(k);
                }
            }
            let value = text[start..j].parse::<f64>().unwrap_or(f64::INFINITY);
            out.push((Tok::Number(value), start));
            i = j;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == b'_') {
                j += 1;
            }
            out.push((Tok::Name(text[start..j].to_string()), start));
            i = j;
        } else {
            let ch = text[i..].chars().next().unwrap_or('?');
            let tok = if "+-*/()".contains(ch) {
                Tok::Op(ch)
            } else {
                Tok::Other(ch)
            };
            out.push((tok, start));
            i += ch.len_utf8();
        }
    }
    out.push((Tok::End, text.len()));
    out
}

impl Parser {
    fn new(text: &str, allow_fr: bool) -> Parser {
        Parser {
            toks: lex(text),
            i: 0,
            depth: 0,
            allow_fr,
        }
    }

    fn tok(&self) -> &Tok {
        &self.toks[self.i].0
    }

    fn fail<T>(&self, message: &str) -> Result<T, String> {
        Err(format!("column {}: {message}", self.toks[self.i].1 + 1))
    }

    fn parse(&mut self) -> Result<Expr, String> {
        if *self.tok() == Tok::End {
            return self.fail("empty expression");
        }
        let node = self.expr()?;
        if *self.tok() != Tok::End {
            return self.fail("unexpected text after the expression");
        }
        Ok(node)
    }

    fn chain(&mut self, ops: [char; 2], add: bool) -> Result<Expr, String> {
        let first = if add { self.term()? } else { self.unary()? };
        let mut args = vec![first];
        let mut flags = Vec::new();
        while let Tok::Op(c) = *self.tok() {
            if c != ops[0] && c != ops[1] {
                break;
            }
            self.i += 1;
            flags.push(c == ops[1]);
            args.push(if add { self.term()? } else { self.unary()? });
        }
        if flags.is_empty() {
            return Ok(args.pop().expect("one operand"));
        }
        Ok(if add {
            Expr::Add(args, flags)
        } else {
            Expr::Mul(args, flags)
        })
    }

    fn expr(&mut self) -> Result<Expr, String> {
        self.chain(['+', '-'], true)
    }

    fn term(&mut self) -> Result<Expr, String> {
        self.chain(['*', '/'], false)
    }

    fn unary(&mut self) -> Result<Expr, String> {
        let mut negations = 0;
        let mut last = None;
        while let Tok::Op(c @ ('+' | '-')) = *self.tok() {
            negations += (c == '-') as usize;
            last = Some(c);
            self.i += 1;
        }
        let node = if last == Some('-') && matches!(self.tok(), Tok::Number(_)) {
            // '-1.07' is one literal ('+-1.07' reads as the thesis means it)
            negations -= 1;
            match self.primary()? {
                Expr::Num(v) => Expr::Num(-v),
                _ => unreachable!("a number token parses to a number"),
            }
        } else {
            self.primary()?
        };
        Ok(if negations % 2 == 1 {
            Expr::Neg(Box::new(node))
        } else {
            node
        })
    }

    fn primary(&mut self) -> Result<Expr, String> {
        let tok = self.tok().clone();
        match tok {
            Tok::Number(v) => {
                if !v.is_finite() {
                    return self.fail("number out of range");
                }
                self.i += 1;
                Ok(Expr::Num(v))
            }
            Tok::Name(name) => {
                let node = match name.as_str() {
                    "t" => Expr::T,
                    "Fr" if self.allow_fr => Expr::Fr,
                    "Fr" => return self.fail("variable 'Fr' is not allowed here"),
                    "PI" => Expr::Pi,
                    "sin" | "cos" => {
                        self.i += 1;
                        if *self.tok() != Tok::Op('(') {
                            return self.fail(&format!("expected '(' after {name}"));
                        }
                        self.i += 1;
                        let arg = Box::new(self.nested()?);
                        return Ok(if name == "sin" {
                            Expr::Sin(arg)
                        } else {
                            Expr::Cos(arg)
                        });
                    }
                    _ => return self.fail(&format!("unknown name '{name}'")),
                };
                self.i += 1;
                Ok(node)
            }
            Tok::Op('(') => {
                self.i += 1;
                self.nested()
            }
            _ => self.fail("expected a number, variable or '('"),
        }
    }

    fn nested(&mut self) -> Result<Expr, String> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.fail(&format!("nested deeper than {MAX_DEPTH} levels"));
        }
        let node = self.expr()?;
        if *self.tok() != Tok::Op(')') {
            return self.fail("expected ')'");
        }
        self.i += 1;
        self.depth -= 1;
        Ok(node)
    }
}

// ------------------------------------------------------------------ sums of sinusoids

/// Highest harmonic the compiled form takes (beyond it the reference evaluation is used).
pub const MAX_HARMONIC: usize = 64;

/// `offset + sum_k (s[k-1] sin(k 2 pi t) + c[k-1] cos(k 2 pi t))`, k = 1 .. len.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    pub offset: f64,
    pub sin: Vec<f64>,
    pub cos: Vec<f64>,
}

impl Series {
    fn constant(c: f64) -> Series {
        Series {
            offset: c,
            ..Series::default()
        }
    }

    pub fn harmonics(&self) -> usize {
        self.sin.len()
    }

    fn term(k: usize, s: f64, c: f64) -> Series {
        let mut out = Series::constant(0.0);
        out.sin = vec![0.0; k];
        out.cos = vec![0.0; k];
        out.sin[k - 1] = s;
        out.cos[k - 1] = c;
        out
    }

    pub fn add(&self, other: &Series, sign: f64) -> Series {
        let n = self.sin.len().max(other.sin.len());
        let get = |v: &Vec<f64>, i: usize| v.get(i).copied().unwrap_or(0.0);
        Series {
            offset: self.offset + sign * other.offset,
            sin: (0..n)
                .map(|i| get(&self.sin, i) + sign * get(&other.sin, i))
                .collect(),
            cos: (0..n)
                .map(|i| get(&self.cos, i) + sign * get(&other.cos, i))
                .collect(),
        }
    }

    fn scale(&self, f: f64) -> Series {
        Series {
            offset: self.offset * f,
            sin: self.sin.iter().map(|x| x * f).collect(),
            cos: self.cos.iter().map(|x| x * f).collect(),
        }
    }

    /// Value from precomputed `sin(k theta)`, `cos(k theta)` (k = 1 ..), theta = 2 pi t.
    #[inline]
    pub fn eval_with(&self, sk: &[f64], ck: &[f64]) -> f64 {
        let mut acc = self.offset;
        for k in 0..self.sin.len() {
            acc += self.sin[k] * sk[k] + self.cos[k] * ck[k];
        }
        acc
    }

    /// Whether it is a compiled form to keep for `reference`: no harmonic above MAX_HARMONIC
    /// and within `tolerance` (relative, at least absolute) of it at t = 0, 1/8, .. 1
    /// (insurance against a degenerate expression).
    pub fn agrees_with(&self, reference: impl Fn(f64) -> f64, tolerance: f64) -> bool {
        self.harmonics() <= MAX_HARMONIC
            && (0..=8).all(|j| {
                let t = j as f64 / 8.0;
                let r = reference(t);
                (self.eval(t) - r).abs() <= tolerance * r.abs().max(1.0)
            })
    }

    pub fn eval(&self, t: f64) -> f64 {
        let n = self.harmonics();
        if n == 0 {
            return self.offset; // a constant (most trunk curves): no sines to zero or sum
        }
        let mut sk = [0.0; MAX_HARMONIC];
        let mut ck = [0.0; MAX_HARMONIC];
        harmonics(t, n, &mut sk, &mut ck);
        self.eval_with(&sk, &ck)
    }
}

/// `sin(k 2 pi t)`, `cos(k 2 pi t)` for k = 1 .. n into `sk[0..n]`, `ck[0..n]` (angle
/// addition from the first harmonic: errors grow about k ulp, far inside 1e-9).
#[inline]
pub fn harmonics(t: f64, n: usize, sk: &mut [f64], ck: &mut [f64]) {
    each_harmonic(t, n, |k, s, c| {
        sk[k] = s;
        ck[k] = c;
    });
}

/// `f(k - 1, sin(k 2 pi t), cos(k 2 pi t))` for k = 1 .. n, by the recurrence of `harmonics`
/// (for sums that take each harmonic as it comes, without tables).
#[inline]
pub fn each_harmonic(t: f64, n: usize, mut f: impl FnMut(usize, f64, f64)) {
    if n == 0 {
        return;
    }
    let (s1, c1) = crate::pose::sin_cos(std::f64::consts::TAU * t);
    let (mut s, mut c) = (s1, c1);
    f(0, s, c);
    for k in 1..n {
        (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        f(k, s, c);
    }
}

enum Reduced {
    Const(f64),
    /// `a * t + b`
    Linear(f64, f64),
    Series(Series),
}

impl Reduced {
    fn into_series(self) -> Option<Series> {
        match self {
            Reduced::Const(c) => Some(Series::constant(c)),
            Reduced::Series(s) => Some(s),
            Reduced::Linear(..) => None,
        }
    }
}

/// The expression at a fixed Froude number as a sum of sinusoids of t with whole harmonics,
/// when it is one (linear combinations of constants and sin/cos(k*2*PI*t + c) with integer k);
/// `None` otherwise (the caller uses `Expr::eval`).
pub fn to_series(e: &Expr, fr: f64) -> Option<Series> {
    reduce(e, fr)?.into_series()
}

fn reduce(e: &Expr, fr: f64) -> Option<Reduced> {
    use Reduced::*;
    Some(match e {
        Expr::Num(v) => Const(*v),
        Expr::Pi => Const(std::f64::consts::PI),
        Expr::Fr => Const(fr),
        Expr::T => Linear(1.0, 0.0),
        Expr::Neg(a) => match reduce(a, fr)? {
            Const(c) => Const(-c),
            Linear(a, b) => Linear(-a, -b),
            Series(s) => Series(s.scale(-1.0)),
        },
        Expr::Sin(a) | Expr::Cos(a) => {
            let is_sin = matches!(e, Expr::Sin(_));
            match reduce(a, fr)? {
                Const(c) => Const(if is_sin { c.sin() } else { c.cos() }),
                Linear(a, b) => {
                    let k = a / std::f64::consts::TAU;
                    let kr = k.round();
                    if (k - kr).abs() > 1e-9 || kr.abs() > MAX_HARMONIC as f64 {
                        return None;
                    }
                    if kr == 0.0 {
                        return Some(Const(if is_sin { b.sin() } else { b.cos() }));
                    }
                    let (sb, cb) = b.sin_cos();
                    let k = kr.abs() as usize;
                    // sin(k th + b) = sin(k th) cos b + cos(k th) sin b
                    // cos(k th + b) = cos(k th) cos b - sin(k th) sin b; negative k: th -> -th
                    let (s, c) = match (is_sin, kr > 0.0) {
                        (true, true) => (cb, sb),
                        (true, false) => (-cb, sb),
                        (false, true) => (-sb, cb),
                        (false, false) => (sb, cb),
                    };
                    Series(self::Series::term(k, s, c))
                }
                Series(_) => return None,
            }
        }
        Expr::Add(args, minus) => {
            let mut acc = reduce(&args[0], fr)?;
            for (m, a) in minus.iter().zip(&args[1..]) {
                let sign = if *m { -1.0 } else { 1.0 };
                acc = match (acc, reduce(a, fr)?) {
                    (Const(x), Const(y)) => Const(if *m { x - y } else { x + y }),
                    (Linear(a, b), Const(y)) => Linear(a, if *m { b - y } else { b + y }),
                    (Const(x), Linear(a, b)) => Linear(sign * a, if *m { x - b } else { x + b }),
                    (Linear(a1, b1), Linear(a2, b2)) => Linear(a1 + sign * a2, b1 + sign * b2),
                    (Series(s), Const(y)) => Series(s.add(&self::Series::constant(y), sign)),
                    (Const(x), Series(s)) => Series(self::Series::constant(x).add(&s, sign)),
                    (Series(s1), Series(s2)) => Series(s1.add(&s2, sign)),
                    _ => return None,
                };
            }
            acc
        }
        Expr::Mul(args, divide) => {
            let mut acc = reduce(&args[0], fr)?;
            for (d, a) in divide.iter().zip(&args[1..]) {
                acc = match (acc, reduce(a, fr)?, *d) {
                    (Const(x), Const(y), false) => Const(x * y),
                    (Const(x), Const(y), true) => Const(x / y),
                    (Const(x), Linear(a, b), false) | (Linear(a, b), Const(x), false) => {
                        Linear(x * a, x * b)
                    }
                    (Linear(a, b), Const(x), true) => Linear(a / x, b / x),
                    (Const(x), Series(s), false) | (Series(s), Const(x), false) => {
                        Series(s.scale(x))
                    }
                    (Series(s), Const(x), true) => Series(s.scale(1.0 / x)),
                    _ => return None,
                };
            }
            acc
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Expr {
        Expr::parse(text, true).unwrap()
    }

    #[test]
    fn parses_the_thesis_form() {
        // 6.97+7.7*sin(1*2*PI*t+-1.07), docs/expression-json.md's example, by hand
        let want = Expr::Add(
            vec![
                Expr::Num(6.97),
                Expr::Mul(
                    vec![
                        Expr::Num(7.7),
                        Expr::Sin(Box::new(Expr::Add(
                            vec![
                                Expr::Mul(
                                    vec![Expr::Num(1.0), Expr::Num(2.0), Expr::Pi, Expr::T],
                                    vec![false, false, false],
                                ),
                                Expr::Num(-1.07),
                            ],
                            vec![false],
                        ))),
                    ],
                    vec![false],
                ),
            ],
            vec![false],
        );
        assert_eq!(p("6.97+7.7*sin(1*2*PI*t+-1.07)"), want);
        assert_eq!(p(" 6.97 + 7.7 * sin( 1*2*PI*t + -1.07 )"), want);
    }

    #[test]
    fn minus_rules_match_the_python_parser() {
        assert_eq!(p("-1.5"), Expr::Num(-1.5));
        assert_eq!(p("--1"), Expr::Neg(Box::new(Expr::Num(-1.0))));
        assert_eq!(p("-(1)"), Expr::Neg(Box::new(Expr::Num(1.0))));
        assert_eq!(p("-t"), Expr::Neg(Box::new(Expr::T)));
        assert_eq!(p("+t"), Expr::T);
        assert_eq!(
            p("1-2-3"),
            Expr::Add(
                vec![Expr::Num(1.0), Expr::Num(2.0), Expr::Num(3.0)],
                vec![true, true]
            )
        );
        assert_eq!(p(".5e1"), Expr::Num(5.0));
        assert_eq!(p("5."), Expr::Num(5.0));
    }

    #[test]
    fn rejects_bad_text() {
        assert!(Expr::parse("Fr", false)
            .unwrap_err()
            .contains("'Fr' is not allowed"));
        assert!(Expr::parse("1 +", true).is_err());
        assert!(Expr::parse("sin 1", true).is_err());
        assert!(Expr::parse("(1", true).is_err());
        assert!(Expr::parse("1)", true).is_err());
        assert!(Expr::parse("x", true)
            .unwrap_err()
            .contains("unknown name 'x'"));
        assert!(Expr::parse("1 $ 2", true).is_err());
        assert!(Expr::parse("", true).is_err());
        assert!(Expr::parse("1e999", true).is_err());
    }

    #[test]
    fn chains_evaluate_left_to_right() {
        // (0.1 + 0.2) + 0.3 != 0.1 + (0.2 + 0.3) in doubles: the order is observable
        let e = p("0.1+0.2+0.3");
        assert_eq!(e.eval(0.0, 0.0), (0.1 + 0.2) + 0.3);
        assert_ne!(e.eval(0.0, 0.0), 0.1 + (0.2 + 0.3));
        assert_eq!(p("8/4/2").eval(0.0, 0.0), 1.0);
        assert_eq!(p("2-3-4").eval(0.0, 0.0), -5.0);
        assert_eq!(p("Fr*t").eval(0.25, 3.0), 0.75);
        assert!(p("1/0").eval(0.0, 0.0).is_infinite());
        assert!(p("0/0").eval(0.0, 0.0).is_nan());
    }

    #[test]
    fn evaluates_sinusoids_by_hand() {
        // 2 + 3 sin(2 pi t) at t = 0.25 is 5; cos(2*2*PI*t) there is -1
        assert!((p("2+3*sin(1*2*PI*t)").eval(0.25, 0.0) - 5.0).abs() < 1e-15);
        assert!((p("cos(2*2*PI*t)").eval(0.25, 0.0) + 1.0).abs() < 1e-15);
    }

    #[test]
    fn series_match_the_reference_evaluation() {
        for (text, fr) in [
            ("6.97+7.7*sin(1*2*PI*t+-1.07)+2.56*sin(2*2*PI*t+2.97)", 0.0),
            ("Fr*1.5*sin(1*2*PI*t)+0.25*sin(3*2*PI*t)", 2.3),
            ("(Fr-1.5)*2*sin(2*2*PI*t)", 1.9),
            ("Fr/2*sin(1*2*PI*t)-0.1*sin(4*2*PI*t)", 3.0),
            (
                "-cos(3*2*PI*t+0.5)*2-sin(-2*2*PI*t+1)+cos(-1*2*PI*t-2)",
                0.0,
            ),
            ("0", 1.0),
            ("sin(0*t+1)", 1.0),
        ] {
            let e = p(text);
            let s = to_series(&e, fr).unwrap_or_else(|| panic!("{text} is a series"));
            for j in 0..50 {
                let t = j as f64 / 50.0;
                let (a, b) = (e.eval(t, fr), s.eval(t));
                assert!((a - b).abs() < 1e-12, "{text} at {t}: {a} vs {b}");
            }
        }
        for text in [
            "t",
            "t*t",
            "sin(1.5*2*PI*t)",
            "sin(sin(t))",
            "1/sin(2*PI*t)",
        ] {
            assert!(to_series(&p(text), 1.0).is_none(), "{text} is no series");
        }
    }
}
