//! The generator's guarantees, class mix and reproducibility.

use super::*;
use crate::data::stats::{DatasetStats, RealStats};
use crate::scene::Object;
use crate::scene::collision::signed_area;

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
