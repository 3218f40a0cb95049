//! Dataset folders: `scene-00000.room.json` … (the generated rooms, ordinary scene files),
//! `pairs.jsonl` (one edit pair per line) and `dataset.json` (the manifest, written last, so a
//! folder with a manifest is complete).
//!
//! Generation is deterministic: scene `i` and its pairs come from their own ChaCha8 streams of
//! the seed, so the same options always give byte-identical files.

use std::collections::BTreeMap;
use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::DataError;
use super::furniture::FurnitureDb;
pub use super::manifest::{GenerateOptions, MANIFEST_FILE, MANIFEST_FORMAT, MANIFEST_VERSION, Manifest, read_manifest};
use super::pairs::{EditPair, edit_pairs};
use super::room_gen::{generate_room, scene_rng};
use crate::atomic_file::write_atomic;
use crate::ops::OpKind;

/// The edit pairs, one JSON object per line.
pub const PAIRS_FILE: &str = "pairs.jsonl";
/// A pairs.jsonl line longer than this is not a pair (a room of 21 objects is ≈ 12 kB).
pub const MAX_LINE_BYTES: usize = 4 * 1024 * 1024;

/// The file stem of scene `i`: `scene-00042`.
pub fn scene_stem(i: usize) -> String {
    format!("scene-{i:05}")
}

/// What [`generate`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateSummary {
    pub out_dir: PathBuf,
    pub options: GenerateOptions,
    pub scenes: usize,
    pub objects: usize,
    pub pairs: usize,
    pub pairs_by_kind: BTreeMap<OpKind, usize>,
    pub elapsed: Duration,
}

impl fmt::Display for GenerateSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kinds: Vec<String> = self.pairs_by_kind.iter().map(|(k, n)| format!("{k} {n}")).collect();
        write!(
            f,
            "{} {} scenes ({} objects, {:.2} per room) and {} edit pairs ({}) in {} (seed {}, {:.1} s)",
            self.scenes,
            self.options.room_type,
            self.objects,
            self.objects as f64 / self.scenes.max(1) as f64,
            self.pairs,
            kinds.join(", "),
            self.out_dir.display(),
            self.options.seed,
            self.elapsed.as_secs_f64()
        )
    }
}

/// The random stream of scene `i`'s edit pairs (independent of the room stream).
pub fn pair_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xED17_5EED_0000_0001);
    rng.set_stream(index as u64);
    rng
}

fn is_dataset_file(name: &str) -> bool {
    name == MANIFEST_FILE
        || name == PAIRS_FILE
        || (name.starts_with("scene-") && name.ends_with(".room.json"))
        || (name.starts_with('.') && name.contains(".tmp"))
}

/// Makes `dir` ready: created when missing; when it holds an earlier dataset (a manifest), that
/// dataset's files are removed; any other non-empty folder is refused rather than mixed into.
fn prepare_dir(dir: &Path) -> Result<(), DataError> {
    std::fs::create_dir_all(dir).map_err(|e| DataError::io(dir, e))?;
    let names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| DataError::io(dir, e))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if names.is_empty() {
        return Ok(());
    }
    let ours = names.iter().any(|n| n == MANIFEST_FILE);
    if !ours || names.iter().any(|n| !is_dataset_file(n)) {
        return Err(DataError::Other(format!(
            "{}: the folder is not empty and does not hold only an editroom dataset; choose an empty or new folder",
            dir.display()
        )));
    }
    for n in names {
        let p = dir.join(&n);
        std::fs::remove_file(&p).map_err(|e| DataError::io(&p, e))?;
    }
    Ok(())
}

/// Generates `opts.scenes` rooms and their edit pairs into `out_dir`. `on_progress(done, total)`
/// is called after each scene (and once with `done = 0` at the start).
pub fn generate(
    opts: GenerateOptions,
    out_dir: &Path,
    on_progress: &mut dyn FnMut(usize, usize),
) -> Result<GenerateSummary, DataError> {
    let start = Instant::now();
    if opts.scenes == 0 {
        return Err(DataError::Other("nothing to generate: --scenes must be at least 1".into()));
    }
    let db = FurnitureDb::embedded()?;
    prepare_dir(out_dir)?;
    let total = opts.scenes;
    on_progress(0, total);

    let pairs_path = out_dir.join(PAIRS_FILE);
    let tmp_path = out_dir.join(format!(".{PAIRS_FILE}.tmp-{}", std::process::id()));
    let file = File::create(&tmp_path).map_err(|e| DataError::io(&tmp_path, e))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    let (mut objects, mut pairs) = (0usize, 0usize);
    let mut by_kind: BTreeMap<OpKind, usize> = OpKind::ALL.iter().map(|k| (*k, 0)).collect();
    let per_scene = opts.pairs_per_scene();
    for i in 0..total {
        let scene = generate_room(opts.room_type, db, &mut scene_rng(opts.seed, i))?;
        let stem = scene_stem(i);
        let path = out_dir.join(format!("{stem}.room.json"));
        // A new file in a folder emptied by `prepare_dir`; the manifest, written atomically
        // last, is what marks the dataset complete.
        std::fs::write(&path, crate::scene::to_json_string(&scene)).map_err(|e| DataError::io(&path, e))?;
        objects += scene.objects.len();
        for p in edit_pairs(&scene, &stem, per_scene, db, &mut pair_rng(opts.seed, i)) {
            serde_json::to_writer(&mut w, &p.to_json()).map_err(|e| DataError::Other(e.to_string()))?;
            w.write_all(b"\n").map_err(|e| DataError::io(&tmp_path, e))?;
            *by_kind.entry(p.kind).or_default() += 1;
            pairs += 1;
        }
        on_progress(i + 1, total);
    }
    let file = w.into_inner().map_err(|e| DataError::io(&tmp_path, e.into_error()))?;
    file.sync_all().map_err(|e| DataError::io(&tmp_path, e))?;
    drop(file);
    std::fs::rename(&tmp_path, &pairs_path).map_err(|e| DataError::io(&pairs_path, e))?;

    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: MANIFEST_VERSION,
        generator: format!("editroom {}", env!("CARGO_PKG_VERSION")),
        options: opts,
        scenes: total,
        objects,
        pairs,
        pairs_by_kind: by_kind.clone(),
        scene_files: "scene-NNNNN.room.json".into(),
        pairs_file: PAIRS_FILE.into(),
    };
    let text = serde_json::to_string_pretty(&manifest).expect("manifest serialises") + "\n";
    let mpath = out_dir.join(MANIFEST_FILE);
    write_atomic(&mpath, text.as_bytes()).map_err(|e| DataError::io(&mpath, e))?;
    Ok(GenerateSummary {
        out_dir: out_dir.to_path_buf(),
        options: opts,
        scenes: total,
        objects,
        pairs,
        pairs_by_kind: by_kind,
        elapsed: start.elapsed(),
    })
}

/// Streams the pairs of a `pairs.jsonl` file (or of a dataset folder's), validating each line.
pub fn read_pairs(path: &Path) -> Result<PairReader, DataError> {
    let path = if path.is_dir() { path.join(PAIRS_FILE) } else { path.to_path_buf() };
    if let Ok(m) = std::fs::metadata(&path)
        && !m.is_file()
    {
        return Err(DataError::invalid(path.display().to_string(), "not a regular file"));
    }
    let file = File::open(&path).map_err(|e| DataError::io(&path, e))?;
    Ok(PairReader { reader: BufReader::with_capacity(1 << 20, file), path, line: 0, buf: String::new() })
}

/// An iterator over the pairs of a `pairs.jsonl`; errors name the file and line.
pub struct PairReader {
    reader: BufReader<File>,
    path: PathBuf,
    line: usize,
    buf: String,
}

impl Iterator for PairReader {
    type Item = Result<EditPair, DataError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            self.buf.clear();
            self.line += 1;
            let here = || format!("{}:{}", self.path.display(), self.line);
            let n = match (&mut self.reader).take(MAX_LINE_BYTES as u64 + 1).read_line(&mut self.buf) {
                Ok(n) => n,
                Err(e) => return Some(Err(DataError::invalid(here(), e.to_string()))),
            };
            if n == 0 {
                return None;
            }
            if n > MAX_LINE_BYTES {
                return Some(Err(DataError::invalid(here(), format!("line longer than {MAX_LINE_BYTES} bytes"))));
            }
            let text = self.buf.trim();
            if text.is_empty() {
                continue;
            }
            let value: serde_json::Value = match serde_json::from_str(text) {
                Ok(v) => v,
                Err(e) => return Some(Err(DataError::invalid(here(), format!("not valid JSON: {e}")))),
            };
            return Some(EditPair::from_json(&value).map_err(|e| DataError::invalid(here(), e)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::stats::DatasetStats;
    use crate::scene::RoomType;

    #[test]
    fn write_read_round_trip_and_determinism() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        let opts = GenerateOptions { room_type: RoomType::Bedroom, scenes: 6, seed: 31, pairs_per_scene: Some(8) };
        let mut calls = Vec::new();
        let sum = generate(opts, &a, &mut |d, t| calls.push((d, t))).unwrap();
        assert_eq!(calls.first(), Some(&(0, 6)));
        assert_eq!(calls.last(), Some(&(6, 6)));
        assert_eq!(calls.len(), 7);
        assert_eq!(sum.scenes, 6);
        assert!(sum.pairs > 30 && sum.pairs <= 48, "{}", sum.pairs);
        assert_eq!(sum.pairs_by_kind.values().sum::<usize>(), sum.pairs);

        // Scene files load as ordinary scenes.
        let scenes: Vec<_> = (0..6).map(|i| crate::scene::load(&a.join(format!("{}.room.json", scene_stem(i)))).unwrap()).collect();
        assert_eq!(scenes.iter().map(|s| s.objects.len()).sum::<usize>(), sum.objects);

        // Pairs read back equal to the ones generated in memory, in order.
        let db = FurnitureDb::embedded().unwrap();
        let expected: Vec<EditPair> =
            (0..6).flat_map(|i| edit_pairs(&scenes[i], &scene_stem(i), 8, db, &mut pair_rng(31, i))).collect();
        let read: Vec<EditPair> = read_pairs(&a.join(PAIRS_FILE)).unwrap().map(Result::unwrap).collect();
        assert_eq!(read.len(), sum.pairs);
        assert_eq!(read, expected);
        assert!(read.iter().all(|p| p.source_scene.starts_with("scene-0000")));
        assert_eq!(read_pairs(&a).unwrap().count(), sum.pairs);

        let m = read_manifest(&a).unwrap();
        assert_eq!((m.scenes, m.pairs, m.options), (6, sum.pairs, opts));

        // Same options, same bytes.
        generate(opts, &b, &mut |_, _| {}).unwrap();
        for name in ["pairs.jsonl", "scene-00003.room.json"] {
            assert_eq!(std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap(), "{name}");
        }

        // Stats from the folder.
        let st = DatasetStats::from_dir(&a).unwrap();
        assert_eq!(st.rooms, 6);
        assert_eq!(st.objects, sum.objects);
        assert_eq!(st.pairs_by_kind.as_ref(), Some(&sum.pairs_by_kind));
        assert!(st.render_text().contains("edit pairs"));

        // Regenerating into a dataset folder replaces it; a foreign folder is refused.
        let small = GenerateOptions { scenes: 2, ..opts };
        generate(small, &a, &mut |_, _| {}).unwrap();
        assert_eq!(DatasetStats::from_dir(&a).unwrap().rooms, 2);
        let foreign = dir.path().join("c");
        std::fs::create_dir_all(&foreign).unwrap();
        std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
        assert!(generate(small, &foreign, &mut |_, _| {}).is_err());
        assert!(foreign.join("notes.txt").exists());
        assert!(generate(GenerateOptions { scenes: 0, ..opts }, &dir.path().join("d"), &mut |_, _| {}).is_err());
    }

    #[test]
    fn reader_reports_bad_lines_with_their_number() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pairs.jsonl");
        std::fs::write(&p, "\n{\"id\": 1}\nnot json\n").unwrap();
        let items: Vec<_> = read_pairs(&p).unwrap().collect();
        assert_eq!(items.len(), 2);
        let e0 = items[0].as_ref().unwrap_err().to_string();
        assert!(e0.contains(":2:") || e0.contains(":2"), "{e0}");
        assert!(items[1].as_ref().unwrap_err().to_string().contains("not valid JSON"));
        assert!(read_pairs(&dir.path().join("missing.jsonl")).is_err());
    }
}
