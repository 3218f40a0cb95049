//! Word-level helpers: matching a phrase at a position, and normalising description words.

use super::nouns::singular;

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
    STOP_WORDS.contains(&w)
}

/// The words [`is_stop_word`] knows.
const STOP_WORDS: &[&str] = &[
    "a", "an", "the", "with", "and", "is", "of", "in", "on", "it", "its", "that", "has", "have", "featuring",
    "feature", "design", "piece", "style", "by", "from", "or", "at", "as", "to", "for", "made", "one", "which",
    "this", "some",
];
