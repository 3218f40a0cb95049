//! Rotate clauses: by an angle, to a yaw, a half turn, or to face (or face away from) an object,
//! door, window, wall or direction.

use super::phrases::{AimTo, Elem, RefTo, degree};
use super::space::{dir_yaw, floor_center, yaw_to};
use super::state::State;
use super::wording::{fmt, round};
use crate::planner::lexicon::{Degree, RelKind};
use crate::planner::numbers::Quantity;
use crate::planner::parser::{Item, NpHead, Prep};
use crate::planner::PlanError;
use crate::ops::{Direction, EditOp};
use crate::scene::wrap_degrees;

impl State<'_> {
    pub(super) fn rotates(&mut self, ids: &[String], args: &[Elem], flip: bool) -> Result<(), PlanError> {
        let r = RotateArgs::read(args)?;
        if let Some((away, to)) = &r.aim
            && r.angle.is_none()
        {
            for id in ids {
                self.face(id, *away, to)?;
            }
            return Ok(());
        }
        let a = self.rotation_angle(&r, flip, degree(args));
        for id in ids {
            self.rotate_one(id, a, r.absolute)?;
        }
        Ok(())
    }

    /// The angle a rotate clause asks for: as given (clockwise made negative), a half turn for
    /// "around"/"flip", else the default with a note.
    fn rotation_angle(&mut self, r: &RotateArgs, flip: bool, degree: Option<Degree>) -> f32 {
        match r.angle {
            Some(a) if r.sense == Some(-1) && a > 0.0 => -a,
            Some(a) => a,
            None if r.around || flip => 180.0,
            None => {
                let base = if degree == Some(Degree::Slight) { self.d.small_angle } else { self.d.angle };
                let a = if r.sense == Some(-1) { -base } else { base };
                self.note(format!(
                    "no angle given: rotated {}° {} (the default)",
                    fmt(base),
                    if a > 0.0 { "counter-clockwise" } else { "clockwise" }
                ));
                a
            }
        }
    }

    /// Rotates `id` by `a`, or to a yaw of `a` when `absolute` ("rotate it to 90°").
    pub(super) fn rotate_one(&mut self, id: &str, a: f32, absolute: bool) -> Result<(), PlanError> {
        let a = if absolute {
            let o = self.obj(id)?;
            let d = wrap_degrees(a - o.yaw);
            self.note(format!("rotated {id} by {}° to reach a yaw of {}°", fmt(d), fmt(a)));
            d
        } else {
            a
        };
        let a = round(a, 3);
        if a == 0.0 {
            self.note(format!("{id} already has that orientation; nothing to rotate"));
            return Ok(());
        }
        if a.abs() > 360.0 {
            return Err(PlanError::Invalid(format!("rotate angle must be within ±360°, got {}°", fmt(a))));
        }
        self.push(EditOp::Rotate { target: id.to_string(), angle: a })?;
        Ok(())
    }

    fn face(&mut self, id: &str, away: bool, to: &AimTo) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let desired = match to {
            AimTo::Phrase(p) => {
                if matches!(p.np.head, NpHead::Room) {
                    let c = floor_center(&self.scene);
                    yaw_to(&o, c)
                } else {
                    let r = self.ground_one(p)?;
                    if r == id {
                        return Err(PlanError::NotUnderstood("an object cannot face itself".into()));
                    }
                    // A door or window: its centre on the wall.
                    let r = self.reference_obj(&r)?;
                    yaw_to(&o, [r.position[0], r.position[2]])
                }
            }
            AimTo::Center => yaw_to(&o, floor_center(&self.scene)),
            AimTo::Wall(Some(d)) | AimTo::Dir(d) => Some(dir_yaw(*d)),
            AimTo::WallOf(of) => Some(dir_yaw(self.wall_of(of)?)),
            AimTo::Wall(None) => {
                return Err(PlanError::NotUnderstood("face which wall? Say left, right, front or back wall".into()));
            }
            AimTo::Missing => {
                return Err(PlanError::NotUnderstood("face what? e.g. “turn the chair to face the desk”".into()));
            }
        };
        let Some(mut desired) = desired else {
            return Err(PlanError::NotUnderstood(format!("{id} is at that very spot; cannot face it")));
        };
        if away {
            desired += 180.0;
        }
        let delta = round(wrap_degrees(desired - o.yaw), 1);
        if delta.abs() < 0.5 {
            self.note(format!("{id} already faces that way; nothing to rotate"));
            return Ok(());
        }
        self.note(format!("rotated {id} by {}° so it faces {}", fmt(delta), if away { "away" } else { "that way" }));
        self.push(EditOp::Rotate { target: id.to_string(), angle: delta })?;
        Ok(())
    }
}

#[derive(Debug, Default)]
struct RotateArgs {
    angle: Option<f32>,
    /// "rotate it to 90°": a yaw to reach, not an angle to turn by.
    absolute: bool,
    /// +1 counter-clockwise, −1 clockwise.
    sense: Option<i8>,
    around: bool,
    /// What to face ("toward the desk"), and whether away from it.
    aim: Option<(bool, AimTo)>,
}

impl RotateArgs {
    fn read(args: &[Elem]) -> Result<RotateArgs, PlanError> {
        let mut r = RotateArgs::default();
        let mut prev_to = false;
        for e in args {
            match e {
                Elem::Item(Item::Qty(q)) => r.quantity(*q, prev_to)?,
                Elem::Item(Item::Sense(s)) => r.sense = Some(*s),
                Elem::Item(Item::Dir(Direction::Left)) => r.sense = Some(1),
                Elem::Item(Item::Dir(Direction::Right)) => r.sense = Some(-1),
                Elem::Item(Item::Dir(d)) => r.aim = Some((false, AimTo::Dir(*d))),
                Elem::Item(Item::Around) => r.around = true,
                Elem::Aim { away, to, .. } => r.aim = Some((*away, to.clone())),
                Elem::Rel { kind: RelKind::Facing, reference: RefTo::Phrase(p), .. } => {
                    r.aim = Some((false, AimTo::Phrase(p.clone())));
                }
                Elem::PrepNp(Prep::To, p) if r.aim.is_none() => {
                    r.aim = Some((false, AimTo::Phrase(Box::new(p.clone()))));
                }
                Elem::Item(Item::Wall { side, .. }) if r.aim.is_none() => r.aim = Some((false, AimTo::Wall(*side))),
                Elem::WallOf { of, .. } if r.aim.is_none() => r.aim = Some((false, AimTo::WallOf(of.clone()))),
                _ => {}
            }
            prev_to = matches!(e, Elem::Item(Item::Prep(Prep::To)));
        }
        Ok(r)
    }

    fn quantity(&mut self, q: Quantity, after_to: bool) -> Result<(), PlanError> {
        match q {
            Quantity::Angle(a) | Quantity::Bare(a) | Quantity::Fraction(a) => {
                if self.angle.is_none() {
                    self.angle = Some(a);
                    self.absolute = after_to;
                }
                Ok(())
            }
            Quantity::Length(_) => Err(PlanError::NotUnderstood(
                "a rotation takes an angle (e.g. 90 degrees); to move the object, say “move … 30 cm left”".into(),
            )),
            Quantity::Factor(_) | Quantity::Percent(_) => Err(PlanError::NotUnderstood(
                "a rotation takes an angle, e.g. “rotate the chair 45 degrees”".into(),
            )),
        }
    }
}
