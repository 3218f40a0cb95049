//! Edit pairs → the models' training batches (slot graphs, boxes, command tokens, op features).

use candle_core::{Device, Result, Tensor};
use rand::seq::SliceRandom;
use rand::RngCore;

use crate::data::pairs::EditPair;
use crate::model::command_encoder::CommandTokenizer;
use crate::model::condition::{condition_from_parts, node_flags, op_vector};
use crate::model::config::EditorConfig;
use crate::model::encode::{op_target_slots, slot_boxes, slot_graph, target_slots, CodeFn};
use crate::model::graph_diffusion::{GraphBatch, GraphTensors, SlotGraph};
use crate::model::layout_diffusion::{boxes_tensor, BoxNormalizer, LayoutBatch, BOX_DIM};

/// One pair in slot form.
#[derive(Debug, Clone)]
pub struct Example {
    pub source: SlotGraph,
    pub target: SlotGraph,
    pub source_boxes: Vec<Option<[f32; BOX_DIM]>>,
    pub target_boxes: Vec<Option<[f32; BOX_DIM]>>,
    pub command: String,
    pub op_vector: Vec<f32>,
    pub flags: Vec<f32>,
}

/// Encodes a pair; with `rng`, the source objects' slot order is shuffled (augmentation; empty
/// slots stay at the end, see `model::encode`).
pub fn example(pair: &EditPair, cfg: &EditorConfig, norm: &BoxNormalizer, codes: CodeFn, rng: Option<&mut dyn RngCore>) -> std::result::Result<Example, String> {
    let n = cfg.max_nodes;
    let mut slots: Vec<usize> = (0..pair.source.objects.len()).collect();
    if let Some(rng) = rng {
        slots.shuffle(rng);
    }
    let tslots = target_slots(&pair.source, &slots, &pair.target, &pair.op, n)?;
    let (t, r) = op_target_slots(&pair.op, &pair.source, &slots);
    Ok(Example {
        source: slot_graph(cfg, &pair.source, &slots, codes)?,
        target: slot_graph(cfg, &pair.target, &tslots, codes)?,
        source_boxes: slot_boxes(n, &pair.source, &slots, norm),
        target_boxes: slot_boxes(n, &pair.target, &tslots, norm),
        command: pair.command.clone(),
        op_vector: op_vector(&pair.op, pair.room_type),
        flags: node_flags(n, t, r),
    })
}

fn condition(examples: &[&Example], cfg: &EditorConfig, tok: &CommandTokenizer, dev: &Device) -> Result<crate::model::Condition> {
    let texts: Vec<&str> = examples.iter().map(|e| e.command.as_str()).collect();
    let tokens = tok.encode_batch(&texts)?;
    let vecs: Vec<Vec<f32>> = examples.iter().map(|e| e.op_vector.clone()).collect();
    let flags: Vec<Vec<f32>> = examples.iter().map(|e| e.flags.clone()).collect();
    let ops = cfg.op_conditioning.then_some((vecs.as_slice(), flags.as_slice()));
    condition_from_parts(&tokens, ops, cfg.max_nodes, dev)
}

fn graphs(examples: &[&Example], pick: fn(&Example) -> &SlotGraph, dev: &Device) -> Result<GraphTensors> {
    GraphTensors::from_slots(&examples.iter().map(|e| pick(e).clone()).collect::<Vec<_>>(), dev)
}

pub fn graph_batch(examples: &[&Example], cfg: &EditorConfig, tok: &CommandTokenizer, dev: &Device) -> Result<GraphBatch> {
    Ok(GraphBatch {
        target: graphs(examples, |e| &e.target, dev)?,
        source: graphs(examples, |e| &e.source, dev)?,
        cond: condition(examples, cfg, tok, dev)?,
    })
}

pub fn layout_batch(examples: &[&Example], cfg: &EditorConfig, tok: &CommandTokenizer, dev: &Device) -> Result<LayoutBatch> {
    let boxes = |pick: fn(&Example) -> &Vec<Option<[f32; BOX_DIM]>>| -> Result<Tensor> {
        boxes_tensor(&examples.iter().map(|e| pick(e).clone()).collect::<Vec<_>>(), dev)
    };
    Ok(LayoutBatch {
        target: graphs(examples, |e| &e.target, dev)?,
        target_boxes: boxes(|e| &e.target_boxes)?,
        source: graphs(examples, |e| &e.source, dev)?,
        source_boxes: boxes(|e| &e.source_boxes)?,
        cond: condition(examples, cfg, tok, dev)?,
    })
}
