//! The model file reader: round trips, every single-bit corruption, crafted
//! invalid files with a valid checksum, and property tests that no byte string
//! makes it panic.

use d3po_infer::format::{FORMAT_VERSION, Layout, ModelFile, crc32, encoded_len, write_model};
use d3po_infer::{ActionSpace, Error, Header, Squash};
use fixtures::{Shape, objective_names, random_model, random_params};
use proptest::prelude::*;

fn small_model() -> Vec<u8> {
    random_model(&Shape::continuous(3, 2, &[4], 2), 9)
}

/// Recomputes the trailing CRC so that later validation stages are reached.
fn rechecksum(bytes: &mut [u8]) {
    let n = bytes.len();
    let crc = crc32(&bytes[..n - 4]);
    bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
}

/// Encodes a header without the writer's validation (to craft bad files).
fn raw_file(header: &Header<'_>, params: &[f32]) -> Vec<u8> {
    let h = postcard::to_allocvec(header).unwrap();
    let params_at = (16 + h.len()).div_ceil(16) * 16;
    let mut out = vec![0u8; params_at + 4 * params.len() + 4];
    out[..4].copy_from_slice(b"D3PO");
    out[4..6].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    out[8..12].copy_from_slice(&(h.len() as u32).to_le_bytes());
    out[12..16].copy_from_slice(&(params.len() as u32).to_le_bytes());
    out[16..16 + h.len()].copy_from_slice(&h);
    for (i, p) in params.iter().enumerate() {
        out[params_at + 4 * i..params_at + 4 * i + 4].copy_from_slice(&p.to_le_bytes());
    }
    rechecksum(&mut out);
    out
}

#[test]
fn round_trip_preserves_header_and_weights() {
    for shape in [
        Shape::continuous(29, 9, &[64, 64], 23),
        Shape::discrete(7, 3, &[64, 64], 6),
        Shape::continuous(1, 1, &[], 1),
        Shape::continuous(4, 2, &[256, 3, 5, 9], 2),
    ] {
        let names = objective_names(shape.pref);
        let header = shape.header(&names);
        let layout = Layout::from_header(&header).unwrap();
        let params = random_params(&layout, 3, 1.0);
        let mut buf = vec![0u8; encoded_len(&header).unwrap()];
        let n = write_model(&header, &params, &mut buf).unwrap();
        assert_eq!(n, buf.len());
        let file = ModelFile::parse(&buf).unwrap();
        assert_eq!(file.header, header);
        assert_eq!(file.layout, layout);
        let mut back = vec![0f32; params.len()];
        file.copy_params(&mut back).unwrap();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            params.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(
            file.header.objective_names().collect::<Vec<_>>(),
            names.split('\n').collect::<Vec<_>>()
        );
        // Weights start 16-byte aligned within the file.
        assert_eq!((buf.len() - 4 - 4 * params.len()) % 16, 0);
    }
}

#[test]
fn every_single_bit_flip_is_rejected() {
    let good = small_model();
    assert!(ModelFile::parse(&good).is_ok());
    let mut checked = 0;
    for byte in 0..good.len() {
        for bit in 0..8 {
            let mut bad = good.clone();
            bad[byte] ^= 1 << bit;
            assert!(
                ModelFile::parse(&bad).is_err(),
                "flip of byte {byte} bit {bit} accepted"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, good.len() * 8);
}

#[test]
fn framing_errors_are_precise() {
    let good = small_model();
    let n = good.len();
    assert_eq!(
        ModelFile::parse(&[]).unwrap_err(),
        Error::Truncated { needed: 20, len: 0 }
    );
    assert_eq!(
        ModelFile::parse(b"D3").unwrap_err(),
        Error::Truncated { needed: 20, len: 2 }
    );
    assert_eq!(ModelFile::parse(b"PNG").unwrap_err(), Error::BadMagic);
    assert_eq!(
        ModelFile::parse(&good[..n - 1]).unwrap_err(),
        Error::Truncated {
            needed: n,
            len: n - 1
        }
    );
    let mut longer = good.clone();
    longer.push(0);
    assert_eq!(
        ModelFile::parse(&longer).unwrap_err(),
        Error::TrailingBytes {
            expected: n,
            len: n + 1
        }
    );
    let mut magic = good.clone();
    magic[0] = b'X';
    assert_eq!(ModelFile::parse(&magic).unwrap_err(), Error::BadMagic);
    let mut version = good.clone();
    version[4] = 2;
    assert_eq!(
        ModelFile::parse(&version).unwrap_err(),
        Error::UnsupportedVersion {
            found: 2,
            supported: 1
        }
    );
    let mut reserved = good.clone();
    reserved[7] = 1;
    assert_eq!(
        ModelFile::parse(&reserved).unwrap_err(),
        Error::ReservedNotZero
    );
    let mut huge_header = good.clone();
    huge_header[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        ModelFile::parse(&huge_header).unwrap_err(),
        Error::DimOutOfRange {
            what: "header length",
            ..
        }
    ));
    let mut huge_params = good.clone();
    huge_params[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        ModelFile::parse(&huge_params).unwrap_err(),
        Error::DimOutOfRange {
            what: "parameter count",
            ..
        }
    ));
    let mut crc = good.clone();
    crc[n - 1] ^= 0x80;
    assert!(matches!(
        ModelFile::parse(&crc).unwrap_err(),
        Error::ChecksumMismatch { .. }
    ));
}

#[test]
fn content_errors_behind_a_valid_checksum() {
    let shape = Shape::continuous(3, 2, &[4], 2);
    let names = objective_names(2);
    let header = shape.header(&names);
    let layout = Layout::from_header(&header).unwrap();
    let params = random_params(&layout, 1, 1.0);
    assert!(ModelFile::parse(&raw_file(&header, &params)).is_ok());

    let with = |f: &dyn Fn(&mut Header)| {
        let mut h = header;
        f(&mut h);
        ModelFile::parse(&raw_file(&h, &params)).unwrap_err()
    };
    assert_eq!(
        with(&|h| h.obs_dim = 0),
        Error::DimOutOfRange {
            what: "obs_dim",
            value: 0,
            max: 4096
        }
    );
    assert_eq!(
        with(&|h| h.obs_dim = u32::MAX),
        Error::DimOutOfRange {
            what: "obs_dim",
            value: u32::MAX as u64,
            max: 4096
        }
    );
    assert_eq!(
        with(&|h| h.pref_dim = 17),
        Error::DimOutOfRange {
            what: "pref_dim",
            value: 17,
            max: 16
        }
    );
    assert!(matches!(
        with(&|h| {
            h.obs_dim = 4092;
            h.pref_dim = 5
        }),
        Error::DimOutOfRange {
            what: "input dim (obs_dim + pref_dim)",
            ..
        }
    ));
    assert!(matches!(
        with(&|h| h.hidden_sizes[0] = 257),
        Error::DimOutOfRange {
            what: "hidden layer width",
            ..
        }
    ));
    assert!(matches!(
        with(&|h| h.hidden_layers = 5),
        Error::DimOutOfRange {
            what: "hidden layer count",
            ..
        }
    ));
    assert_eq!(
        with(&|h| h.hidden_sizes[2] = 3),
        Error::InvalidHeader {
            what: "unused hidden sizes must be 0"
        }
    );
    assert!(matches!(
        with(&|h| h.action = ActionSpace::Continuous {
            dim: 0,
            squash: Squash::Clip
        }),
        Error::DimOutOfRange {
            what: "action dim",
            ..
        }
    ));
    assert!(matches!(
        with(&|h| h.action = ActionSpace::Discrete { n: 1000 }),
        Error::DimOutOfRange {
            what: "number of actions",
            ..
        }
    ));
    assert!(matches!(
        with(&|h| h.obs_clip = f32::NAN),
        Error::InvalidHeader { .. }
    ));
    assert!(matches!(
        with(&|h| h.obs_clip = 0.0),
        Error::InvalidHeader { .. }
    ));
    assert!(matches!(
        with(&|h| h.obs_epsilon = -1.0),
        Error::InvalidHeader { .. }
    ));
    assert_eq!(
        with(&|h| h.objectives = "a\nb\nc"),
        Error::ObjectiveNames {
            found: 3,
            expected: 2
        }
    );
    assert_eq!(
        with(&|h| h.objectives = "a\n"),
        Error::InvalidHeader {
            what: "empty objective name"
        }
    );
    // Header consistent but the blob has a different number of parameters.
    assert_eq!(
        with(&|h| h.hidden_sizes[0] = 5),
        Error::ParamCount {
            expected: layout.param_count() + (3 + 2) + 1 + 2,
            found: layout.param_count()
        }
    );

    let bad_param = |index: usize, value: f32| {
        let mut p = params.clone();
        p[index] = value;
        ModelFile::parse(&raw_file(&header, &p)).unwrap_err()
    };
    let last = params.len() - 1;
    assert_eq!(
        bad_param(last, f32::NAN),
        Error::NonFiniteParam { index: last }
    );
    assert_eq!(
        bad_param(0, f32::INFINITY),
        Error::NonFiniteParam { index: 0 }
    );
    let var0 = layout.obs_var().start;
    assert_eq!(
        bad_param(var0, -1.0),
        Error::InvalidParam {
            what: "observation variance < 0",
            index: var0
        }
    );
    let lo = layout.action_low().start;
    assert_eq!(
        bad_param(lo, 5.0),
        Error::InvalidParam {
            what: "action low > high",
            index: lo
        }
    );

    // Non-zero padding between header and weights.
    let mut pad = raw_file(&header, &params);
    let h_len = u32::from_le_bytes([pad[8], pad[9], pad[10], pad[11]]) as usize;
    assert!(!h_len.is_multiple_of(16), "this header needs padding");
    pad[16 + h_len] = 1;
    rechecksum(&mut pad);
    assert_eq!(ModelFile::parse(&pad).unwrap_err(), Error::ReservedNotZero);
    // Garbage header bytes.
    let mut garbage = raw_file(&header, &params);
    for b in &mut garbage[16..16 + h_len] {
        *b = 0xFF;
    }
    rechecksum(&mut garbage);
    assert_eq!(
        ModelFile::parse(&garbage).unwrap_err(),
        Error::HeaderMalformed
    );
}

#[test]
fn writer_rejects_what_the_reader_would() {
    let shape = Shape::continuous(3, 2, &[4], 2);
    let names = objective_names(2);
    let header = shape.header(&names);
    let layout = Layout::from_header(&header).unwrap();
    let mut params = random_params(&layout, 1, 1.0);
    let len = encoded_len(&header).unwrap();
    let mut buf = vec![0u8; len];
    assert_eq!(
        write_model(&header, &params, &mut buf[..len - 1]),
        Err(Error::BufferTooSmall {
            needed: len,
            len: len - 1
        })
    );
    assert_eq!(
        write_model(&header, &params, &mut buf[..3]),
        Err(Error::BufferTooSmall {
            needed: len,
            len: 3
        })
    );
    assert_eq!(
        write_model(&header, &params[1..], &mut buf),
        Err(Error::ParamCount {
            expected: params.len(),
            found: params.len() - 1
        })
    );
    params[2] = f32::NAN;
    assert_eq!(
        write_model(&header, &params, &mut buf),
        Err(Error::NonFiniteParam { index: 2 })
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = ModelFile::parse(&bytes);
    }

    #[test]
    fn arbitrary_bytes_behind_a_valid_preamble_never_panic(
        header in proptest::collection::vec(any::<u8>(), 1..96),
        params in 0u32..64,
        extra in 0usize..8,
    ) {
        let params_at = (16 + header.len()).div_ceil(16) * 16;
        let mut f = vec![0u8; params_at + 4 * params as usize + 4 + extra];
        f[..4].copy_from_slice(b"D3PO");
        f[4] = 1;
        f[8..12].copy_from_slice(&(header.len() as u32).to_le_bytes());
        f[12..16].copy_from_slice(&params.to_le_bytes());
        f[16..16 + header.len()].copy_from_slice(&header);
        if extra == 0 { rechecksum(&mut f); }
        let _ = ModelFile::parse(&f);
    }

    #[test]
    fn mutated_valid_files_never_panic_and_reparse_consistently(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        fix_crc in any::<bool>(),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut f = small_model();
        for (at, value) in &edits {
            let i = at.index(f.len());
            f[i] = *value;
        }
        if fix_crc { rechecksum(&mut f); }
        if truncate { f.truncate(cut.index(f.len())); }
        if let Ok(file) = ModelFile::parse(&f) {
            // Whatever is accepted re-encodes to the same bytes.
            let mut params = vec![0f32; file.layout.param_count()];
            file.copy_params(&mut params).unwrap();
            let mut again = vec![0u8; f.len()];
            let n = write_model(&file.header, &params, &mut again).unwrap();
            prop_assert_eq!(&again[..n], &f[..]);
        }
    }

    #[test]
    fn random_valid_shapes_round_trip(
        obs in 1u32..40, pref in 1u32..6, h1 in 1u32..40, h2 in 0u32..40, out in 1u32..10, discrete in any::<bool>(), seed in any::<u64>()
    ) {
        let hidden: Vec<u32> = if h2 == 0 { vec![h1] } else { vec![h1, h2] };
        let shape = if discrete { Shape::discrete(obs, pref, &hidden, out) } else { Shape::continuous(obs, pref, &hidden, out) };
        let bytes = random_model(&shape, seed);
        let file = ModelFile::parse(&bytes).unwrap();
        prop_assert_eq!(file.header.obs_dim, obs);
        prop_assert_eq!(file.layout.output_dim(), out as usize);
    }
}

/// The doc examples' model (README, d3po-infer's docs) is what the fixture
/// generator writes for its shape and seed in the current format, so a
/// format change cannot leave the docs running against a stale file.
#[test]
fn committed_doc_example_model_is_current() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/d3po-infer/tests/data/example.d3po"
    );
    let committed = std::fs::read(path).unwrap();
    let expected = random_model(&Shape::continuous(29, 9, &[8], 23), 9);
    assert!(
        committed == expected,
        "{path} is stale; regenerate it with \
         `cargo run --example fixture_model -- d3po-infer/tests/data/example.d3po 29 9 8 23 continuous 9`"
    );
    assert!(ModelFile::parse(&committed).is_ok());
}
