//! Plain-text polynomial systems: one polynomial per line.

use crate::error::{BezoutianError, ParseErrorKind};
use crate::multi::MultiPoly;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Zero};

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(BigRational),
    Ident(String),
    Op(char),
}

fn perr(line: usize, column: usize, kind: ParseErrorKind) -> BezoutianError {
    BezoutianError::Parse { line, column, kind }
}

fn lex(s: &str, line: usize) -> Result<Vec<(Tok, usize)>, BezoutianError> {
    let cs: Vec<char> = s.chars().collect();
    let mut i = 0;
    let mut out = Vec::new();
    while i < cs.len() {
        let c = cs[i];
        let col = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let st = i;
            while i < cs.len() && (cs[i].is_ascii_digit() || cs[i] == '.') {
                i += 1;
            }
            let mut exp: i64 = 0;
            let text: String = cs[st..i].iter().collect();
            if i < cs.len()
                && (cs[i] == 'e' || cs[i] == 'E')
                && i + 1 < cs.len()
                && (cs[i + 1].is_ascii_digit()
                    || ((cs[i + 1] == '-' || cs[i + 1] == '+')
                        && i + 2 < cs.len()
                        && cs[i + 2].is_ascii_digit()))
            {
                let es = i + 1;
                i += 2;
                while i < cs.len() && cs[i].is_ascii_digit() {
                    i += 1;
                }
                let et: String = cs[es..i].iter().collect();
                exp = et.parse().map_err(|_| {
                    perr(
                        line,
                        col,
                        ParseErrorKind::MalformedNumber(format!("{text}e{et}")),
                    )
                })?;
                if exp.abs() > 4000 {
                    return Err(perr(line, col, ParseErrorKind::ExponentTooLarge));
                }
            }
            let mut parts = text.split('.');
            let ip = parts.next().unwrap_or("");
            let fp = parts.next().unwrap_or("");
            if parts.next().is_some() || (ip.is_empty() && fp.is_empty()) {
                return Err(perr(
                    line,
                    col,
                    ParseErrorKind::MalformedNumber(text.clone()),
                ));
            }
            let digits = format!("{ip}{fp}");
            let mant: BigInt = digits
                .parse()
                .map_err(|_| perr(line, col, ParseErrorKind::MalformedNumber(text.clone())))?;
            let e10 = exp - fp.len() as i64;
            let ten = BigInt::from(10);
            let val = if e10 >= 0 {
                BigRational::from_integer(mant * num_traits::pow(ten, e10 as usize))
            } else {
                BigRational::new(mant, num_traits::pow(ten, (-e10) as usize))
            };
            out.push((Tok::Num(val), col));
        } else if c.is_alphabetic() || c == '_' {
            let st = i;
            while i < cs.len() && (cs[i].is_alphanumeric() || cs[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(cs[st..i].iter().collect()), col));
        } else if "+-*/^()".contains(c) {
            out.push((Tok::Op(c), col));
            i += 1;
        } else {
            return Err(perr(line, col, ParseErrorKind::UnexpectedCharacter(c)));
        }
    }
    Ok(out)
}

struct Parser<'a> {
    toks: &'a [(Tok, usize)],
    pos: usize,
    line: usize,
    vars: &'a [String],
    end_col: usize,
}

impl Parser<'_> {
    fn col(&self) -> usize {
        self.toks.get(self.pos).map_or(self.end_col, |t| t.1)
    }
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.0)
    }
    fn expr(&mut self, depth: usize) -> Result<MultiPoly<BigRational>, BezoutianError> {
        if depth > 200 {
            return Err(perr(self.line, self.col(), ParseErrorKind::NestedTooDeeply));
        }
        let n = self.vars.len();
        let mut acc = MultiPoly::zero(n);
        let mut sign = match self.peek() {
            Some(Tok::Op('-')) => {
                self.pos += 1;
                -1
            }
            Some(Tok::Op('+')) => {
                self.pos += 1;
                1
            }
            _ => 1,
        };
        loop {
            let t = self.term(depth)?;
            acc = if sign > 0 { &acc + &t } else { &acc - &t };
            match self.peek() {
                Some(Tok::Op('+')) => {
                    self.pos += 1;
                    sign = 1;
                }
                Some(Tok::Op('-')) => {
                    self.pos += 1;
                    sign = -1;
                }
                _ => return Ok(acc),
            }
        }
    }
    fn term(&mut self, depth: usize) -> Result<MultiPoly<BigRational>, BezoutianError> {
        let mut acc = self.power(depth)?;
        loop {
            match self.peek() {
                Some(Tok::Op('*')) => {
                    self.pos += 1;
                    let f = self.power(depth)?;
                    acc = &acc * &f;
                }
                Some(Tok::Op('/')) => {
                    self.pos += 1;
                    let col = self.col();
                    let f = self.power(depth)?;
                    let c = match f.terms().next() {
                        Some((e, c)) if f.len() == 1 && e.iter().all(|&k| k == 0) => c.clone(),
                        _ => {
                            return Err(perr(
                                self.line,
                                col,
                                ParseErrorKind::DivisionByNonConstant,
                            ));
                        }
                    };
                    acc = acc.scale(&(BigRational::one() / c));
                }
                _ => return Ok(acc),
            }
        }
    }
    fn power(&mut self, depth: usize) -> Result<MultiPoly<BigRational>, BezoutianError> {
        let base = self.atom(depth)?;
        if let Some(Tok::Op('^')) = self.peek() {
            self.pos += 1;
            let col = self.col();
            let k = match self.peek() {
                Some(Tok::Num(v))
                    if v.is_integer()
                        && *v >= BigRational::zero()
                        && *v <= BigRational::from_integer(64.into()) =>
                {
                    v.to_integer()
                }
                _ => {
                    return Err(perr(self.line, col, ParseErrorKind::BadPower));
                }
            };
            self.pos += 1;
            let k: u32 = k
                .try_into()
                .map_err(|_| perr(self.line, col, ParseErrorKind::BadPower))?;
            let mut r = MultiPoly::constant(self.vars.len(), BigRational::one());
            for _ in 0..k {
                r = &r * &base;
            }
            return Ok(r);
        }
        Ok(base)
    }
    fn atom(&mut self, depth: usize) -> Result<MultiPoly<BigRational>, BezoutianError> {
        let n = self.vars.len();
        let col = self.col();
        match self.peek().cloned() {
            Some(Tok::Num(v)) => {
                self.pos += 1;
                Ok(MultiPoly::constant(n, v))
            }
            Some(Tok::Ident(name)) => {
                self.pos += 1;
                let i = self.vars.iter().position(|v| *v == name).ok_or_else(|| {
                    perr(
                        self.line,
                        col,
                        ParseErrorKind::UnknownVariable(name.clone()),
                    )
                })?;
                MultiPoly::var(n, i)
            }
            Some(Tok::Op('(')) => {
                self.pos += 1;
                let e = self.expr(depth + 1)?;
                match self.peek() {
                    Some(Tok::Op(')')) => {
                        self.pos += 1;
                        Ok(e)
                    }
                    _ => Err(perr(
                        self.line,
                        self.col(),
                        ParseErrorKind::ExpectedClosingParenthesis,
                    )),
                }
            }
            Some(Tok::Op('-')) => {
                self.pos += 1;
                let a = self.power(depth + 1)?;
                Ok(-a)
            }
            Some(Tok::Op(c)) => Err(perr(self.line, col, ParseErrorKind::UnexpectedOperator(c))),
            None => Err(perr(self.line, col, ParseErrorKind::UnexpectedEnd)),
        }
    }
}

/// Parses one polynomial per line (`1.5*x^2 - 3*x*y + 2`, `(-0.25)*t1^2*t2`, `3/4*x`,
/// `1e-3*y`); blank lines and lines starting with `#` are skipped. Coefficients are exact
/// rationals (decimals are read exactly). Variables are identifiers made of letters,
/// digits and `_` (starting with a letter or `_`), numbered in order of first appearance; to
/// fix their order, declare them with [`parse_system_with`].
///
/// ```
/// use bezoutian::parse_system;
/// let (vars, polys) = parse_system("x^2 + y^2 - 1\n# comment\n(-0.25)*x*y + 3/4\n").unwrap();
/// assert_eq!(vars, vec!["x", "y"]);
/// assert_eq!(polys.len(), 2);
/// let err = parse_system("x +\n").unwrap_err();
/// assert!(err.to_string().starts_with("line 1"));
/// ```
///
/// # Errors
/// [`BezoutianError::Parse`] naming the 1-based line and column.
pub fn parse_system(
    text: &str,
) -> Result<(Vec<String>, Vec<MultiPoly<BigRational>>), BezoutianError> {
    let lines = lex_lines(text)?;
    let mut vars: Vec<String> = Vec::new();
    for (_, _, toks) in &lines {
        for (t, _) in toks {
            if let Tok::Ident(s) = t {
                if !vars.contains(s) {
                    vars.push(s.clone());
                }
            }
        }
    }
    let polys = parse_lines(&lines, &vars)?;
    Ok((vars, polys))
}

/// Parses one polynomial per line (the grammar of [`parse_system`]) in the declared
/// variables: variable `i` of every polynomial is `vars[i]`, whatever order the text uses, and
/// a variable that does not occur still counts. An identifier that is not declared is an error.
///
/// ```
/// use bezoutian::parse_system_with;
/// use num_rational::BigRational;
/// let p = parse_system_with(&["x1", "x2", "x3"], "x1*x3 - x2\nx3 - 1\nx1 + x2").unwrap();
/// assert_eq!(p.len(), 3);
/// assert_eq!(p[1].degree_in(2), Some(1)); // x3 is variable 2
/// let q = |n: i64| BigRational::from_integer(n.into());
/// assert_eq!(p[0].eval(&[q(2), q(5), q(3)]).unwrap(), q(1));
/// let err = parse_system_with(&["x", "y"], "x + z").unwrap_err();
/// assert_eq!(err.to_string(), "line 1, column 5: unknown variable 'z'");
/// ```
///
/// # Errors
/// [`BezoutianError::Parse`] naming the line and column, with
/// [`ParseErrorKind::UnknownVariable`] for an undeclared identifier and
/// [`ParseErrorKind::BadVariableName`] (line 0) for a declared name that is not an identifier
/// or is declared twice.
pub fn parse_system_with<S: AsRef<str>>(
    vars: &[S],
    text: &str,
) -> Result<Vec<MultiPoly<BigRational>>, BezoutianError> {
    let vars: Vec<String> = vars.iter().map(|v| v.as_ref().to_string()).collect();
    for (k, v) in vars.iter().enumerate() {
        let mut cs = v.chars();
        let ok = cs.next().is_some_and(|c| c.is_alphabetic() || c == '_')
            && cs.all(|c| c.is_alphanumeric() || c == '_')
            && !vars[..k].contains(v);
        if !ok {
            return Err(perr(0, k + 1, ParseErrorKind::BadVariableName(v.clone())));
        }
    }
    let lines = lex_lines(text)?;
    parse_lines(&lines, &vars)
}

/// One tokenised line: its number, the column past its end, its tokens.
type Line = (usize, usize, Vec<(Tok, usize)>);

fn lex_lines(text: &str) -> Result<Vec<Line>, BezoutianError> {
    let mut lines = Vec::new();
    for (k, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        lines.push((k + 1, l.chars().count() + 1, lex(l, k + 1)?));
    }
    if lines.is_empty() {
        return Err(perr(1, 1, ParseErrorKind::Empty));
    }
    Ok(lines)
}

fn parse_lines(
    lines: &[Line],
    vars: &[String],
) -> Result<Vec<MultiPoly<BigRational>>, BezoutianError> {
    let mut polys = Vec::new();
    for (line, end_col, toks) in lines {
        let mut p = Parser {
            toks,
            pos: 0,
            line: *line,
            vars,
            end_col: *end_col,
        };
        let e = p.expr(0)?;
        if p.pos != toks.len() {
            return Err(perr(*line, p.col(), ParseErrorKind::TrailingInput));
        }
        polys.push(e);
    }
    Ok(polys)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn parses_and_reports_errors() {
        let (v, p) = parse_system("1.5*x^2 - 3*x*y + 2\n(-0.25)*t1^2*t2").unwrap();
        assert_eq!(v, vec!["x", "y", "t1", "t2"]);
        let q = |n: i64, d: i64| BigRational::new(n.into(), d.into());
        assert_eq!(
            p[0].eval(&[q(1, 1), q(1, 1), q(0, 1), q(0, 1)]).unwrap(),
            q(1, 2)
        );
        assert_eq!(
            p[1].eval(&[q(0, 1), q(0, 1), q(2, 1), q(1, 1)]).unwrap(),
            q(-1, 1)
        );
        for bad in [
            "x**2", "x^y", "(x", "x / y", "2..3", "x $ 1", "x^100", "", "x 1",
        ] {
            assert!(parse_system(bad).is_err(), "{bad}");
        }
        match parse_system("x\ny + (").unwrap_err() {
            BezoutianError::Parse { line, kind, .. } => {
                assert_eq!(line, 2);
                assert_eq!(kind, ParseErrorKind::UnexpectedEnd);
            }
            e => panic!("{e}"),
        }
        assert!(matches!(
            parse_system_with(&["x", "x"], "x"),
            Err(BezoutianError::Parse {
                kind: ParseErrorKind::BadVariableName(_),
                ..
            })
        ));
        assert!(matches!(
            parse_system_with(&["1x"], "x"),
            Err(BezoutianError::Parse {
                kind: ParseErrorKind::BadVariableName(_),
                ..
            })
        ));
        // declared order, an unused variable still counts
        let p = parse_system_with(&["b", "a", "c"], "a - 2*b").unwrap();
        assert_eq!(p[0].nvars(), 3);
        assert_eq!(p[0].degree_in(1), Some(1));
    }
}
