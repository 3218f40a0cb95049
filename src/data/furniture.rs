//! The embedded furniture database: 3,417 real 3D-FUTURE captions with real bounding-box sizes
//! (`assets/data/furniture_descriptions.json`, see its README for provenance), by category.
//!
//! Categories without captions of their own (`chinese_chair`, `multi_seat_sofa`, and any other
//! the file happens to lack) borrow the entries of a sensible neighbour, with the caption's
//! leading noun rewritten ("the sofa is …" → "the multi seat sofa is …").

use std::collections::BTreeMap;
use std::sync::OnceLock;

use rand::Rng;
use serde_json::Value;

use super::DataError;
use crate::scene::Category;

/// The embedded description file.
pub const FURNITURE_JSON: &str = include_str!("../../assets/data/furniture_descriptions.json");

/// One real piece of furniture: its caption and its box `[width x, height y, depth z]` in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct FurnitureItem {
    pub category: Category,
    pub description: String,
    pub size_m: [f32; 3],
    /// The category whose caption this entry was borrowed from, when the file has none of its own.
    pub borrowed_from: Option<Category>,
}

/// The descriptions by category.
#[derive(Debug, Clone)]
pub struct FurnitureDb {
    about: String,
    items: BTreeMap<Category, Vec<FurnitureItem>>,
    skipped: usize,
}

/// Where a category without captions borrows from, in order of preference.
const DONORS: &[(Category, &[Category])] = {
    use Category::*;
    &[
        (MultiSeatSofa, &[Sofa, LoveseatSofa]),
        (ChineseChair, &[Chair, DiningChair]),
        (Sofa, &[MultiSeatSofa, LoveseatSofa]),
        (LoveseatSofa, &[Sofa, MultiSeatSofa]),
        (ChaiseLongueSofa, &[LoveseatSofa, Sofa]),
        (LShapedSofa, &[Sofa, MultiSeatSofa]),
        (LazySofa, &[Armchair, LoungeChair]),
        (Chair, &[DiningChair, ChineseChair]),
        (DiningChair, &[Chair, ChineseChair]),
        (LoungeChair, &[Armchair, Chair]),
        (Armchair, &[LoungeChair, Chair]),
        (DressingChair, &[Chair, Stool]),
        (Stool, &[DressingChair, Chair]),
        (Table, &[CoffeeTable, CornerSideTable]),
        (CoffeeTable, &[Table]),
        (CornerSideTable, &[RoundEndTable, Table]),
        (RoundEndTable, &[CornerSideTable, Table]),
        (ConsoleTable, &[Table, Cabinet]),
        (DiningTable, &[Table]),
        (Desk, &[Table]),
        (DressingTable, &[Desk, Table]),
        (Bookshelf, &[Shelf]),
        (Shelf, &[Bookshelf]),
        (Cabinet, &[ChildrenCabinet, WineCabinet]),
        (ChildrenCabinet, &[Cabinet]),
        (WineCabinet, &[Cabinet]),
        (Wardrobe, &[Cabinet]),
        (TvStand, &[Cabinet]),
        (Nightstand, &[Cabinet, Table]),
        (DoubleBed, &[SingleBed, KidsBed]),
        (SingleBed, &[KidsBed, DoubleBed]),
        (KidsBed, &[SingleBed, DoubleBed]),
        (PendantLamp, &[CeilingLamp]),
        (CeilingLamp, &[PendantLamp]),
    ]
};

impl FurnitureDb {
    /// The database parsed once from the embedded file.
    pub fn embedded() -> Result<&'static FurnitureDb, DataError> {
        static DB: OnceLock<Result<FurnitureDb, String>> = OnceLock::new();
        DB.get_or_init(|| FurnitureDb::parse(FURNITURE_JSON).map_err(|e| e.to_string()))
            .as_ref()
            .map_err(|e| DataError::Embedded(e.clone()))
    }

    /// Parses a description file: `{"about": …, "objects": [{"category", "description", "size_m"}]}`.
    /// Entries with an unknown category, an empty caption or a size that is not three positive
    /// finite numbers are skipped (and counted); a file without a single usable entry is an error.
    pub fn parse(text: &str) -> Result<FurnitureDb, DataError> {
        let root: Value = serde_json::from_str(text).map_err(|e| DataError::invalid("$", format!("not valid JSON: {e}")))?;
        let about = root.get("about").and_then(Value::as_str).unwrap_or_default().to_string();
        let Some(objects) = root.get("objects").and_then(Value::as_array) else {
            return Err(DataError::invalid("$.objects", "missing or not an array"));
        };
        let mut items: BTreeMap<Category, Vec<FurnitureItem>> = BTreeMap::new();
        let mut skipped = 0;
        for o in objects {
            match parse_item(o) {
                Some(item) => items.entry(item.category).or_default().push(item),
                None => skipped += 1,
            }
        }
        if items.is_empty() {
            return Err(DataError::invalid("$.objects", "no usable furniture entry"));
        }
        let mut db = FurnitureDb { about, items, skipped };
        db.borrow_missing();
        Ok(db)
    }

    fn borrow_missing(&mut self) {
        for &(cat, donors) in DONORS {
            if self.items.get(&cat).is_some_and(|v| !v.is_empty()) {
                continue;
            }
            let Some(donor) = donors.iter().copied().find(|d| self.items.get(d).is_some_and(|v| v.iter().any(|i| i.borrowed_from.is_none()))) else {
                continue;
            };
            let source: Vec<&FurnitureItem> =
                self.items[&donor].iter().filter(|i| i.borrowed_from.is_none()).collect();
            // A Chinese chair is a traditional wooden chair: prefer wooden donors when there are enough.
            let wooden: Vec<&FurnitureItem> =
                source.iter().copied().filter(|i| i.description.contains("wood")).collect();
            let chosen = if cat == Category::ChineseChair && wooden.len() >= 10 { wooden } else { source };
            let borrowed = chosen
                .into_iter()
                .map(|i| FurnitureItem {
                    category: cat,
                    description: rename_leading_noun(&i.description, donor, cat),
                    size_m: i.size_m,
                    borrowed_from: Some(donor),
                })
                .collect();
            self.items.insert(cat, borrowed);
        }
    }

    /// The file's provenance note.
    pub fn about(&self) -> &str {
        &self.about
    }

    /// All entries of a category (empty when it has none, even after borrowing).
    pub fn get(&self, category: Category) -> &[FurnitureItem] {
        self.items.get(&category).map(Vec::as_slice).unwrap_or(&[])
    }

    /// A uniformly random entry of a category.
    pub fn sample<R: Rng + ?Sized>(&self, category: Category, rng: &mut R) -> Option<&FurnitureItem> {
        let v = self.get(category);
        if v.is_empty() { None } else { Some(&v[rng.random_range(0..v.len())]) }
    }

    /// A uniformly random entry among those of `category` that satisfy `keep`.
    pub fn sample_where<R: Rng + ?Sized>(
        &self,
        category: Category,
        rng: &mut R,
        keep: impl Fn(&FurnitureItem) -> bool,
    ) -> Option<&FurnitureItem> {
        let v = self.get(category);
        let n = v.iter().filter(|i| keep(i)).count();
        if n == 0 {
            return None;
        }
        let k = rng.random_range(0..n);
        v.iter().filter(|i| keep(i)).nth(k)
    }

    /// Entries in all, borrowed ones included.
    pub fn len(&self) -> usize {
        self.items.values().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Entries read from the file (borrowed copies not counted).
    pub fn own_len(&self) -> usize {
        self.items.values().flatten().filter(|i| i.borrowed_from.is_none()).count()
    }

    /// Entries of the file that were unusable and skipped.
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    /// Categories with at least one entry.
    pub fn categories(&self) -> impl Iterator<Item = Category> + '_ {
        self.items.iter().filter(|(_, v)| !v.is_empty()).map(|(c, _)| *c)
    }
}

fn parse_item(o: &Value) -> Option<FurnitureItem> {
    let category: Category = o.get("category")?.as_str()?.trim().parse().ok()?;
    let description = o.get("description")?.as_str()?.split_whitespace().collect::<Vec<_>>().join(" ");
    if description.is_empty() {
        return None;
    }
    let size = o.get("size_m")?.as_array()?;
    if size.len() != 3 {
        return None;
    }
    let mut size_m = [0.0f32; 3];
    for (k, v) in size.iter().enumerate() {
        let x = v.as_f64()? as f32;
        if !x.is_finite() || x <= 0.0 {
            return None;
        }
        size_m[k] = x;
    }
    Some(FurnitureItem { category, description, size_m, borrowed_from: None })
}

/// "the sofa is a …" → "the multi seat sofa is a …" when the caption starts with the donor's name.
fn rename_leading_noun(description: &str, from: Category, to: Category) -> String {
    let (from_label, to_label) = (from.label(), to.label());
    for article in ["the ", "a ", "an "] {
        let prefix = format!("{article}{from_label}");
        let starts = description.len() >= prefix.len()
            && description.is_char_boundary(prefix.len())
            && description[..prefix.len()].eq_ignore_ascii_case(&prefix);
        if starts {
            let rest = &description[prefix.len()..];
            if rest.chars().next().is_none_or(|c| !c.is_alphanumeric()) {
                let article = if article == "the " { "the " } else if to_label.starts_with(['a', 'e', 'i', 'o', 'u']) { "an " } else { "a " };
                return format!("{article}{to_label}{rest}");
            }
        }
    }
    description.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn embedded_file_parses_completely() {
        let db = FurnitureDb::embedded().unwrap();
        assert_eq!(db.own_len(), 3417);
        assert_eq!(db.skipped(), 0);
        assert!(db.about().contains("3D-FUTURE"));
        for &c in Category::ALL {
            assert!(!db.get(c).is_empty(), "no entries for {c}");
            for i in db.get(c) {
                assert_eq!(i.category, c);
                assert!(i.size_m.iter().all(|&s| s > 0.0 && s.is_finite()));
                assert!(!i.description.is_empty());
            }
        }
        assert_eq!(db.get(Category::DoubleBed).len(), 171);
    }

    #[test]
    fn missing_categories_borrow_with_the_noun_rewritten() {
        let db = FurnitureDb::embedded().unwrap();
        let sofas = db.get(Category::MultiSeatSofa);
        assert_eq!(sofas.len(), db.get(Category::Sofa).len());
        assert!(sofas.iter().all(|i| i.borrowed_from == Some(Category::Sofa)));
        assert!(sofas.iter().filter(|i| i.description.starts_with("the multi seat sofa")).count() > sofas.len() / 2);
        let chinese = db.get(Category::ChineseChair);
        assert!(chinese.len() >= 10);
        assert!(chinese.iter().all(|i| i.description.contains("wood")));
        assert!(chinese.iter().any(|i| i.description.starts_with("the chinese chair ")));
        // Sizes are carried over unchanged.
        let first = &db.get(Category::Sofa)[0];
        assert_eq!(sofas[0].size_m, first.size_m);
    }

    #[test]
    fn rename_only_whole_leading_noun() {
        let r = rename_leading_noun("the sofa is a black leather sofa", Category::Sofa, Category::MultiSeatSofa);
        assert_eq!(r, "the multi seat sofa is a black leather sofa");
        let r = rename_leading_noun("the sofabed is odd", Category::Sofa, Category::MultiSeatSofa);
        assert_eq!(r, "the sofabed is odd");
        let r = rename_leading_noun("a chair, wooden", Category::Chair, Category::Armchair);
        assert_eq!(r, "an armchair, wooden");
    }

    #[test]
    fn parse_skips_bad_entries_and_rejects_empty_files() {
        let text = r#"{"about":"x","objects":[
            {"category":"double_bed","description":"a bed","size_m":[2,1,2.1]},
            {"category":"spaceship","description":"no","size_m":[1,1,1]},
            {"category":"desk","description":"","size_m":[1,1,1]},
            {"category":"desk","description":"d","size_m":[1,-1,1]},
            {"category":"desk","description":"d","size_m":[1,1]}]}"#;
        let db = FurnitureDb::parse(text).unwrap();
        assert_eq!(db.own_len(), 1);
        assert_eq!(db.skipped(), 4);
        // Borrowed from the only bed there is.
        assert_eq!(db.get(Category::SingleBed).len(), 1);
        assert!(FurnitureDb::parse(r#"{"objects":[]}"#).is_err());
        assert!(FurnitureDb::parse("[1,2]").is_err());
        assert!(FurnitureDb::parse("{").is_err());
    }

    #[test]
    fn sampling_is_seeded_and_filtered() {
        let db = FurnitureDb::embedded().unwrap();
        let mut a = ChaCha8Rng::seed_from_u64(7);
        let mut b = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20 {
            assert_eq!(db.sample(Category::Wardrobe, &mut a), db.sample(Category::Wardrobe, &mut b));
        }
        for _ in 0..50 {
            let i = db.sample_where(Category::DoubleBed, &mut a, |i| i.size_m[0] < 1.8).unwrap();
            assert!(i.size_m[0] < 1.8);
        }
        assert!(db.sample_where(Category::DoubleBed, &mut a, |_| false).is_none());
    }
}
