//! The real app in an egui_kittest harness (wgpu on lavapipe, no X server): click an object's
//! projected pixel and it becomes selected; delete, undo, redo; drag to move (one undo step);
//! the title shows the unsaved marker. Also renders one frame of the whole window.
#![cfg(feature = "gui")]

use std::sync::Arc;

use editroom::app::status::click_targets;
use editroom::app::{EditRoomApp, Startup};
use editroom::catalog::Catalog;
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;

fn harness() -> Harness<'static, EditRoomApp> {
    // Keep the tests away from the user's recent files (set once, before any app starts).
    static CONFIG: std::sync::Once = std::sync::Once::new();
    CONFIG.call_once(|| {
        let cfg = std::env::temp_dir().join(format!("editroom-kittest-{}", std::process::id()));
        unsafe { std::env::set_var("EDITROOM_CONFIG_DIR", &cfg) };
    });
    let catalog = Arc::new(Catalog::bundled());
    let mut h = Harness::builder().with_size([1280.0, 800.0]).wgpu().build_eframe(move |cc| EditRoomApp::new(cc, Startup::Demo, catalog));
    h.run_steps(3);
    h
}

fn click(h: &mut Harness<'_, EditRoomApp>, pos: Pos2, modifiers: Modifiers) {
    h.event(Event::PointerMoved(pos));
    h.run_steps(1);
    h.event(Event::PointerButton { pos, button: PointerButton::Primary, pressed: true, modifiers });
    h.run_steps(1);
    h.event(Event::PointerButton { pos, button: PointerButton::Primary, pressed: false, modifiers });
    h.run_steps(2);
}

fn target(h: &Harness<'_, EditRoomApp>, id: &str) -> Pos2 {
    let app = h.state();
    let t = click_targets(&app.state, &app.viewport);
    let p = t.get(id).unwrap_or_else(|| panic!("no click target for {id}: {t:?}"));
    let ppp = app.viewport.pixels_per_point;
    Pos2::new(p[0] / ppp, p[1] / ppp)
}

#[test]
fn click_selects_delete_undo_redo_and_drag() {
    let mut h = harness();
    assert!(h.state().viewport.rect.is_some());
    assert_eq!(h.state().state.selection, None);
    let n = h.state().state.scene.objects.len();

    let bed = target(&h, "double_bed-1");
    click(&mut h, bed, Modifiers::NONE);
    assert_eq!(h.state().state.selection.as_deref(), Some("double_bed-1"));

    let wardrobe = target(&h, "wardrobe-1");
    click(&mut h, wardrobe, Modifiers::NONE);
    assert_eq!(h.state().state.selection.as_deref(), Some("wardrobe-1"));

    h.key_press(Key::Delete);
    h.run_steps(2);
    assert_eq!(h.state().state.scene.objects.len(), n - 1);
    assert!(h.state().state.scene.get("wardrobe-1").is_none());
    assert!(h.state().state.title().contains('●'), "title shows unsaved: {}", h.state().state.title());

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().state.scene.objects.len(), n);
    assert!(!h.state().state.dirty());
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().state.scene.objects.len(), n - 1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);

    // Drag the desk half a metre: one history step, undone in one go.
    let before = h.state().state.scene.get("desk-1").unwrap().position;
    let steps_before = h.state().state.history.len();
    let start = target(&h, "desk-1");
    let cam = h.state().state.camera;
    let [w, hh] = h.state().viewport.size_px();
    let rect = h.state().viewport.rect.unwrap();
    let grab = h.state().viewport.pick_at(&h.state().state, start).expect("the desk is under its target").point;
    let to = cam.project([grab.x + 0.5, grab.y, grab.z], w, hh).unwrap();
    let ppp = h.state().viewport.pixels_per_point;
    let end = Pos2::new(rect.min.x + to[0] / ppp, rect.min.y + to[1] / ppp);
    let delta = end - start;
    h.event(Event::PointerMoved(start));
    h.run_steps(1);
    h.event(Event::PointerButton { pos: start, button: PointerButton::Primary, pressed: true, modifiers: Modifiers::NONE });
    h.run_steps(1);
    for k in 1..=10 {
        h.event(Event::PointerMoved(start + delta * (k as f32 / 10.0)));
        h.run_steps(1);
    }
    h.event(Event::PointerButton { pos: end, button: PointerButton::Primary, pressed: false, modifiers: Modifiers::NONE });
    h.run_steps(2);
    let after = h.state().state.scene.get("desk-1").unwrap().position;
    assert!((after[0] - before[0] - 0.5).abs() < 0.11, "moved from {before:?} to {after:?}");
    assert_eq!(h.state().state.history.undo_label(), Some("move desk-1"), "one step per completed drag");
    assert!(h.state().state.history.len() <= steps_before + 1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().state.scene.get("desk-1").unwrap().position, before);

    let bed = target(&h, "double_bed-1");
    click(&mut h, bed, Modifiers::NONE);
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        h.render().unwrap().save(std::path::Path::new(&dir).join("app-iso.png")).unwrap();
    }
    // Top view key, then a frame of the whole window renders (3D view included).
    h.key_press(Key::T);
    h.run_steps(2);
    assert!((h.state().state.camera.pitch - std::f32::consts::FRAC_PI_2).abs() < 1e-5);
    let img = h.render().expect("render the window");
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        img.save(std::path::Path::new(&dir).join("app-top.png")).unwrap();
    }
    let rect = h.state().viewport.rect.unwrap();
    let c = img.get_pixel(rect.center().x as u32, rect.center().y as u32).0;
    assert!(c[0] > 40 || c[1] > 40 || c[2] > 40, "the 3D view is black: {c:?}");
}

#[test]
fn add_from_catalog_and_unsaved_changes_ask_before_opening() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let n = h.state().state.scene.objects.len();
    // The first "Add" button of the catalog browser adds its item and selects it.
    h.get_all_by_label("Add").next().expect("catalog rows").click();
    h.run_steps(3);
    assert_eq!(h.state().state.scene.objects.len(), n + 1);
    let added = h.state().state.selection.clone().expect("the new object is selected");
    assert!(h.state().state.scene.get(&added).unwrap().asset.is_some());
    assert!(h.state().state.dirty());

    // Opening another file now asks first; "Discard" goes ahead.
    let living = editroom::catalog::paths::assets_dir().join("scenes/living_room.room.json");
    h.state_mut().request_open(Some(living.clone()));
    h.run_steps(3);
    assert!(h.query_by_label("Unsaved changes").is_some(), "the question is shown");
    assert_eq!(h.state().state.scene.objects.len(), n + 1, "nothing opened yet");
    h.get_by_label("Discard").click();
    h.run_steps(3);
    assert_eq!(h.state().state.path.as_deref(), Some(living.as_path()));
    assert_eq!(h.state().state.scene.room.room_type, editroom::scene::RoomType::LivingRoom);
    assert!(!h.state().state.dirty());
    assert!(h.state().state.title().starts_with("living_room.room.json — EditRoom"), "{}", h.state().state.title());
}

#[test]
fn a_model_imported_while_frames_are_drawn_shows_up_in_the_catalog_browser() {
    use egui_kittest::kittest::Queryable;
    // The viewport's paint callbacks hold the catalog during each frame; the import must still
    // go through (it copies a shared catalog) and the browser list the new item.
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("test_crate.obj");
    std::fs::write(&obj, "v 0 0 0\nv 40 0 0\nv 40 30 0\nv 0 30 0\nv 0 0 20\nv 40 0 20\nf 1 2 3 4\nf 1 5 6 2\n").unwrap();
    let mut h = harness();
    let id = editroom::app::catalog_panel::import_file(&mut h.state_mut().state, &obj, editroom::scene::Category::Cabinet);
    assert_eq!(id.as_deref(), Some("import/test_crate"), "{}", h.state().state.status);
    h.state_mut().state.catalog_filter.text = "test crate".into();
    h.run_steps(3);
    assert!(h.query_by_label("test crate").is_some(), "the browser lists the imported model");
    // Adding it puts it in the room with its own mesh.
    let n = h.state().state.scene.objects.len();
    h.get_all_by_label("Add").next().expect("its row").click();
    h.run_steps(3);
    assert_eq!(h.state().state.scene.objects.len(), n + 1);
    let added = h.state().state.selection.clone().expect("the new object is selected");
    assert_eq!(h.state().state.scene.get(&added).unwrap().asset.as_deref(), Some("import/test_crate"));
}
