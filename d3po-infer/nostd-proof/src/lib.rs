//! Loads a model embedded at compile time (path in `D3PO_PROOF_MODEL`),
//! evaluates one action and formats it — using only `core`.
//!
//! Inputs are fixed so that `examples/nostd_fixture.rs` (std) can print the
//! expected text: obs[i] = (i − 3) / 4, ω = all ones (normalised inside).
#![no_std]

use core::fmt::{self, Write};
use d3po_infer::limits::{MAX_HIDDEN_WIDTH, MAX_INPUT_DIM, MAX_PREF_DIM};
use d3po_infer::{Policy, include_model};

static MODEL: &[u8] = include_model!(env!("D3PO_PROOF_MODEL"));

/// `fmt::Write` into a fixed byte buffer.
struct Text<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl Write for Text<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let dst = self.buf.get_mut(self.len..end).ok_or(fmt::Error)?;
        dst.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

fn run(text: &mut Text<'_>) -> Result<(), d3po_infer::Error> {
    let policy = Policy::from_bytes(MODEL)?;
    let mut obs = [0.0f32; MAX_INPUT_DIM];
    let obs = &mut obs[..policy.obs_dim()];
    for (i, o) in obs.iter_mut().enumerate() {
        *o = (i as f32 - 3.0) / 4.0;
    }
    let pref = &[1.0f32; MAX_PREF_DIM][..policy.pref_dim()];
    let mut action = [0.0f32; MAX_HIDDEN_WIDTH];
    let action = &mut action[..policy.action_len()];
    policy.act(obs, pref, action)?;
    let _ = write!(text, "action");
    for a in action.iter() {
        let _ = write!(text, " {a:.6}");
    }
    let _ = writeln!(text);
    Ok(())
}

/// Writes the action as text into `out` (capacity `cap`); returns the length,
/// or minus the length of an error message.
#[unsafe(no_mangle)]
pub extern "C" fn d3po_proof_run(out: *mut u8, cap: usize) -> isize {
    if out.is_null() {
        return 0;
    }
    // SAFETY: the C caller passes a writable buffer of `cap` bytes that no one
    // else touches during this call.
    let buf = unsafe { core::slice::from_raw_parts_mut(out, cap) };
    let mut text = Text { buf, len: 0 };
    match run(&mut text) {
        Ok(()) => text.len as isize,
        Err(e) => {
            text.len = 0;
            let _ = writeln!(text, "error: {e}");
            -(text.len as isize)
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
