//! Model configurations: one `EditorConfig` builds both diffusion models of a room type (graph
//! and layout; each has its own weights). It is saved as JSON next to the weights.

use serde::{Deserialize, Serialize};

use crate::scene::RoomType;

/// Sizes and vocabularies of the scene editor's two diffusion models (TRAINING.md, "The models").
///
/// Index conventions (per room type, `C = num_classes`, `R = num_relations = 10`,
/// `V = codebook_size = 64`):
/// * node class: `0..C` categories in `RoomType::categories()` order, `C` empty, `C + 1` mask;
/// * object-feature code: `0..V` codebook entries, `V` empty, `V + 1` mask;
/// * edge: `0..R` predicates in `Relation::ALL` order, `R` empty (= `EDGE_EMPTY`), `R + 1` mask
///   (= `EDGE_MASK`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EditorConfig {
    pub room_type: RoomType,
    /// Number of furniture categories of the room type (21 bedroom, 24 living/dining).
    pub num_classes: usize,
    /// Object slots per scene (12 bedroom, 21 living/dining); source and target each get this many.
    pub max_nodes: usize,
    /// Spatial predicates (10).
    pub num_relations: usize,
    /// Object-feature codes per object (4) and codebook entries (64), as the VQ-VAE makes them.
    pub code_len: usize,
    pub codebook_size: usize,
    /// Embedding width of one object-feature code (the node input concatenates `code_len` of them).
    pub code_dim: usize,

    /// Node stream width (also the attention width), edge stream width, heads, blocks.
    pub width: usize,
    pub edge_width: usize,
    pub heads: usize,
    pub layers: usize,
    /// Feed-forward hidden sizes (GEGLU): `ff_mult × width` on nodes, `edge_ff_mult ×
    /// edge_width` on edges (the reference uses 4 for both).
    pub ff_mult: usize,
    pub edge_ff_mult: usize,
    /// Timestep embedding width (AdaLN input).
    pub t_dim: usize,

    /// Command encoder: WordPiece vocabulary (MiniLM, 30 522, or the size of `text_vocab_ids`),
    /// width, blocks, heads, max tokens.
    pub text_vocab: usize,
    /// Optional compact vocabulary: the MiniLM ids the encoder knows (sorted, including the
    /// special tokens); other ids map to [UNK]. Empty = the full vocabulary. See
    /// `CommandTokenizer::collect_vocab` and `EditorConfig::with_text_vocab`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub text_vocab_ids: Vec<u32>,
    pub text_width: usize,
    pub text_layers: usize,
    pub text_heads: usize,
    pub max_text_len: usize,

    /// Explicit op conditioning beside the text (op kind, numbers, grounded node flags). `false`
    /// builds the models without it (the ablation); op inputs are then ignored.
    pub op_conditioning: bool,
    /// Width of an optional description feature fed with the op (e.g. the MiniLM embedding of an
    /// add/replace description); 0 = not used.
    #[serde(default)]
    pub op_desc_dim: usize,
    /// The op vector is also added to the op target's node embedding (not only to the timestep
    /// embedding), so the node that changes sees the distance, angle or factor directly.
    /// `false` in files saved before this existed.
    #[serde(default)]
    pub op_at_target: bool,
    /// The op vector ends with a translate's signed move in metres (`condition::op_vector_for`).
    /// `false` in older files.
    #[serde(default)]
    pub op_displacement: bool,

    /// Graph diffusion steps (absorbing schedule, 100) and default sampling steps (≤ that).
    pub graph_steps: usize,
    pub graph_sample_steps: usize,
    /// Layout DDPM training steps (1000), default sampling steps, and whether sampling defaults to
    /// DDIM (η = 0) instead of ancestral DDPM.
    pub layout_train_steps: usize,
    pub layout_sample_steps: usize,
    pub layout_ddim: bool,
    /// Classifier-free guidance defaults: graph text 1.5, graph source 2.0, layout 1.2.
    pub text_guidance: f32,
    pub source_guidance: f32,
    pub layout_guidance: f32,
    /// Training: probability of dropping the text (and, independently, the source) condition,
    /// for the graph model (reference 0.2) and the layout model (reference 0.5).
    pub cfg_drop_prob: f32,
    pub layout_cfg_drop_prob: f32,
    /// Layout boxes are diffused relative to an anchor (`model::encode::slot_anchors`: the source
    /// box of the same slot, or for an add the reference object's box) instead of in absolute
    /// room coordinates, so "move 0.5 m" is a small offset from where the object already is.
    /// `false` in files saved before this existed.
    #[serde(default)]
    pub layout_anchored: bool,
    /// Anchored layouts diffuse `(box − anchor) × layout_offset_scale` (normalised units): an
    /// offset of a few decimetres is then not lost in the unit-variance noise.
    #[serde(default = "one")]
    pub layout_offset_scale: f32,
    /// The layout network predicts the clean value x̂_0 instead of the noise ε (the samplers get
    /// ε back from it). ε-prediction needs the offset to the last few millimetres to denoise
    /// the final steps; x̂_0-prediction learns a stated move directly. `false` in older files.
    #[serde(default)]
    pub layout_predict_x0: bool,
    /// Layout training: loss weight of the op's target slot (the others weigh 1).
    #[serde(default = "one")]
    pub layout_target_weight: f32,
    /// Doors and windows the models see as fixed context nodes (`model::openings`), at most this
    /// many per room; 0 in files saved before the models saw openings (they ignore them).
    #[serde(default)]
    pub opening_nodes: usize,
}

fn one() -> f32 {
    1.0
}

/// Openings a model sees: the generated rooms have at most 2 doors and 3 windows.
pub const MAX_OPENING_NODES: usize = 5;

impl EditorConfig {
    fn base(room_type: RoomType) -> EditorConfig {
        EditorConfig {
            room_type,
            num_classes: room_type.categories().len(),
            max_nodes: room_type.max_objects(),
            num_relations: 10,
            code_len: 4,
            codebook_size: 64,
            code_dim: 32,
            width: 128,
            edge_width: 32,
            heads: 4,
            layers: 4,
            ff_mult: 4,
            edge_ff_mult: 2,
            t_dim: 64,
            text_vocab: 30522,
            text_vocab_ids: Vec::new(),
            text_width: 128,
            text_layers: 2,
            text_heads: 4,
            max_text_len: 64,
            op_conditioning: true,
            op_desc_dim: 0,
            op_at_target: true,
            op_displacement: true,
            graph_steps: 100,
            graph_sample_steps: 100,
            layout_train_steps: 1000,
            layout_sample_steps: 100,
            layout_ddim: false,
            text_guidance: 1.5,
            source_guidance: 2.0,
            layout_guidance: 1.2,
            cfg_drop_prob: 0.2,
            layout_cfg_drop_prob: 0.5,
            layout_anchored: true,
            layout_offset_scale: 3.0,
            layout_predict_x0: true,
            layout_target_weight: 4.0,
            opening_nodes: MAX_OPENING_NODES,
        }
    }

    /// A very small model for tests (a few thousand parameters outside the embeddings).
    pub fn tiny(room_type: RoomType) -> EditorConfig {
        EditorConfig {
            code_dim: 4,
            width: 16,
            edge_width: 8,
            heads: 2,
            layers: 2,
            ff_mult: 2,
            edge_ff_mult: 2,
            t_dim: 8,
            text_vocab: 30522,
            text_width: 16,
            text_layers: 1,
            text_heads: 2,
            max_text_len: 32,
            ..EditorConfig::base(room_type)
        }
    }

    /// The size we ship and train on CPU: width 128, edge 32, 4 heads, 4 blocks, a 2-block
    /// 128-wide command encoder; sampling defaults to 15 graph steps and DDIM-15 for the layout
    /// (the reference's 100 / DDPM-100 stay available through the sample options).
    pub fn shipped(room_type: RoomType) -> EditorConfig {
        EditorConfig { graph_sample_steps: 15, layout_sample_steps: 15, layout_ddim: true, ..EditorConfig::base(room_type) }
    }

    /// The reference code's size: width 512, edge 128, 8 heads, 5 blocks (a 4-block 512-wide
    /// command encoder stands in for the reference's frozen CLIP/T5 text encoder).
    pub fn reference(room_type: RoomType) -> EditorConfig {
        EditorConfig {
            code_dim: 128,
            width: 512,
            edge_width: 128,
            heads: 8,
            layers: 5,
            ff_mult: 4,
            edge_ff_mult: 4,
            t_dim: 128,
            text_width: 512,
            text_layers: 4,
            text_heads: 8,
            max_text_len: 77,
            ..EditorConfig::base(room_type)
        }
    }

    /// The same configuration with a compact command vocabulary (MiniLM ids, see
    /// `CommandTokenizer::collect_vocab`): fewer parameters, and no untrained embedding rows.
    pub fn with_text_vocab(mut self, mut ids: Vec<u32>) -> EditorConfig {
        ids.sort_unstable();
        ids.dedup();
        self.text_vocab = ids.len();
        self.text_vocab_ids = ids;
        self
    }

    /// The same configuration without explicit op conditioning (the ablation).
    pub fn without_op_conditioning(mut self) -> EditorConfig {
        self.op_conditioning = false;
        self.op_desc_dim = 0;
        self
    }

    pub fn node_empty(&self) -> u32 {
        self.num_classes as u32
    }
    pub fn node_mask(&self) -> u32 {
        self.num_classes as u32 + 1
    }
    pub fn code_empty(&self) -> u32 {
        self.codebook_size as u32
    }
    pub fn code_mask(&self) -> u32 {
        self.codebook_size as u32 + 1
    }
    pub fn edge_empty(&self) -> u32 {
        self.num_relations as u32
    }
    pub fn edge_mask(&self) -> u32 {
        self.num_relations as u32 + 1
    }

    /// The graph transformer's sizes (`last_updates_edges`: see `GraphTransformerDims`).
    pub fn trunk_dims(&self, last_updates_edges: bool) -> super::graph_transformer::GraphTransformerDims {
        super::graph_transformer::GraphTransformerDims {
            width: self.width,
            edge_width: self.edge_width,
            heads: self.heads,
            layers: self.layers,
            ff_mult: self.ff_mult,
            edge_ff_mult: self.edge_ff_mult,
            t_dim: self.t_dim,
            ctx_dim: self.text_width,
            last_updates_edges,
        }
    }

    /// Width of the op vector (see `condition::op_vector`).
    pub fn op_dim(&self) -> usize {
        op_dim(self.num_classes, self.num_relations) + if self.op_displacement { 2 } else { 0 }
    }

    pub fn validate(&self) -> Result<(), String> {
        // Bounds far above the shipped models' (12–24 nodes, width 128–256): a config that asks
        // for a million nodes is refused before anything is allocated for it.
        let bounds = [
            ("max_nodes", self.max_nodes, 256),
            ("num_classes", self.num_classes, 1024),
            ("num_relations", self.num_relations, 64),
            ("code_len", self.code_len, 64),
            ("codebook_size", self.codebook_size, 65_536),
            ("code_dim", self.code_dim, 4096),
            ("width", self.width, 4096),
            ("edge_width", self.edge_width, 4096),
            ("heads", self.heads, 64),
            ("layers", self.layers, 64),
            ("ff_mult", self.ff_mult, 16),
            ("edge_ff_mult", self.edge_ff_mult, 16),
            ("t_dim", self.t_dim, 4096),
            ("text_vocab", self.text_vocab, 1_000_000),
            ("text_width", self.text_width, 4096),
            ("text_layers", self.text_layers, 64),
            ("text_heads", self.text_heads, 64),
            ("max_text_len", self.max_text_len, 1024),
            ("graph_steps", self.graph_steps, 100_000),
            ("layout_train_steps", self.layout_train_steps, 100_000),
            ("opening_nodes", self.opening_nodes, 64),
        ];
        if let Some((name, v, max)) = bounds.into_iter().find(|(_, v, max)| v > max) {
            return Err(format!("{name} = {v} is beyond what this build loads (at most {max})"));
        }
        if self.heads == 0 || self.text_heads == 0 {
            return Err("heads and text_heads must be at least 1".into());
        }
        let checks = [
            (self.width.is_multiple_of(self.heads), "width must be a multiple of heads"),
            (self.text_width.is_multiple_of(self.text_heads), "text_width must be a multiple of text_heads"),
            (self.t_dim.is_multiple_of(2) && self.t_dim > 0, "t_dim must be even"),
            (self.width.is_multiple_of(2), "width must be even (sinusoidal slot encoding)"),
            (self.num_relations.is_multiple_of(2), "relations come in reverse pairs"),
            (self.max_nodes >= 1 && self.code_len >= 1, "need nodes and codes"),
            (self.text_vocab_ids.is_empty() || self.text_vocab_ids.len() == self.text_vocab, "text_vocab must equal text_vocab_ids.len()"),
            (self.graph_steps >= 1 && self.layout_train_steps >= 2, "need diffusion steps"),
            (self.graph_sample_steps >= 1 && self.graph_sample_steps <= self.graph_steps, "graph_sample_steps in 1..=graph_steps"),
            (self.layout_sample_steps >= 1 && self.layout_sample_steps <= self.layout_train_steps, "layout_sample_steps in 1..=layout_train_steps"),
        ];
        for (ok, msg) in checks {
            if !ok {
                return Err(msg.to_string());
            }
        }
        Ok(())
    }
}

/// The VQ-VAE that compresses a 384-d MiniLM description feature into `num_codes` indices of a
/// `codebook_size`-entry codebook.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VqVaeConfig {
    pub in_dim: usize,
    pub hidden: usize,
    pub num_codes: usize,
    pub code_dim: usize,
    pub codebook_size: usize,
    /// Commitment loss weight β.
    pub commitment: f32,
}

impl VqVaeConfig {
    pub fn shipped() -> VqVaeConfig {
        VqVaeConfig { in_dim: 384, hidden: 512, num_codes: 4, code_dim: 32, codebook_size: 64, commitment: 0.25 }
    }
    pub fn tiny() -> VqVaeConfig {
        VqVaeConfig { in_dim: 24, hidden: 32, num_codes: 4, code_dim: 8, codebook_size: 16, commitment: 0.25 }
    }
}

/// Length of the op vector `condition::op_vector` builds (the width the models are sized by):
/// kind one-hot (6) ‖ direction one-hot (4) ‖ distance (m) ‖ cos angle ‖ sin angle ‖ ln factor ‖
/// relation one-hot (R) ‖ category one-hot (C). Fields an op does not have are zero.
pub fn op_dim(num_classes: usize, num_relations: usize) -> usize {
    6 + 4 + 1 + 2 + 1 + num_relations + num_classes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configs_are_valid_and_round_trip_json() {
        for rt in RoomType::ALL {
            for c in [EditorConfig::tiny(rt), EditorConfig::shipped(rt), EditorConfig::reference(rt)] {
                c.validate().unwrap();
                let back: EditorConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
                assert_eq!(back, c);
            }
        }
        let b = EditorConfig::shipped(RoomType::Bedroom);
        assert_eq!((b.num_classes, b.max_nodes), (21, 12));
        let l = EditorConfig::shipped(RoomType::LivingRoom);
        assert_eq!((l.num_classes, l.max_nodes), (24, 21));
        assert_eq!(b.edge_empty() as usize, crate::scene::graph::EDGE_EMPTY);
        assert_eq!(b.edge_mask() as usize, crate::scene::graph::EDGE_MASK);
        let r = EditorConfig::reference(RoomType::Bedroom);
        assert_eq!((r.width, r.edge_width, r.heads, r.layers), (512, 128, 8, 5));
        assert!(!b.clone().without_op_conditioning().op_conditioning);
    }
}
