//! The smallest controller that speaks the testbench's protocol (docs/controller.md), in
//! Rust with the standard library only: it answers every observation with the model's
//! bias torques (gravity and Coriolis compensated, nothing else). `benches/protocol.rs`
//! times the protocol's round trip with it.
//!
//! `cargo build --release --example minimal_controller`, then in a scenario:
//! `controller: External(command: ["../target/release/examples/minimal_controller"])`.

use std::io::{self, BufWriter, Read, Write};

fn read_frame(input: &mut impl Read, body: &mut Vec<u8>) -> io::Result<Option<u8>> {
    let mut header = [0u8; 5];
    match input.read_exact(&mut header) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    let n = u32::from_le_bytes([header[0], header[1], header[2], header[3]]) as usize;
    body.resize(n, 0);
    input.read_exact(body)?;
    Ok(Some(header[4]))
}

fn write_frame(out: &mut impl Write, kind: u8, body: &[u8]) -> io::Result<()> {
    out.write_all(&(body.len() as u32).to_le_bytes())?;
    out.write_all(&[kind])?;
    out.write_all(body)?;
    out.flush()
}

/// The number of joints, from the hello's `"dof": n`.
fn dof(hello: &[u8]) -> Option<usize> {
    let text = std::str::from_utf8(hello).ok()?;
    let at = text.find("\"dof\":")? + 6;
    let digits: String = text[at..]
        .trim_start()
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

fn main() -> io::Result<()> {
    let (mut input, mut output) = (io::stdin().lock(), BufWriter::new(io::stdout().lock()));
    let mut body = Vec::new();
    if read_frame(&mut input, &mut body)? != Some(b'H') {
        return Err(io::Error::other("expected the testbench's hello"));
    }
    let n = dof(&body).ok_or_else(|| io::Error::other("no dof in the hello"))?;
    write_frame(&mut output, b'h', br#"{"protocol": 1}"#)?;
    // the bias torques are the observation's last n doubles
    let mut command = Vec::with_capacity(8 * n);
    while let Some(kind) = read_frame(&mut input, &mut body)? {
        match kind {
            b'R' => write_frame(&mut output, b'r', b"")?,
            b'O' => {
                command.clear();
                command.extend_from_slice(&body[body.len() - 8 * n..]);
                write_frame(&mut output, b'C', &command)?;
            }
            b'E' => {}
            other => return Err(io::Error::other(format!("unexpected frame {other}"))),
        }
    }
    Ok(())
}
