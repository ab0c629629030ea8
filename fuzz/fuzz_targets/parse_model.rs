//! Any byte string: the reader returns Ok or Err, never panics; whatever it
//! accepts can be evaluated (on inputs taken from the same bytes) without a
//! panic, and re-encodes to the same bytes.
//!
//! A mutated file almost never keeps a valid CRC, so each input is also tried
//! with its trailer recomputed: that reaches the header and content checks
//! behind the checksum. Seed corpus: `bash fuzz/seed_corpus.sh`.
#![no_main]

use d3po_infer::Policy;
use d3po_infer::format::{CHECKSUM_LEN, ModelFile, crc32, write_model};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    check(data);
    if data.len() >= CHECKSUM_LEN {
        let mut fixed = data.to_vec();
        let body = fixed.len() - CHECKSUM_LEN;
        let crc = crc32(&fixed[..body]).to_le_bytes();
        fixed[body..].copy_from_slice(&crc);
        check(&fixed);
    }
});

fn check(data: &[u8]) {
    let Ok(file) = ModelFile::parse(data) else { return };
    let mut params = vec![0f32; file.layout.param_count()];
    file.copy_params(&mut params).expect("parsed file copies");
    let mut again = vec![0u8; data.len()];
    let n = write_model(&file.header, &params, &mut again).expect("parsed file re-encodes");
    assert_eq!(&again[..n], data);
    let policy = Policy::new(file.layout, &params).expect("parsed params bind");
    let obs: Vec<f32> = (0..policy.obs_dim()).map(|i| data[i % data.len()] as f32 / 16.0 - 8.0).collect();
    let pref: Vec<f32> = (0..policy.pref_dim()).map(|i| data[(i * 7) % data.len()] as f32).collect();
    let mut out = vec![0f32; policy.action_len()];
    let _ = policy.act(&obs, &pref, &mut out);
    let noise: Vec<f32> = (0..policy.noise_len()).map(|i| data[(i * 13) % data.len()] as f32 / 256.0).collect();
    let _ = policy.sample(&obs, &pref, &noise, &mut out);
}
