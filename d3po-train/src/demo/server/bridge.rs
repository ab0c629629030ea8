//! The server's iceoryx2 side, on one dedicated thread: iceoryx2 `ipc`
//! ports are not thread-safe, so the preference publisher, the control
//! publisher and the telemetry subscriber live here and the async handlers
//! talk to them through a channel.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use anyhow::anyhow;
use d3po_infer::ipc::PrefPublisher;

use super::command::Command;
use super::state::Shared;
use crate::demo::ipc::{self, ServiceNames};

/// How often telemetry is drained when no command arrives: bounds the added
/// latency of the page's view and of the slider → applied-seq measurement.
const POLL: Duration = Duration::from_millis(2);
/// Control state is republished this often, so a restarted policy process
/// gets it even if it missed the history sample.
const CONTROL_REFRESH: Duration = Duration::from_millis(250);

/// Opens the services (reporting the outcome on `ready`), then serves
/// commands and forwards telemetry until the command channel closes.
pub fn run(
    services: ServiceNames,
    shared: Arc<Shared>,
    commands: Receiver<Command>,
    ready: std::sync::mpsc::Sender<anyhow::Result<()>>,
) {
    let opened = (|| -> anyhow::Result<_> {
        let node = ipc::node()?;
        let telemetry = ipc::telemetry(&node, &services.telemetry)?
            .subscriber_builder()
            .create()
            .map_err(|e| anyhow!("telemetry subscriber: {e:?}"))?;
        let control = ipc::control(&node, &services.control)?
            .publisher_builder()
            .create()
            .map_err(|e| anyhow!("control publisher: {e:?}"))?;
        let prefs = PrefPublisher::open(&services.pref)
            .map_err(|e| anyhow!("preference channel {}: {e}", services.pref))?;
        Ok((node, telemetry, control, prefs))
    })();
    let (_node, telemetry, control, mut prefs) = match opened {
        Ok(p) => p,
        Err(e) => {
            let _ = ready.send(Err(e));
            return;
        }
    };
    // ω is always explicit: the server's starting ω (uniform) is published
    // before any policy process runs.
    let initial = shared.pref_snapshot();
    match prefs.publish(&initial.0.iter().map(|&x| x as f32).collect::<Vec<_>>()) {
        Ok(seq) => shared.set_pref(initial.0, seq, Instant::now()),
        Err(e) => {
            let _ = ready.send(Err(anyhow!("publishing the initial ω: {e}")));
            return;
        }
    }
    let _ = ready.send(Ok(()));

    let mut last_control = Instant::now() - CONTROL_REFRESH;
    loop {
        match commands.recv_timeout(POLL) {
            Ok(Command::Publish(w, reply)) => {
                let r = prefs.publish(&w).map_err(|e| e.to_string());
                let _ = reply.send(r);
            }
            Ok(Command::Control(_)) => last_control = Instant::now() - CONTROL_REFRESH,
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return,
        }
        if last_control.elapsed() >= CONTROL_REFRESH {
            if let Err(e) = control.send_copy(shared.control().encode()) {
                eprintln!("demo: control not sent: {e:?}");
            }
            last_control = Instant::now();
        }
        loop {
            match telemetry.receive() {
                Ok(Some(sample)) => match sample.decode() {
                    Ok(frame) => shared.telemetry(frame),
                    Err(e) => eprintln!("demo: ignoring a telemetry sample: {e:#}"),
                },
                Ok(None) => break,
                Err(e) => {
                    eprintln!("demo: telemetry receive: {e:?}");
                    break;
                }
            }
        }
    }
}
