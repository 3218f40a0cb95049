//! Real sizes of furniture classes, from the embedded furniture database: the 5th, 50th and
//! 95th percentile of each extent per class, and the real piece of a class that best matches a
//! description (what an added or replacing object is sized after).

use std::collections::BTreeMap;
use std::sync::OnceLock;

use super::furniture::{FurnitureDb, FurnitureItem};
use crate::scene::Category;

/// Per-extent percentiles (`[width, height, depth]`, metres) of one class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassSizes {
    pub p5: [f32; 3],
    pub median: [f32; 3],
    pub p95: [f32; 3],
}

impl ClassSizes {
    /// Whether every extent of `size` lies within the 5th–95th percentiles (1 mm slack).
    pub fn contains(&self, size: [f32; 3]) -> bool {
        (0..3).all(|i| size[i] >= self.p5[i] - 1e-3 && size[i] <= self.p95[i] + 1e-3)
    }
}

fn percentile(sorted: &[f32], p: f32) -> f32 {
    let k = ((sorted.len() - 1) as f32 * p).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

fn class_sizes(items: &[FurnitureItem]) -> Option<ClassSizes> {
    if items.is_empty() {
        return None;
    }
    let mut out = ClassSizes { p5: [0.0; 3], median: [0.0; 3], p95: [0.0; 3] };
    for i in 0..3 {
        let mut v: Vec<f32> = items.iter().map(|it| it.size_m[i]).collect();
        v.sort_by(f32::total_cmp);
        (out.p5[i], out.median[i], out.p95[i]) = (percentile(&v, 0.05), percentile(&v, 0.5), percentile(&v, 0.95));
    }
    Some(out)
}

/// The percentiles of every class of the embedded database (borrowed entries included).
pub fn class_size_table() -> &'static BTreeMap<Category, ClassSizes> {
    static TABLE: OnceLock<BTreeMap<Category, ClassSizes>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let Ok(db) = FurnitureDb::embedded() else { return BTreeMap::new() };
        db.categories().filter_map(|c| class_sizes(db.get(c)).map(|s| (c, s))).collect()
    })
}

/// The percentiles of one class (`None` for a class without any real entry).
pub fn sizes_of(category: Category) -> Option<ClassSizes> {
    class_size_table().get(&category).copied()
}

/// Whether `size` is plausible for `category`: a real piece's size (within 1 mm) or every
/// extent within the class's 5th–95th percentiles.
pub fn plausible_size(category: Category, size: [f32; 3]) -> bool {
    let real = FurnitureDb::embedded()
        .map(|db| db.get(category).iter().any(|it| (0..3).all(|i| (it.size_m[i] - size[i]).abs() <= 1e-3)))
        .unwrap_or(false);
    real || sizes_of(category).is_some_and(|s| s.contains(size))
}

const STOP_WORDS: &[&str] = &[
    "a", "an", "the", "is", "with", "and", "of", "in", "on", "to", "it", "its", "has", "for", "that", "this", "by", "at", "as",
    "one", "new", "some", "featuring", "design", "style", "piece",
];
const SMALL_WORDS: &[&str] = &["small", "little", "compact", "mini", "narrow", "low", "tiny"];
const LARGE_WORDS: &[&str] = &["large", "big", "bigger", "wide", "tall", "huge", "king", "oversized", "larger"];

fn words(text: &str) -> Vec<String> {
    text.split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| w.to_lowercase())
        .filter(|w| !STOP_WORDS.contains(&w.as_str()))
        .collect()
}

fn volume(s: [f32; 3]) -> f32 {
    s[0] * s[1] * s[2]
}

/// The real piece of `category` that matches `description` best: the entry with exactly that
/// description, else, among the pieces of a usual size (every extent within the class's
/// 5th–95th percentiles), the one sharing the most words with it (a size word such as "small"
/// or "large" prefers the smaller or larger half of the class), ties to the one nearest the
/// class median. `None` when the class has no entries.
pub fn best_piece(category: Category, description: &str) -> Option<&'static FurnitureItem> {
    let db = FurnitureDb::embedded().ok()?;
    let items = db.get(category);
    let want = description.split_whitespace().collect::<Vec<_>>().join(" ").to_lowercase();
    if let Some(it) = items.iter().find(|it| it.description.to_lowercase() == want) {
        return Some(it);
    }
    let sizes = sizes_of(category)?;
    let median = sizes.median;
    let query = words(description);
    let small = query.iter().any(|w| SMALL_WORDS.contains(&w.as_str()));
    let large = query.iter().any(|w| LARGE_WORDS.contains(&w.as_str()));
    let score = |it: &FurnitureItem| -> f32 {
        let own = words(&it.description);
        let shared = query.iter().filter(|w| own.contains(w)).count() as f32;
        let ratio = (volume(it.size_m) / volume(median).max(1e-6)).ln();
        // With no size word, the piece nearest the median in every extent (a pendant of the
        // median's volume may still be twice its drop).
        let off_median = (0..3).map(|k| (it.size_m[k] / median[k].max(1e-6)).ln().abs()).sum::<f32>();
        let size_fit = if small { (-ratio).clamp(-1.0, 1.0) } else if large { ratio.clamp(-1.0, 1.0) } else { -off_median };
        shared + 0.5 * size_fit
    };
    let usual = || items.iter().filter(|it| sizes.contains(it.size_m));
    let pool: Vec<&FurnitureItem> = if usual().next().is_some() { usual().collect() } else { items.iter().collect() };
    pool.into_iter().max_by(|a, b| score(a).total_cmp(&score(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_ordered_and_real_sizes_are_plausible() {
        let s = sizes_of(Category::Nightstand).unwrap();
        for i in 0..3 {
            assert!(s.p5[i] <= s.median[i] && s.median[i] <= s.p95[i], "{s:?}");
        }
        assert!(s.contains(s.median));
        assert!(plausible_size(Category::Nightstand, s.median));
        // A 1.05 m wide, 1.30 m tall "stool" is not a stool.
        assert!(!plausible_size(Category::Stool, [1.05, 1.30, 1.0]));
        let db = FurnitureDb::embedded().unwrap();
        for it in db.get(Category::DoubleBed) {
            assert!(plausible_size(Category::DoubleBed, it.size_m));
        }
    }

    #[test]
    fn best_piece_prefers_the_exact_description_then_shared_words_and_size_words() {
        let db = FurnitureDb::embedded().unwrap();
        let it = &db.get(Category::Wardrobe)[3];
        assert_eq!(best_piece(Category::Wardrobe, &it.description).unwrap().description, it.description);
        let small = best_piece(Category::Stool, "a small round wooden stool").unwrap();
        let s = sizes_of(Category::Stool).unwrap();
        assert!(volume(small.size_m) <= volume(s.median) * 1.5, "{small:?}");
        assert!(plausible_size(Category::Stool, small.size_m));
        let w = words(&small.description);
        assert!(w.iter().any(|x| x == "round" || x == "wooden" || x == "wood"), "{small:?}");
        assert!(best_piece(Category::Stool, "").is_some());
    }

    /// "a pendant lamp" or "a bigger bed" is a piece of a usual size for its class, never an
    /// outlier that happens to share the words.
    #[test]
    fn best_piece_keeps_to_the_usual_sizes_of_its_class() {
        for (c, d) in [(Category::PendantLamp, "a pendant lamp"), (Category::CeilingLamp, "a ceiling lamp"), (Category::DoubleBed, "a bigger bed"), (Category::DoubleBed, "a large king size bed")] {
            let s = sizes_of(c).unwrap();
            let it = best_piece(c, d).unwrap();
            assert!(s.contains(it.size_m), "{d}: {:?} outside {:?}..{:?}", it.size_m, s.p5, s.p95);
        }
        // With no word that sets one apart, the piece is the class's median in size: a pendant
        // lamp about as tall as the data's median (0.88 m), not the 1.33 m one.
        for c in [Category::PendantLamp, Category::CeilingLamp] {
            let (s, it) = (sizes_of(c).unwrap(), best_piece(c, &format!("a {}", c.label())).unwrap());
            assert!((it.size_m[1] / s.median[1] - 1.0).abs() < 0.25, "{c:?}: {:?} against the median {:?}", it.size_m, s.median);
        }
    }
}
