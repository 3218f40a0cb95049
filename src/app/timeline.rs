//! The denoising timeline under the 3D view: every recorded step of the last edit (graph steps,
//! then layout steps, per op), played, paused, stepped (`,` and `.`) or scrubbed, with the
//! stage, step and noise level, and a small plot of how far each edited object is from where
//! it ended at each step. While a job runs it follows the live step. [`overlay`] turns a step
//! into what the 3D view draws.

use egui::{Color32, RichText, Stroke};

use crate::model::editor::TraceStep;
use crate::render::GhostBox;
use crate::scene::{Object, Scene};

/// The settle plot's height (points).
const PLOT_HEIGHT: f32 = 44.0;
/// Seconds per step when playing.
const PLAY_STEP_S: f64 = 0.12;

#[derive(Default)]
pub struct Timeline {
    source: Option<Scene>,
    steps: Vec<(usize, TraceStep)>,
    pos: usize,
    playing: bool,
    last_tick: f64,
    /// A job is running: show its latest step.
    live: bool,
    /// The designer is looking at a recorded step (played, stepped or scrubbed).
    viewing: bool,
}

/// What the 3D view draws for one step: the objects drawn normally, translucent boxes, and
/// labels at points ("?" on a node whose class is still masked).
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    pub scene: Scene,
    pub ghosts: Vec<GhostBox>,
    pub labels: Vec<([f32; 3], String)>,
}

fn same_box(a: &Object, b: &Object) -> bool {
    a.category == b.category && a.position == b.position && a.size == b.size && a.yaw == b.yaw
}

/// The overlay of `step` over the edit's `source` scene. Graph steps: every node as a
/// category-coloured translucent box at its source pose, masked ones grey with a "?". Layout
/// steps: the objects the step leaves as they were drawn normally; every generated box at the
/// model's estimate x̂0, with x_t as a fainter ghost.
pub fn overlay(source: &Scene, step: &TraceStep) -> Overlay {
    let mut out = Overlay { scene: Scene { objects: Vec::new(), ..source.clone() }, ghosts: Vec::new(), labels: Vec::new() };
    if step.stage == "graph" {
        for o in &step.scene.objects {
            out.ghosts.push(GhostBox::of(o, 0.45));
        }
        for id in &step.masked {
            if let Some(o) = source.get(id) {
                out.ghosts.push(GhostBox { position: o.position, size: o.size, yaw: o.yaw, color: [0.55, 0.55, 0.55, 0.5] });
                out.labels.push(([o.position[0], o.top() + 0.1, o.position[2]], "?".into()));
            }
        }
        return out;
    }
    let predicted = step.predicted.as_ref().unwrap_or(&step.scene);
    for o in &step.scene.objects {
        match source.get(&o.id) {
            Some(s) if same_box(s, o) => out.scene.objects.push(s.clone()),
            _ => {
                out.ghosts.push(GhostBox::of(o, 0.2));
                if let Some(p) = predicted.get(&o.id) {
                    out.ghosts.push(GhostBox::of(p, 0.6));
                }
            }
        }
    }
    out
}

/// Per generated object, its distance (metres, on the floor) at each step from where it ended.
pub fn settle_curves(steps: &[(usize, TraceStep)]) -> Vec<(String, Vec<f32>)> {
    let layout: Vec<&TraceStep> = steps.iter().filter(|(_, s)| s.stage == "layout").map(|(_, s)| s).collect();
    let Some(last) = layout.last() else { return Vec::new() };
    let first = layout[0];
    let moving: Vec<&Object> = last.scene.objects.iter().filter(|o| first.scene.get(&o.id).is_none_or(|f| !same_box(f, o)) || first.predicted.as_ref().is_some_and(|p| p.get(&o.id).is_some_and(|f| !same_box(f, o)))).collect();
    moving
        .iter()
        .map(|end| {
            let d = layout
                .iter()
                .map(|s| s.predicted.as_ref().unwrap_or(&s.scene).get(&end.id).map_or(0.0, |o| ((o.position[0] - end.position[0]).powi(2) + (o.position[2] - end.position[2]).powi(2)).sqrt()))
                .collect();
            (end.id.clone(), d)
        })
        .collect()
}

impl Timeline {
    /// A job started from `source`: follow its live steps.
    pub fn start(&mut self, source: Scene) {
        *self = Timeline { source: Some(source), live: true, ..Default::default() };
    }

    /// The live step of the running job.
    pub fn live_step(&mut self, op: usize, step: TraceStep) {
        if self.live {
            self.steps.push((op, step));
            self.pos = self.steps.len() - 1;
        }
    }

    /// The job ended: keep its whole trace for scrubbing; the view returns to real meshes.
    pub fn finish(&mut self, steps: Vec<(usize, TraceStep)>) {
        self.live = false;
        self.viewing = false;
        self.playing = false;
        if !steps.is_empty() {
            self.steps = steps;
        }
        self.pos = self.steps.len().saturating_sub(1);
    }

    /// A kept trace of an earlier edit (its history node was checked out), ready to scrub.
    pub fn load(&mut self, source: Scene, steps: Vec<(usize, TraceStep)>) {
        let pos = steps.len().saturating_sub(1);
        *self = Timeline { source: Some(source), steps, pos, ..Default::default() };
    }

    /// The job failed or was cancelled: nothing to show.
    pub fn abandon(&mut self) {
        *self = Timeline::default();
    }

    pub fn len(&self) -> usize {
        self.steps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The step the 3D view shows now, if any (live, or looked at).
    pub fn shown(&self) -> Option<Overlay> {
        if !(self.live || self.viewing) {
            return None;
        }
        let (src, (_, step)) = (self.source.as_ref()?, self.steps.get(self.pos)?);
        Some(overlay(src, step))
    }

    /// Which step: `(stage, step, total, noise)`.
    pub fn position(&self) -> Option<(&'static str, usize, usize, f32)> {
        self.steps.get(self.pos).map(|(_, s)| (s.stage, s.step, s.total, s.noise))
    }

    pub fn step_by(&mut self, d: i64) {
        if self.steps.is_empty() || self.live {
            return;
        }
        self.viewing = true;
        self.playing = false;
        self.pos = (self.pos as i64 + d).clamp(0, self.steps.len() as i64 - 1) as usize;
    }

    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let now = ui.input(|i| i.time);
        if self.playing && now - self.last_tick >= PLAY_STEP_S {
            self.last_tick = now;
            if self.pos + 1 < self.steps.len() {
                self.pos += 1;
            } else {
                self.playing = false;
            }
        }
        if self.playing {
            ui.ctx().request_repaint_after(std::time::Duration::from_secs_f64(PLAY_STEP_S));
        }
        ui.horizontal(|ui| {
            let idle = !self.live && !self.steps.is_empty();
            if ui.add_enabled(idle, egui::Button::new("|<")).on_hover_text("first step").clicked() {
                self.step_by(-(self.steps.len() as i64));
            }
            if ui.add_enabled(idle, egui::Button::new("<")).on_hover_text("step back  ( , )").clicked() {
                self.step_by(-1);
            }
            let play = if self.playing { "pause" } else { "play" };
            if ui.add_enabled(idle, egui::Button::new(play)).on_hover_text("play / pause").clicked() {
                if !self.playing && self.pos + 1 >= self.steps.len() {
                    self.pos = 0;
                }
                self.playing = !self.playing;
                self.viewing = true;
                self.last_tick = now;
            }
            if ui.add_enabled(idle, egui::Button::new(">")).on_hover_text("step forward  ( . )").clicked() {
                self.step_by(1);
            }
            if !self.steps.is_empty() {
                let mut p = self.pos;
                let r = ui.add_enabled(idle, egui::Slider::new(&mut p, 0..=self.steps.len() - 1).show_value(false));
                if r.changed() {
                    self.pos = p;
                    self.viewing = true;
                    self.playing = false;
                }
            }
            match self.position() {
                Some((stage, step, total, noise)) => {
                    let op = self.steps[self.pos].0 + 1;
                    let guided = if self.steps[self.pos].1.guided { " · guided" } else { "" };
                    ui.label(RichText::new(format!("op {op} · {stage} step {step}/{total} · noise {noise:.2}{guided}")).monospace())
                        .on_hover_text("guided: the step pulled the new piece toward a free spot that keeps what was asked (docs/USER_GUIDE.md, \"Guided steps\")");
                }
                None => {
                    ui.label(RichText::new("no edit yet: the denoising steps of the next chat edit show here").weak());
                }
            }
            if self.viewing && ui.button("back to the room").clicked() {
                self.viewing = false;
                self.playing = false;
            }
        });
        self.plot(ui);
    }

    /// Distance of each generated object from where it ended, per layout step. The plot's row
    /// is there with or without curves, so the panel keeps its height and the 3D view and the
    /// chat's input (its Cancel button) do not jump when the first step of an add arrives.
    fn plot(&self, ui: &mut egui::Ui) {
        let curves = settle_curves(&self.steps);
        let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width(), PLOT_HEIGHT), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, Color32::from_gray(28));
        if curves.is_empty() {
            let note = "each generated piece's distance from where it ends, per layout step";
            painter.text(rect.left_center() + egui::vec2(4.0, 0.0), egui::Align2::LEFT_CENTER, note, egui::FontId::proportional(9.0), Color32::from_gray(110));
            return;
        }
        let max = curves.iter().flat_map(|(_, d)| d.iter().copied()).fold(0.01f32, f32::max);
        for (k, (id, d)) in curves.iter().enumerate() {
            let colour = self.source.as_ref().and_then(|s| s.get(id)).map(|o| crate::render::category_color(o.category)).unwrap_or([0.8, 0.8, 0.8]);
            let c = Color32::from_rgb((colour[0] * 255.0) as u8, (colour[1] * 255.0) as u8, (colour[2] * 255.0) as u8);
            let n = d.len().max(2) - 1;
            let pts: Vec<egui::Pos2> = d.iter().enumerate().map(|(i, v)| egui::pos2(rect.left() + rect.width() * i as f32 / n as f32, rect.bottom() - 4.0 - (rect.height() - 8.0) * v / max)).collect();
            painter.add(egui::Shape::line(pts, Stroke::new(1.5, c)));
            painter.text(rect.left_top() + egui::vec2(4.0, 2.0 + 11.0 * k as f32), egui::Align2::LEFT_TOP, id, egui::FontId::monospace(9.0), c);
        }
        painter.text(rect.right_top() + egui::vec2(-4.0, 2.0), egui::Align2::RIGHT_TOP, format!("{max:.2} m from the end"), egui::FontId::proportional(9.0), Color32::from_gray(160));
    }
}
