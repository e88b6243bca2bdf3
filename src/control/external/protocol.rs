//! The lock-step protocol's framing (docs/controller.md, byte by byte). Every message is
//! a frame: a 4-byte little-endian length `n`, a 1-byte kind, then `n` bytes of body.
//! The rare messages (hello, reset, end) carry JSON; the per-period ones (observation,
//! command) carry little-endian IEEE 754 doubles, so a step costs no parsing.

use crate::control::ControllerFault;

/// The protocol version the testbench speaks on a task without a path along the surface.
pub const VERSION: u64 = 1;

/// The version it speaks on a task with a path (`task.motion`): version 1 and the
/// observation's `path` field, last.
pub const VERSION_PATH: u64 = 2;

/// Bytes before a frame's body: its length and kind.
pub const HEADER: usize = 5;

/// The longest body the testbench accepts, bytes.
pub const MAX_BODY: usize = 1 << 24;

/// The kinds of frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Testbench to controller, JSON: the protocol version, the arm and the rates.
    Hello,
    /// Controller to testbench, JSON: its protocol version and its extra signals' names.
    HelloReply,
    /// Testbench to controller, JSON: a case starts.
    Reset,
    /// Controller to testbench, empty: ready for the case.
    Ready,
    /// Testbench to controller, doubles: one control instant.
    Observation,
    /// Controller to testbench, doubles: the command, then the extra signals.
    Command,
    /// Testbench to controller, JSON: how the case ended. No answer.
    End,
}

impl Kind {
    /// The kind's byte.
    pub fn byte(self) -> u8 {
        match self {
            Self::Hello => b'H',
            Self::HelloReply => b'h',
            Self::Reset => b'R',
            Self::Ready => b'r',
            Self::Observation => b'O',
            Self::Command => b'C',
            Self::End => b'E',
        }
    }

    /// The name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hello => "hello",
            Self::HelloReply => "hello reply",
            Self::Reset => "reset",
            Self::Ready => "ready",
            Self::Observation => "observation",
            Self::Command => "command",
            Self::End => "end",
        }
    }
}

/// Appends a frame of `kind` with `body` to `out`.
pub fn frame(out: &mut Vec<u8>, kind: Kind, body: &[u8]) {
    out.extend_from_slice(&(body.len() as u32).to_le_bytes());
    out.push(kind.byte());
    out.extend_from_slice(body);
}

/// Appends a frame of `kind` whose body is `values` as little-endian doubles.
pub fn frame_f64(out: &mut Vec<u8>, kind: Kind, values: &[f64]) {
    out.extend_from_slice(&((values.len() * 8) as u32).to_le_bytes());
    out.push(kind.byte());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// The body length a frame header announces, checked against the kind expected.
pub fn header(bytes: [u8; HEADER], expected: Kind) -> Result<usize, ControllerFault> {
    let n = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as usize;
    if bytes
        .iter()
        .all(|b| b.is_ascii_graphic() || b.is_ascii_whitespace())
    {
        return Err(ControllerFault::Protocol(format!(
            "expected a {} frame, got text starting {:?}: stdout carries the protocol, print to stderr",
            expected.name(),
            String::from_utf8_lossy(&bytes)
        )));
    }
    if bytes[4] != expected.byte() {
        return Err(ControllerFault::Protocol(format!(
            "expected a {} frame (kind {:?}), got kind byte {:#04x}",
            expected.name(),
            expected.byte() as char,
            bytes[4]
        )));
    }
    if n > MAX_BODY {
        return Err(ControllerFault::Protocol(format!(
            "a {} frame of {n} bytes (at most {MAX_BODY})",
            expected.name()
        )));
    }
    Ok(n)
}

/// A command body: `expected` doubles, each finite, written into `into`.
pub fn command(body: &[u8], into: &mut [f64]) -> Result<(), ControllerFault> {
    if !body.len().is_multiple_of(8) || body.len() / 8 != into.len() {
        return Err(ControllerFault::WrongSize {
            expected: into.len(),
            got: body.len() / 8,
        });
    }
    for (i, (chunk, v)) in body.chunks_exact(8).zip(into.iter_mut()).enumerate() {
        let x = f64::from_le_bytes(chunk.try_into().expect("8 bytes"));
        if !x.is_finite() {
            return Err(ControllerFault::NonFinite { index: i, value: x });
        }
        *v = x;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_is_its_length_its_kind_and_its_body() {
        let mut out = Vec::new();
        frame_f64(&mut out, Kind::Command, &[1.5, -2.0]);
        assert_eq!(&out[..5], &[16, 0, 0, 0, b'C']);
        assert_eq!(&out[5..13], &1.5f64.to_le_bytes());
        assert_eq!(header(out[..5].try_into().unwrap(), Kind::Command), Ok(16));
        let mut values = [0.0; 2];
        command(&out[5..], &mut values).unwrap();
        assert_eq!(values, [1.5, -2.0]);
    }

    #[test]
    fn wrong_kinds_sizes_and_values_are_faults() {
        let mut out = Vec::new();
        frame(&mut out, Kind::Ready, b"");
        assert!(matches!(
            header(out[..5].try_into().unwrap(), Kind::Command),
            Err(ControllerFault::Protocol(_))
        ));
        let mut three = [0.0; 3];
        let body: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(
            command(&body, &mut three),
            Err(ControllerFault::WrongSize {
                expected: 3,
                got: 2
            })
        );
        let mut two = [0.0; 2];
        let body: Vec<u8> = [1.0f64, f64::INFINITY]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        assert!(matches!(
            command(&body, &mut two),
            Err(ControllerFault::NonFinite { index: 1, .. })
        ));
    }
}
