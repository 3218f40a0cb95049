//! `editroom graph`: print the scene graph.

use std::io::Write;
use std::path::PathBuf;

use editroom::scene;

#[derive(clap::Args)]
pub struct Args {
    scene: PathBuf,
    /// As a JSON array of {"subject","relation","object"} with object ids.
    #[arg(long)]
    json: bool,
}

/// Streamed, so a room at the object limit prints its (quadratic) relation list in bounded
/// memory.
pub fn run(Args { scene: path, json }: Args) -> anyhow::Result<()> {
    let s = scene::load(&path)?;
    let graph = scene::graph::SceneGraph::build(&s);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if json {
        write!(out, "[")?;
    }
    for (i, e) in graph.edges().enumerate() {
        let (subject, object) = (&s.objects[e.subject].id, &s.objects[e.object].id);
        if json {
            let edge = scene::graph::NamedEdge { subject: subject.clone(), relation: e.relation, object: object.clone() };
            write!(out, "{}\n  ", if i == 0 { "" } else { "," })?;
            serde_json::to_writer(&mut out, &edge)?;
        } else {
            writeln!(out, "{subject} {} {object}", e.relation)?;
        }
    }
    if json {
        writeln!(out, "\n]")?;
    }
    out.flush()?;
    Ok(())
}
