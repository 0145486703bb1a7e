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
//! and then matches a pattern back ([`RunDeflater::push_pattern`]), summed in closed form too. The stream is ordinary zlib (RFC 1950): every inflater reads it (tests inflate it with
//! zlib-rs, and the exr crate reads the files with its own inflater).

/// zlib's two header bytes: deflate with a 32 KiB window, no preset dictionary, the check bits that
/// make the pair a multiple of 31 (matches reach at most [`RunDeflater::PATTERN`] bytes back, so any
/// window would do).
const HEADER: [u8; 2] = [0x78, 0x01];

/// Adler-32's modulus.
const ADLER: u64 = 65_521;

/// The longest match deflate codes.
const LONGEST: usize = 258;

/// A Huffman code, its bits reversed into the order they are written, and its length.
#[derive(Clone, Copy, Default)]
struct Code {
    bits: u32,
    len: u32,
}

/// Writes a zlib stream of one final block; bytes come in as runs ([`RunDeflater::push`],
/// [`RunDeflater::push_pattern`]) and leave as literals and matches one byte or one pattern back, coded
/// with Huffman codes made for them (or deflate's fixed codes where those come out shorter, as for a
/// block of a few bytes).
pub struct RunDeflater {
    /// The stream being written; kept, with `symbols` and `coded`, from one stream to the next.
    out: Vec<u8>,
    /// A dynamic block's code lengths, run-length coded.
    coded: Vec<(usize, u32, u32)>,
    /// The block's symbols: a literal byte, [`MATCH`] plus the length of a match one byte back, or
    /// [`PATTERN_MATCH`] plus the length of a match one pattern back.
    symbols: Vec<u16>,
    /// How often each literal/length symbol (0..=285) is used.
    counts: [u32; 286],
    /// How often each distance code is used: 0 (one byte back), and the pattern's.
    distance_counts: [u32; DISTANCES],
    /// The length of the patterns of this stream ([`RunDeflater::push_pattern`]): 0 until the first.
    pattern: usize,
    /// The run being gathered: adjacent pushes of one byte are one run.
    byte: u8,
    count: usize,
    /// Adler-32's two sums, and how many bytes they have taken since they were last reduced.
    a: u64,
    b: u64,
    unreduced: u64,
    /// Every symbol's whole code for the block being written: a literal's, or a match's length code,
    /// extra bits and distance.
    codes: [Code; SYMBOLS],
    huffman: Huffman,
}

/// Symbols from here up are matches one byte back: `MATCH + length`.
const MATCH: u16 = 256;

/// Symbols from here up are matches one pattern back: `PATTERN_MATCH + length`.
const PATTERN_MATCH: u16 = MATCH + LONGEST as u16 + 1;

/// How many symbols there are: literals and both kinds of match.
const SYMBOLS: usize = PATTERN_MATCH as usize + LONGEST + 1;

/// The distance codes used: 0 (distance 1), and up to code 3 (distance 4), the longest pattern.
const DISTANCES: usize = 4;

/// Deflate's length codes 257..=284: (first length, extra bits); 285 is 258 alone.
const LENGTHS: [(usize, u32); 28] = [
    (3, 0),
    (4, 0),
    (5, 0),
    (6, 0),
    (7, 0),
    (8, 0),
    (9, 0),
    (10, 0),
    (11, 1),
    (13, 1),
    (15, 1),
    (17, 1),
    (19, 2),
    (23, 2),
    (27, 2),
    (31, 2),
    (35, 3),
    (43, 3),
    (51, 3),
    (59, 3),
    (67, 4),
    (83, 4),
    (99, 4),
    (115, 4),
    (131, 5),
    (163, 5),
    (195, 5),
    (227, 5),
];

/// Each match length's symbol (257..=285), the value of its extra bits and their count, made at
/// compile time.
const LENGTH_SYMBOLS: [(u16, u8, u8); LONGEST + 1] = {
    let mut table = [(0, 0, 0); LONGEST + 1];
    let mut i = 0;
    while i < LENGTHS.len() {
        let (base, extra) = LENGTHS[i];
        let mut length = base;
        while length < base + (1 << extra) && length < LONGEST {
            table[length] = (257 + i as u16, (length - base) as u8, extra as u8);
            length += 1;
        }
        i += 1;
    }
    table[LONGEST] = (285, 0, 0);
    table
};

/// Deflate's fixed Huffman code lengths of the 288 literal/length symbols (RFC 1951 §3.2.6); the two
/// never used (286, 287) still hold codes, before the 9-bit ones.
const FIXED_LENGTHS: [u8; 288] = {
    let mut lengths = [8; 288];
    let mut symbol = 144;
    while symbol < 256 {
        lengths[symbol] = 9;
        symbol += 1;
    }
    while symbol < 280 {
        lengths[symbol] = 7;
        symbol += 1;
    }
    lengths
};

/// The fixed codes, made once.
fn fixed_codes() -> &'static [Code; 288] {
    static CODES: std::sync::OnceLock<[Code; 288]> = std::sync::OnceLock::new();
    CODES.get_or_init(|| canonical(&FIXED_LENGTHS))
}

/// The order in which a dynamic block gives the code lengths of the code-length alphabet.
const CODE_LENGTH_ORDER: [usize; 19] = [16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15];

/// The most symbols an alphabet has here (the literal/length alphabet with its two unused codes).
const MOST_SYMBOLS: usize = 288;

/// Buffers for building Huffman codes, kept from one block to the next: a ZIPS frame builds 2,160
/// codes, and zeroing fresh buffers for each was more work than building them. Every entry is written
/// before it is read, so nothing is cleared between codes.
struct Huffman {
    leaves: [(u32, u16); MOST_SYMBOLS],
    /// Nodes: the leaves, then each merge in order.
    weight: [u64; 2 * MOST_SYMBOLS],
    /// The parent of every node but the root.
    parent: [u16; 2 * MOST_SYMBOLS],
    depth: [u8; 2 * MOST_SYMBOLS],
}

impl Huffman {
    fn new() -> Huffman {
        Huffman {
            leaves: [(0, 0); MOST_SYMBOLS],
            weight: [0; 2 * MOST_SYMBOLS],
            parent: [0; 2 * MOST_SYMBOLS],
            depth: [0; 2 * MOST_SYMBOLS],
        }
    }

    /// Huffman code lengths, at most `limit` bits, for symbols used `counts` times (0: unused). The
    /// code is always complete (at least two symbols have a code: some inflaters refuse a lone one),
    /// and ties are broken by symbol, so the lengths depend only on the counts.
    fn code_lengths<const N: usize>(&mut self, counts: &[u32; N], limit: u8) -> [u8; N] {
        let mut counts = *counts;
        let used = counts.iter().filter(|c| **c > 0).count();
        for c in counts.iter_mut().filter(|c| **c == 0).take(2usize.saturating_sub(used)) {
            *c = 1;
        }
        loop {
            let lengths = self.lengths(&counts);
            if lengths.iter().all(|l| *l <= limit) {
                return lengths;
            }
            // Flatter counts give a shallower tree; deflate's alphabets are small, so a few halvings do.
            for c in counts.iter_mut().filter(|c| **c > 0) {
                *c = (*c >> 1).max(1);
            }
        }
    }

    /// Unbounded Huffman code lengths by the two-queue method over leaves sorted by count then symbol
    /// (at least two used symbols).
    fn lengths<const N: usize>(&mut self, counts: &[u32; N]) -> [u8; N] {
        const { assert!(N <= MOST_SYMBOLS) };
        let mut n = 0;
        for (symbol, count) in counts.iter().enumerate().filter(|(_, c)| **c > 0) {
            self.leaves[n] = (*count, symbol as u16);
            n += 1;
        }
        let leaves = &mut self.leaves[..n];
        leaves.sort_unstable();
        let (weight, parent, depth) = (&mut self.weight, &mut self.parent, &mut self.depth);
        for (w, (count, _)) in weight.iter_mut().zip(leaves.iter()) {
            *w = u64::from(*count);
        }
        let (mut next_leaf, mut next_merged) = (0, n);
        for node in n..2 * n - 1 {
            let mut lightest = || {
                if next_leaf < n && (next_merged >= node || weight[next_leaf] <= weight[next_merged]) {
                    next_leaf += 1;
                    next_leaf - 1
                } else {
                    next_merged += 1;
                    next_merged - 1
                }
            };
            let (a, b) = (lightest(), lightest());
            weight[node] = weight[a] + weight[b];
            parent[a] = node as u16;
            parent[b] = node as u16;
        }
        depth[2 * n - 2] = 0;
        for node in (0..2 * n - 2).rev() {
            depth[node] = depth[usize::from(parent[node])] + 1;
        }
        let mut lengths = [0; N];
        for (leaf, (_, symbol)) in leaves.iter().enumerate() {
            lengths[usize::from(*symbol)] = depth[leaf];
        }
        lengths
    }
}

/// Canonical Huffman codes for code lengths (RFC 1951 §3.2.2), reversed into the order their bits are
/// written.
fn canonical<const N: usize>(lengths: &[u8; N]) -> [Code; N] {
    let mut per_length = [0u32; 16];
    for l in lengths.iter().filter(|l| **l > 0) {
        per_length[usize::from(*l)] += 1;
    }
    let mut next = [0u32; 16];
    let mut code = 0;
    for bits in 1..16 {
        code = (code + per_length[bits - 1]) << 1;
        next[bits] = code;
    }
    lengths.map(|l| {
        let len = u32::from(l);
        if len == 0 {
            return Code::default();
        }
        let code = next[len as usize];
        next[len as usize] += 1;
        Code {
            bits: code.reverse_bits() >> (32 - len),
            len,
        }
    })
}

/// The code lengths of a dynamic block's two alphabets, run-length coded with the code-length
/// alphabet's symbols 0..=15 (a length), 16 (the previous length 3–6 more times), 17 (3–10 zeros) and
/// 18 (11–138 zeros): `(symbol, extra bits, their count)`.
fn run_length_coded(lengths: &[u8], coded: &mut Vec<(usize, u32, u32)>) {
    coded.clear();
    for run in lengths.chunk_by(|a, b| a == b) {
        let (length, mut left) = (run[0], run.len());
        if length == 0 {
            while left >= 11 {
                let n = left.min(138);
                coded.push((18, (n - 11) as u32, 7));
                left -= n;
            }
            if left >= 3 {
                coded.push((17, (left - 3) as u32, 3));
                left = 0;
            }
        } else {
            coded.push((usize::from(length), 0, 0));
            left -= 1;
            while left >= 3 {
                let n = left.min(6);
                coded.push((16, (n - 3) as u32, 2));
                left -= n;
            }
        }
        coded.extend(std::iter::repeat_n((usize::from(length), 0, 0), left));
    }
}

/// The bits of one block on their way to `out`.
struct Bits<'a> {
    out: &'a mut Vec<u8>,
    /// Bits not yet in `out`, the first written in the lowest bit (deflate packs bits that way).
    bits: u64,
    count: u32,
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

    /// Every symbol's code. A code is at most 23 bits (a 15-bit length code, 5 extra bits and a
    /// distance code of at most 3 bits: there are at most [`DISTANCES`]), so two of them fit in the
    /// 64-bit buffer over the at most 7 bits left of a byte: two codes at a time go in, and the
    /// buffer's 8 bytes are written unconditionally and the position moved by the whole bytes among
    /// them — no branch per code on whether to write.
    fn symbols(&mut self, codes: &[Code; SYMBOLS], symbols: &[u16]) {
        while self.count >= 8 {
            self.out.push(self.bits as u8);
            self.bits >>= 8;
            self.count -= 8;
        }
        let mut at = self.out.len();
        // Two codes (46 bits) and the 7 left make 53 bits: at most 6 whole bytes a step.
        self.out.resize(at + 3 * symbols.len() + 8, 0);
        let (mut bits, mut count) = (self.bits, self.count);
        let mut step = |pair: &[u16], out: &mut [u8]| {
            for symbol in pair {
                let code = codes[usize::from(*symbol)];
                bits |= u64::from(code.bits) << count;
                count += code.len;
            }
            out[at..at + 8].copy_from_slice(&bits.to_le_bytes());
            let whole = count / 8;
            at += whole as usize;
            bits >>= 8 * whole;
            count -= 8 * whole;
        };
        let pairs = symbols.chunks_exact(2);
        let last = pairs.remainder();
        for pair in pairs {
            step(pair, &mut self.out[..]);
        }
        step(last, &mut self.out[..]);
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

impl RunDeflater {
    /// How many bytes Adler-32's sums may take between reductions ([`RunDeflater::sum`]).
    const UNREDUCED: u64 = 1 << 24;

    /// The longest pattern [`RunDeflater::push_pattern`] repeats by matches (an RGBA pixel).
    pub const PATTERN: usize = DISTANCES;

    /// A deflater for one stream after another, each begun by the first [`RunDeflater::push`] after
    /// `new` or [`RunDeflater::finish`].
    pub fn new() -> RunDeflater {
        RunDeflater {
            out: Vec::new(),
            coded: Vec::new(),
            symbols: Vec::new(),
            counts: [0; 286],
            distance_counts: [0; DISTANCES],
            pattern: 0,
            byte: 0,
            count: 0,
            a: 1,
            b: 0,
            unreduced: 0,
            codes: [Code::default(); SYMBOLS],
            huffman: Huffman::new(),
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
        let mut left = repeat;
        while left > 0 {
            let mut take = left.min(LONGEST);
            if (1..3).contains(&(left - take)) {
                take = left - 3;
            }
            self.symbols.push(PATTERN_MATCH + take as u16);
            self.counts[usize::from(LENGTH_SYMBOLS[take].0)] += 1;
            // Distance k is distance code k - 1 (codes 0 to 3 are distances 1 to 4).
            self.distance_counts[k - 1] += 1;
            left -= take;
        }
    }

    /// Ends the block and the stream (the codes, every symbol, the end of block, Adler-32) and gets
    /// ready for the next stream.
    pub fn finish(&mut self) -> &[u8] {
        self.flush_run();
        self.counts[256] = 1;
        let literal_lengths = self.huffman.code_lengths(&self.counts, 15);
        // Matches one byte back are the others (distance code 0), counted here rather than per match.
        let matches: u64 = self.counts[257..].iter().map(|c| u64::from(*c)).sum();
        let pattern_matches: u32 = self.distance_counts[1..].iter().sum();
        self.distance_counts[0] = matches as u32 - pattern_matches;
        // Without patterns, only code 0 is used, and code 1 makes the code complete: [1, 1].
        let distance_lengths = self.huffman.code_lengths(&self.distance_counts, 15);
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

        // Both blocks' sizes in bits, less what they share (three header bits, the lengths' extra
        // bits): the fixed block wins for a few bytes, where a dynamic block's header weighs most.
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
        bits.symbols(codes, &self.symbols);
        bits.code(literal_codes[256]);
        bits.align();
        let adler = (((self.b % ADLER) << 16) | (self.a % ADLER)) as u32;
        self.out.extend_from_slice(&adler.to_be_bytes());
        self.coded = coded;
        self.symbols.clear();
        self.counts = [0; 286];
        (self.distance_counts, self.pattern) = ([0; DISTANCES], 0);
        (self.byte, self.a, self.b, self.unreduced) = (0, 1, 0, 0);
        &self.out
    }

    /// The gathered run as symbols: a literal, then distance-1 matches (copies of the byte before) of
    /// at most 258 bytes, never leaving one or two bytes that a match cannot take when it can be helped.
    /// A run of one byte, the commonest (an anti-aliased pixel's sample), takes the short way.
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
                self.literal(byte);
            }
            count => self.flush_long_run(count),
        }
    }

    fn flush_long_run(&mut self, count: usize) {
        let byte = self.byte;
        self.sum(byte, count);
        self.literal(byte);
        let mut left = count - 1;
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
    let mut deflater = RunDeflater::new();
    for run in bytes.chunk_by(|a, b| a == b) {
        deflater.push(run[0], run.len());
    }
    deflater.finish().to_vec()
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
            let stream = deflate_runs(&bytes);
            assert_eq!(inflate(&stream, bytes.len()), bytes, "{} bytes", bytes.len());
            let adler = u32::from_be_bytes(stream[stream.len() - 4..].try_into().unwrap());
            assert_eq!(adler, zlib_rs::adler32::adler32(1, &bytes), "{} bytes", bytes.len());
        }
    }

    /// Random streams of runs and repeated patterns (each stream's patterns of one length, 2 to 4
    /// bytes, a few of other lengths or of one byte, which go in as runs; repeats from one to
    /// thousands, across the 2^24 bytes after which Adler-32's sums are reduced): zlib-rs inflates
    /// each to exactly its bytes and accepts its Adler-32, and the png crate's inflater (fdeflate)
    /// reads it too.
    #[test]
    fn random_runs_and_patterns_inflate_to_their_bytes() {
        let mut next = crate::export::xorshift(0x2545_f491);
        for case in 0..300 {
            let k = 2 + case % 3;
            let mut deflater = RunDeflater::new();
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
            assert_eq!(
                inflate(&stream, bytes.len()),
                bytes,
                "case {case}: {} bytes",
                bytes.len()
            );
            let adler = u32::from_be_bytes(stream[stream.len() - 4..].try_into().unwrap());
            assert_eq!(adler, zlib_rs::adler32::adler32(1, &bytes), "case {case}");
            let mut decompressor = fdeflate::Decompressor::new();
            let mut out = vec![0; bytes.len() + 16];
            let (read, written) = decompressor.read(&stream, &mut out, 0, true).unwrap();
            assert!(decompressor.is_done() && read == stream.len(), "case {case}");
            assert!(out[..written] == bytes[..], "case {case}: fdeflate");
        }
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
