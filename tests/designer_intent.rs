//! Designer intent (issue 22, item 7a): commands a designer types, on hand-made rooms
//! (`tests/data/intent/*.room.json`), each with the numbers the designer means
//! (`tests/data/intent/cases.json`, written by hand, each case naming its rule).
//!
//! The real binary edits; this file judges the written scene and report with its own small
//! geometry (box corners from position, size and yaw; box-to-box gaps; facing from yaw;
//! point in a footprint), not with EditRoom's relation or collision code, so it is an
//! independent oracle. Conventions (docs/FORMATS.md): metres and degrees; x right, z front,
//! y up; position is the box centre; yaw 0 faces +z and +yaw turns +z toward +x.
//!
//! `INTENT_CASE=substring` runs only the matching cases; `INTENT_JOBS=n` runs n at a time
//! (default 2). Every case's verdict and observed numbers are printed (`--nocapture`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/intent")
}

fn editroom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap()
}

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

// ---------------------------------------------------------------------------------------------
// The oracle's geometry: boxes turned about y, on the floor plane (x, z).

#[derive(Debug, Clone)]
struct Obj {
    id: String,
    category: String,
    pos: [f64; 3],
    size: [f64; 3],
    yaw: f64,
}

type P2 = [f64; 2];

impl Obj {
    fn from_json(v: &Value) -> Obj {
        let arr = |k: &str| -> [f64; 3] {
            let a = v[k].as_array().unwrap_or_else(|| panic!("object without {k}: {v}"));
            [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
        };
        Obj {
            id: v["id"].as_str().unwrap().to_string(),
            category: v["category"].as_str().unwrap().to_string(),
            pos: arr("position"),
            size: arr("size"),
            yaw: v.get("yaw").and_then(Value::as_f64).unwrap_or(0.0),
        }
    }

    fn centre(&self) -> P2 {
        [self.pos[0], self.pos[2]]
    }

    fn bottom(&self) -> f64 {
        self.pos[1] - self.size[1] / 2.0
    }

    fn top(&self) -> f64 {
        self.pos[1] + self.size[1] / 2.0
    }

    /// The unit vector the front (local +z) points along: yaw 0 → +z, yaw 90 → +x.
    fn facing(&self) -> P2 {
        let r = self.yaw.to_radians();
        [r.sin(), r.cos()]
    }

    /// Local (x, z) offset → room (x, z). Local +x is (cos, −sin), local +z is (sin, cos).
    fn to_world(&self, l: P2) -> P2 {
        let r = self.yaw.to_radians();
        let (c, s) = (r.cos(), r.sin());
        [self.pos[0] + l[0] * c + l[1] * s, self.pos[2] - l[0] * s + l[1] * c]
    }

    /// Room (x, z) → the object's own frame (x along its width, z along its depth, +z its front).
    fn to_local(&self, p: P2) -> P2 {
        let r = self.yaw.to_radians();
        let (c, s) = (r.cos(), r.sin());
        let (dx, dz) = (p[0] - self.pos[0], p[1] - self.pos[2]);
        [dx * c - dz * s, dx * s + dz * c]
    }

    fn corners(&self) -> [P2; 4] {
        let (hx, hz) = (self.size[0] / 2.0, self.size[2] / 2.0);
        [[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz]].map(|l| self.to_world(l))
    }

    fn contains(&self, p: P2) -> bool {
        let l = self.to_local(p);
        l[0].abs() <= self.size[0] / 2.0 && l[1].abs() <= self.size[2] / 2.0
    }
}

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn len(a: P2) -> f64 {
    a[0].hypot(a[1])
}

/// Whether two footprints overlap (separating axes: the two edge directions of each box).
fn overlaps(a: &Obj, b: &Obj) -> bool {
    let (ca, cb) = (a.corners(), b.corners());
    for poly in [&ca, &cb] {
        for i in 0..2 {
            let e = sub(poly[i + 1], poly[i]);
            let n = [-e[1], e[0]];
            let n = [n[0] / len(n), n[1] / len(n)];
            let span = |c: &[P2; 4]| c.iter().map(|p| dot(*p, n)).fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
            let ((alo, ahi), (blo, bhi)) = (span(&ca), span(&cb));
            if ahi.min(bhi) - alo.max(blo) <= 1e-9 {
                return false;
            }
        }
    }
    true
}

fn point_segment(p: P2, a: P2, b: P2) -> f64 {
    let ab = sub(b, a);
    let t = (dot(sub(p, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    len(sub(p, [a[0] + t * ab[0], a[1] + t * ab[1]]))
}

/// The horizontal gap between two boxes (0 when their footprints overlap): for two disjoint
/// convex polygons the nearest points include a corner of one of them.
fn gap(a: &Obj, b: &Obj) -> f64 {
    if overlaps(a, b) {
        return 0.0;
    }
    let (ca, cb) = (a.corners(), b.corners());
    let one_way = |p: &[P2; 4], q: &[P2; 4]| p.iter().flat_map(|&v| (0..4).map(move |i| point_segment(v, q[i], q[(i + 1) % 4]))).fold(f64::MAX, f64::min);
    one_way(&ca, &cb).min(one_way(&cb, &ca))
}

/// The angle (degrees) between `who`'s facing and the direction from its centre to `target`'s.
fn facing_error(who: &Obj, target: &Obj) -> f64 {
    let d = sub(target.centre(), who.centre());
    let f = who.facing();
    (dot(f, d) / len(d)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn angle_between(a: P2, b: P2) -> f64 {
    (dot(a, b) / (len(a) * len(b))).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Yaw difference wrapped into [0, 180].
fn yaw_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

// ---------------------------------------------------------------------------------------------
// Scenes as the test reads them.

struct Scene {
    json: Value,
    objects: Vec<Obj>,
}

impl Scene {
    fn new(json: Value) -> Scene {
        let objects = json["objects"].as_array().expect("objects").iter().map(Obj::from_json).collect();
        Scene { json, objects }
    }

    fn get(&self, id: &str) -> Option<&Obj> {
        self.objects.iter().find(|o| o.id == id)
    }

    fn raw(&self, id: &str) -> Option<&Value> {
        self.json["objects"].as_array().unwrap().iter().find(|o| o["id"] == id)
    }

    fn size(&self) -> [f64; 3] {
        let a = self.json["room"]["size"].as_array().unwrap();
        [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
    }
}

/// Equal as the scene format stores numbers (32-bit floats): "bit-identical".
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => (x.as_f64().unwrap() as f32).to_bits() == (y.as_f64().unwrap() as f32).to_bits(),
        (Value::Array(x), Value::Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q)),
        (Value::Object(x), Value::Object(y)) => x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w))),
        _ => a == b,
    }
}

fn is_category(o: &Obj, category: &str) -> bool {
    // "lamp" stands for either hung lamp class.
    if category == "lamp" { matches!(o.category.as_str(), "ceiling_lamp" | "pendant_lamp") } else { o.category == category }
}

// ---------------------------------------------------------------------------------------------
// One case.

/// What a case's run left behind.
struct Run<'a> {
    src: &'a Scene,
    out: Option<Scene>,
    report: Option<Value>,
}

impl Run<'_> {
    fn added(&self, category: &str) -> Vec<&Obj> {
        let out = self.out.as_ref().unwrap();
        out.objects.iter().filter(|o| self.src.get(&o.id).is_none() && is_category(o, category)).collect()
    }

    /// `id` (the object as written) or `new:CATEGORY` (the one object of that class added).
    fn resolve(&self, name: &str) -> Result<&Obj, String> {
        if let Some(category) = name.strip_prefix("new:") {
            let added = self.added(category);
            return match added.as_slice() {
                [one] => Ok(one),
                _ => Err(format!("expected one added {category}, found {}", added.len())),
            };
        }
        self.out.as_ref().unwrap().get(name).ok_or_else(|| format!("{name} is missing from the written scene"))
    }

    fn before(&self, id: &str) -> Result<&Obj, String> {
        self.src.get(id).ok_or_else(|| format!("{id} is not in the room"))
    }

    /// The report's ops that asked for a distance, with it.
    fn requested_distances(&self) -> Vec<(Value, f64)> {
        let Some(r) = &self.report else { return Vec::new() };
        r["ops"].as_array().into_iter().flatten().filter_map(|op| op["requested"]["distance"].as_f64().map(|d| (op.clone(), d))).collect()
    }
}

fn num(c: &Value, k: &str) -> f64 {
    c[k].as_f64().unwrap_or_else(|| panic!("check {c} needs a number `{k}`"))
}

fn text<'a>(c: &'a Value, k: &str) -> &'a str {
    c[k].as_str().unwrap_or_else(|| panic!("check {c} needs a string `{k}`"))
}

/// Runs one check: Ok(observation) when it holds, Err(observation) when not.
fn run_check(c: &Value, run: &Run) -> Result<String, String> {
    let kind = text(c, "check");
    let verdict = |ok: bool, s: String| if ok { Ok(s) } else { Err(s) };
    match kind {
        "faces" => {
            let (who, target) = (run.resolve(text(c, "who"))?, run.resolve(text(c, "target"))?);
            let e = facing_error(who, target);
            verdict(e <= num(c, "max_deg"), format!("{} faces {} {e:.1}° off (≤ {})", who.id, target.id, num(c, "max_deg")))
        }
        "gap" => {
            let (a, b) = (run.resolve(text(c, "a"))?, run.resolve(text(c, "b"))?);
            let g = gap(a, b);
            let (lo, hi) = (num(c, "min"), c["max"].as_f64().unwrap_or(f64::INFINITY));
            verdict(g >= lo - 1e-4 && g <= hi + 1e-4, format!("gap {}–{} {g:.3} m (want {lo}–{})", a.id, b.id, if hi.is_finite() { hi.to_string() } else { "∞".into() }))
        }
        "on_long_axis" => {
            let (who, of) = (run.resolve(text(c, "who"))?, run.resolve(text(c, "of"))?);
            let l = of.to_local(who.centre());
            let (off, along, half) = if of.size[0] >= of.size[2] { (l[1].abs(), l[0].abs(), of.size[0] / 2.0) } else { (l[0].abs(), l[1].abs(), of.size[2] / 2.0) };
            verdict(
                off <= num(c, "max_off") && along > half,
                format!("{} {off:.3} m off {}'s long axis (≤ {}), {along:.3} m along it (end at {half:.3})", who.id, of.id, num(c, "max_off")),
            )
        }
        "centred_over" => {
            let (who, over) = (run.resolve(text(c, "who"))?, run.resolve(text(c, "over"))?);
            let off = len(sub(who.centre(), over.centre()));
            verdict(off <= num(c, "max_off") && over.contains(who.centre()), format!("{} {off:.3} m off {}'s centre (≤ {})", who.id, over.id, num(c, "max_off")))
        }
        "top_at_ceiling" => {
            let who = run.resolve(text(c, "who"))?;
            let h = run.src.size()[1];
            verdict((who.top() - h).abs() <= num(c, "tol"), format!("{} top {:.3} m, ceiling {h} (±{})", who.id, who.top(), num(c, "tol")))
        }
        "bottom_at_least" => {
            let who = run.resolve(text(c, "who"))?;
            verdict(who.bottom() >= num(c, "min") - 1e-4, format!("{} bottom {:.3} m (≥ {})", who.id, who.bottom(), num(c, "min")))
        }
        "clear_above" => {
            let (who, over) = (run.resolve(text(c, "who"))?, run.resolve(text(c, "over"))?);
            let clear = who.bottom() - over.top();
            verdict(clear >= num(c, "min") - 1e-4, format!("{} bottom {:.3} m, {clear:.3} m above {}'s top (≥ {})", who.id, who.bottom(), over.id, num(c, "min")))
        }
        "height_in" => {
            let who = run.resolve(text(c, "who"))?;
            let (lo, hi) = (num(c, "min"), num(c, "max"));
            verdict(who.size[1] >= lo - 1e-3 && who.size[1] <= hi + 1e-3, format!("{} {:.3} m tall (real: {lo}–{hi})", who.id, who.size[1]))
        }
        "lamp_height_real" => {
            let who = run.resolve(text(c, "who"))?;
            let Some(r) = c["ranges"][&who.category].as_array() else {
                return Err(format!("{} is a {}, not a hung lamp", who.id, who.category));
            };
            let (lo, hi) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap());
            verdict(who.size[1] >= lo - 1e-3 && who.size[1] <= hi + 1e-3, format!("{} ({}) {:.3} m tall (real: {lo}–{hi})", who.id, who.category, who.size[1]))
        }
        "against_wall" => {
            let who = run.resolve(text(c, "who"))?;
            let [w, _, d] = run.src.size();
            let xs = who.corners().map(|p| p[0]);
            let zs = who.corners().map(|p| p[1]);
            let min = |v: [f64; 4]| v.iter().copied().fold(f64::MAX, f64::min);
            let max = |v: [f64; 4]| v.iter().copied().fold(f64::MIN, f64::max);
            let (g, inward) = match text(c, "wall") {
                "left" => (min(xs) + w / 2.0, [1.0, 0.0]),
                "right" => (w / 2.0 - max(xs), [-1.0, 0.0]),
                "back" => (min(zs) + d / 2.0, [0.0, 1.0]),
                "front" => (d / 2.0 - max(zs), [0.0, -1.0]),
                other => panic!("unknown wall {other}"),
            };
            let turn = angle_between(who.facing(), inward);
            verdict(
                g >= -1e-3 && g <= num(c, "max_gap") && turn <= num(c, "max_deg"),
                format!("{} {g:.3} m from the {} wall (≤ {}), its back to it {turn:.1}° off (≤ {})", who.id, text(c, "wall"), num(c, "max_gap"), num(c, "max_deg")),
            )
        }
        "each_side" => {
            let of = run.resolve(text(c, "of"))?;
            let added = run.added(text(c, "category"));
            let n = num(c, "count") as usize;
            if added.len() != n {
                return Err(format!("{} {} added, want {n}", added.len(), text(c, "category")));
            }
            let (lo, hi) = (num(c, "min_gap"), num(c, "max_gap"));
            let mut ok = true;
            let mut obs = Vec::new();
            let mut signs = Vec::new();
            for a in &added {
                let (g, l) = (gap(a, of), of.to_local(a.centre()));
                let beside = l[0].abs() >= of.size[0] / 2.0;
                ok &= g >= lo - 1e-4 && g <= hi + 1e-4 && beside;
                signs.push(l[0].signum());
                obs.push(format!("{}: gap {g:.3} m (want {lo}–{hi}), {:.3} m along {}'s width from its centre (beside past {:.3})", a.id, l[0], of.id, of.size[0] / 2.0));
            }
            let spread = signs.iter().any(|&s| s > 0.0) && signs.iter().any(|&s| s < 0.0);
            obs.push(if spread { "one on each side".into() } else { "all on one side".into() });
            verdict(ok && spread, obs.join("; "))
        }
        "nightstands" => {
            let bed = run.resolve(text(c, "of"))?;
            let added = run.added("nightstand");
            let n = num(c, "count") as usize;
            if added.len() != n {
                return Err(format!("{} nightstands added, want {n}", added.len()));
            }
            let (lo, hi, head_tol, yaw_tol) = (num(c, "side_gap_min"), num(c, "side_gap_max"), num(c, "headboard_tol"), num(c, "yaw_tol"));
            let headboard = -bed.size[2] / 2.0;
            let mut ok = true;
            let mut obs = Vec::new();
            let mut signs = Vec::new();
            for ns in &added {
                let l = bed.to_local(ns.centre());
                let g = gap(ns, bed);
                let beside = l[0].abs() >= bed.size[0] / 2.0;
                let back = l[1] - ns.size[2] / 2.0 - headboard;
                let turn = yaw_diff(ns.yaw, bed.yaw);
                ok &= g >= lo - 1e-4 && g <= hi + 1e-4 && beside && back.abs() <= head_tol && turn <= yaw_tol;
                signs.push(l[0].signum());
                obs.push(format!(
                    "{}: {g:.3} m from the bed (want {lo}–{hi}){}, back {back:+.3} m from the headboard line (±{head_tol}), yaw {} vs the bed's {} ({turn:.1}° ≤ {yaw_tol})",
                    ns.id,
                    if beside { "" } else { " NOT beside it" },
                    ns.yaw,
                    bed.yaw
                ));
            }
            let spread = signs.iter().any(|&s| s > 0.0) && signs.iter().any(|&s| s < 0.0);
            obs.push(if spread { "one on each side".into() } else { "both on one side".into() });
            verdict(ok && spread, obs.join("; "))
        }
        "beside" => {
            let (who, of) = (run.resolve(text(c, "who"))?, run.resolve(text(c, "of"))?);
            let l = of.to_local(who.centre());
            verdict(
                l[0].abs() >= of.size[0] / 2.0,
                format!("{} centre at {:+.3} m across / {:+.3} m out of {}'s front (beside: across past ±{:.3})", who.id, l[0], l[1], of.id, of.size[0] / 2.0),
            )
        }
        "moved" | "moved_toward" | "moved_along" | "stays" => {
            let name = text(c, "who");
            let (after, before) = (run.resolve(name)?, run.before(name)?);
            let d = [after.pos[0] - before.pos[0], after.pos[1] - before.pos[1], after.pos[2] - before.pos[2]];
            let same_size = (0..3).all(|i| (after.size[i] - before.size[i]).abs() <= 1e-4);
            let moved = format!("{} moved [{:+.3}, {:+.3}, {:+.3}]", name, d[0], d[1], d[2]);
            let tol = num(c, "tol");
            match kind {
                "moved" => {
                    let by = c["by"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
                    let turn = yaw_diff(after.yaw, before.yaw);
                    let ok = (0..3).all(|i| (d[i] - by[i]).abs() <= tol) && turn <= 0.01 && same_size;
                    verdict(ok, format!("{moved} (want {by:?} ±{tol}), turned {turn:.2}°{}", if same_size { "" } else { ", resized" }))
                }
                "moved_toward" => {
                    let target = run.resolve(text(c, "target"))?;
                    let target_before = run.before(text(c, "target"))?;
                    let closer = gap(before, target_before) - gap(after, target);
                    let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let want = num(c, "distance");
                    let turn = yaw_diff(after.yaw, before.yaw);
                    let ok = (dist - want).abs() <= tol && (closer - want).abs() <= tol && turn <= 0.01 && same_size;
                    verdict(ok, format!("{moved}: {dist:.3} m, {closer:.3} m closer to {} (want {want} ±{tol}), turned {turn:.2}°", target.id))
                }
                "moved_along" => {
                    let dir = c["dir"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
                    let along = d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2];
                    let perp = (0..3).map(|i| (d[i] - along * dir[i]).powi(2)).sum::<f64>().sqrt();
                    let max = num(c, "max");
                    let ok = along >= -tol && along <= max + tol && perp <= tol && yaw_diff(after.yaw, before.yaw) <= 0.01 && same_size;
                    verdict(ok, format!("{moved}: {along:.3} m along {dir:?} (0–{max}), {perp:.3} m off it (≤ {tol})"))
                }
                _ => {
                    let off = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    verdict(off <= tol && same_size, format!("{moved}: {off:.3} m (≤ {tol}){}", if same_size { "" } else { ", resized" }))
                }
            }
        }
        "swapped" => {
            let (an, bn) = (text(c, "a"), text(c, "b"));
            let (a, b, a0, b0) = (run.resolve(an)?, run.resolve(bn)?, run.before(an)?, run.before(bn)?);
            let (ea, eb) = (len(sub(a.centre(), b0.centre())), len(sub(b.centre(), a0.centre())));
            let tol = num(c, "tol");
            let grounded = a.bottom().abs() <= 0.01 && b.bottom().abs() <= 0.01;
            verdict(
                ea <= tol && eb <= tol && grounded,
                format!("{an} {ea:.3} m from {bn}'s old centre, {bn} {eb:.3} m from {an}'s (≤ {tol}); bottoms {:.3}, {:.3}", a.bottom(), b.bottom()),
            )
        }
        "opposite" => {
            let (who, of, past) = (run.resolve(text(c, "who"))?, run.resolve(text(c, "of"))?, run.resolve(text(c, "past"))?);
            let l = of.to_local(who.centre());
            let far = past.corners().iter().map(|&p| of.to_local(p)[1]).fold(f64::MIN, f64::max);
            verdict(
                l[1] > far && l[0].abs() <= of.size[0] / 2.0,
                format!("{} {:+.3} m out of {}'s front (past {}: {far:.3}), {:+.3} m across (within ±{:.3})", who.id, l[1], of.id, past.id, l[0], of.size[0] / 2.0),
            )
        }
        "shortfall_matches" => {
            let name = text(c, "who");
            let (after, before) = (run.resolve(name)?, run.before(name)?);
            let moved = len(sub(after.centre(), before.centre()));
            let ops = run.requested_distances();
            let Some((op, want)) = ops.iter().find(|(op, _)| op["requested"]["target"] == name) else {
                return Err(format!("no op in the report moves {name}"));
            };
            let short = op["shortfall"].as_f64().unwrap_or(f64::NAN);
            let tol = num(c, "tol");
            verdict(
                (want - short - moved).abs() <= tol,
                format!("requested {want} m, moved {moved:.3} m, report's shortfall {short:.3} m (requested − shortfall = moved ±{tol})"),
            )
        }
        "report_distance" => {
            let want = num(c, "value");
            let ops = run.requested_distances();
            if ops.is_empty() {
                return Err(match &run.report {
                    None => "no report".into(),
                    Some(_) => "the report requests no distance".into(),
                });
            }
            let got: Vec<f64> = ops.iter().map(|(_, d)| *d).collect();
            verdict(got.iter().all(|d| (d - want).abs() <= 1e-4), format!("report requests {got:?} m (the command said {want})"))
        }
        other => panic!("unknown check {other}"),
    }
}

/// A case's verdict: what failed, and every number observed.
struct Verdict {
    name: String,
    rule: String,
    code: i32,
    failures: Vec<String>,
    observed: Vec<String>,
}

fn run_case(case: &Value) -> Verdict {
    let name = text(case, "name").to_string();
    let rule = text(case, "rule").to_string();
    let room = data_dir().join(text(case, "room"));
    let src = Scene::new(read_json(&room));
    let dir = tempfile::tempdir().unwrap();
    let (out_path, report_path) = (dir.path().join("out.room.json"), dir.path().join("report.json"));
    let seed = case["seed"].as_u64().unwrap_or(0).to_string();
    let o = editroom(&[
        "edit",
        "--scene",
        room.to_str().unwrap(),
        "--command",
        text(case, "command"),
        "--out",
        out_path.to_str().unwrap(),
        "--report",
        report_path.to_str().unwrap(),
        "--seed",
        seed.as_str(),
    ]);
    let code = o.status.code().unwrap_or(-1);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let mut v = Verdict { name, rule, code, failures: Vec::new(), observed: Vec::new() };
    let fail = |v: &mut Verdict, s: String| v.failures.push(s);

    // The exit code, and what an exit other than 0 leaves.
    let allowed: Vec<i32> = case["exit"].as_array().unwrap().iter().map(|c| c.as_i64().unwrap() as i32).collect();
    if !allowed.contains(&code) {
        fail(&mut v, format!("exit {code}, want one of {allowed:?}"));
    }
    // What the binary said: its op messages, notes and errors (else its last line).
    let lines: Vec<&str> = stderr.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let mut said: Vec<&str> = lines.iter().copied().filter(|l| l.starts_with("op ") || l.starts_with("error") || l.starts_with("note")).collect();
    if said.is_empty() {
        said.extend(lines.last());
    }
    for m in said.iter().rev().take(6).rev() {
        v.observed.push(format!("said: {m}"));
    }
    for want in case["stderr_contains"].as_array().into_iter().flatten() {
        let want = want.as_str().unwrap();
        if !stderr.to_lowercase().contains(&want.to_lowercase()) {
            fail(&mut v, format!("stderr lacks {want:?}"));
        }
    }
    let report = report_path.exists().then(|| read_json(&report_path));
    if code == 0 || code == 3 {
        match &report {
            None => fail(&mut v, "no report written".into()),
            Some(r) => {
                if r["format"] != "editroom-edit-report" {
                    fail(&mut v, format!("report format {}", r["format"]));
                }
                if r["feasible"].as_bool() != Some(code == 0) {
                    fail(&mut v, format!("report feasible {} with exit {code}", r["feasible"]));
                }
            }
        }
    }
    let written = out_path.exists();
    if code != 0 && written {
        fail(&mut v, format!("exit {code} but a scene was written"));
    }
    let out = (code == 0 && written).then(|| Scene::new(read_json(&out_path)));
    if code == 0 && !written {
        fail(&mut v, "exit 0 but no scene written".into());
    }
    let run = Run { src: &src, out, report };

    // Report checks hold whenever there is a report; scene checks need the written scene.
    let scene_free = ["report_distance"];
    for c in case["checks"].as_array().unwrap() {
        let kind = text(c, "check");
        let needs_scene = !scene_free.contains(&kind);
        if (needs_scene && run.out.is_none()) || (!needs_scene && run.report.is_none()) {
            continue;
        }
        match run_check(c, &run) {
            Ok(s) => v.observed.push(format!("ok   {kind}: {s}")),
            Err(s) => {
                v.observed.push(format!("FAIL {kind}: {s}"));
                fail(&mut v, format!("{kind}: {s}"));
            }
        }
    }

    if let Some(out) = &run.out {
        // Nothing else moved, nothing removed, exactly the asked-for pieces added.
        if !same(&out.json["room"], &src.json["room"]) {
            fail(&mut v, "the room (size, floor, openings) changed".into());
        }
        let touched: Vec<&str> = case["touched"].as_array().into_iter().flatten().map(|t| t.as_str().unwrap()).collect();
        for o in &src.objects {
            match out.raw(&o.id) {
                None => fail(&mut v, format!("{} was removed", o.id)),
                Some(after) if !touched.contains(&o.id.as_str()) && !same(after, src.raw(&o.id).unwrap()) => {
                    fail(&mut v, format!("untouched {} changed: {} -> {}", o.id, src.raw(&o.id).unwrap(), after))
                }
                _ => {}
            }
        }
        let want: BTreeMap<String, u64> = case["added"].as_object().into_iter().flatten().map(|(k, n)| (k.clone(), n.as_u64().unwrap())).collect();
        let new: Vec<&Obj> = out.objects.iter().filter(|o| src.get(&o.id).is_none()).collect();
        let listed: Vec<String> = new.iter().map(|o| format!("{} {:?} {:?} yaw {}", o.id, o.pos, o.size, o.yaw)).collect();
        if !listed.is_empty() {
            v.observed.push(format!("added: {}", listed.join("; ")));
        }
        for (category, n) in &want {
            let got = new.iter().filter(|o| is_category(o, category)).count() as u64;
            if got != *n {
                fail(&mut v, format!("{got} {category} added, want {n}"));
            }
        }
        if new.len() as u64 != want.values().sum::<u64>() {
            fail(&mut v, format!("{} objects added ({}), want {}", new.len(), listed.join("; "), want.values().sum::<u64>()));
        }
        for id in &touched {
            if let (Some(a), Some(b)) = (src.get(id), out.get(id)) {
                v.observed.push(format!("{id}: {:?} yaw {} -> {:?} yaw {}", a.pos, a.yaw, b.pos, b.yaw));
            }
        }
        // The written scene is a usable room.
        let check = editroom(&["check", "--strict", out_path.to_str().unwrap()]);
        if !check.status.success() {
            let said = format!("{}{}", String::from_utf8_lossy(&check.stdout), String::from_utf8_lossy(&check.stderr));
            fail(&mut v, format!("check --strict exit {:?}: {}", check.status.code(), said.lines().filter(|l| !l.trim().is_empty()).collect::<Vec<_>>().join(" | ")));
        }
    } else if let Some(r) = &run.report {
        for op in r["ops"].as_array().into_iter().flatten() {
            v.observed.push(format!("report: {} (achieved {})", op["message"], op["achieved"]));
        }
    }
    v
}

fn cases() -> Vec<Value> {
    let doc = read_json(&data_dir().join("cases.json"));
    doc["cases"].as_array().unwrap().clone()
}

#[test]
fn designer_intent_cases() {
    let filter = std::env::var("INTENT_CASE").ok();
    let all = cases();
    let picked: Vec<&Value> = all.iter().filter(|c| filter.as_deref().is_none_or(|f| text(c, "name").contains(f))).collect();
    assert!(!picked.is_empty(), "no case matches INTENT_CASE={filter:?}");
    let jobs = std::env::var("INTENT_JOBS").ok().and_then(|j| j.parse::<usize>().ok()).unwrap_or(2).max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let verdicts = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.min(picked.len()) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(case) = picked.get(i) else { break };
                    let v = run_case(case);
                    verdicts.lock().unwrap().push((i, v));
                }
            });
        }
    });
    let mut verdicts = verdicts.into_inner().unwrap();
    verdicts.sort_by_key(|(i, _)| *i);
    let mut table = String::new();
    for (i, v) in &verdicts {
        let case = picked[*i];
        table += &format!(
            "{} {} [{}] exit {}: {:?}\n",
            if v.failures.is_empty() { "PASS" } else { "FAIL" },
            v.name,
            v.rule,
            v.code,
            text(case, "command")
        );
        for o in &v.observed {
            table += &format!("     {o}\n");
        }
    }
    eprintln!("{table}");
    let failed: Vec<String> = verdicts
        .iter()
        .filter(|(_, v)| !v.failures.is_empty())
        .map(|(_, v)| format!("{} [rule {}]: {}", v.name, v.rule, v.failures.join("; ")))
        .collect();
    assert!(failed.is_empty(), "{} of {} designer-intent cases failed:\n{}", failed.len(), verdicts.len(), failed.join("\n"));
}

/// The rooms are usable as they are, and the cases are well formed.
#[test]
fn intent_rooms_are_usable_and_cases_well_formed() {
    let mut rooms: Vec<PathBuf> = std::fs::read_dir(data_dir()).unwrap().map(|e| e.unwrap().path()).filter(|p| p.to_string_lossy().ends_with(".room.json")).collect();
    rooms.sort();
    assert!((3..=5).contains(&rooms.len()), "{rooms:?}");
    for r in &rooms {
        let o = editroom(&["check", "--strict", r.to_str().unwrap()]);
        assert!(o.status.success(), "{}: {}{}", r.display(), String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    }
    let mut names = std::collections::BTreeSet::new();
    for c in cases() {
        let name = text(&c, "name");
        assert!(names.insert(name.to_string()), "two cases named {name}");
        assert!(!text(&c, "rule").is_empty(), "{name}: no rule");
        assert!(data_dir().join(text(&c, "room")).exists(), "{name}: no room {}", text(&c, "room"));
        assert!(!text(&c, "command").is_empty() && c["exit"].as_array().is_some_and(|e| !e.is_empty()), "{name}");
        let src = Scene::new(read_json(&data_dir().join(text(&c, "room"))));
        for t in c["touched"].as_array().into_iter().flatten() {
            assert!(src.get(t.as_str().unwrap()).is_some(), "{name}: touched {t} is not in the room");
        }
    }
}

/// The oracle reads the hand-made rooms as they were laid out: a check on the oracle itself
/// (its yaw convention, gaps and local frames), with no binary involved.
#[test]
fn the_oracle_reads_the_rooms_as_laid_out() {
    let load = |f: &str| Scene::new(read_json(&data_dir().join(f)));
    let b = load("bedroom_nightstands.room.json");
    let (bed, ns1, ns2, chair, desk, wardrobe) = (
        b.get("double_bed-1").unwrap(),
        b.get("nightstand-1").unwrap(),
        b.get("nightstand-2").unwrap(),
        b.get("chair-1").unwrap(),
        b.get("desk-1").unwrap(),
        b.get("wardrobe-1").unwrap(),
    );
    // The chair (yaw 0) faces the desk (yaw 180) squarely, 0.2 m from it.
    assert!(facing_error(chair, desk) < 0.5, "{}", facing_error(chair, desk));
    assert!((gap(chair, desk) - 0.2).abs() < 1e-3, "{}", gap(chair, desk));
    assert!(facing_error(desk, chair) < 0.5 && facing_error(chair, bed) > 90.0);
    // The nightstands are 5 cm off the bed's sides, backs on the headboard line.
    for ns in [ns1, ns2] {
        assert!((gap(ns, bed) - 0.05).abs() < 1e-3, "{}", gap(ns, bed));
        let l = bed.to_local(ns.centre());
        assert!((l[1] - ns.size[2] / 2.0 + bed.size[2] / 2.0).abs() < 1e-3 && l[0].abs() > bed.size[0] / 2.0, "{l:?}");
    }
    assert!(bed.to_local(ns1.centre())[0] < 0.0 && bed.to_local(ns2.centre())[0] > 0.0);
    // The wardrobe (yaw −90) stands flush against the right wall, facing −x.
    let xs = wardrobe.corners().map(|p| p[0]);
    assert!((xs.iter().copied().fold(f64::MIN, f64::max) - 2.3).abs() < 1e-3, "{xs:?}");
    assert!(angle_between(wardrobe.facing(), [-1.0, 0.0]) < 1e-6);
    let d = load("dining_table_chairs.room.json");
    let table = d.get("dining_table-1").unwrap();
    for i in 1..=4 {
        let c = d.get(&format!("dining_chair-{i}")).unwrap();
        assert!(facing_error(c, table) < 30.0 && (gap(c, table) - 0.15).abs() < 1e-3, "chair {i}: {} {}", facing_error(c, table), gap(c, table));
    }
    let l = load("living_turned.room.json");
    let (sofa, coffee) = (l.get("multi_seat_sofa-1").unwrap(), l.get("coffee_table-1").unwrap());
    assert!(facing_error(sofa, coffee) < 1e-6 && (gap(sofa, coffee) - 0.45).abs() < 1e-3);
    assert!(angle_between(sofa.facing(), [1.0, 0.0]) < 1e-6, "yaw 90 faces +x");
    // Overlap, containment and the wrap of yaw differences.
    assert!(overlaps(table, table) && !overlaps(table, d.get("cabinet-1").unwrap()) && gap(table, table) == 0.0);
    assert!(table.contains(table.centre()) && !table.contains([2.0, 2.0]));
    assert!((yaw_diff(179.0, -179.0) - 2.0).abs() < 1e-9 && (yaw_diff(-90.0, 270.0)).abs() < 1e-9);
}
