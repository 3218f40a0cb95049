//! Projects: the branching edit history ([`tree`]), the `*.editroom` file that stores it with
//! the view ([`file`], read as a stream by `load`), and recovery files after a crash
//! ([`recovery`]). Pure: the app and the `history` command use it; it knows nothing of either.

pub mod file;
mod load;
pub mod recovery;
pub mod tree;

pub use file::{Project, ProjectError};
pub use tree::{Difference, HistoryTree, NodeInfo, Origin, compare};
