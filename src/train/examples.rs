//! Edit pairs → the models' training batches (slot graphs, boxes, command tokens, op features).

use candle_core::{Device, Result, Tensor};
use rand::seq::SliceRandom;
use rand::RngCore;

use crate::data::pairs::EditPair;
use crate::model::command_encoder::CommandTokenizer;
use crate::model::condition::{condition_from_parts, node_flags, op_vector_for};
use crate::model::config::EditorConfig;
use crate::model::encode::{op_target_slots, slot_anchors, slot_boxes, slot_graph, target_slots, CodeFn};
use crate::model::graph_diffusion::{GraphBatch, GraphTensors, SlotGraph};
use crate::model::layout_diffusion::{boxes_tensor, BoxNormalizer, LayoutBatch, BOX_DIM};
use crate::model::openings::{opening_rows, OPENING_DIM};

/// One pair in slot form.
#[derive(Debug, Clone)]
pub struct Example {
    pub source: SlotGraph,
    pub target: SlotGraph,
    pub source_boxes: Vec<Option<[f32; BOX_DIM]>>,
    pub target_boxes: Vec<Option<[f32; BOX_DIM]>>,
    /// What each target box is generated relative to (anchored layouts).
    pub anchors: Vec<Option<[f32; BOX_DIM]>>,
    /// The op's target slot (for add, the slot it fills).
    pub op_target: Option<usize>,
    pub command: String,
    pub op_vector: Vec<f32>,
    pub flags: Vec<f32>,
    /// The source room's doors and windows (models with opening nodes; else empty).
    pub openings: Vec<[f32; OPENING_DIM]>,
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
    let source_boxes = slot_boxes(n, &pair.source, &slots, norm);
    Ok(Example {
        source: slot_graph(cfg, &pair.source, &slots, codes)?,
        target: slot_graph(cfg, &pair.target, &tslots, codes)?,
        anchors: slot_anchors(&source_boxes, &pair.op, &pair.source, &slots),
        source_boxes,
        target_boxes: slot_boxes(n, &pair.target, &tslots, norm),
        op_target: t,
        command: pair.command.clone(),
        op_vector: op_vector_for(cfg, &pair.op),
        flags: node_flags(n, t, r),
        openings: opening_rows(&pair.source, norm, cfg.opening_nodes),
    })
}

impl Example {
    /// Slots up to the last object of the source or the target.
    fn used_slots(&self, empty: u32) -> usize {
        let last = |g: &SlotGraph| g.classes.iter().rposition(|&c| c != empty).map_or(0, |i| i + 1);
        last(&self.source).max(last(&self.target))
    }

    /// The first `m` slots (the rest must be empty).
    fn truncated(&self, m: usize) -> Example {
        Example {
            source: self.source.truncated(m),
            target: self.target.truncated(m),
            source_boxes: self.source_boxes[..m].to_vec(),
            target_boxes: self.target_boxes[..m].to_vec(),
            anchors: self.anchors[..m].to_vec(),
            op_target: self.op_target,
            command: self.command.clone(),
            op_vector: self.op_vector.clone(),
            flags: self.flags[..m * 2].to_vec(),
            openings: self.openings.clone(),
        }
    }
}

/// A batch cut to the slots its examples use: empty slots stay at the end (see
/// `model::encode`), and the trailing ones that no example fills are only padding, which costs
/// quadratic attention and edge time (living rooms: 21 slots, about 9 objects on average).
fn trimmed(examples: &[&Example], cfg: &EditorConfig) -> Vec<Example> {
    let m = examples.iter().map(|e| e.used_slots(cfg.node_empty())).max().unwrap_or(0).max(1);
    examples.iter().map(|e| e.truncated(m)).collect()
}

fn condition(examples: &[Example], cfg: &EditorConfig, tok: &CommandTokenizer, dev: &Device) -> Result<crate::model::Condition> {
    let texts: Vec<&str> = examples.iter().map(|e| e.command.as_str()).collect();
    let tokens = tok.encode_batch(&texts)?;
    let vecs: Vec<Vec<f32>> = examples.iter().map(|e| e.op_vector.clone()).collect();
    let flags: Vec<Vec<f32>> = examples.iter().map(|e| e.flags.clone()).collect();
    let ops = cfg.op_conditioning.then_some((vecs.as_slice(), flags.as_slice()));
    condition_from_parts(&tokens, ops, examples.first().map_or(1, |e| e.source.n), dev)
}

fn graphs(examples: &[Example], pick: fn(&Example) -> &SlotGraph, dev: &Device) -> Result<GraphTensors> {
    GraphTensors::from_slots(&examples.iter().map(|e| pick(e).clone()).collect::<Vec<_>>(), dev)
}

/// The source graphs with their rooms' doors and windows (as many rows as the batch's most).
fn sources(examples: &[Example], dev: &Device) -> Result<GraphTensors> {
    let rows: Vec<Vec<[f32; OPENING_DIM]>> = examples.iter().map(|e| e.openings.clone()).collect();
    let k = rows.iter().map(Vec::len).max().unwrap_or(0);
    graphs(examples, |e| &e.source, dev)?.with_openings(&rows, k)
}

/// The graph batch of `examples`, cut to the slots they use (see `trimmed`).
pub fn graph_batch(examples: &[&Example], cfg: &EditorConfig, tok: &CommandTokenizer, dev: &Device) -> Result<GraphBatch> {
    let examples = &trimmed(examples, cfg)[..];
    Ok(GraphBatch {
        target: graphs(examples, |e| &e.target, dev)?,
        source: sources(examples, dev)?,
        cond: condition(examples, cfg, tok, dev)?,
    })
}

/// The layout batch of `examples`, cut to the slots they use (see `trimmed`).
pub fn layout_batch(examples: &[&Example], cfg: &EditorConfig, tok: &CommandTokenizer, dev: &Device) -> Result<LayoutBatch> {
    let examples = &trimmed(examples, cfg)[..];
    let boxes = |pick: fn(&Example) -> &Vec<Option<[f32; BOX_DIM]>>| -> Result<Tensor> {
        boxes_tensor(&examples.iter().map(|e| pick(e).clone()).collect::<Vec<_>>(), dev)
    };
    Ok(LayoutBatch {
        target: graphs(examples, |e| &e.target, dev)?,
        target_boxes: boxes(|e| &e.target_boxes)?,
        source: sources(examples, dev)?,
        source_boxes: boxes(|e| &e.source_boxes)?,
        anchors: boxes(|e| &e.anchors)?,
        weights: slot_weights(examples, cfg, dev)?,
        cond: condition(examples, cfg, tok, dev)?,
    })
}

/// `[B, N]` layout loss weights: `layout_target_weight` on each example's op target, 1 elsewhere.
fn slot_weights(examples: &[Example], cfg: &EditorConfig, dev: &Device) -> Result<Tensor> {
    let n = examples.first().map_or(0, |e| e.source.n);
    let w: Vec<f32> = examples
        .iter()
        .flat_map(|e| (0..n).map(move |s| if e.op_target == Some(s) { cfg.layout_target_weight } else { 1.0 }))
        .collect();
    Tensor::from_vec(w, (examples.len(), n), dev)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::furniture::FurnitureDb;
    use crate::data::pairs::edit_pairs;
    use crate::data::room_gen::generate_rooms;
    use crate::scene::RoomType;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn batches_keep_only_the_slots_their_examples_use() {
        let room = RoomType::LivingRoom;
        let cfg = EditorConfig::tiny(room);
        let db = FurnitureDb::embedded().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pairs: Vec<EditPair> =
            generate_rooms(room, 3, 5).unwrap().iter().flat_map(|s| edit_pairs(s, "r", 6, db, &mut rng)).collect();
        let norm = BoxNormalizer::for_room(room);
        let codes = |_: &crate::scene::Object| vec![0u32; cfg.code_len];
        let ex: Vec<Example> = pairs.iter().map(|p| example(p, &cfg, &norm, &codes, Some(&mut rng)).unwrap()).collect();
        let refs: Vec<&Example> = ex.iter().collect();
        let used = pairs.iter().map(|p| p.source.objects.len().max(p.target.objects.len())).max().unwrap();
        assert!(used < cfg.max_nodes, "the test needs rooms smaller than the model");
        let tok = CommandTokenizer::for_config(&cfg).unwrap();
        let lb = layout_batch(&refs, &cfg, &tok, &Device::Cpu).unwrap();
        assert_eq!(lb.target.classes.dims2().unwrap(), (ex.len(), used));
        assert_eq!(lb.anchors.dims3().unwrap(), (ex.len(), used, BOX_DIM));
        let gb = graph_batch(&refs, &cfg, &tok, &Device::Cpu).unwrap();
        assert_eq!(gb.source.edges.dims3().unwrap(), (ex.len(), used, used));
        // Cutting drops only empty slots: every object and relation is still there.
        for e in &ex {
            let t = e.target.truncated(used);
            assert!(t.is_consistent(&cfg));
            for i in 0..used {
                assert_eq!(t.classes[i], e.target.classes[i]);
                for j in 0..used {
                    assert_eq!(t.edge(i, j), e.target.edge(i, j));
                }
            }
            assert!(e.target.classes[used..].iter().all(|&c| c == cfg.node_empty()));
        }
        // The op target weighs `layout_target_weight`.
        let w = lb.weights.to_vec2::<f32>().unwrap();
        for (e, row) in ex.iter().zip(&w) {
            for (s, &v) in row.iter().enumerate() {
                assert_eq!(v, if e.op_target == Some(s) { cfg.layout_target_weight } else { 1.0 });
            }
        }
    }
}
