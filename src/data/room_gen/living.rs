//! Living rooms (some L-shaped): the sofa group (sofa, tv stand across, coffee table,
//! armchairs, side tables, a lamp), storage on the walls, sometimes a dining corner.

use super::generator::{Gen, Region};
use super::layout::{Zone, ZoneRule, blank, cm, front_zone, yaw_facing};
use super::{HEADROOM, MIN_OBJECTS};
use crate::scene::collision::signed_area;
use crate::scene::{Category, Object, Room, RoomType};
use Category::*;

impl Gen<'_> {
    pub(super) fn living_room(&mut self) -> bool {
        let (w, d, h) = (cm(self.uniform(4.0, 8.0)), cm(self.uniform(3.8, 7.0)), cm(self.uniform(2.7, 3.2)));
        let mut room = Room::rectangle(RoomType::LivingRoom, w, h, d);
        let (hx, hz) = (w / 2.0, d / 2.0);
        let mut region = Region { x0: -hx, x1: hx, z0: -hz, z1: hz };
        // The sofa and tv face each other across `along_x` (true: the x axis).
        let mut along_x = if self.chance(0.7) { w <= d } else { w > d };
        let mut other_part = None;
        if w >= 5.0 && d >= 4.5 && self.chance(0.3) {
            // An L: the rectangle with one corner cut away (notch at +x, +z, then mirrored).
            let (cw, cd) = (cm(self.uniform(1.2, 0.45 * w)), cm(self.uniform(1.2, 0.45 * d)));
            let (mx, mz) = (self.sign(), self.sign());
            let canonical = [[-hx, -hz], [hx, -hz], [hx, hz - cd], [hx - cw, hz - cd], [hx - cw, hz], [-hx, hz]];
            let mut poly: Vec<[f32; 2]> = canonical.iter().map(|p| [p[0] * mx, p[1] * mz]).collect();
            if signed_area(&poly) < 0.0 {
                poly.reverse();
            }
            room.floor = Some(poly);
            // The larger arm holds the sofa group; the axis runs parallel to the open side.
            let strip_back = Region { x0: -hx, x1: hx, z0: -hz, z1: hz - cd };
            let strip_left = Region { x0: -hx, x1: hx - cw, z0: -hz, z1: hz };
            let (main, rest, axis_x) = if w * (d - cd) >= (w - cw) * d {
                (strip_back, Region { x0: -hx, x1: hx - cw, z0: hz - cd, z1: hz }, true)
            } else {
                (strip_left, Region { x0: hx - cw, x1: hx, z0: -hz, z1: hz - cd }, false)
            };
            let mirror = |r: Region| {
                let (a, b) = (r.x0 * mx, r.x1 * mx);
                let (c, e) = (r.z0 * mz, r.z1 * mz);
                Region { x0: a.min(b), x1: a.max(b), z0: c.min(e), z1: c.max(e) }
            };
            region = mirror(main);
            other_part = Some(mirror(rest));
            along_x = axis_x;
        }
        self.new_room(room);
        if !self.sofa_group(region, along_x) {
            return false;
        }
        let storage = self.choose(&[(1usize, 0.25), (2, 0.35), (3, 0.25), (4, 0.15)]);
        for _ in 0..storage {
            let c = self.choose(&[
                (Cabinet, 0.3),
                (Bookshelf, 0.2),
                (Shelf, 0.15),
                (ConsoleTable, 0.15),
                (WineCabinet, 0.1),
                (Wardrobe, 0.05),
                (TvStand, 0.05),
            ]);
            self.on_wall(c, 20, 0.4);
        }
        let area = w * d;
        if self.chance(if other_part.is_some() { 0.6 } else if area >= 24.0 { 0.35 } else { 0.1 }) {
            match other_part {
                Some(r) => self.dining_zone(r, 15, 0.1),
                None => self.dining_zone(Region { x0: -hx, x1: hx, z0: -hz, z1: hz }, 25, 0.35),
            };
        }
        if self.chance(0.12) && let Some(desk) = self.on_wall(Desk, 20, 0.6) {
            let seat = self.choose(&[(DiningChair, 0.4), (ChineseChair, 0.3), (LoungeChair, 0.3)]);
            self.seat_at(&desk, seat);
        }
        if self.chance(0.25) {
            let c = self.choose(&[(LoungeChair, 0.4), (Armchair, 0.3), (LazySofa, 0.15), (ChaiseLongueSofa, 0.15)]);
            self.on_wall(c, 15, 0.3);
        }
        if self.chance(0.35) {
            let c = self.choose(&[(CeilingLamp, 0.5), (PendantLamp, 0.5)]);
            let at = other_part.map_or(self.room_centre(), |r| [(r.x0 + r.x1) / 2.0, (r.z0 + r.z1) / 2.0]);
            self.hang_lamp(c, at, 0.8, HEADROOM);
        }
        if self.chance(0.1) {
            self.on_wall(Stool, 10, 0.0);
        }
        self.l.scene.objects.len() >= MIN_OBJECTS
    }

    /// The sofa against one side of `r`, facing a tv stand on the other side across the axis,
    /// a coffee table between, armchairs beside it, side tables at the sofa's ends, a lamp above.
    fn sofa_group(&mut self, r: Region, along_x: bool) -> bool {
        let sign = self.sign();
        let fr = GroupFrame::new(r, along_x, sign, self.l.height());
        let Some(sofa) = self.place_sofa(&fr) else { return false };
        self.keep_view_clear(&fr, &sofa);
        if self.chance(0.85) {
            self.tv_across(&fr, sofa.v0);
        }
        let (cu, cw) = self.coffee_table(&fr, &sofa).unwrap_or((sofa.front() + 0.8, 0.8));
        self.armchairs(&fr, &sofa, cu, cw);
        self.side_tables(&fr, &sofa);
        // A lamp over the group.
        if self.chance(0.8) {
            let c = self.choose(&[(PendantLamp, 0.5), (CeilingLamp, 0.5)]);
            self.hang_lamp(c, fr.at(cu, sofa.v0), 0.25, HEADROOM);
        }
        true
    }

    /// The sofa, a smaller kind when the room is too small for the one drawn; `None` when not
    /// even a loveseat fits (the room is drawn again).
    fn place_sofa(&mut self, fr: &GroupFrame) -> Option<SofaSpot> {
        let (extent, lateral, h) = (fr.extent, fr.lateral, fr.h);
        let mut cat = self.choose(&[(MultiSeatSofa, 0.55), (LShapedSofa, 0.25), (LoveseatSofa, 0.2)]);
        for _ in 0..20 {
            let Some(item) = self.pick(cat, |s| s[0] <= lateral - 0.6 && s[2] <= extent * 0.4) else {
                // Too small a room for this kind of sofa: a smaller kind.
                cat = match cat {
                    LShapedSofa => MultiSeatSofa,
                    MultiSeatSofa => LoveseatSofa,
                    _ => return None,
                };
                continue;
            };
            let [sw, _, sd] = item.size_m;
            let space = extent - sd;
            let gap = if space > 4.2 {
                space - self.uniform(3.0, 3.6) - 0.45
            } else if space > 3.6 && self.chance(0.3) {
                self.uniform(0.15, 0.45)
            } else {
                self.uniform(0.005, 0.06)
            };
            let v = self.uniform(-0.15, 0.15) * (lateral - sw).max(0.0);
            let p = fr.at(gap + sd / 2.0, v);
            let o = blank(cat, item, [p[0], item.size_m[1] / 2.0, p[1]], fr.yaw_f);
            let zone = front_zone(&o, 0.45, h);
            if let Some(id) = self.l.try_add(o, &[], vec![(zone, ZoneRule::Inside)]) {
                let s = self.l.get(&id);
                let (sw, sd) = (s.size[0], s.size[2]);
                return Some(SofaSpot { id, cat, gap, v0: v, sw, sd });
            }
        }
        None
    }

    /// Keeps the view from the sofa to the opposite wall (the tv) free of other furniture.
    fn keep_view_clear(&mut self, fr: &GroupFrame, sofa: &SofaSpot) {
        let h = fr.h;
        let sofa_front = sofa.front();
        let corridor = fr.extent - sofa_front;
        if corridor > 0.05 {
            let p = fr.at(sofa_front + corridor / 2.0, sofa.v0);
            let rect = Object {
                id: String::new(),
                category: sofa.cat,
                description: String::new(),
                asset: None,
                position: [p[0], h / 2.0, p[1]],
                size: [sofa.sw, h, corridor],
                yaw: fr.yaw_f,
            };
            self.l.zones.push(Zone { rect, owner: sofa.id.clone() });
        }
    }

    /// A tv stand against the opposite side, facing the sofa.
    fn tv_across(&mut self, fr: &GroupFrame, v0: f32) {
        for _ in 0..8 {
            let Some(item) = self.pick(TvStand, |s| s[0] <= fr.lateral - 0.2) else { break };
            let u = fr.extent - item.size_m[2] / 2.0 - self.uniform(0.005, 0.03);
            let p = fr.at(u, v0 + self.uniform(-0.1, 0.1));
            let o = blank(TvStand, item, [p[0], item.size_m[1] / 2.0, p[1]], fr.yaw_b);
            let zone = front_zone(&o, 0.5, fr.h);
            if self.l.try_add(o, &[], vec![(zone, ZoneRule::Inside)]).is_some() {
                break;
            }
        }
    }

    /// A coffee table between sofa and tv (85 %); its place along the axis and its width, which
    /// the armchairs and the lamp go by.
    fn coffee_table(&mut self, fr: &GroupFrame, sofa: &SofaSpot) -> Option<(f32, f32)> {
        if !self.chance(0.85) {
            return None;
        }
        for _ in 0..6 {
            let Some(item) = self.pick(CoffeeTable, |s| s[0] <= (sofa.sw * 0.9).min(1.4)) else { break };
            let u = sofa.front() + self.uniform(0.35, 0.55) + item.size_m[2] / 2.0;
            let p = fr.at(u, sofa.v0);
            let o = blank(CoffeeTable, item, [p[0], item.size_m[1] / 2.0, p[1]], fr.yaw_f);
            if self.l.try_add(o, &[sofa.id.as_str()], vec![]).is_some() {
                return Some((u, item.size_m[0]));
            }
        }
        None
    }

    /// Zero to two armchairs beside the coffee table at `cu` (width `cw`), facing it.
    fn armchairs(&mut self, fr: &GroupFrame, sofa: &SofaSpot, cu: f32, cw: f32) {
        let n_arm = self.choose(&[(0usize, 0.3), (1, 0.35), (2, 0.35)]);
        if n_arm == 0 {
            return;
        }
        let ac = self.choose(&[(Armchair, 0.7), (LoungeChair, 0.3)]);
        let Some(item) = self.pick(ac, |_| true) else { return };
        let first = self.sign();
        let sides: &[f32] = if n_arm == 2 { &[1.0, -1.0] } else { &[1.0] };
        for &sd_ in sides {
            let side = first * sd_;
            for _ in 0..3 {
                let v = sofa.v0 + side * (cw / 2.0 + self.uniform(0.25, 0.5) + item.size_m[2] / 2.0);
                let p = fr.at(cu + self.uniform(-0.1, 0.1), v);
                let yaw = if side > 0.0 { fr.yaw_ml } else { fr.yaw_l };
                let o = blank(ac, item, [p[0], item.size_m[1] / 2.0, p[1]], yaw);
                if self.l.try_add(o, &[sofa.id.as_str()], vec![]).is_some() {
                    break;
                }
            }
        }
    }

    /// Side tables at the sofa's ends (40 % each).
    fn side_tables(&mut self, fr: &GroupFrame, sofa: &SofaSpot) {
        for end in [1.0f32, -1.0] {
            if self.chance(0.4) {
                let c = self.choose(&[(CornerSideTable, 0.6), (RoundEndTable, 0.4)]);
                let Some(item) = self.pick(c, |_| true) else { continue };
                let v = sofa.v0 + end * (sofa.sw / 2.0 + item.size_m[0] / 2.0 + self.uniform(0.03, 0.1));
                let p = fr.at(sofa.gap + item.size_m[2] / 2.0 + self.uniform(0.0, 0.05), v);
                let o = blank(c, item, [p[0], item.size_m[1] / 2.0, p[1]], fr.yaw_f);
                self.l.try_add(o, &[sofa.id.as_str()], vec![]);
            }
        }
    }
}

/// The sofa group's own frame, so every piece is placed by `(u, v)`: `u` from the sofa's side
/// across the axis toward the tv, `v` along the sofa.
struct GroupFrame {
    extent: f32,
    lateral: f32,
    base: [f32; 2],
    f: [f32; 2],
    l: [f32; 2],
    h: f32,
    yaw_f: f32,
    yaw_b: f32,
    yaw_l: f32,
    yaw_ml: f32,
}

impl GroupFrame {
    fn new(r: Region, along_x: bool, sign: f32, h: f32) -> GroupFrame {
        let (extent, lateral) = if along_x { (r.x1 - r.x0, r.z1 - r.z0) } else { (r.z1 - r.z0, r.x1 - r.x0) };
        let f = if along_x { [sign, 0.0] } else { [0.0, sign] };
        let l = if along_x { [0.0, 1.0] } else { [1.0, 0.0] };
        let base = if along_x {
            [if sign > 0.0 { r.x0 } else { r.x1 }, (r.z0 + r.z1) / 2.0]
        } else {
            [(r.x0 + r.x1) / 2.0, if sign > 0.0 { r.z0 } else { r.z1 }]
        };
        let (yaw_f, yaw_b) = (yaw_facing(f), yaw_facing([-f[0], -f[1]]));
        let (yaw_l, yaw_ml) = (yaw_facing(l), yaw_facing([-l[0], -l[1]]));
        GroupFrame { extent, lateral, base, f, l, h, yaw_f, yaw_b, yaw_l, yaw_ml }
    }

    /// The floor point `(x, z)` of frame coordinates `(u, v)`.
    fn at(&self, u: f32, v: f32) -> [f32; 2] {
        let (base, f, l) = (self.base, self.f, self.l);
        [base[0] + f[0] * u + l[0] * v, base[1] + f[1] * u + l[1] * v]
    }
}

/// The sofa as placed: its id and kind, its gap off the side, its offset along it, its width
/// and depth.
struct SofaSpot {
    id: String,
    cat: Category,
    gap: f32,
    v0: f32,
    sw: f32,
    sd: f32,
}

impl SofaSpot {
    /// How far the sofa's front stands from its side of the region.
    fn front(&self) -> f32 {
        self.gap + self.sd
    }
}
