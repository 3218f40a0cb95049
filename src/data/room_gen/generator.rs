//! The generator's state (the furniture database, the random stream, the layout) and the
//! placement steps every room type uses: a piece against a wall, a seat at a table, a hung lamp.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::super::furniture::{FurnitureDb, FurnitureItem};
use super::layout::{Layout, Wall, ZoneRule, blank, front_zone};
use super::size_window;
use crate::scene::{Category, Room};

pub(super) struct Gen<'a> {
    pub(super) db: &'a FurnitureDb,
    pub(super) rng: &'a mut ChaCha8Rng,
    pub(super) l: Layout,
}

/// A rectangle of floor `[x0, x1] × [z0, z1]`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Region {
    pub(super) x0: f32,
    pub(super) x1: f32,
    pub(super) z0: f32,
    pub(super) z1: f32,
}

impl<'a> Gen<'a> {
    pub(super) fn chance(&mut self, p: f64) -> bool {
        self.rng.random_bool(p.clamp(0.0, 1.0))
    }

    pub(super) fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        if hi <= lo { lo } else { self.rng.random_range(lo..hi) }
    }

    pub(super) fn sign(&mut self) -> f32 {
        if self.rng.random_bool(0.5) { 1.0 } else { -1.0 }
    }

    /// Index drawn with the given weights.
    pub(super) fn weighted(&mut self, weights: &[f32]) -> usize {
        let total: f32 = weights.iter().sum();
        let mut r = self.uniform(0.0, total);
        for (i, w) in weights.iter().enumerate() {
            if r < *w {
                return i;
            }
            r -= w;
        }
        weights.len() - 1
    }

    pub(super) fn choose<T: Copy>(&mut self, options: &[(T, f32)]) -> T {
        let w: Vec<f32> = options.iter().map(|o| o.1).collect();
        options[self.weighted(&w)].0
    }

    /// A real piece of `c` within its size window that also satisfies `extra`.
    pub(super) fn pick(&mut self, c: Category, extra: impl Fn([f32; 3]) -> bool) -> Option<&'a FurnitureItem> {
        let win = size_window(self.l.scene.room.room_type, c);
        self.db.sample_where(c, self.rng, |i| win.fits(i.size_m) && extra(i.size_m))
    }

    pub(super) fn new_room(&mut self, room: Room) {
        self.l = Layout::new(room);
    }

    pub(super) fn wall_facing(&self, v: [f32; 2]) -> Option<Wall> {
        self.l.walls.iter().filter(|w| w.faces(v)).max_by(|a, b| a.len.total_cmp(&b.len)).copied()
    }

    /// Puts a piece of `c` against some wall facing into the room, with `zone` metres of walking
    /// space in front (0: none). Picks a new piece every few tries.
    pub(super) fn on_wall(&mut self, c: Category, tries: usize, zone: f32) -> Option<String> {
        let mut item = self.pick(c, |_| true)?;
        for k in 0..tries {
            if k > 0 && k % 4 == 0 {
                item = self.pick(c, |_| true)?;
            }
            let w = item.size_m[0];
            let weights: Vec<f32> = self.l.walls.iter().map(|wl| if wl.len >= w + 0.02 { wl.len } else { 0.0 }).collect();
            if weights.iter().all(|&x| x == 0.0) {
                continue;
            }
            let wi = self.weighted(&weights);
            let wall = self.l.walls[wi];
            let t = self.uniform(w / 2.0 + 0.01, wall.len - w / 2.0 - 0.01);
            let gap = self.uniform(0.005, 0.03);
            let o = blank(c, item, wall.against(t, item.size_m, gap), wall.yaw);
            let zones = if zone > 0.0 { vec![(front_zone(&o, zone, self.l.height()), ZoneRule::Inside)] } else { vec![] };
            if let Some(id) = self.l.try_add(o, &[], zones) {
                return Some(id);
            }
        }
        None
    }

    /// A seat in front of a desk or dressing table, facing it.
    pub(super) fn seat_at(&mut self, table_id: &str, c: Category) -> Option<String> {
        let table = self.l.get(table_id);
        for _ in 0..4 {
            let item = self.pick(c, |s| s[1] > 0.0)?;
            let off = [self.uniform(-0.1, 0.1), table.size[2] / 2.0 + item.size_m[2] / 2.0 + self.uniform(0.03, 0.12)];
            let p = table.local_to_world_xz(off);
            let o = blank(c, item, [p[0], item.size_m[1] / 2.0, p[1]], table.yaw + 180.0);
            if let Some(id) = self.l.try_add(o, &[table_id], vec![]) {
                return Some(id);
            }
        }
        None
    }

    /// Hangs a lamp from the ceiling near `at` (top touching the ceiling, bottom at least
    /// `min_bottom` over the floor).
    pub(super) fn hang_lamp(&mut self, c: Category, at: [f32; 2], jitter: f32, min_bottom: f32) -> Option<String> {
        let h = self.l.height();
        for _ in 0..12 {
            let item = self.pick(c, |s| s[1] <= h - min_bottom)?;
            let (x, z) = (at[0] + self.uniform(-jitter, jitter), at[1] + self.uniform(-jitter, jitter));
            let yaw = if self.chance(0.5) { 0.0 } else { 90.0 };
            let o = blank(c, item, [x, h - item.size_m[1] / 2.0, z], yaw);
            if let Some(id) = self.l.try_add(o, &[], vec![]) {
                return Some(id);
            }
        }
        None
    }

    pub(super) fn room_centre(&self) -> [f32; 2] {
        super::super::floor::floor_centroid(&self.l.scene.room.floor_polygon())
    }
}
