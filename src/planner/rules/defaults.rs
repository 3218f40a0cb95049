//! The numbers the rules planner uses where a command gives none (the module docs list them).

/// The numbers a command gets when it gives none.
#[derive(Debug, Clone, PartialEq)]
pub struct Defaults {
    pub step: f32,
    pub small_step: f32,
    pub big_step: f32,
    pub angle: f32,
    pub small_angle: f32,
    pub bigger: f32,
    pub smaller: f32,
    pub slightly_bigger: f32,
    pub slightly_smaller: f32,
    pub much_bigger: f32,
    pub much_smaller: f32,
}

impl Default for Defaults {
    fn default() -> Self {
        Defaults {
            step: 0.5,
            small_step: 0.2,
            big_step: 1.0,
            angle: 90.0,
            small_angle: 15.0,
            bigger: 1.2,
            smaller: 0.8,
            slightly_bigger: 1.1,
            slightly_smaller: 0.9,
            much_bigger: 1.5,
            much_smaller: 0.6,
        }
    }
}
