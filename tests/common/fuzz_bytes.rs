//! Byte and text mutations, for every target: flips, inserts, deletes, splices with another
//! seed, repeated chunks, truncation and, for text, extreme numbers, odd strings, deep nesting
//! and repeated `"key": value` pairs.

use super::Rng;

pub const NASTY_NUMBERS: &[&str] = &["1e308", "-1e308", "1e-320", "0", "-0", "NaN", "1e999", "18446744073709551616", "-1", "0.0000001", "99999999", "3.4e38", "1e20"];
pub const NASTY_STRINGS: &[&str] = &["\"\"", "\"\\u001b[31m\"", "\"\\u0000\"", "\"../../etc/passwd\"", "null", "true", "[]", "{}", "\"nightstand-1\"", "\"bedroom\""];

/// One mutation of one seed (sometimes spliced with another).
pub fn mutate(rng: &mut Rng, seeds: &[Vec<u8>], text: bool) -> Vec<u8> {
    let mut b = seeds[rng.below(seeds.len())].clone();
    for _ in 0..1 + rng.below(4) {
        let len = b.len().max(1);
        match rng.below(if text { 12 } else { 7 }) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 => {
                let i = rng.below(len).min(b.len());
                b.insert(i, rng.next() as u8);
            }
            2 if !b.is_empty() => {
                let i = rng.below(b.len());
                let n = rng.below(16).min(b.len() - i);
                b.drain(i..i + n);
            }
            3 => {
                // Splice with another seed.
                let other = &seeds[rng.below(seeds.len())];
                let cut = rng.below(len).min(b.len());
                let from = rng.below(other.len().max(1)).min(other.len());
                b.truncate(cut);
                b.extend_from_slice(&other[from..]);
            }
            4 if !b.is_empty() => {
                // Repeat a chunk (lists that grow).
                let i = rng.below(b.len());
                let n = (1 + rng.below(64)).min(b.len() - i);
                let chunk = b[i..i + n].to_vec();
                for _ in 0..1 + rng.below(8) {
                    b.splice(i..i, chunk.iter().copied());
                }
            }
            5 => b.truncate(rng.below(len)),
            6 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] = [0u8, 0xff, b'"', b'{', b'[', b'\\', b'\n'][rng.below(7)];
            }
            7 => replace_token(rng, &mut b, NASTY_NUMBERS, |c| c.is_ascii_digit() || c == b'.' || c == b'-'),
            8 => replace_token(rng, &mut b, NASTY_STRINGS, |c| c == b'"'),
            9 => {
                let i = rng.below(len).min(b.len());
                let depth = 1 + rng.below(300);
                let nest: Vec<u8> = std::iter::repeat_n(b'[', depth).chain(std::iter::repeat_n(b']', depth)).collect();
                b.splice(i..i, nest);
            }
            10 => {
                // Repeat a "key": value pair (duplicate keys).
                if let Some(i) = find_byte(rng, &b, b',') {
                    let end = (i + 1 + rng.below(40)).min(b.len());
                    let pair = b[i..end].to_vec();
                    b.splice(i..i, pair);
                }
            }
            _ => {
                // A long run of one character.
                let i = rng.below(len).min(b.len());
                let c = [b'a', b'9', b' ', 0xe2][rng.below(4)];
                b.splice(i..i, std::iter::repeat_n(c, 1 + rng.below(5000)));
            }
        }
    }
    b
}

fn find_byte(rng: &mut Rng, b: &[u8], c: u8) -> Option<usize> {
    let hits: Vec<usize> = b.iter().enumerate().filter(|(_, x)| **x == c).map(|(i, _)| i).collect();
    (!hits.is_empty()).then(|| hits[rng.below(hits.len())])
}

/// Replaces a run of bytes that `is_part` accepts, starting at a random match, with a token.
fn replace_token(rng: &mut Rng, b: &mut Vec<u8>, tokens: &[&str], is_part: impl Fn(u8) -> bool) {
    let starts: Vec<usize> = (0..b.len()).filter(|&i| is_part(b[i]) && (i == 0 || !is_part(b[i - 1]))).collect();
    if starts.is_empty() {
        return;
    }
    let s = starts[rng.below(starts.len())];
    let mut e = s + 1;
    while e < b.len() && (is_part(b[e]) || (b[s] == b'"' && b[e - 1] != b'"')) {
        e += 1;
        if b[s] == b'"' && b[e - 1] == b'"' {
            break;
        }
    }
    let t = tokens[rng.below(tokens.len())].as_bytes();
    b.splice(s..e.min(b.len()), t.iter().copied());
}
