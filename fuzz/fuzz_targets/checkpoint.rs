//! Any byte string as `checkpoint.json`: parsing and resuming return Ok or
//! Err, never panic or abort; a checkpoint that resumes can be exported and
//! trained one more update without a panic.
//!
//! Only native envs are resumed (a mutated env id must not start Python
//! workers in the fuzz loop). Seed corpus: a real checkpoint, e.g.
//! `d3po-train train --env deep-sea-treasure-v0 --steps 128 --set num_envs=2
//! --set rollout_steps=32 --set hidden=[8] --out /tmp/c` and copy
//! `/tmp/c/checkpoint.json` into `corpus/checkpoint/`.
#![no_main]

use d3po_train::algo::checkpoint::Checkpoint;
use d3po_train::algo::trainer::Trainer;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(ckpt) = Checkpoint::from_json(data) else { return };
    if !d3po_train::env::ids().contains(&ckpt.env_id.as_str()) {
        return;
    }
    let Ok(mut trainer) = Trainer::resume(ckpt) else { return };
    let _ = trainer.export();
    // One update, if it is small (a mutated config may ask for 4096 × 1024
    // steps × 1000 epochs: valid, but minutes per input).
    if trainer.cfg.batch_size() * trainer.cfg.epochs <= 1 << 14 {
        let _ = trainer.iterate();
    }
});
