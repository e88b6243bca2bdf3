//! The FMU host: the testbench binary in its hidden `fmu-host CONFIG` mode, an FMU's
//! own process speaking the lock-step protocol on stdin and stdout as any controller
//! program does. The testbench starts one per case in flight (a
//! [`crate::control::external`] program), so an FMU that crashes, hangs or returns an error fails its case only: an
//! error is written to stderr, which the case's reason quotes, and the host exits.

use super::{FmuConfig, Stepper};
use crate::control::external::protocol::{self, Kind, HEADER};
use serde_json::json;
use std::io::{self, Read, Write};
use std::path::Path;
use std::sync::Arc;

/// The exit code of a host whose FMU returned an error (the code of a failed run: 3 is
/// the step check's).
pub const FMU_ERROR: i32 = 1;

/// The exit code of a host whose config file cannot be read (bad input).
pub const BAD_CONFIG: i32 = 2;

/// Reads one frame: its kind byte and body; `None` at the end of the input.
fn read_frame(input: &mut impl Read, body: &mut Vec<u8>) -> io::Result<Option<u8>> {
    let mut header = [0u8; HEADER];
    match input.read_exact(&mut header) {
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        r => r?,
    }
    let n = u32::from_le_bytes([header[0], header[1], header[2], header[3]]) as usize;
    if n > protocol::MAX_BODY {
        return Err(io::Error::other(format!("a frame of {n} bytes")));
    }
    body.resize(n, 0);
    input.read_exact(body)?;
    Ok(Some(header[4]))
}

/// Serves the testbench for the FMU of the config file at `config` until its input
/// ends; the exit code.
pub fn serve(config: &Path) -> i32 {
    let read = std::fs::read(config).map_err(|e| e.to_string());
    let parsed = read.and_then(|t| serde_json::from_slice(&t).map_err(|e| e.to_string()));
    let config = match parsed {
        Ok(c) => c,
        Err(why) => {
            eprintln!("{}: {why}", config.display());
            return BAD_CONFIG;
        }
    };
    match run(config) {
        Ok(()) => 0,
        Err(why) => {
            eprintln!("{why}");
            FMU_ERROR
        }
    }
}

fn run(config: FmuConfig) -> Result<(), io::Error> {
    let fail = io::Error::other;
    let mut stepper = Stepper::new(Arc::new(config)).map_err(|e| fail(e.to_string()))?;
    let (mut input, mut output) = (io::stdin().lock(), io::stdout().lock());
    let (mut body, mut out, mut values) = (Vec::new(), Vec::new(), Vec::new());
    let io_error = |e: io::Error| fail(format!("the testbench's pipe: {e}"));
    while let Some(kind) = read_frame(&mut input, &mut body).map_err(io_error)? {
        out.clear();
        match kind {
            b'H' => {
                let reply =
                    json!({"protocol": protocol::VERSION, "signals": stepper.signal_names()});
                protocol::frame(&mut out, Kind::HelloReply, reply.to_string().as_bytes());
            }
            b'R' => {
                let reset: serde_json::Value =
                    serde_json::from_slice(&body).map_err(|e| fail(format!("the reset: {e}")))?;
                let period = (reset.get("period").and_then(serde_json::Value::as_f64))
                    .ok_or_else(|| fail("the reset has no period".to_string()))?;
                let parameters: Vec<(String, f64)> = (reset.get("parameters"))
                    .and_then(serde_json::Value::as_object)
                    .into_iter()
                    .flatten()
                    .filter_map(|(name, v)| Some((name.clone(), v.as_f64()?)))
                    .collect();
                stepper
                    .reset(period, &parameters)
                    .map_err(|e| fail(format!("{e} at the case's start")))?;
                protocol::frame(&mut out, Kind::Ready, &[]);
            }
            b'O' => {
                values.clear();
                values.extend(
                    body.chunks_exact(8)
                        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))),
                );
                let t = stepper.time();
                let command =
                    (stepper.step(&values)).map_err(|e| fail(format!("{e} at t = {t} s")))?;
                protocol::frame_f64(&mut out, Kind::Command, command);
            }
            b'E' => continue,
            k => return Err(fail(format!("an unknown frame kind {k}"))),
        }
        output
            .write_all(&out)
            .and_then(|()| output.flush())
            .map_err(io_error)?;
    }
    Ok(())
}
