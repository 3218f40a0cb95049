//! Words that modify a noun phrase or a clause: determiners, room directions, up/down words,
//! rotation senses, size and position adjectives, comparatives, degree words, and the words
//! that say nothing about which object is meant or end a modifier run.

use crate::ops::Direction;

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
    NOISE_MODIFIERS.contains(&w)
}

/// The words [`is_noise_modifier`] knows.
const NOISE_MODIFIERS: &[&str] = &[
    "same", "new", "old", "existing", "current", "nice", "whole", "entire", "main", "lovely", "ugly", "please",
    "pretty", "cute", "only", "single", "very", "really", "kind", "sort", "of", "one", "s", "piece", "furniture",
    "object", "item", "thing", "that", "this", "is", "which", "there", "here", "over", "just", "so", "more", "an",
    "a", "the", "own", "actual", "second", "third", "extra", "additional", "another", "it",
];

/// Words that end a noun phrase's modifier run (they belong to the clause, not the phrase).
pub fn is_phrase_break(w: &str) -> bool {
    PHRASE_BREAKS.contains(&w)
}

/// The words [`is_phrase_break`] knows.
const PHRASE_BREAKS: &[&str] = &[
    "to", "by", "of", "on", "in", "at", "with", "for", "into", "from", "and", "then", "or", "but", "toward",
    "towards", "so", "as", "than", "until", "till", "onto", "next", "beside", "between", "behind", "above", "below",
    "under", "near", "instead", "please", "around", "about", "it", "them", "its", "is", "are", "be", "facing",
    "opposite", "away", "closer", "nearer", "against", "over", "up", "down", "degrees", "degree", "times",
    "percent", "clockwise", "counterclockwise", "anticlockwise", "again", "also",
];
