//! Camera math and picking on the demo rooms: a ray through the projected pixel of an object
//! hits that object (meshes from the bundled catalog), in top and iso views.

use std::path::Path;

use editroom::catalog::{Catalog, paths};
use editroom::render::pick::{pick, ray_plane_y};
use editroom::render::{OrbitCamera, ViewPreset};
use editroom::scene::{self, Object, Scene};

fn room(name: &str) -> Scene {
    scene::load(&paths::assets_dir().join(format!("scenes/{name}.room.json"))).unwrap()
}

fn hit_id(cat: &Catalog, s: &Scene, cam: &OrbitCamera, px: [f32; 2], w: f32, h: f32) -> Option<String> {
    let ray = cam.ray(px[0], px[1], w, h);
    pick(s, &ray, &|o: &Object| Some(cat.resolve_object(o).mesh)).map(|hit| s.objects[hit.index].id.clone())
}

#[test]
fn a_ray_through_the_bed_pixel_hits_the_bed() {
    let cat = Catalog::bundled();
    let s = room("bedroom");
    let (w, h) = (1280.0, 800.0);
    for view in [ViewPreset::Top, ViewPreset::Iso, ViewPreset::Front] {
        let cam = OrbitCamera::preset(&s, view, w / h);
        let bed = s.get("double_bed-1").unwrap();
        // The foot end of the mattress is visible from every preset.
        let p = [bed.position[0], bed.position[1] * 0.9, bed.position[2] + bed.size[2] * 0.3];
        let px = cam.project(p, w, h).unwrap();
        assert!(px[0] > 0.0 && px[0] < w && px[1] > 0.0 && px[1] < h, "{view:?}: {px:?}");
        assert_eq!(hit_id(&cat, &s, &cam, [px[0], px[1]], w, h).as_deref(), Some("double_bed-1"), "{view:?}");
    }
}

#[test]
fn top_view_centres_hit_their_object_or_one_above_it() {
    let cat = Catalog::bundled();
    for name in ["bedroom", "living_room", "dining_room"] {
        let s = room(name);
        let (w, h) = (1000.0, 800.0);
        let cam = OrbitCamera::preset(&s, ViewPreset::Top, w / h);
        let mut own = 0;
        for o in &s.objects {
            let top = [o.position[0], o.top(), o.position[2]];
            let px = cam.project(top, w, h).unwrap();
            let got = hit_id(&cat, &s, &cam, [px[0], px[1]], w, h).expect("something is under every object centre");
            if got == o.id {
                own += 1;
            } else {
                // Only something higher may cover an object's centre from above.
                let other = s.get(&got).unwrap();
                assert!(other.top() >= o.top() - 0.05 || other.category.is_lamp(), "{name}: {} covered by {got}", o.id);
            }
        }
        assert!(own * 10 >= s.objects.len() * 7, "{name}: only {own} of {} objects hit at their centre", s.objects.len());
    }
}

#[test]
fn floor_plane_intersection_follows_the_cursor() {
    let s = room("living_room");
    let (w, h) = (800.0, 600.0);
    let cam = OrbitCamera::preset(&s, ViewPreset::Iso, w / h);
    for p in [[0.0, 0.0, 0.0], [1.5, 0.0, -1.0], [-2.0, 0.0, 1.8]] {
        let px = cam.project(p, w, h).unwrap();
        let q = ray_plane_y(&cam.ray(px[0], px[1], w, h), 0.0).unwrap();
        assert!((q.x - p[0]).abs() < 1e-3 && (q.z - p[2]).abs() < 1e-3, "{p:?} → {q:?}");
    }
    let _ = Path::new("");
}
