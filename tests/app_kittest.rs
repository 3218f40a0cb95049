//! The real app in an egui_kittest harness (wgpu on lavapipe, no X server): click an object's
//! projected pixel and it becomes selected; delete, undo, redo; drag to move (one undo step);
//! the title shows the unsaved marker. Also renders one frame of the whole window.
#![cfg(feature = "gui")]

mod common;

use std::sync::Arc;

use common::llm_server::{Reply, Server};
use editroom::app::chat::Entry;
use editroom::app::worker::PlannerSetting;
use editroom::planner::LlmSettings;

use editroom::app::command::Command;
use editroom::app::{EditRoomApp, Startup};
use editroom::catalog::Catalog;
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;

/// The app on the demo bedroom with the offline rules planner.
fn harness() -> Harness<'static, EditRoomApp> {
    harness_with(PlannerSetting::Rules)
}

/// Every app built here reads the stored settings at start; the one test that writes them holds
/// this for writing, so no other app starts with its settings.
static STORED_SETTINGS: std::sync::RwLock<()> = std::sync::RwLock::new(());

fn harness_with(planner: PlannerSetting) -> Harness<'static, EditRoomApp> {
    let _reading = STORED_SETTINGS.read().unwrap_or_else(|p| p.into_inner());
    build_harness(planner)
}

fn build_harness(planner: PlannerSetting) -> Harness<'static, EditRoomApp> {
    // Keep the tests away from the user's recent files (set once, before any app starts).
    static CONFIG: std::sync::Once = std::sync::Once::new();
    CONFIG.call_once(|| {
        let cfg = std::env::temp_dir().join(format!("editroom-kittest-{}", std::process::id()));
        unsafe { std::env::set_var("EDITROOM_CONFIG_DIR", cfg.join("config")) };
        unsafe { std::env::set_var("EDITROOM_DATA_DIR", cfg.join("data")) };
        // Keeps the Vulkan driver loaded while harnesses come and go (see `shared_instance`).
        let _ = editroom::render::offscreen::shared_instance();
    });
    let catalog = Arc::new(Catalog::bundled());
    let mut h = Harness::builder().with_size([1280.0, 800.0]).wgpu().build_eframe(move |cc| EditRoomApp::with_planner(cc, Startup::Demo, catalog, planner, None));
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
    let t = app.click_targets();
    let p = t.get(id).unwrap_or_else(|| panic!("no click target for {id}: {t:?}"));
    let ppp = app.viewport().pixels_per_point;
    Pos2::new(p[0] / ppp, p[1] / ppp)
}

#[test]
fn click_selects_delete_undo_redo_and_drag() {
    let mut h = harness();
    assert!(h.state().viewport().rect.is_some());
    assert_eq!(h.state().view().selection(), None);
    let n = h.state().doc().scene().objects.len();

    let bed = target(&h, "double_bed-1");
    click(&mut h, bed, Modifiers::NONE);
    assert_eq!(h.state().view().selection(), Some("double_bed-1"));

    let wardrobe = target(&h, "wardrobe-1");
    click(&mut h, wardrobe, Modifiers::NONE);
    assert_eq!(h.state().view().selection(), Some("wardrobe-1"));

    h.key_press(Key::Delete);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene().objects.len(), n - 1);
    assert!(h.state().doc().scene().get("wardrobe-1").is_none());
    assert!(h.state().doc().title().contains('●'), "title shows unsaved: {}", h.state().doc().title());

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene().objects.len(), n);
    assert!(h.state().doc().dirty(), "the project's tree holds the delete as a node");
    assert_eq!(h.state().doc().history().current_id(), 0);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene().objects.len(), n - 1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);

    // Drag the desk half a metre: one history step, undone in one go.
    let before = h.state().doc().scene().get("desk-1").unwrap().position;
    let steps_before = h.state().doc().history().len();
    let start = target(&h, "desk-1");
    let cam = *h.state().view().camera();
    let [w, hh] = h.state().viewport().size_px();
    let rect = h.state().viewport().rect.unwrap();
    let grab = h.state().viewport().pick_at(h.state().doc().scene(), h.state().view().camera(), h.state().catalog(), start).expect("the desk is under its target").point;
    let to = cam.project([grab.x + 0.5, grab.y, grab.z], w, hh).unwrap();
    let ppp = h.state().viewport().pixels_per_point;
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
    let after = h.state().doc().scene().get("desk-1").unwrap().position;
    assert!((after[0] - before[0] - 0.5).abs() < 0.11, "moved from {before:?} to {after:?}");
    assert_eq!(h.state().doc().history().undo_label(), Some("move desk-1"), "one step per completed drag");
    assert!(h.state().doc().history().len() <= steps_before + 1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene().get("desk-1").unwrap().position, before);

    let bed = target(&h, "double_bed-1");
    click(&mut h, bed, Modifiers::NONE);
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        h.render().unwrap().save(std::path::Path::new(&dir).join("app-iso.png")).unwrap();
    }
    // Top view key, then a frame of the whole window renders (3D view included).
    h.key_press(Key::T);
    h.run_steps(2);
    assert!((h.state().view().camera().pitch - std::f32::consts::FRAC_PI_2).abs() < 1e-5);
    let img = h.render().expect("render the window");
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        img.save(std::path::Path::new(&dir).join("app-top.png")).unwrap();
    }
    // The picture itself: at each object's click target the window differs from the same view
    // with the furniture deleted (a test an empty room would pass proves nothing).
    let targets = h.state().click_targets();
    assert!(targets.len() >= 5, "the bundled room's objects have click targets: {}", targets.len());
    let ids: Vec<String> = h.state().doc().scene().objects.iter().map(|o| o.id.clone()).collect();
    for id in &ids {
        h.state().send(Command::Edit(editroom::app::edit::Edit::Delete { id: id.clone() }));
    }
    h.run_steps(3);
    assert!(h.state().doc().scene().objects.is_empty());
    let empty = h.render().expect("render the empty room");
    let differ = targets.values().filter(|p| {
        let (x, y) = (p[0] as u32, p[1] as u32);
        let (a, b) = (img.get_pixel(x, y).0, empty.get_pixel(x, y).0);
        (0..3).any(|k| (a[k] as i32 - b[k] as i32).abs() > 10)
    });
    assert!(differ.count() * 10 >= targets.len() * 8, "most objects show where the app says they are");
}

#[test]
fn add_from_catalog_and_unsaved_changes_ask_before_opening() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let n = h.state().doc().scene().objects.len();
    // The first "Add" button of the catalog browser adds its item and selects it.
    h.get_by_label("Catalog").click();
    h.run_steps(2);
    h.get_all_by_label("Add").next().expect("catalog rows").click();
    h.run_steps(3);
    assert_eq!(h.state().doc().scene().objects.len(), n + 1);
    let added = h.state().view().selection().map(str::to_string).expect("the new object is selected");
    assert!(h.state().doc().scene().get(&added).unwrap().asset.is_some());
    assert!(h.state().doc().dirty());

    // Opening another file now asks first; "Discard" goes ahead.
    let living = editroom::catalog::paths::assets_dir().join("scenes/living_room.room.json");
    h.state().send(Command::Open(Some(living.clone())));
    h.run_steps(3);
    assert!(h.query_by_label("Unsaved changes").is_some(), "the question is shown");
    assert_eq!(h.state().doc().scene().objects.len(), n + 1, "nothing opened yet");
    h.get_by_label("Discard").click();
    h.run_steps(3);
    assert_eq!(h.state().doc().scene_path(), Some(living.as_path()));
    assert_eq!(h.state().doc().path(), None, "a scene opens as a new, unsaved project");
    assert_eq!(h.state().doc().scene().room.room_type, editroom::scene::RoomType::LivingRoom);
    assert!(!h.state().doc().dirty());
    assert!(h.state().doc().title().starts_with("living_room.room.json — EditRoom"), "{}", h.state().doc().title());
}

#[test]
fn a_room_opened_from_the_file_menu_comes_back_under_open_recent() {
    use editroom::scene::RoomType;
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let menu = |h: &mut Harness<'_, EditRoomApp>, path: &[&str]| {
        h.get_by_label("File").click();
        h.run_steps(2);
        for (k, label) in path.iter().enumerate() {
            let last = k + 1 == path.len();
            let node = if last { h.get_by_label_contains(label) } else { h.get_by_label(label) };
            node.click();
            h.run_steps(3);
        }
    };
    menu(&mut h, &["Open demo room", "living_room"]);
    assert_eq!(h.state().doc().scene().room.room_type, RoomType::LivingRoom);
    menu(&mut h, &["Open demo room", "dining_room"]);
    assert_eq!(h.state().doc().scene().room.room_type, RoomType::DiningRoom);
    menu(&mut h, &["Open recent", "living_room.room.json"]);
    assert_eq!(h.state().doc().scene().room.room_type, RoomType::LivingRoom, "Open recent opened the living room again");
    assert!(h.state().doc().scene_path().is_some_and(|p| p.ends_with("scenes/living_room.room.json")));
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
    h.state().send(Command::ImportModel { path: obj.clone(), category: editroom::scene::Category::Cabinet });
    h.run_steps(2);
    assert!(h.state().status_line().ends_with("as import/test_crate"), "{}", h.state().status_line());
    assert!(h.state().catalog().get("import/test_crate").is_some());
    h.state_mut().catalog_panel_mut().filter.text = "test crate".into();
    h.get_by_label("Catalog").click();
    h.run_steps(3);
    assert!(h.query_by_label("test crate").is_some(), "the browser lists the imported model");
    // Adding it puts it in the room with its own mesh.
    let n = h.state().doc().scene().objects.len();
    h.get_all_by_label("Add").next().expect("its row").click();
    h.run_steps(3);
    assert_eq!(h.state().doc().scene().objects.len(), n + 1);
    let added = h.state().view().selection().map(str::to_string).expect("the new object is selected");
    assert_eq!(h.state().doc().scene().get(&added).unwrap().asset.as_deref(), Some("import/test_crate"));
}

/// Runs frames until the chat's job has ended (bounded).
/// Runs frames until the chat job ends. The deadline only guards against a hang: 25 harnesses
/// share two cores here, and a loaded machine once took over 180 s.
fn wait_for_job(h: &mut Harness<'_, EditRoomApp>) {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(600);
    h.run_steps(2);
    while h.state().edits().busy() {
        assert!(std::time::Instant::now() < deadline, "the chat job did not end");
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
    }
    h.run_steps(2);
}

fn type_command(h: &mut Harness<'_, EditRoomApp>, text: &str) {
    h.event(Event::Text(text.into()));
    h.run_steps(1);
    h.key_press(Key::Enter);
    h.run_steps(1);
}

fn chat_text(h: &Harness<'_, EditRoomApp>) -> String {
    h.state().edits().chat.entries().iter().map(|e| e.text()).collect::<Vec<_>>().join("\n")
}

#[test]
fn a_chat_command_edits_the_room_and_undo_brings_it_back() {
    let mut h = harness();
    // The chat input has keyboard focus from the start: typing goes there.
    let focused = h.state().edits().chat.entries().is_empty() && h.ctx.memory(|m| m.focused()) == Some(egui::Id::unique(editroom::app::chat::INPUT_ID));
    assert!(focused, "the chat input has focus at start");
    let before = h.state().doc().scene().clone();
    type_command(&mut h, "move the desk 20 cm back");
    assert!(h.state().edits().busy() || !h.state().edits().chat.entries().is_empty());
    wait_for_job(&mut h);
    let text = chat_text(&h);
    assert!(text.contains("translate desk-1 back 0.20 m") && text.contains("desk-1 moved 0.20 m back") && text.contains("seed"), "{text}");
    let desk = h.state().doc().scene().get("desk-1").unwrap().clone();
    let was = before.get("desk-1").unwrap();
    assert!((desk.position[2] - (was.position[2] - 0.2)).abs() < 1e-5 && desk.position[0] == was.position[0], "{desk:?}");
    for o in before.objects.iter().filter(|o| o.id != "desk-1") {
        assert_eq!(h.state().doc().scene().get(&o.id), Some(o));
    }
    // A free move needs no model: the timeline holds one exact step, no replayed denoising;
    // the view is back on the real room.
    assert_eq!(h.state().edits().timeline.len(), 1, "an exact move is one step");
    assert!(text.contains("· exact)"), "the chat says it ran exactly: {text}");
    assert!(h.state().view().overlay().is_none());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene(), &before);
}

#[test]
fn an_ambiguous_command_is_answered_by_clicking_a_candidate() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    type_command(&mut h, "remove the nightstand");
    wait_for_job(&mut h);
    assert!(chat_text(&h).contains("Which nightstand do you mean? nightstand-1 / nightstand-2"), "{}", chat_text(&h));
    assert!(h.state().doc().scene().get("nightstand-2").is_some());
    h.get_by_label("nightstand-2").click();
    wait_for_job(&mut h);
    assert!(h.state().doc().scene().get("nightstand-2").is_none(), "{}", chat_text(&h));
    assert!(h.state().doc().scene().get("nightstand-1").is_some());
}

#[test]
fn a_blocked_move_offers_to_apply_it_exactly() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let before = h.state().doc().scene().clone();
    type_command(&mut h, "move the TV stand 0.4 m left");
    wait_for_job(&mut h);
    let text = chat_text(&h);
    assert!(text.contains("stopped 0.15 m short: stool-1 in the way"), "{text}");
    // The kept result is free; the designer may still want it exactly as said.
    let kept = h.state().doc().scene().get("tv_stand-1").unwrap().position[0];
    assert!((kept + 0.25).abs() < 0.011 && h.state().doc().issues().is_empty(), "{kept}");
    assert!(h.query_by_label("keep this result").is_some());
    h.get_by_label("apply exactly as asked (overlapping)").click();
    h.run_steps(3);
    let exact = h.state().doc().scene().get("tv_stand-1").unwrap().position[0];
    assert!((exact + 0.4).abs() < 1e-5, "{exact}");
    assert!(h.state().doc().issues().collisions.iter().any(|(a, b)| (a, b) == (&"tv_stand-1".to_string(), &"stool-1".to_string()) || (b, a) == (&"tv_stand-1".to_string(), &"stool-1".to_string())), "{:?}", h.state().doc().issues());
    assert!(h.query_by_label("keep this result").is_none(), "the choices are gone once made");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene(), &before, "one undo step back to the room as it was");
}

#[test]
fn also_moving_what_is_in_the_way_says_so_and_supersedes_the_result() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let before = h.state().doc().scene().clone();
    type_command(&mut h, "move the desk 0.5 m left");
    wait_for_job(&mut h);
    let result_node = h.state().doc().history().current_id();
    h.get_by_label("also move what is in the way").click();
    h.run_steps(3);
    // Both pieces moved the whole 0.5 m left (-x), exactly; nothing else moved.
    let scene = h.state().doc().scene().clone();
    for id in ["desk-1", "chair-1"] {
        let (was, now) = (before.get(id).unwrap().position, scene.get(id).unwrap().position);
        assert!((now[0] - (was[0] - 0.5)).abs() < 1e-5 && now[2] == was[2], "{id}: {was:?} -> {now:?}");
    }
    assert!(before.objects.iter().filter(|o| o.id != "desk-1" && o.id != "chair-1").all(|o| scene.get(&o.id) == Some(o)));
    assert!(h.state().doc().issues().is_empty(), "{:?}", h.state().doc().issues());
    // The chat says what the choice did, and the node is labelled by it.
    assert!(chat_text(&h).contains("chair-1 moved along"), "{}", chat_text(&h));
    let t = h.state().doc().history();
    let node = t.node(t.current_id()).unwrap();
    assert!(node.info.label.ends_with("; chair-1 moved along"), "{}", node.info.label);
    // The result it replaced stays beside it, named as superseded; one undo goes back to the room.
    let old = t.node(result_node).unwrap();
    assert!(old.name.as_deref().is_some_and(|n| n.starts_with("superseded by: ")), "{:?}", old.name);
    assert_ne!(t.current_id(), result_node);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene(), &before);
}

/// The chat's input row stays where it is while an add runs (its plan arrives, the chat grows,
/// the timeline fills with steps and its plot) and after: a Cancel that moved under the pointer
/// once let a click miss it.
#[test]
fn the_chat_input_stays_put_while_an_add_runs() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let top = h.get_by_label("Send").rect().min.y;
    type_command(&mut h, "add a stool in front of the desk");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(600);
    while h.state().edits().busy() && std::time::Instant::now() < deadline {
        assert_eq!(h.get_by_label("Cancel").rect().min.y, top, "the Cancel button stays on the input's row");
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
    }
    h.run_steps(2);
    assert!(chat_text(&h).contains("added stool-2"), "{}", chat_text(&h));
    assert_eq!(h.get_by_label("Send").rect().min.y, top, "and Send is back where it was");
}

#[test]
fn the_keys_the_user_guide_lists_do_what_it_says() {
    use editroom::render::{Style, camera::MAX_PITCH};
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    // Four variants of 1000 steps each: the job surely runs when Esc or Cancel lands.
    let long = editroom::app::settings::Settings { graph_steps: Some(1000), layout_steps: Some(1000), variants: 4, ..Default::default() };
    h.state_mut().use_settings_unsaved(long);
    // Esc while a command runs cancels it, and the room stays as it was.
    let before = h.state().doc().scene().clone();
    type_command(&mut h, "add a stool in front of the desk");
    assert!(h.state().edits().busy(), "the add runs on the worker");
    h.key_press(Key::Escape);
    wait_for_job(&mut h);
    assert!(chat_text(&h).contains("cancelled; the room is as it was"), "{}", chat_text(&h));
    assert_eq!(h.state().doc().scene(), &before);
    assert!(h.query_by_label_contains("Cancel").is_none(), "Send is back");
    // The Cancel button does the same.
    h.key_press_modifiers(Modifiers::COMMAND, Key::L);
    h.run_steps(1);
    type_command(&mut h, "add a stool in front of the desk");
    assert!(h.state().edits().busy(), "the add runs again");
    // The button stays where it was drawn while the plan arrives and the chat grows
    // (it once moved down by a line, and a click in between missed it).
    let drawn_at = h.get_by_label("Cancel").rect();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
    while chat_text(&h).matches("plan (").count() < 2 && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
    }
    assert!(h.state().edits().busy(), "the add is still running");
    assert_eq!(h.get_by_label("Cancel").rect(), drawn_at, "the Cancel button stays put");
    h.get_by_label("Cancel").click();
    wait_for_job(&mut h);
    assert_eq!(chat_text(&h).matches("cancelled; the room is as it was").count(), 2, "{}", chat_text(&h));
    assert_eq!(h.state().doc().scene(), &before);
    // Up in the empty chat field recalls the last command sent.
    h.key_press_modifiers(Modifiers::COMMAND, Key::L);
    h.run_steps(1);
    h.key_press(Key::ArrowUp);
    h.run_steps(1);
    let recalled = h.query_all_by_role(egui::accesskit::Role::MultilineTextInput).any(|n| n.value().as_deref() == Some("add a stool in front of the desk"));
    assert!(recalled, "Up recalls the last command into the chat field");
    // Plain keys act once the pointer has taken focus from the chat: select the bed.
    let bed = target(&h, "double_bed-1");
    click(&mut h, bed, Modifiers::NONE);
    assert_eq!(h.state().view().selection(), Some("double_bed-1"));
    let press = |h: &mut Harness<'_, EditRoomApp>, k: Key| {
        h.key_press(k);
        h.run_steps(2);
    };
    let snap = h.state().view().snap();
    press(&mut h, Key::G);
    assert_eq!(h.state().view().snap(), !snap, "G toggles snapping");
    press(&mut h, Key::B);
    assert_eq!(h.state().view().render().style, Style::Boxes, "B: boxes");
    press(&mut h, Key::B);
    assert_eq!(h.state().view().render().style, Style::Shaded, "B again: shaded");
    press(&mut h, Key::C);
    assert_eq!(h.state().view().render().style, Style::Flat, "C: category colours");
    press(&mut h, Key::T);
    assert!((h.state().view().camera().pitch - MAX_PITCH).abs() < 1e-4, "T: from above");
    press(&mut h, Key::F);
    assert!((h.state().view().camera().pitch.to_degrees() - 18.0).abs() < 0.5 && h.state().view().camera().yaw == 0.0, "F: the front view");
    press(&mut h, Key::I);
    assert!((h.state().view().camera().pitch.to_degrees() - 38.0).abs() < 0.5, "I: the iso view");
    // Ctrl+D duplicates the selection as one undo step.
    let (n, steps) = (h.state().doc().scene().objects.len(), h.state().doc().history().len());
    h.key_press_modifiers(Modifiers::COMMAND, Key::D);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene().objects.len(), n + 1, "Ctrl+D adds a copy");
    assert_eq!(h.state().doc().history().len(), steps + 1);
    let copy = h.state().doc().scene().objects.last().unwrap().clone();
    assert!(copy.id.starts_with("double_bed-") && copy.id != "double_bed-1" && copy.category == editroom::scene::Category::DoubleBed, "{copy:?}");
}

/// Asks the window to close, as the window manager's close button does.
fn request_close(h: &mut Harness<'_, EditRoomApp>) {
    h.input_mut().viewports.entry(egui::ViewportId::ROOT).or_default().events.push(egui::ViewportEvent::Close);
    h.run_steps(2);
}

/// Whether the last frame told the window to close.
fn closing(h: &Harness<'_, EditRoomApp>) -> bool {
    h.output().viewport_output.get(&egui::ViewportId::ROOT).is_some_and(|v| v.commands.iter().any(|c| matches!(c, egui::ViewportCommand::Close)))
}

#[test]
fn a_node_is_starred_and_closing_with_unsaved_changes_asks_first() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    // A change: delete the stool (one history node, the document dirty).
    let stool = target(&h, "stool-1");
    click(&mut h, stool, Modifiers::NONE);
    h.key_press(Key::Delete);
    h.run_steps(2);
    assert!(h.state().doc().dirty());
    // The History tab stars the node.
    h.get_by_label("History").click();
    h.run_steps(2);
    let node = h.state().doc().history().current_id();
    assert!(!h.state().doc().history().node(node).unwrap().starred);
    h.get_all_by_label(".").last().expect("a star button per node").click();
    h.run_steps(2);
    assert!(h.state().doc().history().node(node).unwrap().starred, "the current node is starred");
    // Closing asks; Cancel keeps the window and the change.
    request_close(&mut h);
    assert!(h.query_by_label("Unsaved changes").is_some(), "the close asks first");
    assert!(!closing(&h));
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    assert!(h.query_by_label("Unsaved changes").is_none() && !closing(&h) && h.state().doc().dirty());
    // Discard closes.
    request_close(&mut h);
    h.get_by_label("Discard").click();
    h.run_steps(1);
    assert!(closing(&h), "Discard closes the window");
}

#[test]
fn scrubbing_the_finished_edit_redraws_a_denoising_step() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    type_command(&mut h, "add a nightstand closely right of the wardrobe");
    wait_for_job(&mut h);
    let n = h.state().edits().timeline.len();
    assert!(n >= 20, "{n} steps recorded");
    assert!(chat_text(&h).contains("· denoised)"), "the chat says the models ran: {}", chat_text(&h));
    assert!(h.state().view().overlay().is_none(), "real meshes once the edit is done");
    // Back to the first step, then forward into the layout stage.
    h.get_by_label("|<").click();
    h.run_steps(2);
    let overlay = h.state().view().overlay().cloned().expect("a graph step is shown");
    assert!(overlay.scene.objects.is_empty() && !overlay.ghosts.is_empty(), "graph steps: every node a translucent box");
    for _ in 0..(n / 2 + 2) {
        h.get_by_label(">").click();
        h.run_steps(1);
    }
    let (stage, step, total, noise) = h.state().edits().timeline.position().unwrap();
    assert_eq!(stage, "layout");
    assert!(step < total && noise > 0.0, "a noisy step: {step}/{total} noise {noise}");
    let overlay = h.state().view().overlay().cloned().expect("a layout step is shown");
    assert!(!overlay.scene.objects.is_empty(), "untouched objects drawn normally");
    let ids: Vec<&str> = overlay.scene.objects.iter().map(|o| o.id.as_str()).collect();
    assert!(overlay.ghosts.len() >= 2, "the new nightstand as x̂0 and x_t boxes: {} ghosts at {stage} {step}/{total}, drawn {ids:?}, chat:\n{}", overlay.ghosts.len(), chat_text(&h));
    // `,` and `.` step back and forward as the buttons do; play runs on, pause stops.
    let at = |h: &Harness<'_, EditRoomApp>| h.state().edits().timeline.position().unwrap().1;
    let here = at(&h);
    h.key_press(Key::Comma);
    h.run_steps(1);
    assert_eq!(at(&h), here - 1, ", steps back");
    h.key_press(Key::Period);
    h.run_steps(1);
    assert_eq!(at(&h), here, ". steps forward");
    h.get_by_label("play").click();
    h.run_steps(3);
    let played = at(&h);
    assert!(played > here, "play went on from step {here}: at {played}");
    h.get_by_label("pause").click();
    h.run_steps(1);
    let paused = at(&h);
    h.run_steps(10);
    assert_eq!(at(&h), paused, "pause holds the step");
    h.run_steps(2);
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        h.render().unwrap().save(std::path::Path::new(&dir).join("app-mid-edit.png")).unwrap();
    }
    h.get_by_label("back to the room").click();
    h.run_steps(2);
    assert!(h.state().view().overlay().is_none());
}

#[test]
fn a_result_for_a_room_that_changed_meanwhile_is_offered_not_applied() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    type_command(&mut h, "move the desk 20 cm back");
    // While the worker edits, the designer deletes the stool by hand.
    assert!(h.state().edits().busy());
    h.state().send(Command::Edit(editroom::app::edit::Edit::Delete { id: "stool-1".into() }));
    h.run_steps(1);
    assert!(h.state().doc().scene().get("stool-1").is_none());
    let after_delete = h.state().doc().scene().clone();
    wait_for_job(&mut h);
    assert_eq!(h.state().doc().scene(), &after_delete, "the stale result is not applied");
    h.get_by_label("the room changed meanwhile: apply anyway").click();
    h.run_steps(2);
    let desk = h.state().doc().scene().get("desk-1").unwrap().position[2];
    assert!((desk - (after_delete.get("desk-1").unwrap().position[2] - 0.2)).abs() < 1e-5);
    assert!(h.state().doc().scene().get("stool-1").is_none(), "what the designer did meanwhile stays");
}

/// Undo while a command runs shows the parent's branch; the running command stays in view and
/// the node its result makes keeps that command's messages only (the branch's are stored with
/// the nodes they belong to, so nothing is written twice).
#[test]
fn a_command_running_across_an_undo_makes_a_node_with_its_own_messages() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    for cmd in ["move the desk 20 cm back", "remove the stool"] {
        type_command(&mut h, cmd);
        wait_for_job(&mut h);
    }
    type_command(&mut h, "rotate the chair 90 degrees");
    assert!(h.state().edits().busy());
    h.state().send(Command::Undo);
    h.run_steps(2);
    assert_eq!(h.state().doc().history().current_id(), 1);
    let text = chat_text(&h);
    assert!(text.contains("move the desk") && !text.contains("remove the stool") && text.contains("> rotate the chair"), "{text}");
    wait_for_job(&mut h);
    h.get_by_label("the room changed meanwhile: apply anyway").click();
    h.run_steps(2);
    let t = h.state().doc().history();
    assert_eq!((t.len(), t.current_id(), t.node(3).unwrap().parent), (4, 3, Some(1)), "a branch from node 1");
    let own = &t.node(3).unwrap().chat;
    assert!(own.first().is_some_and(|l| l == "> rotate the chair 90 degrees") && !own.iter().any(|l| l.contains("desk")), "{own:?}");
    let branch = t.branch_chat();
    assert_eq!(branch.iter().filter(|l| l.as_str() == "> move the desk 20 cm back").count(), 1, "{branch:?}");
    assert!(h.state().doc().scene().get("stool-1").is_some(), "node 1 still has the stool");
}

#[test]
fn the_chat_names_the_llm_that_planned_and_says_why_it_fell_back() {
    // A real HTTP exchange with a loopback server that answers like an OpenAI-compatible one.
    let answer = r#"{"ops":[{"op":"translate","target":"desk-1","direction":"back","distance":0.2}]}"#;
    let server = Server::start(vec![Reply::content(answer)]);
    let mut h = harness_with(PlannerSetting::Llm(LlmSettings::new(server.url(), "loopback-model")));
    let before = h.state().doc().scene().get("desk-1").unwrap().position;
    type_command(&mut h, "push the desk towards the back wall a little");
    wait_for_job(&mut h);
    let text = chat_text(&h);
    assert!(text.contains("plan (LLM (loopback-model)): translate desk-1 back 0.20 m"), "{text}");
    assert_eq!(server.requests().len(), 1, "one request to the server");
    let after = h.state().doc().scene().get("desk-1").unwrap().position;
    assert!((after[2] - (before[2] - 0.2)).abs() < 1e-5, "{before:?} -> {after:?}");

    // A dead endpoint: the rules planner answers, and the chat says so and why.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let mut h = harness_with(PlannerSetting::Llm(LlmSettings::new(format!("http://127.0.0.1:{port}"), "gone").with_timeout(std::time::Duration::from_secs(2))));
    type_command(&mut h, "move the desk 20 cm back");
    wait_for_job(&mut h);
    let text = chat_text(&h);
    assert!(text.contains("plan (rules (the LLM planner fell back)): translate desk-1 back 0.20 m"), "{text}");
    let entries = h.state().edits().chat.entries().to_vec();
    let notes: Vec<&String> = entries.iter().filter_map(|e| if let Entry::Plan { notes, .. } = e { Some(notes) } else { None }).flatten().collect();
    assert!(notes.iter().any(|n| n.starts_with("LLM planner unavailable (") && n.contains("127.0.0.1")), "{notes:?}");
}

#[test]
fn variants_come_as_pictures_to_pick_from_and_only_the_pick_is_applied() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    // A stool in front of the desk lands on other spots for other seeds (the nightstand beside
    // the wardrobe does not: its variants would be one result); seed 7 for a repeatable test.
    h.state_mut().use_settings_unsaved(editroom::app::settings::Settings { seed: Some(7), ..Default::default() });
    let width = |h: &Harness<'_, EditRoomApp>| h.state().viewport().rect.expect("the 3D view is laid out").width();
    let view_width = width(&h);
    h.get_by_label("x2").click();
    h.run_steps(1);
    assert_eq!(h.state().edits().chat.variants, 2);
    let before = h.state().doc().scene().clone();
    let steps = h.state().doc().history().len();
    // The chat input keeps focus after the click on the control? Ctrl+L brings it back.
    h.key_press_modifiers(Modifiers::COMMAND, Key::L);
    h.run_steps(1);
    type_command(&mut h, "add a stool in front of the desk");
    wait_for_job(&mut h);
    assert_eq!(h.state().doc().scene(), &before, "nothing applied before a pick");
    assert_eq!(h.state().doc().history().len(), steps);
    // Both pictures arrive from the offscreen renderer (bounded wait).
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while h.state().edits().chat.thumbnails() < 2 {
        assert!(std::time::Instant::now() < deadline, "no variant pictures");
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
    }
    h.run_steps(2);
    let text = chat_text(&h);
    assert!(text.contains("2 variants") && text.contains("variant 1 (seed") && text.contains("variant 2 (seed"), "{text}");
    // The cards fit the chat panel: the 3D view keeps its width (four cards: the chat unit test).
    assert!((width(&h) - view_width).abs() < 1.0, "the 3D view went from {view_width} to {} px wide", width(&h));
    // Each card says where its new stool stands, in metres from its nearest piece.
    let cards = h.state().edits().chat.entries().iter().find_map(|e| match e {
        Entry::Result { cards, .. } if !cards.is_empty() => Some(cards.clone()),
        _ => None,
    });
    for card in cards.expect("the variant cards") {
        let line = card.numbers.first().unwrap_or_else(|| panic!("no numbers for variant seed {}: {:?}", card.seed, card.lines));
        assert!(line.starts_with("stool-") && line.contains(" m ") && line.contains(" of "), "{line}");
        assert!(h.query_all_by_label_contains(line).next().is_some(), "the card shows {line}");
    }
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        h.render().unwrap().save(std::path::Path::new(&dir).join("app-variants.png")).unwrap();
    }
    // Hovering a card shows that variant in the 3D view.
    let card = h.get_by_label_contains("variant 2 (seed");
    card.hover();
    h.run_steps(2);
    let shown = h.state().view().overlay().cloned().expect("the hovered variant is shown");
    let added: Vec<_> = shown.scene.objects.iter().filter(|o| before.get(&o.id).is_none()).collect();
    assert_eq!(added.len(), 1, "the hovered variant has the new stool");
    let picked = added[0].clone();
    h.get_by_label_contains("variant 2 (seed").click();
    h.run_steps(3);
    assert_eq!(h.state().doc().scene().get(&picked.id), Some(&picked), "the picked variant is applied");
    assert_eq!(h.state().doc().history().len(), steps + 1, "one history step");
    assert!(h.query_by_label_contains("variant 1 (seed").is_none(), "the other variant is dropped");
    assert_eq!(h.state().edits().chat.thumbnails(), 0);
    assert!((width(&h) - view_width).abs() < 1.0, "a pick gives the width back");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene(), &before);
}

#[test]
fn three_commands_two_undos_a_branch_a_checkout_and_a_compare() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    let mut scenes = vec![h.state().doc().scene().clone()];
    for cmd in ["move the desk 20 cm back", "rotate the chair 90 degrees", "make the wardrobe 10% smaller"] {
        type_command(&mut h, cmd);
        wait_for_job(&mut h);
        scenes.push(h.state().doc().scene().clone());
    }
    let t = h.state().doc().history();
    assert_eq!((t.len(), t.current_id(), t.branches()), (4, 3, 1), "{}", chat_text(&h));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().scene(), &scenes[1]);
    // The chat shows the branch checked out: the first command only.
    let text = chat_text(&h);
    assert!(text.contains("move the desk 20 cm back") && !text.contains("rotate the chair"), "{text}");
    type_command(&mut h, "remove the stool");
    wait_for_job(&mut h);
    let t = h.state().doc().history();
    assert_eq!((t.len(), t.current_id(), t.branches()), (5, 4, 2));
    assert_eq!(t.node(4).unwrap().parent, Some(1), "the fourth command branches from node 1");
    assert_eq!(t.node(4).unwrap().info.command.as_deref(), Some("remove the stool"));
    assert_eq!(t.node(3).unwrap().scene, scenes[3], "the old branch is kept");
    let branch = h.state().doc().scene().clone();

    // The history panel: check out the first branch's last node.
    h.get_by_label("History").click();
    h.run_steps(2);
    h.get_by_label_contains("3 chat: make the wardrobe").click();
    h.run_steps(2);
    assert_eq!(h.state().doc().history().current_id(), 3);
    assert_eq!(h.state().doc().scene(), &scenes[3]);
    assert_eq!(h.state().edits().timeline.len(), 1, "node 3's trace (one exact step: a free scale) is kept");
    // Compare node 3 (A) with node 4 (B): listed, and drawn as ghosts over B.
    let a_buttons: Vec<_> = h.get_all_by_label("A").collect();
    assert_eq!(a_buttons.len(), 5, "one A per node");
    a_buttons[3].click();
    h.run_steps(1);
    let b_buttons: Vec<_> = h.get_all_by_label("B").collect();
    b_buttons[4].click();
    h.run_steps(3);
    assert!(h.query_by_label("From 3 to 4:").is_some());
    // Node 3 has the chair turned 90° and the wardrobe at 0.9 of its size; node 4 has neither.
    assert!(h.query_by_label_contains("chair-1 rotated").is_some());
    let labels: Vec<String> = h.state().view().overlay().map(|o| o.labels.iter().map(|(_, t)| t.clone()).collect()).unwrap_or_default();
    let turned = labels.iter().find(|t| t.starts_with("chair-1 ")).cloned().unwrap_or_default();
    let degrees: f32 = turned.split("rotated ").nth(1).and_then(|r| r.split('°').next()).and_then(|d| d.parse().ok()).unwrap_or(f32::NAN);
    assert!((degrees + 90.0).abs() <= 2.0, "turned back by 90°: {turned:?}");
    assert!(h.query_by_label("stool-1 removed").is_some());
    assert!(h.query_by_label("wardrobe-1 scaled ×1.11").is_some(), "back to its size, 1 / 0.9: {:?}", h.state().view().overlay().map(|o| o.labels.clone()));
    let overlay = h.state().view().overlay().cloned().expect("the comparison is drawn");
    assert_eq!(overlay.scene, branch, "B's room drawn normally");
    assert_eq!(overlay.ghosts.len(), 3, "A's boxes of the three objects that differ");
    if let Some(dir) = std::env::var_os("EDITROOM_TEST_SHOTS") {
        h.render().unwrap().save(std::path::Path::new(&dir).join("app-history-compare.png")).unwrap();
    }
    assert!(h.state().doc().title().contains('●'), "an unsaved project: {}", h.state().doc().title());
    // "again" on node 1 runs its command on node 0 with another seed: a sibling of node 1.
    h.get_by_label("stop comparing").click();
    h.run_steps(2);
    h.get_all_by_label("again").next().expect("a chat node").click();
    h.run_steps(2);
    wait_for_job(&mut h);
    let t = h.state().doc().history();
    assert_eq!((t.len(), t.current_id()), (6, 5), "{}", chat_text(&h));
    let (n1, n5) = (t.node(1).unwrap(), t.node(5).unwrap());
    assert_eq!(n5.parent, Some(0));
    assert_eq!(n5.info.command, n1.info.command);
    assert_ne!(n5.info.seed, n1.info.seed);
}

#[test]
fn settings_are_applied_stored_and_shown_in_their_window() {
    use editroom::app::settings::{Settings, settings_file};
    use egui_kittest::kittest::Queryable;
    let _writing = STORED_SETTINGS.write().unwrap_or_else(|p| p.into_inner());
    let mut h = build_harness(PlannerSetting::Rules);
    /// Removes the settings file however the test ends.
    struct Remove(std::path::PathBuf);
    impl Drop for Remove {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }
    let _remove = Remove(settings_file().expect("a config folder"));
    let s = Settings { variants: 1, seed: Some(42), snap_move: 0.25, layout_steps: Some(6), ..Settings::default() };
    h.state().send(Command::ApplySettings(Box::new(s.clone())));
    h.run_steps(2);
    assert_eq!(h.state().view().snap_steps()[0], 0.25);
    let stored = settings_file().expect("a config folder");
    assert_eq!(Settings::load_from(&stored), (s.clone(), None), "written to the settings file");
    // A fixed seed: the command's result says seed 42; six layout steps are recorded (an add,
    // which the models carry out).
    type_command(&mut h, "add a pendant lamp above the desk");
    wait_for_job(&mut h);
    assert!(chat_text(&h).contains("seed 42"), "{}", chat_text(&h));
    let layout = h.state().edits().timeline.len();
    assert!((15 + 6..=15 + 6 + 2).contains(&layout), "{layout} steps recorded with 15 graph and 6 layout steps");
    // Re-running takes another seed for that job only; the fixed seed stays for the next command.
    h.state().send(Command::Rerun(1));
    h.run_steps(2);
    wait_for_job(&mut h);
    let t = h.state().doc().history();
    assert_eq!((t.len(), t.node(2).unwrap().parent), (3, Some(0)));
    assert_ne!(t.node(2).unwrap().info.seed, Some(42));
    type_command(&mut h, "move the desk 10 cm back");
    wait_for_job(&mut h);
    assert_eq!(h.state().doc().history().current_node().info.seed, Some(42), "the fixed seed is kept");
    // The window opens from the Edit menu on a copy of the settings; Apply keeps them.
    h.get_by_label("Edit").click();
    h.run_steps(3);
    h.get_by_label("Settings…").click();
    h.run_steps(5);
    assert!(h.query_by_label("Apply").is_some(), "the settings window is open");
    h.get_by_label("Apply").click();
    h.run_steps(2);
    assert!(h.query_by_label("Apply").is_none(), "closed after Apply");
    assert_eq!(Settings::load_from(&stored).0, s);
}

#[test]
fn a_saved_project_reopens_with_its_tree_current_node_selection_and_camera() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bedroom.editroom");
    let mut h = harness();
    h.state().send(Command::Edit(editroom::app::edit::Edit::Delete { id: "stool-1".into() }));
    h.run_steps(1);
    h.state().send(Command::Edit(editroom::app::edit::Edit::Delete { id: "wardrobe-1".into() }));
    h.run_steps(1);
    h.state().send(Command::Undo);
    h.state().send(Command::Select(Some("desk-1".into())));
    h.state().send(Command::RenameNode(2, Some("no wardrobe".into())));
    let mut cam = *h.state().view().camera();
    cam.yaw += 0.7;
    cam.distance = 5.5;
    h.state().send(Command::SetCamera(cam));
    h.run_steps(2);
    assert!(h.state().doc().title().contains('●'));
    h.state().send(Command::SaveTo(path.clone()));
    h.run_steps(2);
    assert_eq!(h.state().doc().title(), "bedroom.editroom — EditRoom", "{}", h.state().status_line());
    let saved = h.state().doc().history().clone();

    let mut h2 = harness();
    h2.state().send(Command::Open(Some(path.clone())));
    h2.run_steps(3);
    let t = h2.state().doc().history();
    assert_eq!(t.len(), 3);
    assert_eq!(t.current_id(), 1, "the checked-out node");
    assert_eq!(t.node(2).unwrap().title(), "no wardrobe");
    for (a, b) in saved.nodes().iter().zip(t.nodes()) {
        assert_eq!((&a.scene, &a.info, a.parent), (&b.scene, &b.info, b.parent));
    }
    assert_eq!(h2.state().view().selection(), Some("desk-1"));
    assert_eq!(*h2.state().view().camera(), cam, "the camera exactly");
    assert!(!h2.state().doc().dirty());
    // Redo from node 1 goes to node 2 as it did before the save.
    h2.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h2.run_steps(2);
    assert_eq!(h2.state().doc().history().current_id(), 2);
}

#[test]
fn an_llm_plan_that_removes_unnamed_furniture_waits_for_a_click() {
    use egui_kittest::kittest::Queryable;
    let answer = r#"{"ops":[{"op":"remove","target":"double_bed-1"},{"op":"remove","target":"wardrobe-1"}]}"#;
    let server = Server::start(vec![Reply::content(answer)]);
    let mut h = harness_with(PlannerSetting::Llm(LlmSettings::new(server.url(), "obedient-model")));
    let before = h.state().doc().scene().clone();
    type_command(&mut h, "move the desk 20 cm back");
    wait_for_job(&mut h);
    let text = chat_text(&h);
    assert!(text.contains("removes double_bed-1, which the command does not name") && text.contains("waits for a yes"), "{text}");
    assert_eq!(h.state().doc().scene(), &before, "nothing applied");
    h.get_by_label("apply this plan").click();
    h.run_steps(2);
    wait_for_job(&mut h);
    let after = h.state().doc().scene();
    assert!(after.get("double_bed-1").is_none() && after.get("wardrobe-1").is_none(), "{}", chat_text(&h));
    assert!(h.query_by_label("apply this plan").is_none(), "the button is gone once used");
}

/// File → Open on a Sweet Home 3D home with two rooms asks which; the room opens as a new
/// project; Export to Sweet Home 3D writes it back into the home; Export glTF writes a .glb.
#[test]
fn a_sweet_home_3d_home_opens_asks_for_the_room_and_exports() {
    use egui_kittest::kittest::Queryable;
    let dir = tempfile::tempdir().unwrap();
    let home = dir.path().join("flat.sh3d");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&home).unwrap());
    z.start_file("Home.xml", zip::write::SimpleFileOptions::default()).unwrap();
    std::io::Write::write_all(&mut z, include_str!("data/homes/flat.Home.xml").as_bytes()).unwrap();
    // The living room's sofa has its own model in the home: a tetrahedron.
    z.start_file("sofa.obj", zip::write::SimpleFileOptions::default()).unwrap();
    std::io::Write::write_all(&mut z, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n").unwrap();
    z.finish().unwrap();

    let mut h = harness();
    h.state().send(Command::Open(Some(home.clone())));
    h.run_steps(3);
    let rooms = h.state().room_choice().expect("asks which room").rooms.clone();
    assert_eq!(rooms, ["0 \"Living room\" (28.6 m²)", "1 \"Bedroom\" (13.3 m²)"]);
    h.get_by_label("1 \"Bedroom\" (13.3 m²)").click();
    h.run_steps(4);
    assert!(h.state().room_choice().is_none());
    let ids: Vec<&str> = h.state().doc().scene().objects.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["double_bed-1", "nightstand-1"], "{}", h.state().status_line());
    // flat.Home.xml's bedroom pieces have no models in the file: the catalog's meshes draw them.
    assert!(h.state().doc().scene().objects.iter().all(|o| !o.asset.as_deref().unwrap_or("").starts_with("home:")));
    assert!(h.state().doc().title().contains("flat.sh3d"), "{}", h.state().doc().title());

    let out = dir.path().join("flat-edited.sh3d");
    h.state().send(Command::ExportSh3d(Some(out.clone())));
    h.run_steps(2);
    assert!(h.state().status_line().contains("pieces changed 0, added 0, removed 0, unchanged 2"), "{}", h.state().status_line());
    let back = editroom::interchange::sh3d::open(&out, &Default::default()).unwrap();
    assert_eq!(back.home.rooms.len(), 2, "the other room is kept");
    // The project remembers its home: saved, reopened, exported back into it again.
    let project = dir.path().join("bedroom.editroom");
    h.state().send(Command::SaveTo(project.clone()));
    h.run_steps(2);
    h.state().send(Command::Open(Some(project)));
    h.run_steps(3);
    h.state().send(Command::ExportSh3d(Some(dir.path().join("again.sh3d"))));
    h.run_steps(2);
    assert!(h.state().status_line().contains("room 1 \"Bedroom\": pieces changed 0"), "{}", h.state().status_line());

    // The living room: its sofa is drawn with the home's own model, also after the project is
    // saved and opened again.
    h.state().send(Command::OpenHomeRoom { path: home.clone(), room: 0 });
    h.run_steps(3);
    let sofa_drawn_with = |h: &Harness<'_, EditRoomApp>| {
        let sofa = h.state().doc().scene().get("multi_seat_sofa-1").unwrap().clone();
        let r = h.state().catalog().resolve_object(&sofa);
        (sofa.asset.clone(), r.item, r.mesh.triangle_count())
    };
    let (asset, item, triangles) = sofa_drawn_with(&h);
    assert!(asset.as_deref().is_some_and(|a| a.starts_with("home:") && a.ends_with("flat.sh3d#multi_seat_sofa-1")), "{asset:?}");
    assert_eq!((item, triangles), (asset.clone(), 4));
    let living = dir.path().join("living.editroom");
    h.state().send(Command::SaveTo(living.clone()));
    h.run_steps(2);
    let mut h = harness();
    h.state().send(Command::Open(Some(living)));
    h.run_steps(3);
    assert_eq!(sofa_drawn_with(&h), (asset.clone(), asset, 4), "reopened, the home's model again");

    let glb = dir.path().join("bedroom.glb");
    h.state().send(Command::ExportGlb(Some(glb.clone())));
    h.run_steps(2);
    let boxes = editroom::interchange::glb::read_boxes(&std::fs::read(&glb).unwrap()).unwrap();
    assert_eq!(boxes.len(), h.state().doc().scene().objects.len(), "{}", h.state().status_line());
}

/// Two variants of a command while the designer deletes the stool by hand: the variant picked
/// afterwards brings its nightstand and keeps the deletion.
#[test]
fn a_variant_picked_after_the_room_changed_keeps_the_change() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    h.state_mut().use_settings_unsaved(editroom::app::settings::Settings { seed: Some(7), ..Default::default() });
    h.get_by_label("x2").click();
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::L);
    h.run_steps(1);
    let before = h.state().doc().scene().clone();
    type_command(&mut h, "add a stool in front of the desk");
    assert!(h.state().edits().busy());
    h.state().send(Command::Edit(editroom::app::edit::Edit::Delete { id: "stool-1".into() }));
    h.run_steps(1);
    wait_for_job(&mut h);
    h.get_by_label_contains("variant 2 (seed").click();
    h.run_steps(3);
    let scene = h.state().doc().scene();
    let added: Vec<_> = scene.objects.iter().filter(|o| before.get(&o.id).is_none()).collect();
    assert_eq!(added.len(), 1, "the picked variant's stool is there");
    assert!(scene.get("stool-1").is_none(), "the stool deleted meanwhile stays deleted");
    assert_eq!(scene.objects.len(), before.objects.len());
}

/// Presses at `from`, drags by `by` in ten steps and releases (a drag, not a click).
fn drag(h: &mut Harness<'_, EditRoomApp>, from: Pos2, by: egui::Vec2) {
    h.event(Event::PointerMoved(from));
    h.run_steps(1);
    h.event(Event::PointerButton { pos: from, button: PointerButton::Primary, pressed: true, modifiers: Modifiers::NONE });
    h.run_steps(1);
    for k in 1..=10 {
        h.event(Event::PointerMoved(from + by * (k as f32 / 10.0)));
        h.run_steps(1);
    }
    h.event(Event::PointerButton { pos: from + by, button: PointerButton::Primary, pressed: false, modifiers: Modifiers::NONE });
    h.run_steps(2);
}

#[test]
fn shift_drag_turns_and_ctrl_drag_scales_the_piece_under_the_pointer() {
    let mut h = harness();
    for (mods, turn) in [(Modifiers::SHIFT, true), (Modifiers::COMMAND, false)] {
        let before = h.state().doc().scene().get("desk-1").unwrap().clone();
        let steps = h.state().doc().history().len();
        let at = target(&h, "desk-1");
        h.event(Event::ModifiersChanged(mods));
        drag(&mut h, at + egui::vec2(8.0, 0.0), egui::vec2(-30.0, 50.0));
        h.event(Event::ModifiersChanged(Modifiers::NONE));
        h.run_steps(1);
        let after = h.state().doc().scene().get("desk-1").unwrap().clone();
        let (x, z) = (after.position[0] - before.position[0], after.position[2] - before.position[2]);
        assert!(x.abs() < 1e-4 && z.abs() < 1e-4, "{mods:?}-drag keeps the desk where it stands: moved {x}, {z}");
        if turn {
            assert!((after.yaw - before.yaw).abs() > 1.0 && after.size == before.size, "Shift+drag turns: {} -> {}", before.yaw, after.yaw);
        } else {
            assert!(after.size != before.size && after.yaw == before.yaw, "Ctrl+drag scales: {:?} -> {:?}", before.size, after.size);
        }
        assert_eq!(h.state().doc().history().len(), steps + 1, "one undo step");
    }
}

#[test]
fn a_value_typed_into_the_inspector_is_one_undo_step() {
    use egui_kittest::kittest::{By, Queryable};
    let mut h = harness();
    let desk = target(&h, "desk-1");
    click(&mut h, desk, Modifiers::NONE);
    assert_eq!(h.state().view().selection(), Some("desk-1"));
    let before = h.state().doc().scene().clone();
    let was = before.get("desk-1").unwrap().clone();
    let steps = h.state().doc().history().len();
    // The desk stands at yaw −90° and is 1.2 m wide: the inspector's yaw and width fields.
    let field = |v: f64| By::new().role(egui::accesskit::Role::SpinButton).predicate(move |n| n.numeric_value().is_some_and(|x| (x - v).abs() < 1e-4));
    h.get(field(-90.0)).set_value_accesskit(-45.0);
    h.run_steps(2);
    let now = h.state().doc().scene().get("desk-1").unwrap().clone();
    assert_eq!((now.yaw, now.position, now.size), (-45.0, was.position, was.size), "the yaw typed, nothing else");
    assert_eq!(h.state().doc().history().len(), steps + 1);
    h.get(field(1.2)).set_value_accesskit(1.0);
    h.run_steps(2);
    let now = h.state().doc().scene().get("desk-1").unwrap().clone();
    assert!((now.size[0] - 1.0).abs() < 1e-6 && now.size[1] == was.size[1] && now.size[2] == was.size[2], "{:?}", now.size);
    assert_eq!(h.state().doc().history().len(), steps + 2, "each typed value is one step");
    for _ in 0..2 {
        h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
        h.run_steps(2);
    }
    assert_eq!(h.state().doc().scene(), &before);
}

fn door(h: &Harness<'_, EditRoomApp>) -> editroom::scene::Opening {
    h.state().doc().scene().room.opening("door-1").expect("the bedroom has door-1").clone()
}

#[test]
fn a_door_is_selected_from_the_list_and_by_a_click_edited_in_the_inspector_undone_and_a_window_added() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    h.get_by_label("door-1 (door, 0.80 m wide, wall 3)").click();
    h.run_steps(2);
    assert_eq!(h.state().view().selection(), Some("door-1"));
    assert!(h.query_by_label("door in wall 3 (3.60 m long)").is_some(), "the inspector shows the door");

    // A typed offset is one step, undone in one go.
    let steps = h.state().doc().history().len();
    h.get_by_label("offset").set_value_accesskit(2.2);
    h.run_steps(2);
    assert_eq!(door(&h).offset, 2.2);
    assert_eq!((h.state().doc().history().len(), h.state().doc().history().undo_label()), (steps + 1, Some("move door-1")));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(door(&h).offset, 2.7);

    // An offset off the wall is refused in the rule's words and changes nothing.
    h.get_by_label("offset").set_value_accesskit(3.5);
    h.run_steps(2);
    assert!(h.state().status_line().starts_with("cannot: door-1 runs from 3.10 m to 3.90 m along wall 3"), "{}", h.state().status_line());
    assert_eq!((door(&h).offset, h.state().doc().history().current_id()), (2.7, 0));

    // Dragging the width previews; the release records one "resize" step.
    let width = h.get_by_label("width").rect().center();
    drag(&mut h, width, egui::vec2(20.0, 0.0));
    // 1 cm a point, less the few points the drag needs to start.
    assert!(door(&h).width > 0.9 && door(&h).width <= 1.001, "{}", door(&h).width);
    assert!(!h.state().doc().previewing());
    assert_eq!(h.state().doc().history().undo_label(), Some("resize door-1"));

    // A click on the door in the 3D view selects it.
    h.state().send(Command::Select(None));
    h.run_steps(2);
    let t = h.state().opening_click_targets();
    let p = t.get("door-1").unwrap_or_else(|| panic!("no click target for door-1: {t:?}"));
    let ppp = h.state().viewport().pixels_per_point;
    let at = Pos2::new(p[0] / ppp, p[1] / ppp);
    click(&mut h, at, Modifiers::NONE);
    assert_eq!(h.state().view().selection(), Some("door-1"));

    // Dragging it in the 3D view slides it along its wall (x = −2.2): 0.5 m toward the wall's
    // start (+z) is 0.5 m less offset, one "move" step.
    let cam = *h.state().view().camera();
    let ray = h.state().viewport().ray_at(&cam, at).unwrap();
    let on_wall = ray.at((-2.2 - ray.origin.x) / ray.dir.x);
    let to = h.state().viewport().to_screen(&cam, [on_wall.x, on_wall.y, on_wall.z + 0.5]).unwrap();
    drag(&mut h, at, to - at);
    assert!((door(&h).offset - 2.2).abs() < 0.051, "{}", door(&h).offset);
    assert_eq!(h.state().doc().history().undo_label(), Some("move door-1"));
    // Delete removes the selected door as it does a piece; undo brings it back.
    h.key_press(Key::Delete);
    h.run_steps(2);
    assert!(h.state().doc().scene().room.opening("door-1").is_none());
    assert_eq!((h.state().view().selection(), h.state().doc().history().undo_label()), (None, Some("delete door-1")));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert!((door(&h).offset - 2.2).abs() < 0.051);

    // "Add window" adds one where nothing covers it, selected; undo takes it away.
    h.get_by_label("Add window").click();
    h.run_steps(2);
    let room = &h.state().doc().scene().room;
    assert_eq!((room.openings.len(), h.state().view().selection()), (3, Some("window-2")));
    assert_eq!(h.state().doc().history().undo_label(), Some("add window-2"));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!((h.state().doc().scene().room.openings.len(), h.state().view().selection()), (2, None));
}

#[test]
fn the_problems_panel_lists_a_door_the_wardrobe_blocks_and_the_view_menu_toggles_the_walkway_map() {
    use egui_kittest::kittest::Queryable;
    let mut h = harness();
    assert_eq!(h.state().problems_panel().count(), 0, "{:?}", h.state().problems_panel().problems());
    // The wardrobe moved by hand into door-1's zone (z −1.3 … −0.5 of the left wall, 0.9 m deep).
    let w = h.state().doc().scene().get("wardrobe-1").unwrap().clone();
    let position = [w.position[0], w.position[1], -0.9];
    h.state().send(Command::Edit(editroom::app::edit::Edit::Place { id: w.id.clone(), position, size: w.size, yaw: w.yaw }));
    h.run_steps(2);
    assert!(h.state().problems_panel().count() >= 1);
    assert!(!h.state().problems_panel().is_open());
    // The status bar's count opens the panel; its entry selects the wardrobe.
    h.get_by_label_contains("problem(s)").click();
    // A new window takes a frame to size itself before it shows.
    h.run_steps(3);
    assert!(h.state().problems_panel().is_open());
    h.get_by_label("door-1 blocked by wardrobe-1").click();
    h.run_steps(2);
    assert_eq!(h.state().view().selection(), Some("wardrobe-1"));
    // Undo: the door is free again and the entry goes.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert!(h.query_by_label("door-1 blocked by wardrobe-1").is_none());
    assert_eq!(h.state().problems_panel().count(), 0);

    let before = h.state().view().render();
    assert!(!before.walkways && before.door_arcs);
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Walkway map").click();
    h.run_steps(2);
    assert!(h.state().view().render().walkways);
    if h.query_by_label("Door swing arcs").is_none() {
        h.get_by_label("View").click();
        h.run_steps(2);
    }
    h.get_by_label("Door swing arcs").click();
    h.run_steps(2);
    assert_eq!(h.state().view().render(), editroom::render::RenderOptions { walkways: true, door_arcs: false, ..before });
}
