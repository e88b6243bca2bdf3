//! Bare numbers in parameter fields: `stiffness: 1e5` read as `stiffness: Fixed(1e5)`.
//!
//! RON reads a parameter as an enum, and a number where a variant name belongs is a syntax
//! error to it. The loader answers such an error by writing `Fixed(` and `)` around the
//! number and parsing again; [`Rewritten`] keeps the insertions so that every later error
//! is reported at its line and column in the file as the user wrote it.

/// Scenario text with some words written in: `Fixed(...)` around bare numbers, and the
/// variant name `TargetDynamics` before a `controller`'s unnamed `(...)`.
#[derive(Clone, Debug)]
pub struct Rewritten {
    /// The text parsed.
    pub text: String,
    /// The insertions, sorted by where they are in the original text.
    edits: Vec<Edit>,
}

/// Text written around `len` bytes at `origin` of the original text: `open` bytes before
/// them and `close` after.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Edit {
    origin: usize,
    open: usize,
    len: usize,
    close: usize,
}

const OPEN: &str = "Fixed(";
const CLOSE: &str = ")";

/// The variant name of the paper's controller, the default of a `controller: (...)`.
pub const DEFAULT_CONTROLLER: &str = "TargetDynamics";

impl Rewritten {
    /// The text as written, nothing inserted.
    pub fn new(text: &str) -> Self {
        Self {
            text: text.to_string(),
            edits: Vec::new(),
        }
    }

    /// Writes `Fixed(` and `)` around the token `number` found at 1-based `(line, col)` of
    /// the rewritten text. `None` when the text there is not that token.
    pub fn wrap(&self, at: (usize, usize), number: &str) -> Option<Self> {
        let start = offset(&self.text, at)?;
        if !self.text[start..].starts_with(number) {
            return None;
        }
        Some(self.insert(start, OPEN, number.len(), CLOSE))
    }

    /// Writes the variant name `name` before the `(` at 1-based `(line, col)` of the
    /// rewritten text. `None` when the text there is not a `(`.
    pub fn name_variant(&self, at: (usize, usize), name: &str) -> Option<Self> {
        let start = offset(&self.text, at)?;
        if !self.text[start..].starts_with('(') {
            return None;
        }
        Some(self.insert(start, name, 0, ""))
    }

    /// `open` before the `len` bytes at `start` of the rewritten text, `close` after.
    fn insert(&self, start: usize, open: &str, len: usize, close: &str) -> Self {
        let end = start + len;
        let mut text = String::with_capacity(self.text.len() + open.len() + close.len());
        text.push_str(&self.text[..start]);
        text.push_str(open);
        text.push_str(&self.text[start..end]);
        text.push_str(close);
        text.push_str(&self.text[end..]);
        let mut edits = self.edits.clone();
        edits.push(Edit {
            origin: self.original_offset(start),
            open: open.len(),
            len,
            close: close.len(),
        });
        edits.sort_unstable();
        Self { text, edits }
    }

    /// The 1-based `(line, col)` in the original text `original` of a position in the
    /// rewritten text; a position in or just after an insertion maps to where it was made
    /// (`Fixed(x)` to the number `x`).
    pub fn original_position(&self, original: &str, at: (usize, usize)) -> (usize, usize) {
        offset(&self.text, at)
            .map(|m| position(original, self.original_offset(m)))
            .unwrap_or(at)
    }

    fn original_offset(&self, rewritten: usize) -> usize {
        let mut shift = 0;
        for e in &self.edits {
            let start = e.origin + shift;
            if rewritten < start {
                break;
            }
            if rewritten <= start + e.open + e.len + e.close {
                return e.origin;
            }
            shift += e.open + e.close;
        }
        rewritten - shift
    }
}

/// The token RON rejected as a variant name, when it reads as a number.
pub fn number_token(found: &str) -> Option<&str> {
    let t = found.trim();
    (!t.is_empty() && t.parse::<f64>().is_ok()).then_some(t)
}

/// The byte offset of 1-based `(line, col)`, col counted in characters as RON does.
fn offset(text: &str, (line, col): (usize, usize)) -> Option<usize> {
    let line_start = if line <= 1 {
        0
    } else {
        text.match_indices('\n').nth(line - 2)?.0 + 1
    };
    let rest = &text[line_start..];
    let within = rest
        .char_indices()
        .map(|(i, _)| i)
        .chain(std::iter::once(rest.len()))
        .nth(col.saturating_sub(1))?;
    Some(line_start + within)
}

/// The 1-based `(line, col)` of byte offset `at`.
pub fn position(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_after_a_wrapped_number_map_back_to_the_original() {
        let original = "S(\n  a: 1e5, b: x,\n  c: 2.5, d: y)";
        let r = Rewritten::new(original).wrap((2, 6), "1e5").unwrap();
        assert_eq!(r.text, "S(\n  a: Fixed(1e5), b: x,\n  c: 2.5, d: y)");
        let r = r.wrap((3, 6), "2.5").unwrap();
        assert_eq!(r.text, "S(\n  a: Fixed(1e5), b: x,\n  c: Fixed(2.5), d: y)");
        // `x` is at 2:14 as written, 2:21 rewritten; `y` at 3:14 and 3:21.
        assert_eq!(r.original_position(original, (2, 21)), (2, 14));
        assert_eq!(r.original_position(original, (3, 21)), (3, 14));
        // In or just after `Fixed(1e5)` maps to the number.
        for col in [6, 8, 12, 15, 16] {
            assert_eq!(r.original_position(original, (2, col)), (2, 6));
        }
        assert_eq!(r.original_position(original, (2, 18)), (2, 11));
        assert_eq!(r.original_position(original, (1, 2)), (1, 2));
    }

    #[test]
    fn a_named_variant_maps_back_to_its_parenthesis() {
        let original = "S(\n  controller: (kp: x),\n  b: 1e5)";
        let r = Rewritten::new(original)
            .name_variant((2, 15), DEFAULT_CONTROLLER)
            .unwrap();
        assert_eq!(
            r.text,
            "S(\n  controller: TargetDynamics(kp: x),\n  b: 1e5)"
        );
        // `x` is at 2:20 as written, 2:34 rewritten
        assert_eq!(r.original_position(original, (2, 34)), (2, 20));
        assert_eq!(r.original_position(original, (2, 15)), (2, 15));
        let r = r.wrap((3, 6), "1e5").unwrap();
        assert_eq!(r.original_position(original, (3, 6)), (3, 6));
        assert_eq!(r.original_position(original, (2, 34)), (2, 20));
        assert!(Rewritten::new(original)
            .name_variant((2, 14), "T")
            .is_none());
    }

    #[test]
    fn only_the_token_at_the_position_is_wrapped() {
        let r = Rewritten::new("a: 1e5");
        assert!(r.wrap((1, 4), "2e5").is_none());
        assert!(r.wrap((9, 1), "1e5").is_none());
        assert_eq!(number_token("-0.1"), Some("-0.1"));
        assert_eq!(number_token("inf"), Some("inf"));
        assert_eq!(number_token("light"), None);
    }
}
