//! The blackboard value: one preference update as plain `u32` words.
//!
//! A `[u32; N]` array is already `ZeroCopySend` in iceoryx2, so no derive
//! (and no `unsafe impl`) is needed in this crate. The layout is fixed and
//! versioned by the first word, so a process that opened the same service
//! name with some other 20-word payload is detected instead of misread.

use crate::error::Error;
use crate::limits::MAX_PREF_DIM;
use crate::preference::Preference;

/// `D3P1` little-endian: magic + wire version 1.
const MAGIC: u32 = u32::from_le_bytes(*b"D3P1");
/// Words: magic, seq low, seq high, dim, then `MAX_PREF_DIM` f32 bit patterns.
pub(crate) const WORDS: usize = 4 + MAX_PREF_DIM;

/// The raw value stored in the blackboard.
pub(crate) type Wire = [u32; WORDS];

/// The value the service is created with: sequence 0 means "nothing published yet".
pub(crate) const EMPTY: Wire = {
    let mut w = [0u32; WORDS];
    w[0] = MAGIC;
    w
};

/// Encodes a checked preference with its sequence number.
pub(crate) fn encode(seq: u64, pref: &Preference) -> Wire {
    let mut w = EMPTY;
    w[1] = seq as u32;
    w[2] = (seq >> 32) as u32;
    w[3] = pref.dim() as u32;
    for (slot, v) in w[4..].iter_mut().zip(pref.as_slice()) {
        *slot = v.to_bits();
    }
    w
}

/// The sequence number of a wire value (0 if it is not one of ours).
pub(crate) fn seq(w: &Wire) -> u64 {
    if w[0] != MAGIC {
        return 0;
    }
    u64::from(w[1]) | (u64::from(w[2]) << 32)
}

/// What a wire value decodes to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Decoded {
    /// Sequence 0: the service exists but nobody has published.
    Empty,
    /// A valid preference (re-checked: the reader trusts no writer).
    Valid(u64, Preference),
    /// A value that fails the checks; the error says why.
    Invalid(u64, Error),
}

/// Decodes and re-validates a wire value.
pub(crate) fn decode(w: &Wire) -> Decoded {
    let seq = seq(w);
    if w[0] != MAGIC {
        return Decoded::Invalid(seq, Error::BadMagic);
    }
    if seq == 0 {
        return Decoded::Empty;
    }
    let dim = w[3] as usize;
    if dim == 0 || dim > MAX_PREF_DIM {
        return Decoded::Invalid(
            seq,
            Error::PrefDimOutOfRange {
                found: dim,
                max: MAX_PREF_DIM,
            },
        );
    }
    let mut raw = [0f32; MAX_PREF_DIM];
    for (v, &bits) in raw.iter_mut().zip(&w[4..]) {
        *v = f32::from_bits(bits);
    }
    match Preference::new(&raw[..dim]) {
        Ok(p) => Decoded::Valid(seq, p),
        Err(e) => Decoded::Invalid(seq, e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_rejects() {
        let p = Preference::new(&[0.2, 0.3, 0.5]).unwrap();
        let w = encode(0x1_0000_0007, &p);
        assert_eq!(seq(&w), 0x1_0000_0007);
        assert_eq!(decode(&w), Decoded::Valid(0x1_0000_0007, p));
        assert_eq!(decode(&EMPTY), Decoded::Empty);

        // A writer that bypassed the checks: NaN entry.
        let mut bad = w;
        bad[5] = f32::NAN.to_bits();
        assert_eq!(
            decode(&bad),
            Decoded::Invalid(0x1_0000_0007, Error::PrefNonFinite { index: 1 })
        );
        let mut bad = w;
        bad[3] = 17;
        assert!(matches!(
            decode(&bad),
            Decoded::Invalid(_, Error::PrefDimOutOfRange { found: 17, .. })
        ));
        let mut bad = w;
        bad[0] = 0;
        assert_eq!(decode(&bad), Decoded::Invalid(0, Error::BadMagic));
        let mut bad = w;
        for v in &mut bad[4..7] {
            *v = 0f32.to_bits();
        }
        assert_eq!(
            decode(&bad),
            Decoded::Invalid(0x1_0000_0007, Error::PrefZero)
        );
    }
}
