//! The scene model (docs/FORMATS.md, "Conventions", "The scene file"): a room and the objects in
//! it, in metres, y up, yaw in degrees.

mod category;
pub mod collision;
pub mod graph;
pub mod io;
mod json_fields;
pub mod openings;
mod openings_io;
pub mod shell;
pub mod vertex;

pub use category::{Category, BEDROOM, LIVING_DINING};
pub use io::{SceneError, load, save, from_json_str, to_json_string};
pub use openings::{Hinge, Opening, OpeningKind, Swing};

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The file format tag and the only version this build reads and writes.
pub const FORMAT: &str = "editroom-scene";
pub const VERSION: u32 = 1;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoomType {
    Bedroom,
    LivingRoom,
    DiningRoom,
}

impl RoomType {
    pub const ALL: [RoomType; 3] = [RoomType::Bedroom, RoomType::LivingRoom, RoomType::DiningRoom];

    pub fn name(self) -> &'static str {
        match self {
            RoomType::Bedroom => "bedroom",
            RoomType::LivingRoom => "living_room",
            RoomType::DiningRoom => "dining_room",
        }
    }
}

impl fmt::Display for RoomType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for RoomType {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "bedroom" => Ok(RoomType::Bedroom),
            "living_room" | "living" | "livingroom" => Ok(RoomType::LivingRoom),
            "dining_room" | "dining" | "diningroom" => Ok(RoomType::DiningRoom),
            _ => Err(format!("unknown room type \"{s}\" (expected bedroom, living_room or dining_room)")),
        }
    }
}

/// The room shell: type, outer size `[width x, height y, depth z]` and optional floor polygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Room {
    #[serde(rename = "type")]
    pub room_type: RoomType,
    pub size: [f32; 3],
    /// A simple counter-clockwise polygon of `[x, z]` points; `None` means the rectangle of `size`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<Vec<[f32; 2]>>,
    /// Doors and windows in its walls (none in files written before they existed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub openings: Vec<Opening>,
}

impl Room {
    /// A rectangular room of `width × depth` centred at the origin.
    pub fn rectangle(room_type: RoomType, width: f32, height: f32, depth: f32) -> Room {
        Room { room_type, size: [width, height, depth], floor: None, openings: Vec::new() }
    }

    pub fn height(&self) -> f32 {
        self.size[1]
    }

    /// The opening with this id.
    pub fn opening(&self, id: &str) -> Option<&Opening> {
        self.openings.iter().find(|o| o.id == id)
    }

    /// What a relation's `reference` names: an object's box, or an opening's stand-in box
    /// ([`Opening::reference_box`]).
    pub fn reference_box(&self, id: &str) -> Option<Object> {
        self.opening(id).and_then(|o| o.reference_box(&self.floor_polygon()))
    }

    pub fn doors(&self) -> impl Iterator<Item = &Opening> {
        self.openings.iter().filter(|o| o.is_door())
    }

    /// The floor outline's bounding rectangle: its lowest and highest (x, z).
    pub fn floor_bounds(&self) -> ([f32; 2], [f32; 2]) {
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        for p in self.floor_polygon() {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// The floor outline: the explicit polygon, or the rectangle of `size` centred at the origin.
    pub fn floor_polygon(&self) -> Vec<[f32; 2]> {
        match &self.floor {
            Some(p) => p.clone(),
            None => {
                let (hx, hz) = (self.size[0] / 2.0, self.size[2] / 2.0);
                vec![[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz]]
            }
        }
    }
}

/// One piece of furniture. `position` is the centre of its box; `size` its full extents in its
/// own frame; `yaw` (degrees, counter-clockwise from above) turns its front (+z) toward +x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Object {
    pub id: String,
    pub category: Category,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub asset: Option<String>,
    pub position: [f32; 3],
    pub size: [f32; 3],
    #[serde(default)]
    pub yaw: f32,
}

/// Wraps degrees into (−180, 180].
pub fn wrap_degrees(a: f32) -> f32 {
    let mut r = a.rem_euclid(360.0);
    if r > 180.0 {
        r -= 360.0;
    }
    r
}

impl Object {
    pub fn bottom(&self) -> f32 {
        self.position[1] - self.size[1] / 2.0
    }

    pub fn top(&self) -> f32 {
        self.position[1] + self.size[1] / 2.0
    }

    /// `(cos yaw, sin yaw)` with yaw in radians.
    fn cos_sin(&self) -> (f32, f32) {
        let r = self.yaw.to_radians();
        (r.cos(), r.sin())
    }

    /// Maps a local `[x, z]` offset to a room-frame `[x, z]` point.
    pub fn local_to_world_xz(&self, local: [f32; 2]) -> [f32; 2] {
        let (c, s) = self.cos_sin();
        [
            self.position[0] + c * local[0] + s * local[1],
            self.position[2] - s * local[0] + c * local[1],
        ]
    }

    /// Maps a room-frame `[x, z]` point into this object's local `[x, z]` frame.
    pub fn world_to_local_xz(&self, p: [f32; 2]) -> [f32; 2] {
        let (c, s) = self.cos_sin();
        let (dx, dz) = (p[0] - self.position[0], p[1] - self.position[2]);
        [c * dx - s * dz, s * dx + c * dz]
    }

    /// The four footprint corners in the room frame, wound like the floor polygon (positive
    /// shoelace area on `(x, z)`).
    pub fn footprint(&self) -> [[f32; 2]; 4] {
        let (hx, hz) = (self.size[0] / 2.0, self.size[2] / 2.0);
        [[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz]].map(|l| self.local_to_world_xz(l))
    }

    /// Whether the room-frame point `[x, z]` lies strictly inside the footprint.
    pub fn footprint_contains(&self, p: [f32; 2]) -> bool {
        let l = self.world_to_local_xz(p);
        l[0].abs() < self.size[0] / 2.0 && l[1].abs() < self.size[2] / 2.0
    }

    /// The unit vector the object's front faces, in room `[x, z]`.
    pub fn front_xz(&self) -> [f32; 2] {
        let (c, s) = self.cos_sin();
        [s, c]
    }

    /// A short human name: "double bed".
    pub fn label(&self) -> String {
        self.category.label()
    }
}

/// A room and its furniture: the document the app edits and the models read and write.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub room: Room,
    pub objects: Vec<Object>,
}

impl Scene {
    pub fn new(room: Room) -> Scene {
        Scene { room, objects: Vec::new() }
    }

    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.id == id)
    }

    pub fn get(&self, id: &str) -> Option<&Object> {
        self.objects.iter().find(|o| o.id == id)
    }

    /// The box a relation's `reference` names: an object, else an opening's stand-in.
    pub fn reference(&self, id: &str) -> Option<Object> {
        self.get(id).cloned().or_else(|| self.room.reference_box(id))
    }

    pub fn get_mut(&mut self, id: &str) -> Option<&mut Object> {
        self.objects.iter_mut().find(|o| o.id == id)
    }

    /// The first free id of the form `{category}-{n}`, n ≥ 1.
    pub fn next_id(&self, category: Category) -> String {
        (1..)
            .map(|n| format!("{}-{n}", category.name()))
            .find(|id| self.get(id).is_none())
            .expect("an unbounded range always has a free id")
    }

    /// How many objects have this category.
    pub fn count(&self, category: Category) -> usize {
        self.objects.iter().filter(|o| o.category == category).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn obj(id: &str, cat: Category, pos: [f32; 3], size: [f32; 3], yaw: f32) -> Object {
        Object { id: id.into(), category: cat, description: String::new(), asset: None, position: pos, size, yaw }
    }

    #[test]
    fn yaw_turns_front_toward_plus_x() {
        let o = obj("a", Category::Chair, [0.0, 0.5, 0.0], [1.0, 1.0, 2.0], 90.0);
        let f = o.front_xz();
        assert!((f[0] - 1.0).abs() < 1e-6 && f[1].abs() < 1e-6);
        // The local front edge (+z) ends up at +x.
        let p = o.local_to_world_xz([0.0, 1.0]);
        assert!((p[0] - 1.0).abs() < 1e-6 && p[1].abs() < 1e-6);
        let back = o.world_to_local_xz(p);
        assert!(back[0].abs() < 1e-6 && (back[1] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn footprint_has_positive_area_and_contains_centre() {
        let o = obj("a", Category::Desk, [1.0, 0.4, -1.0], [1.2, 0.8, 0.6], 30.0);
        let fp = o.footprint();
        let area: f32 = (0..4)
            .map(|i| {
                let (a, b) = (fp[i], fp[(i + 1) % 4]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f32>()
            / 2.0;
        assert!((area - 1.2 * 0.6).abs() < 1e-4, "area {area}");
        assert!(o.footprint_contains([1.0, -1.0]));
        assert!(!o.footprint_contains([2.0, -1.0]));
    }

    #[test]
    fn next_id_skips_taken_ids() {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        s.objects.push(obj("nightstand-1", Category::Nightstand, [0.0; 3], [0.5; 3], 0.0));
        s.objects.push(obj("nightstand-3", Category::Nightstand, [0.0; 3], [0.5; 3], 0.0));
        assert_eq!(s.next_id(Category::Nightstand), "nightstand-2");
        assert_eq!(s.next_id(Category::Wardrobe), "wardrobe-1");
    }
}
