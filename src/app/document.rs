//! The document: the history of committed scenes, the scene shown (the committed one, or a
//! preview while a drag is under way), the file it belongs to and its problems. Panels read it;
//! only the app's command handler changes it (its mutators are `pub(super)`).

use std::path::{Path, PathBuf};

use crate::scene::collision::{collisions, out_of_room};
use crate::scene::{self, Scene};

use super::edit::{self, Edit};
use super::history::History;

/// Collisions and objects outside the room, by id.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Issues {
    pub collisions: Vec<(String, String)>,
    pub outside: Vec<String>,
}

impl Issues {
    pub fn of(s: &Scene) -> Issues {
        let id = |i: usize| s.objects[i].id.clone();
        Issues { collisions: collisions(s).into_iter().map(|(i, j)| (id(i), id(j))).collect(), outside: out_of_room(s).into_iter().map(id).collect() }
    }

    /// Every id involved in an issue (drawn tinted).
    pub fn flagged(&self) -> Vec<String> {
        let mut v: Vec<String> = self.collisions.iter().flat_map(|(a, b)| [a.clone(), b.clone()]).chain(self.outside.iter().cloned()).collect();
        v.sort();
        v.dedup();
        v
    }

    pub fn is_empty(&self) -> bool {
        self.collisions.is_empty() && self.outside.is_empty()
    }

    pub fn len(&self) -> usize {
        self.collisions.len() + self.outside.len()
    }
}

/// What a change did, for the status line and the selection.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    pub label: String,
    /// The object to select afterwards (`Some(None)` clears the selection).
    pub select: Option<Option<String>>,
}

pub struct Document {
    history: History,
    scene: Scene,
    path: Option<PathBuf>,
    /// A name for the title when there is no path (the bundled demo).
    name: String,
    saved_revision: Option<u64>,
    issues: Issues,
}

impl Document {
    pub fn new(scene: Scene, path: Option<PathBuf>, name: String) -> Document {
        let issues = Issues::of(&scene);
        let history = History::new(scene.clone());
        let saved_revision = Some(history.revision());
        Document { history, scene, path, name, saved_revision, issues }
    }

    /// The bundled demo bedroom (embedded, so it opens even without the assets folder).
    pub fn demo() -> Document {
        let s = scene::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).expect("the bundled bedroom is valid");
        Document::new(s, None, "bedroom (demo)".into())
    }

    /// The scene shown (a preview while a drag is under way).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The last committed scene.
    pub fn committed(&self) -> &Scene {
        self.history.current()
    }

    pub fn history(&self) -> &History {
        &self.history
    }

    /// The current history revision (jobs carry the one they started from).
    pub fn revision(&self) -> u64 {
        self.history.revision()
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    pub fn issues(&self) -> &Issues {
        &self.issues
    }

    /// A drag's preview is shown instead of the committed scene.
    pub fn previewing(&self) -> bool {
        self.scene != *self.history.current()
    }

    pub fn dirty(&self) -> bool {
        self.saved_revision != Some(self.history.revision()) || self.scene != *self.history.current()
    }

    pub fn file_label(&self) -> String {
        match &self.path {
            Some(p) => p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string()),
            None => self.name.clone(),
        }
    }

    /// "bedroom.room.json ● — EditRoom".
    pub fn title(&self) -> String {
        format!("{}{} — EditRoom", self.file_label(), if self.dirty() { " ●" } else { "" })
    }

    fn show(&mut self, s: Scene) {
        self.scene = s;
        self.issues = Issues::of(&self.scene);
    }

    /// Applies an edit to the committed scene as one history step.
    pub(super) fn execute(&mut self, e: &Edit) -> Result<Change, String> {
        let out = edit::apply(self.history.current(), e)?;
        self.history.commit(out.scene.clone(), out.label.clone());
        self.show(out.scene);
        Ok(Change { label: out.label, select: out.select })
    }

    /// Records a scene made elsewhere as one history step; false when it changes nothing.
    pub(super) fn apply_scene(&mut self, scene: Scene, label: String) -> bool {
        if !self.history.commit(scene.clone(), label) {
            return false;
        }
        self.show(scene);
        true
    }

    pub(super) fn preview(&mut self, s: Scene) {
        self.show(s);
    }

    /// Records the previewed scene as one step; an invalid preview reverts and is an error.
    pub(super) fn commit_preview(&mut self, label: &str) -> Result<bool, String> {
        if scene::io::validate(&self.scene).is_err() {
            self.cancel_preview();
            return Err("the dragged object left valid bounds; reverted".into());
        }
        Ok(self.history.commit(self.scene.clone(), label))
    }

    pub(super) fn cancel_preview(&mut self) {
        if self.scene != *self.history.current() {
            self.show(self.history.current().clone());
        }
    }

    /// Steps back; the label of the step undone.
    pub(super) fn undo(&mut self) -> Option<String> {
        let label = self.history.undo_label()?.to_string();
        let s = self.history.undo()?.clone();
        self.show(s);
        Some(label)
    }

    pub(super) fn redo(&mut self) -> Option<String> {
        let label = self.history.redo_label()?.to_string();
        let s = self.history.redo()?.clone();
        self.show(s);
        Some(label)
    }

    /// A file's scene as a new document.
    pub(super) fn open(path: &Path) -> Result<Document, String> {
        let s = scene::load(path).map_err(|e| e.to_string())?;
        Ok(Document::new(s, Some(path.to_path_buf()), String::new()))
    }

    /// Writes the shown scene to `path` (atomically) and makes it the document's file.
    pub(super) fn save_as(&mut self, path: &Path) -> Result<(), String> {
        scene::save(path, &self.scene).map_err(|e| e.to_string())?;
        self.history.commit(self.scene.clone(), "save");
        self.path = Some(path.to_path_buf());
        self.saved_revision = Some(self.history.revision());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preview_is_one_step_when_committed_and_nothing_when_cancelled() {
        let mut d = Document::demo();
        assert!(!d.dirty());
        let mut s = d.committed().clone();
        s.objects[0].position[0] += 0.3;
        d.preview(s.clone());
        assert!(d.dirty() && d.history().len() == 1, "a preview is not a step");
        d.cancel_preview();
        assert!(!d.dirty());
        d.preview(s.clone());
        assert_eq!(d.commit_preview("move"), Ok(true));
        assert_eq!(d.history().len(), 2);
        assert_eq!(d.undo().as_deref(), Some("move"));
        assert!(!d.dirty());
        assert_eq!(d.redo().as_deref(), Some("move"));
        assert_eq!(d.scene(), &s);
        // A preview that breaks the file's rules reverts.
        let mut bad = s.clone();
        bad.objects[0].size[0] = -1.0;
        d.preview(bad);
        assert!(d.commit_preview("bad").is_err());
        assert_eq!(d.scene(), &s);
    }
}
