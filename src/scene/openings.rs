//! Doors and windows (docs/FORMATS.md, "Openings"): holes in the room's walls, placed on a
//! floor edge by their distance along it. They are part of the room, not furniture: no op
//! moves them. This module holds their wall geometry: the span on the wall, the inward
//! normal, and the zone in front of a door that furniture must leave free.

use serde::{Deserialize, Serialize};

/// How far a door's zone reaches into the room (m): its width × 0.9 m, as designers keep it
/// (HUD's Manual of Acceptable Practices; ANSI A117.1 clear floor space).
pub const DOOR_ZONE_DEPTH: f32 = 0.9;
/// Furniture taller than a window's sill closer than this to its wall covers it (m).
pub const WINDOW_CLEARANCE: f32 = 0.3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OpeningKind {
    Door,
    Window,
}

impl OpeningKind {
    pub fn name(self) -> &'static str {
        match self {
            OpeningKind::Door => "door",
            OpeningKind::Window => "window",
        }
    }
}

/// Which way a door's leaf opens: into the room (its arc sweeps the floor), out of it, or
/// sliding along the wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Swing {
    #[default]
    In,
    Out,
    Sliding,
}

/// The end of the opening the leaf turns on: toward the wall's start point or its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hinge {
    #[default]
    Start,
    End,
}

/// A door or window in wall `wall` (the floor edge `floor[wall] → floor[wall + 1]`), centred
/// `offset` metres from the edge's start, `width` wide and `height` high above `sill`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Opening {
    pub id: String,
    pub kind: OpeningKind,
    pub wall: usize,
    pub offset: f32,
    pub width: f32,
    pub height: f32,
    #[serde(default)]
    pub sill: f32,
    /// Doors only (`in` when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing: Option<Swing>,
    /// Doors only (`start` when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge: Option<Hinge>,
}

/// An opening's place on its wall, in the room frame `[x, z]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallSpan {
    /// The opening's two ends on the wall, from the edge's start toward its end.
    pub start: [f32; 2],
    pub end: [f32; 2],
    /// Unit vector along the wall and unit normal into the room.
    pub along: [f32; 2],
    pub inward: [f32; 2],
}

impl WallSpan {
    pub fn centre(&self) -> [f32; 2] {
        [(self.start[0] + self.end[0]) / 2.0, (self.start[1] + self.end[1]) / 2.0]
    }

    /// The rectangle from the span `depth` metres into the room, wound like the floor.
    pub fn strip(&self, depth: f32) -> [[f32; 2]; 4] {
        let into = |p: [f32; 2]| [p[0] + self.inward[0] * depth, p[1] + self.inward[1] * depth];
        [self.start, self.end, into(self.end), into(self.start)]
    }
}

impl Opening {
    pub fn swing(&self) -> Swing {
        self.swing.unwrap_or_default()
    }

    pub fn hinge(&self) -> Hinge {
        self.hinge.unwrap_or_default()
    }

    pub fn is_door(&self) -> bool {
        self.kind == OpeningKind::Door
    }

    /// "door-1 (door, 0.90 m wide, wall 2)": how messages name it.
    pub fn describe(&self) -> String {
        format!("{} ({}, {:.2} m wide, wall {})", self.id, self.kind.name(), self.width, self.wall)
    }

    /// Where it lies on the floor polygon (`None` if its wall is not an edge of it).
    pub fn span(&self, floor: &[[f32; 2]]) -> Option<WallSpan> {
        let n = floor.len();
        if self.wall >= n {
            return None;
        }
        let (a, b) = (floor[self.wall], floor[(self.wall + 1) % n]);
        let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dz);
        if len <= f32::EPSILON {
            return None;
        }
        let along = [dx / len, dz / len];
        // The floor is wound with positive shoelace area on (x, z): the room is to the left.
        let inward = [-along[1], along[0]];
        let at = |d: f32| [a[0] + along[0] * d, a[1] + along[1] * d];
        Some(WallSpan { start: at(self.offset - self.width / 2.0), end: at(self.offset + self.width / 2.0), along, inward })
    }

    /// The floor in front of a door that furniture must leave free: its width × 0.9 m, or
    /// deeper when an inward leaf wider than that sweeps further. `None` for windows.
    pub fn door_zone(&self, floor: &[[f32; 2]]) -> Option<[[f32; 2]; 4]> {
        if !self.is_door() {
            return None;
        }
        let depth = if self.swing() == Swing::In { DOOR_ZONE_DEPTH.max(self.width) } else { DOOR_ZONE_DEPTH };
        self.span(floor).map(|s| s.strip(depth))
    }

    /// The strip along a window where tall furniture would cover it. `None` for doors.
    pub fn window_strip(&self, floor: &[[f32; 2]]) -> Option<[[f32; 2]; 4]> {
        if self.is_door() {
            return None;
        }
        self.span(floor).map(|s| s.strip(WINDOW_CLEARANCE))
    }

    /// The top of the opening above the floor (m).
    pub fn top(&self) -> f32 {
        self.sill + self.height
    }

    /// A thin box standing for the opening where the relation rules need an object ("under
    /// the window", "next to the door"): on the wall's inner face across the opening, its
    /// front facing into the room. Its id is the opening's; its class (a cabinet) is only a
    /// placeholder the rules do not read.
    pub fn reference_box(&self, floor: &[[f32; 2]]) -> Option<super::Object> {
        const DEPTH: f32 = 0.02;
        let s = self.span(floor)?;
        let c = s.centre();
        Some(super::Object {
            id: self.id.clone(),
            category: super::Category::Cabinet,
            description: self.kind.name().to_string(),
            asset: None,
            position: [c[0] + s.inward[0] * DEPTH / 2.0, self.sill + self.height / 2.0, c[1] + s.inward[1] * DEPTH / 2.0],
            size: [self.width, self.height, DEPTH],
            // The front (+z) turned toward +x by the yaw: face along the inward normal.
            yaw: s.inward[0].atan2(s.inward[1]).to_degrees(),
        })
    }
}

/// The stretches of a wall `len` metres long that `openings` (those on that wall) leave free:
/// `(from, to)` in metres along it, in order.
pub fn wall_stretches<'a>(openings: impl Iterator<Item = &'a Opening>, len: f32) -> Vec<(f32, f32)> {
    let mut taken: Vec<(f32, f32)> = openings.map(|o| (o.offset - o.width / 2.0, o.offset + o.width / 2.0)).collect();
    taken.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut out, mut from) = (Vec::new(), 0.0f32);
    for (lo, hi) in taken {
        if lo > from {
            out.push((from, lo));
        }
        from = from.max(hi);
    }
    if len > from {
        out.push((from, len));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn door(wall: usize, offset: f32, width: f32) -> Opening {
        Opening { id: "door-1".into(), kind: OpeningKind::Door, wall, offset, width, height: 2.0, sill: 0.0, swing: None, hinge: None }
    }

    #[test]
    fn a_door_zone_reaches_into_the_room() {
        // A 4 × 3 m room; wall 0 runs along z = −1.5 from x = −2 to x = 2.
        let floor = [[-2.0, -1.5], [2.0, -1.5], [2.0, 1.5], [-2.0, 1.5]];
        let z = door(0, 1.0, 0.8).door_zone(&floor).unwrap();
        let want = [[-1.4, -1.5], [-0.6, -1.5], [-0.6, -0.6], [-1.4, -0.6]];
        assert!(z.iter().zip(want).all(|(p, q)| (p[0] - q[0]).abs() < 1e-5 && (p[1] - q[1]).abs() < 1e-5), "{z:?}");
        // A wide inward door sweeps deeper than 0.9 m; a sliding one does not.
        let wide = door(1, 1.5, 1.2);
        let z = wide.door_zone(&floor).unwrap();
        assert!((z[2][0] - 0.8).abs() < 1e-5, "{z:?}");
        let sliding = Opening { swing: Some(Swing::Sliding), ..wide };
        assert!((sliding.door_zone(&floor).unwrap()[2][0] - 1.1).abs() < 1e-5);
        assert!(door(4, 1.0, 0.8).span(&floor).is_none());
    }
}
