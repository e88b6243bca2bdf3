//! What is kept of a controller program's stderr for a case's log: all of it up to
//! twice [`KEPT`], else its first and its last [`KEPT`] bytes with a line saying how much
//! was dropped between them, so a debug print left in a controller cannot fill a disk.

use std::collections::VecDeque;

/// Bytes kept of the start of a case's stderr, and as many of its end.
pub const KEPT: usize = 1 << 20;

/// A case's stderr, capped.
#[derive(Debug, Default)]
pub struct CappedLog {
    head: Vec<u8>,
    tail: VecDeque<u8>,
    dropped: u64,
}

impl CappedLog {
    /// Appends `bytes`.
    pub fn push(&mut self, mut bytes: &[u8]) {
        if self.head.len() < KEPT {
            let n = bytes.len().min(KEPT - self.head.len());
            self.head.extend_from_slice(&bytes[..n]);
            bytes = &bytes[n..];
        }
        if bytes.len() >= KEPT {
            // the tail is the last KEPT bytes of these
            self.dropped += (self.tail.len() + bytes.len() - KEPT) as u64;
            self.tail.clear();
            self.tail.extend(&bytes[bytes.len() - KEPT..]);
            return;
        }
        let over = (self.tail.len() + bytes.len()).saturating_sub(KEPT);
        self.tail.drain(..over);
        self.dropped += over as u64;
        self.tail.extend(bytes);
    }

    /// Everything since the last take, as text, with the line on what was dropped.
    pub fn take(&mut self) -> String {
        let mut out = String::from_utf8_lossy(&self.head).into_owned();
        if self.dropped > 0 {
            out += &format!(
                "\n[testbench: {} bytes of stderr dropped here; a case's log keeps the first and the last {} MiB]\n",
                self.dropped,
                KEPT >> 20
            );
        }
        let (a, b) = self.tail.as_slices();
        out += &String::from_utf8_lossy(&[a, b].concat());
        *self = Self::default();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_log_is_kept_whole() {
        let mut log = CappedLog::default();
        log.push(b"one\n");
        log.push(b"two\n");
        assert_eq!(log.take(), "one\ntwo\n");
        assert_eq!(log.take(), "");
    }

    #[test]
    fn a_long_log_keeps_its_first_and_last_mebibyte_and_counts_the_rest() {
        // 64 KiB per write, 100 writes: 6.25 MiB, each write a line of its own number
        let mut log = CappedLog::default();
        let line = |i: usize| {
            let mut l = format!("{i:05} ").into_bytes();
            l.resize(65_535, b'x');
            l.push(b'\n');
            l
        };
        let written: Vec<u8> = (0..100).flat_map(line).collect();
        for i in 0..100 {
            log.push(&line(i));
        }
        let kept = log.take();
        let dropped = written.len() - 2 * KEPT;
        assert!(kept.starts_with(std::str::from_utf8(&written[..KEPT]).unwrap()));
        assert!(kept.ends_with(std::str::from_utf8(&written[written.len() - KEPT..]).unwrap()));
        assert!(kept.contains(&format!(
            "[testbench: {dropped} bytes of stderr dropped here"
        )));
        assert!(kept.len() < 2 * KEPT + 200);
        // one write larger than the whole cap
        log.push(&written);
        let again = log.take();
        assert_eq!(again, kept);
    }
}
