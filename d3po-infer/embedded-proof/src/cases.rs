//! What the firmware computes, shared word for word with the host
//! (`d3po-infer/examples/embedded_fixture.rs` includes this file), so that the
//! two print the same lines when their arithmetic agrees bit for bit.
//!
//! Result lines start with `=` and carry every float as its IEEE bits in hex;
//! costs go through [`Probe`] (nothing on the host, instructions and painted
//! stack on the board). Inputs: obs[i] = (i − 3) / 4, ω[k] = k + 1 (so the
//! normalisation divides), noise from an integer hash (exact in f32).
//!
//! A call that fails where it should succeed, or succeeds where it should
//! fail, prints `unexpected` in its line: host and board agreeing on such a
//! line proves nothing, so run.sh fails on it (a stale checksum once made
//! both sides print one error line per model, and 22 of the 31 lines passed
//! as bit-identical).

use core::fmt::{self, Write};
use core::hint::black_box;
use d3po_infer::format::ActionSpace;
use d3po_infer::limits::{MAX_ACTION_DIM, MAX_INPUT_DIM, MAX_PREF_DIM};
use d3po_infer::{Error, Policy, Preference, Scratch, include_model};

/// Building-9d's actor shape, 29 obs + 9 prefs → 64 → 64 → 23 (continuous).
/// `cargo run --example fixture_model -- building9d.d3po 29 9 64,64 23 continuous 2026`
static BUILDING: &[u8] = include_model!("../models/building9d.d3po");
/// Minecart's shape, 7 + 3 → 64 → 64 → 6 actions (discrete).
/// `… -- discrete.d3po 7 3 64,64 6 discrete 7`
static DISCRETE: &[u8] = include_model!("../models/discrete.d3po");
/// The README's small model, 3 + 2 → 8 → 8 → 2 (continuous).
/// `… -- tiny.d3po 3 2 8,8 2 continuous 1`
static TINY: &[u8] = include_model!("../models/tiny.d3po");

/// Records the cost of one call (instructions, stack) where it can.
pub trait Probe {
    /// Runs `f` once, charging it to `model`/`call`.
    fn measure<R>(&mut self, model: &str, call: &str, f: impl FnOnce() -> R) -> R;
}

/// All results, one line each.
pub fn run(out: &mut impl Write, probe: &mut impl Probe) -> fmt::Result {
    for (name, bytes) in [
        ("building9d", BUILDING),
        ("discrete", DISCRETE),
        ("tiny", TINY),
    ] {
        match model(out, probe, name, bytes) {
            Ok(r) => r?,
            Err(e) => writeln!(out, "= {name} from_bytes unexpected error: {e}")?,
        }
    }
    corrupted(out)
}

/// The smallest useful firmware, for the `.text` budget (feature
/// `footprint`): load the Building-9d model, check a preference once, act.
pub fn footprint(out: &mut impl Write) -> fmt::Result {
    let mut obs = [0.0f32; 29];
    for (i, o) in obs.iter_mut().enumerate() {
        *o = (i as f32 - 3.0) / 4.0;
    }
    let omega: [f32; 9] = core::array::from_fn(|k| k as f32 + 1.0);
    let mut action = [0.0f32; 23];
    let r = Policy::from_bytes(black_box(BUILDING)).and_then(|policy| {
        let pref = Preference::for_dim(&omega, policy.pref_dim())?;
        policy.act_with(&mut Scratch::new(), &obs, &pref, &mut action)
    });
    expect_ok(out, "building9d", "act_with", r, &action)
}

/// The calls of one model; `Err` is a library error where none was expected.
fn model(
    out: &mut impl Write,
    probe: &mut impl Probe,
    name: &str,
    bytes: &'static [u8],
) -> Result<fmt::Result, Error> {
    let policy = probe.measure(name, "from_bytes", || Policy::from_bytes(black_box(bytes)))?;
    let (obs_dim, pref_dim, n) = (policy.obs_dim(), policy.pref_dim(), policy.action_len());
    let mut obs = [0.0f32; MAX_INPUT_DIM];
    let obs = &mut obs[..obs_dim];
    for (i, o) in obs.iter_mut().enumerate() {
        *o = (i as f32 - 3.0) / 4.0;
    }
    let mut omega = [0.0f32; MAX_PREF_DIM];
    let omega = &mut omega[..pref_dim];
    for (k, w) in omega.iter_mut().enumerate() {
        *w = k as f32 + 1.0;
    }
    let mut noise = [0.0f32; MAX_ACTION_DIM];
    let noise = &mut noise[..policy.noise_len()];
    for (k, u) in noise.iter_mut().enumerate() {
        // 24 hashed bits / 2^24: exactly representable, in [0, 1).
        *u = ((k as u32 + 1).wrapping_mul(2_654_435_761) >> 8) as f32 / 16_777_216.0;
    }
    let mut action = [0.0f32; MAX_ACTION_DIM];
    let action = &mut action[..n];
    let mut scratch = Scratch::new();

    // The lines of the calls; `?` here is a failed write, library errors are
    // printed as results.
    let r = (|| {
        let l = policy.layout();
        let macs: usize = (0..l.num_layers())
            .map(|k| l.layer_dims(k).0 * l.layer_dims(k).1)
            .sum();
        writeln!(
            out,
            "= {name} dims obs {obs_dim} pref {pref_dim} action {n} multiply-adds {macs}"
        )?;
        let pref = probe.measure(name, "preference", || {
            Preference::for_dim(black_box(omega), pref_dim)
        });
        let pref = match pref {
            Ok(p) => p,
            Err(e) => return writeln!(out, "= {name} preference unexpected error: {e}"),
        };
        floats(out, name, "preference", pref.as_slice())?;

        let r = probe.measure(name, "act_with", || {
            policy.act_with(&mut scratch, black_box(obs), &pref, black_box(&mut *action))
        });
        expect_ok(out, name, "act_with", r, action)?;
        let r = probe.measure(name, "act", || {
            policy.act(black_box(obs), black_box(omega), black_box(&mut *action))
        });
        expect_ok(out, name, "act", r, action)?;
        let r = probe.measure(name, "sample", || {
            policy.sample(obs, omega, black_box(noise), black_box(&mut *action))
        });
        expect_ok(out, name, "sample", r, action)?;
        // Only a discrete model has an action index; the others refuse.
        let discrete = matches!(policy.layout().action(), ActionSpace::Discrete { .. });
        match probe.measure(name, "act_discrete", || policy.act_discrete(obs, omega)) {
            Ok(i) if discrete => writeln!(out, "= {name} act_discrete {i}")?,
            Ok(i) => writeln!(out, "= {name} act_discrete {i} unexpected success")?,
            Err(e) if discrete => writeln!(out, "= {name} act_discrete unexpected error: {e}")?,
            Err(e) => writeln!(out, "= {name} act_discrete error: {e}")?,
        }
        // Error paths of evaluation: wrong lengths, a non-finite observation.
        let r = policy.act(&obs[..obs_dim - 1], omega, action);
        expect_err(out, name, "act short obs", r)?;
        obs[0] = f32::NAN;
        let r = policy.act(obs, omega, action);
        expect_err(out, name, "act NaN obs", r)?;
        let r = policy.act(obs, &omega[1..], action);
        expect_err(out, name, "act short pref", r)
    })();
    // A truncated file is refused with the sizes.
    let cut = Policy::from_bytes(&bytes[..bytes.len() - 4]).map(|_| ());
    Ok(r.and_then(|()| expect_err(out, name, "from_bytes truncated", cut)))
}

/// One flipped weight bit: the checksum catches it. The copy is 4-byte
/// aligned (u32 words) so that `from_bytes` gets past its alignment check.
fn corrupted(out: &mut impl Write) -> fmt::Result {
    let mut words = [0u32; 512];
    let Some(bytes) = bytemuck::cast_slice_mut::<u32, u8>(&mut words).get_mut(..TINY.len()) else {
        return writeln!(
            out,
            "= tiny from_bytes bit flipped unexpected error: the model does not fit the 2 KiB copy"
        );
    };
    bytes.copy_from_slice(TINY);
    let at = bytes.len() - 40;
    bytes[at] ^= 0x10;
    let r = Policy::from_bytes(bytes).map(|_| ());
    expect_err(out, "tiny", "from_bytes bit flipped", r)
}

/// A call that must succeed: its values, or the error marked unexpected.
fn expect_ok(
    out: &mut impl Write,
    name: &str,
    call: &str,
    r: Result<(), Error>,
    values: &[f32],
) -> fmt::Result {
    match r {
        Ok(()) => floats(out, name, call, values),
        Err(e) => writeln!(out, "= {name} {call} unexpected error: {e}"),
    }
}

/// A call that must be refused: the error (its message is compared too).
fn expect_err(out: &mut impl Write, name: &str, call: &str, r: Result<(), Error>) -> fmt::Result {
    match r {
        Ok(()) => writeln!(out, "= {name} {call} unexpected success"),
        Err(e) => writeln!(out, "= {name} {call} error: {e}"),
    }
}

fn floats(out: &mut impl Write, name: &str, call: &str, values: &[f32]) -> fmt::Result {
    write!(out, "= {name} {call}")?;
    for v in values {
        write!(out, " {:08x}", v.to_bits())?;
    }
    writeln!(out)
}
