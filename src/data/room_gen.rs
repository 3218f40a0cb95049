//! A seeded procedural generator of believable rooms: bedrooms, living rooms and dining rooms
//! furnished with real pieces (captions and sizes from [`FurnitureDb`]).
//!
//! The layouts follow what a designer expects: a bed with its headboard against a wall (usually
//! the back wall) and nightstands beside it, wardrobes and storage against walls facing into the
//! room with walking space in front, a tv stand facing the bed or sofa, desks and dressing tables
//! with their seats, dining chairs around the table facing it, and lamps hung from the ceiling
//! over the bed, the coffee table, the dining table or the room centre. The bedroom class mix
//! follows the 3D-FRONT counts of `room_statistics.json`.
//!
//! Hard guarantees of every emitted room, checked by [`check_room`] before it is returned (a room
//! that cannot be completed is resampled): no two objects collide, every object is inside the
//! room, floor pieces stand on the floor and lamps touch the ceiling, ids are `{category}-{n}`,
//! categories are allowed for the room type, and the object count is within 3..=max.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::furniture::{FurnitureDb, FurnitureItem};
use super::{DataError, wrap_degrees};
use crate::scene::collision::{collides, collisions, footprints_overlap, inside_room, out_of_room, signed_area};
use crate::scene::{Category, Object, Room, RoomType, Scene};
use Category::*;

/// Fewest objects in a generated room (the 3D-FRONT room filters).
pub const MIN_OBJECTS: usize = 3;
/// Bedrooms: floor plan at most 6 × 6 m, height under 4 m.
pub const BEDROOM_MAX_FLOOR: f32 = 6.0;
pub const MAX_HEIGHT: f32 = 4.0;
/// Living and dining rooms: floor plan at most 12 × 12 m.
pub const LIVING_MAX_FLOOR: f32 = 12.0;
/// Lamps must hang at least this high over the floor where people walk.
const HEADROOM: f32 = 1.9;
/// Attempts at one room before giving up (a bug: every type completes within a few).
const MAX_ROOM_ATTEMPTS: usize = 500;

/// Plausible sizes of a category in a room type: `(min, max)` for width, height and depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeWindow {
    pub width: (f32, f32),
    pub height: (f32, f32),
    pub depth: (f32, f32),
}

impl SizeWindow {
    pub fn fits(&self, s: [f32; 3]) -> bool {
        let within = |x: f32, (lo, hi): (f32, f32)| x >= lo && x <= hi;
        within(s[0], self.width) && within(s[1], self.height) && within(s[2], self.depth)
    }
}

/// The sizes the generator and the replace edits accept for `c` (metres, `[w, h, d]`); the
/// database holds a few outliers (a 3.4 m bed, a 5.5 m desk) no designer would pick.
pub fn size_window(_room: RoomType, c: Category) -> SizeWindow {
    let w = |width, height, depth| SizeWindow { width, height, depth };
    match c {
        DoubleBed => w((1.4, 2.3), (0.3, 1.6), (1.9, 2.5)),
        SingleBed => w((0.9, 1.6), (0.3, 1.5), (1.8, 2.3)),
        KidsBed => w((0.8, 1.8), (0.3, 2.0), (1.5, 2.3)),
        Nightstand => w((0.3, 0.7), (0.3, 0.8), (0.25, 0.6)),
        Wardrobe => w((0.8, 2.6), (1.6, 2.45), (0.45, 0.75)),
        TvStand => w((0.9, 2.4), (0.25, 0.8), (0.25, 0.6)),
        Desk => w((0.8, 1.8), (0.6, 0.95), (0.4, 0.9)),
        Chair => w((0.35, 0.7), (0.6, 1.2), (0.35, 0.75)),
        DressingTable => w((0.6, 1.5), (0.6, 1.9), (0.3, 0.65)),
        DressingChair => w((0.35, 0.6), (0.4, 1.1), (0.35, 0.65)),
        Stool => w((0.25, 1.3), (0.3, 0.9), (0.25, 0.7)),
        Cabinet => w((0.4, 2.0), (0.4, 2.3), (0.25, 0.65)),
        Table => w((0.35, 1.2), (0.35, 0.9), (0.3, 1.0)),
        Shelf => w((0.4, 2.0), (0.4, 2.4), (0.15, 0.5)),
        Bookshelf => w((0.4, 2.0), (0.8, 2.4), (0.2, 0.5)),
        ChildrenCabinet => w((0.4, 1.6), (0.4, 2.2), (0.25, 0.65)),
        Armchair => w((0.5, 1.1), (0.6, 1.2), (0.5, 1.1)),
        Sofa => w((1.2, 2.4), (0.6, 1.1), (0.6, 1.1)),
        CoffeeTable => w((0.4, 1.4), (0.2, 0.55), (0.3, 1.0)),
        PendantLamp => w((0.1, 1.0), (0.1, 1.2), (0.1, 1.0)),
        CeilingLamp => w((0.2, 1.2), (0.04, 0.8), (0.2, 1.2)),
        MultiSeatSofa => w((1.7, 3.2), (0.6, 1.1), (0.75, 1.2)),
        LShapedSofa => w((2.0, 3.6), (0.6, 1.05), (1.3, 2.4)),
        LoveseatSofa => w((1.2, 2.2), (0.6, 1.1), (0.65, 1.1)),
        ChaiseLongueSofa => w((1.5, 2.2), (0.6, 1.0), (0.7, 1.2)),
        LazySofa => w((0.6, 1.2), (0.25, 1.0), (0.6, 1.2)),
        LoungeChair => w((0.45, 1.0), (0.6, 1.2), (0.5, 1.1)),
        ChineseChair | DiningChair => w((0.35, 0.65), (0.6, 1.15), (0.35, 0.7)),
        DiningTable => w((0.75, 2.4), (0.6, 0.85), (0.7, 1.3)),
        ConsoleTable => w((0.6, 1.8), (0.5, 1.1), (0.25, 0.55)),
        CornerSideTable | RoundEndTable => w((0.25, 0.75), (0.3, 0.8), (0.25, 0.75)),
        WineCabinet => w((0.5, 2.2), (0.8, 2.4), (0.25, 0.6)),
    }
}

/// The per-scene random stream: scene `index` of a dataset with `seed`, independent of the others.
pub fn scene_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    rng
}

/// One room of `room_type`, resampled until it meets every guarantee.
pub fn generate_room(room_type: RoomType, db: &FurnitureDb, rng: &mut ChaCha8Rng) -> Result<Scene, DataError> {
    for _ in 0..MAX_ROOM_ATTEMPTS {
        let mut g = Gen { db, rng: &mut *rng, l: Layout::new(Room::rectangle(room_type, 4.0, 2.8, 4.0)) };
        let ok = match room_type {
            RoomType::Bedroom => g.bedroom(),
            RoomType::LivingRoom => g.living_room(),
            RoomType::DiningRoom => g.dining_room(),
        };
        if ok && check_room(&g.l.scene).is_ok() {
            if let Some(scene) = with_openings(g.l.scene, rng) {
                return Ok(scene);
            }
        }
    }
    Err(DataError::Other(format!("could not complete a {room_type} in {MAX_ROOM_ATTEMPTS} attempts")))
}

/// Real opening sizes (m): doors 0.8–0.9 wide and 2.0–2.1 high; windows 0.6–2.4 wide with
/// sills at 0.4–1.0 m.
pub const DOOR_WIDTH: (f32, f32) = (0.8, 0.9);
pub const DOOR_HEIGHT: (f32, f32) = (2.0, 2.1);
pub const WINDOW_WIDTH: (f32, f32) = (0.6, 2.4);
pub const WINDOW_SILL: (f32, f32) = (0.4, 1.0);

/// The furnished room with 1–2 doors (30 % have a second) where their zones are free and every
/// piece stays reachable, and 0–3 windows (weights 15, 45, 30, 10 %) that no tall piece covers,
/// at real sizes (`crate::layout::fit` finds the spots); `None` when no first door keeps the
/// room usable (the room is drawn again). A second door or a window with no spot is left out.
fn with_openings(mut scene: Scene, rng: &mut ChaCha8Rng) -> Option<Scene> {
    let cm = |v: f32| (v * 100.0).round() / 100.0;
    let doors = 1 + usize::from(rng.random_bool(0.3));
    let windows = [0.15, 0.45, 0.30, 0.10];
    let roll: f64 = rng.random();
    let windows = windows.iter().scan(0.0, |acc, p| { *acc += p; Some(*acc) }).position(|c| roll < c).unwrap_or(3);
    for k in 1..=doors {
        let width = cm(rng.random_range(DOOR_WIDTH.0..=DOOR_WIDTH.1));
        let height = cm(rng.random_range(DOOR_HEIGHT.0..=DOOR_HEIGHT.1)).min(scene.room.height());
        match crate::layout::fit::best_door(&scene, &format!("door-{k}"), width) {
            Some(mut d) => {
                d.height = height;
                scene.room.openings.push(d);
            }
            None if k == 1 => return None,
            None => {}
        }
    }
    for k in 1..=windows {
        let width = cm(rng.random_range(WINDOW_WIDTH.0..=WINDOW_WIDTH.1));
        let sill = cm(rng.random_range(WINDOW_SILL.0..=WINDOW_SILL.1));
        let height = cm(rng.random_range(1.0..=1.6_f32));
        if let Some(w) = crate::layout::fit::best_window(&scene, &format!("window-{k}"), width, height, sill) {
            scene.room.openings.push(w);
        }
    }
    Some(scene)
}

/// `n` rooms; room `i` comes from [`scene_rng`]`(seed, i)`, so any prefix is reproducible alone.
pub fn generate_rooms(room_type: RoomType, n: usize, seed: u64) -> Result<Vec<Scene>, DataError> {
    let db = FurnitureDb::embedded()?;
    (0..n).map(|i| generate_room(room_type, db, &mut scene_rng(seed, i))).collect()
}

/// Checks every guarantee of a generated room; the first failure, in words.
pub fn check_room(scene: &Scene) -> Result<(), String> {
    crate::scene::io::validate(scene).map_err(|e| e.to_string())?;
    let room = &scene.room;
    let rt = room.room_type;
    let n = scene.objects.len();
    if !(MIN_OBJECTS..=rt.max_objects()).contains(&n) {
        return Err(format!("{n} objects, outside {MIN_OBJECTS}..={}", rt.max_objects()));
    }
    if let Some(&(i, j)) = collisions(scene).first() {
        return Err(format!("{} collides with {}", scene.objects[i].id, scene.objects[j].id));
    }
    if let Some(&i) = out_of_room(scene).first() {
        return Err(format!("{} is outside the room", scene.objects[i].id));
    }
    let h = room.height();
    for o in &scene.objects {
        let numbered = o
            .id
            .strip_prefix(o.category.name())
            .and_then(|r| r.strip_prefix('-'))
            .is_some_and(|r| r.parse::<u32>().is_ok_and(|k| k >= 1));
        if !numbered {
            return Err(format!("id \"{}\" is not {{category}}-{{n}}", o.id));
        }
        if o.category.is_lamp() {
            if (o.top() - h).abs() > 1e-3 {
                return Err(format!("{} hangs with its top at {:.4}, not at the ceiling {h}", o.id, o.top()));
            }
        } else if o.bottom().abs() > 1e-3 {
            return Err(format!("{} does not stand on the floor (bottom {:.4})", o.id, o.bottom()));
        }
    }
    match rt {
        RoomType::Bedroom => {
            if room.size[0] > BEDROOM_MAX_FLOOR || room.size[2] > BEDROOM_MAX_FLOOR || h >= MAX_HEIGHT {
                return Err(format!("bedroom {:?} exceeds 6 × 6 m or 4 m height", room.size));
            }
            if !scene.objects.iter().any(|o| matches!(o.category, DoubleBed | SingleBed | KidsBed)) {
                return Err("a bedroom without a bed".into());
            }
        }
        RoomType::DiningRoom | RoomType::LivingRoom => {
            if room.size[0] > LIVING_MAX_FLOOR || room.size[2] > LIVING_MAX_FLOOR || h >= MAX_HEIGHT {
                return Err(format!("room {:?} exceeds 12 × 12 m or 4 m height", room.size));
            }
            if rt == RoomType::DiningRoom && (scene.count(DiningTable) == 0 || scene.count(DiningChair) + scene.count(ChineseChair) < 2) {
                return Err("a dining room without a dining table and chairs".into());
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers

fn cm(x: f32) -> f32 {
    (x * 100.0).round() / 100.0
}

/// The yaw that turns an object's front toward `v` (exact for the four axes).
fn yaw_facing(v: [f32; 2]) -> f32 {
    if v[0].abs() < 1e-6 {
        if v[1] > 0.0 { 0.0 } else { 180.0 }
    } else if v[1].abs() < 1e-6 {
        if v[0] > 0.0 { 90.0 } else { -90.0 }
    } else {
        wrap_degrees(v[0].atan2(v[1]).to_degrees())
    }
}

/// One straight wall of the floor polygon, walked counter-clockwise.
#[derive(Debug, Clone, Copy)]
struct Wall {
    a: [f32; 2],
    dir: [f32; 2],
    inward: [f32; 2],
    len: f32,
    yaw: f32,
}

impl Wall {
    fn point(&self, t: f32, off: f32) -> [f32; 2] {
        [self.a[0] + self.dir[0] * t + self.inward[0] * off, self.a[1] + self.dir[1] * t + self.inward[1] * off]
    }

    /// The centre of a piece of `size` standing `gap` off this wall at `t`, facing into the room.
    fn against(&self, t: f32, size: [f32; 3], gap: f32) -> [f32; 3] {
        let p = self.point(t, size[2] / 2.0 + gap);
        [p[0], size[1] / 2.0, p[1]]
    }

    fn project(&self, p: [f32; 2]) -> f32 {
        (p[0] - self.a[0]) * self.dir[0] + (p[1] - self.a[1]) * self.dir[1]
    }

    fn faces(&self, v: [f32; 2]) -> bool {
        (self.inward[0] - v[0]).abs() < 1e-4 && (self.inward[1] - v[1]).abs() < 1e-4
    }
}

fn walls_of(room: &Room) -> Vec<Wall> {
    let p = room.floor_polygon();
    let n = p.len();
    (0..n)
        .filter_map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if len < 1e-4 {
                return None;
            }
            let dir = [d[0] / len, d[1] / len];
            // Counter-clockwise on (x, z): the room lies to the left of each edge.
            let inward = [-dir[1], dir[0]];
            Some(Wall { a, dir, inward, len, yaw: yaw_facing(inward) })
        })
        .collect()
}

fn blank(category: Category, item: &FurnitureItem, position: [f32; 3], yaw: f32) -> Object {
    Object {
        id: String::new(),
        category,
        description: item.description.clone(),
        asset: None,
        position,
        size: item.size_m,
        yaw: wrap_degrees(yaw),
    }
}

/// A keep-clear rectangle around `o`, full room height: `left`/`right` along its local x,
/// `back`/`front` along its local z (the piece itself included).
fn zone_around(o: &Object, left: f32, right: f32, back: f32, front: f32, height: f32) -> Object {
    let c = o.local_to_world_xz([(right - left) / 2.0, (front - back) / 2.0]);
    Object {
        id: String::new(),
        category: o.category,
        description: String::new(),
        asset: None,
        position: [c[0], height / 2.0, c[1]],
        size: [o.size[0] + left + right, height, o.size[2] + back + front],
        yaw: o.yaw,
    }
}

/// The walking space in front of `o` (not including `o`).
fn front_zone(o: &Object, depth: f32, height: f32) -> Object {
    let c = o.local_to_world_xz([0.0, o.size[2] / 2.0 + depth / 2.0]);
    Object {
        id: String::new(),
        category: o.category,
        description: String::new(),
        asset: None,
        position: [c[0], height / 2.0, c[1]],
        size: [o.size[0], height, depth],
        yaw: o.yaw,
    }
}

// ---------------------------------------------------------------------------------------------
// The layout being built: objects, walls, keep-clear zones

struct Zone {
    rect: Object,
    owner: String,
}

struct Layout {
    scene: Scene,
    walls: Vec<Wall>,
    zones: Vec<Zone>,
}

/// Whether a new piece's zone must lie inside the room (walking space in front of a wall piece)
/// or only be kept free of other furniture (the sides of a bed in a corner).
#[derive(Clone, Copy, PartialEq)]
enum ZoneRule {
    Inside,
    Free,
}

impl Layout {
    fn new(room: Room) -> Layout {
        Layout { walls: walls_of(&room), scene: Scene::new(room), zones: Vec::new() }
    }

    fn height(&self) -> f32 {
        self.scene.room.height()
    }

    fn full(&self) -> bool {
        self.scene.objects.len() >= self.scene.room.room_type.max_objects()
    }

    fn get(&self, id: &str) -> Object {
        self.scene.get(id).expect("ids returned by add exist").clone()
    }

    /// Whether `o` may stand here: room not full, inside, no collision, and (for floor pieces)
    /// outside every keep-clear zone except those of `allowed` owners.
    fn fits(&self, o: &Object, allowed: &[&str]) -> bool {
        if self.full() || !inside_room(&self.scene.room, o) {
            return false;
        }
        if self.scene.objects.iter().any(|p| collides(o, p)) {
            return false;
        }
        o.category.is_lamp()
            || !self.zones.iter().any(|z| !allowed.contains(&z.owner.as_str()) && footprints_overlap(o, &z.rect))
    }

    fn zone_clear(&self, zone: &Object, rule: ZoneRule) -> bool {
        if rule == ZoneRule::Inside && !inside_room(&self.scene.room, zone) {
            return false;
        }
        !self.scene.objects.iter().any(|p| !p.category.is_lamp() && footprints_overlap(zone, p))
    }

    /// Adds `o` with its zones if it fits; returns its new id.
    fn try_add(&mut self, mut o: Object, allowed: &[&str], zones: Vec<(Object, ZoneRule)>) -> Option<String> {
        if !self.fits(&o, allowed) || !zones.iter().all(|(z, r)| self.zone_clear(z, *r)) {
            return None;
        }
        let id = self.scene.next_id(o.category);
        o.id = id.clone();
        self.scene.objects.push(o);
        for (rect, _) in zones {
            self.zones.push(Zone { rect, owner: id.clone() });
        }
        Some(id)
    }

    fn mark(&self) -> (usize, usize) {
        (self.scene.objects.len(), self.zones.len())
    }

    fn rollback(&mut self, m: (usize, usize)) {
        self.scene.objects.truncate(m.0);
        self.zones.truncate(m.1);
    }
}

// ---------------------------------------------------------------------------------------------
// The generator

struct Gen<'a> {
    db: &'a FurnitureDb,
    rng: &'a mut ChaCha8Rng,
    l: Layout,
}

/// Where a bed stands: its id, its wall and its place along the wall.
struct Bed {
    id: String,
    wall: Wall,
    t: f32,
}

/// A rectangle of floor `[x0, x1] × [z0, z1]`.
#[derive(Debug, Clone, Copy)]
struct Region {
    x0: f32,
    x1: f32,
    z0: f32,
    z1: f32,
}

impl<'a> Gen<'a> {
    fn chance(&mut self, p: f64) -> bool {
        self.rng.random_bool(p.clamp(0.0, 1.0))
    }

    fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        if hi <= lo { lo } else { self.rng.random_range(lo..hi) }
    }

    fn sign(&mut self) -> f32 {
        if self.rng.random_bool(0.5) { 1.0 } else { -1.0 }
    }

    /// Index drawn with the given weights.
    fn weighted(&mut self, weights: &[f32]) -> usize {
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

    fn choose<T: Copy>(&mut self, options: &[(T, f32)]) -> T {
        let w: Vec<f32> = options.iter().map(|o| o.1).collect();
        options[self.weighted(&w)].0
    }

    /// A real piece of `c` within its size window that also satisfies `extra`.
    fn pick(&mut self, c: Category, extra: impl Fn([f32; 3]) -> bool) -> Option<&'a FurnitureItem> {
        let win = size_window(self.l.scene.room.room_type, c);
        self.db.sample_where(c, self.rng, |i| win.fits(i.size_m) && extra(i.size_m))
    }

    fn new_room(&mut self, room: Room) {
        self.l = Layout::new(room);
    }

    fn wall_facing(&self, v: [f32; 2]) -> Option<Wall> {
        self.l.walls.iter().filter(|w| w.faces(v)).max_by(|a, b| a.len.total_cmp(&b.len)).copied()
    }

    /// Puts a piece of `c` against some wall facing into the room, with `zone` metres of walking
    /// space in front (0: none). Picks a new piece every few tries.
    fn on_wall(&mut self, c: Category, tries: usize, zone: f32) -> Option<String> {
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
    fn seat_at(&mut self, table_id: &str, c: Category) -> Option<String> {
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
    fn hang_lamp(&mut self, c: Category, at: [f32; 2], jitter: f32, min_bottom: f32) -> Option<String> {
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

    fn room_centre(&self) -> [f32; 2] {
        super::stats::floor_centroid(&self.l.scene.room.floor_polygon())
    }

    // ----- bedroom -----------------------------------------------------------------------------

    fn bedroom(&mut self) -> bool {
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

    // ----- living room -------------------------------------------------------------------------

    fn living_room(&mut self) -> bool {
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
        let (extent, lateral) = if along_x { (r.x1 - r.x0, r.z1 - r.z0) } else { (r.z1 - r.z0, r.x1 - r.x0) };
        let f = if along_x { [sign, 0.0] } else { [0.0, sign] };
        let l = if along_x { [0.0, 1.0] } else { [1.0, 0.0] };
        let base = if along_x {
            [if sign > 0.0 { r.x0 } else { r.x1 }, (r.z0 + r.z1) / 2.0]
        } else {
            [(r.x0 + r.x1) / 2.0, if sign > 0.0 { r.z0 } else { r.z1 }]
        };
        let at = |u: f32, v: f32| [base[0] + f[0] * u + l[0] * v, base[1] + f[1] * u + l[1] * v];
        let (yaw_f, yaw_b) = (yaw_facing(f), yaw_facing([-f[0], -f[1]]));
        let (yaw_l, yaw_ml) = (yaw_facing(l), yaw_facing([-l[0], -l[1]]));
        let h = self.l.height();

        // Sofa.
        let mut cat = self.choose(&[(MultiSeatSofa, 0.55), (LShapedSofa, 0.25), (LoveseatSofa, 0.2)]);
        let mut sofa = None;
        for _ in 0..20 {
            let Some(item) = self.pick(cat, |s| s[0] <= lateral - 0.6 && s[2] <= extent * 0.4) else {
                // Too small a room for this kind of sofa: a smaller kind.
                cat = match cat {
                    LShapedSofa => MultiSeatSofa,
                    MultiSeatSofa => LoveseatSofa,
                    _ => return false,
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
            let p = at(gap + sd / 2.0, v);
            let o = blank(cat, item, [p[0], item.size_m[1] / 2.0, p[1]], yaw_f);
            let zone = front_zone(&o, 0.45, h);
            if let Some(id) = self.l.try_add(o, &[], vec![(zone, ZoneRule::Inside)]) {
                sofa = Some((id, gap, v));
                break;
            }
        }
        let Some((sofa_id, gap, v0)) = sofa else { return false };
        let s = self.l.get(&sofa_id);
        let (sw, sd) = (s.size[0], s.size[2]);
        let sofa_front = gap + sd;
        let allowed = [sofa_id.as_str()];
        // Keep the view from the sofa to the opposite wall (the tv) free of other furniture.
        let corridor = extent - sofa_front;
        if corridor > 0.05 {
            let p = at(sofa_front + corridor / 2.0, v0);
            let rect = Object {
                id: String::new(),
                category: cat,
                description: String::new(),
                asset: None,
                position: [p[0], h / 2.0, p[1]],
                size: [sw, h, corridor],
                yaw: yaw_f,
            };
            self.l.zones.push(Zone { rect, owner: sofa_id.clone() });
        }

        // Tv stand on the opposite wall.
        if self.chance(0.85) {
            for _ in 0..8 {
                let Some(item) = self.pick(TvStand, |s| s[0] <= lateral - 0.2) else { break };
                let u = extent - item.size_m[2] / 2.0 - self.uniform(0.005, 0.03);
                let p = at(u, v0 + self.uniform(-0.1, 0.1));
                let o = blank(TvStand, item, [p[0], item.size_m[1] / 2.0, p[1]], yaw_b);
                let zone = front_zone(&o, 0.5, h);
                if self.l.try_add(o, &[], vec![(zone, ZoneRule::Inside)]).is_some() {
                    break;
                }
            }
        }

        // Coffee table between.
        let mut table = None;
        if self.chance(0.85) {
            for _ in 0..6 {
                let Some(item) = self.pick(CoffeeTable, |s| s[0] <= (sw * 0.9).min(1.4)) else { break };
                let u = sofa_front + self.uniform(0.35, 0.55) + item.size_m[2] / 2.0;
                let p = at(u, v0);
                let o = blank(CoffeeTable, item, [p[0], item.size_m[1] / 2.0, p[1]], yaw_f);
                if self.l.try_add(o, &allowed, vec![]).is_some() {
                    table = Some((u, item.size_m[0]));
                    break;
                }
            }
        }
        let (cu, cw) = table.unwrap_or((sofa_front + 0.8, 0.8));

        // Armchairs beside the coffee table, facing it.
        let n_arm = self.choose(&[(0usize, 0.3), (1, 0.35), (2, 0.35)]);
        if n_arm > 0 {
            let ac = self.choose(&[(Armchair, 0.7), (LoungeChair, 0.3)]);
            if let Some(item) = self.pick(ac, |_| true) {
                let first = self.sign();
                let sides: &[f32] = if n_arm == 2 { &[1.0, -1.0] } else { &[1.0] };
                for &sd_ in sides {
                    let side = first * sd_;
                    for _ in 0..3 {
                        let v = v0 + side * (cw / 2.0 + self.uniform(0.25, 0.5) + item.size_m[2] / 2.0);
                        let p = at(cu + self.uniform(-0.1, 0.1), v);
                        let yaw = if side > 0.0 { yaw_ml } else { yaw_l };
                        let o = blank(ac, item, [p[0], item.size_m[1] / 2.0, p[1]], yaw);
                        if self.l.try_add(o, &allowed, vec![]).is_some() {
                            break;
                        }
                    }
                }
            }
        }

        // Side tables at the sofa's ends.
        for end in [1.0f32, -1.0] {
            if self.chance(0.4) {
                let c = self.choose(&[(CornerSideTable, 0.6), (RoundEndTable, 0.4)]);
                let Some(item) = self.pick(c, |_| true) else { continue };
                let v = v0 + end * (sw / 2.0 + item.size_m[0] / 2.0 + self.uniform(0.03, 0.1));
                let p = at(gap + item.size_m[2] / 2.0 + self.uniform(0.0, 0.05), v);
                let o = blank(c, item, [p[0], item.size_m[1] / 2.0, p[1]], yaw_f);
                self.l.try_add(o, &allowed, vec![]);
            }
        }

        // A lamp over the group.
        if self.chance(0.8) {
            let c = self.choose(&[(PendantLamp, 0.5), (CeilingLamp, 0.5)]);
            self.hang_lamp(c, at(cu, v0), 0.25, HEADROOM);
        }
        true
    }

    // ----- dining ------------------------------------------------------------------------------

    fn dining_room(&mut self) -> bool {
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
    fn dining_zone(&mut self, r: Region, tries: usize, jitter: f32) -> bool {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::stats::{DatasetStats, RealStats};

    fn rooms(t: RoomType, n: usize, seed: u64) -> Vec<Scene> {
        generate_rooms(t, n, seed).unwrap()
    }

    fn assert_guarantees(scenes: &[Scene]) {
        for (i, s) in scenes.iter().enumerate() {
            check_room(s).unwrap_or_else(|e| panic!("room {i}: {e}"));
            // The same checks spelt out, independent of check_room.
            assert!(collisions(s).is_empty(), "room {i} has collisions");
            assert!(out_of_room(s).is_empty(), "room {i} has objects outside");
            let n = s.objects.len();
            assert!((3..=s.room.room_type.max_objects()).contains(&n), "room {i}: {n} objects");
            for o in &s.objects {
                assert!(s.room.room_type.allows(o.category));
                if o.category.is_lamp() {
                    assert!((o.top() - s.room.height()).abs() < 1e-3, "room {i}: {} does not touch the ceiling", o.id);
                }
            }
        }
    }

    #[test]
    fn bedrooms_meet_every_guarantee() {
        let scenes = rooms(RoomType::Bedroom, 200, 11);
        assert_guarantees(&scenes);
        for s in &scenes {
            assert!(s.objects.iter().any(|o| matches!(o.category, DoubleBed | SingleBed | KidsBed)));
            let [w, h, d] = s.room.size;
            assert!((3.0..=5.5).contains(&w) && (3.0..=5.0).contains(&d) && (2.6..=3.0).contains(&h));
        }
        // Beds stand with their headboard against a wall and face into the room.
        for s in &scenes {
            let bed = s.objects.iter().find(|o| matches!(o.category, DoubleBed | SingleBed | KidsBed)).unwrap();
            let back = bed.local_to_world_xz([0.0, -bed.size[2] / 2.0]);
            let [hx, hz] = [s.room.size[0] / 2.0, s.room.size[2] / 2.0];
            let wall_dist = (hx - back[0].abs()).min(hz - back[1].abs());
            assert!(wall_dist < 0.05, "headboard {wall_dist} m off the wall");
            let f = bed.front_xz();
            let to_centre = [-bed.position[0], -bed.position[2]];
            assert!(f[0] * to_centre[0] + f[1] * to_centre[1] > 0.0, "bed faces the wall");
        }
        let back_wall = scenes.iter().filter(|s| s.objects.iter().any(|o| matches!(o.category, DoubleBed | SingleBed | KidsBed) && o.yaw == 0.0)).count();
        assert!(back_wall > scenes.len() / 2, "only {back_wall} beds against the back wall");
    }

    #[test]
    fn living_rooms_meet_every_guarantee() {
        let scenes = rooms(RoomType::LivingRoom, 120, 12);
        assert_guarantees(&scenes);
        let sofas = [MultiSeatSofa, LShapedSofa, LoveseatSofa];
        assert!(scenes.iter().all(|s| s.objects.iter().any(|o| sofas.contains(&o.category))));
        assert!(scenes.iter().any(|s| s.room.floor.is_some()), "no L-shaped living room");
        for s in scenes.iter().filter(|s| s.room.floor.is_some()) {
            assert!(signed_area(s.room.floor.as_ref().unwrap()) > 0.0);
        }
        let mean = scenes.iter().map(|s| s.objects.len()).sum::<usize>() as f64 / scenes.len() as f64;
        assert!(mean > 6.0, "living rooms average only {mean} objects");
    }

    #[test]
    fn dining_rooms_have_a_table_with_chairs_facing_it() {
        let scenes = rooms(RoomType::DiningRoom, 120, 13);
        assert_guarantees(&scenes);
        for s in &scenes {
            let t = s.objects.iter().find(|o| o.category == DiningTable).expect("a dining table");
            let chairs: Vec<&Object> = s.objects.iter().filter(|o| matches!(o.category, DiningChair | ChineseChair)).collect();
            assert!(chairs.len() >= 2);
            for c in chairs {
                let f = c.front_xz();
                let to_t = [t.position[0] - c.position[0], t.position[2] - c.position[2]];
                let len = (to_t[0] * to_t[0] + to_t[1] * to_t[1]).sqrt();
                assert!((f[0] * to_t[0] + f[1] * to_t[1]) / len > 0.5, "{} does not face the table", c.id);
            }
        }
        let with_pendant = scenes.iter().filter(|s| s.count(PendantLamp) > 0).count();
        assert!(with_pendant > scenes.len() / 2);
    }

    #[test]
    fn bedroom_class_mix_follows_3d_front() {
        let real = RealStats::embedded().unwrap();
        let scenes = rooms(RoomType::Bedroom, 1000, 2024);
        let stats = DatasetStats::from_scenes(&scenes);
        let cmp = stats.rank_comparison(real, 5);
        assert!(cmp.matches(), "top-5 {:?} vs real {:?}\n{}", cmp.generated, cmp.real, stats.render_text());
        for c in [Nightstand, DoubleBed, Wardrobe, PendantLamp, CeilingLamp, TvStand] {
            let (g, r) = (stats.per_room(c), real.bedroom_per_room(c));
            assert!((g - r).abs() < 0.12 + 0.1 * r, "{c}: {g:.3} per room vs real {r:.3}");
        }
        let mean = stats.objects_mean();
        assert!((mean - real.bedroom_objects_per_room()).abs() < 0.6, "mean {mean}");
    }

    #[test]
    fn same_seed_same_rooms() {
        let a = rooms(RoomType::Bedroom, 20, 5);
        let b = rooms(RoomType::Bedroom, 20, 5);
        assert_eq!(a, b);
        let c = rooms(RoomType::Bedroom, 20, 6);
        assert_ne!(a, c);
        // Room i does not depend on how many rooms come before it.
        let db = FurnitureDb::embedded().unwrap();
        assert_eq!(generate_room(RoomType::Bedroom, db, &mut scene_rng(5, 7)).unwrap(), a[7]);
    }

    #[test]
    fn every_size_window_holds_real_pieces() {
        let db = FurnitureDb::embedded().unwrap();
        for rt in RoomType::ALL {
            for &c in rt.categories() {
                let win = size_window(rt, c);
                let n = db.get(c).iter().filter(|i| win.fits(i.size_m)).count();
                assert!(n >= 2, "{c} in {rt}: only {n} pieces fit {win:?}");
            }
        }
    }

    #[test]
    fn check_room_catches_faults() {
        let mut s = rooms(RoomType::Bedroom, 1, 3).remove(0);
        assert!(check_room(&s).is_ok());
        let mut bad = s.clone();
        let p = bad.objects[0].position;
        bad.objects[1].position = p;
        assert!(check_room(&bad).is_err());
        let mut bad = s.clone();
        bad.objects[0].position[0] += 10.0;
        assert!(check_room(&bad).unwrap_err().contains("outside"));
        s.objects.retain(|o| !matches!(o.category, DoubleBed | SingleBed | KidsBed));
        assert!(check_room(&s).is_err());
    }

    #[test]
    fn every_generated_room_has_a_free_door_and_reachable_pieces() {
        let within = |v: f32, (lo, hi): (f32, f32)| v >= lo - 1e-4 && v <= hi + 1e-4;
        let (mut two_doors, mut windows) = (0, [0usize; 4]);
        for rt in RoomType::ALL {
            for (k, s) in generate_rooms(rt, 12, 31).unwrap().iter().enumerate() {
                let doors: Vec<_> = s.room.doors().collect();
                assert!((1..=2).contains(&doors.len()), "{rt} {k}: {} doors", doors.len());
                two_doors += usize::from(doors.len() == 2);
                if let [a, b] = doors.as_slice() {
                    let f = s.room.floor_polygon();
                    let (p, q) = (a.span(&f).unwrap().centre(), b.span(&f).unwrap().centre());
                    assert!((p[0] - q[0]).hypot(p[1] - q[1]) >= (a.width + b.width) / 2.0 + crate::layout::fit::DOOR_SPACING - 1e-4, "{rt} {k}: doors side by side");
                }
                for d in doors {
                    assert!(within(d.width, DOOR_WIDTH) && within(d.height, DOOR_HEIGHT), "{rt} {k}: {d:?}");
                }
                let ws: Vec<_> = s.room.openings.iter().filter(|o| !o.is_door()).collect();
                windows[ws.len()] += 1;
                for w in ws {
                    assert!(within(w.width, WINDOW_WIDTH) && within(w.sill, WINDOW_SILL), "{rt} {k}: {w:?}");
                }
                // The judge: no collision, nothing outside, no door blocked, every piece reachable,
                // no window covered by a tall piece.
                let v = crate::layout::judge(s);
                assert!(v.is_usable() && v.covered.is_empty(), "{rt} {k}: {v:?}");
                crate::scene::io::validate(s).unwrap();
            }
        }
        // Over 36 rooms, some have a second door and the window counts vary.
        assert!(two_doors > 0 && windows.iter().filter(|&&n| n > 0).count() >= 3, "{two_doors} two-door rooms, windows {windows:?}");
    }

}
