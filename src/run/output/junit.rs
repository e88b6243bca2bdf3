//! `junit.xml`: one test case per Monte-Carlo case, for CI dashboards.

use crate::io::{write_atomic_with, AtomicFile, WriteError};
use crate::run::judge::CaseResult;
use crate::run::plan::short;
use std::path::Path;

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `junit.xml` being written: its test cases go to a temporary body as the cases finish,
/// and [`Junit::commit`] writes the header, which counts them, the body and the end.
pub struct Junit {
    name: String,
    body: AtomicFile,
    tests: usize,
    failures: usize,
}

impl Junit {
    /// Starts the report of suite `name` at `path`.
    pub fn create(path: &Path, name: &str) -> Result<Self, WriteError> {
        Ok(Self {
            name: xml_escape(name),
            body: AtomicFile::create(&path.with_extension("xml.body"))?,
            tests: 0,
            failures: 0,
        })
    }

    /// The test case of `r`, the next in index order.
    pub fn add(&mut self, r: &CaseResult) -> Result<(), WriteError> {
        self.tests += 1;
        self.failures += usize::from(!r.passed());
        write_case(&mut self.body, &self.name, r).map_err(|e| WriteError::at(self.body.path(), e))
    }

    /// A failed test case `step_check` with `message`: the verdicts depend on the
    /// physics step.
    pub fn add_step_check(&mut self, message: &str) -> Result<(), WriteError> {
        use std::io::Write;
        self.tests += 1;
        self.failures += 1;
        let msg = xml_escape(message.trim());
        writeln!(
            self.body,
            "    <testcase classname=\"{}\" name=\"step_check\">\n      <failure message=\"{msg}\">{msg}</failure>\n    </testcase>",
            self.name
        )
        .map_err(|e| WriteError::at(self.body.path(), e))
    }

    /// Writes the report to `path`.
    pub fn commit(mut self, path: &Path) -> Result<(), WriteError> {
        let (name, tests, failed) = (&self.name, self.tests, self.failures);
        let mut body = self.body.reread()?;
        write_atomic_with(path, |out| {
            writeln!(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>")?;
            writeln!(out, "<testsuites tests=\"{tests}\" failures=\"{failed}\">")?;
            writeln!(
                out,
                "  <testsuite name=\"{name}\" tests=\"{tests}\" failures=\"{failed}\">"
            )?;
            std::io::copy(&mut body, out)?;
            out.write_all(b"  </testsuite>\n</testsuites>\n")
        })
    }
}

fn write_case(out: &mut dyn std::io::Write, name: &str, r: &CaseResult) -> std::io::Result<()> {
    let params: Vec<String> = (r.params.iter())
        .map(|(n, v)| format!("{}={}", n.name(), short(v)))
        .collect();
    write!(
        out,
        "    <testcase classname=\"{name}\" name=\"case_{:04} ({})\"",
        r.index,
        xml_escape(&params.join(", "))
    )?;
    if r.passed() {
        writeln!(out, "/>")
    } else {
        let msg = xml_escape(&r.reasons());
        writeln!(
            out,
            ">\n      <failure message=\"{msg}\">{msg}</failure>\n    </testcase>"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_in_names_and_reasons_is_escaped() {
        assert_eq!(xml_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("junit.xml");
        Junit::create(&path, "x&y").unwrap().commit(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("<testsuite name=\"x&amp;y\" tests=\"0\" failures=\"0\">"));
        assert!(text.ends_with("</testsuites>\n"));
        // the body was a temporary file: only the report is left
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
