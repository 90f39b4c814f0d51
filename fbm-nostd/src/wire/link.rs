//! Framing: postcard, CRC-32 and COBS between zero delimiters; and the receiving side, which
//! finds packets in a byte stream, reports damaged ones and resynchronises on the next zero.

use super::{LinkFault, Packet, MAX_ENCODED, MAX_PACKET};

/// CRC-32 (ISO-HDLC, as zlib and Ethernet use).
const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Encodes `packet` into `out`: a zero, the COBS bytes of (postcard ‖ CRC-32 LE), a zero.
/// Returns the length written.
pub fn encode(packet: &Packet, out: &mut [u8; MAX_ENCODED]) -> Result<usize, LinkFault> {
    let mut raw = [0u8; MAX_PACKET + 4];
    let len = postcard::to_slice(packet, &mut raw[..MAX_PACKET])
        .map_err(|_| LinkFault::Overlong)?
        .len();
    let crc = CRC.checksum(&raw[..len]).to_le_bytes();
    let body = raw.get_mut(len..len + 4).ok_or(LinkFault::Overlong)?;
    body.copy_from_slice(&crc);
    out[0] = 0;
    let n = cobs::try_encode(&raw[..len + 4], &mut out[1..MAX_ENCODED - 1])
        .map_err(|_| LinkFault::Overlong)?;
    *out.get_mut(n + 1).ok_or(LinkFault::Overlong)? = 0;
    Ok(n + 2)
}

/// Finds packets in a byte stream, one byte at a time, in bounded memory.
#[derive(Debug)]
pub struct Decoder {
    buf: heapless::Vec<u8, MAX_ENCODED>,
    overlong: bool,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: heapless::Vec::new(),
            overlong: false,
        }
    }

    /// Takes one byte; at a delimiter returns the packet that ended, or what was wrong with it.
    /// Bytes between two delimiters belong to one packet; a damaged packet costs only itself.
    pub fn push(&mut self, byte: u8) -> Option<Result<Packet, LinkFault>> {
        if byte != 0 {
            if self.buf.push(byte).is_err() {
                self.overlong = true;
            }
            return None;
        }
        let overlong = core::mem::replace(&mut self.overlong, false);
        if overlong {
            self.buf.clear();
            return Some(Err(LinkFault::Overlong));
        }
        if self.buf.is_empty() {
            return None;
        }
        let result = decode(&self.buf);
        self.buf.clear();
        Some(result)
    }
}

/// One packet from its COBS bytes (no delimiters).
fn decode(cobs_bytes: &[u8]) -> Result<Packet, LinkFault> {
    let mut raw = [0u8; MAX_ENCODED];
    let n = cobs::decode(cobs_bytes, &mut raw)
        .map_err(|_| LinkFault::Cobs)?
        .frame_size();
    if n < 5 {
        return Err(LinkFault::Crc);
    }
    let (body, crc) = raw[..n].split_at(n - 4);
    let want = u32::from_le_bytes([crc[0], crc[1], crc[2], crc[3]]);
    if CRC.checksum(body) != want {
        return Err(LinkFault::Crc);
    }
    match postcard::take_from_bytes::<Packet>(body) {
        Ok((p, [])) => Ok(p),
        _ => Err(LinkFault::Decode),
    }
}
