//! The command encoder: the MiniLM WordPiece tokenizer (bundled, Apache-2.0, see
//! `assets/tokenizer/NOTICE`) and a small transformer encoder trained with the diffusion models,
//! whose token features the graph blocks cross-attend to.

use candle_core::{Device, Module, Result, Tensor};
use candle_nn::VarBuilder;

use super::layers::{layer_norm, CrossAttention, Embed, GegluFeedForward};

/// The bundled `tokenizer.json` of all-MiniLM-L6-v2 (padding set to BatchLongest).
pub const TOKENIZER_JSON: &[u8] = include_bytes!("../../assets/tokenizer/tokenizer.json");

fn err(e: impl std::fmt::Display) -> candle_core::Error {
    candle_core::Error::Msg(format!("tokenizer: {e}"))
}

/// Token ids and padding mask of a batch of commands (row-major `[batch, len]`).
#[derive(Debug, Clone, PartialEq)]
pub struct TokenBatch {
    pub ids: Vec<u32>,
    pub mask: Vec<f32>,
    pub batch: usize,
    pub len: usize,
}

impl TokenBatch {
    /// `(ids [B, L] u32, mask [B, L] f32)`.
    pub fn to_tensors(&self, dev: &Device) -> Result<(Tensor, Tensor)> {
        Ok((
            Tensor::from_slice(&self.ids, (self.batch, self.len), dev)?,
            Tensor::from_slice(&self.mask, (self.batch, self.len), dev)?,
        ))
    }
}

/// WordPiece tokenization of commands, `[CLS] … [SEP]`, padded to the batch's longest and
/// truncated to `max_len`.
pub struct CommandTokenizer {
    tok: tokenizers::Tokenizer,
    max_len: usize,
    /// MiniLM id → compact id, when the model uses a compact vocabulary.
    remap: Option<Vec<u32>>,
}

/// MiniLM special token ids: [PAD], [UNK], [CLS], [SEP], [MASK].
pub const SPECIAL_IDS: [u32; 5] = [0, 100, 101, 102, 103];

impl CommandTokenizer {
    pub fn bundled(max_len: usize) -> Result<CommandTokenizer> {
        Self::from_bytes(TOKENIZER_JSON, max_len)
    }

    pub fn from_file(path: &std::path::Path, max_len: usize) -> Result<CommandTokenizer> {
        Self::from_bytes(&std::fs::read(path)?, max_len)
    }

    pub fn from_bytes(bytes: &[u8], max_len: usize) -> Result<CommandTokenizer> {
        let mut tok = tokenizers::Tokenizer::from_bytes(bytes).map_err(err)?;
        let pad = tok.get_padding().cloned().unwrap_or_default();
        tok.with_padding(Some(tokenizers::PaddingParams { strategy: tokenizers::PaddingStrategy::BatchLongest, ..pad }));
        tok.with_truncation(Some(tokenizers::TruncationParams { max_length: max_len, ..Default::default() }))
            .map_err(err)?;
        Ok(CommandTokenizer { tok, max_len, remap: None })
    }

    /// The bundled tokenizer set up for a model's config (its max length and, if it has one, its
    /// compact vocabulary).
    pub fn for_config(cfg: &super::config::EditorConfig) -> Result<CommandTokenizer> {
        let t = Self::bundled(cfg.max_text_len)?;
        if cfg.text_vocab_ids.is_empty() { Ok(t) } else { t.with_vocab(&cfg.text_vocab_ids) }
    }

    /// Maps ids to positions in `ids` (sorted MiniLM ids, including [UNK]); others → [UNK].
    pub fn with_vocab(mut self, ids: &[u32]) -> Result<CommandTokenizer> {
        let unk = ids.iter().position(|&i| i == 100).ok_or_else(|| err("a compact vocabulary must contain [UNK] (100)"))? as u32;
        let mut remap = vec![unk; self.vocab_size().max(ids.iter().max().map_or(0, |&m| m as usize + 1))];
        for (c, &id) in ids.iter().enumerate() {
            remap[id as usize] = c as u32;
        }
        self.remap = Some(remap);
        Ok(self)
    }

    /// The MiniLM ids used by a corpus of commands, with the special tokens: a compact vocabulary
    /// for `EditorConfig::with_text_vocab`.
    pub fn collect_vocab<'a>(&self, texts: impl IntoIterator<Item = &'a str>) -> Result<Vec<u32>> {
        let mut seen = std::collections::BTreeSet::from(SPECIAL_IDS);
        for t in texts {
            seen.extend(self.tok.encode(t, true).map_err(err)?.get_ids().iter().copied());
        }
        Ok(seen.into_iter().collect())
    }

    pub fn max_len(&self) -> usize {
        self.max_len
    }

    pub fn vocab_size(&self) -> usize {
        self.tok.get_vocab_size(true)
    }

    pub fn encode_batch(&self, texts: &[&str]) -> Result<TokenBatch> {
        let enc = self.tok.encode_batch(texts.to_vec(), true).map_err(err)?;
        let len = enc.iter().map(|e| e.get_ids().len()).max().unwrap_or(0).max(1);
        let mut ids = vec![0u32; texts.len() * len];
        let mut mask = vec![0f32; texts.len() * len];
        for (b, e) in enc.iter().enumerate() {
            for (i, (&id, &m)) in e.get_ids().iter().zip(e.get_attention_mask()).enumerate() {
                ids[b * len + i] = match &self.remap {
                    Some(r) => r.get(id as usize).copied().unwrap_or(r[100]),
                    None => id,
                };
                mask[b * len + i] = m as f32;
            }
        }
        Ok(TokenBatch { ids, mask, batch: texts.len(), len })
    }

    pub fn tokens(&self, text: &str) -> Result<Vec<String>> {
        Ok(self.tok.encode(text, true).map_err(err)?.get_tokens().to_vec())
    }
}

/// One pre-norm encoder block: self-attention with key padding mask, then GEGLU.
#[derive(Debug, Clone)]
struct EncoderBlock {
    attn: CrossAttention,
    ff: GegluFeedForward,
}

/// A small transformer encoder over WordPiece ids → token features `[B, L, text_width]`
/// (padded positions zeroed) with learned positions.
#[derive(Debug, Clone)]
pub struct CommandEncoder {
    tokens: Embed,
    positions: Embed,
    blocks: Vec<EncoderBlock>,
    max_len: usize,
}

impl CommandEncoder {
    pub fn new(vocab: usize, width: usize, layers: usize, heads: usize, max_len: usize, vb: VarBuilder) -> Result<Self> {
        let blocks = (0..layers)
            .map(|i| {
                let vb = vb.pp(format!("blocks.{i}"));
                Ok(EncoderBlock {
                    attn: CrossAttention::new(width, width, heads, vb.pp("attn"))?,
                    ff: GegluFeedForward::new(width, 2, vb.pp("ff"))?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(CommandEncoder {
            tokens: Embed::new(vocab, width, vb.pp("tokens"))?,
            positions: Embed::new(max_len, width, vb.pp("positions"))?,
            blocks,
            max_len,
        })
    }

    /// `ids`: `[B, L]` u32, `mask`: `[B, L]` f32 (1 real token). Returns `[B, L, width]`.
    pub fn forward(&self, ids: &Tensor, mask: &Tensor) -> Result<Tensor> {
        let (b, l) = ids.dims2()?;
        if l > self.max_len {
            candle_core::bail!("command has {l} tokens, more than the encoder's {}", self.max_len);
        }
        // One position row per token (no broadcast over the batch: see `role_ids`).
        let pos: Vec<u32> = (0..b * l).map(|i| (i % l) as u32).collect();
        let pos = Tensor::from_vec(pos, (b, l), ids.device())?;
        let mut x = (self.tokens.forward(ids)? + self.positions.forward(&pos)?)?;
        let m3 = mask.reshape((b, l, 1))?;
        for blk in &self.blocks {
            let h = layer_norm(&x)?;
            x = (&x + blk.attn.forward(&h, &h, mask, Some(mask))?)?;
            x = (&x + blk.ff.forward(&layer_norm(&x)?)?)?;
        }
        layer_norm(&x)?.broadcast_mul(&m3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::DType;
    use candle_nn::VarMap;

    #[test]
    fn bundled_tokenizer_pads_to_batch_longest() {
        let t = CommandTokenizer::bundled(64).unwrap();
        assert_eq!(t.vocab_size(), 30522);
        let b = t
            .encode_batch(&["Remove object : a ceiling lamp", "Move object towards the left direction for 0.5 meters : a wooden double bed"])
            .unwrap();
        assert_eq!(b.batch, 2);
        assert!(b.len < 64, "BatchLongest, not the file's fixed 128");
        assert_eq!(b.ids[0], 101, "[CLS]");
        let n0 = b.mask[..b.len].iter().filter(|&&m| m == 1.0).count();
        assert_eq!(b.ids[n0 - 1], 102, "[SEP] ends the real tokens");
        assert!(b.mask[n0..b.len].iter().all(|&m| m == 0.0) && b.ids[n0..b.len].iter().all(|&i| i == 0));
        assert!(b.mask[b.len..].iter().all(|&m| m == 1.0), "the longest row is all real");
        assert_eq!(t.tokens("Remove Object").unwrap(), vec!["[CLS]", "remove", "object", "[SEP]"]);
        // WordPiece splits words outside the vocabulary into pieces.
        assert_eq!(t.tokens("Enlarge object").unwrap(), vec!["[CLS]", "en", "##lar", "##ge", "object", "[SEP]"]);
        let long = "bed ".repeat(200);
        assert_eq!(t.encode_batch(&[long.as_str()]).unwrap().len, 64);
    }

    #[test]
    fn compact_vocabulary_maps_unknown_words_to_unk() {
        let t = CommandTokenizer::bundled(32).unwrap();
        let corpus = ["Remove object : a wooden bed", "Add object : a lamp ; location : left of a bed"];
        let ids = t.collect_vocab(corpus).unwrap();
        assert!(ids.windows(2).all(|w| w[0] < w[1]) && ids.contains(&100) && ids.contains(&0));
        let cfg = crate::model::EditorConfig::tiny(crate::scene::RoomType::Bedroom).with_text_vocab(ids.clone());
        assert_eq!(cfg.text_vocab, ids.len());
        cfg.validate().unwrap();
        let c = CommandTokenizer::for_config(&cfg).unwrap();
        let b = c.encode_batch(&["Remove object : a lamp", "Remove object : a purple giraffe"]).unwrap();
        assert!(b.ids.iter().all(|&i| (i as usize) < ids.len()));
        let unk = ids.iter().position(|&i| i == 100).unwrap() as u32;
        let row = |r: usize| b.ids[r * b.len..(r + 1) * b.len].to_vec();
        assert!(!row(0).contains(&unk), "every word of the first command is in the corpus");
        assert!(row(1).contains(&unk), "giraffe is not");
        assert_eq!(row(0)[0], ids.iter().position(|&i| i == 101).unwrap() as u32, "[CLS] remapped");
    }

    #[test]
    fn encoder_ignores_padding() {
        let dev = Device::Cpu;
        let vm = VarMap::new();
        let enc = CommandEncoder::new(100, 8, 2, 2, 16, VarBuilder::from_varmap(&vm, DType::F32, &dev)).unwrap();
        let ids = Tensor::new(&[[5u32, 6, 7, 0, 0], [8, 9, 10, 11, 12]], &dev).unwrap();
        let ids2 = Tensor::new(&[[5u32, 6, 7, 42, 99], [8, 9, 10, 11, 12]], &dev).unwrap();
        let mask = Tensor::new(&[[1f32, 1.0, 1.0, 0.0, 0.0], [1.0; 5]], &dev).unwrap();
        let a = enc.forward(&ids, &mask).unwrap();
        let b = enc.forward(&ids2, &mask).unwrap();
        assert_eq!(a.dims(), &[2, 5, 8]);
        assert_eq!(a.to_vec3::<f32>().unwrap(), b.to_vec3::<f32>().unwrap());
    }
}
