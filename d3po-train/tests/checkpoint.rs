//! A damaged `checkpoint.json` is an error naming the field, never a panic or
//! an abort (issue 17, part 2): each corruption the issue found panicking,
//! then a few thousand seeded random mutations of a valid checkpoint.
//!
//! The checkpoint is a real one: a tiny deep-sea-treasure run after two
//! updates. Every case goes through what `train --resume` and `export` do —
//! parse, [`Trainer::resume`] — and, when that accepts the file, one more
//! update and an export, where the unchecked shapes used to panic.

use d3po_train::algo::trainer::{BestEval, Checkpoint, RunSpec, Trainer};
use d3po_train::algo::{Config, Preset};
use d3po_train::env::EnvOptions;
use d3po_train::eval::policy_eval::Protocol;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A checkpoint after two updates of 2 envs × 16 steps, 8-wide networks
/// (deep-sea-treasure: a categorical actor, so no log-std).
fn valid_checkpoint() -> Value {
    serde_json::to_value(trainer_after_two_updates(DST).checkpoint(&[])).unwrap()
}

/// The same on building-9d: a Gaussian actor with 23 log-stds.
fn valid_gaussian_checkpoint() -> Value {
    serde_json::to_value(trainer_after_two_updates("building-9d").checkpoint(&[])).unwrap()
}

const DST: &str = "deep-sea-treasure-v0";

/// The same with a best evaluation (its model: the current actor).
fn valid_checkpoint_with_best() -> Value {
    let mut t = trainer_after_two_updates(DST);
    t.best = Some(BestEval {
        metric: "hv".into(),
        protocol: Protocol::paper(7),
        prefs: 2,
        episodes: 1,
        value: 12.5,
        update: 1,
        steps: 32,
        model: t.export().unwrap(),
    });
    serde_json::to_value(t.checkpoint(&[])).unwrap()
}

fn trainer_after_two_updates(env: &str) -> Trainer {
    let cfg = Config {
        num_envs: 2,
        rollout_steps: 16,
        minibatches: 2,
        epochs: 1,
        hidden: vec![8],
        ..Config::for_env(Preset::Paper, env)
    };
    let run = RunSpec {
        env_id: env.into(),
        env_options: EnvOptions::new(),
        total_steps: 1 << 20,
        seed: 5,
    };
    let mut t = Trainer::new(cfg, run).unwrap();
    t.iterate().unwrap();
    t.iterate().unwrap();
    t
}

/// What happened to one (possibly corrupted) checkpoint.
#[derive(Debug)]
enum Outcome {
    /// Refused, with this message.
    Refused(String),
    /// Accepted; one more update and an export ran (or erred) without a panic.
    Accepted,
}

/// Parse, resume, and if accepted one update and an export; a panic is
/// returned as `Err` with its message.
fn try_resume(bytes: &[u8]) -> Result<Outcome, String> {
    catch_unwind(AssertUnwindSafe(|| {
        let ckpt: Checkpoint = match serde_json::from_slice(bytes) {
            Ok(c) => c,
            Err(e) => return Outcome::Refused(format!("parse: {e}")),
        };
        let mut t = match Trainer::resume(ckpt) {
            Ok(t) => t,
            Err(e) => return Outcome::Refused(format!("{e:#}")),
        };
        let _ = t.iterate();
        let _ = t.export();
        Outcome::Accepted
    }))
    .map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

/// `edit` applied to a valid checkpoint must be refused with a message
/// containing `needle`.
fn refused(what: &str, needle: &str, edit: impl FnOnce(&mut Value)) {
    refused_from(valid_checkpoint(), what, needle, edit)
}

/// [`refused`] from another valid checkpoint.
fn refused_from(mut v: Value, what: &str, needle: &str, edit: impl FnOnce(&mut Value)) {
    edit(&mut v);
    let bytes = serde_json::to_vec(&v).unwrap();
    match try_resume(&bytes) {
        Ok(Outcome::Refused(msg)) => {
            assert!(
                msg.contains(needle),
                "{what}: refused, but the message does not name `{needle}`: {msg}"
            )
        }
        Ok(Outcome::Accepted) => panic!("{what}: accepted"),
        Err(panic) => panic!("{what}: panicked: {panic}"),
    }
}

fn array<'a>(v: &'a mut Value, pointer: &str) -> &'a mut Vec<Value> {
    v.pointer_mut(pointer)
        .and_then(Value::as_array_mut)
        .unwrap_or_else(|| panic!("{pointer} is not an array in the checkpoint"))
}

#[test]
fn the_valid_checkpoints_resume() {
    for v in [
        valid_checkpoint(),
        valid_gaussian_checkpoint(),
        valid_checkpoint_with_best(),
    ] {
        let bytes = serde_json::to_vec(&v).unwrap();
        assert!(matches!(try_resume(&bytes), Ok(Outcome::Accepted)));
    }
}

#[test]
fn a_damaged_best_evaluation_is_refused() {
    let edit = |f: fn(&mut Value)| {
        let mut v = valid_checkpoint_with_best();
        f(&mut v);
        serde_json::to_vec(&v).unwrap()
    };
    for (what, bytes) in [
        (
            "model byte changed",
            edit(|v| {
                let b = v["best"]["model"][40].as_u64().unwrap();
                v["best"]["model"][40] = json!((b + 1) % 256);
            }),
        ),
        (
            "model truncated",
            edit(|v| array(v, "/best/model").truncate(100)),
        ),
        (
            "later than the checkpoint",
            edit(|v| v["best"]["update"] = json!(3)),
        ),
        (
            "another metric",
            edit(|v| v["best"]["metric"] = json!("eu")),
        ),
    ] {
        match try_resume(&bytes) {
            Ok(Outcome::Refused(msg)) => assert!(msg.contains("best."), "{what}: {msg}"),
            other => panic!("{what}: {other:?}"),
        }
    }
}

// The corruptions of issue 17 that panicked or were accepted silently.

#[test]
fn a_log_std_entry_popped_is_refused() {
    // Panicked in nn/gaussian.rs (index out of bounds) at the first update.
    let v = valid_gaussian_checkpoint();
    assert_eq!(
        v["learner"]["actor"]["log_std"].as_array().map(Vec::len),
        Some(23)
    );
    refused_from(v, "log_std popped", "learner.actor.log_std", |v| {
        array(v, "/learner/actor/log_std").pop();
    });
}

#[test]
fn short_or_long_actor_params_are_refused() {
    // Short: panicked in export/mod.rs; long: in nn/optim.rs (assertion).
    refused("actor params short", "learner.actor.mlp", |v| {
        array(v, "/learner/actor/mlp/params").pop();
    });
    refused("actor params long", "learner.actor.mlp", |v| {
        array(v, "/learner/actor/mlp/params").push(json!(0.5));
    });
}

#[test]
fn a_width_of_65_or_empty_sizes_are_refused() {
    // 65 panicked in export/mod.rs; empty sizes in nn/mlp.rs.
    refused("width 65", "sizes", |v| {
        array(v, "/learner/actor/mlp/sizes")[1] = json!(65);
    });
    refused("empty sizes", "sizes", |v| {
        array(v, "/learner/actor/mlp/sizes").clear();
    });
    refused("empty critic sizes", "learner.critic.mlp", |v| {
        array(v, "/learner/critic/mlp/sizes").clear();
    });
}

#[test]
fn a_short_critic_is_refused() {
    // Panicked in nn/mlp.rs.
    refused("critic params short", "learner.critic.mlp", |v| {
        let p = array(v, "/learner/critic/mlp/params");
        p.truncate(p.len() / 2);
    });
}

#[test]
fn short_optimiser_state_is_refused() {
    // Panicked in nn/optim.rs (assertion).
    for (opt, moment) in [
        ("actor_opt", "m"),
        ("critic_opt", "v"),
        ("log_std_opt", "m"),
    ] {
        refused_from(
            valid_gaussian_checkpoint(),
            &format!("{opt}.{moment} short"),
            &format!("learner.{opt}.{moment}"),
            |v| {
                array(v, &format!("/learner/{opt}/{moment}")).pop();
            },
        );
    }
}

#[test]
fn a_reward_normaliser_one_entry_short_is_refused() {
    // Was accepted silently.
    for field in ["stats/mean", "stats/var", "returns"] {
        refused(&format!("rewards.{field} short"), "rewards.", |v| {
            array(v, &format!("/rewards/{field}")).pop();
        });
    }
    refused("obs_rms.var short", "obs_rms.var", |v| {
        array(v, "/obs_rms/var").pop();
    });
}

#[test]
fn a_huge_num_envs_is_refused_before_allocating() {
    // Aborted on allocation failure.
    refused("num_envs 1e9", "num_envs", |v| {
        v["config"]["num_envs"] = json!(1_000_000_000u64);
    });
    refused("rollout_steps 2^40", "rollout_steps", |v| {
        v["config"]["rollout_steps"] = json!(1u64 << 40);
    });
}

#[test]
fn omega_and_counters_are_checked() {
    refused("omega short", "omega", |v| {
        array(v, "/omega").pop();
    });
    refused("omega off the simplex", "omega", |v| {
        array(v, "/omega")[0] = json!(5.0);
    });
    refused("steps not whole rollouts", "steps", |v| {
        v["steps"] = json!(65);
    });
    refused("steps at the u64 limit", "steps", |v| {
        v["steps"] = json!(u64::MAX);
    });
}

#[test]
fn non_finite_numbers_are_refused() {
    // 1e39 is beyond f32: the parser refuses it (an f32 field is read as
    // an f32, `float_roundtrip`), so no infinity reaches the checks below.
    refused("actor param 1e39", "number out of range", |v| {
        array(v, "/learner/actor/mlp/params")[3] = json!(1e39);
    });
    refused("adam v negative", "learner.critic_opt.v", |v| {
        array(v, "/learner/critic_opt/v")[0] = json!(-1.0);
    });
    refused("obs_rms count negative", "obs_rms.count", |v| {
        v["obs_rms"]["count"] = json!(-3.0);
    });
}

/// JSON pointers of every array and every scalar outside an array.
fn targets(v: &Value, at: String, arrays: &mut Vec<String>, scalars: &mut Vec<String>) {
    match v {
        Value::Array(items) => {
            arrays.push(at.clone());
            // Nested arrays (the RNG's seed) are targets too.
            for (i, item) in items.iter().enumerate() {
                if !item.is_number() {
                    targets(item, format!("{at}/{i}"), arrays, scalars);
                }
            }
        }
        Value::Object(map) => {
            for (k, item) in map {
                targets(item, format!("{at}/{k}"), arrays, scalars);
            }
        }
        _ => scalars.push(at),
    }
}

/// A replacement number: small, boundary, huge, negative, fractional or another type.
fn odd_value(s: &mut ChaCha8Rng, old: &Value) -> Value {
    let old_num = old.as_f64().unwrap_or(1.0);
    match s.random_range(0..10) {
        0 => json!(0),
        1 => json!(-1),
        2 => json!(1_000_000_000u64),
        3 => json!(u64::MAX),
        4 => json!(1e39),
        5 => json!(-old_num),
        6 => json!(old_num * 2.0 + 1.0),
        7 => json!(old_num + 0.5),
        8 => Value::Null,
        _ => json!("x"),
    }
}

/// One random mutation of `v`, described.
fn mutate(s: &mut ChaCha8Rng, v: &mut Value, arrays: &[String], scalars: &[String]) -> String {
    if s.random_range(0..4) == 0 {
        let p = &scalars[s.random_range(0..scalars.len().max(1))];
        let old = v.pointer(p).cloned().unwrap_or(Value::Null);
        let new = odd_value(s, &old);
        let desc = format!("{p}: {old} → {new}");
        if let Some(x) = v.pointer_mut(p) {
            *x = new;
        }
        return desc;
    }
    let p = &arrays[s.random_range(0..arrays.len().max(1))];
    let choice = s.random_range(0..5);
    let r = s.next_u64();
    let Some(a) = v.pointer_mut(p).and_then(Value::as_array_mut) else {
        return format!("{p}: gone");
    };
    if a.is_empty() {
        a.push(json!(1));
        return format!("{p}: one entry added to an empty array");
    }
    let i = (r % a.len() as u64) as usize;
    match choice {
        0 => {
            a.remove(i);
            format!("{p}[{i}] deleted")
        }
        1 => {
            let x = a[i].clone();
            a.insert(i, x);
            format!("{p}[{i}] duplicated")
        }
        2 => {
            a.truncate(i);
            format!("{p} truncated to {i}")
        }
        3 => {
            let old = a[i].clone();
            a[i] = odd_value(s, &old);
            format!("{p}[{i}]: {old} → {}", a[i])
        }
        _ => {
            a.clear();
            format!("{p} emptied")
        }
    }
}

/// 3000 seeded mutations (one, two or three at a time) and 300 truncations of
/// the serialised text: each must resume or be refused, never panic. The
/// counts of both outcomes are checked too, so a test that refused (or
/// accepted) everything would not pass unnoticed.
#[test]
fn random_mutations_never_panic() {
    let base = valid_checkpoint_with_best();
    let (mut arrays, mut scalars) = (Vec::new(), Vec::new());
    targets(&base, String::new(), &mut arrays, &mut scalars);
    let mut s = ChaCha8Rng::seed_from_u64(17);
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..3000 {
        let mut v = base.clone();
        let descs: Vec<String> = (0..1 + s.random_range(0..3))
            .map(|_| mutate(&mut s, &mut v, &arrays, &scalars))
            .collect();
        let bytes = serde_json::to_vec(&v).unwrap();
        match try_resume(&bytes) {
            Ok(Outcome::Accepted) => accepted += 1,
            Ok(Outcome::Refused(_)) => refused += 1,
            Err(panic) => panic!("mutation {case} ({descs:?}) panicked: {panic}"),
        }
    }
    let text = serde_json::to_vec(&base).unwrap();
    for case in 0..300 {
        let cut = s.random_range(0..text.len().max(1));
        match try_resume(&text[..cut]) {
            Ok(Outcome::Refused(_)) => refused += 1,
            Ok(Outcome::Accepted) => panic!("truncation {case} at {cut} accepted"),
            Err(panic) => panic!("truncation {case} at {cut} panicked: {panic}"),
        }
    }
    assert!(
        accepted > 100 && refused > 1000,
        "accepted {accepted}, refused {refused}"
    );
}

/// Random finite f64 values of every kind the checkpoint holds: uniform in
/// [0, 400) (HVs and returns of the small envs), near 1 (variances, Adam),
/// random bit patterns (any magnitude, subnormals included) and exact zeros.
fn random_f64(s: &mut ChaCha8Rng) -> f64 {
    loop {
        let x = match s.random_range(0..4) {
            0 => s.random_range(0.0..400.0),
            1 => 1.0 + s.random_range(-1e-3..1e-3),
            2 => f64::from_bits(s.next_u64()),
            _ => [0.0, -0.0, f64::MIN_POSITIVE / 3.0, f64::MAX][s.random_range(0..4)],
        };
        if x.is_finite() {
            return x;
        }
    }
}

/// The text of one f64 as `serde_json` writes it reads back as the same bits
/// (issue 27: without `float_roundtrip`, 21,854 of 200,000 values in
/// [0, 400) came back one ULP low, e.g. 3150909.0353456642).
#[test]
fn an_f64_written_as_json_reads_back_bit_exact() {
    let mut s = ChaCha8Rng::seed_from_u64(27);
    let mut wrong = Vec::new();
    for k in 0..400_000 {
        let x = if k < 200_000 {
            s.random_range(0.0..400.0)
        } else {
            random_f64(&mut s)
        };
        let text = serde_json::to_string(&x).unwrap();
        let back: f64 = serde_json::from_str(&text).unwrap();
        if back.to_bits() != x.to_bits() {
            wrong.push((x, text, k));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of 400,000 values ({} of the 200,000 uniform in [0, 400)) read back differently, e.g. {:?}",
        wrong.len(),
        wrong.iter().filter(|(_, _, k)| *k < 200_000).count(),
        &wrong[..wrong.len().min(3)]
    );
    let known = 3150909.0353456642f64;
    let back: f64 = serde_json::from_str(&serde_json::to_string(&known).unwrap()).unwrap();
    assert_eq!(
        back.to_bits(),
        known.to_bits(),
        "{known} read back as {back}"
    );
}

/// Every float a checkpoint stores (f64 and f32 alike: the config, the
/// networks, Adam's moments, both normalisers, ω, the best value) is
/// replaced by a random value of its type; the checkpoint is read, written,
/// read and written again, and the two texts must be identical. `serde_json`
/// writes the shortest text that names a float, so equal texts mean equal
/// bits.
#[test]
fn every_float_the_checkpoint_stores_reads_back_bit_exact() {
    /// JSON pointers of every float.
    fn floats(v: &Value, at: String, out: &mut Vec<String>) {
        match v {
            Value::Number(n) if n.is_f64() => out.push(at),
            Value::Array(items) => {
                for (i, x) in items.iter().enumerate() {
                    floats(x, format!("{at}/{i}"), out)
                }
            }
            Value::Object(map) => {
                for (k, x) in map {
                    floats(x, format!("{at}/{k}"), out)
                }
            }
            _ => {}
        }
    }
    let read_write = |text: &[u8]| -> Vec<u8> {
        serde_json::to_vec(&Checkpoint::from_json(text).unwrap()).unwrap()
    };
    let mut s = ChaCha8Rng::seed_from_u64(2027);
    let mut with_best_gaussian = valid_gaussian_checkpoint();
    with_best_gaussian["best"] = valid_checkpoint_with_best()["best"].clone();
    let mut count = 0;
    for base in [valid_checkpoint_with_best(), with_best_gaussian] {
        let mut at = Vec::new();
        floats(&base, String::new(), &mut at);
        // Which are f32: 0.1000000001 comes back as 0.1.
        let mut probe = base.clone();
        at.iter()
            .for_each(|p| *probe.pointer_mut(p).unwrap() = json!(0.1000000001));
        let probe: Value =
            serde_json::from_slice(&read_write(&serde_json::to_vec(&probe).unwrap())).unwrap();
        let is_f32: Vec<bool> = at
            .iter()
            .map(|p| probe.pointer(p) != Some(&json!(0.1000000001)))
            .collect();
        assert!(is_f32.iter().any(|&b| b) && is_f32.iter().any(|&b| !b));
        for _ in 0..20 {
            let mut v = base.clone();
            for (p, &f32_field) in at.iter().zip(&is_f32) {
                let x = loop {
                    let x = random_f64(&mut s);
                    if !f32_field || (x as f32).is_finite() {
                        break x;
                    }
                };
                *v.pointer_mut(p).unwrap() = json!(x);
                count += 1;
            }
            // `v`'s numbers are exact f64s: the first text is exactly them.
            let text = read_write(&serde_json::to_vec(&v).unwrap());
            let again = read_write(&text);
            if text != again {
                let at = text
                    .iter()
                    .zip(&again)
                    .position(|(a, b)| a != b)
                    .unwrap_or(0);
                let around = |t: &[u8]| {
                    let end = (at + 40).min(t.len());
                    String::from_utf8_lossy(&t[at.saturating_sub(60)..end]).into_owned()
                };
                panic!(
                    "a float changed on the way through checkpoint.json:\n  written {}\n  re-read {}",
                    around(&text),
                    around(&again)
                );
            }
        }
    }
    assert!(count > 20_000, "only {count} floats randomised");
}
