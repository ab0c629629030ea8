//! Opening the blackboard service that carries one preference value.

use std::borrow::ToOwned;
use std::format;
use std::string::String;
use std::time::Duration;

use iceoryx2::prelude::*;
use iceoryx2::service::builder::blackboard::{BlackboardCreateError, BlackboardOpenError};
use iceoryx2::service::port_factory::blackboard::PortFactory;

use super::error::IpcError;
use super::wire::{self, Wire};

/// The only key of the blackboard: one service carries one preference.
pub(crate) const KEY: u64 = 0;

/// Readers (controllers) one service accepts.
const MAX_READERS: usize = 16;
/// Processes that may hold the service open at once (readers, the writer, tools).
const MAX_NODES: usize = 32;
/// Open/create races (two processes starting together, a service being torn
/// down) resolve within a few retries; this bounds the wait to ~0.5 s.
const OPEN_ATTEMPTS: u32 = 500;

pub(crate) type Blackboard = PortFactory<ipc::Service, u64>;

/// A node with signal handling disabled: the controller's signals are its own
/// business, a library must not install SIGINT/SIGTERM handlers behind its back.
pub(crate) fn node() -> Result<Node<ipc::Service>, IpcError> {
    NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| IpcError::Node(format!("{e:?}")))
}

/// Opens the service `name`, creating it (with sequence 0, "nothing
/// published") if no process holds it. Both sides call this, so either may
/// start first.
pub(crate) fn open_or_create(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<Blackboard, IpcError> {
    let service_name =
        ServiceName::new(name).map_err(|_| IpcError::ServiceName(name.to_owned()))?;
    let mut last = String::new();
    for _ in 0..OPEN_ATTEMPTS {
        match node
            .service_builder(&service_name)
            .blackboard_opener::<u64>()
            .open()
        {
            Ok(bb) => return Ok(bb),
            Err(BlackboardOpenError::DoesNotExist) => {}
            Err(
                e @ (BlackboardOpenError::IncompatibleKeys
                | BlackboardOpenError::IncompatibleMessagingPattern
                | BlackboardOpenError::IncompatibleAttributes),
            ) => return Err(IpcError::Incompatible(format!("{e:?}"))),
            Err(
                e @ (BlackboardOpenError::IsMarkedForDestruction
                | BlackboardOpenError::HangsInCreation
                | BlackboardOpenError::ServiceInCorruptedState),
            ) => {
                // A process is tearing the service down, or died while
                // creating it: clean up what dead nodes left, then retry.
                node.try_cleanup_dead_nodes();
                last = format!("{e:?}");
                std::thread::sleep(Duration::from_millis(1));
                continue;
            }
            Err(e) => return Err(IpcError::Open(format!("{e:?}"))),
        }
        match node
            .service_builder(&service_name)
            .blackboard_creator::<u64>()
            .max_readers(MAX_READERS)
            .max_nodes(MAX_NODES)
            .add::<Wire>(KEY, wire::EMPTY)
            .create()
        {
            Ok(bb) => return Ok(bb),
            Err(
                e @ (BlackboardCreateError::AlreadyExists
                | BlackboardCreateError::IsBeingCreatedByAnotherInstance),
            ) => {
                // Lost the race to another process: open its service instead.
                last = format!("{e:?}");
                std::thread::sleep(Duration::from_millis(1));
            }
            Err(e) => return Err(IpcError::Open(format!("{e:?}"))),
        }
    }
    Err(IpcError::Open(last))
}
