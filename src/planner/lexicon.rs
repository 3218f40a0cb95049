//! The offline planner's vocabulary: verbs, furniture nouns and their synonyms, relation and
//! direction phrases, size and position adjectives, and description-word normalisation.
//!
//! Everything here is static data plus tiny lookup functions over lowercase words; the parser
//! (`parser.rs`) decides what a word means in context.

use crate::ops::Direction;
use crate::scene::{Category, OpeningKind, RoomType};

use Category::*;

/// What a verb asks for. `Put` is "add" before an indefinite noun phrase ("put a lamp …") and
/// "move" before a definite one ("put the lamp …").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VerbKind {
    Move,
    Put,
    Rotate,
    /// "flip": a half turn unless an angle is given.
    Flip,
    /// "face the chair toward the desk": rotate to face something.
    Face,
    Scale(ScaleSense),
    /// "make X bigger / make X face Y": decided by what follows.
    Make,
    Replace,
    Add,
    Remove,
}

/// The direction a scale verb implies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScaleSense {
    Bigger,
    Smaller,
    /// "scale", "resize": needs a factor or a comparative.
    Neutral,
    /// "double", "halve", "triple": the factor itself.
    Fixed(f32),
}

/// Multi-word verbs first (longest match wins); each entry is a space-separated word sequence.
const VERBS: &[(&str, VerbKind)] = &[
    ("increase the size of", VerbKind::Scale(ScaleSense::Bigger)),
    ("decrease the size of", VerbKind::Scale(ScaleSense::Smaller)),
    ("reduce the size of", VerbKind::Scale(ScaleSense::Smaller)),
    ("double the size of", VerbKind::Scale(ScaleSense::Fixed(2.0))),
    ("halve the size of", VerbKind::Scale(ScaleSense::Fixed(0.5))),
    ("triple the size of", VerbKind::Scale(ScaleSense::Fixed(3.0))),
    ("get rid of", VerbKind::Remove),
    ("do away with", VerbKind::Remove),
    ("take out", VerbKind::Remove),
    ("take away", VerbKind::Remove),
    ("throw out", VerbKind::Remove),
    ("throw away", VerbKind::Remove),
    ("clear out", VerbKind::Remove),
    ("clear away", VerbKind::Remove),
    ("scale up", VerbKind::Scale(ScaleSense::Bigger)),
    ("scale down", VerbKind::Scale(ScaleSense::Smaller)),
    ("size up", VerbKind::Scale(ScaleSense::Bigger)),
    ("size down", VerbKind::Scale(ScaleSense::Smaller)),
    ("bring in", VerbKind::Put),
    ("swap out", VerbKind::Replace),
    ("switch out", VerbKind::Replace),
    ("trade out", VerbKind::Replace),
    ("move", VerbKind::Move),
    ("shift", VerbKind::Move),
    ("push", VerbKind::Move),
    ("slide", VerbKind::Move),
    ("nudge", VerbKind::Move),
    ("drag", VerbKind::Move),
    ("scoot", VerbKind::Move),
    ("pull", VerbKind::Move),
    ("relocate", VerbKind::Move),
    ("reposition", VerbKind::Move),
    ("translate", VerbKind::Move),
    ("displace", VerbKind::Move),
    ("shove", VerbKind::Move),
    ("budge", VerbKind::Move),
    ("bump", VerbKind::Move),
    ("give", VerbKind::Rotate),
    ("bring", VerbKind::Put),
    ("put", VerbKind::Put),
    ("place", VerbKind::Put),
    ("set", VerbKind::Put),
    ("position", VerbKind::Put),
    ("turn", VerbKind::Rotate),
    ("rotate", VerbKind::Rotate),
    ("spin", VerbKind::Rotate),
    ("twist", VerbKind::Rotate),
    ("pivot", VerbKind::Rotate),
    ("swivel", VerbKind::Rotate),
    ("revolve", VerbKind::Rotate),
    ("angle", VerbKind::Rotate),
    ("orient", VerbKind::Rotate),
    ("reorient", VerbKind::Rotate),
    ("flip", VerbKind::Flip),
    ("face", VerbKind::Face),
    ("enlarge", VerbKind::Scale(ScaleSense::Bigger)),
    ("grow", VerbKind::Scale(ScaleSense::Bigger)),
    ("expand", VerbKind::Scale(ScaleSense::Bigger)),
    ("upscale", VerbKind::Scale(ScaleSense::Bigger)),
    ("upsize", VerbKind::Scale(ScaleSense::Bigger)),
    ("magnify", VerbKind::Scale(ScaleSense::Bigger)),
    ("widen", VerbKind::Scale(ScaleSense::Bigger)),
    ("shrink", VerbKind::Scale(ScaleSense::Smaller)),
    ("reduce", VerbKind::Scale(ScaleSense::Smaller)),
    ("downsize", VerbKind::Scale(ScaleSense::Smaller)),
    ("downscale", VerbKind::Scale(ScaleSense::Smaller)),
    ("minimize", VerbKind::Scale(ScaleSense::Smaller)),
    ("compress", VerbKind::Scale(ScaleSense::Smaller)),
    ("scale", VerbKind::Scale(ScaleSense::Neutral)),
    ("resize", VerbKind::Scale(ScaleSense::Neutral)),
    ("rescale", VerbKind::Scale(ScaleSense::Neutral)),
    ("double", VerbKind::Scale(ScaleSense::Fixed(2.0))),
    ("halve", VerbKind::Scale(ScaleSense::Fixed(0.5))),
    ("triple", VerbKind::Scale(ScaleSense::Fixed(3.0))),
    ("make", VerbKind::Make),
    ("replace", VerbKind::Replace),
    ("swap", VerbKind::Replace),
    ("switch", VerbKind::Replace),
    ("exchange", VerbKind::Replace),
    ("substitute", VerbKind::Replace),
    ("change", VerbKind::Replace),
    ("convert", VerbKind::Replace),
    ("trade", VerbKind::Replace),
    ("upgrade", VerbKind::Replace),
    ("add", VerbKind::Add),
    ("insert", VerbKind::Add),
    ("include", VerbKind::Add),
    ("install", VerbKind::Add),
    ("hang", VerbKind::Add),
    ("create", VerbKind::Add),
    ("remove", VerbKind::Remove),
    ("delete", VerbKind::Remove),
    ("eliminate", VerbKind::Remove),
    ("discard", VerbKind::Remove),
    ("ditch", VerbKind::Remove),
    ("erase", VerbKind::Remove),
    ("drop", VerbKind::Remove),
    ("lose", VerbKind::Remove),
    ("scrap", VerbKind::Remove),
    ("take", VerbKind::Remove),
];

/// Words after which "turn" (and "place", "set", …) is a noun, not a verb.
const NOUN_BEFORE: &[&str] = &[
    "a", "an", "quarter", "half", "full", "complete", "whole", "one", "its", "in", "the", "u", "right", "sharp",
    "slight", "small", "little",
];

/// The verb starting at `words[i]`, with how many words it spans.
pub fn verb_at(words: &[&str], i: usize) -> Option<(VerbKind, usize)> {
    let w = *words.get(i)?;
    // A noun use: "a quarter turn", "in its place", "a set of", "the double of".
    if matches!(w, "turn" | "turns" | "place" | "set" | "position" | "double" | "face" | "angle" | "change")
        && i > 0
        && words.get(i - 1).is_some_and(|p| NOUN_BEFORE.contains(p) || p.parse::<f64>().is_ok())
    {
        return None;
    }
    let mut best: Option<(VerbKind, usize)> = None;
    for (phrase, kind) in VERBS {
        let n = match_phrase(words, i, phrase);
        if n > 0 && best.is_none_or(|(_, m)| n > m) {
            best = Some((*kind, n));
        }
    }
    if best.is_none() {
        // Inflected forms: "moved", "rotating", "removes"…
        let stem = verb_stem(w);
        if stem != w {
            for (phrase, kind) in VERBS {
                if !phrase.contains(' ') && *phrase == stem {
                    return Some((*kind, 1));
                }
            }
        }
    }
    best
}

fn verb_stem(w: &str) -> &str {
    for suffix in ["ing", "ed", "es", "s"] {
        if let Some(s) = w.strip_suffix(suffix) {
            if s.len() >= 3 && VERBS.iter().any(|(p, _)| *p == s) {
                return s;
            }
            // "moving" → "mov" + "e", "rotated" → "rotat" + "e": check the -e form.
            for (p, _) in VERBS {
                if p.len() == s.len() + 1 && p.starts_with(s) && p.ends_with('e') {
                    return p;
                }
            }
        }
    }
    w
}

/// How many words of `phrase` (space-separated) match `words` from `i`; 0 when it does not.
pub fn match_phrase(words: &[&str], i: usize, phrase: &str) -> usize {
    let mut n = 0;
    for p in phrase.split(' ') {
        match words.get(i + n) {
            Some(w) if *w == p => n += 1,
            _ => return 0,
        }
    }
    n
}

/// A furniture noun: the category it names exactly (when the phrase is that category's own
/// name or an unambiguous synonym), and the wider family of categories it can refer to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Head {
    pub exact: Option<Category>,
    pub family: &'static [Category],
    /// The category a new object of this noun gets, per room type (bedroom, living, dining).
    pub new: [Option<Category>; 3],
}

impl Head {
    /// Whether `c` is something this noun can name.
    pub fn matches(&self, c: Category) -> bool {
        self.exact == Some(c) || self.family.contains(&c)
    }

    /// The category of a new object named by this noun in a room of type `room`.
    pub fn new_category(&self, room: RoomType) -> Option<Category> {
        if let Some(c) = self.exact
            && room.allows(c)
        {
            return Some(c);
        }
        let slot = match room {
            RoomType::Bedroom => 0,
            RoomType::LivingRoom => 1,
            RoomType::DiningRoom => 2,
        };
        self.new[slot].filter(|c| room.allows(*c)).or_else(|| self.family.iter().copied().find(|c| room.allows(*c)))
    }
}

const BEDS: &[Category] = &[DoubleBed, SingleBed, KidsBed];
const CHAIRS: &[Category] = &[Chair, Armchair, DiningChair, DressingChair, LoungeChair, ChineseChair];
const SOFAS: &[Category] = &[Sofa, MultiSeatSofa, LoveseatSofa, LShapedSofa, ChaiseLongueSofa, LazySofa];
const TABLES: &[Category] =
    &[Table, CoffeeTable, DiningTable, ConsoleTable, CornerSideTable, RoundEndTable, DressingTable];
const SIDE_TABLES: &[Category] = &[Nightstand, CornerSideTable, RoundEndTable];
const LAMPS: &[Category] = &[PendantLamp, CeilingLamp];
const SHELVES: &[Category] = &[Shelf, Bookshelf];
const CABINETS: &[Category] = &[Cabinet, ChildrenCabinet, WineCabinet];
const SEATS: &[Category] = &[
    Chair,
    Armchair,
    DiningChair,
    DressingChair,
    LoungeChair,
    ChineseChair,
    Stool,
    Sofa,
    MultiSeatSofa,
    LoveseatSofa,
    LShapedSofa,
    ChaiseLongueSofa,
    LazySofa,
];
const NONE: &[Category] = &[];

const fn exact(c: Category) -> Head {
    Head { exact: Some(c), family: NONE, new: [None; 3] }
}

const fn family(f: &'static [Category], new: [Option<Category>; 3]) -> Head {
    Head { exact: None, family: f, new }
}

const fn exact_in(c: Category, f: &'static [Category], new: [Option<Category>; 3]) -> Head {
    Head { exact: Some(c), family: f, new }
}

/// Furniture nouns (singular; the parser singularises the last word). Longest match wins.
pub const NOUNS: &[(&str, Head)] = &[
    // Beds.
    ("bed", family(BEDS, [Some(DoubleBed), None, None])),
    ("double bed", exact(DoubleBed)),
    ("queen bed", exact(DoubleBed)),
    ("queen size bed", exact(DoubleBed)),
    ("queen sized bed", exact(DoubleBed)),
    ("king bed", exact(DoubleBed)),
    ("king size bed", exact(DoubleBed)),
    ("king sized bed", exact(DoubleBed)),
    ("master bed", exact(DoubleBed)),
    ("single bed", exact(SingleBed)),
    ("twin bed", exact(SingleBed)),
    ("kids bed", exact(KidsBed)),
    ("kid bed", exact(KidsBed)),
    ("kid s bed", exact(KidsBed)),
    ("kids s bed", exact(KidsBed)),
    ("child bed", exact(KidsBed)),
    ("children bed", exact(KidsBed)),
    ("children s bed", exact(KidsBed)),
    ("childrens bed", exact(KidsBed)),
    ("bunk bed", exact(KidsBed)),
    ("crib", exact(KidsBed)),
    ("cot", exact(KidsBed)),
    // Bedside and side tables.
    ("nightstand", exact(Nightstand)),
    ("night stand", exact(Nightstand)),
    ("night table", exact(Nightstand)),
    ("bedside table", exact(Nightstand)),
    ("bedside cabinet", exact(Nightstand)),
    ("bedside", exact(Nightstand)),
    ("nightstand table", exact(Nightstand)),
    ("side table", family(SIDE_TABLES, [Some(Nightstand), Some(CornerSideTable), Some(CornerSideTable)])),
    ("end table", family(SIDE_TABLES, [Some(Nightstand), Some(RoundEndTable), Some(RoundEndTable)])),
    ("round end table", exact(RoundEndTable)),
    ("round side table", exact(RoundEndTable)),
    ("corner side table", exact(CornerSideTable)),
    ("corner table", exact(CornerSideTable)),
    // Storage.
    ("wardrobe", exact(Wardrobe)),
    ("closet", exact(Wardrobe)),
    ("armoire", exact(Wardrobe)),
    ("clothes cabinet", exact(Wardrobe)),
    ("clothes closet", exact(Wardrobe)),
    ("cabinet", exact_in(Cabinet, CABINETS, [Some(Cabinet), Some(Cabinet), Some(Cabinet)])),
    ("cupboard", exact(Cabinet)),
    ("sideboard", exact(Cabinet)),
    ("dresser", exact(Cabinet)),
    ("chest of drawers", exact(Cabinet)),
    ("chest", exact(Cabinet)),
    ("drawer unit", exact(Cabinet)),
    ("storage cabinet", exact(Cabinet)),
    ("children cabinet", exact(ChildrenCabinet)),
    ("children s cabinet", exact(ChildrenCabinet)),
    ("childrens cabinet", exact(ChildrenCabinet)),
    ("kids cabinet", exact(ChildrenCabinet)),
    ("kid s cabinet", exact(ChildrenCabinet)),
    ("toy cabinet", exact(ChildrenCabinet)),
    ("toy chest", exact(ChildrenCabinet)),
    ("wine cabinet", exact(WineCabinet)),
    ("wine rack", exact(WineCabinet)),
    ("bar cabinet", exact(WineCabinet)),
    ("liquor cabinet", exact(WineCabinet)),
    ("tv stand", exact(TvStand)),
    ("tv", exact(TvStand)),
    ("television", exact(TvStand)),
    ("tv cabinet", exact(TvStand)),
    ("tv unit", exact(TvStand)),
    ("tv console", exact(TvStand)),
    ("tv table", exact(TvStand)),
    ("tv bench", exact(TvStand)),
    ("television stand", exact(TvStand)),
    ("television cabinet", exact(TvStand)),
    ("media console", exact(TvStand)),
    ("media unit", exact(TvStand)),
    ("media cabinet", exact(TvStand)),
    ("entertainment center", exact(TvStand)),
    ("entertainment unit", exact(TvStand)),
    ("shelf", exact_in(Shelf, SHELVES, [Some(Shelf), Some(Shelf), Some(Shelf)])),
    ("shelving", exact(Shelf)),
    ("shelving unit", exact(Shelf)),
    ("wall shelf", exact(Shelf)),
    ("bookshelf", exact(Bookshelf)),
    ("book shelf", exact(Bookshelf)),
    ("bookcase", exact(Bookshelf)),
    ("book case", exact(Bookshelf)),
    // Seats.
    ("chair", exact_in(Chair, CHAIRS, [Some(Chair), Some(Armchair), Some(DiningChair)])),
    ("seat", family(SEATS, [Some(Chair), Some(Armchair), Some(DiningChair)])),
    ("armchair", exact(Armchair)),
    ("desk chair", exact(Chair)),
    ("office chair", exact(Chair)),
    ("study chair", exact(Chair)),
    ("arm chair", exact(Armchair)),
    ("easy chair", exact(Armchair)),
    ("club chair", exact(Armchair)),
    ("recliner", exact(Armchair)),
    ("wingback chair", exact(Armchair)),
    ("dining chair", exact(DiningChair)),
    ("kitchen chair", exact(DiningChair)),
    ("dressing chair", exact(DressingChair)),
    ("vanity chair", exact(DressingChair)),
    ("vanity stool", exact(DressingChair)),
    ("dressing stool", exact(DressingChair)),
    ("lounge chair", exact(LoungeChair)),
    ("lounger", exact(LoungeChair)),
    ("accent chair", exact(LoungeChair)),
    ("chinese chair", exact(ChineseChair)),
    ("ming chair", exact(ChineseChair)),
    ("stool", exact(Stool)),
    ("footstool", exact(Stool)),
    ("foot stool", exact(Stool)),
    ("ottoman", exact(Stool)),
    ("pouf", exact(Stool)),
    ("pouffe", exact(Stool)),
    ("bar stool", exact(Stool)),
    ("sofa", exact_in(Sofa, SOFAS, [Some(Sofa), Some(MultiSeatSofa), Some(MultiSeatSofa)])),
    ("couch", family(SOFAS, [Some(Sofa), Some(MultiSeatSofa), Some(MultiSeatSofa)])),
    ("settee", family(SOFAS, [Some(Sofa), Some(MultiSeatSofa), Some(MultiSeatSofa)])),
    ("multi seat sofa", exact(MultiSeatSofa)),
    ("three seater sofa", exact(MultiSeatSofa)),
    ("three seat sofa", exact(MultiSeatSofa)),
    ("three seater", exact(MultiSeatSofa)),
    ("3 seater", exact(MultiSeatSofa)),
    ("3 seater sofa", exact(MultiSeatSofa)),
    ("loveseat", exact(LoveseatSofa)),
    ("love seat", exact(LoveseatSofa)),
    ("loveseat sofa", exact(LoveseatSofa)),
    ("two seater", exact(LoveseatSofa)),
    ("2 seater", exact(LoveseatSofa)),
    ("two seater sofa", exact(LoveseatSofa)),
    ("l shaped sofa", exact(LShapedSofa)),
    ("l sofa", exact(LShapedSofa)),
    ("l shaped couch", exact(LShapedSofa)),
    ("sectional", exact(LShapedSofa)),
    ("sectional sofa", exact(LShapedSofa)),
    ("corner sofa", exact(LShapedSofa)),
    ("chaise longue", exact(ChaiseLongueSofa)),
    ("chaise longue sofa", exact(ChaiseLongueSofa)),
    ("chaise lounge", exact(ChaiseLongueSofa)),
    ("chaise", exact(ChaiseLongueSofa)),
    ("daybed", exact(ChaiseLongueSofa)),
    ("lazy sofa", exact(LazySofa)),
    ("bean bag", exact(LazySofa)),
    ("beanbag", exact(LazySofa)),
    ("bean bag chair", exact(LazySofa)),
    // Tables.
    ("table", exact_in(Table, TABLES, [Some(Table), Some(CoffeeTable), Some(DiningTable)])),
    ("coffee table", exact(CoffeeTable)),
    ("cocktail table", exact(CoffeeTable)),
    ("tea table", exact(CoffeeTable)),
    ("dining table", exact(DiningTable)),
    ("kitchen table", exact(DiningTable)),
    ("dinner table", exact(DiningTable)),
    ("console table", exact(ConsoleTable)),
    ("console", exact(ConsoleTable)),
    ("hall table", exact(ConsoleTable)),
    ("sofa table", exact(ConsoleTable)),
    ("dressing table", exact(DressingTable)),
    ("vanity", exact(DressingTable)),
    ("vanity table", exact(DressingTable)),
    ("makeup table", exact(DressingTable)),
    ("desk", exact(Desk)),
    ("writing desk", exact(Desk)),
    ("computer desk", exact(Desk)),
    ("work desk", exact(Desk)),
    ("study desk", exact(Desk)),
    ("study table", exact(Desk)),
    ("office desk", exact(Desk)),
    // Lights.
    ("lamp", family(LAMPS, [Some(PendantLamp), Some(PendantLamp), Some(PendantLamp)])),
    ("light", family(LAMPS, [Some(PendantLamp), Some(PendantLamp), Some(PendantLamp)])),
    ("light fixture", family(LAMPS, [Some(CeilingLamp), Some(CeilingLamp), Some(CeilingLamp)])),
    ("ceiling lamp", exact(CeilingLamp)),
    ("ceiling light", exact(CeilingLamp)),
    ("ceiling fixture", exact(CeilingLamp)),
    ("flush mount", exact(CeilingLamp)),
    ("downlight", exact(CeilingLamp)),
    ("pendant lamp", exact(PendantLamp)),
    ("pendant light", exact(PendantLamp)),
    ("pendant", exact(PendantLamp)),
    ("chandelier", exact(PendantLamp)),
    ("hanging lamp", exact(PendantLamp)),
    ("hanging light", exact(PendantLamp)),
];

/// Nouns for the room's doors and windows (docs/FORMATS.md, "Openings"): places and
/// references ("under the window", "next to the door"), never targets of an op.
pub const OPENING_NOUNS: &[(&str, OpeningKind)] =
    &[("window", OpeningKind::Window), ("door", OpeningKind::Door), ("doorway", OpeningKind::Door)];

/// The door or window noun at `words[i]`: its kind, length and whether it was plural.
pub fn opening_at(words: &[&str], i: usize) -> Option<(OpeningKind, usize, bool)> {
    OPENING_NOUNS.iter().find_map(|(phrase, kind)| match_noun(words, i, phrase).map(|(n, plural)| (*kind, n, plural)))
}

/// An ordinal adjective ("the second door") as a 0-based index; `usize::MAX` for "last".
pub fn ordinal_word(w: &str) -> Option<usize> {
    Some(match w {
        "first" | "1st" => 0,
        "second" | "2nd" => 1,
        "third" | "3rd" => 2,
        "fourth" | "4th" => 3,
        "fifth" | "5th" => 4,
        "last" => usize::MAX,
        _ => return None,
    })
}

/// Nouns that name things the scene never holds; the planner says so instead of guessing.
pub const NOT_FURNITURE: &[&str] = &[
    "floor lamp",
    "table lamp",
    "desk lamp",
    "rug",
    "carpet",
    "plant",
    "painting",
    "picture",
    "mirror",
    "bench",
    "piano",
    "fireplace",
    "curtain",
    "radiator",
    "heater",
    "fridge",
    "refrigerator",
    "computer",
    "monitor",
    "vase",
];

/// The longest furniture noun starting at `words[i]`: the head, how many words, and whether the
/// last word was plural.
pub fn noun_at(words: &[&str], i: usize) -> Option<(Head, usize, bool)> {
    let mut best: Option<(Head, usize, bool)> = None;
    for (phrase, head) in NOUNS {
        if let Some((n, plural)) = match_noun(words, i, phrase)
            && best.is_none_or(|(_, m, _)| n > m)
        {
            best = Some((*head, n, plural));
        }
    }
    best
}

/// The one-word furniture noun `word` is most likely a misspelling of ("wardobe" → "wardrobe"):
/// within one edit (a letter added, dropped, changed, or two swapped) for words of up to five
/// letters, two for longer ones; `None` for short words and for nothing close.
pub fn misspelt_noun(word: &str) -> Option<(&'static str, Head)> {
    if word.len() < 4 || !word.chars().all(|c| c.is_ascii_alphabetic()) {
        return None;
    }
    let limit = if word.len() <= 5 { 1 } else { 2 };
    NOUNS
        .iter()
        .filter(|(phrase, _)| !phrase.contains(' '))
        .map(|(phrase, head)| (edit_distance(word, phrase), *phrase, *head))
        .filter(|&(d, phrase, _)| d > 0 && d <= limit && phrase.len() >= 4)
        .min_by_key(|&(d, _, _)| d)
        .map(|(_, phrase, head)| (phrase, head))
}

/// The optimal-string-alignment distance: insertions, deletions, substitutions and swaps of
/// two neighbouring letters, each one edit.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

/// A noun phrase from `NOT_FURNITURE` at `words[i]`, with its length.
pub fn non_furniture_at(words: &[&str], i: usize) -> Option<(&'static str, usize)> {
    let mut best: Option<(&'static str, usize)> = None;
    for phrase in NOT_FURNITURE {
        if let Some((n, _)) = match_noun(words, i, phrase)
            && best.is_none_or(|(_, m)| n > m)
        {
            best = Some((phrase, n));
        }
    }
    best
}

/// Matches `phrase` at `i`, allowing the last word to be plural.
fn match_noun(words: &[&str], i: usize, phrase: &str) -> Option<(usize, bool)> {
    let mut plural = false;
    let mut n = 0;
    let mut parts = phrase.split(' ').peekable();
    while let Some(p) = parts.next() {
        let w = *words.get(i + n)?;
        n += 1;
        if w == p {
            continue;
        }
        // Only the last word may be plural, and a plural is longer than its singular.
        if parts.peek().is_none() && w.len() > p.len() && w.starts_with(&p[..p.len().min(3)]) && singular(w) == p {
            plural = true;
            continue;
        }
        return None;
    }
    Some((n, plural))
}

/// English singular of a plural noun (`shelves` → `shelf`); other words unchanged.
pub fn singular(w: &str) -> std::borrow::Cow<'_, str> {
    use std::borrow::Cow;
    if w.len() <= 3 || w.ends_with("ss") || w.ends_with("us") || w.ends_with("is") {
        return Cow::Borrowed(w);
    }
    if let Some(s) = w.strip_suffix("ves") {
        return Cow::Owned(format!("{s}f"));
    }
    if let Some(s) = w.strip_suffix("ies") {
        return Cow::Owned(format!("{s}y"));
    }
    for suffix in ["ches", "shes", "xes"] {
        if w.ends_with(suffix) {
            return Cow::Borrowed(&w[..w.len() - 2]);
        }
    }
    match w.strip_suffix('s') {
        Some(s) => Cow::Borrowed(s),
        None => Cow::Borrowed(w),
    }
}

/// Determiners and quantifiers that may open a noun phrase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Det {
    /// the, this, that, my, our, your
    Definite,
    /// a, an, one, some
    Indefinite,
    /// another, one more, a second, an extra, an additional
    Another,
    /// all, every, each, both, these, those: every match
    All,
    /// both: every match, and there must be exactly two
    Both,
}

/// The determiner at `words[i]` and its length.
pub fn det_at(words: &[&str], i: usize) -> Option<(Det, usize)> {
    let w = *words.get(i)?;
    let next = words.get(i + 1).copied().unwrap_or("");
    Some(match w {
        "the" | "this" | "that" | "my" | "our" | "your" | "his" | "her" | "their" => (Det::Definite, 1),
        "both" if next == "the" => (Det::Both, 2),
        "both" => (Det::Both, 1),
        "all" | "every" | "each" if next == "the" => (Det::All, 2),
        "all" if next == "of" && words.get(i + 2) == Some(&"the") => (Det::All, 3),
        "all" | "every" | "each" | "these" | "those" => (Det::All, 1),
        "another" => (Det::Another, 1),
        "one" if next == "more" => (Det::Another, 2),
        "a" | "an" if matches!(next, "second" | "third" | "extra" | "additional" | "new") => (Det::Another, 2),
        "an" if matches!(next, "extra" | "additional") => (Det::Another, 2),
        "a" | "an" | "some" => (Det::Indefinite, 1),
        _ => return None,
    })
}

/// A relation phrase's meaning: where something is relative to a reference object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RelKind {
    /// next to, beside, by, near: left or right, whichever the planner picks.
    Side,
    Left,
    Right,
    Front,
    Behind,
    Above,
    Below,
    /// facing, opposite, across from: in front of the reference's own front.
    Facing,
    /// on each side of, on both sides of, flanking: two objects, one left and one right.
    BothSides,
    /// nearest to, closest to: the candidate nearest the reference.
    Nearest,
    /// between A and B: a place on the way from one to the other (two references).
    Between,
    /// at the head of, at the end of: a table's end on its long axis; elsewhere its front.
    Head,
}

/// Words that make a relation "closely …".
const CLOSE_WORDS: &[&str] = &["closely", "just", "immediately", "directly", "right"];

/// The relation phrase at `words[i]`: its kind, whether it said "closely", its length, and
/// whether it ended in a possessive pronoun whose object is the previous mention ("on its
/// left", "to their right") rather than a noun phrase that follows.
pub fn relation_at(words: &[&str], i: usize) -> Option<RelMatch> {
    let w0 = *words.get(i)?;
    if CLOSE_WORDS.contains(&w0) {
        // "right next to", "just left of", "directly behind"; but "right of" is a relation.
        let next = words.get(i + 1).copied().unwrap_or("");
        if !(w0 == "right" && matches!(next, "of" | "side" | "hand"))
            && let Some(mut m) = relation_core(words, i + 1)
            && !(w0 == "right" && matches!(m.kind, RelKind::Left | RelKind::Right) && m.len == 1)
        {
            m.closely = true;
            m.len += 1;
            return Some(m);
        }
    }
    if w0 == "close" && words.get(i + 1) == Some(&"to") {
        // "close to the left of" → closely left of; "close to the bed" → next to.
        if let Some(mut m) = relation_core(words, i + 2)
            && !matches!(m.kind, RelKind::Side)
        {
            m.closely = true;
            m.len += 2;
            return Some(m);
        }
    }
    relation_core(words, i).or_else(|| {
        // "a stool at the desk", "a chair at the table": in use at it (its front, a table's end).
        let det = matches!(words.get(i + 1).copied(), Some("the" | "this" | "that" | "my"));
        (w0 == "at" && det && noun_at(words, i + 2).is_some()).then_some(RelMatch { kind: RelKind::Head, closely: false, len: 1, pronoun: false })
    })
}

/// A matched relation phrase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelMatch {
    pub kind: RelKind,
    pub closely: bool,
    pub len: usize,
    /// "on its left": the reference is the pronoun, already consumed.
    pub pronoun: bool,
}

const SIMPLE_RELATIONS: &[(&str, RelKind)] = &[
    ("next to", RelKind::Side),
    ("beside", RelKind::Side),
    ("besides", RelKind::Side),
    ("alongside", RelKind::Side),
    ("adjacent to", RelKind::Side),
    ("close to", RelKind::Side),
    ("near to", RelKind::Side),
    ("near", RelKind::Side),
    ("by the side of", RelKind::Side),
    ("at the side of", RelKind::Side),
    ("to the side of", RelKind::Side),
    ("on the side of", RelKind::Side),
    ("at the foot of", RelKind::Front),
    ("at the end of", RelKind::Head),
    ("at the head of", RelKind::Head),
    ("at one end of", RelKind::Head),
    ("at the far end of", RelKind::Head),
    ("nearest to", RelKind::Nearest),
    ("nearest", RelKind::Nearest),
    ("closest to", RelKind::Nearest),
    ("closest", RelKind::Nearest),
    ("next to the", RelKind::Side),
    ("in front of", RelKind::Front),
    ("at the front of", RelKind::Front),
    ("to the front of", RelKind::Front),
    ("in the front of", RelKind::Front),
    ("on the front of", RelKind::Front),
    ("before", RelKind::Front),
    ("behind", RelKind::Behind),
    ("in back of", RelKind::Behind),
    ("at the back of", RelKind::Behind),
    ("to the back of", RelKind::Behind),
    ("at the rear of", RelKind::Behind),
    ("to the rear of", RelKind::Behind),
    ("in the back of", RelKind::Behind),
    ("back of", RelKind::Behind),
    ("above", RelKind::Above),
    ("over", RelKind::Above),
    ("on top of", RelKind::Above),
    ("on the top of", RelKind::Above),
    ("at the top of", RelKind::Above),
    ("atop", RelKind::Above),
    ("upon", RelKind::Above),
    ("onto", RelKind::Above),
    ("on", RelKind::Above),
    ("hanging above", RelKind::Above),
    ("hanging over", RelKind::Above),
    ("below", RelKind::Below),
    ("under", RelKind::Below),
    ("underneath", RelKind::Below),
    ("beneath", RelKind::Below),
    ("facing", RelKind::Facing),
    ("opposite", RelKind::Facing),
    ("opposite to", RelKind::Facing),
    ("opposite of", RelKind::Facing),
    ("across from", RelKind::Facing),
    ("on each side of", RelKind::BothSides),
    ("on either side of", RelKind::BothSides),
    ("on both sides of", RelKind::BothSides),
    ("either side of", RelKind::BothSides),
    ("each side of", RelKind::BothSides),
    ("both sides of", RelKind::BothSides),
    ("at each side of", RelKind::BothSides),
    ("at either side of", RelKind::BothSides),
    ("at both sides of", RelKind::BothSides),
    ("flanking", RelKind::BothSides),
    ("between", RelKind::Between),
    ("in between", RelKind::Between),
    ("inbetween", RelKind::Between),
];

fn relation_core(words: &[&str], i: usize) -> Option<RelMatch> {
    let mut best: Option<RelMatch> = None;
    let mut consider = |m: RelMatch| {
        if best.is_none_or(|b| m.len > b.len) {
            best = Some(m);
        }
    };
    for (phrase, kind) in SIMPLE_RELATIONS {
        let n = match_phrase(words, i, phrase);
        if n > 0 {
            // "on" and "by" alone must be followed by something that names an object, not "the
            // left" or "30 cm".
            if matches!(*phrase, "on" | "before" | "over") {
                let next = words.get(i + 1).copied().unwrap_or("");
                if matches!(next, "the" | "its" | "their" | "each" | "both" | "either")
                    && words.get(i + 2).is_some_and(|w| direction_word(w).is_some() || *w == "side")
                {
                    continue;
                }
            }
            consider(RelMatch { kind: *kind, closely: false, len: n, pronoun: false });
        }
    }
    if words.get(i) == Some(&"by") {
        let next = words.get(i + 1).copied().unwrap_or("");
        if matches!(next, "the" | "it" | "them" | "this" | "that" | "my")
            && direction_word(words.get(i + 2).copied().unwrap_or("")).is_none()
        {
            consider(RelMatch { kind: RelKind::Side, closely: false, len: 1, pronoun: false });
        }
    }
    // [to|on|at] [the] (left|right) [hand] [side] of; and "on its left (side)".
    let mut j = i;
    if matches!(words.get(j).copied(), Some("to" | "on" | "at" | "towards" | "toward")) {
        j += 1;
    }
    let mut pronoun = false;
    match words.get(j).copied() {
        Some("the") => j += 1,
        Some("its" | "their" | "his" | "her") if j > i => {
            pronoun = true;
            j += 1;
        }
        _ => {}
    }
    let side = match words.get(j).copied() {
        Some("left") => Some(RelKind::Left),
        Some("right") => Some(RelKind::Right),
        Some("front") if pronoun => Some(RelKind::Front),
        Some("back" | "rear") if pronoun => Some(RelKind::Behind),
        Some("side" | "sides") if pronoun => Some(RelKind::Side),
        _ => None,
    };
    if let Some(kind) = side {
        j += 1;
        if words.get(j) == Some(&"hand") {
            j += 1;
        }
        if words.get(j) == Some(&"side") && !matches!(kind, RelKind::Side) {
            j += 1;
        }
        if pronoun {
            consider(RelMatch { kind, closely: false, len: j - i, pronoun: true });
        } else if words.get(j) == Some(&"of") {
            consider(RelMatch { kind, closely: false, len: j + 1 - i, pronoun: false });
        }
    }
    best
}

/// A room-frame direction word ("left", "forward", "backwards", …).
pub fn direction_word(w: &str) -> Option<Direction> {
    Some(match w {
        "left" | "leftward" | "leftwards" | "leftwardly" | "lefthand" => Direction::Left,
        "right" | "rightward" | "rightwards" | "righthand" => Direction::Right,
        "front" | "forward" | "forwards" | "frontward" | "frontwards" | "ahead" => Direction::Front,
        "back" | "backward" | "backwards" | "rear" | "rearward" | "rearwards" | "backwardly" => Direction::Back,
        _ => return None,
    })
}

/// Up/down words: objects stay on the floor, so the planner says these are not supported.
pub fn vertical_word(w: &str) -> bool {
    matches!(w, "up" | "upward" | "upwards" | "down" | "downward" | "downwards" | "higher" | "lower" | "raise" | "lift")
}

/// Rotation sense: +1 counter-clockwise (positive yaw), −1 clockwise.
pub fn sense_at(words: &[&str], i: usize) -> Option<(i8, usize)> {
    let w = *words.get(i)?;
    let next = words.get(i + 1).copied().unwrap_or("");
    match w {
        "clockwise" | "cw" => Some((-1, 1)),
        "counterclockwise" | "anticlockwise" | "ccw" | "counter" | "anti"
            if !matches!(w, "counter" | "anti") || next == "clockwise" =>
        {
            Some((1, if matches!(w, "counter" | "anti") { 2 } else { 1 }))
        }
        _ => None,
    }
}

/// What a size adjective compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SizeAxis {
    Volume,
    Height,
    Width,
    Length,
}

/// A size adjective: which measure and which end (+1 largest, −1 smallest).
pub fn size_word(w: &str) -> Option<(SizeAxis, i8)> {
    Some(match w {
        "big" | "bigger" | "biggest" | "large" | "larger" | "largest" | "huge" | "giant" | "massive" | "great"
        | "oversized" => (SizeAxis::Volume, 1),
        "small" | "smaller" | "smallest" | "little" | "tiny" | "mini" | "compact" | "petite" => (SizeAxis::Volume, -1),
        "tall" | "taller" | "tallest" | "high" | "higher" | "highest" => (SizeAxis::Height, 1),
        "short" | "shorter" | "shortest" | "low" | "lower" | "lowest" => (SizeAxis::Height, -1),
        "wide" | "wider" | "widest" | "broad" | "broader" => (SizeAxis::Width, 1),
        "narrow" | "narrower" | "narrowest" | "slim" | "thin" => (SizeAxis::Width, -1),
        "long" | "longer" | "longest" => (SizeAxis::Length, 1),
        _ => return None,
    })
}

/// A position adjective ("left", "leftmost", "back", "middle") as a room-frame `[x, z]` unit
/// direction; `[0, 0]` means "middle".
pub fn position_word(w: &str) -> Option<[f32; 2]> {
    Some(match w {
        "left" | "leftmost" | "left-most" | "lefthand" => [-1.0, 0.0],
        "right" | "rightmost" | "righthand" => [1.0, 0.0],
        "front" | "frontmost" | "nearest" | "near" | "closest" | "forward" | "foremost" => [0.0, 1.0],
        "back" | "rear" | "backmost" | "rearmost" | "far" | "farthest" | "furthest" | "hindmost" => [0.0, -1.0],
        "middle" | "center" | "centre" | "central" | "centermost" | "centremost" | "inner" => [0.0, 0.0],
        _ => return None,
    })
}

/// Comparative words that give a scale op its sense: +1 bigger, −1 smaller.
pub fn comparative(w: &str) -> Option<i8> {
    match w {
        "bigger" | "larger" | "taller" | "wider" | "longer" | "higher" | "broader" | "greater" | "huger" => Some(1),
        "smaller" | "shorter" | "narrower" | "tinier" | "lower" | "slimmer" | "thinner" | "littler" => Some(-1),
        _ => None,
    }
}

/// Degree words: "slightly"/"a bit" → small, "a lot"/"much" → large. Returns the word count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degree {
    Slight,
    Much,
}

pub fn degree_at(words: &[&str], i: usize) -> Option<(Degree, usize)> {
    let w = *words.get(i)?;
    let next = words.get(i + 1).copied().unwrap_or("");
    Some(match w {
        "slightly" | "somewhat" | "marginally" | "lightly" => (Degree::Slight, 1),
        "little" | "bit" | "touch" | "tad" | "smidge" => (Degree::Slight, 1),
        "a" if matches!(next, "bit" | "little" | "touch" | "tad" | "smidge") => {
            // "a little bit"
            if words.get(i + 2) == Some(&"bit") { (Degree::Slight, 3) } else { (Degree::Slight, 2) }
        }
        "just" if next == "a" && matches!(words.get(i + 2).copied(), Some("bit" | "little" | "touch" | "tad")) => {
            (Degree::Slight, 3)
        }
        "much" | "significantly" | "substantially" | "considerably" | "way" | "far" => (Degree::Much, 1),
        "a" if next == "lot" => (Degree::Much, 2),
        "lots" => (Degree::Much, 1),
        _ => return None,
    })
}

/// Words inside a noun phrase that say nothing about which object is meant.
pub fn is_noise_modifier(w: &str) -> bool {
    matches!(
        w,
        "same"
            | "new"
            | "old"
            | "existing"
            | "current"
            | "nice"
            | "whole"
            | "entire"
            | "main"
            | "lovely"
            | "ugly"
            | "please"
            | "pretty"
            | "cute"
            | "only"
            | "single"
            | "very"
            | "really"
            | "kind"
            | "sort"
            | "of"
            | "one"
            | "s"
            | "piece"
            | "furniture"
            | "object"
            | "item"
            | "thing"
            | "that"
            | "this"
            | "is"
            | "which"
            | "there"
            | "here"
            | "over"
            | "just"
            | "so"
            | "more"
            | "an"
            | "a"
            | "the"
            | "own"
            | "actual"
            | "second"
            | "third"
            | "extra"
            | "additional"
            | "another"
            | "it"
    )
}

/// Words that end a noun phrase's modifier run (they belong to the clause, not the phrase).
pub fn is_phrase_break(w: &str) -> bool {
    matches!(
        w,
        "to" | "by"
            | "of"
            | "on"
            | "in"
            | "at"
            | "with"
            | "for"
            | "into"
            | "from"
            | "and"
            | "then"
            | "or"
            | "but"
            | "toward"
            | "towards"
            | "so"
            | "as"
            | "than"
            | "until"
            | "till"
            | "onto"
            | "next"
            | "beside"
            | "between"
            | "behind"
            | "above"
            | "below"
            | "under"
            | "near"
            | "instead"
            | "please"
            | "around"
            | "about"
            | "it"
            | "them"
            | "its"
            | "is"
            | "are"
            | "be"
            | "facing"
            | "opposite"
            | "away"
            | "closer"
            | "nearer"
            | "against"
            | "over"
            | "up"
            | "down"
            | "degrees"
            | "degree"
            | "times"
            | "percent"
            | "clockwise"
            | "counterclockwise"
            | "anticlockwise"
            | "again"
            | "also"
    )
}

/// Normalises a description word for matching ("wooden" → "wood", "grey" → "gray", plurals).
pub fn norm_word(w: &str) -> String {
    let w = match w {
        "grey" | "greyish" | "grayish" => "gray",
        "wooden" | "timber" | "woody" => "wood",
        "colour" | "colored" | "coloured" => "color",
        "metallic" | "steel" | "iron" => "metal",
        "whitish" => "white",
        "blackish" => "black",
        "bluish" => "blue",
        "brownish" => "brown",
        "leathern" => "leather",
        "upholstered" => "upholstery",
        "circular" => "round",
        "rectangle" => "rectangular",
        "cream" => "beige",
        "golden" => "gold",
        "silvery" => "silver",
        "mirrored" => "mirror",
        "glassy" => "glass",
        "velour" => "velvet",
        "sq" => "square",
        w => w,
    };
    singular(w).into_owned()
}

/// Words too common in descriptions to tell objects apart.
pub fn is_stop_word(w: &str) -> bool {
    matches!(
        w,
        "a" | "an"
            | "the"
            | "with"
            | "and"
            | "is"
            | "of"
            | "in"
            | "on"
            | "it"
            | "its"
            | "that"
            | "has"
            | "have"
            | "featuring"
            | "feature"
            | "design"
            | "piece"
            | "style"
            | "by"
            | "from"
            | "or"
            | "at"
            | "as"
            | "to"
            | "for"
            | "made"
            | "one"
            | "which"
            | "this"
            | "some"
    )
}

/// Typical full extents `[width, height, depth]` (metres) of a new object of each category:
/// medians of the real furniture sizes in `shared/data/furniture_descriptions.json`. Used to
/// decide whether "next to" is "closely" (centres under 1 m apart) and where a moved object goes.
pub fn typical_size(c: Category) -> [f32; 3] {
    match c {
        Armchair => [0.81, 0.84, 0.84],
        Bookshelf => [1.2, 2.08, 0.35],
        Cabinet => [1.02, 0.93, 0.43],
        CeilingLamp => [0.62, 0.29, 0.61],
        Chair => [0.58, 0.87, 0.6],
        ChaiseLongueSofa => [1.74, 0.88, 0.85],
        ChildrenCabinet => [1.36, 1.52, 0.48],
        CoffeeTable => [1.2, 0.41, 0.9],
        ConsoleTable => [1.43, 0.84, 0.42],
        CornerSideTable => [0.53, 0.54, 0.51],
        Desk => [1.52, 0.76, 0.62],
        DiningChair => [0.52, 0.83, 0.56],
        DiningTable => [1.66, 0.75, 1.0],
        DoubleBed => [2.09, 1.11, 2.22],
        DressingChair => [0.47, 0.51, 0.47],
        DressingTable => [1.16, 1.33, 0.49],
        KidsBed => [2.17, 1.43, 1.9],
        LShapedSofa => [3.22, 0.83, 1.76],
        LazySofa => [0.74, 0.76, 0.77],
        LoungeChair => [0.7, 0.83, 0.72],
        LoveseatSofa => [2.05, 0.82, 0.92],
        Nightstand => [0.55, 0.53, 0.43],
        PendantLamp => [0.74, 0.88, 0.57],
        RoundEndTable => [0.4, 0.8, 0.36],
        Shelf => [0.91, 1.54, 0.41],
        SingleBed => [1.53, 1.09, 2.16],
        Sofa | MultiSeatSofa => [2.33, 0.85, 0.92],
        Stool => [0.6, 0.45, 0.5],
        Table => [0.55, 0.57, 0.51],
        TvStand => [1.9, 0.54, 0.44],
        Wardrobe => [1.94, 2.34, 0.61],
        WineCabinet => [1.83, 2.35, 0.4],
        ChineseChair => [0.58, 0.95, 0.55],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(s: &str) -> Vec<&str> {
        s.split(' ').collect()
    }

    #[test]
    fn verbs_and_noun_uses() {
        assert_eq!(verb_at(&w("get rid of the bed"), 0), Some((VerbKind::Remove, 3)));
        assert_eq!(verb_at(&w("a quarter turn"), 2), None);
        assert_eq!(verb_at(&w("rotate it"), 0), Some((VerbKind::Rotate, 1)));
        assert_eq!(verb_at(&w("moving it"), 0), Some((VerbKind::Move, 1)));
        assert_eq!(verb_at(&w("removes it"), 0), Some((VerbKind::Remove, 1)));
        assert_eq!(verb_at(&w("bedroom"), 0), None);
    }

    #[test]
    fn nouns_synonyms_and_plurals() {
        let (h, n, p) = noun_at(&w("bedside table"), 0).unwrap();
        assert_eq!((h.exact, n, p), (Some(Nightstand), 2, false));
        let (h, _, p) = noun_at(&w("couches"), 0).unwrap();
        assert!(h.matches(MultiSeatSofa) && h.matches(Sofa) && p);
        let (h, n, p) = noun_at(&w("bookshelves"), 0).unwrap();
        assert_eq!((h.exact, n, p), (Some(Bookshelf), 1, true));
        let (h, n, _) = noun_at(&w("dining chairs"), 0).unwrap();
        assert_eq!((h.exact, n), (Some(DiningChair), 2));
        assert_eq!(noun_at(&w("sofa"), 0).unwrap().0.new_category(RoomType::LivingRoom), Some(MultiSeatSofa));
        assert_eq!(noun_at(&w("chair"), 0).unwrap().0.new_category(RoomType::DiningRoom), Some(DiningChair));
        assert_eq!(noun_at(&w("bed"), 0).unwrap().0.new_category(RoomType::LivingRoom), None);
        assert_eq!(singular("shelves"), "shelf");
        assert_eq!(singular("glass"), "glass");
    }

    #[test]
    fn relation_phrases() {
        let r = relation_at(&w("to the left of the bed"), 0).unwrap();
        assert_eq!((r.kind, r.len, r.closely), (RelKind::Left, 4, false));
        let r = relation_at(&w("right next to the bed"), 0).unwrap();
        assert_eq!((r.kind, r.closely), (RelKind::Side, true));
        let r = relation_at(&w("right of the bed"), 0).unwrap();
        assert_eq!((r.kind, r.len), (RelKind::Right, 2));
        let r = relation_at(&w("on its left"), 0).unwrap();
        assert_eq!((r.kind, r.len, r.pronoun), (RelKind::Left, 3, true));
        let r = relation_at(&w("on top of the desk"), 0).unwrap();
        assert_eq!((r.kind, r.len), (RelKind::Above, 3));
        assert!(relation_at(&w("on the left"), 0).is_none());
        assert!(relation_at(&w("by 30 cm"), 0).is_none());
        let r = relation_at(&w("on each side of the bed"), 0).unwrap();
        assert_eq!(r.kind, RelKind::BothSides);
        let r = relation_at(&w("in between the door and the bed"), 0).unwrap();
        assert_eq!((r.kind, r.len), (RelKind::Between, 2));
    }

    #[test]
    fn door_and_window_nouns_and_ordinals() {
        assert_eq!(opening_at(&w("windows"), 0), Some((OpeningKind::Window, 1, true)));
        assert_eq!(opening_at(&w("the doorway"), 1), Some((OpeningKind::Door, 1, false)));
        assert_eq!(opening_at(&w("wardrobe"), 0), None);
        assert!(non_furniture_at(&w("door"), 0).is_none(), "a door is a place now, not an unknown thing");
        assert_eq!(ordinal_word("second"), Some(1));
        assert_eq!(ordinal_word("last"), Some(usize::MAX));
        assert_eq!(ordinal_word("left"), None);
    }

    #[test]
    fn misspelt_nouns_find_the_word_meant() {
        assert_eq!(edit_distance("wardobe", "wardrobe"), 1);
        assert_eq!(edit_distance("chiar", "chair"), 1);
        assert_eq!(misspelt_noun("wardobe").map(|m| m.0), Some("wardrobe"));
        assert_eq!(misspelt_noun("nighstand").map(|m| m.0), Some("nightstand"));
        assert_eq!(misspelt_noun("chiar").map(|m| m.0), Some("chair"));
        // A real noun is no misspelling; short and far-off words suggest nothing.
        assert_eq!(misspelt_noun("wardrobe"), None);
        assert_eq!(misspelt_noun("bde"), None);
        assert_eq!(misspelt_noun("quickly"), None);
    }
}
