//! The chat panel: the designer types a command; the panel shows it, the plan as chips (hover
//! highlights the target in 3D, click selects it), the progress, and one result message with
//! what changed, the time and the seed. An ambiguous mention is a question whose candidates
//! are chips; a result that could not be carried out as said offers choices. The panel owns
//! its state and only returns [`ChatAction`]s; the app carries them out.

use std::collections::HashMap;

use egui::{Key, Modifiers, RichText};

use super::thumbnails;

/// What the designer asked for in the chat this frame.
#[derive(Debug, Clone, PartialEq)]
pub enum ChatAction {
    Send(String),
    /// The answer to a question: `mention` in `command` means object `id`.
    Pick { command: String, mention: String, id: String },
    /// Yes to a plan that waited for it: run these ops for `command`.
    Confirm { command: String, ops: Vec<crate::ops::EditOp> },
    Select(String),
    Cancel,
    /// A conflict choice of result message `message`.
    Choose { message: usize, choice: Choice },
}

/// The choices a result that was not carried out as said offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    /// Keep what the model did (the default; already applied).
    Keep,
    /// Apply the op exactly as asked, overlapping (shown tinted).
    Exact,
    /// Also move what was in the way by the same amount.
    MoveObstacle,
    /// A result for a room that changed meanwhile: apply it anyway.
    ApplyStale,
    /// Use variant `n` of the result.
    Variant(usize),
}

/// One variant of a result, offered as a card: its seed and what it changed.
#[derive(Debug, Clone, PartialEq)]
pub struct Card {
    pub seed: u64,
    pub lines: Vec<String>,
    /// Where each changed piece stands, beside its picture ("0.42 m left of desk-1, facing it").
    pub numbers: Vec<String>,
}

/// A variant's top-view picture: as rendered, then as a texture once drawn.
enum Thumb {
    Image(egui::ColorImage),
    Texture(egui::TextureHandle),
}

/// One op of a plan, as a chip: its label and the object it names.
#[derive(Debug, Clone, PartialEq)]
pub struct Chip {
    pub label: String,
    pub target: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Entry {
    User(String),
    Plan { chips: Vec<Chip>, planner: String, notes: Vec<String> },
    /// Progress of the running job: what it does and how far it is (0–1) when known.
    Working(String, Option<f32>),
    /// `cards`: several variants to pick from (nothing applied until one is picked).
    Result { lines: Vec<String>, footer: String, choices: Vec<(Choice, String)>, cards: Vec<Card>, decided: bool },
    /// `prompt`: the question as asked ("Which nightstand do you mean?", "Did you mean the wardrobe?").
    Question { command: String, mention: String, candidates: Vec<String>, prompt: String },
    /// A plan that removes or replaces more than the command names, waiting for a yes.
    Unconfirmed { command: String, chips: Vec<Chip>, ops: Vec<crate::ops::EditOp>, reason: String, decided: bool },
    Error(String),
    /// A message of the checked-out branch, as stored with its history node.
    Note(String),
}

impl Entry {
    /// The entry as one line of text (the status file's `chat`).
    pub fn text(&self) -> String {
        match self {
            Entry::User(t) => format!("> {t}"),
            Entry::Plan { chips, planner, .. } => format!("plan ({planner}): {}", chips.iter().map(|c| c.label.as_str()).collect::<Vec<_>>().join("; ")),
            Entry::Working(t, _) => t.clone(),
            Entry::Result { lines, footer, cards, .. } if !cards.is_empty() => {
                let each: Vec<String> = cards.iter().enumerate().map(|(k, c)| format!("variant {} (seed {}): {} [{}]", k + 1, c.seed, c.lines.join("; "), c.numbers.join("; "))).collect();
                format!("{} ({footer}): {}", lines.join("; "), each.join(" | "))
            }
            Entry::Result { lines, footer, .. } => format!("{} ({footer})", lines.join("; ")),
            Entry::Question { prompt, candidates, .. } => format!("{prompt} {}", candidates.join(" / ")),
            Entry::Unconfirmed { reason, chips, .. } => format!("the LLM's plan {reason}: {} (waits for a yes)", chips.iter().map(|c| c.label.as_str()).collect::<Vec<_>>().join("; ")),
            Entry::Error(t) => format!("error: {t}"),
            Entry::Note(t) => t.clone(),
        }
    }
}

/// The width of the Send and Cancel buttons (points): the wider label's, so each stands where
/// the other stood.
const ACTION_WIDTH: f32 = 56.0;

/// The id of the chat input (focus checks, tests).
pub const INPUT_ID: &str = "chat-input";

pub struct ChatPanel {
    input: String,
    sent: Vec<String>,
    recall: Option<usize>,
    entries: Vec<Entry>,
    focus_next: bool,
    /// The object a chip under the pointer names (highlighted in 3D).
    pub hovered: Option<String>,
    /// The variant card under the pointer: (message, variant), shown in 3D.
    pub hovered_variant: Option<thumbnails::Key>,
    /// Results to sample per command (1–4).
    pub variants: usize,
    thumbs: HashMap<thumbnails::Key, Thumb>,
}

impl Default for ChatPanel {
    fn default() -> Self {
        ChatPanel { input: String::new(), sent: Vec::new(), recall: None, entries: Vec::new(), focus_next: true, hovered: None, hovered_variant: None, variants: 1, thumbs: HashMap::new() }
    }
}

fn examples(room: crate::scene::RoomType) -> &'static [&'static str] {
    use crate::scene::RoomType::*;
    match room {
        Bedroom => &["move the bed 20 cm forward", "rotate the desk 90 degrees", "add a nightstand closely right of the wardrobe", "make the wardrobe 10% smaller"],
        LivingRoom => &["move the coffee table 30 cm back", "rotate the tv stand 90 degrees", "add a stool in front of the sofa", "remove the lounge chair"],
        DiningRoom => &["move the dining table 20 cm left", "add a stool closely left of the console table", "rotate the wine cabinet 90 degrees", "make the dining table bigger"],
    }
}

impl ChatPanel {
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    pub fn push(&mut self, e: Entry) -> usize {
        self.entries.push(e);
        self.entries.len() - 1
    }

    /// Shows the stored messages of the checked-out branch instead of the session's.
    pub fn show_notes(&mut self, lines: Vec<String>) {
        self.entries = lines.into_iter().map(Entry::Note).collect();
        self.thumbs.clear();
    }

    /// Replaces the last "working" line (progress) or adds one.
    pub fn working(&mut self, text: String, fraction: Option<f32>) {
        match self.entries.last_mut() {
            Some(Entry::Working(t, f)) => (*t, *f) = (text, fraction),
            _ => self.entries.push(Entry::Working(text, fraction)),
        }
    }

    /// Drops the progress line (the job ended).
    pub fn end_working(&mut self) {
        if matches!(self.entries.last(), Some(Entry::Working(..))) {
            self.entries.pop();
        }
    }

    /// Marks result `i`'s choices as made; the variants not picked are dropped.
    pub fn decide(&mut self, i: usize) {
        if let Some(Entry::Result { decided, .. } | Entry::Unconfirmed { decided, .. }) = self.entries.get_mut(i) {
            *decided = true;
        }
        self.thumbs.retain(|k, _| k.0 != i);
    }

    /// A variant's picture arrived.
    pub fn add_thumbnail(&mut self, key: thumbnails::Key, image: egui::ColorImage) {
        if matches!(self.entries.get(key.0), Some(Entry::Result { decided: false, .. })) {
            self.thumbs.insert(key, Thumb::Image(image));
        }
    }

    /// Pictures held for variant cards still to pick from.
    pub fn thumbnails(&self) -> usize {
        self.thumbs.len()
    }

    fn thumbnail(&mut self, ctx: &egui::Context, key: thumbnails::Key) -> Option<egui::TextureHandle> {
        let t = self.thumbs.get_mut(&key)?;
        if let Thumb::Image(img) = t {
            *t = Thumb::Texture(ctx.load_texture(format!("variant-{}-{}", key.0, key.1), img.clone(), egui::TextureOptions::LINEAR));
        }
        match t {
            Thumb::Texture(tex) => Some(tex.clone()),
            Thumb::Image(_) => None,
        }
    }

    pub fn focus(&mut self) {
        self.focus_next = true;
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, room: crate::scene::RoomType, busy: bool) -> Vec<ChatAction> {
        let mut actions = Vec::new();
        self.hovered = None;
        self.hovered_variant = None;
        ui.heading("Chat");
        let input_height = 86.0;
        // The log fills the panel down to the input, so the input and its Cancel button stay
        // put while entries arrive (a short log once let them jump under the pointer).
        let log_height = (ui.available_height() - input_height).max(60.0);
        egui::ScrollArea::vertical().auto_shrink([false, false]).max_height(log_height).stick_to_bottom(true).show(ui, |ui| {
            if self.entries.is_empty() {
                ui.label(RichText::new("Type an edit, or try one of these:").weak());
                for ex in examples(room) {
                    if ui.link(*ex).clicked() {
                        self.input = ex.to_string();
                        self.focus_next = true;
                    }
                }
            }
            for i in 0..self.entries.len() {
                self.entry_ui(ui, i, &mut actions);
            }
        });
        ui.separator();
        self.input_ui(ui, busy, &mut actions);
        actions
    }

    fn entry_ui(&mut self, ui: &mut egui::Ui, i: usize, actions: &mut Vec<ChatAction>) {
        let entry = self.entries[i].clone();
        match entry {
            Entry::User(t) => {
                ui.label(RichText::new(t).strong());
            }
            Entry::Plan { chips, planner, notes } => {
                self.chips_ui(ui, &chips, actions);
                ui.label(RichText::new(format!("planner: {planner}")).small().weak());
                for n in notes {
                    ui.label(RichText::new(n).small().weak());
                }
            }
            Entry::Working(t, fraction) => {
                // A bar, not a spinner: a spinner repaints every frame, and the UI should only
                // draw when something changed (the job's progress arrives ten times a second).
                let bar = egui::ProgressBar::new(fraction.unwrap_or(0.0)).text(t).desired_height(16.0);
                ui.add(bar);
            }
            Entry::Result { lines, footer, choices, cards, decided } => {
                for l in lines {
                    ui.label(l);
                }
                ui.label(RichText::new(footer).small().weak());
                if !decided && !cards.is_empty() {
                    self.cards_ui(ui, i, &cards, actions);
                }
                if !decided && !choices.is_empty() {
                    ui.horizontal_wrapped(|ui| {
                        for (choice, label) in choices {
                            if ui.button(label).clicked() {
                                actions.push(ChatAction::Choose { message: i, choice });
                            }
                        }
                    });
                }
            }
            Entry::Question { command, mention, candidates, prompt } => {
                ui.label(prompt.as_str());
                ui.horizontal_wrapped(|ui| {
                    for id in candidates {
                        let r = ui.button(&id);
                        if r.hovered() {
                            self.hovered = Some(id.clone());
                        }
                        if r.clicked() {
                            actions.push(ChatAction::Pick { command: command.clone(), mention: mention.clone(), id: id.clone() });
                        }
                    }
                });
            }
            Entry::Error(t) => {
                ui.colored_label(egui::Color32::from_rgb(230, 90, 70), t);
            }
            Entry::Unconfirmed { command, chips, ops, reason, decided } => {
                ui.colored_label(egui::Color32::from_rgb(230, 160, 60), format!("The LLM's plan {reason}. Nothing is changed until you say yes:"));
                self.chips_ui(ui, &chips, actions);
                if !decided && ui.button("apply this plan").clicked() {
                    actions.push(ChatAction::Confirm { command, ops });
                    self.decide(i);
                }
            }
            Entry::Note(t) if t.starts_with("> ") => {
                ui.label(RichText::new(&t[2..]).strong());
            }
            Entry::Note(t) => {
                ui.label(RichText::new(t).weak());
            }
        }
        ui.add_space(4.0);
    }

    /// A plan's ops as chips: hovering one highlights its object, clicking selects it.
    fn chips_ui(&mut self, ui: &mut egui::Ui, chips: &[Chip], actions: &mut Vec<ChatAction>) {
        ui.horizontal_wrapped(|ui| {
            for c in chips {
                let r = ui.button(RichText::new(&c.label).small());
                if r.hovered() {
                    self.hovered = c.target.clone();
                }
                if r.clicked()
                    && let Some(t) = &c.target
                {
                    actions.push(ChatAction::Select(t.clone()));
                }
            }
        });
    }

    /// The variants of result `i` in a 2 × 2 grid scaled to the panel (so the 3D view keeps its
    /// width), each a picture, a button and where its changed piece stands; hovering shows it
    /// in 3D, clicking keeps it.
    fn cards_ui(&mut self, ui: &mut egui::Ui, i: usize, cards: &[Card], actions: &mut Vec<ChatAction>) {
        let gap = ui.spacing().item_spacing.x;
        let cell = ((ui.available_width() - gap) / 2.0).floor().max(48.0);
        let size = egui::vec2(cell, cell * thumbnails::SIZE[1] as f32 / thumbnails::SIZE[0] as f32);
        egui::Grid::new(("variants", i)).num_columns(2).spacing([gap, gap]).min_col_width(cell).max_col_width(cell).show(ui, |ui| {
            for (k, card) in cards.iter().enumerate() {
                ui.vertical(|ui| {
                    ui.set_width(cell);
                    let pic = match self.thumbnail(ui.ctx(), (i, k)) {
                        Some(t) => ui.add(egui::Image::new(&t).fit_to_exact_size(size).sense(egui::Sense::click())),
                        None => ui.allocate_response(size, egui::Sense::click()),
                    };
                    let label = RichText::new(format!("variant {} (seed {})", k + 1, card.seed)).small();
                    let button = ui.add(egui::Button::new(label).truncate()).on_hover_text(card.lines.join("\n"));
                    for n in &card.numbers {
                        ui.add(egui::Label::new(RichText::new(n).small().weak()).wrap());
                    }
                    if pic.hovered() || button.hovered() {
                        self.hovered_variant = Some((i, k));
                    }
                    if pic.clicked() || button.clicked() {
                        actions.push(ChatAction::Choose { message: i, choice: Choice::Variant(k) });
                    }
                });
                if k % 2 == 1 {
                    ui.end_row();
                }
            }
        });
    }

    fn input_ui(&mut self, ui: &mut egui::Ui, busy: bool, actions: &mut Vec<ChatAction>) {
        let id = egui::Id::unique(INPUT_ID);
        // Shift+Enter is the new line; plain Enter sends, read after the field took this
        // frame's typing (so the last letters typed before Enter are part of the command).
        let edit = egui::TextEdit::multiline(&mut self.input)
            .id(id)
            .return_key(Some(egui::KeyboardShortcut::new(Modifiers::SHIFT, Key::Enter)))
            .desired_rows(2)
            .desired_width(f32::INFINITY)
            .hint_text("move the desk 20 cm back…  (Enter sends, Ctrl+L here)");
        let r = ui.add(edit);
        if self.focus_next {
            r.request_focus();
            self.focus_next = false;
        }
        if r.has_focus() && ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::Enter)) {
            let text = self.input.trim().to_string();
            if !text.is_empty() && !busy {
                self.sent.push(text.clone());
                self.recall = None;
                self.input.clear();
                actions.push(ChatAction::Send(text));
            }
            self.focus_next = true;
        }
        // Up recalls the previous command (when the field is empty or already recalling).
        if r.has_focus() && (self.input.is_empty() || self.recall.is_some()) && ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::ArrowUp)) {
            let k = self.recall.map_or(self.sent.len(), |k| k).saturating_sub(1);
            if let Some(prev) = self.sent.get(k) {
                self.input = prev.clone();
                self.recall = Some(k);
            }
        }
        // Wrapped: a row that does not fit would widen the panel (and narrow the 3D view) for
        // good. Send and Cancel take the same width, so the one that replaces the other stands
        // where it stood (a wider Cancel once wrapped onto a line of its own, 23 px lower).
        let action = egui::vec2(ACTION_WIDTH, 0.0);
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new("variants").small());
            for n in 1..=4 {
                ui.selectable_value(&mut self.variants, n, format!("x{n}")).on_hover_text(format!("sample {n} result(s) per command and pick one"));
            }
            ui.separator();
            if busy {
                if ui.add(egui::Button::new("Cancel").min_size(action)).on_hover_text("Esc cancels too").clicked() {
                    actions.push(ChatAction::Cancel);
                }
            } else if ui.add_enabled(!self.input.trim().is_empty(), egui::Button::new("Send").min_size(action)).clicked() {
                let text = self.input.trim().to_string();
                self.sent.push(text.clone());
                self.input.clear();
                actions.push(ChatAction::Send(text));
                self.focus_next = true;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chat panel as the app shows it (a resizable right panel, 300 px wide by default) with
    /// `cards` variant cards; returns the panel's width on each of a few frames, the first
    /// ones while a job runs (the Cancel button shows), the last ones after it.
    fn panel_widths(cards: usize) -> Vec<f32> {
        let card = |k: usize| Card {
            seed: 1_000_000 + k as u64,
            lines: vec![format!("added nightstand-{k} closely right of wardrobe-1 by the beside rule (moved 0.12 m from the model's proposal)")],
            numbers: vec![format!("nightstand-{k}: 0.42 m right of wardrobe-1, facing it")],
        };
        let mut chat = ChatPanel::default();
        // Enough earlier messages that the history scrolls, as it does after a few commands.
        for k in 0..30 {
            chat.push(Entry::User(format!("move the desk {k} cm back")));
        }
        chat.push(Entry::User("add a nightstand closely right of the wardrobe".into()));
        let result = Entry::Result { lines: vec![format!("{cards} variants: hover to see one in 3D, click to keep it")], footer: "1.20 s · seed 1000000 · 4 variants".into(), choices: Vec::new(), cards: (0..cards).map(card).collect(), decided: false };
        chat.push(result);
        let mut h = egui_kittest::Harness::builder().with_size([1280.0, 800.0]).build_ui_state(
            |ui, (chat, widths): &mut (ChatPanel, Vec<f32>)| {
                let busy = widths.len() < 3;
                let r = egui::Panel::right("chat").default_size(300.0).resizable(true).show(ui, |ui| chat.ui(ui, crate::scene::RoomType::Bedroom, busy));
                widths.push(r.response.rect.width());
            },
            (chat, Vec::new()),
        );
        h.run_steps(6);
        h.state().1.clone()
    }

    #[test]
    fn four_variant_cards_fit_the_panel_without_widening_it() {
        let plain = 300.0;
        let with_cards = panel_widths(4);
        assert!(with_cards.iter().all(|w| (w - plain).abs() < 0.5), "the panel is {plain} px without cards, {with_cards:?} with four");
    }
}
