//! Where the MSH reader takes its numbers from: the text `Input` (the
//! header, `$PhysicalNames`, section markers and all of an ASCII file) and
//! the `Data` of the sections, read in an `Encoding`: `Ascii` or `Binary`.
//!
//! The section parsers are written once over `Data`; an encoding only
//! says how an integer, a size or a real is read, how element records are
//! framed, and whether errors name a line or a byte offset.

use std::path::Path;

use super::element_types::Kind;
use crate::error::{GeomError, Result};
use crate::io::text::{line_of, parse_f64, parse_i64, parse_u64, show, Cursor};

/// The bytes of an MSH file and its name (for error messages).
pub(super) struct Input<'a> {
    /// Read position.
    pub(super) c: Cursor<'a>,
    /// The file the bytes come from.
    pub(super) path: &'a Path,
}

impl<'a> Input<'a> {
    /// An error at the line of byte offset `pos`.
    pub(super) fn at_line(&self, pos: usize, msg: impl Into<String>) -> GeomError {
        GeomError::at_line(self.path, line_of(self.c.buf, pos), msg)
    }

    /// An error at byte offset `pos`.
    pub(super) fn at_byte(&self, pos: usize, msg: impl Into<String>) -> GeomError {
        GeomError::at_byte(self.path, pos as u64, msg)
    }

    /// The next text token, or an error naming what was `expected`.
    pub(super) fn tok(&mut self, expected: &str) -> Result<(usize, &'a [u8])> {
        match self.c.token() {
            Some(t) => Ok(t),
            None => Err(self.at_line(
                self.c.buf.len(),
                format!("unexpected end of file: expected {expected}"),
            )),
        }
    }

    /// A text integer.
    pub(super) fn int(&mut self, what: &str) -> Result<i64> {
        let (pos, t) = self.tok(what)?;
        parse_i64(t).ok_or_else(|| {
            self.at_line(
                pos,
                format!("expected {what} (an integer), found `{}`", show(t)),
            )
        })
    }

    /// A text non-negative integer.
    pub(super) fn count(&mut self, what: &str) -> Result<u64> {
        let (pos, t) = self.tok(what)?;
        parse_u64(t).ok_or_else(|| {
            self.at_line(
                pos,
                format!(
                    "expected {what} (a non-negative integer), found `{}`",
                    show(t)
                ),
            )
        })
    }

    /// A text finite number.
    pub(super) fn real(&mut self, what: &str) -> Result<f64> {
        let (pos, t) = self.tok(what)?;
        match parse_f64(t) {
            Some(v) if v.is_finite() => Ok(v),
            Some(_) => Err(self.at_line(
                pos,
                format!("non-finite {what} `{}`: expected a finite number", show(t)),
            )),
            None => Err(self.at_line(
                pos,
                format!("expected {what} (a number), found `{}`", show(t)),
            )),
        }
    }

    /// The next non-blank line (an ASCII element record).
    pub(super) fn element_line(&mut self) -> Result<(usize, &'a [u8])> {
        match self.c.next_line() {
            Some(l) => Ok(l),
            None => Err(self.at_line(
                self.c.buf.len(),
                "unexpected end of file: expected an element line",
            )),
        }
    }

    /// The words of `line` (starting at byte `pos`) parsed by `parse` into
    /// `out`; a word that does not parse is an error: `expected {what}`.
    pub(super) fn words<T>(
        &self,
        pos: usize,
        line: &[u8],
        parse: fn(&[u8]) -> Option<T>,
        what: &str,
        out: &mut Vec<T>,
    ) -> Result<()> {
        out.clear();
        for w in line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty())
        {
            match parse(w) {
                Some(v) => out.push(v),
                None => {
                    return Err(self.at_line(pos, format!("expected {what}, found `{}`", show(w))))
                }
            }
        }
        Ok(())
    }

    /// The `$End<section>` marker; a wrong token is reported at its byte
    /// offset after binary data (`binary`), else at its line.
    pub(super) fn expect_end(&mut self, section: &str, binary: bool) -> Result<()> {
        let want = format!("$End{section}");
        let (pos, t) = self.tok(&format!("`{want}`"))?;
        if t == want.as_bytes() {
            return Ok(());
        }
        let msg = format!(
            "expected `{want}`, found `{}` (the counts of ${section} do not match its data?)",
            show(t)
        );
        Err(if binary {
            self.at_byte(pos, msg)
        } else {
            self.at_line(pos, msg)
        })
    }

    /// `n` raw bytes.
    pub(super) fn bytes(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        let pos = self.c.pos;
        match self.c.take(n) {
            Some(b) => Ok(b),
            None => Err(self.at_byte(
                pos,
                format!(
                    "truncated file: expected {what} ({n} bytes) but the file ends at byte {}",
                    self.c.buf.len()
                ),
            )),
        }
    }

    /// Check that `n` records of `size` bytes fit in what is left.
    pub(super) fn need(&self, n: u64, size: u64, what: &str) -> Result<()> {
        let left = self.c.remaining() as u64;
        let want = n.saturating_mul(size);
        if want > left {
            return Err(self.at_byte(
                self.c.pos,
                format!(
                    "truncated file: {n} {what} need {want} bytes from byte {}, but only {left} \
                     are left (file size {})",
                    self.c.pos,
                    self.c.buf.len()
                ),
            ));
        }
        Ok(())
    }

    /// Capacity for `n` declared records of at least `min` bytes each,
    /// bounded by what is left of the input.
    pub(super) fn cap(&self, n: u64, min: u64) -> usize {
        n.min(self.c.remaining() as u64 / min.max(1)) as usize
    }
}

/// The MSH 2 element records of a section as they are read.
#[derive(Default)]
pub(super) struct V2Records {
    /// Records the section declares that are not read yet.
    pub(super) left: u64,
    /// Tags, then node numbers, of the last record read.
    pub(super) rec: Vec<i64>,
    /// Header of the binary block being read: element type, tags and
    /// nodes per record, records of the block not read yet.
    block: (i64, usize, usize, u64),
}

/// One MSH 2 element record: where it starts, its type and its tag count
/// (its tags and node numbers are in [`V2Records::rec`]).
pub(super) struct V2Element {
    pub(super) pos: usize,
    pub(super) etype: i64,
    pub(super) ntags: usize,
}

/// A 4.1 element block as it is read: its header and the last record.
#[derive(Default)]
pub(super) struct V41Block {
    /// Where the header starts.
    pub(super) pos: usize,
    /// Element type.
    pub(super) etype: i64,
    /// Node count and kind of the type (`element_info`).
    pub(super) info: Option<(usize, Kind)>,
    /// Number of elements.
    pub(super) n: u64,
    /// Element tag, then node tags, of the last record read.
    pub(super) rec: Vec<u64>,
}

/// How the data of `$Entities`, `$Nodes` and `$Elements` is encoded.
pub(super) trait Encoding<'a> {
    /// Binary data: errors name byte offsets, records have fixed sizes, and
    /// data starts after the line break that ends a text header line.
    const BINARY: bool;
    /// Fewest bytes a 4.1 node can take (bounds the capacity reserved for
    /// a declared node count).
    const MIN_NODE_BYTES: u64;

    /// A signed integer (`int` in binary files).
    fn int(&mut self, inp: &mut Input<'a>, what: &str) -> Result<i64>;
    /// A count or tag (`size_t` in binary 4.1 files).
    fn size(&mut self, inp: &mut Input<'a>, what: &str) -> Result<u64>;
    /// A finite real (`double` in binary files).
    fn real(&mut self, inp: &mut Input<'a>, what: &str) -> Result<f64>;
    /// A node tag of MSH 2 (a non-negative `int` in binary files).
    fn v2_node_tag(&mut self, inp: &mut Input<'a>) -> Result<u64>;
    /// The next MSH 2 element record into `r` (its tags then its node
    /// numbers into `r.rec`). Text records are one line each; binary ones
    /// come in blocks under a header.
    fn v2_element(&mut self, inp: &mut Input<'a>, r: &mut V2Records) -> Result<V2Element>;
    /// Start a 4.1 element block: binary records need the node count of
    /// the type.
    fn v41_block(&mut self, inp: &mut Input<'a>, b: &V41Block) -> Result<()>;
    /// The next 4.1 element record of block `b` into `b.rec`, returning
    /// where it starts; a record of an unknown type is passed over (`b.rec`
    /// is then not filled).
    fn v41_element(&mut self, inp: &mut Input<'a>, b: &mut V41Block) -> Result<usize>;
}

/// The sections of one file after `$MeshFormat`: the input and the
/// encoding of its data.
pub(super) struct Data<'a, E> {
    /// The bytes and the read position.
    pub(super) inp: Input<'a>,
    /// How the data is encoded.
    pub(super) enc: E,
}

impl<'a, E: Encoding<'a>> Data<'a, E> {
    /// See [`Encoding::int`].
    pub(super) fn int(&mut self, what: &str) -> Result<i64> {
        self.enc.int(&mut self.inp, what)
    }
    /// See [`Encoding::size`].
    pub(super) fn size(&mut self, what: &str) -> Result<u64> {
        self.enc.size(&mut self.inp, what)
    }
    /// See [`Encoding::real`].
    pub(super) fn real(&mut self, what: &str) -> Result<f64> {
        self.enc.real(&mut self.inp, what)
    }
    /// See [`Encoding::v2_node_tag`].
    pub(super) fn v2_node_tag(&mut self) -> Result<u64> {
        self.enc.v2_node_tag(&mut self.inp)
    }
    /// See [`Encoding::v2_element`].
    pub(super) fn v2_element(&mut self, r: &mut V2Records) -> Result<V2Element> {
        self.enc.v2_element(&mut self.inp, r)
    }
    /// See [`Encoding::v41_block`].
    pub(super) fn v41_block(&mut self, b: &V41Block) -> Result<()> {
        self.enc.v41_block(&mut self.inp, b)
    }
    /// See [`Encoding::v41_element`].
    pub(super) fn v41_element(&mut self, b: &mut V41Block) -> Result<usize> {
        self.enc.v41_element(&mut self.inp, b)
    }
    /// Check that `n` records of `size` bytes are left (binary only: text
    /// records have no fixed size).
    pub(super) fn need(&self, n: u64, size: u64, what: &str) -> Result<()> {
        if E::BINARY {
            self.inp.need(n, size, what)
        } else {
            Ok(())
        }
    }
    /// Read position.
    pub(super) fn pos(&self) -> usize {
        self.inp.c.pos
    }
    /// An error at byte offset `pos`, located by byte (binary) or line.
    pub(super) fn error(&self, pos: usize, msg: impl Into<String>) -> GeomError {
        if E::BINARY {
            self.inp.at_byte(pos, msg)
        } else {
            self.inp.at_line(pos, msg)
        }
    }
    /// Move from a text header line to its data.
    pub(super) fn begin_data(&mut self) {
        if E::BINARY {
            self.inp.c.skip_line_break();
        }
    }
    /// The `$End<section>` marker after the data.
    pub(super) fn expect_end(&mut self, section: &str) -> Result<()> {
        self.inp.expect_end(section, E::BINARY)
    }
}

/// Text data.
#[derive(Default)]
pub(super) struct Ascii {
    /// The integers of the current MSH 2 element line.
    line: Vec<i64>,
}

impl<'a> Encoding<'a> for Ascii {
    const BINARY: bool = false;
    const MIN_NODE_BYTES: u64 = 8;

    fn int(&mut self, inp: &mut Input<'a>, what: &str) -> Result<i64> {
        inp.int(what)
    }
    fn size(&mut self, inp: &mut Input<'a>, what: &str) -> Result<u64> {
        inp.count(what)
    }
    fn real(&mut self, inp: &mut Input<'a>, what: &str) -> Result<f64> {
        inp.real(what)
    }
    fn v2_node_tag(&mut self, inp: &mut Input<'a>) -> Result<u64> {
        inp.count("a node tag")
    }

    fn v2_element(&mut self, inp: &mut Input<'a>, r: &mut V2Records) -> Result<V2Element> {
        let (pos, line) = inp.element_line()?;
        let ints = &mut self.line;
        inp.words(pos, line, parse_i64, "integers in an element line", ints)?;
        if ints.len() < 3 || ints[2] < 0 || ints.len() < 3 + ints[2] as usize {
            return Err(inp.at_line(
                pos,
                "expected `elm-number elm-type number-of-tags <tags> <nodes>`",
            ));
        }
        r.rec.clear();
        r.rec.extend_from_slice(&ints[3..]);
        Ok(V2Element {
            pos,
            etype: ints[1],
            ntags: ints[2] as usize,
        })
    }

    fn v41_block(&mut self, _inp: &mut Input<'a>, _b: &V41Block) -> Result<()> {
        Ok(())
    }

    fn v41_element(&mut self, inp: &mut Input<'a>, b: &mut V41Block) -> Result<usize> {
        let (pos, line) = inp.element_line()?;
        let Some((nn, _)) = b.info else {
            return Ok(pos);
        };
        inp.words(pos, line, parse_u64, "element and node tags", &mut b.rec)?;
        if b.rec.len() != 1 + nn {
            return Err(inp.at_line(
                pos,
                format!(
                    "element of type {} has {} node tags: expected {nn}",
                    b.etype,
                    b.rec.len().saturating_sub(1)
                ),
            ));
        }
        Ok(pos)
    }
}

/// Binary data (`double` reals, `int` integers, `size_t` sizes), in the
/// byte order the file's endianness check gave.
pub(super) struct Binary {
    /// Most significant byte first.
    pub(super) big_endian: bool,
}

impl Binary {
    fn i32(&self, inp: &mut Input, what: &str) -> Result<i32> {
        let b: [u8; 4] = inp.bytes(4, what)?.try_into().expect("4 bytes");
        Ok(if self.big_endian {
            i32::from_be_bytes(b)
        } else {
            i32::from_le_bytes(b)
        })
    }

    fn u64(&self, inp: &mut Input, what: &str) -> Result<u64> {
        let b: [u8; 8] = inp.bytes(8, what)?.try_into().expect("8 bytes");
        Ok(if self.big_endian {
            u64::from_be_bytes(b)
        } else {
            u64::from_le_bytes(b)
        })
    }

    /// Read the header of the next MSH 2 element block into `r`.
    fn v2_block(&self, inp: &mut Input, r: &mut V2Records) -> Result<()> {
        let left = r.left;
        let hpos = inp.c.pos;
        let etype = self.i32(inp, "an element type")? as i64;
        let follow = self.i32(inp, "the number of elements that follow")?;
        let ntags = self.i32(inp, "the number of element tags")?;
        let Some((nn, _)) = super::element_types::element_info(etype) else {
            return Err(inp.at_byte(
                hpos,
                format!("unknown element type {etype}: its node count is not known"),
            ));
        };
        if follow <= 0 || follow as u64 > left || ntags < 0 {
            return Err(inp.at_byte(
                hpos,
                format!(
                    "element header block (type {etype}, {follow} elements, {ntags} tags): \
                     expected 1..={left} elements and >= 0 tags"
                ),
            ));
        }
        let per = 1 + ntags as u64 + nn as u64;
        inp.need(follow as u64, 4 * per, "elements")?;
        r.block = (etype, ntags as usize, nn, follow as u64);
        Ok(())
    }
}

impl<'a> Encoding<'a> for Binary {
    const BINARY: bool = true;
    const MIN_NODE_BYTES: u64 = 32;

    fn int(&mut self, inp: &mut Input<'a>, what: &str) -> Result<i64> {
        Ok(self.i32(inp, what)? as i64)
    }
    fn size(&mut self, inp: &mut Input<'a>, what: &str) -> Result<u64> {
        self.u64(inp, what)
    }
    fn real(&mut self, inp: &mut Input<'a>, what: &str) -> Result<f64> {
        let pos = inp.c.pos;
        let v = f64::from_bits(self.u64(inp, what)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(inp.at_byte(
                pos,
                format!("non-finite {what} ({v}): expected a finite number"),
            ))
        }
    }
    fn v2_node_tag(&mut self, inp: &mut Input<'a>) -> Result<u64> {
        let pos = inp.c.pos;
        let tag = self.i32(inp, "a node tag")?;
        if tag < 0 {
            return Err(inp.at_byte(pos, format!("negative node tag {tag}")));
        }
        Ok(tag as u64)
    }

    fn v2_element(&mut self, inp: &mut Input<'a>, r: &mut V2Records) -> Result<V2Element> {
        if r.block.3 == 0 {
            self.v2_block(inp, r)?;
        }
        r.block.3 -= 1;
        let (etype, ntags, nn, _) = r.block;
        let pos = inp.c.pos;
        self.i32(inp, "an element record")?;
        r.rec.clear();
        for _ in 0..ntags + nn {
            r.rec.push(self.i32(inp, "an element record")? as i64);
        }
        Ok(V2Element { pos, etype, ntags })
    }

    fn v41_block(&mut self, inp: &mut Input<'a>, b: &V41Block) -> Result<()> {
        let Some((nn, _)) = b.info else {
            return Err(inp.at_byte(
                b.pos,
                format!(
                    "unknown element type {}: its node count is not known",
                    b.etype
                ),
            ));
        };
        inp.need(b.n, 8 * (1 + nn as u64), "elements")
    }

    fn v41_element(&mut self, inp: &mut Input<'a>, b: &mut V41Block) -> Result<usize> {
        let pos = inp.c.pos;
        let nn = b.info.map_or(0, |i| i.0);
        b.rec.clear();
        for _ in 0..1 + nn {
            b.rec.push(self.u64(inp, "an element record")?);
        }
        Ok(pos)
    }
}
