//! How doors and windows are drawn (docs/FORMATS.md, "Openings"): each one's frame, leaf or
//! glass (`catalog::standin::opening_mesh`) standing in its hole in the wall, faded with the
//! wall when that wall is cut away, and on the floor the quarter circle a swinging door's leaf
//! sweeps, from its hinge, on the side it opens to.

use glam::Mat4;

use super::geometry::{LineVertex, band};
use crate::scene::shell::{WALL_THICKNESS, is_cut_away, opening_placement};
use crate::scene::{Hinge, Opening, OpeningKind, Room, Swing};

/// The renderer's mesh key of an opening kind's mesh (one mesh per kind, shared).
pub fn mesh_key(kind: OpeningKind) -> String {
    format!("opening:{}", kind.name())
}

/// An opening's colour in the flat style (sRGB).
pub fn flat_color(kind: OpeningKind) -> [f32; 3] {
    match kind {
        OpeningKind::Door => [0.62, 0.46, 0.3],
        OpeningKind::Window => [0.6, 0.76, 0.86],
    }
}

/// One opening to draw: its mesh in its hole, and whether its wall is cut away.
#[derive(Debug, Clone, PartialEq)]
pub struct OpeningDraw {
    pub kind: OpeningKind,
    pub matrix: Mat4,
    pub faded: bool,
}

/// The openings of `room` as seen from `eye` (those whose wall is not an edge of the floor are
/// left out).
pub fn opening_draws(room: &Room, eye: glam::Vec3) -> Vec<OpeningDraw> {
    let floor = room.floor_polygon();
    room.openings
        .iter()
        .filter_map(|o| {
            let span = o.span(&floor)?;
            let p = opening_placement(o, &floor)?;
            Some(OpeningDraw { kind: o.kind, matrix: p.matrix(), faded: is_cut_away(span.start, span.inward, eye) })
        })
        .collect()
}

/// Segments of the swing arc's quarter circle.
const ARC_SEGMENTS: usize = 24;
/// Half-widths of the arc's band and of the open leaf's (m), and their height over the floor.
const ARC_HALF_WIDTH: f32 = 0.012;
const LEAF_HALF_WIDTH: f32 = 0.02;
const MARK_Y: f32 = 0.004;

/// A door's swing on the floor plan: the hinge, the open leaf's far end, and the quarter
/// circle its edge sweeps from the closed leaf (across the opening) to the open one.
#[derive(Debug, Clone, PartialEq)]
pub struct Swept {
    pub hinge: [f32; 2],
    pub open_end: [f32; 2],
    pub arc: Vec<[f32; 2]>,
}

/// The swing of door `o` on `floor`: `None` for windows, sliding doors and doors not on the
/// floor's edges. An inward leaf turns on the wall's inner face, an outward one on its outer
/// face.
pub fn swept(o: &Opening, floor: &[[f32; 2]]) -> Option<Swept> {
    let side = match (o.kind, o.swing()) {
        (OpeningKind::Door, Swing::In) => 1.0,
        (OpeningKind::Door, Swing::Out) => -1.0,
        _ => return None,
    };
    let s = o.span(floor)?;
    let (pivot, closed) = match o.hinge() {
        Hinge::Start => (s.start, s.along),
        Hinge::End => (s.end, [-s.along[0], -s.along[1]]),
    };
    let open = [s.inward[0] * side, s.inward[1] * side];
    let face = if side < 0.0 { WALL_THICKNESS } else { 0.0 };
    let hinge = [pivot[0] - s.inward[0] * face, pivot[1] - s.inward[1] * face];
    let r = o.width;
    let at = |phi: f32| [hinge[0] + r * (phi.cos() * closed[0] + phi.sin() * open[0]), hinge[1] + r * (phi.cos() * closed[1] + phi.sin() * open[1])];
    let arc = (0..=ARC_SEGMENTS).map(|k| at(k as f32 / ARC_SEGMENTS as f32 * std::f32::consts::FRAC_PI_2)).collect();
    Some(Swept { hinge, open_end: at(std::f32::consts::FRAC_PI_2), arc })
}

/// The swing arcs and open leaves of the room's doors as flat bands just over the floor
/// (triangle-list vertices, sRGB colour).
pub fn door_arc_triangles(room: &Room, color: [f32; 4], out: &mut Vec<LineVertex>) {
    let floor = room.floor_polygon();
    for s in room.openings.iter().filter_map(|o| swept(o, &floor)) {
        for w in s.arc.windows(2) {
            band(w[0], w[1], ARC_HALF_WIDTH, MARK_Y, color, out);
        }
        band(s.hinge, s.open_end, LEAF_HALF_WIDTH, MARK_Y, color, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::RoomType;

    fn door(swing: Swing, hinge: Hinge) -> Opening {
        // Wall 0 of a 4 × 4 m room runs along z = −2 from x = −2 to x = 2; the door spans
        // x = −1.4 … −0.6.
        Opening { id: "door-1".into(), kind: OpeningKind::Door, wall: 0, offset: 1.0, width: 0.8, height: 2.0, sill: 0.0, swing: Some(swing), hinge: Some(hinge) }
    }

    fn floor() -> Vec<[f32; 2]> {
        Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0).floor_polygon()
    }

    fn close(a: [f32; 2], b: [f32; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4
    }

    #[test]
    fn an_inward_door_sweeps_a_quarter_circle_into_the_room_from_its_hinge() {
        let s = swept(&door(Swing::In, Hinge::Start), &floor()).unwrap();
        assert!(close(s.hinge, [-1.4, -2.0]) && close(s.open_end, [-1.4, -1.2]), "{s:?}");
        assert!(close(s.arc[0], [-0.6, -2.0]) && close(*s.arc.last().unwrap(), [-1.4, -1.2]), "{s:?}");
        assert!(s.arc.iter().all(|p| ((p[0] + 1.4).hypot(p[1] + 2.0) - 0.8).abs() < 1e-4 && p[1] >= -2.0 - 1e-5));
        // Hinged at the end: the same quarter circle mirrored about the door's middle.
        let e = swept(&door(Swing::In, Hinge::End), &floor()).unwrap();
        assert!(close(e.hinge, [-0.6, -2.0]) && close(e.open_end, [-0.6, -1.2]), "{e:?}");
    }

    #[test]
    fn an_outward_door_sweeps_outside_and_a_sliding_one_nothing() {
        let s = swept(&door(Swing::Out, Hinge::Start), &floor()).unwrap();
        let outer = -2.0 - WALL_THICKNESS;
        assert!(close(s.hinge, [-1.4, outer]) && close(s.open_end, [-1.4, outer - 0.8]), "{s:?}");
        assert!(s.arc.iter().all(|p| p[1] <= outer + 1e-5));
        assert!(swept(&door(Swing::Sliding, Hinge::Start), &floor()).is_none());
        let window = Opening { kind: OpeningKind::Window, swing: None, hinge: None, sill: 0.9, ..door(Swing::In, Hinge::Start) };
        assert!(swept(&window, &floor()).is_none());
    }

    #[test]
    fn an_opening_in_a_cut_away_wall_is_faded() {
        let room = Room { openings: vec![door(Swing::In, Hinge::Start)], ..Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0) };
        assert!(!opening_draws(&room, glam::Vec3::new(0.0, 3.0, 6.0))[0].faded, "seen from the front, the back wall stands");
        assert!(opening_draws(&room, glam::Vec3::new(0.0, 3.0, -6.0))[0].faded, "seen from behind, it is cut away");
    }
}
