//! A shard's `shard.ron` read without holding it: its fields but the results first, then
//! the results one at a time, so that `testbench merge` of a million cases holds one
//! case per shard.

use super::shard::{MergeError, Partial};
use crate::run::result::CaseResult;
use std::io::{BufRead, BufReader, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// RON text read up to a byte at depth 0 outside strings.
struct Scanner<R> {
    reader: R,
    /// Bytes consumed so far.
    offset: u64,
}

impl<R: BufRead> Scanner<R> {
    /// Reads up to (not including) the first byte of `stops` outside strings and
    /// brackets, and returns that byte (`None` at the end of the file). The text read goes
    /// to `keep` when there is one.
    fn until(
        &mut self,
        stops: &[u8],
        mut keep: Option<&mut Vec<u8>>,
    ) -> std::io::Result<Option<u8>> {
        let (mut depth, mut in_string, mut escaped) = (0usize, false, false);
        let mut byte = [0u8];
        loop {
            if self.reader.read(&mut byte)? == 0 {
                return Ok(None);
            }
            self.offset += 1;
            let b = byte[0];
            if !in_string && depth == 0 && stops.contains(&b) {
                return Ok(Some(b));
            }
            if let Some(k) = keep.as_deref_mut() {
                k.push(b);
            }
            match (in_string, escaped, b) {
                (true, true, _) => escaped = false,
                (true, false, b'\\') => escaped = true,
                (true, false, b'"') => in_string = false,
                (true, false, _) => {}
                (false, _, b'"') => in_string = true,
                (false, _, b'(' | b'[' | b'{') => depth += 1,
                (false, _, b')' | b']' | b'}') => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
}

fn corrupt(path: &Path, what: &str) -> MergeError {
    MergeError::Read {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, what.to_string()),
    }
}

fn read_error(path: &Path) -> impl Fn(std::io::Error) -> MergeError + '_ {
    move |source| MergeError::Read {
        path: path.to_path_buf(),
        source,
    }
}

/// The fields of the partial result in `path`, its results empty, and where in the file
/// the list of results starts.
pub(super) fn header(path: &Path) -> Result<(Partial, u64), MergeError> {
    let file = std::fs::File::open(path).map_err(read_error(path))?;
    let mut s = Scanner {
        reader: BufReader::new(file),
        offset: 0,
    };
    let io = read_error(path);
    if s.until(b"(", None).map_err(&io)? != Some(b'(') {
        return Err(corrupt(path, "not a partial result"));
    }
    let mut fields = Vec::new();
    let mut results_at = None;
    loop {
        let mut name = Vec::new();
        match s.until(b":)", Some(&mut name)).map_err(&io)? {
            Some(b':') => {}
            Some(_) => break,
            None => return Err(corrupt(path, "ends inside the partial result")),
        }
        let name = String::from_utf8_lossy(&name).trim().to_string();
        let value_at = s.offset;
        let mut value = Vec::new();
        let keep = (name != "results").then_some(&mut value);
        let end = s.until(b",)", keep).map_err(&io)?;
        if name == "results" {
            results_at = Some(value_at);
        } else {
            fields.push(format!("{name}:{}", String::from_utf8_lossy(&value)));
        }
        match end {
            Some(b',') => continue,
            Some(_) => break,
            None => return Err(corrupt(path, "ends inside the partial result")),
        }
    }
    let text = format!("({},results:[])", fields.join(","));
    let partial: Partial = ron::from_str(&text).map_err(|source| MergeError::Parse {
        path: path.to_path_buf(),
        source: Box::new(source),
    })?;
    let at = results_at.ok_or_else(|| corrupt(path, "no results"))?;
    Ok((partial, at))
}

/// The results of the partial result in `path`, one at a time, from `at` (as [`header`]
/// found it).
pub(super) struct Results {
    scanner: Scanner<BufReader<std::fs::File>>,
    path: PathBuf,
    done: bool,
}

impl Results {
    /// Opens the list of results at byte `at` of `path`.
    pub(super) fn open(path: &Path, at: u64) -> Result<Self, MergeError> {
        let io = read_error(path);
        let mut file = std::fs::File::open(path).map_err(&io)?;
        file.seek(SeekFrom::Start(at)).map_err(&io)?;
        let mut scanner = Scanner {
            reader: BufReader::new(file),
            offset: at,
        };
        if scanner.until(b"[", None).map_err(&io)? != Some(b'[') {
            return Err(corrupt(path, "results is not a list"));
        }
        Ok(Self {
            scanner,
            path: path.to_path_buf(),
            done: false,
        })
    }
}

impl Iterator for Results {
    type Item = Result<CaseResult, MergeError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let mut text = Vec::new();
        let end = match self.scanner.until(b",]", Some(&mut text)) {
            Ok(end) => end,
            Err(e) => return Some(Err(read_error(&self.path)(e))),
        };
        if end != Some(b',') {
            self.done = true;
        }
        if end.is_none() {
            return Some(Err(corrupt(&self.path, "ends inside its results")));
        }
        let text = String::from_utf8_lossy(&text);
        if text.trim().is_empty() {
            return None;
        }
        Some(ron::from_str(&text).map_err(|source| MergeError::Parse {
            path: self.path.clone(),
            source: Box::new(source),
        }))
    }
}
