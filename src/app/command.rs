//! The one door into the document: every change (a chat result, a drag, Delete, an import,
//! undo, opening a file) and every change of the view's selection or camera is a [`Command`]
//! sent through a [`CommandSender`]. Panels only read the document and the view and send
//! commands; the app handles the queue once per frame, in order (as rerun's viewer does with
//! its command sender), so there is exactly one place where the state changes.

use std::path::PathBuf;
use std::sync::mpsc;

use super::edit::Edit;
use super::timeline::Overlay;
use crate::project::NodeInfo;
use crate::render::{OrbitCamera, RenderOptions, ViewPreset};
use crate::scene::{Category, Scene};

#[derive(Debug, Clone)]
pub enum Command {
    /// A manual edit of the committed scene: one history step.
    Edit(Edit),
    /// Shows a scene without recording it (a drag, or an inspector value being dragged).
    Preview(Scene),
    /// Records the previewed scene as one history step (the end of a drag).
    CommitPreview(String),
    CancelPreview,
    /// A scene made elsewhere (a chat edit) as one history node, with the chat lines that led
    /// to it. `supersedes`: the label of the result a conflict choice replaces; when that is
    /// the current node, it is marked superseded and the choice becomes its sibling instead of
    /// stacking on it.
    ApplyScene { scene: Scene, info: NodeInfo, chat: Vec<String>, select: Option<String>, supersedes: Option<String> },
    Undo,
    Redo,
    /// Checks out a node of the history tree.
    Checkout(usize),
    /// Runs a chat node's command again on its parent with another seed: a sibling.
    Rerun(usize),
    RenameNode(usize, Option<String>),
    StarNode(usize, bool),
    /// Compares two nodes (differences listed and drawn), or stops comparing.
    Compare(Option<(usize, usize)>),
    Select(Option<String>),
    /// Opens a project (`*.editroom`) or a scene file (a new project) (`None`: ask with a
    /// dialog); asks first when there are unsaved changes.
    Open(Option<PathBuf>),
    /// Saves the project to its file, or asks for one (`ask`: always ask, "Save project as…").
    Save { ask: bool },
    /// Saves the project to this file (scripts and tests; the menu asks with a dialog).
    SaveTo(PathBuf),
    /// Writes the shown scene to a scene file (asks where).
    SaveScene,
    /// Opens one room (by index) of a Sweet Home 3D home as a new project.
    OpenHomeRoom { path: PathBuf, room: usize },
    /// Writes the shown room as a Sweet Home 3D home: back into the home it came from, else a
    /// new one (`None`: ask where).
    ExportSh3d(Option<PathBuf>),
    /// Writes the shown room as a binary glTF scene (`None`: ask where).
    ExportGlb(Option<PathBuf>),
    /// Imports a model file into the catalog as an item of `category`.
    ImportModel { path: PathBuf, category: Category },
    SetCamera(OrbitCamera),
    /// A camera preset, applied once the viewport knows its aspect ratio.
    SetView(ViewPreset),
    SetRenderOptions(RenderOptions),
    SetSnap(bool),
    /// What the 3D view shows instead of the scene (a denoising step, a variant under the pointer).
    SetOverlay(Option<Overlay>),
    /// An object to highlight (a chat chip under the pointer).
    Highlight(Option<String>),
    /// Opens the settings window.
    ShowSettings,
    /// Opens the Problems panel.
    ShowProblems,
    /// New settings: stored, and applied to the planner, the editor and snapping.
    ApplySettings(Box<super::settings::Settings>),
    /// A line for the status bar.
    Status(String),
    /// Closes the window (asks first when there are unsaved changes).
    Quit,
}

/// Sends commands to the app; cheap to clone, never blocks.
#[derive(Clone)]
pub struct CommandSender(mpsc::Sender<Command>);

impl CommandSender {
    pub fn send(&self, c: Command) {
        // The receiver lives as long as the app; a send after it is gone has nowhere to go.
        let _ = self.0.send(c);
    }
}

/// The app's end of the queue.
pub struct CommandReceiver(mpsc::Receiver<Command>);

impl CommandReceiver {
    /// Every command sent since the last call, in order.
    pub fn drain(&self) -> Vec<Command> {
        self.0.try_iter().collect()
    }
}

pub fn channel() -> (CommandSender, CommandReceiver) {
    let (tx, rx) = mpsc::channel();
    (CommandSender(tx), CommandReceiver(rx))
}
