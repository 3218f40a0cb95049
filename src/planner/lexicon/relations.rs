//! Relation phrases: "left of", "to the left of", "next to", "on its left", "in front of",
//! "under", "opposite", "at the head of", "between", … with their kind and closeness.

use super::modifiers::direction_word;
use super::nouns::noun_at;
use super::words::match_phrase;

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

#[cfg(test)]
mod tests {
    use super::*;

    fn w(s: &str) -> Vec<&str> {
        s.split(' ').collect()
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
}
