//! Verbs: the words and phrases that name each edit ("move", "get rid of", "turn"), and when a
//! verb word is a noun instead ("a quarter turn").

use super::words::match_phrase;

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
}
