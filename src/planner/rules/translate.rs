//! Move clauses: steps in room directions, moves to a place relative to an object, door or
//! window, toward or away from something, against or toward a wall, to the middle of the room,
//! halfway between two things; and the reading of a move clause's arguments.

use super::phrases::{AimTo, Elem, Phrase, RefTo, degree};
use super::space::{axis_gap, dir_yaw, floor_bounds, floor_center, front_relation, head_at, vec_dir, wall_gap, HeadAt};
use super::state::State;
use super::wording::{fmt, round};
use crate::layout::arrange;
use crate::planner::aabb_half;
use crate::planner::lexicon::{Degree, RelKind};
use crate::planner::numbers::Quantity;
use crate::planner::parser::{Item, NpHead, Prep, WallMode};
use crate::planner::PlanError;
use crate::ops::{self, Direction, EditOp};
use crate::scene::graph::Relation;
use crate::scene::{wrap_degrees, Object};

impl State<'_> {
    pub(super) fn moves(&mut self, ids: &[String], args: &[Elem]) -> Result<(), PlanError> {
        let mut m = MoveArgs::read(args)?;
        m.pair_lengths();
        if m.motions.is_empty() {
            let lengths = m.evs.iter().any(|e| matches!(e, Ev::Len(_)));
            let hint = if lengths { " (a distance alone is not enough)" } else { "" };
            return Err(PlanError::NotUnderstood(format!(
                "which way? Say left, right, front or back{hint}, e.g. “move the bed 30 cm to the left”"
            )));
        }
        if let Some(n) = m.unit_note.take() {
            self.note(n);
        }
        let default_step = match degree(args) {
            Some(Degree::Slight) => self.d.small_step,
            Some(Degree::Much) => self.d.big_step,
            None => self.d.step,
        };
        for id in ids {
            for motion in &m.motions {
                self.run_motion(id, motion, default_step)?;
            }
        }
        Ok(())
    }

    fn run_motion(&mut self, id: &str, motion: &Motion, default_step: f32) -> Result<(), PlanError> {
        match motion {
            Motion::Step(d, dist) => self.step_or_default(id, *d, *dist, default_step),
            Motion::Dest { kind, reference, text } => {
                let said = match reference {
                    RefTo::Phrase(p) => format!("{text} {}", p.np.text),
                    _ => text.clone(),
                };
                let r = self.reference_of(reference, text)?;
                self.move_to(id, *kind, &r, text, &said)
            }
            Motion::Between { text, a, b } => self.move_between(id, text, a, b.as_deref()),
            Motion::WallOf { of, mode, away, dist } => {
                let side = self.wall_of(of)?;
                if *away {
                    self.step_or_default(id, side.opposite(), *dist, default_step)
                } else {
                    self.move_wall(id, Some(side), *mode, *dist, default_step)
                }
            }
            Motion::Aim { away, to, dist } => {
                let point = self.aim_point(id, to)?;
                self.move_toward(id, point, *away, *dist, default_step)
            }
            Motion::Wall { side, mode, dist } => self.move_wall(id, *side, *mode, *dist, default_step),
            Motion::Center => self.move_center(id),
        }
    }

    /// A step of `dist` (a negative one goes the other way), or the default step with a note.
    fn step_or_default(&mut self, id: &str, d: Direction, dist: Option<f32>, default: f32) -> Result<(), PlanError> {
        match dist {
            Some(v) if v < 0.0 => self.step(id, d.opposite(), -v),
            Some(v) => self.step(id, d, v),
            None => {
                self.note(format!("no distance given: moved {} m {} (the default step)", fmt(default), d.name()));
                self.step(id, d, default)
            }
        }
    }

    /// Where "toward …"/"away from …" points for a move of `id`.
    fn aim_point(&mut self, id: &str, to: &AimTo) -> Result<Target, PlanError> {
        match to {
            AimTo::Phrase(p) => {
                let r = self.ground_one(p)?;
                if r == id {
                    return Err(PlanError::NotUnderstood("an object cannot move toward itself".into()));
                }
                Ok(Target::Object(r))
            }
            AimTo::Center => Ok(Target::Center),
            AimTo::Missing => {
                Err(PlanError::NotUnderstood("closer to what? e.g. “move the chair closer to the desk”".into()))
            }
            AimTo::Wall(_) | AimTo::WallOf(_) | AimTo::Dir(_) => unreachable!("read as steps and walls by MoveArgs"),
        }
    }

    fn step(&mut self, id: &str, d: Direction, dist: f32) -> Result<(), PlanError> {
        let dist = round(dist, 4);
        if dist <= 0.0 {
            return Err(PlanError::NotUnderstood("the distance must be more than zero".into()));
        }
        self.push(EditOp::Translate { target: id.to_string(), direction: d, distance: dist })?;
        Ok(())
    }

    /// Moves `id` by `dx`, `dz` as up to two translate ops: x first, unless the halfway point
    /// that leaves is taken and the other one is free (each op is judged where it ends).
    pub(super) fn move_by(&mut self, id: &str, dx: f32, dz: f32) -> Result<bool, PlanError> {
        let (dx, dz) = (round(dx, 2), round(dz, 2));
        let x = (dx.abs() >= 0.01).then(|| (if dx < 0.0 { Direction::Left } else { Direction::Right }, dx.abs()));
        let z = (dz.abs() >= 0.01).then(|| (if dz < 0.0 { Direction::Back } else { Direction::Front }, dz.abs()));
        let z_first = x.is_some() && z.is_some() && !self.free_after(id, dx, 0.0) && self.free_after(id, 0.0, dz);
        let steps = if z_first { [z, x] } else { [x, z] };
        for (d, dist) in steps.into_iter().flatten() {
            self.step(id, d, dist)?;
        }
        Ok(x.is_some() || z.is_some())
    }

    /// Whether `id` moved by `dx`, `dz` stands free of the rest of the room.
    fn free_after(&self, id: &str, dx: f32, dz: f32) -> bool {
        let Some(i) = self.scene.objects.iter().position(|o| o.id == id) else { return true };
        let mut o = self.scene.objects[i].clone();
        o.position[0] += dx;
        o.position[2] += dz;
        ops::conflict::is_free(&self.scene, &o, Some(i))
    }


    pub(super) fn move_to(&mut self, id: &str, kind: RelKind, reference: &str, text: &str, said: &str) -> Result<(), PlanError> {
        if id == reference {
            return Err(PlanError::NotUnderstood(format!("an object cannot be moved {text} itself")));
        }
        let o = self.obj(id)?;
        if let Some(opening) = self.opening(reference) {
            return self.move_to_opening(&o, &opening, kind, text, said);
        }
        let r = self.obj(reference)?;
        if self.move_arranged(&o, &r, kind, text)? {
            return Ok(());
        }
        let (ohx, ohz) = aabb_half(&o);
        let (rhx, rhz) = aabb_half(&r);
        let gap = 0.05;
        let (ox, oz) = (o.position[0], o.position[2]);
        let (rx, rz) = (r.position[0], r.position[2]);
        let keep_z = if (oz - rz).abs() <= rhz { oz } else { rz };
        let keep_x = if (ox - rx).abs() <= rhx { ox } else { rx };
        let kind = match kind {
            RelKind::Side | RelKind::Nearest => {
                if ox < rx {
                    RelKind::Left
                } else {
                    RelKind::Right
                }
            }
            RelKind::Facing => match front_relation(&r) {
                Relation::LeftOf => RelKind::Left,
                Relation::RightOf => RelKind::Right,
                Relation::Behind => RelKind::Behind,
                _ => RelKind::Front,
            },
            RelKind::Head => RelKind::Front,
            k => k,
        };
        let (tx, tz) = match kind {
            RelKind::Left => (rx - rhx - gap - ohx, keep_z),
            RelKind::Right => (rx + rhx + gap + ohx, keep_z),
            RelKind::Front => (keep_x, rz + rhz + gap + ohz),
            RelKind::Behind => (keep_x, rz - rhz - gap - ohz),
            RelKind::Above | RelKind::Below => (rx, rz),
            _ => {
                return Err(PlanError::NotUnderstood(format!(
                    "cannot move one object {text}; move it left of or right of instead"
                )));
            }
        };
        if !self.move_by(id, tx - ox, tz - oz)? {
            self.note(format!("{id} is already {text} {reference}; nothing to move"));
        } else {
            self.note(format!("moved {id} {} {reference}", rel_kind_name(kind)));
        }
        Ok(())
    }

    /// "move the chair in front of the desk", "put the stool next to the wardrobe": where the
    /// reference has a front and a placement rule applies (`layout::arrange`), the rule's first
    /// free spot, with the rule's turn. `false` when none applies (then room directions).
    fn move_arranged(&mut self, o: &Object, r: &Object, kind: RelKind, text: &str) -> Result<bool, PlanError> {
        use arrange::{Place, Side};
        if !arrange::has_front(r.category) {
            return Ok(false);
        }
        let local = r.world_to_local_xz([o.position[0], o.position[2]]);
        let (near, far) = if local[0] < 0.0 { (Side::Left, Side::Right) } else { (Side::Right, Side::Left) };
        // "next to": the nearer side, else the other one.
        let sides = match (kind, head_at(r)) {
            (RelKind::Front | RelKind::Facing, _) | (RelKind::Head, HeadAt::Front) => vec![Side::Front],
            (RelKind::Behind, _) => vec![Side::Back],
            (RelKind::Head, HeadAt::FrontAndBack) => vec![Side::Front, Side::Back],
            (RelKind::Side | RelKind::Nearest | RelKind::Head, _) => vec![near, far],
            _ => return Ok(false),
        };
        let mut rest = self.scene.clone();
        rest.objects.retain(|x| x.id != o.id);
        let found = sides.iter().copied().find_map(|side| {
            let place = Place::Side(side);
            let rule = arrange::rule_for(o.category, r, place)?;
            ops::place::place_arranged(&rest, o, r, rule, place, &|_| true).map(|spot| (side, rule, spot))
        });
        let Some((side, rule, spot)) = found else {
            // No rule, or no free spot keeps it: still the reference's own side, straight out
            // from its middle (the editor stops short of what is in the way and says so).
            let side = sides[0];
            let n = side.normal();
            let reach = if matches!(side, Side::Left | Side::Right) { r.size[0] } else { r.size[2] } / 2.0 + 0.05 + o.size[0].max(o.size[2]) / 2.0;
            let p = r.local_to_world_xz([n[0] * reach, n[1] * reach]);
            self.move_by(&o.id, p[0] - o.position[0], p[1] - o.position[2])?;
            self.note(format!("moved {} {text} {} (its {} side); no free spot there keeps a placement rule", o.id, r.id, side.name()));
            return Ok(true);
        };
        self.move_by(&o.id, spot.position[0] - o.position[0], spot.position[2] - o.position[2])?;
        if wrap_degrees(spot.yaw - o.yaw).abs() >= 0.5 {
            self.rotate_one(&o.id, spot.yaw, true)?;
        }
        self.note(format!("moved {} {text} {} (its {} side), placed by the {} rule", o.id, r.id, side.name(), rule.name()));
        Ok(true)
    }

    /// "move the desk under the window", "put the chair next to the door": centred in front of
    /// the opening (past a door's zone) or beside it against its wall (`openings::spot`).
    fn move_to_opening(
        &mut self,
        o: &Object,
        opening: &crate::scene::Opening,
        kind: RelKind,
        text: &str,
        said: &str,
    ) -> Result<(), PlanError> {
        let span = crate::planner::openings::span(&self.scene, opening)?;
        let side =
            crate::planner::openings::side_of(&self.scene, opening, &span, kind, said, Some([o.position[0], o.position[2]]))?;
        let side = crate::planner::openings::fitting_side(&self.scene, opening, &span, side, o);
        let p = crate::planner::openings::spot(&self.scene, opening, &span, side, o);
        let rel = crate::planner::openings::relation(&span, side, false).name();
        let how = match side {
            crate::planner::openings::Side::Into if opening.is_door() => "into the room, past its zone",
            crate::planner::openings::Side::Into => "into the room from it",
            crate::planner::openings::Side::Along(_) => "beside it along its wall",
        };
        if !self.move_by(&o.id, p[0] - o.position[0], p[1] - o.position[2])? {
            self.note(format!("{} is already {text} {}; nothing to move", o.id, opening.id));
        } else {
            self.note(format!("“{said}”: moved {} {rel} {}, {how}", o.id, opening.id));
        }
        Ok(())
    }

    /// "move the chair between the door and the bed": halfway between their centres.
    fn move_between(&mut self, id: &str, text: &str, a: &Phrase, b: Option<&Phrase>) -> Result<(), PlanError> {
        let (ra, rb) = self.between_ends(text, a, b)?;
        if ra.id == id || rb.id == id {
            return Err(PlanError::NotUnderstood(format!("an object cannot be moved {text} itself and another")));
        }
        let o = self.obj(id)?;
        let mid = [(ra.position[0] + rb.position[0]) / 2.0, (ra.position[2] + rb.position[2]) / 2.0];
        if !self.move_by(id, mid[0] - o.position[0], mid[1] - o.position[2])? {
            self.note(format!("{id} is already halfway between {} and {}; nothing to move", ra.id, rb.id));
        } else {
            self.note(format!("moved {id} halfway between {} and {}", ra.id, rb.id));
        }
        Ok(())
    }


    fn move_toward(
        &mut self,
        id: &str,
        to: Target,
        away: bool,
        dist: Option<f32>,
        default: f32,
    ) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let (tx, tz, gap_fn): (f32, f32, Option<Object>) = match &to {
            Target::Object(r) => {
                // A door or window: toward its centre on the wall, stopping before a door's zone.
                let stop = match self.opening(r) {
                    Some(op) => crate::planner::openings::obstacle(&self.scene, &op),
                    None => None,
                };
                let r = self.reference_obj(r)?;
                (r.position[0], r.position[2], Some(stop.unwrap_or(r)))
            }
            Target::Center => {
                let c = floor_center(&self.scene);
                (c[0], c[1], None)
            }
        };
        let (dx, dz) = (tx - o.position[0], tz - o.position[2]);
        if dx.abs() < 1e-4 && dz.abs() < 1e-4 {
            return Err(PlanError::NotUnderstood(format!("{id} is already there")));
        }
        let mut d = if dx.abs() >= dz.abs() {
            if dx < 0.0 { Direction::Left } else { Direction::Right }
        } else if dz < 0.0 {
            Direction::Back
        } else {
            Direction::Front
        };
        if away {
            d = d.opposite();
        }
        let Some(want) = dist else { return self.default_step_toward(id, &o, &to, gap_fn.as_ref(), d, away, [dx, dz], default) };
        // A distance the designer gave is never rewritten: where it cannot be done, the editor
        // stops short and reports the shortfall.
        self.step(id, d, want)
    }

    /// "move the chair toward the bed" with no distance: the default step, cut to the free gap
    /// (5 cm short of touching, or of a door's zone) or to the wall, said in a note.
    #[allow(clippy::too_many_arguments)]
    fn default_step_toward(&mut self, id: &str, o: &Object, to: &Target, gap_to: Option<&Object>, d: Direction, away: bool, delta: [f32; 2], default: f32) -> Result<(), PlanError> {
        let mut want = default;
        if !away {
            let free = match gap_to {
                Some(r) => axis_gap(o, r, d) - 0.05,
                None => if d.vector()[0] != 0.0 { delta[0].abs() } else { delta[1].abs() },
            };
            if free <= 0.01 {
                self.note(format!("{id} is already as close as it can get; nothing to move"));
                return Ok(());
            }
            if want > free {
                let before = match to {
                    Target::Object(r) if self.opening(r).is_some_and(|o| o.is_door()) => format!("{r}'s zone"),
                    _ => "touching".to_string(),
                };
                want = round(free, 2);
                self.note(format!("no distance given: moved {} m {} so {id} stops before {before}", fmt(want), d.name()));
                return self.step(id, d, want);
            }
        } else {
            let wall = wall_gap(&self.scene, o, d);
            if want > wall && wall > 0.01 {
                want = wall;
                self.note(format!("no distance given: moved {} m {} so {id} stays in the room", fmt(want), d.name()));
                return self.step(id, d, want);
            }
        }
        self.note(format!("no distance given: moved {} m {} (the default step)", fmt(want), d.name()));
        self.step(id, d, want)
    }

    /// The wall "the wall with the window" names: the opening's wall, or for furniture the wall
    /// nearest it.
    pub(super) fn wall_of(&mut self, of: &Phrase) -> Result<Direction, PlanError> {
        let id = self.ground_one(of)?;
        if let Some(opening) = self.opening(&id) {
            let span = crate::planner::openings::span(&self.scene, &opening)?;
            let side = crate::planner::openings::wall_direction(&span);
            self.note(format!("the wall with {} is the {} wall", opening.id, side.name()));
            return Ok(side);
        }
        let o = self.obj(&id)?;
        Ok(Direction::ALL
            .into_iter()
            .min_by(|a, b| wall_gap(&self.scene, &o, *a).total_cmp(&wall_gap(&self.scene, &o, *b)))
            .unwrap_or(Direction::Back))
    }

    fn move_wall(
        &mut self,
        id: &str,
        side: Option<Direction>,
        mode: WallMode,
        dist: Option<f32>,
        default: f32,
    ) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let side = match side {
            Some(s) => s,
            None => {
                let best = Direction::ALL
                    .into_iter()
                    .min_by(|a, b| wall_gap(&self.scene, &o, *a).total_cmp(&wall_gap(&self.scene, &o, *b)))
                    .unwrap_or(Direction::Back);
                self.note(format!("the nearest wall to {id} is the {} wall", best.name()));
                best
            }
        };
        if mode == WallMode::Against {
            return self.move_flush(id, side);
        }
        let gap = wall_gap(&self.scene, &o, side);
        let dist = match mode {
            WallMode::Against => gap,
            // A distance given is kept (the editor stops short at the wall and says so); the
            // default step stops at the wall.
            WallMode::Toward => match dist {
                Some(v) => v,
                None => {
                    self.note(format!("no distance given: moved {} m {} (the default step)", fmt(default.min(gap)), side.name()));
                    default.min(gap)
                }
            },
        };
        if dist < 0.01 {
            self.note(format!("{id} is already against the {} wall; nothing to move", side.name()));
            return Ok(());
        }
        self.step(id, side, round(dist, 2))
    }

    /// "put the stool against the left wall": its back to that wall and flush with it (under
    /// 1 cm), at the free spot along the wall nearest its way straight there; straight there
    /// when no spot is free (the editor then says what is in the way). Turned first, in place,
    /// so the move is judged with the footprint it ends with.
    fn move_flush(&mut self, id: &str, side: Direction) -> Result<(), PlanError> {
        let yaw = dir_yaw(side.opposite());
        let o = self.obj(id)?;
        if wrap_degrees(yaw - o.yaw).abs() >= 0.5 {
            self.rotate_one(id, yaw, true)?;
        }
        let o = self.obj(id)?;
        let n = side.vector();
        let gap = (wall_gap(&self.scene, &o, side) * 100.0).floor() / 100.0;
        let along = [n[1].abs(), n[0].abs()];
        let mut rest = self.scene.clone();
        rest.objects.retain(|x| x.id != id);
        let (x0, x1, z0, z1) = floor_bounds(&self.scene);
        let reach = (x1 - x0).max(z1 - z0);
        let at = |off: f32| {
            let mut c = o.clone();
            c.position[0] += n[0] * gap + along[0] * off;
            c.position[2] += n[1] * gap + along[1] * off;
            c
        };
        let off = arrange::offsets(reach, 0.05).into_iter().find(|&off| ops::conflict::is_free(&rest, &at(off), None));
        if gap < 0.01 && off.is_none_or(|f| f == 0.0) {
            self.note(format!("{id} is already against the {} wall; nothing to move", side.name()));
            return Ok(());
        }
        let off = off.unwrap_or_else(|| {
            self.notes.push(format!("no free spot along the {} wall for {id}; moved straight to it", side.name()));
            0.0
        });
        if off != 0.0 {
            self.note(format!("{id} goes to the free stretch of the {} wall, {} m along it from straight ahead", side.name(), fmt(off)));
        }
        let (da, dn) = (round(off, 2), gap);
        let along_dir = if along[0] > 0.0 { if da < 0.0 { Direction::Left } else { Direction::Right } } else if da < 0.0 { Direction::Back } else { Direction::Front };
        // Two moves, in the order whose halfway point is free (each is judged where it ends).
        let mut halfway = o.clone();
        halfway.position[0] += along[0] * da;
        halfway.position[2] += along[1] * da;
        let along_first = ops::conflict::is_free(&rest, &halfway, None);
        let steps = [(along_dir, da.abs()), (side, dn)];
        for (d, dist) in if along_first { steps } else { [steps[1], steps[0]] } {
            if dist >= 0.01 {
                self.step(id, d, dist)?;
            }
        }
        Ok(())
    }

    fn move_center(&mut self, id: &str) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let c = floor_center(&self.scene);
        if !self.move_by(id, c[0] - o.position[0], c[1] - o.position[2])? {
            self.note(format!("{id} is already in the middle of the room"));
        }
        Ok(())
    }
}

enum Target {
    Object(String),
    Center,
}

// ---------------------------------------------------------------------------------------------
// A move clause's arguments: motions in the order typed, and the lengths that go with them.

#[derive(Debug, Clone)]
enum Motion {
    Step(Direction, Option<f32>),
    Dest { kind: RelKind, reference: RefTo, text: String },
    Aim { away: bool, to: AimTo, dist: Option<f32> },
    Wall { side: Option<Direction>, mode: WallMode, dist: Option<f32> },
    /// "between the door and the bed".
    Between { text: String, a: Box<Phrase>, b: Option<Box<Phrase>> },
    /// "against the wall with the window" (`away`: "away from the wall with the window").
    WallOf { of: Box<Phrase>, mode: WallMode, away: bool, dist: Option<f32> },
    Center,
}

/// A direction (the index of its step in the motions) or a length, in the order typed.
#[derive(Debug, Clone, Copy)]
enum Ev {
    Dir(usize),
    Len(f32),
}

#[derive(Debug, Default)]
struct MoveArgs {
    motions: Vec<Motion>,
    evs: Vec<Ev>,
    /// "no unit given: read 40 as centimetres".
    unit_note: Option<String>,
}

impl MoveArgs {
    fn read(args: &[Elem]) -> Result<MoveArgs, PlanError> {
        let has_explicit_dir = args.iter().any(|e| matches!(e, Elem::Item(Item::Dir(_))));
        let mut m = MoveArgs::default();
        for e in args {
            m.read_one(e, has_explicit_dir)?;
        }
        Ok(m)
    }

    fn step(&mut self, d: Direction) {
        self.motions.push(Motion::Step(d, None));
        self.evs.push(Ev::Dir(self.motions.len() - 1));
    }

    fn has_dest(&self) -> bool {
        self.motions.iter().any(|m| matches!(m, Motion::Dest { .. } | Motion::Between { .. }))
    }

    fn read_one(&mut self, e: &Elem, has_explicit_dir: bool) -> Result<(), PlanError> {
        match e {
            Elem::Item(Item::Dir(d)) => self.step(*d),
            Elem::Pos(v) if !has_explicit_dir => {
                if *v == [0.0, 0.0] {
                    self.motions.push(Motion::Center);
                } else if let Some(d) = vec_dir(*v) {
                    self.step(d);
                }
            }
            Elem::Item(Item::Qty(q)) => self.quantity(*q)?,
            Elem::Rel { kind, reference, text, .. } if !self.has_dest() => {
                self.motions.push(Motion::Dest { kind: *kind, reference: reference.clone(), text: text.clone() });
            }
            Elem::PrepNp(Prep::To, p) if !matches!(p.np.head, NpHead::Room) => self.motions.push(Motion::Dest {
                kind: RelKind::Side,
                reference: RefTo::Phrase(Box::new(p.clone())),
                text: format!("to {}", p.np.text),
            }),
            Elem::Aim { face: false, away, to } => self.aim(*away, to),
            Elem::Aim { face: true, .. } => {
                return Err(PlanError::NotUnderstood("to make it face something, say “rotate … to face …”".into()));
            }
            Elem::Item(Item::Wall { side, mode }) => {
                self.motions.push(Motion::Wall { side: *side, mode: *mode, dist: None })
            }
            Elem::WallOf { mode, of } => {
                self.motions.push(Motion::WallOf { of: of.clone(), mode: *mode, away: false, dist: None })
            }
            Elem::Between { text, a, b, .. } if !self.has_dest() => {
                self.motions.push(Motion::Between { text: text.clone(), a: a.clone(), b: b.clone() })
            }
            Elem::Item(Item::Center) => self.motions.push(Motion::Center),
            _ => {}
        }
        Ok(())
    }

    fn quantity(&mut self, q: Quantity) -> Result<(), PlanError> {
        match q {
            Quantity::Length(m) => self.evs.push(Ev::Len(m)),
            Quantity::Bare(v) | Quantity::Fraction(v) => {
                let (m, note) = bare_length(v)?;
                self.unit_note = Some(note);
                self.evs.push(Ev::Len(m));
            }
            Quantity::Angle(_) => {
                return Err(PlanError::NotUnderstood(
                    "a move takes a distance (e.g. 30 cm); to turn the object, say “rotate … 90 degrees”".into(),
                ));
            }
            Quantity::Factor(_) | Quantity::Percent(_) => {
                return Err(PlanError::NotUnderstood(
                    "a move takes a distance (e.g. 30 cm); to resize, say “make … bigger”".into(),
                ));
            }
        }
        Ok(())
    }

    fn aim(&mut self, away: bool, to: &AimTo) {
        match to {
            AimTo::Dir(d) => self.step(if away { d.opposite() } else { *d }),
            AimTo::Wall(side) => self.motions.push(Motion::Wall {
                side: *side,
                mode: if away { WallMode::Against } else { WallMode::Toward },
                dist: None,
            }),
            AimTo::WallOf(of) => {
                self.motions.push(Motion::WallOf { of: of.clone(), mode: WallMode::Toward, away, dist: None })
            }
            to => self.motions.push(Motion::Aim { away, to: to.clone(), dist: None }),
        }
    }

    /// Gives each step its length in the style the command uses ("30 cm left" or "left 30
    /// cm"), and aims and walls the first length no step took.
    fn pair_lengths(&mut self) {
        let dirs: Vec<usize> = (0..self.evs.len()).filter(|&k| matches!(self.evs[k], Ev::Dir(_))).collect();
        let lens: Vec<usize> = (0..self.evs.len()).filter(|&k| matches!(self.evs[k], Ev::Len(_))).collect();
        let mut dist_of: Vec<Option<f32>> = vec![None; self.motions.len()];
        let mut used = vec![false; self.evs.len()];
        if !dirs.is_empty() && !lens.is_empty() {
            if lens[0] < dirs[0] {
                self.pair_prefix(&dirs, &lens, &mut dist_of, &mut used);
            } else {
                self.pair_suffix(&dirs, &lens, &mut dist_of, &mut used);
            }
            self.share_trailing(&dirs, &lens, &mut dist_of);
        }
        let leftover = lens.iter().filter(|&&l| !used[l]).find_map(|&l| len_at(&self.evs, l));
        for (m, motion) in self.motions.iter_mut().enumerate() {
            match motion {
                Motion::Step(_, dist) => *dist = dist_of[m],
                Motion::Aim { dist, .. } | Motion::Wall { dist, .. } | Motion::WallOf { dist, .. } => *dist = leftover,
                _ => {}
            }
        }
    }

    /// "30 cm left and 10 cm back": each length goes to the direction right after it.
    fn pair_prefix(&self, dirs: &[usize], lens: &[usize], dist_of: &mut [Option<f32>], used: &mut [bool]) {
        for &l in lens {
            if let Some(&d) = dirs.iter().find(|&&d| d > l && !dirs.iter().any(|&x| x < d && x > l))
                && let (Ev::Dir(m), Ev::Len(v)) = (self.evs[d], self.evs[l])
                && dist_of[m].is_none()
            {
                dist_of[m] = Some(v);
                used[l] = true;
            }
        }
    }

    /// "left 30 cm and back 10 cm": each direction takes the first length before the next one.
    fn pair_suffix(&self, dirs: &[usize], lens: &[usize], dist_of: &mut [Option<f32>], used: &mut [bool]) {
        for (k, &d) in dirs.iter().enumerate() {
            let next_dir = dirs.get(k + 1).copied().unwrap_or(usize::MAX);
            if let Some(&l) = lens.iter().find(|&&l| l > d && l < next_dir && !used[l])
                && let (Ev::Dir(m), Ev::Len(v)) = (self.evs[d], self.evs[l])
            {
                dist_of[m] = Some(v);
                used[l] = true;
            }
        }
    }

    /// "left and forward by 1 m": one trailing length for every direction.
    fn share_trailing(&self, dirs: &[usize], lens: &[usize], dist_of: &mut [Option<f32>]) {
        if lens.len() != 1 || dirs.len() < 2 || lens[0] <= *dirs.last().unwrap_or(&0) {
            return;
        }
        let Some(v) = len_at(&self.evs, lens[0]) else { return };
        for &d in dirs {
            if let Ev::Dir(m) = self.evs[d] {
                dist_of[m] = Some(v);
            }
        }
    }
}

fn len_at(evs: &[Ev], k: usize) -> Option<f32> {
    if let Ev::Len(v) = evs[k] { Some(v) } else { None }
}

fn bare_length(v: f32) -> Result<(f32, String), PlanError> {
    let a = v.abs();
    if a > 0.0 && a <= 5.0 {
        Ok((v, format!("no unit given: read {} as metres", fmt(v))))
    } else if a > 5.0 && a <= 500.0 {
        Ok((v / 100.0, format!("no unit given: read {} as centimetres", fmt(v))))
    } else {
        Err(PlanError::NotUnderstood(format!("{} is not a distance a room allows; say e.g. “30 cm”", fmt(v))))
    }
}

fn rel_kind_name(k: RelKind) -> &'static str {
    match k {
        RelKind::Left => "left of",
        RelKind::Right => "right of",
        RelKind::Front => "in front of",
        RelKind::Behind => "behind",
        RelKind::Above => "above",
        RelKind::Below => "below",
        _ => "next to",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::rules::fixtures::{plan_in, with_openings};

    fn translate(target: &str, direction: Direction, distance: f32) -> EditOp {
        EditOp::Translate { target: target.into(), direction, distance }
    }

    #[test]
    fn moves_and_turns_relative_to_doors_and_windows() {
        let s = with_openings();
        let ops = |c: &str| plan_in(&s, c).unwrap_or_else(|e| panic!("{c}: {e}")).ops;
        // The chair (x −0.5, z 1.3) is away from the door (x −2, z 1.0) to its right.
        assert_eq!(ops("move the chair away from the door"), [translate("chair-1", Direction::Right, 0.5)]);
        assert_eq!(ops("move the wardrobe toward the door"), [translate("wardrobe-1", Direction::Front, 0.5)]);
        // 3 m would reach into the door's zone (z 0.55 to 1.45): the number asked is kept (the
        // editor stops short before the zone and reports the shortfall); with no number, the
        // default step stops before it.
        let p = plan_in(&s, "move the wardrobe 3 m toward the door").unwrap();
        assert_eq!(p.ops, [translate("wardrobe-1", Direction::Front, 3.0)]);
        // Centred under the window, against the back wall (z −1.8 + 0.05 gap + 0.25).
        assert_eq!(
            ops("move the chair under the window"),
            [translate("chair-1", Direction::Back, 2.8), translate("chair-1", Direction::Right, 0.5)]
        );
        // Beside the door: its front side has 0.35 m of wall, too little for the chair, so behind
        // it; back first, as left first would stop halfway in the door's zone.
        assert_eq!(
            ops("move the chair next to the door"),
            [translate("chair-1", Direction::Back, 1.05), translate("chair-1", Direction::Left, 1.24)]
        );
        assert_eq!(ops("move the chair between the door and the bed"), [translate("chair-1", Direction::Back, 0.65)]);
        assert_eq!(
            ops("push the chair against the wall with the window"),
            [translate("chair-1", Direction::Back, 2.85)]
        );
        // Facing the window: the chair's front (sin yaw, cos yaw) turns to the window's centre.
        let o = ops("turn the chair to face the window");
        let [EditOp::Rotate { target, angle }] = o.as_slice() else { panic!("{o:?}") };
        assert_eq!(target, "chair-1");
        let yaw = angle.to_radians();
        let (front, to) = ([yaw.sin(), yaw.cos()], [0.5f32, -1.79 - 1.3]);
        let cos = (front[0] * to[0] + front[1] * to[1]) / to[0].hypot(to[1]);
        assert!(cos > 0.9999, "{angle}° leaves the chair facing {front:?}, not the window");
    }
}
