//! One Python worker process: spawn, framed I/O with deadlines, and a clean
//! end (no zombies).
//!
//! The worker's stderr goes to a log file rather than a pipe: Gymnasium warns
//! freely, and an undrained stderr pipe would eventually block the worker.
//! A read that waits checks every [`LIVENESS_PERIOD`] that the worker runs:
//! a process its env started may hold the pipe (worker.py moves the pipes
//! off the fds children inherit, but an env can still pass them on), so a
//! dead worker's pipe need not reach end-of-file.
//! When the worker fails, the log's tail (its traceback) is quoted in the error;
//! a worker that misses its deadline is first asked (SIGUSR1, Python's
//! `faulthandler`) to print every thread's stack there, so a hang is reported
//! with where it hung.
//!
//! Workers run isolated (`python -I`): neither the current directory nor
//! the user's site-packages is on `sys.path`, and `PYTHON*` variables are
//! ignored, so a `json.py` or `gymnasium.py` where the trainer happens to run
//! is never imported. The directories of `$PYTHONPATH` (where `module:Env`
//! ids find their module) reach the worker explicitly, in its config
//! ([`python_path`]).
//!
//! Each worker leads its own process group: a Ctrl-C at the terminal reaches
//! the trainer only (which then ends its workers), and the end of a worker
//! kills the whole group, so processes an env started are not left behind
//! either. A trainer killed outright cannot clean up; the worker notices
//! (its pipe closes, or a watchdog sees its parent change while a step
//! hangs) and kills its own group (worker.py).
//!
//! Reading an answer first spins on a non-blocking read for a short budget
//! and only then blocks in `poll`. On a VM, waking a process that sleeps on
//! an idle vCPU costs ~50 µs per pipe hand-over (measured, docs/BENCHMARKS.md
//! §6) — more than a DST step and a third of a Hopper step — and a reader
//! that is still spinning when the answer lands pays none of it.

use std::fs::File;
use std::io::{Read, Write};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use rustix::event::{PollFd, PollFlags, Timespec, poll};

use super::python::Python;

/// The worker script, run with `python -I -c`.
const WORKER_PY: &str = include_str!("worker.py");

/// The directories of `$PYTHONPATH`, absolute (empty entries, which Python
/// would read as the current directory, are dropped): the worker puts them
/// first on `sys.path` itself, as `-I` ignores the variable.
pub fn python_path() -> Vec<PathBuf> {
    let Some(var) = std::env::var_os("PYTHONPATH") else {
        return Vec::new();
    };
    let cwd = std::env::current_dir().unwrap_or_default();
    std::env::split_paths(&var)
        .filter(|p| !p.as_os_str().is_empty())
        .map(|p| cwd.join(p))
        .collect()
}

/// Why a worker call failed.
#[derive(Debug)]
pub enum WorkerFault {
    /// The worker answered with an error (a Python traceback).
    Python(String),
    /// The worker exited or closed its pipe; the text is its stderr tail.
    Died(String),
    /// No complete answer within the deadline; the text is the stacks the
    /// worker printed when asked (empty if it could not).
    Timeout(Duration, String),
    /// The pipe itself failed.
    Io(std::io::Error),
}

/// A running worker.
pub struct Worker {
    child: Child,
    stdin: ChildStdin,
    stdout: ChildStdout,
    log_path: PathBuf,
    /// Deadline for one request/answer.
    pub timeout: Duration,
    /// How long a read spins before it blocks (zero: block at once).
    pub spin: Duration,
}

static NEXT_LOG: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// How often a read that waits checks that the worker is alive.
const LIVENESS_PERIOD: Duration = Duration::from_millis(100);

impl Worker {
    /// Starts `python -I -u -W ignore -c worker.py config` (isolated,
    /// unbuffered, warnings off: Gymnasium warns freely).
    pub fn spawn(python: &Python, config: &str, timeout: Duration) -> std::io::Result<Self> {
        let n = NEXT_LOG.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let log_path =
            std::env::temp_dir().join(format!("d3po-gym-worker-{}-{n}.log", std::process::id()));
        let log = File::create(&log_path)?;
        let mut child = Command::new(&python.path)
            .args(["-I", "-u", "-W", "ignore", "-c", WORKER_PY])
            .arg(config)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::from(log))
            .process_group(0)
            .spawn()?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            let _ = child.wait();
            return Err(std::io::Error::other("worker pipes missing"));
        };
        // Non-blocking, so that the spin phase of a read can ask "anything
        // yet?" without sleeping; the blocking phase waits in `poll`.
        if let Err(e) = rustix::io::ioctl_fionbio(&stdout, true) {
            let _ = child.kill();
            let _ = child.wait();
            return Err(e.into());
        }
        Ok(Worker {
            child,
            stdin,
            stdout,
            log_path,
            timeout,
            spin: Duration::ZERO,
        })
    }

    /// Operating-system process id (for tests that kill workers).
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The last ~4 KB of the worker's stderr.
    pub fn stderr_tail(&self) -> String {
        self.stderr_since(0)
    }

    /// The last ~4 KB of what the worker wrote to stderr after byte `from`.
    fn stderr_since(&self, from: usize) -> String {
        let text = std::fs::read(&self.log_path).unwrap_or_default();
        let start = text.len().saturating_sub(4096).max(from.min(text.len()));
        String::from_utf8_lossy(&text[start..]).trim().to_string()
    }

    /// Asks a worker that missed its deadline where it is: SIGUSR1 makes
    /// `faulthandler` write every thread's stack to stderr. Waits until the
    /// log stops growing (at most ~1 s) and returns what was added.
    fn stacks(&self) -> String {
        let before = std::fs::metadata(&self.log_path).map_or(0, |m| m.len());
        let Some(pid) = rustix::process::Pid::from_raw(self.child.id() as i32) else {
            return String::new();
        };
        if rustix::process::kill_process(pid, rustix::process::Signal::USR1).is_err() {
            return String::new();
        }
        let deadline = Instant::now() + Duration::from_secs(1);
        let mut size = before;
        while Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(50));
            let now = std::fs::metadata(&self.log_path).map_or(size, |m| m.len());
            if now > before && now == size {
                break;
            }
            size = now;
        }
        self.stderr_since(before as usize)
    }

    /// Sends one request frame.
    pub fn send(&mut self, frame: &[u8]) -> Result<(), WorkerFault> {
        match self.stdin.write_all(frame).and_then(|_| self.stdin.flush()) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(self.died()),
            Err(e) => Err(WorkerFault::Io(e)),
        }
    }

    fn died(&mut self) -> WorkerFault {
        // Give the dying process a moment to finish writing its traceback.
        let deadline = Instant::now() + Duration::from_millis(500);
        let status = loop {
            match self.child.try_wait() {
                Ok(Some(s)) => break Some(s),
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(5))
                }
                _ => break None,
            }
        };
        // ExitStatus prints as "exit status: 7" or "signal: 9 (SIGKILL)".
        let status = status.map_or("still running".into(), |s| s.to_string());
        WorkerFault::Died(format!("{status}\n{}", self.stderr_tail()))
    }

    /// Reads an answer: the status byte, then `len` payload bytes into `buf`
    /// (or an error text), all within `self.timeout`.
    pub fn recv(&mut self, buf: &mut [u8]) -> Result<(), WorkerFault> {
        let deadline = Instant::now() + self.timeout;
        let mut status = [0u8; 1];
        self.read_full(&mut status, deadline)?;
        match status[0] {
            0 => self.read_full(buf, deadline),
            1 => {
                let mut len = [0u8; 4];
                self.read_full(&mut len, deadline)?;
                let mut text = vec![0u8; u32::from_le_bytes(len) as usize];
                self.read_full(&mut text, deadline)?;
                Err(WorkerFault::Python(
                    String::from_utf8_lossy(&text).into_owned(),
                ))
            }
            s => Err(WorkerFault::Io(std::io::Error::other(format!(
                "bad status byte {s} from worker"
            )))),
        }
    }

    /// Reads a length-prefixed payload (the hello frame).
    pub fn recv_sized(&mut self) -> Result<Vec<u8>, WorkerFault> {
        let mut len = [0u8; 4];
        self.recv(&mut len)?;
        let mut data = vec![0u8; u32::from_le_bytes(len) as usize];
        let deadline = Instant::now() + self.timeout;
        self.read_full(&mut data, deadline)?;
        Ok(data)
    }

    fn read_full(&mut self, buf: &mut [u8], deadline: Instant) -> Result<(), WorkerFault> {
        let mut got = 0;
        let spin_until = Instant::now() + self.spin;
        while got < buf.len() {
            match self.stdout.read(&mut buf[got..]) {
                Ok(0) => return Err(self.died()),
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    let now = Instant::now();
                    if now < spin_until {
                        // Hand the core over if anything else wants it.
                        std::thread::yield_now();
                    } else {
                        self.wait_readable(deadline.saturating_duration_since(now))?;
                    }
                }
                Err(e) => return Err(WorkerFault::Io(e)),
            }
        }
        Ok(())
    }

    /// Blocks until the pipe has data (or was closed), at most `left`, and
    /// checks every [`LIVENESS_PERIOD`] that the worker still runs: a process
    /// its env started may hold the pipe's write end (inherited), so a dead
    /// worker's pipe need not close.
    fn wait_readable(&mut self, left: Duration) -> Result<(), WorkerFault> {
        if matches!(self.child.try_wait(), Ok(Some(_))) && !self.readable(Duration::ZERO)? {
            return Err(self.died());
        }
        if left.is_zero() {
            return Err(WorkerFault::Timeout(self.timeout, self.stacks()));
        }
        // The caller's next round reads, or sees `left` at zero.
        self.readable(left.min(LIVENESS_PERIOD)).map(|_| ())
    }

    /// Whether the pipe has data or was closed within `wait`.
    fn readable(&self, wait: Duration) -> Result<bool, WorkerFault> {
        let ts = Timespec {
            tv_sec: wait.as_secs() as _,
            tv_nsec: wait.subsec_nanos() as _,
        };
        let mut fds = [PollFd::new(&self.stdout, PollFlags::IN)];
        match poll(&mut fds, Some(&ts)) {
            Ok(n) => Ok(n > 0),
            Err(rustix::io::Errno::INTR) => Ok(false),
            Err(e) => Err(WorkerFault::Io(e.into())),
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Ask politely (closing stdin also ends the worker's read loop), then
        // make sure: kill and reap, so no zombie or orphan is left.
        let _ = self.stdin.write_all(b"Q");
        let _ = self.stdin.flush();
        let deadline = Instant::now() + Duration::from_millis(200);
        let mut exited = false;
        while Instant::now() < deadline && !exited {
            exited = matches!(self.child.try_wait(), Ok(Some(_)));
            if !exited {
                std::thread::sleep(Duration::from_millis(2));
            }
        }
        if !exited {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
        // Whatever the env started in the worker's group goes too (the
        // kernel does not hand a group id to a new process while a member
        // of the group lives).
        if let Some(group) = rustix::process::Pid::from_raw(self.child.id() as i32) {
            let _ = rustix::process::kill_process_group(group, rustix::process::Signal::KILL);
        }
        let _ = std::fs::remove_file(&self.log_path);
    }
}
