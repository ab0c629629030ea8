use super::header::Header;
use super::layout::Layout;
use super::{CHECKSUM_LEN, FORMAT_VERSION, MAGIC, PREAMBLE_LEN, crc32, param_offset};
use crate::error::Error;
use crate::limits::{MAX_HEADER_LEN, MAX_PARAMS};

/// A model file whose every byte has been validated: magic, version, sizes
/// (with overflow checks), exact length, checksum, header, finite parameters.
#[derive(Clone, Copy, Debug)]
pub struct ModelFile<'a> {
    /// The decoded header.
    pub header: Header<'a>,
    /// Where each array lives in the parameter blob.
    pub layout: Layout,
    params: &'a [u8],
}

fn u16_at(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes[at], bytes[at + 1]])
}
fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

impl<'a> ModelFile<'a> {
    /// Parses and validates a complete model file.
    ///
    /// Checks run cheapest-first, so the error names the first thing wrong:
    /// length of the preamble, magic, version, reserved bits, declared sizes,
    /// exact file length, checksum, header, layout, parameter values.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, Error> {
        let len = bytes.len();
        if len < PREAMBLE_LEN + CHECKSUM_LEN {
            // Say "bad magic" for short non-model inputs rather than "truncated".
            let n = len.min(MAGIC.len());
            if bytes[..n] != MAGIC[..n] {
                return Err(Error::BadMagic);
            }
            return Err(Error::Truncated {
                needed: PREAMBLE_LEN + CHECKSUM_LEN,
                len,
            });
        }
        if bytes[..4] != MAGIC {
            return Err(Error::BadMagic);
        }
        let version = u16_at(bytes, 4);
        if version != FORMAT_VERSION {
            return Err(Error::UnsupportedVersion {
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        if u16_at(bytes, 6) != 0 {
            return Err(Error::ReservedNotZero);
        }
        let header_len = u32_at(bytes, 8) as usize;
        if header_len == 0 || header_len > MAX_HEADER_LEN {
            return Err(Error::DimOutOfRange {
                what: "header length",
                value: header_len as u64,
                max: MAX_HEADER_LEN as u64,
            });
        }
        let param_count = u32_at(bytes, 12) as usize;
        if param_count > MAX_PARAMS {
            return Err(Error::DimOutOfRange {
                what: "parameter count",
                value: param_count as u64,
                max: MAX_PARAMS as u64,
            });
        }
        // Bounded above, so no overflow: ≤ 16 + 4096 + 15 + 4·2^24 + 4.
        let params_at = param_offset(header_len);
        let expected = params_at + 4 * param_count + CHECKSUM_LEN;
        if len < expected {
            return Err(Error::Truncated {
                needed: expected,
                len,
            });
        }
        if len > expected {
            return Err(Error::TrailingBytes { expected, len });
        }
        let body = &bytes[..len - CHECKSUM_LEN];
        let stored = u32_at(bytes, len - CHECKSUM_LEN);
        let computed = crc32(body);
        if stored != computed {
            return Err(Error::ChecksumMismatch { stored, computed });
        }

        let header_bytes = &bytes[PREAMBLE_LEN..PREAMBLE_LEN + header_len];
        let (header, rest): (Header<'a>, _) =
            postcard::take_from_bytes(header_bytes).map_err(|_| Error::HeaderMalformed)?;
        if !rest.is_empty() {
            return Err(Error::HeaderTrailingBytes);
        }
        if bytes[PREAMBLE_LEN + header_len..params_at]
            .iter()
            .any(|&b| b != 0)
        {
            return Err(Error::ReservedNotZero);
        }
        let layout = Layout::from_header(&header)?;
        if layout.param_count() != param_count {
            return Err(Error::ParamCount {
                expected: layout.param_count(),
                found: param_count,
            });
        }
        let params = &bytes[params_at..params_at + 4 * param_count];
        let file = ModelFile {
            header,
            layout,
            params,
        };
        layout.check_params(|i| file.param(i))?;
        Ok(file)
    }

    /// Parameter `i` of the blob (0.0 past the end).
    pub fn param(&self, i: usize) -> f32 {
        match self.params.get(4 * i..4 * i + 4) {
            Some(&[a, b, c, d]) => f32::from_le_bytes([a, b, c, d]),
            _ => 0.0,
        }
    }

    /// The raw little-endian parameter bytes.
    pub fn param_bytes(&self) -> &'a [u8] {
        self.params
    }

    /// Copies the parameters into `out` (exactly `layout.param_count()` long).
    pub fn copy_params(&self, out: &mut [f32]) -> Result<(), Error> {
        let n = self.layout.param_count();
        if out.len() != n {
            return Err(Error::BufferTooSmall {
                needed: n,
                len: out.len(),
            });
        }
        for (dst, src) in out.iter_mut().zip(self.params.chunks_exact(4)) {
            *dst = f32::from_le_bytes([src[0], src[1], src[2], src[3]]);
        }
        Ok(())
    }

    /// Borrows the parameters as `f32` without copying. Needs a little-endian
    /// target and the blob 4-byte aligned in memory (true for files embedded
    /// with [`include_model!`](crate::include_model) or read into a `Vec<f32>`-backed buffer).
    pub fn params_zero_copy(&self) -> Result<&'a [f32], Error> {
        if cfg!(target_endian = "big") {
            return Err(Error::Misaligned);
        }
        bytemuck::try_cast_slice(self.params).map_err(|_| Error::Misaligned)
    }
}
