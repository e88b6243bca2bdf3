//! Transfer functions as control engineers write them:
//! `"(0.5s+0.5)/(s+0.01)"`, `"1e5"`, `"s^2+80s+1600"`,
//! `"2.79*(s+40)^2/((s+1527)(s-0.0113))"`.
//!
//! Grammar (juxtaposition is multiplication, `^` takes an integer exponent):
//!
//! ```text
//! expr   := term (('+' | '-') term)*
//! term   := power (('*' | '/')? power)*
//! power  := unary ('^' integer)?
//! unary  := '-' unary | '+' unary | atom
//! atom   := number | 's' | '(' expr ')'
//! ```
//!
//! Products and powers keep factored forms exact; sums expand and find roots.

use super::tf::Tf;
use std::fmt;

/// A parse error with the 0-based character position it points at.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    /// The text that was parsed.
    pub input: String,
    /// Character offset of the offending character.
    pub position: usize,
    /// What was wrong.
    pub message: String,
}

impl ParseError {
    /// What was wrong and where, on one line: `missing ')' at column 19`.
    pub fn at_column(&self) -> String {
        format!("{} at column {}", self.message, self.position + 1)
    }

    /// The text, quoted, cut to 30 characters either side of the position when longer
    /// than 80 (an error on a 100 000-character text stays one line).
    pub fn quoted(&self) -> String {
        let chars: Vec<char> = self.input.chars().collect();
        if chars.len() <= 80 {
            return format!("\"{}\"", self.input);
        }
        let from = self.position.saturating_sub(30);
        let to = (self.position + 30).min(chars.len());
        let window: String = chars[from..to].iter().collect();
        let (open, close) = (
            if from > 0 { "..." } else { "" },
            if to < chars.len() { "..." } else { "" },
        );
        format!("\"{open}{window}{close}\" ({} characters)", chars.len())
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}\n  {}\n  {}^",
            self.at_column(),
            self.input,
            " ".repeat(self.position)
        )
    }
}

impl std::error::Error for ParseError {}

/// The largest number of poles or zeros a parsed transfer function may have: beyond it,
/// sums would ask the root finder for thousands of roots.
pub const MAX_DEGREE: usize = 40;

/// The deepest nesting of parentheses and signs a transfer function may have: the parser
/// recurses once per level, and a bounded depth keeps it off the end of the stack.
pub const MAX_NESTING: usize = 100;

/// Parses a transfer function of `s`.
pub fn parse_tf(text: &str) -> Result<Tf, ParseError> {
    let mut p = Parser {
        chars: text.chars().collect(),
        pos: 0,
        input: text,
        depth: 0,
    };
    p.skip_ws();
    if p.peek().is_none() {
        return Err(p.error("empty transfer function"));
    }
    let tf = p.expr()?;
    p.skip_ws();
    if let Some(c) = p.peek() {
        return Err(p.error(&format!("unexpected '{c}'")));
    }
    if let Some(why) = out_of_range(&tf) {
        // the whole text is to blame
        return Err(ParseError {
            position: 0,
            ..p.error(&why)
        });
    }
    Ok(tf)
}

/// The largest pole or zero magnitude a transfer function may have, rad/s: far beyond any
/// physical bandwidth, and within what the frequency grids and root finders resolve.
pub const MAX_ROOT: f64 = 1e9;

/// The range of a transfer function's gain magnitude (besides 0).
pub const GAIN_RANGE: (f64, f64) = (1e-100, 1e100);

/// Why `tf` is outside what the numerics handle (a pole at 1e200 once never returned).
fn out_of_range(tf: &Tf) -> Option<String> {
    let (low, high) = GAIN_RANGE;
    let g = tf.gain.abs();
    if !g.is_finite() || (g != 0.0 && !(low..=high).contains(&g)) {
        return Some(format!(
            "gain {:e} is outside the range the numerics handle, {low:e} to {high:e} in magnitude",
            tf.gain
        ));
    }
    for (what, roots) in [("pole", &tf.poles), ("zero", &tf.zeros)] {
        if let Some(r) = roots
            .iter()
            .find(|r| !r.norm().is_finite() || r.norm() > MAX_ROOT)
        {
            return Some(format!(
                "a {what} at {:e}{:+e}i is beyond the supported magnitude {MAX_ROOT:e} rad/s",
                r.re, r.im
            ));
        }
    }
    None
}

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    input: &'a str,
    /// Levels of nesting open at `pos`.
    depth: usize,
}

impl Parser<'_> {
    /// Rejects results of too high a degree (the character at `pos` is blamed).
    fn bounded(&self, tf: Tf, at: usize) -> Result<Tf, ParseError> {
        let degree = tf.zeros.len().max(tf.poles.len());
        if degree > MAX_DEGREE {
            let mut e = self.error(&format!(
                "degree {degree} is above the supported {MAX_DEGREE}"
            ));
            e.position = at;
            return Err(e);
        }
        Ok(tf)
    }

    /// `parse` one level deeper (after its '(' or sign), refused past [`MAX_NESTING`].
    fn nested(
        &mut self,
        parse: impl FnOnce(&mut Self) -> Result<Tf, ParseError>,
    ) -> Result<Tf, ParseError> {
        if self.depth == MAX_NESTING {
            // at the '(' or sign just read
            let mut e = self.error(&format!("nested more than {MAX_NESTING} deep"));
            e.position = self.pos - 1;
            return Err(e);
        }
        self.depth += 1;
        let tf = parse(self);
        self.depth -= 1;
        tf
    }

    fn error(&self, message: &str) -> ParseError {
        ParseError {
            input: self.input.to_string(),
            position: self.pos,
            message: message.to_string(),
        }
    }

    fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }

    fn skip_ws(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.pos += 1;
        }
    }

    fn expr(&mut self) -> Result<Tf, ParseError> {
        let mut acc = self.term()?;
        loop {
            self.skip_ws();
            match self.peek() {
                Some('+') => {
                    self.pos += 1;
                    acc = acc.add(&self.term()?);
                }
                Some('-') => {
                    self.pos += 1;
                    acc = acc.sub(&self.term()?);
                }
                _ => return Ok(acc),
            }
        }
    }

    fn term(&mut self) -> Result<Tf, ParseError> {
        let mut acc = self.power()?;
        loop {
            self.skip_ws();
            match self.peek() {
                Some('*') => {
                    let at = self.pos;
                    self.pos += 1;
                    let rhs = self.power()?;
                    acc = self.bounded(acc.mul(&rhs), at)?;
                }
                Some('/') => {
                    self.pos += 1;
                    let at = self.pos;
                    let d = self.power()?;
                    if d.is_zero() {
                        self.pos = at;
                        self.skip_ws();
                        return Err(self.error("division by zero"));
                    }
                    acc = self.bounded(acc.div(&d), at)?;
                }
                Some(c) if c == '(' || c == 's' || c == '.' || c.is_ascii_digit() => {
                    let at = self.pos;
                    let rhs = self.power()?;
                    acc = self.bounded(acc.mul(&rhs), at)?;
                }
                _ => return Ok(acc),
            }
        }
    }

    fn power(&mut self) -> Result<Tf, ParseError> {
        let base = self.unary()?;
        self.skip_ws();
        if self.peek() != Some('^') {
            return Ok(base);
        }
        self.pos += 1;
        self.skip_ws();
        let start = self.pos;
        let negative = self.peek() == Some('-');
        if negative {
            self.pos += 1;
        }
        let digits_at = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        if self.pos == digits_at {
            return Err(self.error("expected an integer exponent after '^'"));
        }
        let digits: String = self.chars[digits_at..self.pos].iter().collect();
        let n: i32 = digits.parse().map_err(|_| {
            let mut e = self.error("exponent too large");
            e.position = start;
            e
        })?;
        if n > 64 {
            let mut e = self.error("exponent too large (at most 64)");
            e.position = start;
            return Err(e);
        }
        let n = if negative { -n } else { n };
        if n < 0 && base.is_zero() {
            let mut e = self.error("division by zero");
            e.position = start;
            return Err(e);
        }
        let degree = base.zeros.len().max(base.poles.len()) * n.unsigned_abs() as usize;
        if degree > MAX_DEGREE {
            let mut e = self.error(&format!(
                "degree {degree} is above the supported {MAX_DEGREE}"
            ));
            e.position = start;
            return Err(e);
        }
        Ok(base.powi(n))
    }

    fn unary(&mut self) -> Result<Tf, ParseError> {
        self.skip_ws();
        match self.peek() {
            Some('-') => {
                self.pos += 1;
                Ok(self.nested(Self::unary)?.scale(-1.0))
            }
            Some('+') => {
                self.pos += 1;
                self.nested(Self::unary)
            }
            _ => self.atom(),
        }
    }

    fn atom(&mut self) -> Result<Tf, ParseError> {
        self.skip_ws();
        match self.peek() {
            Some('s') => {
                self.pos += 1;
                Ok(Tf::s())
            }
            Some('(') => {
                self.pos += 1;
                let inner = self.nested(Self::expr)?;
                self.skip_ws();
                if self.peek() != Some(')') {
                    return Err(match self.peek() {
                        Some(c) => self.error(&format!("expected ')', found '{c}'")),
                        None => self.error("missing ')'"),
                    });
                }
                self.pos += 1;
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) => Err(self.error(&format!("unexpected '{c}': expected a number, 's' or '('"))),
            None => Err(self.error("unexpected end: expected a number, 's' or '('")),
        }
    }

    fn number(&mut self) -> Result<Tf, ParseError> {
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit() || c == '.') {
            self.pos += 1;
        }
        // exponent: 'e' followed by an optional sign and digits
        if matches!(self.peek(), Some('e' | 'E')) {
            let save = self.pos;
            self.pos += 1;
            if matches!(self.peek(), Some('+' | '-')) {
                self.pos += 1;
            }
            if self.peek().is_some_and(|c| c.is_ascii_digit()) {
                while self.peek().is_some_and(|c| c.is_ascii_digit()) {
                    self.pos += 1;
                }
            } else {
                self.pos = save;
                return Err(self.error("expected digits after the exponent 'e'"));
            }
        }
        let text: String = self.chars[start..self.pos].iter().collect();
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Tf::constant(v)),
            _ => {
                let mut e = self.error(&format!("'{text}' is not a finite number"));
                e.position = start;
                Err(e)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    fn close(a: &Tf, b: &Tf) -> bool {
        [
            Complex64::new(0.0, 0.3),
            Complex64::new(1.0, 7.0),
            Complex64::new(-2.0, 0.5),
        ]
        .iter()
        .all(|&s| (a.eval(s) - b.eval(s)).norm() <= 1e-12 * b.eval(s).norm())
    }

    #[test]
    fn parses_the_documented_forms() {
        let w1 = parse_tf("(0.5s+0.5)/(s+0.01)").unwrap();
        assert!(close(&w1, &Tf::from_real(0.5, &[-1.0], &[-0.01])));
        assert_eq!(parse_tf("1e5").unwrap(), Tf::constant(1e5));
        let g = parse_tf("s^2+80s+1600").unwrap();
        assert_eq!(g.zeros, vec![Complex64::new(-40.0, 0.0); 2]);
        let h = parse_tf("2.79*(s+40)^2/((s+1527)(s-0.0113))").unwrap();
        assert_eq!(h.gain, 2.79);
        assert_eq!(h.zeros.len(), 2);
        assert!(h.poles.contains(&Complex64::new(0.0113, 0.0)));
    }

    #[test]
    fn values_beyond_the_numerics_are_refused() {
        for (text, says) in [
            ("1/(s-1e200)", "pole"),
            ("1/(s+1e300)", "pole"),
            ("1e308*(s+1)/(s+2)", "gain"),
            ("1e-300*(s+1)", "gain"),
            ("(s+2e9)/(s+1)", "zero"),
        ] {
            let e = parse_tf(text).unwrap_err();
            assert!(e.message.contains(says), "{text}: {e}");
        }
        for text in ["(1e-3s+1)^10/(s+1e9)", "1e100", "1e5"] {
            parse_tf(text).unwrap();
        }
    }

    #[test]
    fn nesting_is_bounded_and_refused_with_its_place() {
        let deep = |n: usize| format!("{}s+1{}", "(".repeat(n), ")".repeat(n));
        assert!(close(
            &parse_tf(&deep(MAX_NESTING)).unwrap(),
            &parse_tf("s+1").unwrap()
        ));
        for text in [
            deep(MAX_NESTING + 1),
            deep(100_000),
            "-".repeat(100_000) + "s",
        ] {
            // on a thread with a small stack: bounded recursion needs little of it
            let e = std::thread::Builder::new()
                .stack_size(1 << 20)
                .spawn(move || parse_tf(&text).unwrap_err())
                .unwrap()
                .join()
                .unwrap();
            assert!(e.message.contains("nested more than 100 deep"), "{e}");
            assert_eq!(e.position, MAX_NESTING);
            // quoted as a window of the text around the place
            let quoted = e.quoted();
            assert!(
                quoted.len() < 100 && quoted.starts_with("\"..."),
                "{quoted}"
            );
        }
    }

    #[test]
    fn precedence_and_unary_minus() {
        let a = parse_tf("-2s^2 + 3").unwrap();
        assert!(close(
            &a,
            &Tf::from_real(-2.0, &[-(1.5f64.sqrt()), 1.5f64.sqrt()], &[])
        ));
        let b = parse_tf("1/(s+1)^-1").unwrap();
        assert!(close(&b, &Tf::from_real(1.0, &[-1.0], &[])));
        let c = parse_tf("1e-3 s + 1").unwrap();
        assert!(close(&c, &Tf::from_real(1e-3, &[-1000.0], &[])));
    }

    #[test]
    fn errors_point_at_the_offending_character() {
        let cases = [
            ("(s+1", 4, "missing ')'"),
            ("s + x", 4, "unexpected 'x'"),
            ("s^", 2, "integer exponent"),
            ("1/(s-s)", 2, "division by zero"),
            ("2e", 1, "exponent 'e'"),
            ("", 0, "empty"),
            ("(s+1))", 5, "unexpected ')'"),
            ("((s+1)^8)^8", 10, "degree 64 is above"),
            ("(s+1)^30*(s+2)^20", 8, "degree 50 is above"),
        ];
        for (text, pos, msg) in cases {
            let e = parse_tf(text).unwrap_err();
            assert_eq!(e.position, pos, "{text}: {e}");
            assert!(e.message.contains(msg), "{text}: {}", e.message);
        }
    }
}
