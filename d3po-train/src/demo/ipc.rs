//! The demo's iceoryx2 service names and the publish-subscribe services
//! (telemetry, control), opened identically by both processes.

use std::time::Duration;

use anyhow::{Context, anyhow};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::wire::{Control, Telemetry};

/// The three services of one demo instance, `d3po/demo/<instance>/…`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ServiceNames {
    /// Preference blackboard (d3po-infer's `PrefPublisher`/`PrefSubscriber`).
    pub pref: String,
    /// Policy → server, one sample per environment step.
    pub telemetry: String,
    /// Server → policy, the control state (pause, speed, reset generation).
    pub control: String,
}

impl ServiceNames {
    /// Names for instance `instance` (by default `p<port>`: one demo per port,
    /// so parallel demos and tests never share a service).
    pub fn new(instance: &str) -> Self {
        let base = format!("d3po/demo/{instance}");
        ServiceNames {
            pref: format!("{base}/pref"),
            telemetry: format!("{base}/telemetry"),
            control: format!("{base}/control"),
        }
    }
}

/// Telemetry samples a subscriber buffers; older ones are overwritten (safe
/// overflow), so a slow server drops history, never blocks the policy.
const TELEMETRY_BUFFER: usize = 256;
/// Ports per service: the live process plus a crashed predecessor not yet
/// cleaned up, and room for a watcher tool.
const MAX_PORTS: usize = 4;
const MAX_NODES: usize = 8;
/// Two processes starting at once can see the service half-created; this
/// bounds the retries to about a second.
const OPEN_ATTEMPTS: u32 = 200;

/// A node with signal handling disabled (the demo handles its own signals
/// and a policy process must die on SIGTERM).
pub fn node() -> anyhow::Result<Node<ipc::Service>> {
    // iceoryx2 warns on every node that no config file exists; the defaults
    // are what the demo wants, so keep its log to real errors.
    set_log_level(LogLevel::Error);
    NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| anyhow!("cannot create an iceoryx2 node: {e:?}"))
}

fn service_name(name: &str) -> anyhow::Result<ServiceName> {
    ServiceName::new(name).map_err(|e| anyhow!("`{name}` is not a valid service name: {e:?}"))
}

/// Opens or creates the telemetry service.
pub fn telemetry(
    node: &Node<ipc::Service>,
    name: &str,
) -> anyhow::Result<PortFactory<ipc::Service, Telemetry, ()>> {
    let sn = service_name(name)?;
    retry(name, || {
        node.service_builder(&sn)
            .publish_subscribe::<Telemetry>()
            .subscriber_max_buffer_size(TELEMETRY_BUFFER)
            .history_size(0)
            .enable_safe_overflow(true)
            .max_publishers(MAX_PORTS)
            .max_subscribers(MAX_PORTS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(|e| format!("{e:?}"))
    })
}

/// Opens or creates the control service. History 1: a subscriber that
/// connects after a publish still gets the latest state.
pub fn control(
    node: &Node<ipc::Service>,
    name: &str,
) -> anyhow::Result<PortFactory<ipc::Service, Control, ()>> {
    let sn = service_name(name)?;
    retry(name, || {
        node.service_builder(&sn)
            .publish_subscribe::<Control>()
            .subscriber_max_buffer_size(4)
            .history_size(1)
            .enable_safe_overflow(true)
            .max_publishers(MAX_PORTS)
            .max_subscribers(MAX_PORTS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(|e| format!("{e:?}"))
    })
}

fn retry<T>(name: &str, mut open: impl FnMut() -> Result<T, String>) -> anyhow::Result<T> {
    let mut last = String::new();
    for _ in 0..OPEN_ATTEMPTS {
        match open() {
            Ok(s) => return Ok(s),
            Err(e) => last = e,
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    Err(anyhow!("{last}")).with_context(|| format!("opening iceoryx2 service `{name}`"))
}
