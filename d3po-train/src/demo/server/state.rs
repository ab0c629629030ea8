//! The server's shared state: the ω in force (the server is its single
//! source of truth, so every page shows the same sliders), the control state,
//! the policy process's status, and the event stream to the pages.

use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use serde_json::json;
use tokio::sync::broadcast;

use super::command::Command;
use crate::demo::wire::{ControlState, Frame};

/// One server-sent event: its name (`tel` or `state`) and JSON data.
#[derive(Clone, Debug)]
pub struct Event {
    /// SSE event name.
    pub name: &'static str,
    /// JSON payload.
    pub data: Arc<str>,
}

/// Events buffered per page; a page that falls further behind skips ahead.
const EVENT_BUFFER: usize = 1024;

struct Inner {
    pref: Vec<f64>,
    seq: u64,
    /// When `seq` was published, until the policy reports applying it.
    pending_since: Option<Instant>,
    latency_ms: Option<f64>,
    applied_seq: u64,
    control: ControlState,
    policy_pid: Option<u32>,
    policy_starts: u64,
    last_exit: Option<String>,
    last_frame: Option<Arc<str>>,
    frames: u64,
}

/// State shared by the handlers, the bridge thread and the supervisor.
pub struct Shared {
    /// `GET /api/meta` body.
    pub meta: String,
    /// Number of objectives.
    pub objectives: usize,
    /// To the bridge thread.
    pub commands: Sender<Command>,
    /// Held by a preference update from reading ω to storing the new one, so
    /// concurrent slider moves from two pages apply one after the other.
    pub pref_update: tokio::sync::Mutex<()>,
    inner: Mutex<Inner>,
    events: broadcast::Sender<Event>,
}

impl Shared {
    /// Fresh state: uniform ω (not yet published), controls as given.
    pub fn new(
        meta: String,
        objectives: usize,
        control: ControlState,
        commands: Sender<Command>,
    ) -> Self {
        Shared {
            meta,
            objectives,
            commands,
            pref_update: tokio::sync::Mutex::new(()),
            inner: Mutex::new(Inner {
                pref: vec![1.0 / objectives as f64; objectives],
                seq: 0,
                pending_since: None,
                latency_ms: None,
                applied_seq: 0,
                control,
                policy_pid: None,
                policy_starts: 0,
                last_exit: None,
                last_frame: None,
                frames: 0,
            }),
            events: broadcast::channel(EVENT_BUFFER).0,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A panic elsewhere must not take the demo down with poisoned state.
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A new event stream (for one page).
    pub fn subscribe(&self) -> broadcast::Receiver<Event> {
        self.events.subscribe()
    }

    fn emit(&self, name: &'static str, data: String) {
        // No page connected is not an error.
        let _ = self.events.send(Event {
            name,
            data: data.into(),
        });
    }

    /// The ω in force and its sequence number.
    pub fn pref_snapshot(&self) -> (Vec<f64>, u64) {
        let s = self.lock();
        (s.pref.clone(), s.seq)
    }

    /// Records a published ω and tells every page.
    pub fn set_pref(&self, pref: Vec<f64>, seq: u64, at: Instant) {
        {
            let mut s = self.lock();
            s.pref = pref;
            s.seq = seq;
            s.pending_since = Some(at);
        }
        self.emit_state();
    }

    /// The control state in force.
    pub fn control(&self) -> ControlState {
        self.lock().control
    }

    /// Changes the control state and tells every page.
    pub fn update_control(&self, f: impl FnOnce(&mut ControlState)) -> ControlState {
        let c = {
            let mut s = self.lock();
            f(&mut s.control);
            s.control
        };
        self.emit_state();
        c
    }

    /// A telemetry frame from the policy: stored (for pages that connect
    /// later) and forwarded.
    pub fn telemetry(&self, frame: Frame) {
        let data = match serde_json::to_string(&frame) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("demo: telemetry not serialisable: {e}");
                return;
            }
        };
        let applied_now = {
            let mut s = self.lock();
            s.frames += 1;
            s.last_frame = Some(data.clone().into());
            let new = frame.pref_seq != s.applied_seq;
            s.applied_seq = frame.pref_seq;
            if frame.pref_seq >= s.seq
                && let Some(t) = s.pending_since.take()
            {
                s.latency_ms = Some(t.elapsed().as_secs_f64() * 1e3);
            }
            new
        };
        self.emit("tel", data);
        if applied_now {
            self.emit_state();
        }
    }

    /// The supervisor started a policy process.
    pub fn policy_started(&self, pid: u32) {
        {
            let mut s = self.lock();
            s.policy_pid = Some(pid);
            s.policy_starts += 1;
        }
        self.emit_state();
    }

    /// The policy process exited (`why`: its status).
    pub fn policy_exited(&self, why: String) {
        {
            let mut s = self.lock();
            s.policy_pid = None;
            s.last_exit = Some(why);
        }
        self.emit_state();
    }

    /// The most recent telemetry frame (JSON), if any.
    pub fn last_frame(&self) -> Option<Arc<str>> {
        self.lock().last_frame.clone()
    }

    /// `GET /api/state` body and the `state` event.
    pub fn state_json(&self) -> String {
        let s = self.lock();
        json!({
            "pref": s.pref,
            "seq": s.seq,
            "applied_seq": s.applied_seq,
            "latency_ms": s.latency_ms,
            "paused": s.control.paused,
            "steps_per_second": s.control.steps_per_second,
            "reset_gen": s.control.reset_gen,
            "policy": {
                "pid": s.policy_pid,
                "starts": s.policy_starts,
                "last_exit": s.last_exit,
            },
            "frames": s.frames,
        })
        .to_string()
    }

    fn emit_state(&self) {
        let data = self.state_json();
        self.emit("state", data);
    }
}
