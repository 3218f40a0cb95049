//! The settings window (Edit → Settings…): a draft of the settings, edited in place and sent
//! as one command when applied. The window owns its draft; nothing changes until Apply.

use super::command::{Command, CommandSender};
use super::settings::Settings;
use crate::model::editor::Guidance;

#[derive(Default)]
pub struct SettingsWindow {
    open: bool,
    draft: Settings,
    error: Option<String>,
}

impl SettingsWindow {
    /// Opens the window on a copy of `current`.
    pub fn show(&mut self, current: &Settings) {
        self.open = true;
        self.draft = current.clone();
        self.error = None;
    }

    pub fn ui(&mut self, ctx: &egui::Context, tx: &CommandSender) {
        if !self.open {
            return;
        }
        let mut open = true;
        egui::Window::new("Settings").open(&mut open).resizable(false).collapsible(false).show(ctx, |ui| {
            egui::Grid::new("settings").num_columns(2).spacing([10.0, 6.0]).show(ui, |ui| {
                self.planner_rows(ui);
                self.editor_rows(ui);
            });
            ui.label(egui::RichText::new("Environment variables (EDITROOM_PLANNER, EDITROOM_LLM_URL, …) override these.").small().weak());
            if let Some(e) = &self.error {
                ui.colored_label(egui::Color32::from_rgb(230, 90, 70), e);
            }
            ui.horizontal(|ui| {
                if ui.button("Apply").clicked() {
                    match self.draft.check() {
                        Ok(()) => {
                            tx.send(Command::ApplySettings(Box::new(self.draft.clone())));
                            self.open = false;
                        }
                        Err(e) => self.error = Some(e),
                    }
                }
                if ui.button("Defaults").clicked() {
                    self.draft = Settings::default();
                }
            });
        });
        self.open &= open;
    }

    fn planner_rows(&mut self, ui: &mut egui::Ui) {
        let d = &mut self.draft;
        ui.label("planner");
        ui.horizontal(|ui| {
            ui.radio_value(&mut d.planner, "rules".to_string(), "rules (offline)");
            ui.radio_value(&mut d.planner, "llm".to_string(), "LLM");
        });
        ui.end_row();
        ui.label("LLM server");
        ui.add(egui::TextEdit::singleline(&mut d.llm_url).hint_text("http://127.0.0.1:8080").desired_width(220.0));
        ui.end_row();
        ui.label("model");
        ui.add(egui::TextEdit::singleline(&mut d.llm_model).hint_text("local-model").desired_width(220.0));
        ui.end_row();
        ui.label("timeout");
        ui.add(egui::DragValue::new(&mut d.llm_timeout_s).range(1.0..=3600.0).suffix(" s"));
        ui.end_row();
        ui.label("API key");
        let mut key = d.llm_key.clone().unwrap_or_default();
        if ui.add(egui::TextEdit::singleline(&mut key).password(true).desired_width(220.0)).changed() {
            d.llm_key = (!key.trim().is_empty()).then_some(key);
        }
        ui.end_row();
        ui.label("");
        ui.checkbox(&mut d.store_key, "store the key in the settings file (readable by you only)");
        ui.end_row();
    }

    fn editor_rows(&mut self, ui: &mut egui::Ui) {
        let d = &mut self.draft;
        ui.label("mode");
        ui.horizontal(|ui| {
            ui.radio_value(&mut d.mode, "preserve".to_string(), "preserve (untouched furniture stays)");
            ui.radio_value(&mut d.mode, "regenerate".to_string(), "regenerate (the paper)");
        });
        ui.end_row();
        optional_steps(ui, "graph steps", &mut d.graph_steps, 15);
        optional_steps(ui, "layout steps", &mut d.layout_steps, 15);
        ui.label("guidance");
        ui.horizontal(|ui| {
            let mut custom = d.guidance.is_some();
            ui.checkbox(&mut custom, "custom");
            d.guidance = if custom { Some(d.guidance.unwrap_or(Guidance { text: 1.5, source: 2.0, layout: 1.2 })) } else { None };
            if let Some(g) = d.guidance.as_mut() {
                ui.add(egui::DragValue::new(&mut g.text).range(0.0..=10.0).speed(0.05).prefix("text "));
                ui.add(egui::DragValue::new(&mut g.source).range(0.0..=10.0).speed(0.05).prefix("source "));
                ui.add(egui::DragValue::new(&mut g.layout).range(0.0..=10.0).speed(0.05).prefix("layout "));
            }
        });
        ui.end_row();
        ui.label("candidates");
        ui.add(egui::DragValue::new(&mut d.candidates).range(1..=16));
        ui.end_row();
        ui.label("variants");
        ui.add(egui::DragValue::new(&mut d.variants).range(1..=4));
        ui.end_row();
        ui.label("seed");
        ui.horizontal(|ui| {
            let mut fixed = d.seed.is_some();
            ui.checkbox(&mut fixed, "fixed");
            d.seed = if fixed { Some(d.seed.unwrap_or(1)) } else { None };
            if let Some(s) = d.seed.as_mut() {
                ui.add(egui::DragValue::new(s));
            }
        });
        ui.end_row();
        ui.label("snapping");
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut d.snap_move).range(0.001..=1.0).speed(0.005).suffix(" m"));
            ui.add(egui::DragValue::new(&mut d.snap_angle).range(0.1..=90.0).suffix("°"));
            ui.add(egui::DragValue::new(&mut d.snap_scale).range(0.001..=0.5).speed(0.005).prefix("×"));
        });
        ui.end_row();
    }
}

/// A step count that is the models' default unless set.
fn optional_steps(ui: &mut egui::Ui, name: &str, v: &mut Option<usize>, default: usize) {
    ui.label(name);
    ui.horizontal(|ui| {
        let mut set = v.is_some();
        ui.checkbox(&mut set, "custom");
        *v = if set { Some(v.unwrap_or(default)) } else { None };
        if let Some(n) = v.as_mut() {
            ui.add(egui::DragValue::new(n).range(1..=1000));
        }
    });
    ui.end_row();
}
