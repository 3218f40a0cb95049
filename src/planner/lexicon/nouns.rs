//! Nouns: furniture nouns and their synonyms (the category each names, the family it can mean,
//! what to add in each room type), door and window nouns, things the scene never holds, the
//! misspelling check, plurals, and each category's typical size.

use crate::scene::{Category, OpeningKind, RoomType};

use Category::*;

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
