//! Bedrooms: the bed against a wall with nightstands beside it, wardrobes and storage, a tv
//! facing the bed, desks and dressing tables with their seats, lamps over the bed or the centre.

use super::super::furniture::FurnitureItem;
use super::generator::Gen;
use super::layout::{Wall, ZoneRule, blank, cm, front_zone, zone_around};
use super::{HEADROOM, MIN_OBJECTS};
use crate::scene::{Category, Room, RoomType};
use Category::*;

/// Where a bed stands: its id, its wall and its place along the wall.
struct Bed {
    id: String,
    wall: Wall,
    t: f32,
}

impl Gen<'_> {
    pub(super) fn bedroom(&mut self) -> bool {
        let (w, d, h) = (cm(self.uniform(3.0, 5.5)), cm(self.uniform(3.0, 5.0)), cm(self.uniform(2.6, 3.0)));
        self.new_room(Room::rectangle(RoomType::Bedroom, w, h, d));
        let bed_cat = self.choose(&[(DoubleBed, 0.862), (SingleBed, 0.1), (KidsBed, 0.038)]);
        let Some(bed) = self.place_bed(bed_cat) else { return false };
        let double = bed_cat == DoubleBed;

        let n_ns = if double {
            self.choose(&[(0usize, 0.09), (1, 0.28), (2, 0.63)])
        } else {
            self.choose(&[(0usize, 0.2), (1, 0.45), (2, 0.35)])
        };
        self.nightstands(&bed, n_ns);

        let n_wardrobes = self.choose(&[(0usize, 0.25), (1, 0.68), (2, 0.07)]);
        for _ in 0..n_wardrobes {
            self.on_wall(Wardrobe, 30, 0.6);
        }

        self.bedroom_lamps(&bed);

        if self.chance(0.28) {
            self.tv_facing_bed(&bed);
        }
        if self.chance(0.095)
            && let Some(desk) = self.on_wall(Desk, 24, 0.6)
            && self.chance(0.85)
        {
            self.seat_at(&desk, Chair);
        }
        if self.chance(0.11)
            && let Some(dt) = self.on_wall(DressingTable, 24, 0.55)
            && let Some(seat) = self.choose(&[(Some(DressingChair), 0.38), (Some(Stool), 0.3), (None, 0.32)])
        {
            self.seat_at(&dt, seat);
        }
        for (c, p, zone) in [
            (Cabinet, 0.12, 0.35),
            (Bookshelf, 0.038, 0.35),
            (Shelf, 0.043, 0.3),
            (ChildrenCabinet, if double { 0.008 } else { 0.2 }, 0.35),
        ] {
            if self.chance(p) {
                self.on_wall(c, 20, zone);
            }
        }
        if self.chance(0.015)
            && let Some(sofa) = self.on_wall(Sofa, 20, 0.45)
            && self.chance(0.4)
        {
            self.in_front_of(&sofa, CoffeeTable, (0.3, 0.45));
        }
        if self.chance(0.02)
            && let Some(ac) = self.on_wall(Armchair, 20, 0.3)
            && self.chance(0.15)
        {
            self.in_front_of(&ac, CoffeeTable, (0.25, 0.4));
        }
        if self.chance(0.11) {
            let beside = self.chance(0.5) && self.beside_bed(&bed, Table);
            if !beside {
                self.on_wall(Table, 20, 0.0);
            }
        }
        if self.chance(0.07) {
            self.on_wall(Chair, 20, 0.0);
        }
        if self.chance(0.05) {
            self.foot_of_bed(&bed, Stool);
        }
        if self.chance(0.003) {
            self.on_wall(CoffeeTable, 10, 0.0);
        }
        self.l.scene.objects.len() >= MIN_OBJECTS
    }

    fn place_bed(&mut self, c: Category) -> Option<Bed> {
        let size = self.l.scene.room.size;
        let h = self.l.height();
        for _ in 0..40 {
            let facing = self.choose(&[([0.0, 1.0], 0.6), ([1.0, 0.0], 0.15), ([-1.0, 0.0], 0.15), ([0.0, -1.0], 0.1)]);
            let wall = self.wall_facing(facing)?;
            let across = if facing[0] != 0.0 { size[0] } else { size[2] };
            let Some(item) = self.pick(c, |s| s[0] <= wall.len - 0.1 && s[2] <= across - 0.6) else { continue };
            let bw = item.size_m[0];
            let t = if c != DoubleBed && self.chance(0.5) {
                // In a corner, the long side against the side wall.
                if self.chance(0.5) { bw / 2.0 + 0.01 } else { wall.len - bw / 2.0 - 0.01 }
            } else {
                let slack = ((wall.len - bw) / 2.0 - 0.45).clamp(0.0, 0.3);
                wall.len / 2.0 + self.uniform(-slack, slack)
            };
            let gap = self.uniform(0.005, 0.03);
            let o = blank(c, item, wall.against(t, item.size_m, gap), wall.yaw);
            let side = if c == DoubleBed { 0.45 } else { 0.35 };
            let zone = zone_around(&o, side, side, 0.0, 0.55, h);
            if let Some(id) = self.l.try_add(o, &[], vec![(zone, ZoneRule::Free)]) {
                return Some(Bed { id, wall, t });
            }
        }
        None
    }

    /// The slot beside the bed on `side` (±1 along its wall) for a piece of `item`.
    fn bed_side(&mut self, bed: &Bed, side: f32, c: Category, item: &FurnitureItem) -> Option<String> {
        let bw = self.l.get(&bed.id).size[0];
        let t = bed.t + side * (bw / 2.0 + item.size_m[0] / 2.0 + self.uniform(0.02, 0.08));
        let gap = self.uniform(0.005, 0.04);
        let o = blank(c, item, bed.wall.against(t, item.size_m, gap), bed.wall.yaw);
        self.l.try_add(o, &[bed.id.as_str()], vec![])
    }

    fn nightstands(&mut self, bed: &Bed, n: usize) {
        if n == 0 {
            return;
        }
        let bed_h = self.l.get(&bed.id).size[1];
        let Some(mut item) = self.pick(Nightstand, |s| s[1] <= bed_h.max(0.5) + 0.25) else { return };
        let first = self.sign();
        let sides: &[f32] = if n >= 2 { &[1.0, -1.0] } else { &[1.0] };
        let mut placed = 0;
        for &s in sides {
            for attempt in 0..4 {
                if attempt > 0 {
                    // A matching pair when possible; a smaller piece when the first one does not fit.
                    match self.pick(Nightstand, |s| s[1] <= bed_h.max(0.5) + 0.25) {
                        Some(i) => item = i,
                        None => break,
                    }
                }
                if self.bed_side(bed, first * s, Nightstand, item).is_some() {
                    placed += 1;
                    break;
                }
            }
        }
        if n == 1 && placed == 0 {
            self.bed_side(bed, -first, Nightstand, item);
        }
    }

    fn beside_bed(&mut self, bed: &Bed, c: Category) -> bool {
        let s = self.sign();
        for side in [s, -s] {
            for _ in 0..3 {
                let Some(item) = self.pick(c, |s| s[1] <= 0.8 && s[0] <= 0.7) else { return false };
                if self.bed_side(bed, side, c, item).is_some() {
                    return true;
                }
            }
        }
        false
    }

    fn foot_of_bed(&mut self, bed: &Bed, c: Category) -> Option<String> {
        let b = self.l.get(&bed.id);
        for _ in 0..4 {
            let item = self.pick(c, |s| s[0] <= b.size[0])?;
            let p = b.local_to_world_xz([0.0, b.size[2] / 2.0 + item.size_m[2] / 2.0 + self.uniform(0.03, 0.1)]);
            let o = blank(c, item, [p[0], item.size_m[1] / 2.0, p[1]], b.yaw);
            if let Some(id) = self.l.try_add(o, &[bed.id.as_str()], vec![]) {
                return Some(id);
            }
        }
        None
    }

    /// A piece `gap` metres in front of `owner` (a coffee table before a sofa), facing the same way.
    fn in_front_of(&mut self, owner: &str, c: Category, gap: (f32, f32)) -> Option<String> {
        let b = self.l.get(owner);
        for _ in 0..4 {
            let item = self.pick(c, |s| s[0] <= b.size[0].max(0.8))?;
            let p = b.local_to_world_xz([0.0, b.size[2] / 2.0 + item.size_m[2] / 2.0 + self.uniform(gap.0, gap.1)]);
            let o = blank(c, item, [p[0], item.size_m[1] / 2.0, p[1]], b.yaw);
            if let Some(id) = self.l.try_add(o, &[owner], vec![]) {
                return Some(id);
            }
        }
        None
    }

    fn bedroom_lamps(&mut self, bed: &Bed) {
        let b = self.l.get(&bed.id);
        let over_bed = b.local_to_world_xz([0.0, self.uniform(0.0, 0.3)]);
        let centre = self.room_centre();
        let plan = self.choose(&[((1, 0), 0.55), ((0, 1), 0.29), ((1, 1), 0.04), ((0, 0), 0.12)]);
        if plan.0 == 1 {
            let at = if self.chance(0.55) { over_bed } else { centre };
            self.hang_lamp(PendantLamp, at, 0.15, HEADROOM);
        }
        if plan.1 == 1 {
            self.hang_lamp(CeilingLamp, centre, if plan.0 == 1 { 0.8 } else { 0.2 }, HEADROOM);
        }
        if self.chance(0.03) {
            self.hang_lamp(PendantLamp, centre, 1.2, HEADROOM);
        }
    }

    fn tv_facing_bed(&mut self, bed: &Bed) -> Option<String> {
        let b = self.l.get(&bed.id);
        let wall = self.wall_facing([-bed.wall.inward[0], -bed.wall.inward[1]])?;
        let t0 = wall.project([b.position[0], b.position[2]]);
        for k in 0..14 {
            let item = self.pick(TvStand, |s| s[0] <= wall.len - 0.1)?;
            let w = item.size_m[0];
            // Aligned with the bed first, then anywhere along the wall it faces.
            let j = if k < 6 { 0.15 } else { 0.8 };
            let t = (t0 + self.uniform(-j, j)).clamp(w / 2.0 + 0.01, wall.len - w / 2.0 - 0.01);
            let gap = self.uniform(0.005, 0.03);
            let o = blank(TvStand, item, wall.against(t, item.size_m, gap), wall.yaw);
            let zone = front_zone(&o, 0.5, self.l.height());
            if let Some(id) = self.l.try_add(o, &[], vec![(zone, ZoneRule::Inside)]) {
                return Some(id);
            }
        }
        None
    }

}
