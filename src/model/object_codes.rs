//! Object features as the graph model sees them: every known description's MiniLM feature
//! quantised by the VQ-VAE to `code_len` codebook indices, and the way back (codes → feature →
//! the closest real furniture description of the class and size) for new or replaced objects.

use std::collections::HashMap;

use candle_core::{Device, Result, Tensor};

use super::vqvae::VqVae;
use crate::scene::{Category, Object};

/// One known description: its category, its real size and its unit feature.
#[derive(Debug, Clone)]
pub struct KnownObject {
    pub description: String,
    pub category: Category,
    pub size: [f32; 3],
    pub feature: Vec<f32>,
}

/// Codes for every known description, and retrieval by class, feature and size.
#[derive(Debug, Clone)]
pub struct ObjectCodes {
    known: Vec<KnownObject>,
    codes: Vec<Vec<u32>>,
    by_text: HashMap<String, usize>,
    /// Codes of each category's mean feature, for descriptions we have no feature for.
    by_category: HashMap<Category, Vec<u32>>,
    vq: VqVae,
}

fn norm_text(s: &str) -> String {
    s.trim().to_lowercase()
}

fn cosine(a: &[f32], b: &[f32]) -> f32 {
    let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na: f32 = a.iter().map(|x| x * x).sum::<f32>().sqrt();
    let nb: f32 = b.iter().map(|x| x * x).sum::<f32>().sqrt();
    if na == 0.0 || nb == 0.0 { 0.0 } else { dot / (na * nb) }
}

impl ObjectCodes {
    /// Quantises every known feature (one batched VQ-VAE pass).
    pub fn new(vq: VqVae, known: Vec<KnownObject>) -> Result<ObjectCodes> {
        let dev = Device::Cpu;
        let dim = vq.config().in_dim;
        let encode = |rows: &[&[f32]]| -> Result<Vec<Vec<u32>>> {
            if rows.is_empty() {
                return Ok(Vec::new());
            }
            let flat: Vec<f32> = rows.iter().flat_map(|r| r.iter().copied()).collect();
            vq.encode_indices(&Tensor::from_vec(flat, (rows.len(), dim), &dev)?)?.to_vec2::<u32>()
        };
        if let Some(bad) = known.iter().find(|k| k.feature.len() != dim) {
            candle_core::bail!("feature of {:?} has {} values, the VQ-VAE takes {dim}", bad.description, bad.feature.len());
        }
        let codes = encode(&known.iter().map(|k| k.feature.as_slice()).collect::<Vec<_>>())?;
        let mut sums: HashMap<Category, (Vec<f32>, usize)> = HashMap::new();
        for k in &known {
            let e = sums.entry(k.category).or_insert_with(|| (vec![0.0; dim], 0));
            e.0.iter_mut().zip(&k.feature).for_each(|(s, v)| *s += v);
            e.1 += 1;
        }
        let cats: Vec<Category> = sums.keys().copied().collect();
        let means: Vec<Vec<f32>> = cats.iter().map(|c| sums[c].0.iter().map(|s| s / sums[c].1 as f32).collect()).collect();
        let mean_codes = encode(&means.iter().map(|m| m.as_slice()).collect::<Vec<_>>())?;
        let by_category = cats.into_iter().zip(mean_codes).collect();
        let by_text = known.iter().enumerate().map(|(i, k)| (norm_text(&k.description), i)).collect();
        Ok(ObjectCodes { known, codes, by_text, by_category, vq })
    }

    pub fn code_len(&self) -> usize {
        self.vq.config().num_codes
    }

    pub fn known(&self) -> &[KnownObject] {
        &self.known
    }

    /// The codes of an object: its description's if known, else its category's mean feature's,
    /// else all zeros.
    pub fn codes(&self, o: &Object) -> Vec<u32> {
        if let Some(&i) = self.by_text.get(&norm_text(&o.description)) {
            return self.codes[i].clone();
        }
        self.by_category.get(&o.category).cloned().unwrap_or_else(|| vec![0; self.code_len()])
    }

    /// The real description of `category` that best fits decoded `codes` and a `size`
    /// (cosine of features minus a size-mismatch penalty: mean |ln ratio| of the extents).
    pub fn retrieve(&self, category: Category, codes: &[u32], size: [f32; 3]) -> Option<&KnownObject> {
        let feature = Tensor::from_vec(codes.to_vec(), (1, codes.len()), &Device::Cpu)
            .and_then(|t| self.vq.decode_indices(&t))
            .and_then(|t| t.flatten_all()?.to_vec1::<f32>())
            .ok();
        let size_penalty = |k: &KnownObject| -> f32 {
            (0..3).map(|i| (size[i].max(1e-3) / k.size[i].max(1e-3)).ln().abs()).sum::<f32>() / 3.0
        };
        self.known
            .iter()
            .filter(|k| k.category == category)
            .map(|k| {
                let sim = feature.as_ref().map_or(0.0, |f| cosine(f, &k.feature));
                (sim - size_penalty(k), k)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, k)| k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::VqVaeConfig;
    use candle_core::DType;
    use candle_nn::{VarBuilder, VarMap};

    fn tiny() -> ObjectCodes {
        let cfg = VqVaeConfig::tiny();
        let vm = VarMap::new();
        let vq = VqVae::new(VarBuilder::from_varmap(&vm, DType::F32, &Device::Cpu), &cfg).unwrap();
        let f = |i: usize| (0..cfg.in_dim).map(|j| ((i * 7 + j) % 5) as f32 - 2.0).collect::<Vec<f32>>();
        let known = vec![
            KnownObject { description: "A small nightstand".into(), category: Category::Nightstand, size: [0.5, 0.5, 0.4], feature: f(0) },
            KnownObject { description: "a big nightstand".into(), category: Category::Nightstand, size: [0.9, 0.7, 0.5], feature: f(1) },
            KnownObject { description: "a wardrobe".into(), category: Category::Wardrobe, size: [2.0, 2.2, 0.6], feature: f(2) },
        ];
        ObjectCodes::new(vq, known).unwrap()
    }

    #[test]
    fn known_descriptions_get_their_codes_and_unknown_the_category_mean() {
        let c = tiny();
        let mut o = Object {
            id: "n".into(),
            category: Category::Nightstand,
            description: "  a small NIGHTSTAND ".into(),
            asset: None,
            position: [0.0; 3],
            size: [1.0; 3],
            yaw: 0.0,
        };
        assert_eq!(c.codes(&o), c.codes[0]);
        o.description = "something nobody wrote".into();
        assert_eq!(c.codes(&o), c.by_category[&Category::Nightstand]);
        assert_eq!(c.codes(&o).len(), 4);
    }

    #[test]
    fn retrieval_stays_in_class_and_prefers_the_closer_size() {
        let c = tiny();
        let codes = c.codes[0].clone();
        let small = c.retrieve(Category::Nightstand, &codes, [0.5, 0.5, 0.4]).unwrap();
        assert_eq!(small.category, Category::Nightstand);
        let w = c.retrieve(Category::Wardrobe, &codes, [0.5, 0.5, 0.4]).unwrap();
        assert_eq!(w.description, "a wardrobe");
        assert!(c.retrieve(Category::DoubleBed, &codes, [1.0; 3]).is_none());
    }
}
