//! Noun phrases: "the big white wardrobe", "two chairs", "chair 2", "the one on the left",
//! "it", an object id; their determiner, count, modifiers, head and description words.

use super::words::Parser;
use crate::planner::lexicon::{self, Det, Head};
use crate::planner::numbers::{self, Quantity};
use crate::ops::Direction;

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

/// Colour and material words that make "in …" a description ("a sofa in grey velvet").
const COLOURS_AND_MATERIALS: &[&str] = &[
    "white", "black", "gray", "grey", "oak", "walnut", "wood", "red", "blue", "green", "beige", "brown", "leather",
    "velvet", "fabric", "pink", "yellow", "orange", "purple", "gold", "silver", "navy", "cream", "dark", "light",
    "marble", "glass", "metal",
];

impl Parser<'_> {
    /// A noun phrase at `i`.
    pub(super) fn np_at(&self, i: usize, replace_clause: bool) -> Option<(Np, usize)> {
        if let Some(found) = self.pronoun_or_id_at(i) {
            return Some(found);
        }
        let w = self.at(i);
        let (det, count, mod_start) = self.det_and_count_at(i);
        let (head_at, head, head_len, plural) = match self.noun_after_modifiers(mod_start) {
            Some(h) => h,
            None => {
                // "this"/"that" alone is a pronoun.
                if matches!(w, "this" | "that") && mod_start == i + 1 && !self.is_wordy(mod_start) {
                    return Some((Np::pronoun(w, false), 1));
                }
                return None;
            }
        };
        if det.is_none() && count.is_none() && head_at > i && !self.adjectives_only(i, head_at) {
            return None;
        }
        let modifiers: Vec<String> = (mod_start..head_at).map(|k| self.at(k).to_string()).collect();
        let (suffix, end) = self.suffix_at(head_at + head_len, &head);
        let indefinite = matches!(det, Some(Det::Indefinite | Det::Another)) || count.is_some();
        let (extra, end) = self.description_after(end, &head, indefinite, replace_clause);
        let text = self.w[i..end.min(self.w.len())].join(" ");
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

    /// "it", "them", "both (of them)", or an object id at `i`: phrases of one fixed shape.
    fn pronoun_or_id_at(&self, i: usize) -> Option<(Np, usize)> {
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
        None
    }

    /// The determiner and count that open a phrase at `i`, and where its modifiers start.
    fn det_and_count_at(&self, i: usize) -> (Option<Det>, Option<u32>, usize) {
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
        (det, count, j)
    }

    /// Without a determiner, only modifiers that look like adjectives of the noun make a phrase
    /// of words `i..head_at`.
    fn adjectives_only(&self, i: usize, head_at: usize) -> bool {
        (i..head_at).all(|k| {
            let m = self.at(k);
            lexicon::size_word(m).is_some()
                || lexicon::position_word(m).is_some()
                || !lexicon::is_phrase_break(m) && lexicon::direction_word(m).is_none()
        })
    }

    /// "chair 2", "chair number 2", "chair #2" after the head ending at `end`: the number of an
    /// id, and where the phrase now ends.
    fn suffix_at(&self, end: usize, head: &HeadWord) -> (Option<u32>, usize) {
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
                        && match head {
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
            return (Some(v as u32), k + 1);
        }
        (None, end)
    }

    /// Description words after the phrase ending at `end` ("with a tufted headboard", "made of
    /// oak", "that is left of the desk"), and where the phrase now ends.
    fn description_after(&self, end: usize, head: &HeadWord, indefinite: bool, replace_clause: bool) -> (Vec<String>, usize) {
        let mut end = end;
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
            "in" => COLOURS_AND_MATERIALS.contains(&self.at(k + 1)),
            _ => false,
        };
        if continues {
            let mut m = k;
            while m < self.w.len() && m < k + 16 {
                if m > k && self.ends_description(m, indefinite, replace_clause) {
                    break;
                }
                extra.push(self.at(m).to_string());
                m += 1;
            }
            end = m;
        }
        (extra, end)
    }

    /// Whether the word at `m` ends a phrase's description: punctuation, a relation, a verb, a
    /// place, an "and" before a new clause or mention, or a replace clause's "with".
    fn ends_description(&self, m: usize, indefinite: bool, replace_clause: bool) -> bool {
        let x = self.at(m);
        matches!(x, "," | ";" | "." | "then" | "instead" | "to" | "for" | "into" | "toward" | "by" | "please")
            || lexicon::relation_at(self.w, m).is_some_and(|r| r.len > 1 || x != "on")
            || self.verb_here(m).is_some_and(|_| x != "set" && !x.ends_with("ing") && !x.ends_with("ed"))
            || (x == "and" && (self.clause_verb(m + 1).is_some() || matches!(self.at(m + 1), "the" | "it" | "then")))
            || self.place_at(m).is_some()
            || (x == "with" && replace_clause && !indefinite)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::lexicon::RelKind;
    use crate::planner::parser::{Item, Prep, WallMode, clauses_of as clauses, parse_with_ids, tokenize};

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
}
