//! `editroom train`: train the VQ-VAE or a room type's diffusion models.

use std::path::PathBuf;

use editroom::scene;

use super::common::progress_bar;

#[derive(clap::Args)]
pub struct Args {
    /// vqvae, graph or layout.
    stage: editroom::train::Stage,
    /// bedroom, living_room or dining_room (ignored for vqvae).
    #[arg(long, default_value = "bedroom")]
    room: scene::RoomType,
    /// Dataset folder (default data/ROOM-train; generated when missing).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Scenes to generate when the dataset is missing.
    #[arg(long, default_value_t = 2000)]
    scenes: usize,
    #[arg(long, default_value_t = 1)]
    data_seed: u64,
    /// Checkpoint folder (default checkpoints/ROOM, or checkpoints/ for vqvae).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write an f16 copy here at every checkpoint (e.g. assets/models/bedroom).
    #[arg(long)]
    ship: Option<PathBuf>,
    /// Folder holding the VQ-VAE whose codes the diffusion models learn.
    #[arg(long)]
    vqvae: Option<PathBuf>,
    #[arg(long, default_value_t = 6000)]
    steps: usize,
    #[arg(long, default_value_t = 32)]
    batch: usize,
    #[arg(long, default_value_t = 5e-4)]
    lr: f64,
    #[arg(long, default_value_t = 200)]
    warmup: usize,
    #[arg(long, default_value_t = 7)]
    seed: u64,
    #[arg(long, default_value_t = 200)]
    checkpoint_every: usize,
    /// tiny, shipped or reference.
    #[arg(long, default_value = "shipped")]
    size: editroom::train::ModelSize,
    /// Train without the explicit op features (the ablation).
    #[arg(long)]
    no_op_conditioning: bool,
    /// Stop after a checkpoint once this many minutes have passed.
    #[arg(long)]
    max_minutes: Option<f64>,
    /// Stop after the checkpoint of this step (the schedule still runs to --steps).
    #[arg(long)]
    stop_at: Option<usize>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    train(options(a))
}

/// The flags with their defaults filled in: the folders follow the stage and room.
fn options(a: Args) -> editroom::train::TrainOptions {
    let models = editroom::model::bundle::models_dir();
    let default_out = match a.stage {
        editroom::train::Stage::Vqvae => PathBuf::from("checkpoints"),
        _ => PathBuf::from("checkpoints").join(a.room.name()),
    };
    editroom::train::TrainOptions {
        stage: a.stage,
        room: a.room,
        data: a.data.unwrap_or_else(|| PathBuf::from(format!("data/{}-train", a.room.name()))),
        data_scenes: a.scenes,
        data_seed: a.data_seed,
        out: a.out.unwrap_or(default_out),
        ship: a.ship,
        vqvae: a.vqvae.unwrap_or(models),
        steps: a.steps,
        batch: a.batch,
        lr: a.lr,
        warmup: a.warmup,
        seed: a.seed,
        checkpoint_every: a.checkpoint_every.max(1),
        size: a.size,
        op_conditioning: !a.no_op_conditioning,
        max_minutes: a.max_minutes,
        stop_at: a.stop_at,
    }
}

fn train(opts: editroom::train::TrainOptions) -> anyhow::Result<()> {
    let bar = progress_bar(opts.steps as u64, "{prefix} [{bar:30}] {pos}/{len} {msg} {elapsed_precise} eta {eta}");
    bar.set_prefix(format!("train {} {}", opts.stage.name(), opts.room));
    let summary = editroom::train::train(&opts, &mut |l| {
        bar.set_position(l.step as u64);
        let parts: Vec<String> = l.parts.iter().map(|(n, v)| format!("{n} {v:.3}")).collect();
        bar.set_message(format!("loss {:.4} ({}) lr {:.1e}", l.loss, parts.join(", "), l.lr));
    })?;
    bar.finish();
    println!(
        "{} {}: step {} of {}, last loss {:.4}, {:.0} s trained in all; checkpoint {}",
        opts.stage.name(),
        opts.room,
        summary.state.step,
        opts.steps,
        summary.state.last_loss,
        summary.state.wall_s,
        summary.checkpoint.display()
    );
    Ok(())
}
