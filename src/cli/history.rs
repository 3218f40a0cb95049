//! `editroom history`: a project's history tree, or one node's scene.

use std::path::{Path, PathBuf};

use editroom::scene;

#[derive(clap::Args)]
pub struct Args {
    project: PathBuf,
    /// The tree as JSON (nodes, parents, labels, commands, the current node).
    #[arg(long)]
    json: bool,
    /// Write this node's scene (with --out) instead of printing the tree.
    #[arg(long, requires = "out")]
    export: Option<usize>,
    #[arg(long, requires = "export")]
    out: Option<PathBuf>,
}

pub fn run(Args { project, json, export, out }: Args) -> anyhow::Result<()> {
    history(&project, json, export.zip(out))
}

/// The tree as text or JSON, or one node's scene written to a file.
fn history(path: &Path, json: bool, export: Option<(usize, PathBuf)>) -> anyhow::Result<()> {
    if let Some((_, out)) = &export {
        editroom::atomic_file::refuse_input_as_output(out, &[path])?;
    }
    let p = editroom::project::Project::load(path)?;
    if let Some((node, out)) = export {
        let n = p.tree.node(node).ok_or_else(|| anyhow::anyhow!("no node {node}: the project has nodes 0 to {}", p.tree.len() - 1))?;
        scene::save(&out, &n.scene)?;
        let printable = editroom::scene::io::printable;
        eprintln!("wrote node {node} ({}) to {}", printable(n.title()), printable(&out.display().to_string()));
        return Ok(());
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&editroom::project::tree::summary_json(&p.tree))?);
    } else {
        print!("{}", editroom::project::tree::summary_text(&p.tree));
    }
    Ok(())
}
