//! Undo/redo: a linear list of committed scenes. This small API (commit, undo, redo, labels,
//! revision ids) is what the history-tree issue will replace with a branching tree.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::scene::Scene;

/// Revision ids are unique in the process, across documents: a job started on one document is
/// never mistaken for current in the next one.
static NEXT_REVISION: AtomicU64 = AtomicU64::new(0);

fn next_revision() -> u64 {
    NEXT_REVISION.fetch_add(1, Ordering::Relaxed)
}

#[derive(Debug, Clone)]
struct Entry {
    scene: Scene,
    label: String,
    revision: u64,
}

#[derive(Debug, Clone)]
pub struct History {
    entries: Vec<Entry>,
    cursor: usize,
}

impl History {
    pub fn new(initial: Scene) -> History {
        History { entries: vec![Entry { scene: initial, label: "open".into(), revision: next_revision() }], cursor: 0 }
    }

    pub fn current(&self) -> &Scene {
        &self.entries[self.cursor].scene
    }

    /// A unique id of the current state (saved files remember it to know if they are dirty).
    pub fn revision(&self) -> u64 {
        self.entries[self.cursor].revision
    }

    /// Records a new state after the current one (dropping anything that was undone). A
    /// scene equal to the current one is not recorded.
    pub fn commit(&mut self, scene: Scene, label: impl Into<String>) -> bool {
        if &scene == self.current() {
            return false;
        }
        self.entries.truncate(self.cursor + 1);
        self.entries.push(Entry { scene, label: label.into(), revision: next_revision() });
        self.cursor += 1;
        true
    }

    /// The index of the current entry (0 = as opened).
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    pub fn can_undo(&self) -> bool {
        self.cursor > 0
    }

    pub fn can_redo(&self) -> bool {
        self.cursor + 1 < self.entries.len()
    }

    /// The label of the step undo would revert.
    pub fn undo_label(&self) -> Option<&str> {
        self.can_undo().then(|| self.entries[self.cursor].label.as_str())
    }

    pub fn redo_label(&self) -> Option<&str> {
        self.can_redo().then(|| self.entries[self.cursor + 1].label.as_str())
    }

    pub fn undo(&mut self) -> Option<&Scene> {
        if !self.can_undo() {
            return None;
        }
        self.cursor -= 1;
        Some(self.current())
    }

    pub fn redo(&mut self) -> Option<&Scene> {
        if !self.can_redo() {
            return None;
        }
        self.cursor += 1;
        Some(self.current())
    }

    /// Steps recorded (including the opening state).
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Room, RoomType};

    #[test]
    fn undo_redo_and_truncation() {
        let s0 = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        let mut s1 = s0.clone();
        s1.room.size[0] = 5.0;
        let mut s2 = s0.clone();
        s2.room.size[0] = 6.0;
        let mut h = History::new(s0.clone());
        assert!(!h.commit(s0.clone(), "nothing"));
        assert!(h.commit(s1.clone(), "wider"));
        let r1 = h.revision();
        assert_eq!(h.undo_label(), Some("wider"));
        assert_eq!(h.undo().unwrap(), &s0);
        assert_eq!(h.redo().unwrap(), &s1);
        assert_eq!(h.revision(), r1);
        h.undo();
        h.commit(s2.clone(), "wider still");
        assert!(!h.can_redo());
        assert_eq!(h.current(), &s2);
        assert_ne!(h.revision(), r1);
    }
}
