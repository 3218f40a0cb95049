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

mod bedroom;
mod dining;
mod generator;
mod layout;
mod living;
#[cfg(test)]
mod tests;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::DataError;
use super::furniture::FurnitureDb;
use crate::scene::collision::{collisions, out_of_room};
use crate::scene::{Category, Room, RoomType, Scene};
use Category::*;
use generator::Gen;
use layout::Layout;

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
