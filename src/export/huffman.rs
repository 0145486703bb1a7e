//! Deflate's codes (RFC 1951): the length and distance codes' tables, the fixed Huffman code, and
//! Huffman codes built for a block's symbols, limited in length and complete, with the run-length
//! coding a dynamic block gives its code lengths in. [`super::zlib_runs`] writes streams with them.

/// The longest match deflate codes.
pub(super) const LONGEST: usize = 258;

/// A Huffman code, its bits reversed into the order they are written, and its length.
#[derive(Clone, Copy, Default)]
pub(super) struct Code {
    pub(super) bits: u32,
    pub(super) len: u32,
}

/// A distance's code (0..30), the value of its extra bits and how many there are (RFC 1951 §3.2.5).
pub(super) fn distance_code(distance: u32) -> (usize, u32, u32) {
    let d = distance - 1;
    if d < 4 {
        return (d as usize, 0, 0);
    }
    let high = 31 - d.leading_zeros();
    let extra = high - 1;
    ((2 * high + ((d >> extra) & 1)) as usize, d & ((1 << extra) - 1), extra)
}

/// Deflate's length codes 257..=284: (first length, extra bits); 285 is 258 alone.
pub(super) const LENGTHS: [(usize, u32); 28] = [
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
pub(super) const LENGTH_SYMBOLS: [(u16, u8, u8); LONGEST + 1] = {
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
pub(super) const FIXED_LENGTHS: [u8; 288] = {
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
pub(super) fn fixed_codes() -> &'static [Code; 288] {
    static CODES: std::sync::OnceLock<[Code; 288]> = std::sync::OnceLock::new();
    CODES.get_or_init(|| canonical(&FIXED_LENGTHS))
}

/// The order in which a dynamic block gives the code lengths of the code-length alphabet.
pub(super) const CODE_LENGTH_ORDER: [usize; 19] = [16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15];

/// The most symbols an alphabet has here (the literal/length alphabet with its two unused codes).
const MOST_SYMBOLS: usize = 288;

/// Buffers for building Huffman codes, kept from one block to the next: a ZIPS frame builds 2,160
/// codes, and zeroing fresh buffers for each was more work than building them. Every entry is written
/// before it is read, so nothing is cleared between codes.
pub(super) struct Huffman {
    leaves: [(u32, u16); MOST_SYMBOLS],
    /// Nodes: the leaves, then each merge in order.
    weight: [u64; 2 * MOST_SYMBOLS],
    /// The parent of every node but the root.
    parent: [u16; 2 * MOST_SYMBOLS],
    depth: [u8; 2 * MOST_SYMBOLS],
}

impl Huffman {
    pub(super) fn new() -> Huffman {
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
    pub(super) fn code_lengths<const N: usize>(&mut self, counts: &[u32; N], limit: u8) -> [u8; N] {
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
    pub(super) fn lengths<const N: usize>(&mut self, counts: &[u32; N]) -> [u8; N] {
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
pub(super) fn canonical<const N: usize>(lengths: &[u8; N]) -> [Code; N] {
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
pub(super) fn run_length_coded(lengths: &[u8], coded: &mut Vec<(usize, u32, u32)>) {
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
