//! Does a JPEG hold the picture its header promises? A walk over the file's markers and
//! its Huffman-coded data that decodes only symbol lengths (no IDCT, no colour), counting
//! the 8×8 blocks the data actually carries.
//!
//! Why: zune-jpeg (behind the image crate) fills what is missing with grey, even in strict
//! mode, when a scan meets the end marker early, so a file cut short or a header that claims
//! more rows than the data holds decodes "successfully" into a picture that is partly made
//! up. The estimation would then run on it as if it were real.
//!
//! Steps: 1. walk the segments from SOI, keeping the Huffman tables (DHT), the frame (SOF),
//! the restart interval (DRI); 2. for each scan of a baseline or extended sequential
//! Huffman frame (SOF0/SOF1), decode every block's DC and AC symbols and skip their
//! magnitude bits, until the block count the frame needs; 3. require an EOI after the
//! last scan. Progressive and other frames get steps 1 and 3 only.

/// What is wrong with the picture data, as one sentence.
pub type Damage = String;

#[derive(Clone, Copy)]
struct Component {
    id: u8,
    h: usize,
    v: usize,
}

struct Frame {
    width: usize,
    height: usize,
    components: Vec<Component>,
    /// SOF0/SOF1: the blocks can be counted.
    sequential_huffman: bool,
}

/// Codes up to this many bits are decoded with one table lookup.
const LOOKUP_BITS: u32 = 9;

/// A canonical Huffman table (ITU T.81 Annex C): a lookup for short codes, length by length
/// for the rest.
#[derive(Clone)]
struct Huffman {
    /// For each code length 1..=16: (first code, count, index of its first symbol).
    lengths: [(u32, u32, usize); 17],
    symbols: Vec<u8>,
    /// By the next `LOOKUP_BITS` bits: (symbol, code length), length 0 when the code is longer.
    lookup: Vec<(u8, u8)>,
}

impl Default for Huffman {
    fn default() -> Self {
        Huffman::new(&[0; 16], Vec::new())
    }
}

impl Huffman {
    fn new(counts: &[u8; 16], symbols: Vec<u8>) -> Huffman {
        let mut lengths = [(0, 0, 0); 17];
        let mut lookup = vec![(0u8, 0u8); 1 << LOOKUP_BITS];
        let (mut code, mut index) = (0u32, 0usize);
        for len in 1..=16u32 {
            let n = u32::from(counts[len as usize - 1]);
            lengths[len as usize] = (code, n, index);
            if len <= LOOKUP_BITS {
                for k in 0..n {
                    let Some(&sym) = symbols.get(index + k as usize) else { break };
                    let shift = LOOKUP_BITS - len;
                    let from = ((code + k) << shift) as usize;
                    for entry in lookup.iter_mut().skip(from).take(1 << shift) {
                        *entry = (sym, len as u8);
                    }
                }
            }
            code = (code + n) << 1;
            index += n as usize;
        }
        Huffman { lengths, symbols, lookup }
    }

    fn decode(&self, bits: &mut Bits) -> Result<u8, Stop> {
        let peek = bits.peek16();
        let (sym, len) = self.lookup[(peek >> (16 - LOOKUP_BITS)) as usize];
        if len > 0 {
            bits.consume(u32::from(len))?;
            return Ok(sym);
        }
        for len in LOOKUP_BITS + 1..=16 {
            let code = peek >> (16 - len);
            let (first, n, index) = self.lengths[len as usize];
            if code >= first && code < first + n {
                bits.consume(len)?;
                return self.symbols.get(index + (code - first) as usize).copied().ok_or(Stop::Corrupt);
            }
        }
        // No code matches the next 16 bits: corrupt, unless they run past the data.
        bits.consume(16)?;
        Err(Stop::Corrupt)
    }
}

/// Why a scan stopped before its last block.
enum Stop {
    /// The data ended (end of file or a marker) where bits were still needed.
    RanOut,
    /// Bits that no Huffman code matches.
    Corrupt,
}

/// Bits of one scan's entropy-coded data, buffered: stuffed zero bytes removed, stopping at
/// markers (a restart marker is stepped over by `restart`).
struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    /// The next bits, most significant first, `count` of them valid.
    acc: u64,
    count: u32,
    /// A marker or the end of the file was reached: no more bytes until a restart.
    ended: bool,
}

impl Bits<'_> {
    fn new(data: &[u8], pos: usize) -> Bits<'_> {
        Bits { data, pos, acc: 0, count: 0, ended: false }
    }

    fn fill(&mut self) {
        while self.count <= 56 && !self.ended {
            let Some(&b) = self.data.get(self.pos) else {
                self.ended = true;
                break;
            };
            if b == 0xFF {
                if self.data.get(self.pos + 1) != Some(&0x00) {
                    self.ended = true; // a marker: this scan's data (or interval) is over
                    break;
                }
                self.pos += 2;
            } else {
                self.pos += 1;
            }
            self.acc |= u64::from(b) << (56 - self.count);
            self.count += 8;
        }
    }

    /// The next 16 bits, zeros past the data.
    fn peek16(&mut self) -> u32 {
        if self.count < 16 {
            self.fill();
        }
        (self.acc >> 48) as u32
    }

    fn consume(&mut self, n: u32) -> Result<(), Stop> {
        if n > self.count {
            self.fill();
            if n > self.count {
                return Err(Stop::RanOut);
            }
        }
        self.acc <<= n;
        self.count -= n;
        Ok(())
    }

    fn skip(&mut self, n: u8) -> Result<(), Stop> {
        self.consume(u32::from(n))
    }

    /// At a restart interval's end: drop the padding bits and step over an RSTn marker.
    /// (Where no marker follows, a malformed file, the buffered bytes go with the padding.)
    fn restart(&mut self) {
        self.acc = 0;
        self.count = 0;
        if self.data.get(self.pos) == Some(&0xFF)
            && self.data.get(self.pos + 1).is_some_and(|m| (0xD0..=0xD7).contains(m))
        {
            self.pos += 2;
        }
        self.ended = false;
    }
}

fn u16_at(b: &[u8], i: usize) -> Option<usize> {
    Some(usize::from(*b.get(i)?) << 8 | usize::from(*b.get(i + 1)?))
}

/// Checks `bytes` (a JPEG) for missing or undecodable picture data.
pub fn check(bytes: &[u8]) -> Result<(), Damage> {
    let truncated = |what: &str| Err(format!("the JPEG file is truncated: {what}"));
    if bytes.get(..2) != Some(&[0xFF, 0xD8]) {
        return Err("the JPEG file does not start with a JPEG marker".into());
    }
    let mut pos = 2;
    let mut dc = vec![Huffman::default(); 4];
    let mut ac = vec![Huffman::default(); 4];
    let mut frame: Option<Frame> = None;
    let mut restart_interval = 0usize;
    let mut scans = 0;
    loop {
        // Step 1: the next marker (fill bytes 0xFF may precede it).
        while bytes.get(pos) == Some(&0xFF) && bytes.get(pos + 1) == Some(&0xFF) {
            pos += 1;
        }
        let (Some(&0xFF), Some(&marker)) = (bytes.get(pos), bytes.get(pos + 1)) else {
            // A sequential frame whose every block was counted is whole even without EOI.
            return if scans == 0 {
                truncated("it ends before its picture data begins")
            } else if frame.as_ref().is_some_and(|f| f.sequential_huffman) {
                Ok(())
            } else {
                truncated("its picture data is not closed by the end-of-image marker")
            };
        };
        pos += 2;
        if marker == 0xD9 {
            return if scans == 0 { truncated("it ends before its picture data begins") } else { Ok(()) };
        }
        if (0xD0..=0xD7).contains(&marker) || marker == 0x01 {
            continue; // markers without a length
        }
        let Some(len) = u16_at(bytes, pos) else { return truncated("it ends inside a header") };
        let Some(segment) = bytes.get(pos + 2..pos + len.max(2)) else { return truncated("it ends inside a header") };
        match marker {
            0xC4 => {
                // DHT: one or more tables.
                let mut s = segment;
                while !s.is_empty() {
                    let (Some(&tc_th), Some(counts)) = (s.first(), s.get(1..17)) else { break };
                    let counts: [u8; 16] = counts.try_into().unwrap_or([0; 16]);
                    let n: usize = counts.iter().map(|&c| usize::from(c)).sum();
                    let Some(symbols) = s.get(17..17 + n) else { break };
                    let table = Huffman::new(&counts, symbols.to_vec());
                    let slot = usize::from(tc_th & 0x0F).min(3);
                    if tc_th >> 4 == 0 {
                        dc[slot] = table;
                    } else {
                        ac[slot] = table;
                    }
                    s = &s[17 + n..];
                }
            }
            0xC0..=0xCF if marker != 0xC4 && marker != 0xC8 && marker != 0xCC => {
                let (Some(height), Some(width), Some(&n)) = (u16_at(segment, 1), u16_at(segment, 3), segment.get(5))
                else {
                    return truncated("it ends inside the frame header");
                };
                let components = (0..usize::from(n))
                    .filter_map(|k| {
                        let c = segment.get(6 + 3 * k..9 + 3 * k)?;
                        Some(Component { id: c[0], h: usize::from(c[1] >> 4).max(1), v: usize::from(c[1] & 15).max(1) })
                    })
                    .collect();
                frame = Some(Frame { width, height, components, sequential_huffman: matches!(marker, 0xC0 | 0xC1) });
            }
            0xDD => restart_interval = u16_at(segment, 0).unwrap_or(0),
            0xDA => {
                scans += 1;
                let Some(f) = frame.as_ref() else {
                    return Err("the JPEG file has picture data before its frame header".into());
                };
                let scan_end = pos + len;
                if f.sequential_huffman {
                    scan_blocks(bytes, scan_end, segment, f, &dc, &ac, restart_interval)?;
                }
                // Step 3 prerequisites: skip the entropy-coded data to the next marker.
                pos = scan_end;
                while pos < bytes.len() {
                    if bytes[pos] == 0xFF && bytes.get(pos + 1).is_some_and(|&m| m != 0 && !(0xD0..=0xD7).contains(&m))
                    {
                        break;
                    }
                    pos += 1;
                }
                continue;
            }
            _ => {}
        }
        pos += len;
    }
}

/// Step 2: decodes one sequential scan's symbols and checks it holds every block.
fn scan_blocks(
    bytes: &[u8],
    start: usize,
    header: &[u8],
    f: &Frame,
    dc: &[Huffman],
    ac: &[Huffman],
    restart_interval: usize,
) -> Result<(), Damage> {
    let n = usize::from(*header.first().unwrap_or(&0));
    // Each scan component: its frame component and its DC and AC tables.
    let members: Vec<(Component, usize, usize)> = (0..n)
        .filter_map(|k| {
            let (id, tables) = (*header.get(1 + 2 * k)?, *header.get(2 + 2 * k)?);
            let c = *f.components.iter().find(|c| c.id == id)?;
            Some((c, usize::from(tables >> 4).min(3), usize::from(tables & 15).min(3)))
        })
        .collect();
    if members.is_empty() || f.width == 0 || f.height == 0 {
        return Ok(()); // nothing countable; the decoder judges it
    }
    let hmax = f.components.iter().map(|c| c.h).max().unwrap_or(1);
    let vmax = f.components.iter().map(|c| c.v).max().unwrap_or(1);
    // Units to decode (ITU T.81 A.2): interleaved scans in MCUs, a single component in its own blocks.
    let (units, rows_of_units, blocks_per_unit): (usize, usize, Vec<(usize, usize, usize)>) = if members.len() == 1 {
        let (c, d, a) = members[0];
        let bw = (f.width * c.h).div_ceil(hmax).div_ceil(8);
        let bh = (f.height * c.v).div_ceil(vmax).div_ceil(8);
        (bw * bh, bh, vec![(1, d, a)])
    } else {
        let mw = f.width.div_ceil(8 * hmax);
        let mh = f.height.div_ceil(8 * vmax);
        (mw * mh, mh, members.iter().map(|&(c, d, a)| (c.h * c.v, d, a)).collect())
    };
    let mut bits = Bits::new(bytes, start);
    for unit in 0..units {
        if restart_interval > 0 && unit > 0 && unit % restart_interval == 0 {
            bits.restart();
        }
        for &(count, d, a) in &blocks_per_unit {
            for _ in 0..count {
                if let Err(stop) = block(&mut bits, &dc[d], &ac[a]) {
                    let done = unit * rows_of_units / units;
                    return Err(match stop {
                        Stop::RanOut => format!(
                            "the JPEG file is truncated: its header promises {}×{} pixels but its picture data ends after {} of {} rows of blocks",
                            f.width, f.height, done, rows_of_units
                        ),
                        Stop::Corrupt => format!(
                            "the JPEG file is corrupt: its picture data stops decoding after {done} of {rows_of_units} rows of blocks"
                        ),
                    });
                }
            }
        }
    }
    Ok(())
}

/// One 8×8 block: the DC difference, then AC run/size symbols to the end of block (T.81 F.2.2).
fn block(bits: &mut Bits, dc: &Huffman, ac: &Huffman) -> Result<(), Stop> {
    let s = dc.decode(bits)?;
    bits.skip(s)?;
    let mut k = 1;
    while k < 64 {
        let rs = ac.decode(bits)?;
        let (r, s) = (rs >> 4, rs & 15);
        if s == 0 {
            if r != 15 {
                break; // end of block
            }
            k += 16;
        } else {
            k += usize::from(r);
            bits.skip(s)?;
            k += 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::encode_jpeg;

    fn jpeg(w: u32, h: u32) -> Vec<u8> {
        let rgb: Vec<u8> =
            (0..w * h).flat_map(|i| [(i % w * 3) as u8, (i / w * 7) as u8, (i * 13 % 256) as u8]).collect();
        encode_jpeg(w, h, &rgb, 90).unwrap()
    }

    #[test]
    fn a_complete_jpeg_holds_every_block() {
        for (w, h) in [(1, 1), (17, 9), (64, 48), (333, 101)] {
            assert_eq!(check(&jpeg(w, h)), Ok(()), "{w}×{h}");
        }
    }

    #[test]
    fn a_cut_jpeg_is_named_truncated() {
        let j = jpeg(64, 48);
        for share in [0.05, 0.3, 0.5, 0.9, 0.99] {
            let err = check(&j[..(j.len() as f64 * share) as usize]).unwrap_err();
            assert!(err.contains("truncated"), "{share}: {err}");
        }
        // Cut just before the end marker: every block is there, the picture is whole.
        assert_eq!(check(&j[..j.len() - 2]), Ok(()));
    }
}
