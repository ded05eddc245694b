//! `.npy` v1.0 arrays: element types, the header written before the data,
//! and the parser of the header numpy writes.

/// Element types of `.npy` arrays this module reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    /// `<f4`
    F32,
    /// `<f8`
    F64,
    /// `<u4`
    U32,
    /// `<i8`
    I64,
    /// `|u1`
    U8,
}

impl Dtype {
    /// The numpy `descr` string.
    pub fn descr(self) -> &'static str {
        match self {
            Dtype::F32 => "<f4",
            Dtype::F64 => "<f8",
            Dtype::U32 => "<u4",
            Dtype::I64 => "<i8",
            Dtype::U8 => "|u1",
        }
    }

    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Dtype::F32 | Dtype::U32 => 4,
            Dtype::F64 | Dtype::I64 => 8,
            Dtype::U8 => 1,
        }
    }

    pub(super) fn from_descr(d: &str) -> Option<Dtype> {
        Some(match d {
            "<f4" => Dtype::F32,
            "<f8" => Dtype::F64,
            "<u4" => Dtype::U32,
            "<i8" => Dtype::I64,
            "|u1" | "<u1" | "u1" => Dtype::U8,
            _ => return None,
        })
    }
}

/// Element types that can be stored in an NPZ array.
pub trait Element: Copy {
    /// The dtype.
    const DTYPE: Dtype;
    /// Append the little-endian bytes of `self`.
    fn put(self, out: &mut Vec<u8>);
    /// Read one element from exactly `DTYPE.size()` little-endian bytes.
    fn get(bytes: &[u8]) -> Self;
}

macro_rules! element {
    ($t:ty, $d:expr) => {
        impl Element for $t {
            const DTYPE: Dtype = $d;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn get(bytes: &[u8]) -> Self {
                <$t>::from_le_bytes(bytes.try_into().expect("element size"))
            }
        }
    };
}
element!(f32, Dtype::F32);
element!(f64, Dtype::F64);
element!(u32, Dtype::U32);
element!(i64, Dtype::I64);
element!(u8, Dtype::U8);

/// Magic bytes that open every `.npy` array.
pub(super) const NPY_MAGIC: &[u8] = b"\x93NUMPY";

/// The `.npy` v1.0 header for `dtype` and `shape`, padded to 64 bytes.
pub fn npy_header(dtype: Dtype, shape: &[usize]) -> Vec<u8> {
    let shape_txt = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {shape_txt}, }}",
        dtype.descr()
    );
    let unpadded = NPY_MAGIC.len() + 2 + 2 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let header_len = dict.len() + pad + 1;
    let mut out = Vec::with_capacity(unpadded + pad);
    out.extend_from_slice(NPY_MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header_len as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    out
}

/// A parsed `.npy` array header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NpyInfo {
    /// The dtype's `descr` as written.
    pub descr: String,
    /// The shape.
    pub shape: Vec<usize>,
}

/// Parse the Python dict literal of a `.npy` header.
pub(super) fn parse_npy_dict(header: &str) -> Result<NpyInfo, String> {
    let h = header.trim();
    let inner = h
        .strip_prefix('{')
        .and_then(|s| s.strip_suffix('}'))
        .ok_or_else(|| format!("header {h:?} is not a dict"))?;
    let value_of = |key: &str| -> Result<&str, String> {
        let k1 = format!("'{key}'");
        let k2 = format!("\"{key}\"");
        let at = inner
            .find(&k1)
            .map(|i| i + k1.len())
            .or_else(|| inner.find(&k2).map(|i| i + k2.len()))
            .ok_or_else(|| format!("header lacks {key:?}"))?;
        let rest = inner[at..].trim_start();
        rest.strip_prefix(':')
            .map(str::trim_start)
            .ok_or_else(|| format!("no ':' after {key:?}"))
    };
    let d = value_of("descr")?;
    let quote = d.chars().next().filter(|c| *c == '\'' || *c == '"');
    let descr = quote
        .and_then(|q| d[1..].find(q).map(|e| d[1..1 + e].to_string()))
        .ok_or_else(|| "descr is not a string (structured dtypes are not supported)".to_string())?;
    let f = value_of("fortran_order")?;
    if f.starts_with("True") {
        return Err("Fortran-ordered arrays are not supported".into());
    }
    if !f.starts_with("False") {
        return Err("fortran_order is neither True nor False".into());
    }
    let s = value_of("shape")?;
    let close = s
        .find(')')
        .filter(|_| s.starts_with('('))
        .ok_or_else(|| "shape is not a tuple".to_string())?;
    let shape = s[1..close]
        .split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.trim_end_matches('L')
                .parse::<usize>()
                .map_err(|_| format!("shape entry {t:?} is not a size"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(NpyInfo { descr, shape })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::npz::zip::u16_at;

    #[test]
    fn header_is_padded_and_parses_back() {
        for shape in [vec![0], vec![7], vec![12345, 3], vec![2, 3, 4]] {
            let h = npy_header(Dtype::F32, &shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(*h.last().unwrap(), b'\n');
            let len = u16_at(&h, 8) as usize;
            assert_eq!(10 + len, h.len());
            let info = parse_npy_dict(std::str::from_utf8(&h[10..]).unwrap()).unwrap();
            assert_eq!(info.descr, "<f4");
            assert_eq!(info.shape, shape);
        }
        assert_eq!(
            std::str::from_utf8(&npy_header(Dtype::U32, &[5])[10..])
                .unwrap()
                .trim_end(),
            "{'descr': '<u4', 'fortran_order': False, 'shape': (5,), }"
        );
    }

    #[test]
    fn dict_parser_accepts_numpy_variants_and_refuses_others() {
        let info =
            parse_npy_dict("{\"descr\": \"<f8\", \"fortran_order\": False, \"shape\": (3L, 2L)}")
                .unwrap();
        assert_eq!(info.shape, vec![3, 2]);
        let scalar =
            parse_npy_dict("{'descr': '<i8', 'fortran_order': False, 'shape': (), }").unwrap();
        assert!(scalar.shape.is_empty());
        assert!(
            parse_npy_dict("{'descr': '<f4', 'fortran_order': True, 'shape': (3,), }")
                .unwrap_err()
                .contains("Fortran")
        );
        assert!(parse_npy_dict(
            "{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (3,), }"
        )
        .is_err());
        assert!(parse_npy_dict("{'fortran_order': False, 'shape': (3,), }").is_err());
    }
}
