//! Uncompressed NPZ files: a zip archive (method "stored", CRC-32 checked, no
//! zip64) of `.npy` v1.0 arrays, as `numpy.savez` writes them, plus any other
//! members (e.g. `meta.json`). `numpy.load` reads the arrays; other members
//! come back from it as raw bytes.
//!
//! Supported dtypes: little-endian `<f4`, `<f8`, `<u4`, `<i8` and `|u1`, C
//! order, any shape (the case file uses `(n,)` and `(n, 3)`).
//!
//! - `writer`: [`NpzWriter`], member by member to a temporary file;
//! - `reader`: [`NpzReader`], the zip directory and CRC-checked members;
//! - `npy`: the `.npy` array header and the element types ([`Dtype`],
//!   [`Element`]);
//! - `zip`: the zip record signatures and little-endian field access they
//!   share;
//! - `error`: [`NpzError`].

mod error;
mod npy;
mod reader;
mod writer;
mod zip;

pub use error::NpzError;
pub use npy::{npy_header, Dtype, Element, NpyInfo};
pub use reader::NpzReader;
pub use writer::NpzWriter;
