//! Conditioning shared by both diffusion models: the command (token features by cross-attention)
//! and, beside it, the explicit op (op kind, numbers, category, relation → added to the timestep
//! embedding; grounded target / reference flags → added to the node embeddings). Dropping the
//! "text" condition for classifier-free guidance zeroes all of these together.

use candle_core::{Device, Module, Result, Tensor};
use candle_nn::VarBuilder;

use super::command_encoder::CommandEncoder;
use super::config::EditorConfig;
use super::layers::{batch_broadcast, Lin};
use crate::ops::{Direction, EditOp, OpKind};
use crate::scene::RoomType;

/// The op vector's length (its layout is documented with the sizes, in `config`).
pub use super::config::op_dim;

/// The op vector of one op for a room type (see `op_dim`).
pub fn op_vector(op: &EditOp, room: RoomType) -> Vec<f32> {
    let c = room.categories().len();
    let r = 10;
    let mut v = vec![0f32; op_dim(c, r)];
    let kind = OpKind::ALL.iter().position(|&k| k == op.kind()).unwrap();
    v[kind] = 1.0;
    let (dir0, dist, ang, fac, rel0, cat0) = (6, 10, 11, 13, 14, 14 + r);
    match op {
        EditOp::Translate { direction, distance, .. } => {
            v[dir0 + Direction::ALL.iter().position(|d| d == direction).unwrap()] = 1.0;
            v[dist] = *distance;
        }
        EditOp::Rotate { angle, .. } => {
            let a = angle.to_radians();
            v[ang] = a.cos();
            v[ang + 1] = a.sin();
        }
        EditOp::Scale { factor, .. } => v[fac] = factor.ln(),
        EditOp::Replace { category, .. } => {
            if let Some(i) = room.class_index(*category) {
                v[cat0 + i] = 1.0;
            }
        }
        EditOp::Add { category, relation, .. } => {
            if let Some(i) = room.class_index(*category) {
                v[cat0 + i] = 1.0;
            }
            v[rel0 + relation.index()] = 1.0;
        }
        EditOp::Remove { .. } => {}
    }
    v
}

/// The op vector a model of `cfg` takes: `op_vector`, and with `op_displacement` the move of a
/// translate as a signed vector in metres (x, z) after it, so the offset is linear in the input
/// (the one-hot direction times the distance is not).
pub fn op_vector_for(cfg: &EditorConfig, op: &EditOp) -> Vec<f32> {
    let mut v = op_vector(op, cfg.room_type);
    if cfg.op_displacement {
        let d = match op {
            EditOp::Translate { direction, distance, .. } => direction.vector().map(|c| c * distance),
            _ => [0.0, 0.0],
        };
        v.extend_from_slice(&d);
    }
    v
}

/// Per-slot flags `[n, 2]` (row-major): `[is target, is reference]`.
pub fn node_flags(n: usize, target: Option<usize>, reference: Option<usize>) -> Vec<f32> {
    let mut f = vec![0f32; n * 2];
    if let Some(t) = target.filter(|&t| t < n) {
        f[t * 2] = 1.0;
    }
    if let Some(r) = reference.filter(|&r| r < n) {
        f[r * 2 + 1] = 1.0;
    }
    f
}

/// The slots of an op's target and reference, given the object id in each slot.
pub fn op_slots(op: &EditOp, slot_ids: &[Option<&str>]) -> (Option<usize>, Option<usize>) {
    let find = |id: Option<&str>| id.and_then(|id| slot_ids.iter().position(|s| *s == Some(id)));
    (find(op.target()), find(op.reference()))
}

/// Op inputs of a batch.
#[derive(Debug, Clone)]
pub struct OpTensors {
    /// `[B, op_dim]` f32.
    pub vector: Tensor,
    /// `[B, N, 2]` f32 flags per slot (source slot i and target slot i are the same object).
    pub flags: Tensor,
    /// `[B, op_desc_dim]` f32, when the config uses a description feature.
    pub desc: Option<Tensor>,
}

/// The condition of a batch of edits.
#[derive(Debug, Clone)]
pub struct Condition {
    /// `[B, L]` u32 WordPiece ids and `[B, L]` f32 padding mask.
    pub tokens: Tensor,
    pub token_mask: Tensor,
    /// Explicit op inputs; ignored when the model was built without op conditioning.
    pub op: Option<OpTensors>,
}

/// The condition after encoding (constant over the denoising steps of one sample).
#[derive(Debug, Clone)]
pub struct EncodedCondition {
    /// `[B, L, text_width]` and `[B, L]`.
    pub ctx: Tensor,
    pub ctx_mask: Tensor,
    /// `[B, t_dim]`, added to the timestep embedding.
    pub op_t: Option<Tensor>,
    /// `[B, N, W]`, added to the target and source node embeddings.
    pub flags_target: Option<Tensor>,
    pub flags_source: Option<Tensor>,
}

impl EncodedCondition {
    /// Zeroes the condition of the batch elements whose `keep` (`[B]` f32) is 0.
    pub fn with_keep(&self, keep: &Tensor) -> Result<EncodedCondition> {
        let k = |t: &Tensor| -> Result<Tensor> { t.broadcast_mul(&batch_broadcast(keep, t.rank())?) };
        Ok(EncodedCondition {
            ctx: k(&self.ctx)?,
            ctx_mask: self.ctx_mask.clone(),
            op_t: self.op_t.as_ref().map(k).transpose()?,
            flags_target: self.flags_target.as_ref().map(k).transpose()?,
            flags_source: self.flags_source.as_ref().map(k).transpose()?,
        })
    }

    /// The batch repeated `n` times (`[x; x; …]` along the batch).
    pub fn repeat(&self, n: usize) -> Result<EncodedCondition> {
        let r = |t: &Tensor| -> Result<Tensor> { Tensor::cat(&vec![t; n], 0) };
        Ok(EncodedCondition {
            ctx: r(&self.ctx)?,
            ctx_mask: r(&self.ctx_mask)?,
            op_t: self.op_t.as_ref().map(r).transpose()?,
            flags_target: self.flags_target.as_ref().map(r).transpose()?,
            flags_source: self.flags_source.as_ref().map(r).transpose()?,
        })
    }
}

/// Command encoder plus the op embeddings.
#[derive(Debug, Clone)]
pub struct ConditionEncoder {
    text: CommandEncoder,
    op: Option<OpEmbed>,
}

#[derive(Debug, Clone)]
struct OpEmbed {
    l1: Lin,
    l2: Lin,
    desc: Option<Lin>,
    flags_target: Lin,
    flags_source: Lin,
    /// `op_at_target`: the op vector → the target node's embedding.
    at_target: Option<Lin>,
}

impl ConditionEncoder {
    pub fn new(cfg: &EditorConfig, vb: VarBuilder) -> Result<ConditionEncoder> {
        let text = CommandEncoder::new(cfg.text_vocab, cfg.text_width, cfg.text_layers, cfg.text_heads, cfg.max_text_len, vb.pp("text"))?;
        let op = if cfg.op_conditioning {
            let vb = vb.pp("op");
            Some(OpEmbed {
                l1: Lin::new(cfg.op_dim(), cfg.t_dim, true, vb.pp("l1"))?,
                l2: Lin::new(cfg.t_dim, cfg.t_dim, true, vb.pp("l2"))?,
                desc: if cfg.op_desc_dim > 0 { Some(Lin::new(cfg.op_desc_dim, cfg.t_dim, false, vb.pp("desc"))?) } else { None },
                flags_target: Lin::new(2, cfg.width, false, vb.pp("flags_target"))?,
                flags_source: Lin::new(2, cfg.width, false, vb.pp("flags_source"))?,
                at_target: if cfg.op_at_target { Some(Lin::new(cfg.op_dim(), cfg.width, false, vb.pp("at_target"))?) } else { None },
            })
        } else {
            None
        };
        Ok(ConditionEncoder { text, op })
    }

    pub fn encode(&self, cond: &Condition) -> Result<EncodedCondition> {
        let ctx = self.text.forward(&cond.tokens, &cond.token_mask)?;
        let (mut op_t, mut ft, mut fs) = (None, None, None);
        if let Some(m) = &self.op {
            let Some(o) = &cond.op else {
                candle_core::bail!("this model uses op conditioning: the condition needs op inputs");
            };
            let mut h = m.l1.forward(&o.vector)?;
            if let (Some(d), Some(x)) = (&m.desc, &o.desc) {
                h = (h + d.forward(x)?)?;
            }
            op_t = Some(m.l2.forward(&h.gelu_erf()?)?);
            let mut f = m.flags_target.forward(&o.flags)?;
            if let Some(at) = &m.at_target {
                // [B, N, 1] "is the target" × [B, 1, W] op embedding.
                let is_target = o.flags.narrow(2, 0, 1)?;
                f = (f + is_target.broadcast_mul(&at.forward(&o.vector)?.unsqueeze(1)?)?)?;
            }
            ft = Some(f);
            fs = Some(m.flags_source.forward(&o.flags)?);
        }
        Ok(EncodedCondition { ctx, ctx_mask: cond.token_mask.clone(), op_t, flags_target: ft, flags_source: fs })
    }

    pub fn uses_op(&self) -> bool {
        self.op.is_some()
    }
}

/// Per-example op vectors (`op_vector`) and slot flags (`node_flags`).
pub type OpParts<'a> = (&'a [Vec<f32>], &'a [Vec<f32>]);

/// Builds a `Condition` from token batches and per-example op features on the CPU.
pub fn condition_from_parts(
    tokens: &super::command_encoder::TokenBatch,
    ops: Option<OpParts>,
    n_slots: usize,
    dev: &Device,
) -> Result<Condition> {
    let (ids, mask) = tokens.to_tensors(dev)?;
    let op = match ops {
        Some((vecs, flags)) => {
            let b = vecs.len();
            let d = vecs.first().map_or(0, |v| v.len());
            Some(OpTensors {
                vector: Tensor::from_vec(vecs.concat(), (b, d), dev)?,
                flags: Tensor::from_vec(flags.concat(), (b, n_slots, 2), dev)?,
                desc: None,
            })
        }
        None => None,
    };
    Ok(Condition { tokens: ids, token_mask: mask, op })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::graph::Relation;
    use crate::scene::Category;

    #[test]
    fn op_vectors_encode_kind_and_numbers() {
        let room = RoomType::Bedroom;
        let d = op_dim(21, 10);
        let t = op_vector(&EditOp::Translate { target: "a".into(), direction: Direction::Front, distance: 0.5 }, room);
        assert_eq!(t.len(), d);
        assert_eq!((t[0], t[6 + 2], t[10]), (1.0, 1.0, 0.5));
        let r = op_vector(&EditOp::Rotate { target: "a".into(), angle: 90.0 }, room);
        assert_eq!(r[1], 1.0);
        assert!(r[11].abs() < 1e-6 && (r[12] - 1.0).abs() < 1e-6);
        let s = op_vector(&EditOp::Scale { target: "a".into(), factor: 1.2 }, room);
        assert!((s[13] - 1.2f32.ln()).abs() < 1e-7);
        let a = op_vector(
            &EditOp::Add { frame: Default::default(), category: Category::Nightstand, description: String::new(), relation: Relation::LeftOf, reference: "b".into() },
            room,
        );
        assert_eq!((a[4], a[14 + 1], a[24 + 12]), (1.0, 1.0, 1.0));
        assert_eq!(a.iter().filter(|&&v| v != 0.0).count(), 3);
        assert_eq!(node_flags(3, Some(2), Some(0)), vec![0.0, 1.0, 0.0, 0.0, 1.0, 0.0]);
        let op = EditOp::Add { frame: Default::default(), category: Category::Nightstand, description: String::new(), relation: Relation::LeftOf, reference: "bed".into() };
        assert_eq!(op_slots(&op, &[Some("lamp"), None, Some("bed")]), (None, Some(2)));
        let cfg = EditorConfig::tiny(room);
        let left = EditOp::Translate { target: "a".into(), direction: Direction::Left, distance: 0.7 };
        let v = op_vector_for(&cfg, &left);
        assert_eq!(v.len(), cfg.op_dim());
        assert_eq!(&v[d..], &[-0.7, 0.0], "a left move is −x");
        assert_eq!(&v[..d], &op_vector(&left, room)[..]);
        let old = EditorConfig { op_displacement: false, ..cfg };
        assert_eq!(op_vector_for(&old, &left).len(), d);
    }
}
