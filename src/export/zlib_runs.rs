//! A zlib stream written from runs of bytes instead of from the bytes themselves.
//!
//! What OpenEXR's ZIP compression deflates, after its byte split and predictor, is a frame's runs of
//! equal pixels turned into one difference byte and then a run of 128s; a PNG frame filtered with
//! `Sub` is the same, a run's first pixel's differences and then zeros. A general deflater (zlib-rs,
//! which `exr.rs` still uses for f32s) must read every one of those bytes back, look for matches and
//! slide its window every 32 KiB; here a run of any length is one literal and then distance-1 matches
//! of up to 258 bytes, Huffman-coded (RFC 1951) with codes made for the block's symbols, and the
//! Adler-32 of a run is summed in closed form, so a block costs in proportion to its runs, not its
//! bytes. A run of a pattern of a few bytes (a PNG row filtered with `Up` where it differs from the row
//! above by one colour: the same three or four differences again and again) is the pattern as literals
//! and then matches a pattern back ([`RunDeflater::push_pattern`]), summed in closed form too.
//!
//! A PNG frame's literals also come back far away: a slanted edge's anti-aliasing recurs a row or a
//! few rows later, which zlib finds and a run coder does not (that was what kept `fast` files up to
//! 14 % over `default`'s). With [`RunDeflater::with_far_matches`] the stream's runs are kept until
//! [`RunDeflater::finish`], and there an LZ77 matcher works on the runs, not the bytes: hash chains
//! of the runs of two bytes or more (the zeros before a stretch of literals), each keyed by its byte,
//! the next two runs' and the next run's length; a candidate compared with the run and those after it
//! run against run (the same byte and length; the first run's end aligned with the candidate's, the
//! last run taken in part), up to 258 bytes and 32 KiB back; the match taken where it saves more bits
//! than it costs by a fixed estimate. Its cost stays in proportion to the runs, never the bytes, and
//! it depends only on the stream (the chains are made again for each). The stream is ordinary zlib
//! (RFC 1950): every inflater reads it (tests inflate it with zlib-rs and fdeflate, and the exr crate
//! reads the files with its own inflater).

use super::huffman::{
    CODE_LENGTH_ORDER, Code, FIXED_LENGTHS, Huffman, LENGTH_SYMBOLS, LENGTHS, LONGEST, canonical, distance_code,
    fixed_codes, run_length_coded,
};

/// zlib's two header bytes: deflate with a 32 KiB window (far matches reach [`WINDOW`] back), no
/// preset dictionary, the check bits that make the pair a multiple of 31.
const HEADER: [u8; 2] = [0x78, 0x01];

/// Adler-32's modulus.
const ADLER: u64 = 65_521;

/// The farthest back a match reaches: deflate's window.
const WINDOW: u64 = 32_768;

/// Writes a zlib stream of one final block; bytes come in as runs ([`RunDeflater::push`],
/// [`RunDeflater::push_pattern`]) and leave as literals, matches one byte or one pattern back and (with
/// [`RunDeflater::with_far_matches`]) matches far back, coded with Huffman codes made for them (or
/// deflate's fixed codes where those come out shorter, as for a block of a few bytes).
pub struct RunDeflater {
    /// The stream being written; kept, with every other buffer, from one stream to the next.
    out: Vec<u8>,
    /// A dynamic block's code lengths, run-length coded.
    coded: Vec<(usize, u32, u32)>,
    /// The block's symbols: a literal byte, [`MATCH`] plus the length of a match one byte back,
    /// [`PATTERN_MATCH`] plus the length of a match one pattern back, or [`FAR`], the next of `far`.
    symbols: Vec<u16>,
    /// The far matches among the symbols, in order: length and distance.
    far: Vec<(u16, u16)>,
    /// How often each literal/length symbol (0..=285) is used.
    counts: [u32; 286],
    /// How often each distance code is used.
    distance_counts: [u32; DISTANCES],
    /// The length of the patterns of this stream ([`RunDeflater::push_pattern`]): 0 until the first.
    pattern: usize,
    /// The run being gathered: adjacent pushes of one byte are one run.
    byte: u8,
    count: usize,
    /// With far matches, the stream's runs until [`RunDeflater::finish`] codes them: each where it
    /// begins, shifted up by [`BYTE_BITS`], and its byte, or [`REPEATS`] for a pattern's repeats (and,
    /// last, where the stream ends).
    runs: Vec<u64>,
    /// The stream's length so far.
    at: u64,
    /// Whether runs are kept for `finish` to look for matches far back, or coded as they come.
    far_matches: bool,
    /// The hash chains of the runs: the latest run of each hash, and each run's previous one
    /// ([`NONE`] ends a chain); made again for each stream.
    head: Vec<u32>,
    chain: Vec<u32>,
    /// How far a key's hash is shifted down to index `head`.
    shift: u32,
    /// Adler-32's two sums, and how many bytes they have taken since they were last reduced.
    a: u64,
    b: u64,
    unreduced: u64,
    /// Every symbol's whole code for the block being written but [`FAR`]'s: a literal's, or a
    /// match's length code, extra bits and distance.
    codes: [Code; SYMBOLS],
    huffman: Huffman,
    /// The far matches of the last stream, for tests to look at.
    #[cfg(test)]
    made: Vec<(u16, u16)>,
}

/// Symbols from here up are matches one byte back: `MATCH + length`.
const MATCH: u16 = 256;

/// Symbols from here up are matches one pattern back: `PATTERN_MATCH + length`.
const PATTERN_MATCH: u16 = MATCH + LONGEST as u16 + 1;

/// How many symbols there are: literals and both kinds of match.
const SYMBOLS: usize = PATTERN_MATCH as usize + LONGEST + 1;

/// The symbol of a far match, whose length and distance are the next of [`RunDeflater`]'s `far`.
const FAR: u16 = u16::MAX;

/// A run that is a pattern's repeats ([`RunDeflater::push_pattern`]), among the runs' bytes; no
/// match reaches into one.
const REPEATS: u16 = 256;

/// The end of a hash chain.
const NONE: u32 = u32::MAX;

/// Deflate's distance codes, all 30: 0 to 3 are distances 1 to 4 (one byte back, and patterns).
const DISTANCES: usize = 30;

/// The longest distance code: short enough that a match one byte or one pattern back (a length code
/// of at most 15 bits, 5 extra bits and this) stays within 27 bits, two of which fit the 64-bit
/// buffer of [`Bits::symbols`]; 128 codes for 30 distance codes cost nearly nothing.
const DISTANCE_BITS: u8 = 7;

/// How many bits of a kept run hold its byte (or [`REPEATS`]); the rest, where it begins.
const BYTE_BITS: u32 = 9;
const BYTE_MASK: u64 = (1 << BYTE_BITS) - 1;

/// The shortest run a far match is looked for at, and which is looked for: an anchor. Most runs
/// of one byte are inside a stretch of literals that begins after a longer run (the zeros of a flat
/// colour), where a repeat a few rows back begins too; looking at every run finds a few per cent
/// more (on `lipsync`, 1.024 of `default`'s size against 1.060) for about a third more time.
const ANCHOR: u64 = 2;

/// How many candidates a far match is looked for among, the nearest first (8 gains 0.04 %).
const PROBES: usize = 4;

/// Rough costs in bits, to judge whether a far match pays: a literal, a match one byte back, and a
/// far match's length and distance codes without their extra bits (the smallest files of the
/// scenes, from 6 to 16 tried: far matches are common enough for short codes).
const LITERAL_BITS: i64 = 6;
const RUN_BITS: i64 = 4;
const FAR_BITS: i64 = 8;

/// Codes on their way into a buffer made long enough beforehand ([`Bits::symbols`]): bits not yet
/// written, and where the next whole byte goes.
struct Sink<'a> {
    out: &'a mut [u8],
    at: usize,
    bits: u64,
    count: u32,
}

impl Sink<'_> {
    #[inline(always)]
    fn add(&mut self, code: Code) {
        self.bits |= u64::from(code.bits) << self.count;
        self.count += code.len;
    }

    #[inline(always)]
    fn add_far(&mut self, (bits, len): (u64, u32)) {
        self.bits |= bits << self.count;
        self.count += len;
    }

    /// The buffer's 8 bytes written unconditionally, the position moved by the whole bytes among
    /// them.
    #[inline(always)]
    fn write(&mut self) {
        self.out[self.at..self.at + 8].copy_from_slice(&self.bits.to_le_bytes());
        let whole = self.count / 8;
        self.at += whole as usize;
        self.bits >>= 8 * whole;
        self.count -= 8 * whole;
    }
}

/// The bits of one block on their way to `out`.
struct Bits<'a> {
    out: &'a mut Vec<u8>,
    /// Bits not yet in `out`, the first written in the lowest bit (deflate packs bits that way).
    bits: u64,
    count: u32,
}

/// What codes a block's symbols: every symbol's whole code but [`FAR`]'s, and, for the far matches
/// (in the order of their symbols), the literal/length and distance codes.
struct Coder<'a> {
    codes: &'a [Code; SYMBOLS],
    far: &'a [(u16, u16)],
    literal_codes: &'a [Code],
    distance_codes: &'a [Code; DISTANCES],
}

impl Coder<'_> {
    /// A far match's whole code: its length code and extra bits, its distance code and extra bits, at
    /// most 15 + 5 + [`DISTANCE_BITS`] + 13 bits.
    #[inline]
    fn far(&self, (length, distance): (u16, u16)) -> (u64, u32) {
        let (symbol, value, extra) = LENGTH_SYMBOLS[usize::from(length)];
        let code = self.literal_codes[usize::from(symbol)];
        let (d, d_value, d_extra) = distance_code(u32::from(distance));
        let d_code = self.distance_codes[d];
        let mut bits = u64::from(code.bits);
        let mut len = code.len;
        bits |= u64::from(value) << len;
        len += u32::from(extra);
        bits |= u64::from(d_code.bits) << len;
        len += d_code.len;
        bits |= u64::from(d_value) << len;
        (bits, len + d_extra)
    }
}

impl Bits<'_> {
    #[inline]
    fn put(&mut self, bits: u32, len: u32) {
        self.bits |= u64::from(bits) << self.count;
        self.count += len;
        if self.count >= 32 {
            self.out.extend_from_slice(&(self.bits as u32).to_le_bytes());
            self.bits >>= 32;
            self.count -= 32;
        }
    }

    #[inline]
    fn code(&mut self, code: Code) {
        self.put(code.bits, code.len);
    }

    /// Every symbol's code. A code other than a far match's is at most 27 bits (a 15-bit length
    /// code, 5 extra bits and a distance code of at most [`DISTANCE_BITS`]), so two of them fit in the
    /// 64-bit buffer over the at most 7 bits left of a byte: two codes at a time go in, and the
    /// buffer's 8 bytes are written unconditionally and the position moved by the whole bytes among
    /// them — no branch per code on whether to write. A pair with a far match (at most 40 bits) goes
    /// in a code at a time.
    fn symbols(&mut self, coder: &Coder, symbols: &[u16]) {
        while self.count >= 8 {
            self.out.push(self.bits as u8);
            self.bits >>= 8;
            self.count -= 8;
        }
        let start = self.out.len();
        // Two codes (54 bits) and the 7 left make 61 bits: at most 7 whole bytes a step; a far
        // match, at most 5 more.
        self.out.resize(start + 4 * symbols.len() + 5 * coder.far.len() + 8, 0);
        let mut sink = Sink {
            out: &mut self.out[..],
            at: start,
            bits: self.bits,
            count: self.count,
        };
        let (plain, mut far) = (coder.far.is_empty(), coder.far.iter());
        let mut one = |sink: &mut Sink, symbol: u16| {
            match symbol {
                FAR => sink.add_far(coder.far(*far.next().expect("a far match for each FAR"))),
                s => sink.add(coder.codes[usize::from(s)]),
            }
            sink.write();
        };
        let pairs = symbols.chunks_exact(2);
        let last = pairs.remainder();
        for pair in pairs {
            if plain || (pair[0] != FAR && pair[1] != FAR) {
                sink.add(coder.codes[usize::from(pair[0])]);
                sink.add(coder.codes[usize::from(pair[1])]);
                sink.write();
            } else {
                one(&mut sink, pair[0]);
                one(&mut sink, pair[1]);
            }
        }
        for symbol in last {
            one(&mut sink, *symbol);
        }
        let (at, bits, count) = (sink.at, sink.bits, sink.count);
        self.out.truncate(at);
        (self.bits, self.count) = (bits, count);
    }

    /// The last bits, to a whole byte.
    fn align(&mut self) {
        while self.count > 0 {
            self.out.push(self.bits as u8);
            self.bits >>= 8;
            self.count = self.count.saturating_sub(8);
        }
    }
}

/// A far match found for a run: it takes the run's last `first` bytes (of those not yet coded), and
/// `length` in all, from `distance` back; `gain` is the bits it saves by [`LITERAL_BITS`]' estimates.
#[derive(Clone, Copy)]
struct Found {
    first: u64,
    length: u64,
    distance: u64,
    gain: i64,
}

/// About how many bits `count` bytes of one byte cost as a run: a literal (unless the byte before is
/// the same: `fresh` false), then matches one byte back, or literals for the one or two left.
fn run_bits(count: u64, fresh: bool) -> i64 {
    let left = count - u64::from(fresh && count > 0);
    let first = if fresh && count > 0 { LITERAL_BITS } else { 0 };
    if left < 3 {
        first + left as i64 * LITERAL_BITS
    } else {
        first + left.div_ceil(LONGEST as u64) as i64 * RUN_BITS
    }
}

impl RunDeflater {
    /// How many bytes Adler-32's sums may take between reductions ([`RunDeflater::sum`]).
    const UNREDUCED: u64 = 1 << 24;

    /// The longest pattern [`RunDeflater::push_pattern`] repeats by matches (an RGBA pixel).
    pub const PATTERN: usize = 4;

    /// A deflater for one stream after another, each begun by the first [`RunDeflater::push`] after
    /// `new` or [`RunDeflater::finish`]: runs and patterns only (what EXR's blocks need).
    pub fn new() -> RunDeflater {
        RunDeflater {
            out: Vec::new(),
            coded: Vec::new(),
            symbols: Vec::new(),
            far: Vec::new(),
            counts: [0; 286],
            distance_counts: [0; DISTANCES],
            pattern: 0,
            byte: 0,
            count: 0,
            runs: Vec::new(),
            at: 0,
            far_matches: false,
            head: Vec::new(),
            chain: Vec::new(),
            shift: 0,
            a: 1,
            b: 0,
            unreduced: 0,
            codes: [Code::default(); SYMBOLS],
            huffman: Huffman::new(),
            #[cfg(test)]
            made: Vec::new(),
        }
    }

    /// A deflater that also looks for matches far back (up to 32 KiB): what a PNG frame's repeats a
    /// few rows apart need.
    pub fn with_far_matches() -> RunDeflater {
        RunDeflater {
            far_matches: true,
            ..RunDeflater::new()
        }
    }

    /// Appends `count` copies of `byte`.
    #[inline]
    pub fn push(&mut self, byte: u8, count: usize) {
        if count == 0 {
            return;
        }
        if byte != self.byte {
            self.flush_run();
            self.byte = byte;
        }
        self.count += count;
    }

    /// Appends `pattern` `reps` times: the pattern's bytes, then matches one pattern back, with
    /// Adler-32 summed in closed form. A stream's patterns are all of one length, 2 to
    /// [`RunDeflater::PATTERN`] bytes (a PNG frame's pixel); a pattern of another length, a pattern of
    /// one byte repeated, or one too short to repeat by a match goes in as runs.
    pub fn push_pattern(&mut self, pattern: &[u8], reps: usize) {
        let k = pattern.len();
        let repeat = reps.saturating_sub(1) * k;
        let one_byte = pattern.iter().all(|b| Some(b) == pattern.first());
        if one_byte || !(2..=Self::PATTERN).contains(&k) || repeat < 3 || ![0, k].contains(&self.pattern) {
            for _ in 0..reps {
                for b in pattern {
                    self.push(*b, 1);
                }
            }
            return;
        }
        self.pattern = k;
        for b in pattern {
            self.push(*b, 1);
        }
        self.flush_run();
        self.sum_pattern(pattern, reps - 1);
        if self.far_matches {
            self.runs.push(self.at << BYTE_BITS | u64::from(REPEATS));
            self.at += repeat as u64;
        } else {
            self.repeats(repeat as u64);
        }
    }

    /// Ends the block and the stream (the codes, every symbol, the end of block, Adler-32) and gets
    /// ready for the next stream.
    pub fn finish(&mut self) -> &[u8] {
        self.flush_run();
        if self.far_matches {
            self.code_runs();
        }
        self.counts[256] = 1;
        let literal_lengths = self.huffman.code_lengths(&self.counts, 15);
        let matches: u64 = self.counts[257..].iter().map(|c| u64::from(*c)).sum();
        // Matches one byte back are those not counted by distance (patterns' and far ones are).
        let counted: u32 = self.distance_counts.iter().sum();
        self.distance_counts[0] += matches as u32 - counted;
        // Without matches only code 0 is counted, and code 1 makes the code complete: [1, 1].
        let distance_lengths = self.huffman.code_lengths(&self.distance_counts, DISTANCE_BITS);
        let distances = 2.max(distance_lengths.iter().rposition(|l| *l > 0).map_or(0, |i| i + 1));
        let used = 257 + literal_lengths[257..].iter().rposition(|l| *l > 0).map_or(0, |i| i + 1);
        let mut all = [0u8; 286 + DISTANCES];
        all[..used].copy_from_slice(&literal_lengths[..used]);
        all[used..used + distances].copy_from_slice(&distance_lengths[..distances]);
        let mut coded = std::mem::take(&mut self.coded);
        run_length_coded(&all[..used + distances], &mut coded);
        let mut code_length_counts = [0u32; 19];
        for (symbol, ..) in &coded {
            code_length_counts[*symbol] += 1;
        }
        let code_length_lengths = self.huffman.code_lengths(&code_length_counts, 7);
        let given = 4.max(
            CODE_LENGTH_ORDER
                .iter()
                .rposition(|s| code_length_lengths[*s] > 0)
                .map_or(0, |i| i + 1),
        );

        // Both blocks' sizes in bits, less what they share (three header bits, the lengths' and
        // distances' extra bits): the fixed block wins for a few bytes, where a dynamic block's
        // header weighs most.
        let symbol_bits = |lengths: &[u8]| -> u64 {
            self.counts
                .iter()
                .zip(lengths)
                .map(|(c, l)| u64::from(*c) * u64::from(*l))
                .sum()
        };
        let fixed_bits = symbol_bits(&FIXED_LENGTHS) + 5 * matches;
        let header_bits = 14
            + 3 * given as u64
            + coded
                .iter()
                .map(|(s, _, extra)| u64::from(code_length_lengths[*s]) + u64::from(*extra))
                .sum::<u64>();
        let distance_bits: u64 = self
            .distance_counts
            .iter()
            .zip(distance_lengths)
            .map(|(c, l)| u64::from(*c) * u64::from(l))
            .sum();
        let dynamic_bits = header_bits + symbol_bits(&literal_lengths) + distance_bits;

        self.out.clear();
        self.out.reserve(dynamic_bits.min(fixed_bits) as usize / 8 + 16);
        self.out.extend_from_slice(&HEADER);
        let mut bits = Bits {
            out: &mut self.out,
            bits: 0,
            count: 0,
        };
        let dynamic_codes: [Code; 286];
        let (literal_codes, distance_codes): (&[Code], [Code; DISTANCES]) = if dynamic_bits < fixed_bits {
            // BFINAL = 1, BTYPE = 10 (dynamic codes).
            bits.put(0b101, 3);
            bits.put((used - 257) as u32, 5);
            bits.put((distances - 1) as u32, 5);
            bits.put((given - 4) as u32, 4);
            for symbol in &CODE_LENGTH_ORDER[..given] {
                bits.put(u32::from(code_length_lengths[*symbol]), 3);
            }
            let code_length_codes = canonical(&code_length_lengths);
            for (symbol, value, extra) in &coded {
                bits.code(code_length_codes[*symbol]);
                bits.put(*value, *extra);
            }
            dynamic_codes = canonical(&literal_lengths);
            (&dynamic_codes, canonical(&distance_lengths))
        } else {
            // BFINAL = 1, BTYPE = 01 (fixed codes; distance code d is d in five bits).
            bits.put(0b011, 3);
            (fixed_codes(), canonical(&[5; DISTANCES]))
        };
        // Every symbol's whole code: a literal's, or a match's length code, extra bits and distance.
        // Only for the match lengths whose length codes this block uses: no other length is among its
        // symbols, and the entries of other blocks are never read.
        let codes = &mut self.codes;
        codes[..256].copy_from_slice(&literal_codes[..256]);
        let used_lengths = LENGTHS.iter().enumerate().filter(|(i, _)| self.counts[257 + i] > 0);
        let lengths = used_lengths.flat_map(|(_, &(base, extra))| base..(base + (1 << extra)).min(LONGEST));
        let longest = (self.counts[285] > 0).then_some(LONGEST);
        let pattern = self.pattern.checked_sub(1).map(|d| distance_codes[d]);
        for length in lengths.chain(longest) {
            let (symbol, value, extra) = LENGTH_SYMBOLS[length];
            let code = literal_codes[usize::from(symbol)];
            let with = |distance: Code| Code {
                bits: code.bits | u32::from(value) << code.len | distance.bits << (code.len + u32::from(extra)),
                len: code.len + u32::from(extra) + distance.len,
            };
            codes[MATCH as usize + length] = with(distance_codes[0]);
            if let Some(distance) = pattern {
                codes[PATTERN_MATCH as usize + length] = with(distance);
            }
        }
        let coder = Coder {
            codes,
            far: &self.far,
            literal_codes,
            distance_codes: &distance_codes,
        };
        bits.symbols(&coder, &self.symbols);
        bits.code(literal_codes[256]);
        bits.align();
        let adler = (((self.b % ADLER) << 16) | (self.a % ADLER)) as u32;
        self.out.extend_from_slice(&adler.to_be_bytes());
        self.coded = coded;
        #[cfg(test)]
        self.made.clone_from(&self.far);
        self.reset();
        &self.out
    }

    /// Drops what has been pushed since the last [`RunDeflater::finish`] (if anything): the next push
    /// begins a stream.
    pub fn reset(&mut self) {
        self.symbols.clear();
        self.far.clear();
        self.runs.clear();
        self.at = 0;
        self.counts = [0; 286];
        (self.distance_counts, self.pattern) = ([0; DISTANCES], 0);
        (self.byte, self.count, self.a, self.b, self.unreduced) = (0, 0, 1, 0, 0);
    }

    /// The gathered run, summed into Adler-32 and kept among the stream's runs (far matches) or
    /// coded. A run of one byte, the commonest (an anti-aliased pixel's sample), takes the short way.
    #[inline]
    fn flush_run(&mut self) {
        match std::mem::take(&mut self.count) {
            0 => {}
            1 => {
                let byte = self.byte;
                self.a += u64::from(byte);
                self.b += self.a;
                self.unreduced += 1;
                if self.unreduced >= Self::UNREDUCED {
                    self.reduce();
                }
                if self.far_matches {
                    self.runs.push(self.at << BYTE_BITS | u64::from(byte));
                    self.at += 1;
                } else {
                    self.literal(byte);
                }
            }
            count => self.flush_long_run(count),
        }
    }

    fn flush_long_run(&mut self, count: usize) {
        let byte = self.byte;
        self.sum(byte, count);
        if self.far_matches {
            self.runs.push(self.at << BYTE_BITS | u64::from(byte));
            self.at += count as u64;
        } else {
            self.run(byte, count as u64, true);
        }
    }

    /// The kept runs as symbols, from the first: each run as a literal and matches one byte back
    /// ([`RunDeflater::run`]), each pattern's repeats as matches a pattern back, and where a run of
    /// at least [`ANCHOR`] bytes and those after it were seen before within the window and
    /// [`RunDeflater::far_match`] finds a match there cheaper, the match (the runs it takes are not
    /// coded again).
    fn code_runs(&mut self) {
        let n = self.runs.len();
        self.runs.push(self.at << BYTE_BITS);
        let far = (3..NONE as usize).contains(&n);
        if far {
            // About two entries a run, at most 2^13: a 32 KiB window of a 1080p frame holds a few
            // thousand runs, and a table that stays in the first-level cache is faster than fewer
            // collisions. Every entry of `chain` that is read was written for this stream.
            let bits = (usize::BITS - n.leading_zeros()).clamp(8, 13);
            self.shift = 32 - bits;
            self.head.clear();
            self.head.resize(1 << bits, NONE);
            if self.chain.len() < n {
                self.chain.resize(n, NONE);
            }
        }
        // `done`: how many bytes of run `i` a far match has already taken.
        let (mut i, mut done) = (0, 0);
        while i < n {
            let (run, next) = (self.runs[i], self.runs[i + 1]);
            let count = (next >> BYTE_BITS) - (run >> BYTE_BITS);
            let byte = (run & BYTE_MASK) as u16;
            // A lone byte, the commonest run, is a literal: never a pattern's repeats (at least 3
            // bytes), an anchor or what a match has begun.
            if count == 1 {
                self.literal(byte as u8);
                i += 1;
                continue;
            }
            if byte == REPEATS {
                self.repeats(count);
                i += 1;
                continue;
            }
            let left = count - done;
            let hash = if far { self.hash(i) } else { None };
            let found = hash.and_then(|h| self.far_match(h, i, left, done == 0));
            if let Some(h) = hash {
                self.insert(h, i);
            }
            let Some(found) = found else {
                self.run(byte as u8, left, done == 0);
                (i, done) = (i + 1, 0);
                continue;
            };
            self.run(byte as u8, left - found.first, done == 0);
            self.symbols.push(FAR);
            self.far.push((found.length as u16, found.distance as u16));
            self.counts[usize::from(LENGTH_SYMBOLS[found.length as usize].0)] += 1;
            self.distance_counts[distance_code(found.distance as u32).0] += 1;
            // The runs the match takes, the last perhaps in part (coded from there on next).
            let mut taken = found.length - found.first;
            (i, done) = (i + 1, 0);
            while taken > 0 {
                let count = (self.runs[i + 1] >> BYTE_BITS) - (self.runs[i] >> BYTE_BITS);
                if count > taken {
                    done = taken;
                    break;
                }
                taken -= count;
                if let Some(h) = self.hash(i) {
                    self.insert(h, i);
                }
                i += 1;
            }
        }
    }

    /// What run `i` (an anchor: at least [`ANCHOR`] bytes), the next two runs' bytes and the next
    /// run's length hash to, for the chains; `None` for a shorter run, one too near the end, or one
    /// next to a pattern's repeats.
    #[inline(always)]
    fn hash(&self, i: usize) -> Option<usize> {
        let runs = self.runs.get(i..i + 4)?;
        let [a, b, c] = [0, 1, 2].map(|k| runs[k]);
        if (a | b | c) & u64::from(REPEATS) != 0 || (b >> BYTE_BITS) - (a >> BYTE_BITS) < ANCHOR {
            return None;
        }
        let next = ((c >> BYTE_BITS) - (b >> BYTE_BITS)).min(255) as u32;
        let [a, b, c] = [a, b, c].map(|r| (r & BYTE_MASK) as u32);
        let key = a | b << 8 | c << 16 | next << 24;
        Some((key.wrapping_mul(0x9e37_79b1) >> self.shift) as usize)
    }

    /// Puts run `i` at the head of its hash's chain.
    #[inline(always)]
    fn insert(&mut self, h: usize, i: usize) {
        self.chain[i] = self.head[h];
        self.head[h] = i as u32;
    }

    /// The far match that saves most for run `i`, of whose bytes `left` are still to code (`fresh`:
    /// all of them), among the [`PROBES`] nearest runs of its hash `h` within the window. A candidate
    /// run of the same byte ends `distance` before run `i` does; the runs after both are compared
    /// pair by pair (the same byte and length, or for the last the same byte, taken in part), and the
    /// match begins with as many of run `i`'s last bytes as the candidate has (at most 258 bytes in
    /// all). Every run compared is in the stream before the match ends, so where a match overlaps
    /// itself it still copies what is there. `None` where no match saves a bit.
    #[inline(always)]
    fn far_match(&self, h: usize, i: usize, left: u64, fresh: bool) -> Option<Found> {
        let runs = &self.runs[..];
        let n = runs.len() - 1;
        let count = |r: usize| (runs[r + 1] >> BYTE_BITS) - (runs[r] >> BYTE_BITS);
        let end = runs[i + 1] >> BYTE_BITS;
        let mut best: Option<Found> = None;
        let mut j = self.head[h];
        for _ in 0..PROBES {
            if j == NONE {
                break;
            }
            let candidate = j as usize;
            j = self.chain[candidate];
            let distance = end - (runs[candidate + 1] >> BYTE_BITS);
            if distance > WINDOW {
                break;
            }
            if (runs[candidate] ^ runs[i]) & BYTE_MASK != 0 {
                continue;
            }
            // The runs after both, compared as words: a run of the same byte beginning `distance`
            // after the candidate's differs from it by `delta`, and is the same run if the next one
            // does too. `rest` bytes match, saving `saved` bits.
            let delta = distance << BYTE_BITS;
            let (mut rest, mut saved, mut k) = (0, 0, 1);
            while i + k < n {
                let a = runs[i + k];
                if a.wrapping_sub(runs[candidate + k]) != delta || a & u64::from(REPEATS) != 0 {
                    break;
                }
                let next = runs[i + k + 1];
                let ca = (next >> BYTE_BITS) - (a >> BYTE_BITS);
                if next.wrapping_sub(runs[candidate + k + 1]) == delta && ca < LONGEST as u64 - rest {
                    rest += ca;
                    saved += run_bits(ca, true);
                    k += 1;
                    continue;
                }
                let part = ca.min(count(candidate + k)).min(LONGEST as u64 - 1 - rest);
                if part > 0 {
                    rest += part;
                    saved += run_bits(ca, true) - run_bits(ca - part, false);
                }
                break;
            }
            let first = left.min(count(candidate)).min(LONGEST as u64 - rest);
            let length = first + rest;
            if length < 3 {
                continue;
            }
            let (_, _, length_extra) = LENGTH_SYMBOLS[length as usize];
            let (_, _, distance_extra) = distance_code(distance as u32);
            let cost = FAR_BITS + i64::from(length_extra) + i64::from(distance_extra);
            let gain = saved + run_bits(left, fresh) - run_bits(left - first, fresh) - cost;
            if best.is_none_or(|b| gain > b.gain) {
                best = Some(Found {
                    first,
                    length,
                    distance,
                    gain,
                });
            }
        }
        best.filter(|b| b.gain > 0)
    }

    /// `count` bytes of one byte as symbols: a literal unless the byte before is the same (`fresh`
    /// false), then matches one byte back (copies of the byte before) of at most 258 bytes, never
    /// leaving one or two bytes that a match cannot take when it can be helped.
    #[inline]
    fn run(&mut self, byte: u8, count: u64, fresh: bool) {
        if count == 1 && fresh {
            self.literal(byte);
            return;
        }
        let mut left = count as usize;
        if fresh && left > 0 {
            self.literal(byte);
            left -= 1;
        }
        while left >= 3 {
            let mut take = left.min(LONGEST);
            if (1..3).contains(&(left - take)) {
                take = left - 3;
            }
            self.symbols.push(MATCH + take as u16);
            self.counts[usize::from(LENGTH_SYMBOLS[take].0)] += 1;
            left -= take;
        }
        for _ in 0..left {
            self.literal(byte);
        }
    }

    /// A pattern's `count` repeated bytes (at least 3) as matches one pattern back.
    fn repeats(&mut self, count: u64) {
        let mut left = count as usize;
        while left > 0 {
            let mut take = left.min(LONGEST);
            if (1..3).contains(&(left - take)) {
                take = left - 3;
            }
            self.symbols.push(PATTERN_MATCH + take as u16);
            self.counts[usize::from(LENGTH_SYMBOLS[take].0)] += 1;
            // Distance k is distance code k - 1 (codes 0 to 3 are distances 1 to 4).
            self.distance_counts[self.pattern - 1] += 1;
            left -= take;
        }
    }

    /// Adler-32 over `reps` copies of `pattern`, in closed form: with `s` the pattern's sum and `w` its
    /// bytes weighted by how many of the pattern's sums of `a` each is in (`k` for the first, 1 for the
    /// last), copy `j` begins at `a + j·s`, so `b` grows by `reps·k·a + k·s·reps(reps-1)/2 + reps·w`
    /// and `a` by `reps·s`.
    fn sum_pattern(&mut self, pattern: &[u8], reps: usize) {
        self.reduce();
        let k = pattern.len() as u128;
        let s: u128 = pattern.iter().map(|b| u128::from(*b)).sum();
        let w: u128 = pattern
            .iter()
            .zip((1..=k).rev())
            .map(|(b, weight)| u128::from(*b) * weight)
            .sum();
        let (n, a, modulus) = (reps as u128, u128::from(self.a), u128::from(ADLER));
        let b = u128::from(self.b) + n * k % modulus * a + k * s * (n * n.saturating_sub(1) / 2) % modulus + n * w;
        self.b = (b % modulus) as u64;
        self.a = ((a + n * s) % modulus) as u64;
    }

    /// Reduces Adler-32's sums modulo 65521.
    fn reduce(&mut self) {
        self.a %= ADLER;
        self.b %= ADLER;
        self.unreduced = 0;
    }

    #[inline]
    fn literal(&mut self, byte: u8) {
        self.symbols.push(u16::from(byte));
        self.counts[usize::from(byte)] += 1;
    }

    /// Adler-32 over `count` copies of `byte`, in closed form: `a` grows by `count·byte` and `b` by the
    /// `count` successive values of `a`, `count·a + byte·count·(count+1)/2`. The sums are reduced
    /// modulo 65521 only once 2^24 bytes have gone by (before any product could overflow 64 bits):
    /// most runs are a byte or two, and a reduction per run was a fifth of an EXR frame's time.
    fn sum(&mut self, byte: u8, count: usize) {
        let mut n = count as u64;
        while n > 0 {
            let step = n.min(Self::UNREDUCED);
            if self.unreduced + step > Self::UNREDUCED {
                self.reduce();
            }
            self.b += step * self.a + u64::from(byte) * (step * (step + 1) / 2);
            self.a += step * u64::from(byte);
            self.unreduced += step;
            n -= step;
        }
    }
}

/// Deflates `bytes` as runs: what a [`RunDeflater`] makes of them.
#[cfg(test)]
pub fn deflate_runs(bytes: &[u8]) -> Vec<u8> {
    deflate_with(RunDeflater::new(), bytes).0
}

/// Deflates `bytes` as runs with `deflater`: the stream, and the far matches it holds (length and
/// distance).
#[cfg(test)]
fn deflate_with(mut deflater: RunDeflater, bytes: &[u8]) -> (Vec<u8>, Vec<(u16, u16)>) {
    for run in bytes.chunk_by(|a, b| a == b) {
        deflater.push(run[0], run.len());
    }
    let stream = deflater.finish().to_vec();
    (stream, std::mem::take(&mut deflater.made))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inflate(stream: &[u8], len: usize) -> Vec<u8> {
        let mut out = vec![0; len + 16];
        let (got, rc) = zlib_rs::decompress_slice(&mut out, stream, zlib_rs::InflateConfig::default());
        assert_eq!(
            rc,
            zlib_rs::ReturnCode::Ok,
            "zlib-rs inflates the stream and accepts its Adler-32"
        );
        got.to_vec()
    }

    /// Runs of every length around the match limits, every byte value, an empty stream, and a long run
    /// whose Adler-32 sums wrap many times: each inflates to exactly its bytes.
    #[test]
    fn streams_inflate_to_their_bytes() {
        let mut cases: Vec<Vec<u8>> = vec![Vec::new(), vec![7], (0..=255).collect(), vec![255; 5_000_000]];
        for n in [1, 2, 3, 4, 5, 257, 258, 259, 260, 261, 262, 516, 517, 518, 519] {
            cases.push([vec![128; n], vec![3], vec![128; n + 1], vec![200; n]].concat());
        }
        let mut state = 1u32;
        let mut noisy = Vec::new();
        for _ in 0..20_000 {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let run = 1 + (state >> 20) as usize % 600;
            noisy.extend(std::iter::repeat_n((state >> 8) as u8 % 5 + 126, run));
        }
        cases.push(noisy);
        for bytes in cases {
            for far in [false, true] {
                let stream = deflate_with(deflater(far), &bytes).0;
                assert_eq!(inflate(&stream, bytes.len()), bytes, "{} bytes, {far}", bytes.len());
                let adler = u32::from_be_bytes(stream[stream.len() - 4..].try_into().unwrap());
                assert_eq!(adler, zlib_rs::adler32::adler32(1, &bytes), "{} bytes", bytes.len());
            }
        }
    }

    /// Random streams of runs and repeated patterns (each stream's patterns of one length, 2 to 4
    /// bytes, a few of other lengths or of one byte, which go in as runs; repeats from one to
    /// thousands, across the 2^24 bytes after which Adler-32's sums are reduced), half of them with
    /// far matches: zlib-rs inflates each to exactly its bytes and accepts its Adler-32, and the png
    /// crate's inflater (fdeflate) reads it too.
    #[test]
    fn random_runs_and_patterns_inflate_to_their_bytes() {
        let mut next = crate::export::xorshift(0x2545_f491);
        for case in 0..300 {
            let k = 2 + case % 3;
            let mut deflater = deflater(case % 2 == 1);
            let mut bytes = Vec::new();
            for _ in 0..next() % 200 {
                let byte = [0, 1, 128, 255][next() as usize % 4].max(next() as u8 & 0x0f);
                let reps = match next() % 8 {
                    0 => 1 + next() as usize % 10_000,
                    1 if case == 7 => 1 << 22,
                    _ => 1 + next() as usize % 6,
                };
                if next().is_multiple_of(2) {
                    deflater.push(byte, reps);
                    bytes.extend(std::iter::repeat_n(byte, reps));
                } else {
                    let len = if next().is_multiple_of(10) {
                        1 + next() as usize % 4
                    } else {
                        k
                    };
                    let mut pattern: Vec<u8> = (0..len).map(|_| next() as u8 % 4).collect();
                    if next().is_multiple_of(10) {
                        pattern.fill(byte);
                    }
                    deflater.push_pattern(&pattern, reps);
                    bytes.extend(pattern.repeat(reps));
                }
            }
            let stream = deflater.finish().to_vec();
            inflates_to(&stream, &bytes, &format!("case {case}"));
        }
    }

    fn deflater(far: bool) -> RunDeflater {
        if far {
            RunDeflater::with_far_matches()
        } else {
            RunDeflater::new()
        }
    }

    /// zlib-rs inflates `stream` to exactly `bytes` and accepts its Adler-32, and so does fdeflate
    /// (the png crate's inflater).
    fn inflates_to(stream: &[u8], bytes: &[u8], case: &str) {
        assert!(inflate(stream, bytes.len()) == bytes, "{case}: {} bytes", bytes.len());
        let adler = u32::from_be_bytes(stream[stream.len() - 4..].try_into().unwrap());
        assert_eq!(adler, zlib_rs::adler32::adler32(1, bytes), "{case}");
        let mut decompressor = fdeflate::Decompressor::new();
        let mut out = vec![0; bytes.len() + 16];
        let (read, written) = decompressor.read(stream, &mut out, 0, true).unwrap();
        assert!(decompressor.is_done() && read == stream.len(), "{case}");
        assert!(out[..written] == bytes[..], "{case}: fdeflate");
    }

    /// A stretch like an anti-aliased edge's bytes after a flat colour's zeros: `zeros` zeros (an
    /// anchor), then `len` bytes of 1 to 250, runs of one or two.
    fn stretch(next: &mut impl FnMut() -> u32, zeros: usize, len: usize) -> Vec<u8> {
        let mut bytes = vec![0; zeros];
        while bytes.len() < zeros + len {
            let byte = 1 + (next() % 250) as u8;
            let n = 1 + usize::from(next().is_multiple_of(4));
            bytes.extend(std::iter::repeat_n(byte, n));
        }
        bytes.truncate(zeros + len);
        bytes
    }

    /// Far matches where they can be and not where they cannot: the second copy of a stretch is one
    /// match at its distance, from right after the header (the first copy first in the stream), at
    /// distances 5, 961 (a row of 320 RGB pixels) and 32768 (the whole window), but never from
    /// 32769 back; a long repeat is matches of 258; each stream inflates to its bytes.
    #[test]
    fn far_matches_reach_the_window_and_no_further() {
        let mut next = crate::export::xorshift(0x0bad_cafe);
        let a = stretch(&mut next, 4, 60);
        // A filler of one byte that is not in the stretch, `gap` bytes long.
        let with_gap = |gap: usize| [a.clone(), vec![255; gap], a.clone(), vec![254; 3]].concat();
        for (gap, distance) in [(0, 64), (961 - 64, 961), (32768 - 64, 32768), (32769 - 64, 32769)] {
            let bytes = with_gap(gap);
            let (stream, made) = deflate_with(deflater(true), &bytes);
            inflates_to(&stream, &bytes, &format!("gap {gap}"));
            assert!(made.iter().all(|(_, d)| u64::from(*d) <= WINDOW), "{made:?}");
            // The second copy (its zeros and the 60 bytes after them) is one match.
            let found = made.contains(&(64, distance as u16));
            assert_eq!(found, distance <= 32768, "gap {gap}: {made:?}");
        }
        // A short repeat 5 bytes back: 0 0 x y z 0 0 x y z.
        let bytes = [0, 0, 7, 9, 11, 0, 0, 7, 9, 11, 13];
        let (stream, made) = deflate_with(deflater(true), &bytes);
        inflates_to(&stream, &bytes, "distance 5");
        assert_eq!(made, [(5, 5)]);
        // 700 bytes repeated: two matches of 258 and the rest.
        let long = stretch(&mut next, 2, 700);
        let bytes = [long.clone(), vec![255; 100], long.clone()].concat();
        let (stream, made) = deflate_with(deflater(true), &bytes);
        inflates_to(&stream, &bytes, "a long repeat");
        assert!(made.iter().filter(|m| **m == (258, 802)).count() >= 2, "{made:?}");
    }

    /// Random streams made of stretches, long runs, patterns' repeats and copies of what came before
    /// (from a few bytes to beyond the window back, of up to 600 bytes, starting anywhere: inside a
    /// run, a stretch or a pattern), over and over: each inflates to its bytes (zlib-rs and
    /// fdeflate), far matches are found in nearly every stream, and the streams are smaller than
    /// without.
    #[test]
    fn random_streams_with_repeats_inflate_to_their_bytes() {
        let mut next = crate::export::xorshift(0x5eed_1e55);
        let (mut with, mut without, mut matched) = (0, 0, 0);
        for case in 0..200 {
            let mut pushes: Vec<(Vec<u8>, usize)> = Vec::new();
            let mut bytes: Vec<u8> = Vec::new();
            let k = 3 + case % 2;
            while bytes.len() < 5_000 + (case % 7) * 10_000 {
                let piece = match next() % 10 {
                    0..=3 => {
                        let (zeros, len) = (1 + next() as usize % 40, 1 + next() as usize % 80);
                        (stretch(&mut next, zeros, len), 1)
                    }
                    4 => (vec![next() as u8; 1 + next() as usize % 3000], 1),
                    5 => ((0..k).map(|_| next() as u8).collect(), 1 + next() as usize % 50),
                    _ if !bytes.is_empty() => {
                        let back = 1 + next() as usize % bytes.len().min(40_000);
                        let start = bytes.len() - back;
                        let len = (1 + next() as usize % 600).min(back);
                        (bytes[start..start + len].to_vec(), 1)
                    }
                    _ => continue,
                };
                bytes.extend(piece.0.repeat(piece.1));
                pushes.push(piece);
            }
            let mut streams = Vec::new();
            for far in [false, true] {
                let mut deflater = deflater(far);
                for (piece, reps) in &pushes {
                    if *reps > 1 {
                        deflater.push_pattern(piece, *reps);
                    } else {
                        for run in piece.chunk_by(|a, b| a == b) {
                            deflater.push(run[0], run.len());
                        }
                    }
                }
                let stream = deflater.finish().to_vec();
                inflates_to(&stream, &bytes, &format!("case {case}, far {far}"));
                matched += usize::from(far && !deflater.made.is_empty());
                streams.push(stream.len());
            }
            without += streams[0];
            with += streams[1];
        }
        assert!(matched > 190, "far matches in {matched} streams of 200");
        assert!(
            with * 10 < without * 9,
            "{with} bytes with far matches, {without} without"
        );
    }

    /// A long run costs at most a literal and 13 bits per 258 bytes after it (what deflate's fixed
    /// codes give); with codes made for it, about 3.
    #[test]
    fn long_runs_cost_a_few_bits() {
        let stream = deflate_runs(&[128; 258 * 1000 + 1]);
        assert!(stream.len() < 2 + 1000 * 3 / 8 + 40 + 4, "{} bytes", stream.len());
        // Seven bytes: fixed codes (46 bits) beat a dynamic block's header.
        assert_eq!(deflate_runs(&[1, 2, 3, 3, 3, 3, 3]).len(), 2 + 6 + 4);
    }

    /// Code lengths stay within deflate's limits even where an unbounded Huffman code would be 29
    /// bits deep (Fibonacci counts), every code is complete (Kraft sum exactly 1, which strict
    /// inflaters require of the code-length code), and a lone symbol still gets a two-symbol code.
    #[test]
    fn code_lengths_are_bounded_and_complete() {
        let mut fibonacci = [1u32; 30];
        for i in 2..30 {
            fibonacci[i] = fibonacci[i - 1] + fibonacci[i - 2];
        }
        let mut huffman = Huffman::new();
        assert!(huffman.lengths(&fibonacci).iter().any(|l| *l > 15));
        let short: [u32; 19] = fibonacci[..19].try_into().unwrap();
        let lone = [0, 0, 9, 0];
        let cases: [(&[u32], Vec<u8>, u8); 3] = [
            (&fibonacci, huffman.code_lengths(&fibonacci, 15).to_vec(), 15),
            (&short, huffman.code_lengths(&short, 7).to_vec(), 7),
            (&lone, huffman.code_lengths(&lone, 7).to_vec(), 7),
        ];
        for (counts, lengths, limit) in cases {
            assert!(lengths.iter().all(|l| *l <= limit), "{lengths:?}");
            let kraft: f64 = lengths
                .iter()
                .filter(|l| **l > 0)
                .map(|l| 0.5f64.powi(i32::from(*l)))
                .sum();
            assert_eq!(kraft, 1.0, "{lengths:?}");
            for (count, length) in counts.iter().zip(&lengths) {
                assert!(*count == 0 || *length > 0, "every used symbol has a code: {lengths:?}");
            }
        }
        // A stream whose literal counts are that skewed still inflates.
        let skewed: Vec<u8> = fibonacci
            .iter()
            .enumerate()
            .flat_map(|(i, n)| (0..*n.min(&100_000)).map(move |k| if k % 2 == 0 { i as u8 } else { 200 }))
            .collect();
        assert_eq!(inflate(&deflate_runs(&skewed), skewed.len()), skewed);
    }
}
