//! What a handler asks of the bridge thread (the only owner of the iceoryx2
//! ports), over the channel in [`super::state::Shared::commands`].

use tokio::sync::oneshot;

use crate::demo::wire::ControlState;

/// A request from a handler.
pub enum Command {
    /// Publish ω (already checked and normalised); replies with its sequence number.
    Publish(Vec<f32>, oneshot::Sender<Result<u64, String>>),
    /// Publish a new control state.
    Control(ControlState),
}
