//! From command text to clauses: tokenising, splitting into clauses ("and", "then", commas),
//! and reading each clause as a verb followed by items (noun phrases, directions, quantities,
//! relation phrases, …). Scene-independent except that the scene's object ids are recognised
//! as words ("move double_bed-1 left").

use super::lexicon::{self, Degree, Det, Head, RelKind, VerbKind};
use super::numbers::{self, Quantity};
use crate::ops::Direction;

/// Commands longer than this are refused (a designer's command is a sentence or two).
pub const MAX_COMMAND_CHARS: usize = 2000;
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
    let lower: String = text
        .chars()
        .flat_map(char::to_lowercase)
        .map(|c| match c {
            '’' | '‘' | '`' | '´' | '′' => '\'',
            '“' | '”' | '″' => '"',
            '–' | '—' | '‐' | '‑' | '−' => '-',
            c => c,
        })
        .collect();
    let chars: Vec<(usize, char)> = lower.char_indices().collect();
    let mut out = Tokens::default();
    let mut cur = String::new();
    let mut cur_glue = false;
    let mut next_glue = false;
    let flush = |cur: &mut String, cur_glue: &mut bool, out: &mut Tokens| {
        if !cur.is_empty() {
            let w = normalise_word(cur).to_string();
            out.push(w, *cur_glue);
            cur.clear();
        }
        *cur_glue = false;
    };
    let peek = |i: usize| chars.get(i + 1).map(|&(_, c)| c);
    let prev_alnum = |i: usize| i > 0 && chars.get(i - 1).is_some_and(|&(_, c)| c.is_alphanumeric() || c == '_');
    let mut i = 0;
    while i < chars.len() {
        let (pos, c) = chars[i];
        if cur.is_empty() && c.is_alphanumeric() && !prev_alnum(i) {
            let rest = &lower[pos..];
            let id = ids.iter().filter(|id| !id.is_empty()).find(|id| {
                rest.starts_with(id.as_str())
                    && !rest[id.len()..].chars().next().is_some_and(|n| n.is_alphanumeric() || n == '_')
            });
            if let Some(id) = id {
                out.push(id.clone(), false);
                let end = pos + id.len();
                while i < chars.len() && chars[i].0 < end {
                    i += 1;
                }
                next_glue = false;
                continue;
            }
        }
        let numeric = is_numeric(&cur);
        match c {
            '½' | '¼' | '¾' | '⅓' => {
                let f = match c {
                    '½' => 0.5,
                    '¼' => 0.25,
                    '¾' => 0.75,
                    _ => 1.0 / 3.0,
                };
                // "1½" is 1.5; a numeral that is no number ("1.2.3½") stays a word of its own
                // rather than reading as 0.
                let base = if numeric { numbers::digits(&cur) } else { None };
                if base.is_none() {
                    flush(&mut cur, &mut cur_glue, &mut out);
                }
                cur.clear();
                out.push(format!("{}", base.unwrap_or(0.0) + f), false);
            }
            c if c.is_alphanumeric() => {
                let digit = c.is_ascii_digit();
                // "30cm" → "30" "cm"; "x2" → "x" "2".
                if !cur.is_empty() && (numeric != digit) && !(cur == "-" && digit) {
                    flush(&mut cur, &mut cur_glue, &mut out);
                }
                if cur.is_empty() {
                    cur_glue = std::mem::take(&mut next_glue);
                }
                if c.is_numeric() && !digit {
                    // Other Unicode digits: keep as a word of their own.
                    cur.push(c);
                } else {
                    cur.push(c);
                }
            }
            '.' | ',' if numeric && peek(i).is_some_and(|n| n.is_ascii_digit()) => cur.push('.'),
            '.' if cur.is_empty() && peek(i).is_some_and(|n| n.is_ascii_digit()) => cur.push_str("0."),
            '/' if numeric && peek(i).is_some_and(|n| n.is_ascii_digit()) => cur.push('/'),
            '-' | '_' => {
                if !cur.is_empty() && peek(i).is_some_and(|n| n.is_alphanumeric()) {
                    flush(&mut cur, &mut cur_glue, &mut out);
                    next_glue = true;
                } else if cur.is_empty() && c == '-' && peek(i).is_some_and(|n| n.is_ascii_digit()) && !prev_alnum(i) {
                    cur_glue = false;
                    cur.push('-');
                } else {
                    flush(&mut cur, &mut cur_glue, &mut out);
                }
            }
            '\'' | '"' => {
                let after_number = numeric || (cur.is_empty() && out.words.last().is_some_and(|w| is_numeric(w)));
                flush(&mut cur, &mut cur_glue, &mut out);
                if after_number {
                    out.push(c.to_string(), false);
                }
            }
            '°' | 'º' | '%' | ',' | ';' | '.' => {
                flush(&mut cur, &mut cur_glue, &mut out);
                out.push(c.to_string(), false);
            }
            ':' => {
                flush(&mut cur, &mut cur_glue, &mut out);
                out.push(",", false);
            }
            '!' | '?' => {
                flush(&mut cur, &mut cur_glue, &mut out);
                out.push(".", false);
            }
            '×' => {
                flush(&mut cur, &mut cur_glue, &mut out);
                out.push("x", false);
            }
            '&' | '+' => {
                flush(&mut cur, &mut cur_glue, &mut out);
                out.push("and", false);
            }
            _ => flush(&mut cur, &mut cur_glue, &mut out),
        }
        i += 1;
    }
    flush(&mut cur, &mut cur_glue, &mut out);
    out
}

/// The head of a noun phrase.
#[derive(Debug, Clone, PartialEq)]
pub enum NpHead {
    /// A furniture noun; the string is the noun as typed ("bedside table").
    Noun(Head, String),
    /// "the left one", "a bigger one".
    One,
    /// "it", "them", "both".
    Pronoun { plural: bool },
    /// An object id typed as is.
    Id(String),
    /// "the wall", "the back wall".
    Wall(Option<Direction>),
    /// "the room".
    Room,
    /// "the window", "the door": one of the room's openings (docs/FORMATS.md, "Openings"), a
    /// place or a reference, never a target.
    Opening(crate::scene::OpeningKind),
    /// Something the scene never holds ("the rug").
    NonFurniture(String),
}

/// A noun phrase: "the big white wardrobe", "a small nightstand with drawers", "it".
#[derive(Debug, Clone, PartialEq)]
pub struct Np {
    pub det: Option<Det>,
    /// A number before the noun ("two chairs").
    pub count: Option<u32>,
    /// Words between the determiner and the noun.
    pub modifiers: Vec<String>,
    pub head: NpHead,
    pub plural: bool,
    /// Description words after the noun ("with a tufted headboard").
    pub extra: Vec<String>,
    /// "chair 2": the number of an id `{category}-{n}`.
    pub suffix: Option<u32>,
    /// The phrase as typed (lowercase), for messages and descriptions.
    pub text: String,
    /// The phrase without its determiner, hyphens kept ("king-size bed with a headboard").
    pub body: String,
}

impl Np {
    fn pronoun(text: &str, plural: bool) -> Np {
        Np {
            det: None,
            count: None,
            modifiers: Vec::new(),
            head: NpHead::Pronoun { plural },
            plural,
            extra: Vec::new(),
            suffix: None,
            text: text.to_string(),
            body: text.to_string(),
        }
    }

    /// A new object is meant: "a …", "another …", "two …".
    pub fn is_indefinite(&self) -> bool {
        matches!(self.det, Some(Det::Indefinite | Det::Another)) || self.count.is_some()
    }
}

/// Prepositions the replace op reads ("replace X with Y", "swap X for Y", "turn X into Y").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prep {
    With,
    For,
    Into,
    By,
    To,
    InsteadOf,
    InPlaceOf,
    As,
}

/// How a wall is named in a move: "against"/"to" the wall (all the way) or "toward" it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallMode {
    Against,
    Toward,
}

/// One meaningful piece of a clause, in the order typed.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Np(Np),
    Rel {
        kind: RelKind,
        closely: bool,
        text: String,
    },
    /// "left", "to the left", "forward", "toward the back".
    Dir(Direction),
    /// "on the left", "at the back", "in the middle" (`[0, 0]`).
    Pos([f32; 2], String),
    Wall {
        side: Option<Direction>,
        mode: WallMode,
    },
    /// "to the middle of the room".
    Center,
    Vertical(String),
    Qty(Quantity),
    /// +1 counter-clockwise, −1 clockwise.
    Sense(i8),
    Around,
    /// "toward the desk", "closer to", "away from".
    Toward {
        away: bool,
    },
    /// "to face", "so it faces", "face away from".
    Face {
        away: bool,
    },
    /// bigger (+1) / smaller (−1), and which measure ("wider" → width).
    Comp {
        sign: i8,
        axis: lexicon::SizeAxis,
    },
    /// "as big" / "as small" in "twice as big", "half as big": the size word's sign.
    AsBig(i8),
    Degree(Degree),
    Prep(Prep),
    And,
    Unknown(String),
}

/// A verb with the word(s) that named it.
#[derive(Debug, Clone, PartialEq)]
pub struct Verb {
    pub kind: VerbKind,
    pub word: String,
}

/// One clause: "rotate it 90 degrees".
#[derive(Debug, Clone, PartialEq)]
pub struct Clause {
    pub verb: Option<Verb>,
    pub items: Vec<Item>,
}

/// Words at a clause start that carry no meaning.
fn is_filler(w: &str) -> bool {
    matches!(
        w,
        "please"
            | "pls"
            | "plz"
            | "kindly"
            | "could"
            | "can"
            | "would"
            | "will"
            | "you"
            | "i"
            | "we"
            | "let"
            | "s"
            | "lets"
            | "now"
            | "also"
            | "then"
            | "and"
            | "ok"
            | "so"
            | "just"
            | "maybe"
            | "perhaps"
            | "try"
            | "to"
            | "go"
            | "ahead"
            | "next"
            | "finally"
            | "lastly"
            | "first"
            | "firstly"
            | "afterwards"
            | "after"
            | "that"
            | "d"
            | "like"
            | "want"
            | "wanna"
            | "need"
            | "should"
            | "must"
            | "hey"
            | "hi"
            | "um"
            | "uh"
            | "well"
            | "actually"
            | "quickly"
            | "gently"
            | "carefully"
            | "a"
            | "an"
            | "the"
            | "me"
            | "us"
            | "help"
            | "how"
            | "about"
            | "instead"
            | "plus"
            | "additionally"
            | "moreover"
            | "secondly"
            | "thirdly"
            | "second"
            | "third"
            | "do"
            | "shall"
            | "also,"
            | "too"
            | "there"
    )
}

/// Words that always end a clause.
fn is_strong_break(words: &[&str], i: usize) -> usize {
    match words.get(i).copied() {
        Some(";" | ".") => 1,
        Some("then" | "afterwards" | "finally" | "lastly" | "subsequently") => 1,
        Some("after") if words.get(i + 1) == Some(&"that") => 2,
        Some("and") if matches!(words.get(i + 1).copied(), Some("then" | "finally" | "afterwards")) => 2,
        _ => 0,
    }
}

/// The parsed command.
pub fn parse(tokens: &Tokens) -> Vec<Clause> {
    parse_with_ids(tokens, &[])
}

/// [`parse`], knowing the scene's ids, so "chair 3" can mean `chair-3` even before a direction
/// ("move dining chair 3 forward").
pub fn parse_with_ids(tokens: &Tokens, ids: &[String]) -> Vec<Clause> {
    let words: Vec<&str> = tokens.words.iter().map(String::as_str).collect();
    let mut p = Parser { w: &words, glue: &tokens.glue, ids, clauses: Vec::new() };
    p.run();
    p.clauses
}

struct Parser<'a> {
    w: &'a [&'a str],
    glue: &'a [bool],
    ids: &'a [String],
    clauses: Vec<Clause>,
}

impl<'a> Parser<'a> {
    fn at(&self, i: usize) -> &'a str {
        self.w.get(i).copied().unwrap_or("")
    }

    /// A verb that starts a clause at `i`, skipping fillers ("and please also move …"): returns
    /// (position of the verb, kind, length).
    fn clause_verb(&self, i: usize) -> Option<(usize, VerbKind, usize)> {
        let mut j = i;
        let mut skipped = 0;
        while j < self.w.len() && skipped < 8 {
            if let Some((k, n)) = self.verb_here(j) {
                return Some((j, k, n));
            }
            if !is_filler(self.at(j)) && self.at(j) != "," {
                return None;
            }
            j += 1;
            skipped += 1;
        }
        None
    }

    /// The verb at `j`, unless the word is part of a noun ("double bed", "console table").
    fn verb_here(&self, j: usize) -> Option<(VerbKind, usize)> {
        let (kind, n) = lexicon::verb_at(self.w, j)?;
        if n == 1 && lexicon::noun_at(self.w, j).is_some_and(|(_, len, _)| len > 1) {
            return None;
        }
        // "want/need/like a lamp" as add is handled by the fillers and an indefinite phrase.
        Some((kind, n))
    }

    /// "I want a lamp", "we need another chair": an add without an add verb.
    fn wish_add(&self, i: usize) -> Option<usize> {
        let mut j = i;
        let mut seen_wish = false;
        while j < self.w.len() && j < i + 6 {
            let w = self.at(j);
            if matches!(w, "want" | "need" | "like" | "wanna" | "needs") {
                seen_wish = true;
            } else if seen_wish && matches!(lexicon::det_at(self.w, j), Some((Det::Indefinite | Det::Another, _))) {
                return Some(j);
            } else if !is_filler(w) {
                return None;
            }
            j += 1;
        }
        None
    }

    fn run(&mut self) {
        let n = self.w.len();
        let mut i = 0;
        let mut clause = Clause { verb: None, items: Vec::new() };
        while i < n {
            // Clause boundaries.
            let strong = is_strong_break(self.w, i);
            if strong > 0 {
                self.finish(&mut clause);
                i += strong;
                continue;
            }
            if clause.verb.is_none() && clause.items.is_empty() {
                if let Some((at, kind, len)) = self.clause_verb(i) {
                    let word = self.w[at..at + len].join(" ");
                    clause.verb = Some(Verb { kind, word });
                    i = at + len;
                    continue;
                }
                if let Some(at) = self.wish_add(i) {
                    clause.verb = Some(Verb { kind: VerbKind::Add, word: "add".into() });
                    i = at;
                    continue;
                }
                if is_filler(self.at(i)) && !matches!(self.at(i), "a" | "an" | "the" | "that" | "to" | "instead") {
                    i += 1;
                    continue;
                }
            }
            let w = self.at(i);
            if w == "," || w == "and" || w == "or" || w == "but" {
                if let Some((at, kind, len)) = self.clause_verb(i + 1) {
                    self.finish(&mut clause);
                    let word = self.w[at..at + len].join(" ");
                    clause.verb = Some(Verb { kind, word });
                    i = at + len;
                    continue;
                }
                if let Some(at) = self.wish_add(i + 1) {
                    self.finish(&mut clause);
                    clause.verb = Some(Verb { kind: VerbKind::Add, word: "add".into() });
                    i = at;
                    continue;
                }
                clause.items.push(Item::And);
                i += 1;
                continue;
            }
            let replace = matches!(clause.verb.as_ref().map(|v| v.kind), Some(VerbKind::Replace));
            let (item, len) = self.item_at(i, replace);
            if let Some(item) = item {
                clause.items.push(item);
            }
            i += len.max(1);
        }
        self.finish(&mut clause);
    }

    fn finish(&mut self, clause: &mut Clause) {
        let c = std::mem::replace(clause, Clause { verb: None, items: Vec::new() });
        let meaningful = c.items.iter().any(|it| !matches!(it, Item::And | Item::Unknown(_)));
        if c.verb.is_some() || meaningful {
            self.clauses.push(c);
        }
    }

    /// The item at `i` and how many words it spans (an `None` item for words that only carry
    /// grammar, like "of" or "degrees" already consumed).
    fn item_at(&self, i: usize, replace_clause: bool) -> (Option<Item>, usize) {
        let w = self.at(i);
        if lexicon::vertical_word(w) && !(w == "up" && self.at(i + 1) == "against") {
            return (Some(Item::Vertical(w.to_string())), 1);
        }
        if w == "so"
            && let Some((item, n)) = self.toward_at(i)
        {
            return (Some(item), n);
        }
        if let Some(r) = lexicon::relation_at(self.w, i) {
            let text = self.w[i..(i + r.len).min(self.w.len())].join(" ");
            // "next to the wall", "in front of the window": relation words before a wall phrase.
            if let Some((wall, n)) = self.wall_at(i + r.len)
                && matches!(r.kind, RelKind::Side | RelKind::Nearest)
            {
                let _ = wall;
                return (Some(Item::Wall { side: wall, mode: WallMode::Against }), r.len + n);
            }
            if r.pronoun {
                // "on its left": the reference is the pronoun; emit it as the next phrase by
                // returning the relation now and letting the pronoun be implied.
                return (Some(Item::Rel { kind: r.kind, closely: r.closely, text: format!("{text}\u{1}") }), r.len);
            }
            return (Some(Item::Rel { kind: r.kind, closely: r.closely, text }), r.len);
        }
        if let Some((np, n)) = self.np_at(i, replace_clause) {
            return match np.head {
                NpHead::Wall(side) => (Some(Item::Wall { side, mode: WallMode::Against }), n),
                _ => (Some(Item::Np(np)), n),
            };
        }
        if let Some((item, n)) = self.place_at(i) {
            return (Some(item), n);
        }
        if let Some((item, n)) = self.toward_at(i) {
            return (Some(item), n);
        }
        if let Some((q, n)) = numbers::quantity_at(self.w, i) {
            return (Some(Item::Qty(q)), n);
        }
        if let Some((s, n)) = lexicon::sense_at(self.w, i) {
            return (Some(Item::Sense(s)), n);
        }
        if matches!(w, "around" | "round" | "about") && !matches!(self.at(i + 1), "the" | "a") {
            return (Some(Item::Around), 1);
        }
        if w == "as" && lexicon::size_word(self.at(i + 1)).is_some() {
            // "twice as big (as it is)".
            let mut n = 2;
            if self.at(i + 2) == "as" {
                n += 1;
                while n < 6 && matches!(self.at(i + n), "it" | "is" | "was" | "now" | "before" | "currently" | "s") {
                    n += 1;
                }
            }
            let sign = lexicon::size_word(self.at(i + 1)).map_or(1, |s| s.1);
            return (Some(Item::AsBig(sign)), n);
        }
        if let Some(sign) = lexicon::comparative(w) {
            let axis = lexicon::size_word(w).map_or(lexicon::SizeAxis::Volume, |s| s.0);
            return (Some(Item::Comp { sign, axis }), 1);
        }
        if let Some((d, n)) = lexicon::degree_at(self.w, i) {
            return (Some(Item::Degree(d)), n);
        }
        let prep = match w {
            "with" => Some((Prep::With, 1)),
            "for" => Some((Prep::For, 1)),
            "into" => Some((Prep::Into, 1)),
            "by" => Some((Prep::By, 1)),
            "to" => Some((Prep::To, 1)),
            "as" => Some((Prep::As, 1)),
            "instead" if self.at(i + 1) == "of" => Some((Prep::InsteadOf, 2)),
            "in" if self.at(i + 1) == "place" && self.at(i + 2) == "of" => Some((Prep::InPlaceOf, 3)),
            "in" if self.at(i + 1) == "its" && self.at(i + 2) == "place" => Some((Prep::InPlaceOf, 3)),
            _ => None,
        };
        if let Some((p, n)) = prep {
            return (Some(Item::Prep(p)), n);
        }
        if let Some((name, n)) = lexicon::non_furniture_at(self.w, i) {
            return (Some(Item::Unknown(name.to_string())), n);
        }
        (Some(Item::Unknown(w.to_string())), 1)
    }

    /// "the left wall", "the wall" at `i` (with optional "the"): the side and the length.
    fn wall_at(&self, i: usize) -> Option<(Option<Direction>, usize)> {
        let mut j = i;
        if matches!(self.at(j), "the" | "a" | "that") {
            j += 1;
        }
        let mut side = None;
        if let Some(d) = lexicon::direction_word(self.at(j)) {
            side = Some(d);
            j += 1;
            if self.at(j) == "hand" || self.at(j) == "side" {
                j += 1;
            }
        }
        if matches!(self.at(j), "wall" | "walls") { Some((side, j + 1 - i)) } else { None }
    }

    /// Direction and location phrases: "left", "to the left", "toward the back", "on the right",
    /// "to the left wall", "against the wall", "to the middle of the room".
    fn place_at(&self, i: usize) -> Option<(Item, usize)> {
        let mut j = i;
        let prep = self.at(j);
        let has_prep = matches!(
            prep,
            "to" | "toward" | "into" | "in" | "on" | "at" | "against" | "up" | "over" | "along" | "near" | "onto"
        );
        if has_prep {
            j += 1;
            if prep == "up" {
                if self.at(j) != "against" {
                    return None;
                }
                j += 1;
            }
        }
        let positional = matches!(prep, "in" | "on" | "at");
        if let Some((side, n)) = self.wall_at(j) {
            let mode = if matches!(prep, "toward" | "near") { WallMode::Toward } else { WallMode::Against };
            return Some((Item::Wall { side, mode }, j - i + n));
        }
        if prep == "against" {
            return None;
        }
        if self.at(j) == "the" {
            j += 1;
        }
        if matches!(self.at(j), "middle" | "center" | "centre") && (has_prep || j > i) {
            j += 1;
            if self.at(j) == "of" && self.at(j + 1) == "the" && self.at(j + 2) == "room" {
                j += 3;
            } else if self.at(j) == "of" {
                return None;
            }
            if positional {
                return Some((Item::Pos([0.0, 0.0], self.w[i..j].join(" ")), j - i));
            }
            return Some((Item::Center, j - i));
        }
        let d = lexicon::direction_word(self.at(j))?;
        if !has_prep && j > i {
            // "the left" alone.
            return None;
        }
        j += 1;
        while matches!(self.at(j), "hand" | "side" | "end" | "part" | "corner") {
            j += 1;
        }
        if self.at(j) == "of" {
            if self.at(j + 1) == "the" && self.at(j + 2) == "room" {
                j += 3;
            } else {
                return None;
            }
        }
        if positional && !(prep == "in" && d == Direction::Front) {
            return Some((Item::Pos(dir_vec(d), self.w[i..j].join(" ")), j - i));
        }
        if prep == "in" && d == Direction::Front {
            return Some((Item::Pos(dir_vec(d), self.w[i..j].join(" ")), j - i));
        }
        Some((Item::Dir(d), j - i))
    }

    /// "toward", "closer to", "away from", "face", "to face".
    fn toward_at(&self, i: usize) -> Option<(Item, usize)> {
        let w = self.at(i);
        let next = self.at(i + 1);
        Some(match w {
            "toward" => (Item::Toward { away: false }, 1),
            "closer" | "nearer" => (Item::Toward { away: false }, if matches!(next, "to" | "toward") { 2 } else { 1 }),
            "in" if next == "the" && self.at(i + 2) == "direction" && self.at(i + 3) == "of" => {
                (Item::Toward { away: false }, 4)
            }
            "away" => (Item::Toward { away: true }, if next == "from" { 2 } else { 1 }),
            "further" | "farther" if next == "from" || next == "away" => {
                let n = if self.at(i + 2) == "from" { 3 } else { 2 };
                (Item::Toward { away: true }, n)
            }
            "face" | "faces" | "facing" | "look" | "looks" | "point" | "points" => {
                let mut n = 1;
                let mut away = false;
                if self.at(i + n) == "away" {
                    away = true;
                    n += 1;
                    if self.at(i + n) == "from" {
                        n += 1;
                    }
                } else if matches!(self.at(i + n), "at" | "toward" | "to") {
                    n += 1;
                }
                (Item::Face { away }, n)
            }
            "to" if matches!(next, "face" | "look" | "point") => {
                let (item, n) = self.toward_at(i + 1)?;
                (item, n + 1)
            }
            // "so it faces", "so that it faces", "so that they are facing", "so it's facing".
            "so" => {
                let mut n = 1 + usize::from(next == "that");
                if !matches!(self.at(i + n), "it" | "they") {
                    return None;
                }
                n += 1;
                n += usize::from(matches!(self.at(i + n), "is" | "are" | "s"));
                match self.toward_at(i + n)? {
                    (item @ Item::Face { .. }, m) => (item, n + m),
                    _ => return None,
                }
            }
            _ => return None,
        })
    }

    /// A noun phrase at `i`.
    fn np_at(&self, i: usize, replace_clause: bool) -> Option<(Np, usize)> {
        let w = self.at(i);
        match w {
            "it" | "itself" => return Some((Np::pronoun(w, false), 1)),
            "them" | "they" | "themselves" => return Some((Np::pronoun(w, true), 1)),
            "both" if matches!(self.at(i + 1), "of") && self.at(i + 2) == "them" => {
                return Some((Np::pronoun("both of them", true), 3));
            }
            "both" if self.noun_after_modifiers(i + 1).is_none() && self.at(i + 1) != "the" => {
                return Some((Np::pronoun("both", true), 1));
            }
            _ => {}
        }
        if (w.contains(['_', '-']) || w.chars().any(|c| c.is_ascii_digit())) && w.chars().any(|c| c.is_alphabetic()) {
            // An object id (the tokenizer keeps scene ids whole).
            return Some((
                Np {
                    det: None,
                    count: None,
                    modifiers: Vec::new(),
                    head: NpHead::Id(w.to_string()),
                    plural: false,
                    extra: Vec::new(),
                    suffix: None,
                    text: w.to_string(),
                    body: w.to_string(),
                },
                1,
            ));
        }
        let mut j = i;
        let mut det = None;
        let mut count = None;
        if let Some((d, n)) = lexicon::det_at(self.w, j) {
            det = Some(d);
            j += n;
        }
        // "the the bed" and "all of the" are already handled; a number may follow ("the two
        // nightstands") or replace the determiner ("two chairs"). Any whole number counts
        // ("nine chairs"): the rules planner says what is too many rather than reading the
        // number as no count at all.
        if let Some((v, n)) = numbers::number_at(self.w, j)
            && v >= 1.0
            && v.fract() == 0.0
        {
            let after = j + n;
            if self.noun_after_modifiers(after).is_some() {
                count = Some(v.min(f64::from(u32::MAX)) as u32);
                j = after;
            }
        }
        let mod_start = j;
        let (head_at, head, head_len, plural) = match self.noun_after_modifiers(j) {
            Some(h) => h,
            None => {
                // "this"/"that" alone is a pronoun.
                if matches!(w, "this" | "that") && j == i + 1 && !self.is_wordy(j) {
                    return Some((Np::pronoun(w, false), 1));
                }
                return None;
            }
        };
        if det.is_none() && count.is_none() && head_at > i {
            // Without a determiner, only accept modifiers that look like adjectives of the noun.
            let ok = (i..head_at).all(|k| {
                let m = self.at(k);
                lexicon::size_word(m).is_some()
                    || lexicon::position_word(m).is_some()
                    || !lexicon::is_phrase_break(m) && lexicon::direction_word(m).is_none()
            });
            if !ok {
                return None;
            }
        }
        let modifiers: Vec<String> = (mod_start..head_at).map(|k| self.at(k).to_string()).collect();
        let mut end = head_at + head_len;
        // "chair 2", "chair number 2", "chair #2".
        let mut suffix = None;
        {
            let mut k = end;
            let marked = matches!(self.at(k), "number" | "no" | "nr" | "#");
            if marked {
                k += 1;
            }
            let next = self.at(k + 1);
            // "chair 2" for chair-2; "window 2" for window-2 (door and window ids are words too).
            let id_exists = |n: f64| {
                self.ids.iter().any(|id| {
                    id.rsplit_once('-').is_some_and(|(cat, num)| {
                        num.parse::<f64>().ok() == Some(n)
                            && match &head {
                                HeadWord::Noun(h) => cat.parse::<crate::scene::Category>().is_ok_and(|c| h.matches(c)),
                                HeadWord::Opening(k) => cat == k.name(),
                                _ => false,
                            }
                    })
                })
            };
            if let Some(v) = numbers::digits(self.at(k))
                && (1.0..1000.0).contains(&v)
                && v.fract() == 0.0
                && !self.unit_follows(k + 1)
                && (marked
                    || id_exists(v)
                    || (v <= 20.0
                        && lexicon::direction_word(next).is_none()
                        && numbers::digits(next).is_none()
                        && !matches!(next, "by" | "to" | "and" | "")))
            {
                suffix = Some(v as u32);
                end = k + 1;
            }
        }
        let indefinite = matches!(det, Some(Det::Indefinite | Det::Another)) || count.is_some();
        let body_end_before_extra = end;
        let mut extra = Vec::new();
        // "that is left of the desk" / "which has drawers" / "with a tufted headboard".
        let mut k = end;
        if matches!(self.at(k), "that" | "which" | "who") {
            let mut m = k + 1;
            while matches!(self.at(m), "is" | "s" | "are" | "sits" | "stands" | "was" | "currently" | "now") {
                m += 1;
            }
            if matches!(self.at(m), "has" | "have" | "with" | "made" | "in") && m > k {
                k = m;
            } else if lexicon::relation_at(self.w, m).is_some() || self.place_at(m).is_some() {
                end = m;
                k = m;
            }
        }
        let continues = match self.at(k) {
            // "the wall with the window": what follows names another thing, not the wall.
            _ if matches!(head, HeadWord::Wall) => false,
            "with" | "has" | "have" => indefinite || !replace_clause,
            "made" => self.at(k + 1) == "of" || self.at(k + 1) == "from",
            "in" => matches!(
                self.at(k + 1),
                "white"
                    | "black"
                    | "gray"
                    | "grey"
                    | "oak"
                    | "walnut"
                    | "wood"
                    | "red"
                    | "blue"
                    | "green"
                    | "beige"
                    | "brown"
                    | "leather"
                    | "velvet"
                    | "fabric"
                    | "pink"
                    | "yellow"
                    | "orange"
                    | "purple"
                    | "gold"
                    | "silver"
                    | "navy"
                    | "cream"
                    | "dark"
                    | "light"
                    | "marble"
                    | "glass"
                    | "metal"
            ),
            _ => false,
        };
        if continues {
            let mut m = k;
            while m < self.w.len() && m < k + 16 {
                let x = self.at(m);
                if m > k
                    && (matches!(
                        x,
                        "," | ";" | "." | "then" | "instead" | "to" | "for" | "into" | "toward" | "by" | "please"
                    ) || lexicon::relation_at(self.w, m).is_some_and(|r| r.len > 1 || x != "on")
                        || self.verb_here(m).is_some_and(|_| x != "set" && !x.ends_with("ing") && !x.ends_with("ed"))
                        || (x == "and"
                            && (self.clause_verb(m + 1).is_some() || matches!(self.at(m + 1), "the" | "it" | "then")))
                        || self.place_at(m).is_some()
                        || (x == "with" && replace_clause && !indefinite))
                {
                    break;
                }
                extra.push(x.to_string());
                m += 1;
            }
            end = m;
        }
        let text = self.w[i..end.min(self.w.len())].join(" ");
        let _ = body_end_before_extra;
        let body = self.join_glued(mod_start, end);
        let head = match head {
            HeadWord::Noun(h) => NpHead::Noun(h, self.w[head_at..head_at + head_len].join(" ")),
            HeadWord::One => NpHead::One,
            HeadWord::Wall => {
                let side = modifiers.iter().find_map(|m| lexicon::direction_word(m));
                NpHead::Wall(side)
            }
            HeadWord::Room => NpHead::Room,
            HeadWord::Opening(kind) => NpHead::Opening(kind),
            HeadWord::Other(name) => NpHead::NonFurniture(name.to_string()),
        };
        Some((Np { det, count, modifiers, head, plural, extra, suffix, text, body }, end - i))
    }

    fn unit_follows(&self, k: usize) -> bool {
        let next = self.at(k);
        numbers::quantity_at(self.w, k.saturating_sub(1))
            .is_some_and(|(q, n)| n > 1 && !matches!(q, Quantity::Bare(_) | Quantity::Fraction(_)))
            || matches!(
                next,
                "m" | "cm"
                    | "mm"
                    | "ft"
                    | "feet"
                    | "foot"
                    | "inches"
                    | "inch"
                    | "degrees"
                    | "°"
                    | "%"
                    | "meters"
                    | "meter"
                    | "times"
                    | "x"
            )
    }

    fn is_wordy(&self, j: usize) -> bool {
        let w = self.at(j);
        !w.is_empty()
            && w.chars().all(|c| c.is_alphabetic())
            && !lexicon::is_phrase_break(w)
            && lexicon::det_at(self.w, j).is_none()
    }

    /// Joins words `a..b`, restoring hyphens between glued words.
    fn join_glued(&self, a: usize, b: usize) -> String {
        let mut s = String::new();
        for k in a..b.min(self.w.len()) {
            if k > a {
                s.push(if self.glue.get(k).copied().unwrap_or(false) { '-' } else { ' ' });
            }
            s.push_str(self.w[k]);
        }
        // "kid ' s" style splits: "kid s bed" → "kid's bed".
        s.replace(" s ", "'s ")
    }

    /// Scans modifier words from `j` for a head noun within a few words: (position, head,
    /// length, plural). A furniture noun followed by more modifiers and another furniture noun
    /// is a modifier itself, as English compounds end in their head: "the light wood
    /// nightstand" is a nightstand, "a bedside lamp" a lamp.
    fn noun_after_modifiers(&self, j: usize) -> Option<(usize, HeadWord, usize, bool)> {
        let mut k = j;
        let mut noun: Option<(usize, Head, usize, bool)> = None;
        while k < self.w.len() && k < j + 6 {
            if let Some((h, n, plural)) = self.furniture_noun_at(k) {
                noun = Some((k, h, n, plural));
                k += n;
                continue;
            }
            if noun.is_some() {
                if !self.is_modifier(k) {
                    break;
                }
            } else if let Some(other) = self.other_head_at(j, k) {
                return Some(other);
            } else if !self.is_modifier(k) {
                return None;
            }
            k += 1;
        }
        noun.map(|(k, h, n, plural)| (k, HeadWord::Noun(h), n, plural))
    }

    /// The furniture noun at `k`, unless a longer non-furniture phrase starts there ("desk
    /// lamp", "table lamp").
    fn furniture_noun_at(&self, k: usize) -> Option<(Head, usize, bool)> {
        let (h, n, plural) = lexicon::noun_at(self.w, k)?;
        match lexicon::non_furniture_at(self.w, k) {
            Some((_, m)) if m > n => None,
            _ => Some((h, n, plural)),
        }
    }

    /// A head that is not a furniture noun at `k` ("one", "the wall", "the room", "the window"),
    /// for a phrase whose modifiers start at `j`.
    fn other_head_at(&self, j: usize, k: usize) -> Option<(usize, HeadWord, usize, bool)> {
        let w = self.at(k);
        let one = w == "one" || w == "ones";
        if one && (k > j || (j > 0 && lexicon::det_at(self.w, j - 1).is_some())) {
            return Some((k, HeadWord::One, 1, w == "ones"));
        }
        if w == "wall" || w == "walls" {
            return Some((k, HeadWord::Wall, 1, w == "walls"));
        }
        if w == "room" || w == "bedroom" {
            return Some((k, HeadWord::Room, 1, false));
        }
        if let Some((kind, n, plural)) = lexicon::opening_at(self.w, k) {
            // "a two door wardrobe", "the window seat": a door or window word before a furniture
            // noun is a modifier of it, as English compounds end in their head.
            if self.furniture_after_modifiers(k + n) {
                return None;
            }
            return Some((k, HeadWord::Opening(kind), n, plural));
        }
        lexicon::non_furniture_at(self.w, k).map(|(name, n)| (k, HeadWord::Other(name), n, false))
    }

    /// Whether a furniture noun follows from `k` after at most a few modifier words.
    fn furniture_after_modifiers(&self, k: usize) -> bool {
        let mut m = k;
        while m < self.w.len() && m < k + 4 {
            if self.furniture_noun_at(m).is_some() {
                return true;
            }
            if !self.is_modifier(m) || lexicon::opening_at(self.w, m).is_some() {
                return false;
            }
            m += 1;
        }
        false
    }

    /// Whether the word at `k` can stand between a determiner and its noun.
    fn is_modifier(&self, k: usize) -> bool {
        let w = self.at(k);
        if !self.is_wordy(k) || numbers::digits(w).is_some() {
            return false;
        }
        if self.verb_here(k).is_some() && !matches!(w, "set" | "double" | "light" | "hanging") {
            return false;
        }
        lexicon::relation_at(self.w, k).is_none()
    }
}

enum HeadWord {
    Noun(Head),
    One,
    Wall,
    Room,
    Opening(crate::scene::OpeningKind),
    Other(&'static str),
}

/// The `[x, z]` unit vector of a direction.
pub fn dir_vec(d: Direction) -> [f32; 2] {
    d.vector()
}

/// True when the relation text came from a possessive ("on its left"): its reference is the
/// previous mention.
pub fn rel_is_possessive(text: &str) -> bool {
    text.ends_with('\u{1}')
}

/// The relation text without the possessive marker.
pub fn rel_text(text: &str) -> &str {
    text.trim_end_matches('\u{1}')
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

    fn clauses(s: &str) -> Vec<Clause> {
        parse(&tokenize(s, &[]))
    }

    #[test]
    fn splits_clauses_at_verbs_not_at_noun_lists() {
        let c = clauses("move the bed left and rotate it 90 degrees, then remove the chair and the stool");
        assert_eq!(c.len(), 3);
        assert_eq!(c[0].verb.as_ref().unwrap().kind, VerbKind::Move);
        assert_eq!(c[1].verb.as_ref().unwrap().kind, VerbKind::Rotate);
        assert_eq!(c[2].verb.as_ref().unwrap().kind, VerbKind::Remove);
        let nps = c[2].items.iter().filter(|i| matches!(i, Item::Np(_))).count();
        assert_eq!(nps, 2);
        let c = clauses("move the bed left and then 30 cm forward");
        assert_eq!(c.len(), 2);
        assert!(c[1].verb.is_none());
    }

    #[test]
    fn noun_phrases() {
        let c = clauses("add a small white nightstand to the left of the bed");
        let Item::Np(np) = &c[0].items[0] else { panic!("{:?}", c[0].items) };
        assert!(np.is_indefinite());
        assert_eq!(np.modifiers, ["small", "white"]);
        assert_eq!(np.body, "small white nightstand");
        assert!(matches!(c[0].items[1], Item::Rel { kind: RelKind::Left, .. }));
        let c = clauses("replace the bed with a king-size bed with a tufted headboard");
        let nps: Vec<&Np> =
            c[0].items.iter().filter_map(|i| if let Item::Np(n) = i { Some(n) } else { None }).collect();
        assert_eq!(nps.len(), 2);
        assert_eq!(nps[1].body, "king-size bed with a tufted headboard");
        let c = clauses("remove the chair that is left of the desk");
        assert!(matches!(c[0].items[1], Item::Rel { kind: RelKind::Left, .. }), "{:?}", c[0].items);
    }

    #[test]
    fn a_class_word_before_another_class_noun_is_a_modifier() {
        let head_of = |s: &str| {
            let c = clauses(s);
            let Some(Item::Np(np)) = c[0].items.first() else { panic!("{s}: {:?}", c[0].items) };
            (np.head.clone(), np.modifiers.clone())
        };
        let (head, mods) = head_of("move the light wood nightstand 20 cm right");
        assert!(matches!(&head, NpHead::Noun(_, n) if n == "nightstand"), "{head:?}");
        assert_eq!(mods, ["light", "wood"]);
        let (head, _) = head_of("add a bedside lamp above the bed");
        assert!(matches!(&head, NpHead::Noun(_, n) if n == "lamp"), "{head:?}");
        let (head, _) = head_of("remove the bed side table");
        assert!(matches!(&head, NpHead::Noun(_, n) if n == "side table"), "{head:?}");
        // A class noun alone, or before directions and numbers, stays the head.
        let (head, mods) = head_of("move the light left 30 cm");
        assert!(matches!(&head, NpHead::Noun(_, n) if n == "light") && mods.is_empty(), "{head:?}");
        let c = clauses("move the bed left of the desk");
        assert!(matches!(&c[0].items[0], Item::Np(np) if matches!(&np.head, NpHead::Noun(_, n) if n == "bed")));
        // A longer non-furniture phrase wins over the furniture noun it starts with.
        let (head, _) = head_of("remove the desk lamp");
        assert_eq!(head, NpHead::NonFurniture("desk lamp".into()));
    }

    #[test]
    fn doors_and_windows_are_heads_unless_a_furniture_noun_follows() {
        let head_of = |s: &str| {
            let c = clauses(s);
            c[0].items.iter().find_map(|i| if let Item::Np(n) = i { Some(n.head.clone()) } else { None }).unwrap()
        };
        assert_eq!(head_of("remove the window"), NpHead::Opening(crate::scene::OpeningKind::Window));
        assert_eq!(head_of("remove the doorway"), NpHead::Opening(crate::scene::OpeningKind::Door));
        assert!(matches!(head_of("add a two door wardrobe"), NpHead::Noun(_, n) if n == "wardrobe"));
        // "the wall with the window": the wall, then what is on it.
        let c = clauses("push the desk against the wall with the window");
        assert_eq!(c[0].items[1], Item::Wall { side: None, mode: WallMode::Against });
        assert_eq!(c[0].items[2], Item::Prep(Prep::With));
        assert!(matches!(&c[0].items[3], Item::Np(n) if matches!(n.head, NpHead::Opening(_))), "{:?}", c[0].items);
        let c = clauses("turn the desk to face the wall with the door");
        assert!(matches!(&c[0].items[2], Item::Wall { side: None, .. }), "{:?}", c[0].items);
        assert!(matches!(&c[0].items[4], Item::Np(n) if n.text == "the door"), "{:?}", c[0].items);
        // "window 2" is window-2 when the scene has it.
        let ids = ["window-2".to_string()];
        let c = parse_with_ids(&tokenize("add a desk under window 2", &ids), &ids);
        assert!(matches!(&c[0].items[2], Item::Np(n) if n.suffix == Some(2)), "{:?}", c[0].items);
        let c = clauses("add a chair between the door and the bed");
        assert!(matches!(c[0].items[1], Item::Rel { kind: RelKind::Between, .. }), "{:?}", c[0].items);
        assert_eq!(c[0].items[3], Item::And);
    }

    #[test]
    fn directions_and_places() {
        let c = clauses("move the bed to the left");
        assert_eq!(c[0].items[1], Item::Dir(Direction::Left));
        let c = clauses("remove the nightstand on the left");
        assert!(matches!(c[0].items[1], Item::Pos(v, _) if v == [-1.0, 0.0]));
        let c = clauses("push the bed against the back wall");
        assert_eq!(c[0].items[1], Item::Wall { side: Some(Direction::Back), mode: WallMode::Against });
        let c = clauses("move the left nightstand back");
        let Item::Np(np) = &c[0].items[0] else { panic!() };
        assert_eq!(np.modifiers, ["left"]);
        assert_eq!(c[0].items[1], Item::Dir(Direction::Back));
    }
}
