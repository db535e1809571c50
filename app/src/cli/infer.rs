//! `travlab infer`: predicts every point of each scene and writes it with
//! its own properties plus the `pred_*` columns, as PCD for a PCD scene and
//! as PLY for the rest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use travlab_core::infer::{Prediction, predict};
use travlab_core::io::pcd::write_pcd;
use travlab_core::io::ply::{Column, ColumnData, write_ply_file};
use travlab_core::io::{Kind, write_atomic, write_atomic_file};
use travlab_core::sceneset::read_labelled;
use travlab_core::train::Model;

use crate::recording::{
    self, BankView, LabelsAre, Layout, Occupancy, SceneViews, SinkArgs, Timing,
};

/// `pred_label` as PLY stores it: 1 positive, 2 negative.
fn pred_labels(pred: &Prediction) -> Vec<u8> {
    pred.positive
        .iter()
        .map(|&p| if p { 1 } else { 2 })
        .collect()
}

/// A single output file named by `--out`: a `.ply` or a `.pcd`.
fn names_file(path: &Path) -> bool {
    Kind::of(path).is_some_and(Kind::holds_predictions)
}

/// Where scene `input` goes: `out` itself when it names one `.ply` or
/// `.pcd` for one scene, else `out/NAME` in the input's format where that
/// holds the `pred_*` fields (PCD), else PLY.
fn output_path(out: &Path, input: &Path, single: bool) -> Result<PathBuf> {
    if names_file(out) {
        if !single {
            bail!(
                "{}: several scenes need an output folder, not one file",
                out.display()
            );
        }
        return Ok(out.to_path_buf());
    }
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let ext = match Kind::of(input) {
        Some(Kind::Pcd) => "pcd",
        _ => "ply",
    };
    Ok(out.join(format!("{stem}.{ext}")))
}

/// Why a prediction is not in its input's format, if it is not.
fn format_note(input: &Path, target: &Path) -> Option<&'static str> {
    let (from, to) = (Kind::of(input)?, Kind::of(target)?);
    (from != to).then_some(match from {
        Kind::Las | Kind::Laz => " (LAS has no room for pred_* fields: written as PLY)",
        Kind::Kitti => " (a SemanticKITTI scan has no room for pred_* fields: written as PLY)",
        _ => "",
    })
}

/// A name for each scene in the recording: its file stem, made unique.
fn scene_names(scenes: &[PathBuf]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for p in scenes {
        let stem = recording::scene_name(p);
        let mut name = stem.clone();
        let mut n = 2;
        while names.contains(&name) {
            name = format!("{stem}_{n}");
            n += 1;
        }
        names.push(name);
    }
    names
}

pub fn run(model_dir: &Path, out: &Path, scenes: &[PathBuf], sinks: &SinkArgs) -> Result<()> {
    if scenes.is_empty() {
        bail!("name at least one scene to predict");
    }
    let model = Model::load(model_dir)?;
    let single = scenes.len() == 1;
    let mut targets = Vec::new();
    for input in scenes {
        let target = output_path(out, input, single)?;
        let same = match (target.canonicalize(), input.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same {
            bail!(
                "{}: the output would overwrite its input scene; choose another --out",
                target.display()
            );
        }
        if targets.contains(&target) {
            bail!(
                "{}: two scenes would be written to the same file",
                target.display()
            );
        }
        targets.push(target);
    }
    if !names_file(out) {
        std::fs::create_dir_all(out)
            .with_context(|| format!("{}: cannot create", out.display()))?;
    }
    let names = scene_names(scenes);
    let rec = if sinks.any() {
        let roots: Vec<String> = names.iter().map(|n| recording::scene_root(n)).collect();
        let bp = recording::blueprint(&roots, Layout::Inference, LabelsAre::Labels);
        let opened = recording::open(sinks, &format!("infer {}", model_dir.display()), bp);
        // Inference is what was asked for with the recording: no half a run.
        if let Some(e) = opened.failed.into_iter().next() {
            return Err(e);
        }
        opened.stream
    } else {
        None
    };
    let per_class = model.bank().map(|b| b.config.per_class);
    let bank = if rec.is_some() {
        BankView::of(&model)?
    } else {
        None
    };
    let mut occupancy = bank.as_ref().map(|b| Occupancy::new(b.proxies()));
    for (i, (input, target)) in scenes.iter().zip(&targets).enumerate() {
        let started = Instant::now();
        let file = read_labelled(input)?;
        let pred = predict(
            &model,
            &file.scene.positions_m,
            file.scene.intensity.as_deref(),
        )
        .map_err(|e| anyhow::anyhow!("{}: inference failed: {e}", input.display()))?;
        let labels = pred_labels(&pred);
        let columns = [
            ("pred_label", ColumnData::U8(&labels)),
            ("pred_traversability", ColumnData::F32(&pred.traversability)),
            ("pred_masked_traversability", ColumnData::F32(&pred.masked)),
            ("pred_margin", ColumnData::F32(&pred.margin)),
            ("pred_proxy", ColumnData::I32(&pred.proxy)),
        ]
        .map(|(name, data)| Column { name, data });
        if Kind::of(target) == Some(Kind::Pcd) {
            write_atomic(target, |w| write_pcd(&file.scene, &columns, &[], w))?;
        } else {
            write_atomic_file(target, |f| write_ply_file(&file.scene, &columns, f))?;
        }
        if let Some(rec) = &rec {
            rec.set_time_sequence("scene", i as i64);
            if i > 0 {
                // One scene at a time: the last one's views go.
                rec.log(
                    recording::scene_root(&names[i - 1]),
                    &rerun::Clear::recursive(),
                )?;
            }
            let mut views =
                SceneViews::new(&names[i], file.scene.positions_m.clone(), Timing::Timed);
            views.log_contexts(rec)?;
            if file
                .scene
                .labels
                .iter()
                .any(|&l| l != travlab_core::Label::Unlabeled)
            {
                views.log_labels(rec, &file.scene.labels, LabelsAre::Labels)?;
            }
            views.log_prediction(rec, &pred, per_class)?;
            if let (Some(o), Some(b)) = (&mut occupancy, &bank) {
                o.add(&pred);
                let h = recording::log_bank(rec, b, o, Timing::Timed)?;
                recording::log_health(rec, &h, None)?;
            }
        }
        let positive = pred.positive.iter().filter(|&&p| p).count();
        let r = pred.resampling;
        if let Some(how) = r.how() {
            println!(
                "{}: denser than the model's point spacing ({:.3} m): {how} (spacing {:.3} m)",
                input.display(),
                model.config.point_spacing_m,
                r.spacing_m
            );
        }
        println!(
            "{} -> {}{}: {} points ({} after grid sub-sampling, {} patches), {:.1} % traversable, {:.1} s",
            input.display(),
            target.display(),
            format_note(input, target).unwrap_or(""),
            pred.len(),
            pred.subsampled,
            pred.patches,
            100.0 * positive as f64 / pred.len().max(1) as f64,
            started.elapsed().as_secs_f64()
        );
    }
    if let Some(rec) = rec {
        rec.flush_blocking()
            .map_err(|e| anyhow::anyhow!("rerun: the recording could not be sent in full: {e}"))?;
    }
    Ok(())
}
