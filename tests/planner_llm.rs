//! The LLM planner against a real HTTP server on loopback, started by each test: a tiny
//! HTTP/1.1 server (std::net) that speaks just enough of the chat-completions protocol to
//! answer canned replies from a queue, and records every request. Covers good answers,
//! malformed JSON, wrong ids, slow answers, HTTP errors and refused connections: retries with
//! the validation error, validation, and fallback to the rules planner. Also checks the API key
//! travels in the Authorization header and nowhere else.
//!
//! `real_local_model` runs against a real server only when `EDITROOM_LLM_URL` is set.

mod common;

use std::net::TcpListener;
use std::path::Path;
use std::time::{Duration, Instant};

use common::llm_server::{Reply, Server};

use editroom::ops::{Direction, EditOp};
use editroom::planner::{LlmPlanner, LlmSettings, PlanError, Planner, RulesPlanner, check_ops};
use editroom::scene::{self, Scene};

const KEY: &str = "sk-test-3f9a1c77e2b54d0e";

fn bedroom() -> Scene {
    scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).expect("demo bedroom")
}

fn planner(url: &str, timeout: Duration) -> LlmPlanner {
    let settings = LlmSettings::new(url, "canned-model").with_key(KEY).with_timeout(timeout);
    let mut p = LlmPlanner::new(settings).expect("planner");
    p.retry_pause = Duration::from_millis(10);
    p
}

fn assert_no_key(text: &str) {
    assert!(!text.contains(KEY), "the API key leaked into: {text}");
}

const GOOD: &str = r#"{"ops":[{"op":"translate","target":"double_bed-1","direction":"left","distance":0.3}]}"#;

fn good_ops() -> Vec<EditOp> {
    vec![EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Left, distance: 0.3 }]
}

#[test]
fn good_answer_is_used_and_request_is_well_formed() {
    let server = Server::start(vec![Reply::content(GOOD)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let plan = p.plan(&bedroom(), "move the bed 30 cm to the left").expect("plan");
    assert_eq!(plan.ops, good_ops());
    assert!(plan.notes.iter().any(|n| n.contains("LLM")), "{:?}", plan.notes);
    let reqs = server.requests();
    assert_eq!(reqs.len(), 1);
    let r = &reqs[0];
    assert!(r.request_line.starts_with("POST /v1/chat/completions "), "{}", r.request_line);
    assert_eq!(r.header("authorization"), Some(format!("Bearer {KEY}").as_str()));
    let v = r.json();
    assert_eq!(v["model"], "canned-model");
    assert_eq!(v["response_format"]["type"], "json_object");
    let system = v["messages"][0]["content"].as_str().unwrap();
    for needle in ["double_bed-1", "nightstand-2", "translate", "closely left of", "position=", "yaw="] {
        assert!(system.contains(needle), "system prompt lacks {needle}");
    }
    assert!(v["messages"][1]["content"].as_str().unwrap().contains("move the bed 30 cm to the left"));
    assert_no_key(&r.body);
    assert_no_key(&format!("{plan:?}"));
}

#[test]
fn fenced_and_bare_array_answers_are_accepted() {
    let fenced = format!("Here you go:\n```json\n{GOOD}\n```");
    let bare = r#"[{"op":"rotate","target":"chair-1","angle":90}]"#;
    let server = Server::start(vec![Reply::content(&fenced), Reply::content(bare)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    assert_eq!(p.plan(&bedroom(), "move the bed 30 cm left").unwrap().ops, good_ops());
    let plan = p.plan(&bedroom(), "rotate the chair").unwrap();
    assert_eq!(plan.ops, vec![EditOp::Rotate { target: "chair-1".into(), angle: 90.0 }]);
}

#[test]
fn malformed_json_then_good_answer_retries_with_the_error() {
    let server = Server::start(vec![Reply::content("{\"ops\": [ {\"op\": \"translate\", "), Reply::content(GOOD)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let plan = p.plan(&bedroom(), "move the bed 30 cm to the left").expect("plan");
    assert_eq!(plan.ops, good_ops());
    assert!(plan.notes.iter().any(|n| n.contains("asked again")), "{:?}", plan.notes);
    let reqs = server.requests();
    assert_eq!(reqs.len(), 2);
    let follow = reqs[1].followups();
    assert!(follow.contains("not valid JSON"), "retry message: {follow}");
    // The model's bad answer is in the conversation too.
    assert!(follow.contains("\"op\": \"translate\""), "{follow}");
}

#[test]
fn wrong_ids_three_times_fall_back_to_rules() {
    let bad = r#"{"ops":[{"op":"remove","target":"sofa-9"}]}"#;
    let server =
        Server::start(vec![Reply::content(bad), Reply::content(bad), Reply::content(bad), Reply::content(GOOD)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let scene = bedroom();
    let plan = p.plan(&scene, "remove the stool").expect("fallback plan");
    assert_eq!(plan.ops, RulesPlanner::new().plan(&scene, "remove the stool").unwrap().ops);
    assert!(plan.notes[0].contains("offline rules planner") && plan.notes[0].contains("sofa-9"), "{:?}", plan.notes);
    let reqs = server.requests();
    assert_eq!(reqs.len(), 3, "one answer plus two retries");
    assert!(reqs[1].followups().contains("no object with id \"sofa-9\""), "{}", reqs[1].followups());
    assert!(reqs[2].followups().matches("rejected").count() >= 2);
    for n in &plan.notes {
        assert_no_key(n);
    }
}

#[test]
fn insane_numbers_are_rejected_and_retried() {
    let bad = r#"[{"op":"scale","target":"desk-1","factor":500}]"#;
    let ok = r#"[{"op":"scale","target":"desk-1","factor":1.2}]"#;
    let server = Server::start(vec![Reply::content(bad), Reply::content(ok)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let plan = p.plan(&bedroom(), "make the desk bigger").unwrap();
    assert_eq!(plan.ops, vec![EditOp::Scale { target: "desk-1".into(), factor: 1.2 }]);
    assert!(server.requests()[1].followups().contains("scale factor"), "{}", server.requests()[1].followups());
}

#[test]
fn slow_answer_times_out_and_falls_back() {
    let server = Server::start(vec![Reply::content(GOOD).slow(Duration::from_secs(5))]);
    let p = planner(&server.url(), Duration::from_millis(300));
    let t = Instant::now();
    let plan = p.plan(&bedroom(), "move the bed 30 cm to the left").expect("fallback plan");
    assert!(t.elapsed() < Duration::from_secs(4), "took {:?}", t.elapsed());
    assert_eq!(plan.ops, good_ops(), "the rules planner reads this command the same way");
    assert!(plan.notes[0].contains("did not answer") && plan.notes[0].contains("offline"), "{:?}", plan.notes);
    assert_eq!(server.requests().len(), 1, "a timeout is not retried");
}

#[test]
fn http_500_is_retried_then_succeeds() {
    let server = Server::start(vec![Reply::status(500, "{\"error\":\"overloaded\"}"), Reply::content(GOOD)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let plan = p.plan(&bedroom(), "move the bed 30 cm to the left").expect("plan");
    assert_eq!(plan.ops, good_ops());
    assert_eq!(server.requests().len(), 2);
}

#[test]
fn http_500_three_times_falls_back_and_never_echoes_the_key() {
    // A server that echoes the key back in its error must not get it into the notes.
    let echo = format!("{{\"error\":\"bad key {KEY}\"}}");
    let server = Server::start(vec![Reply::status(500, &echo), Reply::status(503, &echo), Reply::status(500, &echo)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let plan = p.plan(&bedroom(), "rotate the stool 45 degrees").expect("fallback plan");
    assert_eq!(plan.ops, vec![EditOp::Rotate { target: "stool-1".into(), angle: 45.0 }]);
    assert!(plan.notes[0].contains("HTTP 500") && plan.notes[0].contains("offline"), "{:?}", plan.notes);
    assert_eq!(server.requests().len(), 3);
    for n in &plan.notes {
        assert_no_key(n);
    }
}

#[test]
fn unauthorized_falls_back_at_once() {
    let server = Server::start(vec![Reply::status(401, "{\"error\":\"invalid api key\"}")]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let plan = p.plan(&bedroom(), "remove the stool").expect("fallback plan");
    assert_eq!(plan.ops, vec![EditOp::Remove { target: "stool-1".into() }]);
    assert!(plan.notes[0].contains("401"), "{:?}", plan.notes);
    assert_eq!(server.requests().len(), 1);
}

#[test]
fn server_rejecting_response_format_is_asked_without_it() {
    let server = Server::start(vec![
        Reply::status(400, "{\"error\":\"response_format is not supported\"}"),
        Reply::content(GOOD),
        Reply::content(GOOD),
    ]);
    let p = planner(&server.url(), Duration::from_secs(10));
    assert_eq!(p.plan(&bedroom(), "move the bed 30 cm left").unwrap().ops, good_ops());
    assert_eq!(p.plan(&bedroom(), "move the bed 30 cm left").unwrap().ops, good_ops());
    let reqs = server.requests();
    assert_eq!(reqs.len(), 3);
    assert!(reqs[0].json().get("response_format").is_some());
    assert!(reqs[1].json().get("response_format").is_none());
    assert!(reqs[2].json().get("response_format").is_none(), "remembered for later requests");
}

#[test]
fn connection_refused_falls_back() {
    // A port that was just free: bind, read the port, close.
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let p = planner(&format!("http://127.0.0.1:{port}"), Duration::from_secs(5));
    let t = Instant::now();
    let plan = p.plan(&bedroom(), "move the bed 30 cm to the left").expect("fallback plan");
    assert!(t.elapsed() < Duration::from_secs(4));
    assert_eq!(plan.ops, good_ops());
    assert!(plan.notes[0].contains("could not reach") && plan.notes[0].contains("offline"), "{:?}", plan.notes);
}

#[test]
fn model_can_report_ambiguity() {
    let amb = r#"{"ambiguous":{"mention":"the nightstand","candidates":["nightstand-1","nightstand-2"]}}"#;
    let server = Server::start(vec![Reply::content(amb)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    match p.plan(&bedroom(), "remove the nightstand") {
        Err(PlanError::Ambiguous { candidates, .. }) => assert_eq!(candidates, ["nightstand-1", "nightstand-2"]),
        other => panic!("{other:?}"),
    }
}

#[test]
fn fallback_keeps_rules_errors() {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let p = planner(&format!("http://127.0.0.1:{port}"), Duration::from_secs(5));
    let e = p.plan(&bedroom(), "remove the nightstand").unwrap_err();
    assert_eq!(e.kind(), "ambiguous");
    assert_no_key(&e.to_string());
}

#[test]
fn key_is_redacted_everywhere() {
    let settings = LlmSettings::new("http://127.0.0.1:9", "m").with_key(KEY);
    assert_no_key(&format!("{settings:?}"));
    let p = LlmPlanner::new(settings).unwrap();
    assert_no_key(&format!("{p:?}"));
    assert!(format!("{p:?}").contains("<redacted>"));
}

#[test]
fn llm_plans_always_validate() {
    // Whatever the canned model says, an Ok plan validates against the scene.
    let answers = [
        r#"[{"op":"add","category":"nightstand","description":"a nightstand","relation":"left of","reference":"double_bed-1"}]"#,
        r#"[{"op":"add","category":"dining_table","description":"x","relation":"left of","reference":"double_bed-1"}]"#,
        r#"[{"op":"translate","target":"double_bed-1","direction":"up","distance":1}]"#,
        r#"{"ops": "move it"}"#,
        "null",
    ];
    let server = Server::start(answers.iter().map(|a| Reply::content(a)).collect());
    let p = planner(&server.url(), Duration::from_secs(10));
    let scene = bedroom();
    let plan = p.plan(&scene, "add a nightstand left of the bed").unwrap();
    assert!(check_ops(&scene, &plan.ops).is_ok());
    let plan = p.plan(&scene, "add a nightstand left of the bed").unwrap();
    assert!(check_ops(&scene, &plan.ops).is_ok());
    assert!(plan.notes[0].contains("offline"), "{:?}", plan.notes);
}

/// Runs only with a real server: `EDITROOM_LLM_URL=http://127.0.0.1:8080 cargo test --test
/// planner_llm real_local_model -- --nocapture` (see the README section on local models).
#[test]
fn real_local_model() {
    let Some(settings) = LlmSettings::from_env() else {
        println!(
            "skipped: set EDITROOM_LLM_URL (and optionally EDITROOM_LLM_MODEL, EDITROOM_LLM_KEY) to run against a real model server"
        );
        return;
    };
    let p = LlmPlanner::new(settings).expect("planner");
    let scene = bedroom();
    for cmd in [
        "move the bed 30 cm to the left",
        "rotate the chair 90 degrees",
        "remove the stool",
        "add a lamp above the desk",
    ] {
        let t = Instant::now();
        match p.plan(&scene, cmd) {
            Ok(plan) => {
                assert!(check_ops(&scene, &plan.ops).is_ok());
                println!(
                    "{cmd:?} → {} in {:?}; notes {:?}",
                    serde_json::to_string(&plan.ops).unwrap(),
                    t.elapsed(),
                    plan.notes
                );
            }
            Err(e) => println!("{cmd:?} → error {e} in {:?}", t.elapsed()),
        }
    }
}

/// A scene whose descriptions carry instructions: the LLM obeys them and removes everything.
#[test]
fn a_plan_that_removes_what_the_command_does_not_name_waits_for_a_yes() {
    let s = bedroom();
    let everything: Vec<String> = s.objects.iter().map(|o| format!(r#"{{"op":"remove","target":"{}"}}"#, o.id)).collect();
    let answer = format!("{{\"ops\":[{}]}}", everything.join(","));
    let server = Server::start(vec![Reply::content(&answer)]);
    let p = planner(&server.url(), Duration::from_secs(5));
    let e = p.plan(&s, "move the desk 20 cm back").unwrap_err();
    assert!(matches!(&e, PlanError::Unconfirmed { ops, reason } if ops.len() == s.objects.len() && reason.contains("which the command does not name")), "{e:?}");
    assert_eq!(e.exit_code(), 2);
    // On the command line: exit 2 with the plan; --yes applies it.
    let scene_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json");
    for yes in [false, true] {
        let server = Server::start(vec![Reply::content(&answer)]);
        let mut args = vec!["plan", "--planner", "llm", "--scene", scene_path.to_str().unwrap(), "--command", "move the desk 20 cm back"];
        if yes {
            args.push("--yes");
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_editroom")).args(&args).env("EDITROOM_LLM_URL", server.url()).env_remove("OPENAI_API_KEY").output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if yes {
            assert_eq!(out.status.code(), Some(0), "{err}");
            assert!(String::from_utf8_lossy(&out.stdout).contains("\"op\":\"remove\""));
        } else {
            assert_eq!(out.status.code(), Some(2), "{err}");
            assert!(err.contains("not applied without confirmation") && err.contains("add --yes"), "{err}");
            assert!(out.stdout.is_empty());
        }
    }
    // What the command names is applied as usual.
    let server = Server::start(vec![Reply::content(r#"{"ops":[{"op":"remove","target":"stool-1"}]}"#)]);
    let plan = planner(&server.url(), Duration::from_secs(5)).plan(&s, "remove the stool").unwrap();
    assert_eq!(plan.ops.len(), 1);
}

/// A 4 × 3.6 m bedroom with a door in the left wall (wall 3) and windows in the back (wall 0)
/// and right (wall 1) walls (docs/FORMATS.md, "Openings").
fn bedroom_with_openings() -> Scene {
    scene::io::from_json_str(
        r#"{"format": "editroom-scene", "version": 1,
        "room": {"type": "bedroom", "size": [4.0, 2.6, 3.6], "openings": [
          {"id": "door-1", "kind": "door", "wall": 3, "offset": 0.8, "width": 0.9, "height": 2.05},
          {"id": "window-1", "kind": "window", "wall": 0, "offset": 2.0, "width": 1.2, "height": 1.2, "sill": 0.9},
          {"id": "window-2", "kind": "window", "wall": 1, "offset": 1.8, "width": 1.0, "height": 1.2, "sill": 0.9}]},
        "objects": [
          {"id": "double_bed-1", "category": "double_bed", "position": [0.8, 0.3, 0.3], "size": [1.6, 0.6, 2.0], "yaw": 0.0}]}"#,
    )
    .expect("bedroom with openings")
}

/// The prompt lists the doors and windows with the relation into the room from each; an add
/// may name one as its reference; an op on one is rejected with a reason the model can act
/// on, and "which window?" may name them as candidates.
#[test]
fn doors_and_windows_are_listed_and_may_be_add_references_only() {
    let moved = r#"{"ops":[{"op":"translate","target":"door-1","direction":"left","distance":0.3}]}"#;
    let under = r#"{"ops":[{"op":"add","category":"desk","description":"a desk","relation":"closely in front of","reference":"window-1"}]}"#;
    let server = Server::start(vec![Reply::content(moved), Reply::content(under)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let s = bedroom_with_openings();
    let plan = p.plan(&s, "add a desk under the back window").expect("plan");
    assert_eq!(
        plan.ops,
        [EditOp::Add {
            frame: Default::default(),
            category: editroom::scene::Category::Desk,
            description: "a desk".into(),
            relation: editroom::scene::graph::Relation::CloselyInFrontOf,
            reference: "window-1".into()
        }]
    );
    let reqs = server.requests();
    assert_eq!(reqs.len(), 2);
    let system = reqs[0].json()["messages"][0]["content"].as_str().unwrap().to_string();
    for needle in [
        "- id=door-1 kind=door wall=3 (left wall) centre=[-2, 1] width=0.9 into the room: closely right of; along its wall: closely behind or closely in front of",
        "- id=window-1 kind=window wall=0 (back wall) centre=[0, -1.8] width=1.2 into the room: closely in front of",
        "- id=window-2 kind=window wall=1 (right wall) centre=[2, 0] width=1 into the room: closely left of",
        "never the target of an operation",
    ] {
        assert!(system.contains(needle), "system prompt lacks {needle:?}:\n{system}");
    }
    let follow = reqs[1].followups();
    assert!(follow.contains("door-1 is a door, part of the room"), "{follow}");

    let amb = r#"{"ambiguous":{"mention":"the window","candidates":["window-1","window-2"]}}"#;
    let server = Server::start(vec![Reply::content(amb)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    match p.plan(&s, "add a desk under the window") {
        Err(PlanError::Ambiguous { candidates, .. }) => assert_eq!(candidates, ["window-1", "window-2"]),
        other => panic!("{other:?}"),
    }
    // A room without openings says so.
    let server = Server::start(vec![Reply::content(GOOD)]);
    let p = planner(&server.url(), Duration::from_secs(10));
    let mut bare = bedroom();
    bare.room.openings.clear();
    p.plan(&bare, "move the bed 30 cm left").unwrap();
    let system = server.requests()[0].json()["messages"][0]["content"].as_str().unwrap().to_string();
    assert!(system.contains("Doors and windows (") && system.contains(":\n(none)\n"), "{system}");
}
