use super::header::Header;
use super::layout::Layout;
use super::{CHECKSUM_LEN, FORMAT_VERSION, MAGIC, PREAMBLE_LEN, crc32, param_offset};
use crate::error::Error;
use crate::limits::MAX_HEADER_LEN;

/// Encoded size of the header, by encoding it into a stack buffer.
fn encode_header(header: &Header<'_>, buf: &mut [u8]) -> Result<usize, Error> {
    match postcard::to_slice(header, buf) {
        Ok(used) => Ok(used.len()),
        Err(_) => Err(Error::DimOutOfRange {
            what: "header length",
            value: (MAX_HEADER_LEN + 1) as u64,
            max: MAX_HEADER_LEN as u64,
        }),
    }
}

/// Bytes [`write_model`] needs for `header`.
pub fn encoded_len(header: &Header<'_>) -> Result<usize, Error> {
    let layout = Layout::from_header(header)?;
    let mut scratch = [0u8; MAX_HEADER_LEN];
    let header_len = encode_header(header, &mut scratch)?;
    Ok(param_offset(header_len) + 4 * layout.param_count() + CHECKSUM_LEN)
}

/// Encodes a model into `out` and returns the number of bytes written.
///
/// `params` is the parameter blob in [`Layout`] order (see
/// [`Layout::from_header`]); it is validated exactly as the reader will
/// validate it, so a file this writes always reads back.
pub fn write_model(header: &Header<'_>, params: &[f32], out: &mut [u8]) -> Result<usize, Error> {
    let layout = Layout::from_header(header)?;
    if params.len() != layout.param_count() {
        return Err(Error::ParamCount {
            expected: layout.param_count(),
            found: params.len(),
        });
    }
    layout.check_params(|i| params[i])?;

    let max_header = MAX_HEADER_LEN.min(out.len().saturating_sub(PREAMBLE_LEN));
    let header_len = match out.get_mut(PREAMBLE_LEN..PREAMBLE_LEN + max_header) {
        Some(region) => encode_header(header, region),
        None => Err(Error::BufferTooSmall {
            needed: PREAMBLE_LEN,
            len: out.len(),
        }),
    };
    let header_len = match header_len {
        Ok(n) => n,
        // Did not fit in `out`: report the size it needs.
        Err(_) => {
            let needed = encoded_len(header)?;
            return Err(Error::BufferTooSmall {
                needed,
                len: out.len(),
            });
        }
    };
    let params_at = param_offset(header_len);
    let total = params_at + 4 * params.len() + CHECKSUM_LEN;
    if out.len() < total {
        return Err(Error::BufferTooSmall {
            needed: total,
            len: out.len(),
        });
    }

    out[0..4].copy_from_slice(&MAGIC);
    out[4..6].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    out[6..8].copy_from_slice(&0u16.to_le_bytes());
    out[8..12].copy_from_slice(&(header_len as u32).to_le_bytes());
    out[12..16].copy_from_slice(&(params.len() as u32).to_le_bytes());
    out[PREAMBLE_LEN + header_len..params_at].fill(0);
    for (dst, p) in out[params_at..].chunks_exact_mut(4).zip(params) {
        dst.copy_from_slice(&p.to_le_bytes());
    }
    let crc = crc32(&out[..total - CHECKSUM_LEN]);
    out[total - CHECKSUM_LEN..total].copy_from_slice(&crc.to_le_bytes());
    Ok(total)
}
