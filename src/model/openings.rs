//! Doors and windows as fixed context for both diffusions: each opening of the source room is
//! one extra node after the target and source slots, with its box on its wall (normalised like
//! the objects' boxes) and its kind. The networks attend to these nodes and never predict them,
//! so "under the window" and "keep the door clear" become learnable. Models saved before this
//! existed have no opening nodes (`EditorConfig::opening_nodes` = 0) and read rooms as before.

use candle_core::{DType, Device, Module, Result, Tensor};
use candle_nn::VarBuilder;

use super::layers::Lin;
use super::boxes::{BoxNormalizer, BOX_DIM};
use crate::scene::{OpeningKind, Scene};

/// Per opening: its normalised box (centre on the wall at mid-height; width, height, a 0.1 m
/// depth; turned to face into the room), then door, window (1 or 0). A row of zeros is padding.
pub const OPENING_DIM: usize = BOX_DIM + 2;

/// Depth given to an opening's box (m): a token thickness, the same for every opening.
const OPENING_DEPTH: f32 = 0.1;

/// The opening rows of `scene`, at most `max` (doors first, then windows, in the room's order).
pub fn opening_rows(scene: &Scene, norm: &BoxNormalizer, max: usize) -> Vec<[f32; OPENING_DIM]> {
    let floor = scene.room.floor_polygon();
    let mut openings: Vec<_> = scene.room.openings.iter().collect();
    openings.sort_by_key(|o| !o.is_door());
    openings
        .into_iter()
        .filter_map(|o| {
            let s = o.span(&floor)?;
            let c = s.centre();
            let yaw = s.inward[0].atan2(s.inward[1]);
            let raw = [c[0], o.sill + o.height / 2.0, c[1], o.width, o.height, OPENING_DEPTH, yaw.cos(), yaw.sin()];
            let b = norm.normalize(&raw);
            let mut row = [0.0; OPENING_DIM];
            row[..BOX_DIM].copy_from_slice(&b);
            row[BOX_DIM] = f32::from(u8::from(o.kind == OpeningKind::Door));
            row[BOX_DIM + 1] = f32::from(u8::from(o.kind == OpeningKind::Window));
            Some(row)
        })
        .take(max)
        .collect()
}

/// `[B, K, OPENING_DIM]` f32 from per-example rows, zero-padded to `k` rows.
pub fn openings_tensor(rows: &[Vec<[f32; OPENING_DIM]>], k: usize, dev: &Device) -> Result<Tensor> {
    let mut v = Vec::with_capacity(rows.len() * k * OPENING_DIM);
    for r in rows {
        for j in 0..k {
            v.extend_from_slice(r.get(j).map_or(&[0.0; OPENING_DIM], |row| row));
        }
    }
    Tensor::from_vec(v, (rows.len(), k, OPENING_DIM), dev)
}

/// The embedding of opening nodes, shared in form by the graph and the layout diffusion.
#[derive(Debug, Clone)]
pub struct OpeningNodes {
    embed: Lin,
}

/// A node stream with the opening nodes appended: nodes, edges (ids) and the node mask.
pub struct WithOpenings {
    pub x: Tensor,
    pub edges: Tensor,
    pub node_mask: Tensor,
}

impl OpeningNodes {
    pub fn new(width: usize, vb: VarBuilder) -> Result<OpeningNodes> {
        Ok(OpeningNodes { embed: Lin::new(OPENING_DIM, width, true, vb)? })
    }

    /// Appends the openings `[B, K, OPENING_DIM]` after the nodes `x` `[B, M, W]`: their edges to
    /// everything are `empty` (no relation is predicted for them), padding rows are masked out.
    pub fn append(&self, x: &Tensor, edges: &Tensor, node_mask: &Tensor, openings: &Tensor, empty: u32) -> Result<WithOpenings> {
        let (b, m, _) = x.dims3()?;
        let k = openings.dim(1)?;
        let ox = self.embed.forward(openings)?;
        let real = openings.narrow(2, BOX_DIM, 2)?.sum_keepdim(2)?.squeeze(2)?.gt(0.5)?.to_dtype(DType::F32)?;
        let dev = x.device();
        let side = Tensor::full(empty, (b, m, k), dev)?;
        let top = Tensor::cat(&[edges, &side], 2)?;
        let bottom = Tensor::full(empty, (b, k, m + k), dev)?;
        Ok(WithOpenings {
            x: Tensor::cat(&[x, &ox], 1)?,
            edges: Tensor::cat(&[&top, &bottom], 1)?,
            node_mask: Tensor::cat(&[node_mask, &real], 1)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Opening, Room, RoomType};

    #[test]
    fn rows_carry_each_openings_box_and_kind_doors_first() {
        let mut room = Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0);
        let opening = |id: &str, kind, wall, width, height, sill| Opening { id: id.into(), kind, wall, offset: 2.0, width, height, sill, swing: None, hinge: None };
        room.openings.push(opening("window-1", OpeningKind::Window, 0, 1.2, 1.3, 0.9));
        room.openings.push(opening("door-1", OpeningKind::Door, 2, 0.8, 2.05, 0.0));
        let s = Scene::new(room);
        let norm = BoxNormalizer::for_room(RoomType::Bedroom);
        let rows = opening_rows(&s, &norm, 5);
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[0][BOX_DIM], rows[0][BOX_DIM + 1]), (1.0, 0.0), "the door first");
        assert_eq!((rows[1][BOX_DIM], rows[1][BOX_DIM + 1]), (0.0, 1.0));
        // The boxes read back as the openings: the door's width and its centre on its wall.
        let door = norm.denormalize(&rows[0][..BOX_DIM].try_into().unwrap());
        assert!((door[3] - 0.8).abs() < 1e-4 && (door[1] - 1.025).abs() < 1e-4, "{door:?}");
        assert_eq!(opening_rows(&s, &norm, 1).len(), 1);
        let t = openings_tensor(&[rows.clone(), Vec::new()], 3, &Device::Cpu).unwrap();
        assert_eq!(t.dims(), &[2, 3, OPENING_DIM]);
        let v: Vec<f32> = t.flatten_all().unwrap().to_vec1().unwrap();
        assert!(v[2 * OPENING_DIM..].iter().all(|&x| x == 0.0), "padding rows are zeros");
    }
}
