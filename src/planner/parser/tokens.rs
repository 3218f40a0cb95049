//! Tokenising: the command as lowercase words, units and symbols split off, scene ids kept whole.

use crate::planner::numbers;

/// Tokens beyond this are dropped (only reachable with pathological input under the char cap).
const MAX_TOKENS: usize = 600;

/// The command as lowercase words. Symbols that matter (`,` `;` `.` `°` `%` `'` `"`) are words
/// of their own; `glue[i]` says word `i` was joined to word `i − 1` by a hyphen or underscore.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Tokens {
    pub words: Vec<String>,
    pub glue: Vec<bool>,
}

impl Tokens {
    fn push(&mut self, w: impl Into<String>, glue: bool) {
        if self.words.len() < MAX_TOKENS {
            self.words.push(w.into());
            self.glue.push(glue);
        }
    }
}

fn is_numeric(s: &str) -> bool {
    let s = s.strip_prefix('-').unwrap_or(s);
    !s.is_empty()
        && s.bytes().all(|b| b.is_ascii_digit() || b == b'.' || b == b'/')
        && s.bytes().next().is_some_and(|b| b.is_ascii_digit() || b == b'.')
}

fn normalise_word(w: &str) -> &str {
    match w {
        "towards" => "toward",
        "centre" => "center",
        "colour" => "color",
        "metre" => "meter",
        "metres" => "meters",
        "okay" => "ok",
        "afterward" => "afterwards",
        w => w,
    }
}

/// Splits `text` into words. `ids` are the scene's object ids (lowercase); an id in the text
/// stays one word.
pub fn tokenize(text: &str, ids: &[String]) -> Tokens {
    let lower = fold_typography(text);
    let chars: Vec<(usize, char)> = lower.char_indices().collect();
    let mut s = Scan::default();
    let peek = |i: usize| chars.get(i + 1).map(|&(_, c)| c);
    let prev_alnum = |i: usize| i > 0 && chars.get(i - 1).is_some_and(|&(_, c)| c.is_alphanumeric() || c == '_');
    let mut i = 0;
    while i < chars.len() {
        let (pos, c) = chars[i];
        if s.cur.is_empty()
            && c.is_alphanumeric()
            && !prev_alnum(i)
            && let Some(id) = id_at(&lower[pos..], ids)
        {
            s.out.push(id.clone(), false);
            let end = pos + id.len();
            while i < chars.len() && chars[i].0 < end {
                i += 1;
            }
            s.next_glue = false;
            continue;
        }
        s.char(c, peek(i), prev_alnum(i));
        i += 1;
    }
    s.flush();
    s.out
}

/// Lowercase, with typographic quotes, primes and dashes as their ASCII forms.
fn fold_typography(text: &str) -> String {
    text.chars()
        .flat_map(char::to_lowercase)
        .map(|c| match c {
            '’' | '‘' | '`' | '´' | '′' => '\'',
            '“' | '”' | '″' => '"',
            '–' | '—' | '‐' | '‑' | '−' => '-',
            c => c,
        })
        .collect()
}

/// The scene id `rest` starts with as a whole word, if any.
fn id_at<'a>(rest: &str, ids: &'a [String]) -> Option<&'a String> {
    ids.iter().filter(|id| !id.is_empty()).find(|id| {
        rest.starts_with(id.as_str()) && !rest[id.len()..].chars().next().is_some_and(|n| n.is_alphanumeric() || n == '_')
    })
}

/// The tokenizer between characters: the words so far, the word being built, and whether it
/// (or the next one) is glued to the word before by a hyphen or underscore.
#[derive(Default)]
struct Scan {
    out: Tokens,
    cur: String,
    cur_glue: bool,
    next_glue: bool,
}

impl Scan {
    /// Ends the word being built (in its normal spelling).
    fn flush(&mut self) {
        if !self.cur.is_empty() {
            let w = normalise_word(&self.cur).to_string();
            self.out.push(w, self.cur_glue);
            self.cur.clear();
        }
        self.cur_glue = false;
    }

    /// Ends the word being built and adds `w` as a word of its own.
    fn symbol(&mut self, w: &str) {
        self.flush();
        self.out.push(w, false);
    }

    /// Reads one character; `next` is the one after it, `prev_alnum` whether a letter, digit or
    /// underscore is right before it.
    fn char(&mut self, c: char, next: Option<char>, prev_alnum: bool) {
        let numeric = is_numeric(&self.cur);
        let next_digit = next.is_some_and(|n| n.is_ascii_digit());
        match c {
            '½' | '¼' | '¾' | '⅓' => self.fraction(c, numeric),
            c if c.is_alphanumeric() => self.alnum(c, numeric),
            '.' | ',' if numeric && next_digit => self.cur.push('.'),
            '.' if self.cur.is_empty() && next_digit => self.cur.push_str("0."),
            '/' if numeric && next_digit => self.cur.push('/'),
            '-' | '_' => self.dash(c, next, prev_alnum),
            '\'' | '"' => {
                let after_number = numeric || (self.cur.is_empty() && self.out.words.last().is_some_and(|w| is_numeric(w)));
                self.flush();
                if after_number {
                    self.out.push(c.to_string(), false);
                }
            }
            '°' | 'º' | '%' | ',' | ';' | '.' => self.symbol(&c.to_string()),
            ':' => self.symbol(","),
            '!' | '?' => self.symbol("."),
            '×' => self.symbol("x"),
            '&' | '+' => self.symbol("and"),
            _ => self.flush(),
        }
    }

    /// "½", "1½": a vulgar fraction, added to the number before it.
    fn fraction(&mut self, c: char, numeric: bool) {
        let f = match c {
            '½' => 0.5,
            '¼' => 0.25,
            '¾' => 0.75,
            _ => 1.0 / 3.0,
        };
        // "1½" is 1.5; a numeral that is no number ("1.2.3½") stays a word of its own
        // rather than reading as 0.
        let base = if numeric { numbers::digits(&self.cur) } else { None };
        if base.is_none() {
            self.flush();
        }
        self.cur.clear();
        self.out.push(format!("{}", base.unwrap_or(0.0) + f), false);
    }

    /// A letter or digit: "30cm" → "30" "cm", "x2" → "x" "2" (other Unicode digits stay in
    /// the word).
    fn alnum(&mut self, c: char, numeric: bool) {
        let digit = c.is_ascii_digit();
        if !self.cur.is_empty() && (numeric != digit) && !(self.cur == "-" && digit) {
            self.flush();
        }
        if self.cur.is_empty() {
            self.cur_glue = std::mem::take(&mut self.next_glue);
        }
        self.cur.push(c);
    }

    /// A hyphen or underscore: glue between words ("king-size"), a minus sign ("-45"), or a
    /// break.
    fn dash(&mut self, c: char, next: Option<char>, prev_alnum: bool) {
        if !self.cur.is_empty() && next.is_some_and(|n| n.is_alphanumeric()) {
            self.flush();
            self.next_glue = true;
        } else if self.cur.is_empty() && c == '-' && next.is_some_and(|n| n.is_ascii_digit()) && !prev_alnum {
            self.cur_glue = false;
            self.cur.push('-');
        } else {
            self.flush();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<String> {
        tokenize(s, &["double_bed-1".to_string(), "nightstand-2".to_string()]).words
    }

    #[test]
    fn tokenizer_splits_units_and_keeps_ids() {
        assert_eq!(toks("Move double_bed-1 30cm left."), ["move", "double_bed-1", "30", "cm", "left", "."]);
        assert_eq!(toks("rotate 90° and 1,5 m"), ["rotate", "90", "°", "and", "1.5", "m"]);
        assert_eq!(toks("a king-size bed"), ["a", "king", "size", "bed"]);
        assert_eq!(toks("½ a metre"), ["0.5", "a", "meter"]);
        assert_eq!(toks("1½ m"), ["1.5", "m"]);
        // A numeral that is no number keeps its word; it is not read as 0 + ½.
        assert_eq!(toks("1.2.3½ m"), ["1.2.3", "0.5", "m"]);
        assert_eq!(toks("2'6\""), ["2", "'", "6", "\""]);
        assert_eq!(toks("by -45 degrees"), ["by", "-45", "degrees"]);
        assert_eq!(toks("the kid’s bed"), ["the", "kid", "s", "bed"]);
        assert_eq!(toks("x2"), ["x", "2"]);
        assert_eq!(toks("double_bed"), ["double", "bed"]);
        let t = tokenize("king-size", &[]);
        assert_eq!(t.glue, [false, true]);
    }
}
