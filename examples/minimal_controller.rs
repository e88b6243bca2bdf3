//! The smallest controller that speaks the testbench's protocol (docs/controller.md), in
//! Rust with the standard library (and `libc` for `--poll`): it answers every observation
//! with the model's bias torques (gravity and Coriolis compensated, nothing else).
//! `benches/protocol.rs` times the protocol's round trip with it.
//!
//! `cargo build --release --example minimal_controller`, then in a scenario:
//! `controller: External(command: ["../target/release/examples/minimal_controller"])`.
//!
//! It blocks on its stdin between observations. With `--poll` it reads stdin without
//! blocking for up to [`SPIN`] before it sleeps in `poll`: a process woken from sleep costs
//! about 10 us on this machine, more than the rest of the round trip, but a program per
//! case spinning on a machine's few cores takes them from the testbench in a whole run
//! (docs/performance.md).

use std::io::{self, BufWriter, Read, Write};
use std::os::fd::{AsRawFd, RawFd};
use std::time::{Duration, Instant};

/// How long a read polls its pipe before it sleeps.
const SPIN: Duration = Duration::from_micros(200);

/// Stdin, read without blocking: polled for [`SPIN`], then waited for in `poll`.
struct SpinningStdin {
    fd: RawFd,
}

impl SpinningStdin {
    fn new() -> Self {
        let fd = io::stdin().as_raw_fd();
        // SAFETY: fcntl on a valid descriptor with integer arguments.
        unsafe {
            let flags = libc::fcntl(fd, libc::F_GETFL);
            libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK);
        }
        Self { fd }
    }
}

impl Read for SpinningStdin {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let spin_until = Instant::now() + SPIN;
        loop {
            // SAFETY: reads at most buf.len() bytes into buf.
            let n = unsafe { libc::read(self.fd, buf.as_mut_ptr().cast(), buf.len()) };
            if n >= 0 {
                return Ok(n as usize);
            }
            let e = io::Error::last_os_error();
            match e.kind() {
                io::ErrorKind::WouldBlock if Instant::now() < spin_until => std::hint::spin_loop(),
                io::ErrorKind::WouldBlock => {
                    let mut p = libc::pollfd {
                        fd: self.fd,
                        events: libc::POLLIN,
                        revents: 0,
                    };
                    // SAFETY: one valid pollfd.
                    unsafe { libc::poll(&mut p, 1, -1) };
                }
                io::ErrorKind::Interrupted => {}
                _ => return Err(e),
            }
        }
    }
}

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
    if std::env::args().any(|a| a == "--poll") {
        serve(io::BufReader::new(SpinningStdin::new()))
    } else {
        serve(io::stdin().lock())
    }
}

/// Answers the testbench on `input` until it closes it.
fn serve(mut input: impl Read) -> io::Result<()> {
    let mut output = BufWriter::new(io::stdout().lock());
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
