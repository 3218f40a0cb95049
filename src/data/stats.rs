//! Dataset statistics: the published 3D-FRONT figures (`assets/data/room_statistics.json`) and
//! the same figures measured on generated rooms, side by side.
//!
//! The real figures use ATISS's conventions: sizes are **half** extents and positions are
//! relative to the floor-plan centroid. [`DatasetStats`] measures generated rooms the same way.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde::Deserialize;

use super::DataError;
pub use super::floor::floor_centroid;
use crate::ops::OpKind;
use crate::scene::collision::{collisions, out_of_room};
use crate::scene::{Category, RoomType, Scene};

/// The embedded statistics file.
pub const ROOM_STATISTICS_JSON: &str = include_str!("../../assets/data/room_statistics.json");

/// The published 3D-FRONT figures.
#[derive(Debug, Clone, PartialEq)]
pub struct RealStats {
    pub about: String,
    pub bedroom: RealBedroomStats,
    pub living_and_dining: RealBounds,
    /// Filter descriptions by room family ("bedroom", "living_and_dining").
    pub room_filters: BTreeMap<String, String>,
}

/// The bedroom split: room count, bounds, and how many objects of each class it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RealBedroomStats {
    pub rooms: usize,
    pub bounds: RealBounds,
    /// Objects per class over all rooms, most frequent first.
    pub furniture_counts: Vec<(Category, u64)>,
}

/// Coordinate bounds: object centres relative to the floor centroid, and half sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealBounds {
    pub max_objects: usize,
    pub translations_min: [f32; 3],
    pub translations_max: [f32; 3],
    pub half_sizes_min: [f32; 3],
    pub half_sizes_max: [f32; 3],
}

#[derive(Deserialize)]
struct RawFile {
    #[serde(default)]
    about: String,
    bedroom: RawBedroom,
    living_and_dining: RawBounds,
    #[serde(default)]
    room_filters: BTreeMap<String, String>,
}

#[derive(Deserialize)]
struct RawBedroom {
    rooms: usize,
    #[serde(flatten)]
    bounds: RawBounds,
    furniture_counts: BTreeMap<String, u64>,
}

#[derive(Deserialize)]
struct RawBounds {
    max_objects: usize,
    bounds_translations_min: [f32; 3],
    bounds_translations_max: [f32; 3],
    bounds_half_sizes_min: [f32; 3],
    bounds_half_sizes_max: [f32; 3],
}

impl From<RawBounds> for RealBounds {
    fn from(r: RawBounds) -> RealBounds {
        RealBounds {
            max_objects: r.max_objects,
            translations_min: r.bounds_translations_min,
            translations_max: r.bounds_translations_max,
            half_sizes_min: r.bounds_half_sizes_min,
            half_sizes_max: r.bounds_half_sizes_max,
        }
    }
}

impl RealStats {
    /// The figures parsed once from the embedded file.
    pub fn embedded() -> Result<&'static RealStats, DataError> {
        static STATS: OnceLock<Result<RealStats, String>> = OnceLock::new();
        STATS
            .get_or_init(|| RealStats::parse(ROOM_STATISTICS_JSON).map_err(|e| e.to_string()))
            .as_ref()
            .map_err(|e| DataError::Embedded(e.clone()))
    }

    pub fn parse(text: &str) -> Result<RealStats, DataError> {
        let raw: RawFile =
            serde_json::from_str(text).map_err(|e| DataError::invalid("room_statistics.json", e.to_string()))?;
        let mut counts = Vec::new();
        for (name, n) in raw.bedroom.furniture_counts {
            let c: Category = name
                .parse()
                .map_err(|e: String| DataError::invalid("$.bedroom.furniture_counts", e))?;
            counts.push((c, n));
        }
        counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.name().cmp(b.0.name())));
        if raw.bedroom.rooms == 0 {
            return Err(DataError::invalid("$.bedroom.rooms", "must be > 0"));
        }
        Ok(RealStats {
            about: raw.about,
            bedroom: RealBedroomStats { rooms: raw.bedroom.rooms, bounds: raw.bedroom.bounds.into(), furniture_counts: counts },
            living_and_dining: raw.living_and_dining.into(),
            room_filters: raw.room_filters,
        })
    }

    /// Real bedroom objects of class `c` per room (e.g. nightstand 1.36).
    pub fn bedroom_per_room(&self, c: Category) -> f64 {
        let n = self.bedroom.furniture_counts.iter().find(|(k, _)| *k == c).map_or(0, |(_, n)| *n);
        n as f64 / self.bedroom.rooms as f64
    }

    /// Real objects per bedroom on average.
    pub fn bedroom_objects_per_room(&self) -> f64 {
        let n: u64 = self.bedroom.furniture_counts.iter().map(|(_, n)| n).sum();
        n as f64 / self.bedroom.rooms as f64
    }

    /// The `k` most frequent real bedroom classes, most frequent first.
    pub fn bedroom_top(&self, k: usize) -> Vec<Category> {
        self.bedroom.furniture_counts.iter().take(k).map(|(c, _)| *c).collect()
    }

    /// The bounds that apply to a room type.
    pub fn bounds(&self, t: RoomType) -> &RealBounds {
        match t {
            RoomType::Bedroom => &self.bedroom.bounds,
            RoomType::LivingRoom | RoomType::DiningRoom => &self.living_and_dining,
        }
    }
}

/// Per-axis minimum and maximum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range3 {
    pub min: [f32; 3],
    pub max: [f32; 3],
}

impl Range3 {
    fn include(range: &mut Option<Range3>, p: [f32; 3]) {
        match range {
            None => *range = Some(Range3 { min: p, max: p }),
            Some(r) => {
                for (k, x) in p.into_iter().enumerate() {
                    r.min[k] = r.min[k].min(x);
                    r.max[k] = r.max[k].max(x);
                }
            }
        }
    }
}

/// The `k` most frequent classes of generated and real bedrooms.
#[derive(Debug, Clone, PartialEq)]
pub struct RankComparison {
    pub generated: Vec<Category>,
    pub real: Vec<Category>,
}

impl RankComparison {
    pub fn matches(&self) -> bool {
        self.generated == self.real
    }
}

/// Figures measured on a set of generated rooms.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetStats {
    /// The folder read, when read from one.
    pub source: Option<PathBuf>,
    pub rooms: usize,
    /// Rooms by type, in `RoomType::ALL` order, only types present.
    pub room_types: Vec<(RoomType, usize)>,
    pub objects: usize,
    pub objects_min: usize,
    pub objects_max: usize,
    /// `histogram[n]` = rooms with exactly `n` objects.
    pub histogram: Vec<usize>,
    /// Objects per class.
    pub class_counts: BTreeMap<Category, usize>,
    /// Rooms holding at least one object of the class.
    pub rooms_with: BTreeMap<Category, usize>,
    /// Half extents of all objects (the real figures' convention).
    pub half_sizes: Option<Range3>,
    /// Object centres relative to their room's floor-plan centroid.
    pub positions: Option<Range3>,
    /// Room outer sizes `[x, y, z]`.
    pub room_sizes: Option<Range3>,
    /// Rooms with a colliding pair / an object outside the room.
    pub rooms_with_collisions: usize,
    pub rooms_out_of_room: usize,
    /// Edit pairs by kind, from the folder's `dataset.json` when there is one.
    pub pairs_by_kind: Option<BTreeMap<OpKind, usize>>,
}

impl DatasetStats {
    /// Measures scenes held in memory.
    pub fn from_scenes<'a>(scenes: impl IntoIterator<Item = &'a Scene>) -> DatasetStats {
        let mut s = DatasetStats {
            source: None,
            rooms: 0,
            room_types: Vec::new(),
            objects: 0,
            objects_min: usize::MAX,
            objects_max: 0,
            histogram: Vec::new(),
            class_counts: BTreeMap::new(),
            rooms_with: BTreeMap::new(),
            half_sizes: None,
            positions: None,
            room_sizes: None,
            rooms_with_collisions: 0,
            rooms_out_of_room: 0,
            pairs_by_kind: None,
        };
        let mut types = [0usize; 3];
        for scene in scenes {
            s.add(scene, &mut types);
        }
        if s.rooms == 0 {
            s.objects_min = 0;
        }
        s.room_types = RoomType::ALL.iter().zip(types).filter(|(_, n)| *n > 0).map(|(t, n)| (*t, n)).collect();
        s
    }

    fn add(&mut self, scene: &Scene, types: &mut [usize; 3]) {
        self.rooms += 1;
        types[RoomType::ALL.iter().position(|&t| t == scene.room.room_type).expect("every type is in ALL")] += 1;
        let n = scene.objects.len();
        self.objects += n;
        self.objects_min = self.objects_min.min(n);
        self.objects_max = self.objects_max.max(n);
        if self.histogram.len() <= n {
            self.histogram.resize(n + 1, 0);
        }
        self.histogram[n] += 1;
        let c = floor_centroid(&scene.room.floor_polygon());
        let mut seen = Vec::new();
        for o in &scene.objects {
            *self.class_counts.entry(o.category).or_default() += 1;
            if !seen.contains(&o.category) {
                seen.push(o.category);
                *self.rooms_with.entry(o.category).or_default() += 1;
            }
            Range3::include(&mut self.half_sizes, o.size.map(|x| x / 2.0));
            Range3::include(&mut self.positions, [o.position[0] - c[0], o.position[1], o.position[2] - c[1]]);
        }
        Range3::include(&mut self.room_sizes, scene.room.size);
        if !collisions(scene).is_empty() {
            self.rooms_with_collisions += 1;
        }
        if !out_of_room(scene).is_empty() {
            self.rooms_out_of_room += 1;
        }
    }

    /// Measures every `*.room.json` directly inside `dir` (each loaded and validated), and picks
    /// up the pair counts of the folder's `dataset.json` when present.
    pub fn from_dir(dir: &Path) -> Result<DatasetStats, DataError> {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| DataError::io(dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.ends_with(".room.json")))
            .collect();
        if paths.is_empty() {
            return Err(DataError::Other(format!("{}: no *.room.json files", dir.display())));
        }
        paths.sort();
        let mut scenes = Vec::with_capacity(paths.len());
        for p in &paths {
            let scene = crate::scene::load(p).map_err(|e| DataError::invalid(p.display().to_string(), e.to_string()))?;
            scenes.push(scene);
        }
        let mut s = DatasetStats::from_scenes(&scenes);
        s.source = Some(dir.to_path_buf());
        s.pairs_by_kind = super::manifest::read_manifest(dir).ok().map(|m| m.pairs_by_kind);
        Ok(s)
    }

    pub fn objects_mean(&self) -> f64 {
        if self.rooms == 0 { 0.0 } else { self.objects as f64 / self.rooms as f64 }
    }

    /// Objects of class `c` per room.
    pub fn per_room(&self, c: Category) -> f64 {
        if self.rooms == 0 { 0.0 } else { *self.class_counts.get(&c).unwrap_or(&0) as f64 / self.rooms as f64 }
    }

    /// The `k` most frequent classes, most frequent first (ties by name).
    pub fn top_classes(&self, k: usize) -> Vec<(Category, usize)> {
        let mut v: Vec<(Category, usize)> = self.class_counts.iter().map(|(c, n)| (*c, *n)).collect();
        v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.name().cmp(b.0.name())));
        v.truncate(k);
        v
    }

    /// The top-`k` classes here against the real bedroom ones.
    pub fn rank_comparison(&self, real: &RealStats, k: usize) -> RankComparison {
        RankComparison { generated: self.top_classes(k).into_iter().map(|(c, _)| c).collect(), real: real.bedroom_top(k) }
    }

    /// Only bedrooms here: the real class counts apply.
    pub fn is_bedroom_set(&self) -> bool {
        self.room_types.len() == 1 && self.room_types[0].0 == RoomType::Bedroom
    }

    /// A one-screen table of the figures beside the real ones.
    pub fn render_text(&self) -> String {
        let real = RealStats::embedded().ok();
        let mut t = String::new();
        let types: Vec<String> = self.room_types.iter().map(|(r, n)| format!("{n} {r}")).collect();
        let _ = writeln!(
            t,
            "dataset {}: {} rooms ({})",
            self.source.as_ref().map_or("(in memory)".to_string(), |p| p.display().to_string()),
            self.rooms,
            if types.is_empty() { "none".into() } else { types.join(", ") }
        );
        let bedroom = self.is_bedroom_set();
        let real_mean = match (real, bedroom) {
            (Some(r), true) => format!("  (real {:.2})", r.bedroom_objects_per_room()),
            _ => String::new(),
        };
        let _ = writeln!(
            t,
            "objects {}: per room mean {:.2}{real_mean}, min {}, max {}",
            self.objects,
            self.objects_mean(),
            self.objects_min,
            self.objects_max
        );
        let hist: Vec<String> =
            self.histogram.iter().enumerate().filter(|(_, n)| **n > 0).map(|(k, n)| format!("{k}:{n}")).collect();
        let _ = writeln!(t, "objects per room histogram  {}", hist.join("  "));
        let _ = writeln!(t);
        let real_col = bedroom && real.is_some();
        let _ = writeln!(
            t,
            "{:<20} {:>7} {:>9} {:>8}{}",
            "class",
            "count",
            "per room",
            "in rooms",
            if real_col { "  real/room" } else { "" }
        );
        let mut rows: Vec<Category> = self.top_classes(usize::MAX).into_iter().map(|(c, _)| c).collect();
        if let (true, Some(r)) = (real_col, real) {
            for (c, _) in &r.bedroom.furniture_counts {
                if !rows.contains(c) {
                    rows.push(*c);
                }
            }
        }
        for c in rows {
            let n = *self.class_counts.get(&c).unwrap_or(&0);
            let pct = 100.0 * *self.rooms_with.get(&c).unwrap_or(&0) as f64 / self.rooms.max(1) as f64;
            let _ = write!(t, "{:<20} {:>7} {:>9.3} {:>7.1}%", c.name(), n, self.per_room(c), pct);
            if let (true, Some(r)) = (real_col, real) {
                let _ = write!(t, "  {:>9.3}", r.bedroom_per_room(c));
            }
            let _ = writeln!(t);
        }
        let _ = writeln!(t);
        if let (true, Some(r)) = (real_col, real) {
            let cmp = self.rank_comparison(r, 5);
            let names = |v: &[Category]| v.iter().map(|c| c.name()).collect::<Vec<_>>().join(" > ");
            let _ = writeln!(t, "top-5 generated  {}", names(&cmp.generated));
            let _ = writeln!(
                t,
                "top-5 real       {}   {}",
                names(&cmp.real),
                if cmp.matches() { "(same order)" } else { "(ORDER DIFFERS)" }
            );
        }
        let bounds = self.room_types.first().and_then(|(rt, _)| real.map(|r| *r.bounds(*rt)));
        let v3 = |v: [f32; 3]| format!("[{:6.2} {:5.2} {:6.2}]", v[0], v[1], v[2]);
        let _ = writeln!(t, "{:<22} {:<23} {:<23}", "ranges (x y z)", "min", "max");
        if let Some(r) = self.half_sizes {
            let _ = writeln!(t, "{:<22} {} {}", "half sizes", v3(r.min), v3(r.max));
        }
        if let Some(b) = bounds {
            let _ = writeln!(t, "{:<22} {} {}", "  real", v3(b.half_sizes_min), v3(b.half_sizes_max));
        }
        if let Some(r) = self.positions {
            let _ = writeln!(t, "{:<22} {} {}", "positions (centroid)", v3(r.min), v3(r.max));
        }
        if let Some(b) = bounds {
            let _ = writeln!(t, "{:<22} {} {}", "  real", v3(b.translations_min), v3(b.translations_max));
        }
        if let Some(r) = self.room_sizes {
            let _ = writeln!(t, "{:<22} {} {}", "room sizes", v3(r.min), v3(r.max));
        }
        let _ = writeln!(
            t,
            "rooms with collisions {}, with objects outside the room {}",
            self.rooms_with_collisions, self.rooms_out_of_room
        );
        if let Some(p) = &self.pairs_by_kind {
            let total: usize = p.values().sum();
            let kinds: Vec<String> = p.iter().map(|(k, n)| format!("{k} {n}")).collect();
            let _ = writeln!(t, "edit pairs {total}: {}", kinds.join(", "));
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Object, Room};

    #[test]
    fn real_figures_parse_and_rank() {
        let r = RealStats::embedded().unwrap();
        assert_eq!(r.bedroom.rooms, 3879);
        assert_eq!(r.bedroom.furniture_counts.len(), 21);
        assert_eq!(
            r.bedroom_top(5),
            [Category::Nightstand, Category::DoubleBed, Category::Wardrobe, Category::PendantLamp, Category::CeilingLamp]
        );
        assert!((r.bedroom_per_room(Category::Nightstand) - 5278.0 / 3879.0).abs() < 1e-12);
        assert!((r.bedroom_objects_per_room() - 19372.0 / 3879.0).abs() < 1e-9);
        assert_eq!(r.bedroom.bounds.max_objects, 12);
        assert_eq!(r.living_and_dining.max_objects, 21);
        assert!(r.room_filters["bedroom"].contains("6 x 6"));
    }

    fn obj(id: &str, c: Category, pos: [f32; 3], size: [f32; 3]) -> Object {
        Object { id: id.into(), category: c, description: String::new(), asset: None, position: pos, size, yaw: 0.0 }
    }

    #[test]
    fn measures_half_sizes_and_centroid_positions() {
        let mut a = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        a.objects.push(obj("double_bed-1", Category::DoubleBed, [0.0, 0.5, -1.0], [2.0, 1.0, 2.0]));
        a.objects.push(obj("nightstand-1", Category::Nightstand, [1.3, 0.25, -1.7], [0.5, 0.5, 0.5]));
        let mut b = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        // Shift the floor: positions are measured from its centroid.
        b.room.floor = Some(vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        b.objects.push(obj("double_bed-1", Category::DoubleBed, [2.0, 0.5, 1.0], [2.0, 1.0, 2.0]));
        b.objects.push(obj("nightstand-1", Category::Nightstand, [3.3, 0.25, 0.3], [0.5, 0.5, 0.5]));
        b.objects.push(obj("nightstand-2", Category::Nightstand, [0.7, 0.25, 0.3], [0.5, 0.5, 0.5]));
        let s = DatasetStats::from_scenes([&a, &b]);
        assert_eq!(s.rooms, 2);
        assert_eq!((s.objects, s.objects_min, s.objects_max), (5, 2, 3));
        assert_eq!(s.histogram, vec![0, 0, 1, 1]);
        assert_eq!(s.class_counts[&Category::Nightstand], 3);
        assert_eq!(s.rooms_with[&Category::Nightstand], 2);
        assert!((s.per_room(Category::Nightstand) - 1.5).abs() < 1e-12);
        let hs = s.half_sizes.unwrap();
        assert_eq!(hs.min, [0.25, 0.25, 0.25]);
        assert_eq!(hs.max, [1.0, 0.5, 1.0]);
        let p = s.positions.unwrap();
        assert!((p.min[0] + 1.3).abs() < 1e-5 && (p.max[0] - 1.3).abs() < 1e-5, "{p:?}");
        assert!((p.min[2] + 1.7).abs() < 1e-5 && (p.max[2] + 1.0).abs() < 1e-5, "{p:?}");
        assert_eq!(s.top_classes(2), vec![(Category::Nightstand, 3), (Category::DoubleBed, 2)]);
        assert_eq!(s.rooms_with_collisions, 0);
        let text = s.render_text();
        assert!(text.contains("nightstand") && text.contains("real/room") && text.contains("top-5 real"), "{text}");
        assert!(text.lines().count() < 50);
    }

    #[test]
    fn centroid_of_an_l_shape() {
        // 2×2 square minus its top-right 1×1 quarter: centroid (5/6, 5/6).
        let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        let c = floor_centroid(&l);
        assert!((c[0] - 5.0 / 6.0).abs() < 1e-5 && (c[1] - 5.0 / 6.0).abs() < 1e-5, "{c:?}");
    }
}
