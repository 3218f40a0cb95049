//! `editroom render` of each demo room: the PNG shows the furniture, and in a top view with
//! category colours each object's colour sits at its projected centre. Needs a GPU adapter
//! (lavapipe: `mesa-vulkan-drivers`); runs headless.
#![cfg(feature = "gui")]

use std::path::{Path, PathBuf};
use std::process::Command;

use editroom::catalog::{Catalog, paths};
use editroom::render::pick::pick;
use editroom::render::{OrbitCamera, ViewPreset, category_color};
use editroom::scene::{self, Object, Scene};

fn render(scene: &Path, out: &Path, view: &str, style: &str, w: u32, h: u32) {
    let status = Command::new(env!("CARGO_BIN_EXE_editroom"))
        .args(["render", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--view", view, "--style", style, "--bundled-only"])
        .args(["--width", &w.to_string(), "--height", &h.to_string()])
        .status()
        .expect("run editroom render");
    assert!(status.success(), "editroom render {} failed", scene.display());
}

fn scene_path(name: &str) -> PathBuf {
    paths::assets_dir().join(format!("scenes/{name}.room.json"))
}

fn close(a: [u8; 3], b: [u8; 3], tol: i32) -> bool {
    (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= tol)
}

fn to_u8(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| (v * 255.0).round() as u8)
}

#[test]
fn top_view_shows_each_object_in_its_category_colour_where_the_scene_puts_it() {
    let dir = tempfile::tempdir().unwrap();
    let cat = Catalog::bundled();
    let (w, h) = (800u32, 600u32);
    for name in ["bedroom", "living_room", "dining_room"] {
        let out = dir.path().join(format!("{name}-top.png"));
        render(&scene_path(name), &out, "top", "flat", w, h);
        let img = image::open(&out).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (w, h));
        let s: Scene = scene::load(&scene_path(name)).unwrap();
        let cam = OrbitCamera::preset(&s, ViewPreset::Top, w as f32 / h as f32);
        let mut own = 0;
        for o in &s.objects {
            let px = cam.project([o.position[0], o.top(), o.position[2]], w as f32, h as f32).unwrap();
            let (x, y) = (px[0].round() as u32, px[1].round() as u32);
            // Whatever is on top at that pixel (thin lamp stems may hide part of an object).
            let ray = cam.ray(x as f32 + 0.5, y as f32 + 0.5, w as f32, h as f32);
            let top = pick(&s, &ray, &|o: &Object| Some(cat.resolve_object(o).mesh)).map(|hit| &s.objects[hit.index]);
            let top = top.expect("an object is under its own centre");
            let window: Vec<[u8; 3]> = (-2i32..=2).flat_map(|dy| (-2i32..=2).map(move |dx| (dx, dy))).map(|(dx, dy)| img.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32).0).collect();
            let shows = |c: [u8; 3]| window.iter().any(|&p| close(p, c, 8));
            let own_colour = to_u8(category_color(o.category));
            let top_colour = to_u8(category_color(top.category));
            assert!(shows(own_colour) || shows(top_colour), "{name}: around ({x},{y}) {} shows {:?}, expected {own_colour:?} or {top_colour:?} ({})", o.id, window[12], top.id);
            if shows(own_colour) {
                own += 1;
            }
        }
        assert!(own * 10 >= s.objects.len() * 7, "{name}: {own} of {} objects visible at their centre", s.objects.len());
    }
}

#[test]
fn shaded_renders_show_furniture_not_a_blank_image() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (640u32, 400u32);
    for name in ["bedroom", "living_room", "dining_room"] {
        let full = dir.path().join(format!("{name}.png"));
        render(&scene_path(name), &full, "top", "shaded", w, h);
        // The same room with no furniture, for comparison.
        let mut s = scene::load(&scene_path(name)).unwrap();
        let objects = s.objects.clone();
        s.objects.clear();
        let empty_scene = dir.path().join(format!("{name}-empty.room.json"));
        scene::save(&empty_scene, &s).unwrap();
        let empty = dir.path().join(format!("{name}-empty.png"));
        render(&empty_scene, &empty, "top", "shaded", w, h);
        let a = image::open(&full).unwrap().to_rgb8();
        let b = image::open(&empty).unwrap().to_rgb8();
        // Not single-coloured: many distinct colours.
        let mut colours: Vec<[u8; 3]> = a.pixels().map(|p| p.0).collect();
        colours.sort();
        colours.dedup();
        assert!(colours.len() > 500, "{name}: only {} colours", colours.len());
        // Inside every floor-standing object's footprint, the picture differs from the empty room.
        s.objects = objects;
        let cam = OrbitCamera::preset(&s, ViewPreset::Top, w as f32 / h as f32);
        for o in s.objects.iter().filter(|o| !o.category.is_lamp()) {
            let (mut diff, mut n) = (0, 0);
            for fx in [-0.3f32, -0.15, 0.0, 0.15, 0.3] {
                for fz in [-0.3f32, -0.15, 0.0, 0.15, 0.3] {
                    let p = o.local_to_world_xz([fx * o.size[0], fz * o.size[2]]);
                    let px = cam.project([p[0], o.top(), p[1]], w as f32, h as f32).unwrap();
                    let (x, y) = (px[0] as u32, px[1] as u32);
                    n += 1;
                    if !close(a.get_pixel(x, y).0, b.get_pixel(x, y).0, 10) {
                        diff += 1;
                    }
                }
            }
            assert!(diff * 3 >= n, "{name}: {} barely shows ({diff}/{n} pixels differ from the empty room)", o.id);
        }
    }
    // The iso and front views show the furniture too: compared with the empty room in the
    // same view (a threshold an empty room would pass proves nothing).
    let mut s = scene::load(&scene_path("living_room")).unwrap();
    s.objects.clear();
    let empty_scene = dir.path().join("living-empty.room.json");
    scene::save(&empty_scene, &s).unwrap();
    for view in ["iso", "front"] {
        let out = dir.path().join(format!("living-{view}.png"));
        let empty = dir.path().join(format!("living-{view}-empty.png"));
        render(&scene_path("living_room"), &out, view, "shaded", w, h);
        render(&empty_scene, &empty, view, "shaded", w, h);
        let (a, b) = (image::open(&out).unwrap().to_rgb8(), image::open(&empty).unwrap().to_rgb8());
        let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| !close(p.0, q.0, 10)).count();
        assert!(differ * 20 > (w * h) as usize, "{view} view: only {differ} pixels show furniture");
    }
}

/// An L-shaped floor is drawn as an L: in the top view the cut-away corner shows the outside
/// (as the picture's corner does), the floor beside it shows the floor, and the walls follow
/// the notch (the wall along the notch's edge stands between them).
#[test]
fn an_l_shaped_room_is_drawn_with_its_notch() {
    let dir = tempfile::tempdir().unwrap();
    let room = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rooms/living_open.room.json");
    let (w, h) = (800u32, 600u32);
    let out = dir.path().join("l-top.png");
    render(&room, &out, "top", "flat", w, h);
    let img = image::open(&out).unwrap().to_rgb8();
    let s = scene::load(&room).unwrap();
    let cam = OrbitCamera::preset(&s, ViewPreset::Top, w as f32 / h as f32);
    let at = |p: [f32; 3]| {
        let px = cam.project(p, w as f32, h as f32).unwrap();
        img.get_pixel(px[0].round() as u32, px[1].round() as u32).0
    };
    let outside = img.get_pixel(2, 2).0;
    // The notch is x > 1.5, z > 0.75 (the floor polygon of living_open); (1.0, −1.5) is free floor.
    let (notch, floor) = (at([2.4, 0.0, 1.7]), at([1.0, 0.0, -1.5]));
    assert!(close(notch, outside, 6), "the notch shows {notch:?}, the outside {outside:?}");
    assert!(!close(floor, outside, 30), "the floor {floor:?} looks like the outside {outside:?}");
    // Walking from the floor into the notch (z from 0.3 to 1.7 at x = 2.4) crosses a wall: a
    // pixel that is neither floor nor outside.
    let wall = (0..=28).map(|k| at([2.4, 0.0, 0.3 + k as f32 * 0.05])).any(|c| !close(c, floor, 12) && !close(c, outside, 12));
    assert!(wall, "no wall between the floor and the notch");
}

/// Doors, windows and the walkway map on real pixels, rendered in-process (lavapipe).
mod openings {
    use super::*;
    use editroom::render::offscreen::Offscreen;
    use editroom::render::openings::swept;
    use editroom::render::walkway_map::WalkwayMap;
    use editroom::render::{FrameInput, RenderOptions, Style};
    use editroom::scene::{Category, Opening, OpeningKind, Room, RoomType};

    const W: u32 = 640;
    const H: u32 = 480;

    fn draw(off: &mut Offscreen, s: &Scene, cam: OrbitCamera, options: RenderOptions) -> image::RgbImage {
        let mut input = FrameInput::new(s.clone(), cam);
        input.options = options;
        let img = off.render(&input, &Catalog::bundled(), W, H).expect("render");
        image::DynamicImage::ImageRgba8(img).to_rgb8()
    }

    fn at(img: &image::RgbImage, cam: &OrbitCamera, p: [f32; 3]) -> [u8; 3] {
        let px = cam.project(p, W as f32, H as f32).expect("in front of the camera");
        assert!(px[0] >= 0.0 && px[0] < W as f32 && px[1] >= 0.0 && px[1] < H as f32, "{p:?} is off the picture at {px:?}");
        img.get_pixel(px[0] as u32, px[1] as u32).0
    }

    /// Standing in the room `distance` metres from the point `look_at` on a wall across x
    /// (at +x or at −x), looking straight at it.
    fn facing_wall(look_at: [f32; 3], toward_plus_x: bool, distance: f32) -> OrbitCamera {
        let yaw = if toward_plus_x { -std::f32::consts::FRAC_PI_2 } else { std::f32::consts::FRAC_PI_2 };
        OrbitCamera { target: look_at, yaw, pitch: 0.0, distance, fov_y: 50f32.to_radians() }
    }

    fn without_openings(s: &Scene) -> Scene {
        let mut s = s.clone();
        s.room.openings.clear();
        s
    }

    /// Points of an opening's face toward the room at fractions `(along, up)` of its width
    /// and height, just inside the wall's inner face.
    fn on_opening(s: &Scene, o: &Opening, along: f32, up: f32) -> [f32; 3] {
        let span = o.span(&s.room.floor_polygon()).unwrap();
        let t = along * o.width;
        [span.start[0] + span.along[0] * t, o.sill + up * o.height, span.start[1] + span.along[1] * t]
    }

    /// The bedroom's window (wall 1, x = 2.2) seen from inside: where the wall was, the glass
    /// shows the dark outside tinted blue; the wall under the sill and above the head is wall.
    #[test]
    fn a_window_is_a_hole_with_glass_in_the_wall() {
        let s = scene::load(&scene_path("bedroom")).unwrap();
        let window = s.room.opening("window-1").unwrap().clone();
        let mut off = Offscreen::new(1).expect("a GPU adapter (lavapipe)");
        let cam = facing_wall(on_opening(&s, &window, 0.5, 0.5), true, 2.6);
        let opts = RenderOptions::default();
        let (with, wall) = (draw(&mut off, &s, cam, opts), draw(&mut off, &without_openings(&s), cam, opts));
        // Beside the glazing bar, in both panes.
        for along in [0.25, 0.75] {
            for up in [0.3, 0.7] {
                let p = on_opening(&s, &window, along, up);
                let (glass, plain) = (at(&with, &cam, p), at(&wall, &cam, p));
                let lum = |c: [u8; 3]| c.iter().map(|&v| v as i32).sum::<i32>();
                assert!(lum(glass) + 120 < lum(plain), "({along}, {up}): {glass:?} is not darker than the wall {plain:?}");
                assert!(glass[2] as i32 - glass[0] as i32 > 20, "({along}, {up}): {glass:?} shows no blue glass (the bare outside is grey)");
            }
        }
        // Under the sill and over the head the wall stands, as without the window.
        for up in [-0.25, 1.12] {
            let p = on_opening(&s, &window, 0.3, up);
            assert!(close(at(&with, &cam, p), at(&wall, &cam, p), 6), "at {up} of the window's height the wall is missing");
        }
    }

    /// The bedroom's door (wall 3, x = −2.2) seen from inside, over the emptied room: its
    /// wooden leaf stands where the wall was, and the wall above it is unchanged.
    #[test]
    fn a_door_stands_in_its_hole() {
        let mut s = scene::load(&scene_path("bedroom")).unwrap();
        s.objects.clear();
        let door = s.room.opening("door-1").unwrap().clone();
        let mut off = Offscreen::new(1).expect("a GPU adapter (lavapipe)");
        let cam = facing_wall(on_opening(&s, &door, 0.5, 0.55), false, 3.0);
        let opts = RenderOptions { door_arcs: false, ..Default::default() };
        let (with, wall) = (draw(&mut off, &s, cam, opts), draw(&mut off, &without_openings(&s), cam, opts));
        for (along, up) in [(0.3, 0.3), (0.5, 0.7), (0.6, 0.2)] {
            let p = on_opening(&s, &door, along, up);
            let (leaf, plain) = (at(&with, &cam, p), at(&wall, &cam, p));
            assert!(!close(leaf, plain, 12), "({along}, {up}): the door looks like the wall ({leaf:?})");
            assert!(leaf[0] as i32 - leaf[2] as i32 > 25, "({along}, {up}): {leaf:?} is not the wooden leaf (the wall is {plain:?})");
        }
        let above = on_opening(&s, &door, 0.5, 1.15);
        assert!(close(at(&with, &cam, above), at(&wall, &cam, above), 6), "the wall over the door changed");
    }

    /// In the top view the door's swing arc is drawn on the floor with `door_arcs`, not without.
    #[test]
    fn the_door_arc_is_drawn_on_the_floor_when_asked() {
        let s = scene::load(&scene_path("bedroom")).unwrap();
        let mut off = Offscreen::new(1).expect("a GPU adapter (lavapipe)");
        let cam = OrbitCamera::preset(&s, ViewPreset::Top, W as f32 / H as f32);
        let on = draw(&mut off, &s, cam, RenderOptions { style: Style::Flat, door_arcs: true, ..Default::default() });
        let off_ = draw(&mut off, &s, cam, RenderOptions { style: Style::Flat, door_arcs: false, ..Default::default() });
        let arc = swept(s.room.opening("door-1").unwrap(), &s.room.floor_polygon()).unwrap();
        let marked = arc.arc.iter().filter(|p| {
            let q = [p[0], 0.0, p[1]];
            let (a, b) = (at(&on, &cam, q), at(&off_, &cam, q));
            !close(a, b, 20) && a[2] > a[0] + 30
        });
        let n = marked.count();
        assert!(n * 10 >= arc.arc.len() * 7, "only {n} of {} arc points are drawn", arc.arc.len());
        assert!(arc.arc.iter().all(|p| (p[0] + 2.2).abs() <= 0.81), "the arc sweeps into the room from the left wall");
        assert!(arc.arc.iter().all(|p| close(at(&on, &cam, [p[0] + 0.9, 0.0, p[1]]), at(&off_, &cam, [p[0] + 0.9, 0.0, p[1]]), 3)), "floor away from the arc changed");
    }

    /// The walkway map tints exactly the walkable floor (the judge's cells) and outlines the
    /// piece no walkway reaches.
    #[test]
    fn the_walkway_map_tints_the_free_floor_and_outlines_the_unreachable_piece() {
        let door = Opening { id: "door-1".into(), kind: OpeningKind::Door, wall: 0, offset: 2.0, width: 0.9, height: 2.05, sill: 0.0, swing: None, hinge: None };
        let room = Room { openings: vec![door], ..Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 3.0) };
        let piece = |id: &str, category, position, size| Object { id: id.into(), category, description: String::new(), asset: None, position, size, yaw: 180.0 };
        // A cabinet across the room walls a wardrobe off from the door.
        let objects = vec![piece("cabinet-1", Category::Cabinet, [0.0, 0.4, 0.0], [4.0, 0.8, 0.4]), piece("wardrobe-1", Category::Wardrobe, [1.0, 1.0, 1.25], [1.0, 2.0, 0.5])];
        let s = Scene { room, objects };
        let map = WalkwayMap::of(&s);
        assert_eq!(map.unreachable, ["wardrobe-1"]);
        let mut off = Offscreen::new(1).expect("a GPU adapter (lavapipe)");
        let cam = OrbitCamera::preset(&s, ViewPreset::Top, W as f32 / H as f32);
        let opts = RenderOptions { door_arcs: false, shadows: false, ..Default::default() };
        let plain = draw(&mut off, &s, cam, opts);
        let tinted = draw(&mut off, &s, cam, RenderOptions { walkways: true, ..opts });
        // On a 10 cm lattice over the floor: tinted (greener) exactly where the map is free.
        let (mut free, mut not) = (0, 0);
        for i in 0..40 {
            for j in 0..30 {
                let p = [-1.95 + i as f32 * 0.1, -1.45 + j as f32 * 0.1];
                let (a, b) = (at(&tinted, &cam, [p[0], 0.0, p[1]]), at(&plain, &cam, [p[0], 0.0, p[1]]));
                let greener = (a[1] as i32 - a[0] as i32) > (b[1] as i32 - b[0] as i32) + 15;
                // Cells are 5 cm: points within a cell of the map's edge may go either way.
                let near_edge = [[-0.06, 0.0], [0.06, 0.0], [0.0, -0.06], [0.0, 0.06]].iter().any(|d| map.is_free([p[0] + d[0], p[1] + d[1]]) != map.is_free(p));
                if near_edge {
                    continue;
                }
                if map.is_free(p) {
                    assert!(greener, "free floor at {p:?} is not tinted: {a:?} vs {b:?}");
                    free += 1;
                } else {
                    assert!(close(a, b, 4), "floor at {p:?} is not free but changed: {a:?} vs {b:?}");
                    not += 1;
                }
            }
        }
        assert!(free > 100 && not > 100, "{free} free and {not} other points checked");
        // The wardrobe's outline: magenta pixels appear with the map, none without.
        let magenta = |img: &image::RgbImage| img.pixels().filter(|p| p.0[0] > 200 && p.0[2] > 180 && p.0[1] < 110).count();
        assert_eq!(magenta(&plain), 0);
        assert!(magenta(&tinted) > 100, "{} outline pixels", magenta(&tinted));
    }
}
