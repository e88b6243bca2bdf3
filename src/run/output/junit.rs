//! `junit.xml`: one test case per Monte-Carlo case, for CI dashboards.

use crate::run::metrics::short;
use crate::run::params::CaseParams;
use crate::run::result::CaseResult;

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes the report of suite `name`.
pub fn write_junit(
    out: &mut dyn std::io::Write,
    name: &str,
    results: &[CaseResult],
) -> std::io::Result<()> {
    let failed = results.iter().filter(|r| !r.passed()).count();
    let name = xml_escape(name);
    writeln!(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>")?;
    writeln!(
        out,
        "<testsuites tests=\"{}\" failures=\"{failed}\">",
        results.len()
    )?;
    writeln!(
        out,
        "  <testsuite name=\"{name}\" tests=\"{}\" failures=\"{failed}\">",
        results.len()
    )?;
    for r in results {
        let params: Vec<String> = CaseParams::NAMES
            .iter()
            .zip(r.params.values())
            .map(|(n, v)| format!("{n}={}", short(v)))
            .collect();
        write!(
            out,
            "    <testcase classname=\"{name}\" name=\"case_{:04} ({})\"",
            r.index,
            xml_escape(&params.join(", "))
        )?;
        if r.passed() {
            writeln!(out, "/>")?;
        } else {
            let msg = xml_escape(&r.reasons());
            writeln!(
                out,
                ">\n      <failure message=\"{msg}\">{msg}</failure>\n    </testcase>"
            )?;
        }
    }
    out.write_all(b"  </testsuite>\n</testsuites>\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_in_names_and_reasons_is_escaped() {
        assert_eq!(xml_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        let mut out = Vec::new();
        write_junit(&mut out, "x&y", &[]).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("<testsuite name=\"x&amp;y\" tests=\"0\" failures=\"0\">"));
        assert!(text.ends_with("</testsuites>\n"));
    }
}
