//! The walkway map (View → Walkways, `editroom render --walkways`): the floor a person can
//! stand on, reached from a door with a walkway's half-width clear around them, tinted; and
//! the pieces no walkway reaches, outlined. Both come from the usability judge
//! (docs/FORMATS.md, "Usable rooms"), so the picture says what `editroom check` says.

use super::geometry::{LineVertex, floor_rect};
use crate::layout::{Walkways, judge};
use crate::scene::Scene;

/// Height of the tint over the floor (m).
const TINT_Y: f32 = 0.003;

/// What the walkway map shows of one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkwayMap {
    /// The walkable floor: rectangles `[lo, hi]` on `(x, z)`.
    pub free: Vec<[[f32; 2]; 2]>,
    /// Ids of the floor pieces no walkway from a door reaches.
    pub unreachable: Vec<String>,
}

impl WalkwayMap {
    pub fn of(scene: &Scene) -> WalkwayMap {
        let free = Walkways::compute(scene).walkable_rects().collect();
        let unreachable = judge(scene).unreachable.iter().map(|u| scene.objects[u.object].id.clone()).collect();
        WalkwayMap { free, unreachable }
    }

    /// The tint over the walkable floor (triangle-list vertices, sRGB colour).
    pub fn tint_triangles(&self, color: [f32; 4], out: &mut Vec<LineVertex>) {
        for r in &self.free {
            floor_rect(r[0], r[1], TINT_Y, color, out);
        }
    }

    /// Whether the point `(x, z)` is on the tinted floor.
    pub fn is_free(&self, p: [f32; 2]) -> bool {
        self.free.iter().any(|r| (r[0][0]..r[1][0]).contains(&p[0]) && (r[0][1]..r[1][1]).contains(&p[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Category, Object, Opening, OpeningKind, Room, RoomType};

    /// A piece turned half a turn: its front faces −z, toward the door.
    fn piece(id: &str, category: Category, position: [f32; 3], size: [f32; 3]) -> Object {
        Object { id: id.into(), category, description: String::new(), asset: None, position, size, yaw: 180.0 }
    }

    /// A 4 × 3 m room with a door in the middle of wall 0 (z = −1.5), a cabinet across the
    /// whole room at z = 0 and, behind it, a wardrobe against the back wall.
    fn scene() -> Scene {
        let door = Opening { id: "door-1".into(), kind: OpeningKind::Door, wall: 0, offset: 2.0, width: 0.9, height: 2.05, sill: 0.0, swing: None, hinge: None };
        let room = Room { openings: vec![door], ..Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 3.0) };
        let objects = vec![
            piece("cabinet-1", Category::Cabinet, [0.0, 0.4, 0.0], [4.0, 0.8, 0.4]),
            piece("wardrobe-1", Category::Wardrobe, [1.0, 1.0, 1.25], [1.0, 2.0, 0.5]),
        ];
        Scene { room, objects }
    }

    #[test]
    fn the_map_tints_the_floor_a_door_reaches_and_names_what_it_does_not() {
        let s = scene();
        let map = WalkwayMap::of(&s);
        assert!(map.is_free([0.0, -0.9]), "the floor in front of the door is walkable");
        assert!(!map.is_free([1.9, -0.9]), "too close to the wall to stand");
        assert!(!map.is_free([-1.0, 0.8]), "behind the cabinet: wide enough, but not reached from the door");
        assert_eq!(map.unreachable, ["wardrobe-1"]);
        // The rectangles cover exactly the share of the floor the judge counts as walkable.
        let area: f32 = map.free.iter().map(|r| (r[1][0] - r[0][0]) * (r[1][1] - r[0][1])).sum();
        let share = Walkways::compute(&s).walkable();
        assert!((area / 12.0 - share).abs() < 1e-3, "{area} m² for a share of {share}");
        let mut tris = Vec::new();
        map.tint_triangles([0.0, 1.0, 0.0, 0.5], &mut tris);
        assert_eq!(tris.len(), 6 * map.free.len());
    }
}
