//! Constraint guidance while the layout is denoised (as PhyScene guides its samples away from
//! collisions, walls and blocked ways): on the guided steps, an added piece's clean estimate is
//! pulled part of the way toward the nearest spot where it keeps its rule or relation, clear
//! of every piece, the walls and the door zones. The pull is the gradient step of
//! `½ d²` (d: the distance to that set, the spots the safety net would choose from), so a
//! sample that already stands as asked is left alone, and the network denoises on from the
//! corrected estimate. The last step is guided too, so the sample it ends with (the edit
//! report's `proposal`) is the guided sample; `moved_from_proposal` measures how much the safety
//! net still had to do, and `editroom eval --no-guide` what the network does without the pull.

use super::layout_diffusion::{BoxNormalizer, LayoutGuide, BOX_DIM};
use std::cell::Cell;

use super::placement::{Pin, Plan, Pull};
use crate::scene::{Object, Scene};

/// Share of the distance to the acceptable spot the first guided step moves the estimate.
pub const PULL: f32 = 0.5;
/// The share the last step moves it: not the whole way, so what the safety net still moves
/// (`moved_from_proposal`) stays a measure and not zero by construction.
pub const PULL_LAST: f32 = 0.8;
/// Guidance starts once this share of the steps has run (the early steps fix the rough
/// layout; pulling pure noise would only drag every sample to the same spot).
pub const START: f32 = 0.4;

/// The guide of one op's layout sample: what pulls the op's new piece (adds) into place.
pub struct AddGuide<'a> {
    plan: &'a Plan,
    scene: &'a Scene,
    normalizer: &'a BoxNormalizer,
    /// The op's target slot.
    slot: usize,
    /// Per candidate, the new piece at its real size (`None`: nothing to guide).
    pieces: Vec<Option<Object>>,
    /// Per candidate: no spot to pull toward was found (searching again each step cost 30 ms).
    nowhere: Vec<Cell<bool>>,
}

impl<'a> AddGuide<'a> {
    /// The guide of an add's candidates (`pins`: one per candidate); `None` for other ops.
    pub fn new(plan: &'a Plan, scene: &'a Scene, normalizer: &'a BoxNormalizer, slot: Option<usize>, pins: &[Pin]) -> Option<AddGuide<'a>> {
        if !matches!(plan.op, crate::ops::EditOp::Add { .. }) {
            return None;
        }
        let pieces: Vec<Option<Object>> = pins.iter().map(|p| if let Pin::Size(n) = p { Some(n.clone()) } else { None }).collect();
        let nowhere = pieces.iter().map(|_| Cell::new(false)).collect();
        pieces.iter().any(Option::is_some).then_some(AddGuide { plan, scene, normalizer, slot: slot?, pieces, nowhere })
    }
}

impl LayoutGuide for AddGuide<'_> {
    fn guides(&self, k: usize, total: usize) -> bool {
        // Every step from START on, the last one included: at the last (t = 0) the network's
        // estimate barely depends on its input, so an unguided last step would throw the
        // guided trajectory away (measured: it jumps 0.2–0.4 m back to the network's own spot).
        k as f32 >= START * total as f32
    }

    fn correct(&self, (k, total): (usize, usize), b: usize, rows: &mut [[f32; BOX_DIM]]) -> bool {
        let (Some(Some(piece)), Some(row)) = (self.pieces.get(b), rows.get_mut(self.slot)) else { return false };
        if self.nowhere[b].get() {
            return false;
        }
        let raw = self.normalizer.denormalize(row);
        let at = [raw[0], raw[2]];
        // Whether a spot cuts anyone off is judged at the last step only (a walkway map per
        // spot tried: 10 ms each, the dearest part of the guidance; the steps before steer by
        // the rule or relation, the pieces, the walls and the door zones).
        let ways = k + 1 == total;
        let to = match self.plan.guide_toward(self.scene, at, piece, ways) {
            Pull::Toward(to) => to,
            Pull::Kept => return false,
            Pull::Nowhere => {
                self.nowhere[b].set(true);
                return false;
            }
        };
        let mut moved = raw;
        let pull = pull_at(k, total);
        moved[0] += pull * (to[0] - at[0]);
        moved[2] += pull * (to[1] - at[1]);
        let n = self.normalizer.normalize(&moved);
        (row[0], row[2]) = (n[0], n[2]);
        true
    }
}

/// The share of the distance step `k` of `total` pulls: [`PULL`] on the first guided step,
/// rising evenly to [`PULL_LAST`] on the last. The network's clean estimate of an added piece
/// comes back to its own spot at every step (measured on the hand-made bedrooms: 0.4–0.9 m from
/// the acceptable spots on each guided step), so what the last step pulls is most of what the
/// guidance does; early, a strong pull would drag every variant to the same spot.
pub fn pull_at(k: usize, total: usize) -> f32 {
    let first = (START * total as f32).ceil();
    let span = (total as f32 - 1.0 - first).max(1.0);
    let t = ((k as f32 - first) / span).clamp(0.0, 1.0);
    PULL + (PULL_LAST - PULL) * t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::EditOp;
    use crate::scene::graph::Relation;
    use crate::scene::{Category, RoomType};

    fn bedroom() -> Scene {
        crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    #[test]
    fn a_sample_in_the_way_is_pulled_toward_a_free_spot_and_one_in_place_is_left_alone() {
        let scene = bedroom();
        let bed = scene.objects.iter().find(|o| o.category == Category::DoubleBed || o.category == Category::SingleBed).unwrap().clone();
        let op = EditOp::Add { frame: Default::default(), category: Category::Nightstand, description: String::new(), relation: Relation::LeftOf, reference: bed.id.clone() };
        let plan = Plan::new(&scene, &op);
        let n = plan.new_object(&scene, None).unwrap();
        let norm = BoxNormalizer::for_room(RoomType::Bedroom);
        let slot = scene.objects.len();
        let guide = AddGuide::new(&plan, &scene, &norm, Some(slot), &[Pin::Size(n.clone())]).unwrap();
        assert!(!guide.guides(0, 15) && !guide.guides(5, 15) && guide.guides(6, 15) && guide.guides(14, 15));
        // The pull rises from half-way on the first guided step to PULL_LAST on the last.
        assert_eq!((pull_at(6, 15), pull_at(14, 15)), (PULL, PULL_LAST));
        assert!(pull_at(10, 15) > PULL && pull_at(10, 15) < PULL_LAST);
        // The estimate in the middle of the bed, on the last step: pulled PULL_LAST of the way
        // toward a spot that holds.
        let mut rows = vec![[0.0; BOX_DIM]; slot + 1];
        let mut o = n.clone();
        o.position = [bed.position[0], n.position[1], bed.position[2]];
        rows[slot] = norm.normalize(&BoxNormalizer::raw_box(&o));
        let Pull::Toward(to) = plan.guide_toward(&scene, [o.position[0], o.position[2]], &n, true) else { panic!("a spot to pull toward") };
        assert!(guide.correct((14, 15), 0, &mut rows));
        let got = norm.denormalize(&rows[slot]);
        let want = [o.position[0] + PULL_LAST * (to[0] - o.position[0]), o.position[2] + PULL_LAST * (to[1] - o.position[2])];
        assert!((got[0] - want[0]).abs() < 1e-3 && (got[2] - want[1]).abs() < 1e-3, "{got:?} vs {want:?}");
        // At the spot itself: nothing to correct.
        let mut at = n.clone();
        at.position = [to[0], n.position[1], to[1]];
        rows[slot] = norm.normalize(&BoxNormalizer::raw_box(&at));
        assert_eq!(plan.guide_toward(&scene, to, &n, true), Pull::Kept);
        assert!(!guide.correct((14, 15), 0, &mut rows));
    }
}
