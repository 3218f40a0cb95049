//! The 8-d box every layout model reads and writes (position, size, cos/sin yaw) and its scaling
//! to [−1, 1] by dataset bounds. Below the layout diffusion and the opening nodes, which both
//! encode boxes; `layout_diffusion` names them as before.

use serde::{Deserialize, Serialize};

use crate::scene::{Object, RoomType};

/// Components of a box: `[x, y, z, w, h, d, cos yaw, sin yaw]`.
pub const BOX_DIM: usize = 8;

/// Maps raw boxes `[x, y, z, w, h, d, cos yaw, sin yaw]` (metres, full extents) to [−1, 1] per
/// component from dataset bounds (cos / sin are already in range and pass through).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxNormalizer {
    pub pos_min: [f32; 3],
    pub pos_max: [f32; 3],
    pub size_min: [f32; 3],
    pub size_max: [f32; 3],
}

impl BoxNormalizer {
    pub fn from_bounds(pos_min: [f32; 3], pos_max: [f32; 3], size_min: [f32; 3], size_max: [f32; 3]) -> BoxNormalizer {
        BoxNormalizer { pos_min, pos_max, size_min, size_max }
    }

    /// Bounds of the published 3D-FRONT splits (`shared/data/room_statistics.json`; sizes there
    /// are half extents, doubled here). Prefer `fit` on the actual training set.
    pub fn for_room(room: RoomType) -> BoxNormalizer {
        let dbl = |h: [f32; 3]| [2.0 * h[0], 2.0 * h[1], 2.0 * h[2]];
        match room {
            RoomType::Bedroom => BoxNormalizer::from_bounds(
                [-2.762_500_5, 0.045, -2.752_75],
                [2.778_442, 3.624_839_6, 2.818_542_8],
                dbl([0.039_982_88, 0.020_000_02, 0.012_772]),
                dbl([2.8682, 1.770_065, 1.698_315]),
            ),
            RoomType::LivingRoom | RoomType::DiningRoom => BoxNormalizer::from_bounds(
                [-5.6729, 0.0375, -5.7164],
                [5.0967, 3.3577, 5.4049],
                dbl([0.03999, 0.02, 0.03284]),
                dbl([2.38027, 1.770_065, 1.322_429]),
            ),
        }
    }

    /// The tightest bounds around a set of raw boxes.
    pub fn fit<'a>(boxes: impl IntoIterator<Item = &'a [f32; BOX_DIM]>) -> BoxNormalizer {
        let mut n = BoxNormalizer { pos_min: [f32::MAX; 3], pos_max: [f32::MIN; 3], size_min: [f32::MAX; 3], size_max: [f32::MIN; 3] };
        for b in boxes {
            for i in 0..3 {
                n.pos_min[i] = n.pos_min[i].min(b[i]);
                n.pos_max[i] = n.pos_max[i].max(b[i]);
                n.size_min[i] = n.size_min[i].min(b[3 + i]);
                n.size_max[i] = n.size_max[i].max(b[3 + i]);
            }
        }
        n
    }

    /// `[position, size, cos yaw, sin yaw]` of an object (yaw in degrees in the scene).
    pub fn raw_box(obj: &Object) -> [f32; BOX_DIM] {
        let r = obj.yaw.to_radians();
        let (p, s) = (obj.position, obj.size);
        [p[0], p[1], p[2], s[0], s[1], s[2], r.cos(), r.sin()]
    }

    fn scale(v: f32, lo: f32, hi: f32) -> f32 {
        let span = (hi - lo).max(1e-6);
        2.0 * (v - lo) / span - 1.0
    }

    fn unscale(v: f32, lo: f32, hi: f32) -> f32 {
        let span = (hi - lo).max(1e-6);
        (v + 1.0) / 2.0 * span + lo
    }

    pub fn normalize(&self, raw: &[f32; BOX_DIM]) -> [f32; BOX_DIM] {
        let mut o = [0f32; BOX_DIM];
        for i in 0..3 {
            o[i] = Self::scale(raw[i], self.pos_min[i], self.pos_max[i]);
            o[3 + i] = Self::scale(raw[3 + i], self.size_min[i], self.size_max[i]);
        }
        o[6] = raw[6];
        o[7] = raw[7];
        o
    }

    /// Back to metres; (cos, sin) renormalised to a unit vector.
    pub fn denormalize(&self, n: &[f32; BOX_DIM]) -> [f32; BOX_DIM] {
        let mut o = [0f32; BOX_DIM];
        for i in 0..3 {
            o[i] = Self::unscale(n[i], self.pos_min[i], self.pos_max[i]);
            o[3 + i] = Self::unscale(n[3 + i], self.size_min[i], self.size_max[i]).max(1e-3);
        }
        let len = (n[6] * n[6] + n[7] * n[7]).sqrt();
        (o[6], o[7]) = if len > 1e-6 { (n[6] / len, n[7] / len) } else { (1.0, 0.0) };
        o
    }

    /// Yaw in degrees of a (raw or normalised) box.
    pub fn yaw_degrees(b: &[f32; BOX_DIM]) -> f32 {
        b[7].atan2(b[6]).to_degrees()
    }
}
