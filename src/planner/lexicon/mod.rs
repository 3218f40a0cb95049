//! The offline planner's vocabulary: verbs, furniture nouns and their synonyms, relation and
//! direction phrases, size and position adjectives, and description-word normalisation.//!
//! Everything here is static data plus tiny lookup functions over lowercase words; the parser
//! (`parser`) decides what a word means in context. The files: `verbs`, `nouns` (furniture,
//! doors and windows, things the scene never holds, typical sizes), `relations` ("left of",
//! "next to", …), `modifiers` (determiners, directions, size, position and degree words) and
//! `words` (phrase matching and description-word normalisation).

mod modifiers;
mod nouns;
mod relations;
mod verbs;
mod words;

pub use modifiers::{
    Degree, Det, SizeAxis, comparative, degree_at, det_at, direction_word, is_noise_modifier, is_phrase_break,
    position_word, sense_at, size_word, vertical_word,
};
pub use nouns::{
    Head, NOT_FURNITURE, NOUNS, OPENING_NOUNS, edit_distance, misspelt_noun, non_furniture_at, noun_at, opening_at,
    ordinal_word, singular, typical_size,
};
pub use relations::{RelKind, RelMatch, relation_at};
pub use verbs::{ScaleSense, VerbKind, verb_at};
pub use words::{is_stop_word, match_phrase, norm_word};
