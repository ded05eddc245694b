//! Byte cursor shared by the text (and mixed text/binary) readers.
//!
//! The cursor only tracks a byte offset; line numbers are computed on demand
//! (when an error is reported), so the hot path costs nothing for them.

/// 1-based line number of byte offset `pos` in `buf`.
pub(crate) fn line_of(buf: &[u8], pos: usize) -> usize {
    let end = pos.min(buf.len());
    1 + buf[..end].iter().filter(|&&b| b == b'\n').count()
}

/// Printable excerpt of a token for error messages (at most 40 characters).
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(&tok[..tok.len().min(40)]).into_owned();
    if tok.len() > 40 {
        format!("{s}...")
    } else {
        s
    }
}

/// Parse a decimal float token (accepts `nan`/`inf`, which callers reject
/// where coordinates must be finite).
pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// Parse a signed decimal integer token.
pub(crate) fn parse_i64(tok: &[u8]) -> Option<i64> {
    std::str::from_utf8(tok).ok()?.parse::<i64>().ok()
}

/// Parse an unsigned decimal integer token.
pub(crate) fn parse_u64(tok: &[u8]) -> Option<u64> {
    std::str::from_utf8(tok).ok()?.parse::<u64>().ok()
}

/// A forward-only cursor over a byte buffer.
#[derive(Debug, Clone)]
pub(crate) struct Cursor<'a> {
    /// The whole input.
    pub buf: &'a [u8],
    /// Current byte offset.
    pub pos: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `buf`, past a UTF-8 byte-order mark if any.
    pub fn new(buf: &'a [u8]) -> Self {
        let pos = if buf.starts_with(&[0xEF, 0xBB, 0xBF]) {
            3
        } else {
            0
        };
        Cursor { buf, pos }
    }

    /// Bytes left after the cursor.
    pub fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }

    /// Skip ASCII whitespace.
    pub fn skip_ws(&mut self) {
        while self.pos < self.buf.len() && self.buf[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    /// The next whitespace-separated token and its start offset.
    pub fn token(&mut self) -> Option<(usize, &'a [u8])> {
        self.skip_ws();
        let start = self.pos;
        while self.pos < self.buf.len() && !self.buf[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if self.pos > start {
            Some((start, &self.buf[start..self.pos]))
        } else {
            None
        }
    }

    /// The rest of the current line (without the line break, trimmed); the
    /// cursor moves past the line break.
    pub fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos;
        while self.pos < self.buf.len() && self.buf[self.pos] != b'\n' {
            self.pos += 1;
        }
        let line = &self.buf[start..self.pos];
        if self.pos < self.buf.len() {
            self.pos += 1;
        }
        line.trim_ascii()
    }

    /// The next non-blank line (trimmed) and its start offset.
    pub fn next_line(&mut self) -> Option<(usize, &'a [u8])> {
        self.skip_ws();
        if self.pos >= self.buf.len() {
            return None;
        }
        let start = self.pos;
        Some((start, self.rest_of_line()))
    }

    /// Move past the end of the current line (used after an ASCII header
    /// line that precedes binary data).
    pub fn skip_line_break(&mut self) {
        while self.pos < self.buf.len() && self.buf[self.pos] != b'\n' {
            self.pos += 1;
        }
        if self.pos < self.buf.len() {
            self.pos += 1;
        }
    }

    /// Take `n` raw bytes, or `None` when fewer are left.
    pub fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.remaining() < n {
            return None;
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_lines_and_offsets() {
        let mut c = Cursor::new(b"\xEF\xBB\xBFsolid a b\r\n  facet 1.5\n\nend");
        assert_eq!(c.token(), Some((3, &b"solid"[..])));
        assert_eq!(c.rest_of_line(), b"a b");
        assert_eq!(line_of(c.buf, c.pos), 2);
        let (p, t) = c.token().unwrap();
        assert_eq!((t, line_of(c.buf, p)), (&b"facet"[..], 2));
        assert_eq!(parse_f64(c.token().unwrap().1), Some(1.5));
        let (p, l) = c.next_line().unwrap();
        assert_eq!((l, line_of(c.buf, p)), (&b"end"[..], 4));
        assert_eq!(c.token(), None);
    }
}
