//! The parts of the zip format the NPZ writer and reader share: record
//! signatures, the fixed timestamp, and little-endian field access.

/// Signature of a local file header.
pub(super) const LOCAL_SIG: u32 = 0x0403_4b50;
/// Signature of a central directory entry.
pub(super) const CENTRAL_SIG: u32 = 0x0201_4b50;
/// Signature of the end-of-central-directory record.
pub(super) const END_SIG: u32 = 0x0605_4b50;
/// 1980-01-01 00:00, the zip epoch (fixed so files are reproducible).
pub(super) const DOS_DATE: u16 = (1 << 5) | 1;
/// Midnight, with [`DOS_DATE`].
pub(super) const DOS_TIME: u16 = 0;

/// The little-endian `u16` at byte `i` of `b`.
pub(super) fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}
/// The little-endian `u32` at byte `i` of `b`.
pub(super) fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}
