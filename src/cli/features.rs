//! `editroom features`: the MiniLM embeddings of the furniture descriptions.

use std::path::PathBuf;

use super::common::progress_bar;

#[derive(clap::Args)]
pub struct Args {
    /// MiniLM folder (model.safetensors, tokenizer.json, config.json); default
    /// $EDITROOM_MINILM_DIR, else ~/.local/share/editroom/minilm.
    #[arg(long)]
    minilm: Option<PathBuf>,
    /// Output folder; default the assets folder's features/ (assets/features in the source tree).
    #[arg(long)]
    out_dir: Option<PathBuf>,
}

pub fn run(Args { minilm, out_dir }: Args) -> anyhow::Result<()> {
    let assets = editroom::catalog::paths::assets_dir();
    let out = out_dir.unwrap_or_else(|| assets.join("features"));
    let bar = progress_bar(0, "embedding [{bar:40}] {pos}/{len} descriptions {elapsed_precise} eta {eta}");
    let summary = editroom::model::features::build(minilm.as_deref(), &assets, &out, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    print!("{summary}");
    Ok(())
}
