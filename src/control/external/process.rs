//! A controller's program: started in a process group of its own (a Ctrl-C at the
//! terminal reaches the testbench, which stops the run, not the controller), spoken to
//! over its stdin and stdout with a deadline on every exchange, its stderr collected
//! (capped) for the case's log. Its exit is seen through the process itself, not only
//! through its output closing (a child it forked may hold that open), and the whole
//! group ends with it: killed, then the program reaped, when it is dropped; killed
//! if the testbench dies or quits on a second Ctrl-C ([`end_all_groups`]).

use super::log::CappedLog;
use super::protocol::{self, Kind, HEADER};
use crate::control::ControllerFault;
use std::io::{self, Read, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// How long a program that closed its output is given to exit before it is called hung.
const EXIT_GRACE: Duration = Duration::from_secs(1);

/// What the stderr thread collected: the log, and whether the stream has ended.
type Collected = (Mutex<(CappedLog, bool)>, Condvar);

/// The process groups of the programs running now.
static GROUPS: Mutex<Vec<libc::pid_t>> = Mutex::new(Vec::new());

/// Kills every program's process group: for a testbench that quits at once (a second
/// Ctrl-C), which leaves no time to end them one by one.
pub fn end_all_groups() {
    let groups = GROUPS.lock().unwrap_or_else(|p| p.into_inner());
    for &pgid in groups.iter() {
        // SAFETY: a signal to a process group this process started.
        unsafe { libc::killpg(pgid, libc::SIGKILL) };
    }
}

/// A running controller program.
pub struct Process {
    /// Its process id, which is also its group's.
    pid: libc::pid_t,
    /// Readable once the program has exited (a pidfd), where the kernel gives one.
    exit: Option<OwnedFd>,
    /// Its exit status once its group was ended and it was reaped (`None` inside when it
    /// was killed still running).
    ended: Option<Option<std::process::ExitStatus>>,
    stdin: Option<ChildStdin>,
    stdout: ChildStdout,
    /// Bytes read from stdout and not yet taken.
    input: Vec<u8>,
    stderr: Arc<Collected>,
    /// Stderr already read to say how the program ended, kept for its log.
    read: String,
}

/// The time a program is allowed for an exchange, and the scenario's field that sets it.
#[derive(Clone, Copy, Debug)]
pub struct Allowed {
    /// Seconds.
    pub seconds: f64,
    /// `step_timeout` or `start_timeout`.
    pub setting: &'static str,
}

impl Allowed {
    /// The fault of a program that did not answer with `waiting_for` in time.
    fn hung(self, waiting_for: &str) -> ControllerFault {
        ControllerFault::Hung {
            waiting_for: waiting_for.into(),
            limit: self.seconds,
            setting: self.setting.into(),
        }
    }

    /// When the time runs out for an exchange starting now.
    pub fn deadline(self) -> Instant {
        Instant::now() + Duration::from_secs_f64(self.seconds)
    }
}

/// What a wait on the program's pipe ended with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Wait {
    /// The pipe is ready (or has hung up).
    Ready,
    /// The program has exited, and the pipe is not ready.
    Exited,
    /// The deadline passed.
    TimedOut,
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
        for var in ONE_THREAD {
            if std::env::var_os(var).is_none() {
                cmd.env(var, "1");
            }
        }
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            cmd.pre_exec(|| {
                libc::setpgid(0, 0);
                #[cfg(target_os = "linux")]
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
        let mut groups = GROUPS.lock().unwrap_or_else(|p| p.into_inner());
        let mut child = cmd
            .spawn()
            .map_err(|e| ControllerFault::Spawn(format!("{program}: {e}")))?;
        let pid = child.id() as libc::pid_t;
        groups.push(pid);
        drop(groups);
        // reaped by `end_group`, by its pid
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
                c.0.push(&buf[..n]);
            }
        });
        Ok(Self {
            pid,
            exit: pidfd(pid),
            ended: None,
            stdin: Some(stdin),
            stdout,
            input: Vec::new(),
            stderr: collected,
            read: String::new(),
        })
    }

    /// Writes `bytes` to the program's stdin by `deadline` (`limit` from the start).
    pub fn send(
        &mut self,
        bytes: &[u8],
        deadline: Instant,
        limit: Allowed,
    ) -> Result<(), ControllerFault> {
        let Some(fd) = self.stdin.as_ref().map(AsRawFd::as_raw_fd) else {
            return Err(ControllerFault::Exited("its input is closed".into()));
        };
        let mut done = 0;
        while done < bytes.len() {
            let stdin = self.stdin.as_mut().expect("open: checked above");
            match stdin.write(&bytes[done..]) {
                Ok(n) => done += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    match self.wait(fd, libc::POLLOUT, deadline) {
                        Wait::Ready => {}
                        Wait::Exited => return Err(ControllerFault::Exited(self.how_it_ended())),
                        Wait::TimedOut => return Err(limit.hung("reading of its input")),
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
        match self.wait(self.stdout.as_raw_fd(), libc::POLLIN, Instant::now()) {
            Wait::Ready => {
                let mut buf = [0u8; 1];
                match self.stdout.read(&mut buf) {
                    Ok(0) | Err(_) => Err(ControllerFault::Exited(self.how_it_ended())),
                    Ok(_) => Err(ControllerFault::OutOfTurn),
                }
            }
            Wait::Exited => Err(ControllerFault::Exited(self.how_it_ended())),
            Wait::TimedOut => Ok(()),
        }
    }

    /// The body of the next frame, which must be of `kind`, by `deadline`; nothing may
    /// follow it.
    pub fn receive(
        &mut self,
        kind: Kind,
        deadline: Instant,
        limit: Allowed,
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
        limit: Allowed,
        body: &mut Vec<u8>,
    ) -> Result<(), ControllerFault> {
        let hung = || limit.hung(kind.name());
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
                        continue;
                    }
                    match self.wait(self.stdout.as_raw_fd(), libc::POLLIN, deadline) {
                        Wait::Ready => {}
                        Wait::Exited => {
                            return Err(Some(ControllerFault::Exited(self.how_it_ended())))
                        }
                        Wait::TimedOut => return Err(None),
                    }
                }
                Err(e) => return Err(Some(ControllerFault::Exited(e.to_string()))),
            }
        }
        Ok(())
    }

    /// Whether the program has exited (without reaping it, so that its pid, which names
    /// its group, stays its own).
    fn exited(&self) -> bool {
        // SAFETY: a zeroed siginfo_t filled by waitid on this process's own child.
        unsafe {
            let mut info: libc::siginfo_t = std::mem::zeroed();
            let r = libc::waitid(
                libc::P_PID,
                self.pid as libc::id_t,
                &mut info,
                libc::WEXITED | libc::WNOHANG | libc::WNOWAIT,
            );
            r != 0 || info.si_pid() != 0
        }
    }

    /// Waits until `fd` is ready for `events`, the program exits, or `deadline` passes.
    fn wait(&self, fd: RawFd, events: i16, deadline: Instant) -> Wait {
        let exit = self.exit.as_ref().map(AsRawFd::as_raw_fd);
        loop {
            // without a pidfd, the exit is looked for every EXIT_POLL
            let until = match exit {
                Some(_) => deadline,
                None => deadline.min(Instant::now() + EXIT_POLL),
            };
            match ready(fd, events, exit, until) {
                Some(true) => return Wait::Ready,
                Some(false) => return Wait::Exited,
                None if exit.is_none() && self.exited() => return Wait::Exited,
                None if Instant::now() >= deadline => return Wait::TimedOut,
                None => {}
            }
        }
    }

    /// Ends the program's process group: the program is given until `until` to exit,
    /// then the group is killed and reaped (the program, and the children it left where
    /// this process is their subreaper, as the command line makes it). Its exit status,
    /// `None` when it was killed still running.
    fn end_group(&mut self, until: Instant) -> Option<std::process::ExitStatus> {
        if let Some(status) = self.ended {
            return status;
        }
        while !self.exited() && Instant::now() < until {
            if let Some(fd) = &self.exit {
                ready(fd.as_raw_fd(), libc::POLLIN, None, until);
            } else {
                std::thread::sleep(EXIT_POLL.min(until.saturating_duration_since(Instant::now())));
            }
        }
        let exited = self.exited();
        // SAFETY: a signal to the group of this process's own child, not yet reaped (so
        // the group's id is still its own).
        unsafe { libc::killpg(self.pid, libc::SIGKILL) };
        let mut status = None;
        loop {
            let mut raw = 0;
            // SAFETY: waits for this process's children in the program's group.
            let r = unsafe { libc::waitpid(-self.pid, &mut raw, 0) };
            if r == self.pid {
                status = Some(std::process::ExitStatus::from_raw(raw));
            } else if r < 0 && io::Error::last_os_error().kind() != io::ErrorKind::Interrupted {
                break; // none left
            }
        }
        let mut groups = GROUPS.lock().unwrap_or_else(|p| p.into_inner());
        groups.retain(|&g| g != self.pid);
        self.ended = Some(status.filter(|_| exited));
        self.ended.unwrap_or_default()
    }

    /// How the program ended, once its output closed or it exited: its exit status and
    /// the last line of its stderr. Its group is ended.
    fn how_it_ended(&mut self) -> String {
        let until = Instant::now() + EXIT_GRACE;
        let how = match self.end_group(until) {
            Some(s) => match (s.code(), s.signal()) {
                (Some(code), _) => format!("exit code {code}"),
                (None, Some(sig)) => format!("killed by signal {sig}"),
                _ => s.to_string(),
            },
            None => "it closed its output".to_string(),
        };
        let log = self.stderr_by(until);
        let said = match log.lines().rev().find(|l| !l.trim().is_empty()) {
            Some(last) => format!("{how}; its stderr ends: {}", last.trim()),
            None => how,
        };
        self.read.push_str(&log);
        said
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
        c.0.take()
    }

    /// What the program has written to stderr since the last call (the first and last
    /// [`super::log::KEPT`] bytes of it).
    pub fn take_stderr(&mut self) -> String {
        let (lock, _) = &*self.stderr;
        let mut c = lock.lock().unwrap_or_else(|p| p.into_inner());
        let mut log = std::mem::take(&mut self.read);
        log.push_str(&c.0.take());
        log
    }
}

impl Drop for Process {
    /// Closes the program's input (its signal to exit), then ends its group: killed
    /// once the program has exited, or after [`EXIT_GRACE`] if it has not.
    fn drop(&mut self) {
        self.stdin = None;
        self.end_group(Instant::now() + EXIT_GRACE);
    }
}

/// How often a wait looks for the program's exit where the kernel gives no pidfd.
const EXIT_POLL: Duration = Duration::from_millis(20);

/// A descriptor readable once process `pid` has exited, where the kernel gives one.
fn pidfd(pid: libc::pid_t) -> Option<OwnedFd> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: pidfd_open on this process's own child; the descriptor is owned below.
        let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, pid, 0) };
        // SAFETY: a new descriptor, owned by nothing else.
        (fd >= 0).then(|| unsafe { OwnedFd::from_raw_fd(fd as RawFd) })
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = pid;
        None
    }
}

/// The numerical libraries' thread counts, 1 in a program's environment unless the
/// testbench's own sets them: the worker threads already keep the cores busy, one
/// program each, and OpenBLAS's threads spin on the cores they would share (NumPy's
/// start costs 0.14 s more CPU with them).
const ONE_THREAD: [&str; 3] = ["OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"];

/// How long [`Process::fill`] waits for an answer without sleeping.
const SPIN: Duration = Duration::from_micros(50);

/// Whether `fd` is ready for `events` (or has hung up) by `deadline`: `Some(true)` when
/// it is, `Some(false)` when `exit` became readable first (the program exited), `None`
/// when the deadline passed.
fn ready(fd: RawFd, events: i16, exit: Option<RawFd>, deadline: Instant) -> Option<bool> {
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        // round up, so that a deadline a fraction of a millisecond away is still waited for
        let ms = i32::try_from(left.as_micros().div_ceil(1000)).unwrap_or(i32::MAX);
        let poll = |fd, events| libc::pollfd {
            fd,
            events,
            revents: 0,
        };
        let mut fds = [poll(fd, events), poll(exit.unwrap_or(-1), libc::POLLIN)];
        // SAFETY: valid pollfds (a negative descriptor is ignored).
        let r = unsafe { libc::poll(fds.as_mut_ptr(), 2, ms) };
        if r > 0 {
            return Some(fds[0].revents != 0);
        }
        if r == 0 && left.is_zero() {
            return None;
        }
        if r < 0 && io::Error::last_os_error().kind() != io::ErrorKind::Interrupted {
            return None;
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
