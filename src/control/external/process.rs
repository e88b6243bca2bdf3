//! A controller's program: started in a process group of its own (a Ctrl-C at the
//! terminal reaches the testbench, which stops the run, not the controller), killed if
//! the testbench dies, spoken to over its stdin and stdout with a deadline on every
//! exchange, its stderr collected for the case's log.

use super::protocol::{self, Kind, HEADER};
use crate::control::ControllerFault;
use std::io::{self, Read, Write};
use std::os::fd::{AsRawFd, RawFd};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// How long a program that closed its output is given to exit before it is called hung.
const EXIT_GRACE: Duration = Duration::from_secs(1);

/// What the stderr thread collected: the bytes, and whether the stream has ended.
type Collected = (Mutex<(Vec<u8>, bool)>, Condvar);

/// A running controller program.
pub struct Process {
    child: Child,
    stdin: Option<ChildStdin>,
    stdout: ChildStdout,
    /// Bytes read from stdout and not yet taken.
    input: Vec<u8>,
    stderr: Arc<Collected>,
}

impl Process {
    /// Starts `command` (program, then arguments) in `dir`.
    pub fn spawn(command: &[String], dir: &std::path::Path) -> Result<Self, ControllerFault> {
        let (program, args) = command
            .split_first()
            .ok_or_else(|| ControllerFault::Spawn("the command is empty".into()))?;
        let mut cmd = Command::new(program);
        cmd.args(args)
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                libc::setpgid(0, 0);
                #[cfg(target_os = "linux")]
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
        let mut child = cmd
            .spawn()
            .map_err(|e| ControllerFault::Spawn(format!("{program}: {e}")))?;
        let stdin = child.stdin.take().expect("piped");
        let stdout = child.stdout.take().expect("piped");
        let mut stderr = child.stderr.take().expect("piped");
        set_nonblocking(stdin.as_raw_fd());
        set_nonblocking(stdout.as_raw_fd());
        let collected: Arc<Collected> = Arc::default();
        let sink = Arc::clone(&collected);
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            loop {
                let n = stderr.read(&mut buf).unwrap_or(0);
                let (lock, ended) = &*sink;
                let mut c = lock.lock().unwrap_or_else(|p| p.into_inner());
                if n == 0 {
                    c.1 = true;
                    ended.notify_all();
                    return;
                }
                c.0.extend_from_slice(&buf[..n]);
            }
        });
        Ok(Self {
            child,
            stdin: Some(stdin),
            stdout,
            input: Vec::new(),
            stderr: collected,
        })
    }

    /// Writes `bytes` to the program's stdin by `deadline` (`limit` s from the start).
    pub fn send(
        &mut self,
        bytes: &[u8],
        deadline: Instant,
        limit: f64,
    ) -> Result<(), ControllerFault> {
        let Some(stdin) = self.stdin.as_mut() else {
            return Err(ControllerFault::Exited("its input is closed".into()));
        };
        let mut done = 0;
        while done < bytes.len() {
            match stdin.write(&bytes[done..]) {
                Ok(n) => done += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    if !ready(stdin.as_raw_fd(), libc::POLLOUT, deadline) {
                        return Err(ControllerFault::Hung {
                            waiting_for: "reading of its input".into(),
                            limit,
                        });
                    }
                }
                Err(_) => return Err(ControllerFault::Exited(self.how_it_ended())),
            }
        }
        Ok(())
    }

    /// Fails when the program has written anything that was not asked for, or has exited.
    pub fn check_quiet(&mut self) -> Result<(), ControllerFault> {
        if !self.input.is_empty() {
            return Err(ControllerFault::OutOfTurn);
        }
        if ready(self.stdout.as_raw_fd(), libc::POLLIN, Instant::now()) {
            let mut buf = [0u8; 1];
            return match self.stdout.read(&mut buf) {
                Ok(0) | Err(_) => Err(ControllerFault::Exited(self.how_it_ended())),
                Ok(_) => Err(ControllerFault::OutOfTurn),
            };
        }
        Ok(())
    }

    /// The body of the next frame, which must be of `kind`, by `deadline`; nothing may
    /// follow it.
    pub fn receive(
        &mut self,
        kind: Kind,
        deadline: Instant,
        limit: f64,
    ) -> Result<Vec<u8>, ControllerFault> {
        let mut body = Vec::new();
        self.receive_into(kind, deadline, limit, &mut body)?;
        Ok(body)
    }

    /// [`Self::receive`] into `body`.
    pub fn receive_into(
        &mut self,
        kind: Kind,
        deadline: Instant,
        limit: f64,
        body: &mut Vec<u8>,
    ) -> Result<(), ControllerFault> {
        let hung = || ControllerFault::Hung {
            waiting_for: kind.name().into(),
            limit,
        };
        self.fill(HEADER, deadline)
            .map_err(|e| e.unwrap_or_else(hung))?;
        let head: [u8; HEADER] = self.input[..HEADER].try_into().expect("a header");
        let n = protocol::header(head, kind)?;
        self.fill(HEADER + n, deadline)
            .map_err(|e| e.unwrap_or_else(hung))?;
        body.clear();
        body.extend_from_slice(&self.input[HEADER..HEADER + n]);
        let rest = self.input.len() - HEADER - n;
        self.input.drain(..HEADER + n);
        if rest > 0 {
            return Err(ControllerFault::OutOfTurn);
        }
        Ok(())
    }

    /// Reads until `need` bytes are buffered: `Err(None)` when the deadline passes first.
    /// It first polls the pipe for [`SPIN`] without sleeping (a quick answer then costs no
    /// wake-up of this thread), then sleeps in `poll` until the deadline.
    fn fill(&mut self, need: usize, deadline: Instant) -> Result<(), Option<ControllerFault>> {
        let mut buf = [0u8; 8192];
        let spin_until = Instant::now() + SPIN;
        while self.input.len() < need {
            match self.stdout.read(&mut buf) {
                Ok(0) => return Err(Some(ControllerFault::Exited(self.how_it_ended()))),
                Ok(n) => self.input.extend_from_slice(&buf[..n]),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    if Instant::now() < spin_until {
                        std::thread::yield_now();
                    } else if !ready(self.stdout.as_raw_fd(), libc::POLLIN, deadline) {
                        return Err(None);
                    }
                }
                Err(e) => return Err(Some(ControllerFault::Exited(e.to_string()))),
            }
        }
        Ok(())
    }

    /// How the program ended, once its output closed: its exit status and the last line
    /// of its stderr.
    fn how_it_ended(&mut self) -> String {
        let until = Instant::now() + EXIT_GRACE;
        let status = loop {
            match self.child.try_wait() {
                Ok(Some(status)) => break Some(status),
                Ok(None) if Instant::now() < until => std::thread::yield_now(),
                _ => break None,
            }
        };
        let how = match status {
            Some(s) => match (s.code(), s.signal()) {
                (Some(code), _) => format!("exit code {code}"),
                (None, Some(sig)) => format!("killed by signal {sig}"),
                _ => s.to_string(),
            },
            None => "it closed its output".to_string(),
        };
        let log = self.stderr_by(until);
        match log.lines().rev().find(|l| !l.trim().is_empty()) {
            Some(last) => format!("{how}; its stderr ends: {}", last.trim()),
            None => how,
        }
    }

    /// What the program has written to stderr since the last call, waiting until
    /// `until` for the stream to end when the program has exited.
    fn stderr_by(&self, until: Instant) -> String {
        let (lock, ended) = &*self.stderr;
        let mut c = lock.lock().unwrap_or_else(|p| p.into_inner());
        while !c.1 {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            c = ended
                .wait_timeout(c, left)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
        String::from_utf8_lossy(&std::mem::take(&mut c.0)).into_owned()
    }

    /// What the program has written to stderr since the last call.
    pub fn take_stderr(&self) -> String {
        let (lock, _) = &*self.stderr;
        let mut c = lock.lock().unwrap_or_else(|p| p.into_inner());
        String::from_utf8_lossy(&std::mem::take(&mut c.0)).into_owned()
    }
}

impl Drop for Process {
    /// Closes the program's input (its signal to exit), then kills it if it is still
    /// running after [`EXIT_GRACE`].
    fn drop(&mut self) {
        self.stdin = None;
        let until = Instant::now() + EXIT_GRACE;
        loop {
            match self.child.try_wait() {
                Ok(Some(_)) | Err(_) => return,
                Ok(None) if Instant::now() < until => std::thread::yield_now(),
                Ok(None) => break,
            }
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// How long [`Process::fill`] waits for an answer without sleeping.
const SPIN: Duration = Duration::from_micros(50);

/// Whether `fd` is ready for `events` (or has hung up) by `deadline`.
fn ready(fd: RawFd, events: i16, deadline: Instant) -> bool {
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        // round up, so that a deadline a fraction of a millisecond away is still waited for
        let ms = i32::try_from(left.as_micros().div_ceil(1000)).unwrap_or(i32::MAX);
        let mut p = libc::pollfd {
            fd,
            events,
            revents: 0,
        };
        // SAFETY: one valid pollfd.
        let r = unsafe { libc::poll(&mut p, 1, ms) };
        if r > 0 {
            return true;
        }
        if r == 0 && left.is_zero() {
            return false;
        }
        if r < 0 && io::Error::last_os_error().kind() != io::ErrorKind::Interrupted {
            return false;
        }
    }
}

fn set_nonblocking(fd: RawFd) {
    // SAFETY: fcntl on a descriptor this process owns.
    unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFL);
        libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK);
    }
}
