//! Dining rooms, and the dining set (a table with chairs around it facing it, lamps over it)
//! that living rooms use too.

use super::generator::{Gen, Region};
use super::layout::{ZoneRule, blank, cm, zone_around};
use super::{HEADROOM, MIN_OBJECTS};
use crate::scene::{Category, Room, RoomType};
use Category::*;

impl Gen<'_> {
    pub(super) fn dining_room(&mut self) -> bool {
        let (w, d, h) = (cm(self.uniform(3.2, 6.0)), cm(self.uniform(3.0, 5.5)), cm(self.uniform(2.6, 3.0)));
        self.new_room(Room::rectangle(RoomType::DiningRoom, w, h, d));
        let (hx, hz) = (w / 2.0, d / 2.0);
        if !self.dining_zone(Region { x0: -hx, x1: hx, z0: -hz, z1: hz }, 12, 0.15) {
            return false;
        }
        for (c, p) in [
            (Cabinet, 0.6),
            (WineCabinet, 0.4),
            (ConsoleTable, 0.3),
            (Cabinet, 0.2),
            (Shelf, 0.15),
            (Bookshelf, 0.15),
        ] {
            if self.chance(p) {
                self.on_wall(c, 20, 0.4);
            }
        }
        if self.chance(0.12) {
            let c = self.choose(&[(Armchair, 0.5), (LoungeChair, 0.5)]);
            self.on_wall(c, 15, 0.3);
        }
        if self.chance(0.15) {
            let c = self.choose(&[(CornerSideTable, 0.6), (RoundEndTable, 0.4)]);
            self.on_wall(c, 15, 0.0);
        }
        if self.chance(0.2) {
            let c = self.room_centre();
            self.hang_lamp(CeilingLamp, c, 1.2, HEADROOM);
        }
        if self.chance(0.05) {
            self.on_wall(TvStand, 15, 0.5);
        }
        if self.chance(0.05) {
            self.on_wall(Stool, 10, 0.0);
        }
        self.l.scene.objects.len() >= MIN_OBJECTS
    }

    /// A dining table inside `r` with chairs around it and a pendant lamp over it.
    /// `jitter`: how far from the region's centre the table may stand, as a fraction of its size.
    pub(super) fn dining_zone(&mut self, r: Region, tries: usize, jitter: f32) -> bool {
        let (rw, rd) = (r.x1 - r.x0, r.z1 - r.z0);
        let long_x = rw >= rd;
        let c = [(r.x0 + r.x1) / 2.0, (r.z0 + r.z1) / 2.0];
        for _ in 0..tries {
            let at = [c[0] + self.uniform(-jitter, jitter) * rw, c[1] + self.uniform(-jitter, jitter) * rd];
            if let Some(table) = self.dining_set(at, long_x, (rw.max(rd), rw.min(rd))) {
                self.lamps_over_table(&table);
                return true;
            }
        }
        false
    }

    fn dining_set(&mut self, at: [f32; 2], long_x: bool, room: (f32, f32)) -> Option<String> {
        let mark = self.l.mark();
        let h = self.l.height();
        let item = self.pick(DiningTable, |s| s[0] <= room.0 - 1.6 && s[2] <= room.1 - 1.6)?;
        let t = blank(DiningTable, item, [at[0], item.size_m[1] / 2.0, at[1]], if long_x { 0.0 } else { 90.0 });
        // Room to sit and pass on every side: the table never stands against a wall.
        let zone = zone_around(&t, 0.6, 0.6, 0.6, 0.6, h);
        let table_id = self.l.try_add(t, &[], vec![(zone, ZoneRule::Inside)])?;
        let t = self.l.get(&table_id);
        let (tw, td) = (t.size[0], t.size[2]);
        let chair_cat = if self.chance(0.85) { DiningChair } else { ChineseChair };
        let Some(chair) = self.pick(chair_cat, |s| s[0] <= 0.6) else {
            self.l.rollback(mark);
            return None;
        };
        let [cw, _, cd] = chair.size_m;
        let square = (tw - td).abs() < 0.25 && tw < 1.3;
        let per_side = if square { 1 } else { (((tw + 0.05) / (cw + 0.15)).floor() as usize).clamp(1, 3) };
        // (local x, local z, yaw relative to the table)
        let mut slots = Vec::new();
        for i in 0..per_side {
            let x = (i as f32 + 0.5) * tw / per_side as f32 - tw / 2.0;
            let g = self.uniform(0.03, 0.12);
            slots.push((x, td / 2.0 + cd / 2.0 + g, 180.0));
            let g = self.uniform(0.03, 0.12);
            slots.push((x, -(td / 2.0 + cd / 2.0 + g), 0.0));
        }
        for end in [1.0f32, -1.0] {
            if square || (tw >= 1.5 && self.chance(0.5)) {
                let g = self.uniform(0.03, 0.12);
                slots.push((end * (tw / 2.0 + cd / 2.0 + g), 0.0, -90.0 * end));
            }
        }
        let mut placed = 0;
        for (x, z, rel) in slots {
            if !self.chance(0.92) {
                continue;
            }
            let p = t.local_to_world_xz([x, z]);
            let o = blank(chair_cat, chair, [p[0], chair.size_m[1] / 2.0, p[1]], t.yaw + rel);
            if self.l.try_add(o, &[table_id.as_str()], vec![]).is_some() {
                placed += 1;
            }
        }
        if placed < 2 {
            self.l.rollback(mark);
            return None;
        }
        Some(table_id)
    }

    fn lamps_over_table(&mut self, table_id: &str) {
        let t = self.l.get(table_id);
        let min_bottom = t.top() + 0.55;
        if self.chance(0.8) {
            if t.size[0] > 1.7 && self.chance(0.35) {
                for x in [-t.size[0] / 4.0, t.size[0] / 4.0] {
                    let p = t.local_to_world_xz([x, 0.0]);
                    self.hang_lamp(PendantLamp, p, 0.05, min_bottom);
                }
            } else {
                self.hang_lamp(PendantLamp, [t.position[0], t.position[2]], 0.05, min_bottom);
            }
        } else if self.chance(0.5) {
            self.hang_lamp(CeilingLamp, [t.position[0], t.position[2]], 0.1, min_bottom);
        }
    }
}
