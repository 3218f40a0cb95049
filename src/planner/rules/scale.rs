//! Scale clauses: a factor, a percentage, a fraction, a length added to one dimension, or the
//! defaults for "bigger"/"smaller" (kept within the real sizes of the piece's class).

use super::phrases::{Elem, degree};
use super::state::State;
use super::wording::{fmt, round};
use crate::planner::lexicon::{self, Degree, ScaleSense};
use crate::planner::numbers::Quantity;
use crate::planner::parser::{Item, Prep};
use crate::planner::PlanError;
use crate::ops::EditOp;

impl State<'_> {
    pub(super) fn scales(&mut self, ids: &[String], args: &[Elem], sense: ScaleSense) -> Result<(), PlanError> {
        let s = ScaleArgs::read(args, sense);
        for id in ids {
            let f = round(self.scale_factor(id, &s)?, 4);
            if f.is_nan() || f <= 0.0 || f == 1.0 {
                return Err(PlanError::Invalid(format!("a scale factor of {} changes nothing", fmt(f))));
            }
            self.push(EditOp::Scale { target: id.clone(), factor: f })?;
        }
        Ok(())
    }

    /// The factor a scale clause gives `id`.
    fn scale_factor(&mut self, id: &str, s: &ScaleArgs) -> Result<f32, PlanError> {
        if let Some(f) = s.fixed {
            return Ok(f);
        }
        let Some((q, to)) = s.qty else {
            let f = self.default_factor(s)?;
            return self.within_real_sizes(id, f);
        };
        Ok(match q {
            Quantity::Factor(f) => {
                if s.as_big && s.sign >= 0 {
                    f
                } else {
                    orient(f, s.sign)
                }
            }
            Quantity::Percent(p) => s.percent(p, to),
            // "half as big" is ×0.5; "a quarter larger", "shrink by a third" change the size by
            // that part: ×1.25, ×2/3.
            Quantity::Fraction(f) if s.as_big => f,
            Quantity::Fraction(f) => s.percent(f * 100.0, to),
            Quantity::Bare(v) => self.bare_factor(v, to, s)?,
            Quantity::Length(l) => self.length_factor(id, l, s)?,
            Quantity::Angle(_) => {
                return Err(PlanError::NotUnderstood("a scale takes a factor (e.g. 1.5 times), not an angle".into()));
            }
        })
    }

    /// A number with no unit: a factor up to 10, a percentage above.
    fn bare_factor(&mut self, v: f32, to: bool, s: &ScaleArgs) -> Result<f32, PlanError> {
        if v > 0.0 && v <= 10.0 {
            Ok(if s.as_big && s.sign >= 0 { v } else { orient(v, s.sign) })
        } else if v > 10.0 && v < 1000.0 {
            self.note(format!("no unit given: read {} as {}%", fmt(v), fmt(v)));
            Ok(s.percent(v, to))
        } else {
            Err(PlanError::NotUnderstood(format!("{} is not a scale factor; say e.g. “1.5 times bigger”", fmt(v))))
        }
    }

    /// "20 cm wider": the uniform factor that adds 20 cm to that dimension.
    fn length_factor(&mut self, id: &str, l: f32, s: &ScaleArgs) -> Result<f32, PlanError> {
        if s.sign == 0 {
            return Err(PlanError::NotUnderstood("bigger or smaller? e.g. “make the desk 20 cm wider”".into()));
        }
        let o = self.obj(id)?;
        let dim = match s.axis {
            lexicon::SizeAxis::Height => o.size[1],
            lexicon::SizeAxis::Width => o.size[0],
            _ => o.size[0].max(o.size[2]),
        };
        let delta = l * s.sign as f32;
        let f = (dim + delta) / dim;
        self.note(format!(
            "scaling is uniform: ×{} changes {id}'s {} m dimension by {} m",
            fmt(round(f, 4)),
            fmt(dim),
            fmt(delta)
        ));
        Ok(f)
    }

    /// "bigger"/"smaller" with no number: the defaults, by degree.
    fn default_factor(&mut self, s: &ScaleArgs) -> Result<f32, PlanError> {
        Ok(match (s.sign, s.degree) {
            (1, Some(Degree::Slight)) => self.default_scale(self.d.slightly_bigger, "slightly bigger"),
            (1, Some(Degree::Much)) => self.default_scale(self.d.much_bigger, "much bigger"),
            (1, None) => self.default_scale(self.d.bigger, "bigger"),
            (-1, Some(Degree::Slight)) => self.default_scale(self.d.slightly_smaller, "slightly smaller"),
            (-1, Some(Degree::Much)) => self.default_scale(self.d.much_smaller, "much smaller"),
            (-1, None) => self.default_scale(self.d.smaller, "smaller"),
            _ => {
                return Err(PlanError::NotUnderstood(
                    "bigger or smaller? e.g. “scale the bed by 1.2” or “make the bed 10% smaller”".into(),
                ));
            }
        })
    }

    /// A default growth ("make the bed bigger") kept within the real sizes of the piece's class
    /// (every extent at most its 95th percentile, `data::sizes`): cut to the largest real size,
    /// said in a note; refused when the piece is already that big. A number the designer gave
    /// is never cut, and a default shrink is not (a smaller piece is what was asked).
    fn within_real_sizes(&mut self, id: &str, f: f32) -> Result<f32, PlanError> {
        let o = self.obj(id)?;
        let Some(real) = crate::data::sizes::sizes_of(o.category).filter(|_| f > 1.0) else { return Ok(f) };
        let cap = (0..3).map(|k| real.p95[k] / o.size[k].max(1e-4)).fold(f32::INFINITY, f32::min);
        if f <= cap {
            return Ok(f);
        }
        let cut = (cap * 100.0).floor() / 100.0;
        if cut < 1.02 {
            return Err(PlanError::Invalid(format!(
                "{id} is already about as big as a real {} comes ({} m); give a factor to scale it anyway, e.g. “make it 10% bigger”",
                o.category.label(),
                o.size.map(fmt).join(" × ")
            )));
        }
        self.note(format!("×{} instead of ×{}: that is the largest real {} (its class's 95th percentile)", fmt(cut), fmt(f), o.category.label()));
        Ok(cut)
    }

    fn default_scale(&mut self, f: f32, what: &str) -> f32 {
        self.note(format!("no factor given: scaled by {} (the default for “{what}”)", fmt(f)));
        f
    }
}

#[derive(Debug)]
struct ScaleArgs {
    /// +1 bigger, −1 smaller, 0 not said.
    sign: i8,
    /// "double", "halve": the verb's own factor.
    fixed: Option<f32>,
    /// The first quantity, and whether "to" came right before it ("scale it to 50%").
    qty: Option<(Quantity, bool)>,
    axis: lexicon::SizeAxis,
    /// "twice as big", "half as big".
    as_big: bool,
    degree: Option<Degree>,
}

impl ScaleArgs {
    fn read(args: &[Elem], sense: ScaleSense) -> ScaleArgs {
        let mut s = ScaleArgs {
            sign: match sense {
                ScaleSense::Bigger => 1,
                ScaleSense::Smaller => -1,
                _ => 0,
            },
            fixed: if let ScaleSense::Fixed(f) = sense { Some(f) } else { None },
            qty: None,
            axis: lexicon::SizeAxis::Volume,
            as_big: args.iter().any(|e| matches!(e, Elem::Item(Item::AsBig(_)))),
            degree: degree(args),
        };
        let mut prev_to = false;
        for e in args {
            s.read_one(e, prev_to);
            prev_to = matches!(e, Elem::Item(Item::Prep(Prep::To)));
        }
        s
    }

    fn read_one(&mut self, e: &Elem, prev_to: bool) {
        match e {
            Elem::Item(Item::Comp { sign, axis }) => {
                self.sign = *sign;
                self.axis = *axis;
            }
            Elem::Item(Item::AsBig(s)) if *s < 0 => self.sign = -1,
            Elem::Item(Item::Vertical(w)) => {
                let up = matches!(w.as_str(), "up" | "upward" | "upwards" | "higher" | "raise" | "lift");
                self.sign = if up { 1 } else { -1 };
            }
            Elem::Item(Item::Qty(q)) if self.qty.is_none() => self.qty = Some((*q, prev_to)),
            Elem::Item(Item::Unknown(w)) => {
                if let Some((a, s)) = lexicon::size_word(w) {
                    self.sign = s;
                    self.axis = a;
                }
            }
            _ => {}
        }
    }

    /// `p` percent: of the size after "to" or with no sense, else added or taken away.
    fn percent(&self, p: f32, to: bool) -> f32 {
        if to || self.sign == 0 { p / 100.0 } else { 1.0 + self.sign as f32 * p / 100.0 }
    }
}

fn orient(f: f32, sign: i8) -> f32 {
    if (sign < 0 && f > 1.0) || (sign > 0 && f < 1.0 && f > 0.0) { 1.0 / f } else { f }
}
