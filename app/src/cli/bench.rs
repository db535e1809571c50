//! `travlab bench ...`: speed figures on this machine, against the goals.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Subcommand;
use travlab_core::io::{self, kitti, ply};
use travlab_core::sceneset::read_labelled;
use travlab_core::synth::{RobotLimits, synth_scene};
use travlab_core::{Role, Scene};

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Scene I/O and synthesis: synth, PLY write / read (fast path and
    /// ply-rs), SemanticKITTI read, on one synthetic scene.
    Io {
        /// Points in the scene (the paper's scenes hold about 4 million).
        #[arg(long, default_value_t = 4_000_000)]
        points: usize,
        /// Timed runs of each step; the median is reported.
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        /// Folder for the scratch files (default: the system's temp folder).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
    /// The network: one training step (forward, backward, Adam) on a patch
    /// of a synthetic scene, and inference throughput.
    Step {
        /// Points per patch (the paper's backbone uses 45,056).
        #[arg(long, default_value_t = 45_056)]
        points: usize,
        /// Timed runs, after one untimed warm-up run (as
        /// app/bench/pytorch_step.py does).
        #[arg(long, default_value_t = 5)]
        repeat: usize,
    },
    /// Whole-scene inference (grid sub-sampling, neighbourhoods, network,
    /// projection back to every point) of a synthetic scene: time and peak memory.
    Infer {
        #[arg(long, default_value_t = 4_000_000)]
        points: usize,
        /// A trained model folder (default: freshly initialised weights of
        /// the default architecture, which cost the same).
        #[arg(long)]
        model: Option<PathBuf>,
        /// A scene file to infer instead of a synthetic one.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Runs, one after another: each time and their median (this
        /// machine's speed moves from minute to minute).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
    },
    /// The app's brush: selecting the points under one brush event (depth
    /// aware), from three views and three radii, at random spots of the scene.
    Brush {
        #[arg(long, default_value_t = 4_000_000)]
        points: usize,
        /// Brush events per view and radius.
        #[arg(long, default_value_t = 200)]
        events: usize,
        /// A scene file instead of a synthetic one.
        #[arg(long)]
        scene: Option<PathBuf>,
    },
    /// Logging a training run to Rerun: the same run with and without
    /// `--rrd`, and the overhead.
    Log {
        #[arg(long, default_value = "sample_scenes")]
        scenes: PathBuf,
        #[arg(long, default_value = "sample_scenes/train.toml")]
        config: PathBuf,
        #[arg(long, default_value_t = 10)]
        epochs: usize,
    },
    /// Neighbour search: the 16 nearest neighbours of every point of a
    /// synthetic scene (tree build and query).
    Knn {
        #[arg(long, default_value_t = 4_000_000)]
        points: usize,
        #[arg(long, default_value_t = 3)]
        repeat: usize,
    },
}

pub fn run(what: BenchCommand) -> Result<()> {
    match what {
        BenchCommand::Io {
            points,
            repeat,
            dir,
        } => io_bench(points, repeat.max(1), dir),
        BenchCommand::Brush {
            points,
            events,
            scene,
        } => super::bench_brush::run(points, events.max(1), scene),
        BenchCommand::Knn { points, repeat } => knn_bench(points, repeat.max(1)),
        BenchCommand::Log {
            scenes,
            config,
            epochs,
        } => super::bench_log::run(&scenes, &config, epochs.max(1)),
        BenchCommand::Step { points, repeat } => step_bench(points, repeat.max(1)),
        BenchCommand::Infer {
            points,
            model,
            scene,
            repeat,
        } => infer_bench(points, model, scene, repeat.max(1)),
    }
}

/// Peak resident memory of this process since the last reset, in bytes.
fn peak_rss() -> Option<u64> {
    let status = fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Resets the peak so it counts only what follows (Linux: clear_refs 5).
fn reset_peak_rss() -> bool {
    fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn infer_bench(
    points: usize,
    model: Option<PathBuf>,
    scene: Option<PathBuf>,
    repeat: usize,
) -> Result<()> {
    use rand::SeedableRng;
    use travlab_core::infer::predict;
    use travlab_core::train::init::seeded_init;
    use travlab_core::train::{Model, TrainConfig};

    let threads = rayon::current_num_threads();
    let model = match &model {
        Some(dir) => Model::load(dir)?,
        None => {
            let m = Model::new(TrainConfig::default())?;
            seeded_init(&m.varmap, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1))?;
            m
        }
    };
    let scene = match &scene {
        Some(path) => io::read_scene(path)?.scene,
        None => synth_scene(3, points, Role::Eval, &RobotLimits::default()),
    };
    println!(
        "travlab bench infer: {} points, {} objective, patches of {}, grid {} m, {threads} threads",
        scene.len(),
        model.config.objective.name(),
        model.config.patch_points,
        model.config.grid_m
    );
    let measured_peak = reset_peak_rss();
    let base = peak_rss().unwrap_or(0);
    let mut times = Vec::with_capacity(repeat);
    let mut pred = None;
    for _ in 0..repeat {
        let start = Instant::now();
        pred = Some(predict(
            &model,
            &scene.positions_m,
            scene.intensity.as_deref(),
        )?);
        times.push(start.elapsed().as_secs_f64());
    }
    let pred = pred.context("at least one run")?;
    println!(
        "sub-sampled points            {:>10}  ({} patches)",
        pred.subsampled, pred.patches
    );
    let each: Vec<String> = times.iter().map(|t| format!("{t:.2}")).collect();
    times.sort_by(f64::total_cmp);
    let secs = times[times.len() / 2];
    println!(
        "whole-scene inference         {secs:>10.2} s   {:.0} points/s (median of {}: {} s)   goal: 4M points at the model's spacing under 3 s",
        scene.len() as f64 / secs,
        times.len(),
        each.join(", ")
    );
    match (measured_peak, peak_rss()) {
        (true, Some(peak)) => println!(
            "peak memory                   {:>10.2} GB (the scene itself included: {:.2} GB before)   goal: under 6 GB",
            peak as f64 / 1e9,
            base as f64 / 1e9
        ),
        _ => println!("peak memory                   not measurable here (needs Linux /proc)"),
    }
    Ok(())
}

/// The 16 neighbours of every point of a synthetic scene (Morton-ordered,
/// as synth writes it), and of the same points in random order.
fn knn_bench(points: usize, repeat: usize) -> Result<()> {
    use rand::SeedableRng;
    use rand::seq::SliceRandom;
    use travlab_core::spatial::{K, knn, tree};
    let threads = rayon::current_num_threads();
    println!(
        "travlab bench knn: {points} points, k = {K}, median of {repeat} runs, {threads} threads"
    );
    let scene = synth_scene(1, points, Role::Eval, &RobotLimits::default());
    let mut shuffled = scene.positions_m.clone();
    shuffled.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
    println!(
        "{:<34} {:>9} {:>9} {:>9}  goal",
        "points", "build s", "query s", "total s"
    );
    for (name, pts) in [
        ("scene order (Morton, as written)", &scene.positions_m),
        ("random order", &shuffled),
    ] {
        let build = time(repeat, || Ok(tree(pts)))?;
        let t = tree(pts);
        let query = time(repeat, || Ok(knn(&t, pts, K)))?;
        let total = build + query;
        let goal = if name.starts_with("scene") {
            let per_4m = total.as_secs_f64() * 4.0e6 / points as f64;
            format!(
                "< 5 s per 4M points ({per_4m:.2} s per 4M){}",
                if per_4m < 5.0 { " (met)" } else { " (MISSED)" }
            )
        } else {
            String::new()
        };
        println!(
            "{name:<34} {:>9.3} {:>9.3} {:>9.3}  {goal}",
            build.as_secs_f64(),
            query.as_secs_f64(),
            total.as_secs_f64()
        );
    }
    Ok(())
}

/// `Trainer::step` as `travlab train` runs it (the default objective and
/// configuration, patches of `points`), on a synthetic scene set; then the
/// network's forward pass alone, through candle and fused as `travlab
/// infer` runs it.
/// Fresh patches whose statistics are the reference, and the draws held
/// against it.
const CALIBRATION_REFERENCE: usize = 32;
const CALIBRATION_DRAWS: [usize; 5] = [1, 2, 4, 8, 16];

fn step_bench(points: usize, repeat: usize) -> Result<()> {
    use rand::SeedableRng;
    use travlab_core::model::{Neighbourhoods, Norm};
    use travlab_core::spatial::{Pyramid, SceneRows, patch, patch_neighbours, shuffled, tree};
    use travlab_core::train::{SceneData, TrainConfig, TrainData, Trainer};

    let threads = rayon::current_num_threads();
    let config = TrainConfig {
        patch_points: points,
        // One query scene a step (below).
        steps_per_epoch: 0,
        // Every timed step trains the whole network.
        warmup_epochs: 0,
        ..TrainConfig::default()
    };
    println!(
        "travlab bench step: Trainer::step ({} objective) on patches of {points} points, median of {repeat} steps after a warm-up step, {threads} threads",
        config.objective.name()
    );
    let limits = RobotLimits::default();
    let scene_points = points.max(50_000) * 2;
    let query = synth_scene(2, scene_points, Role::Query, &limits);
    let support = synth_scene(2, scene_points, Role::Support, &limits);
    // One query scene per step, so no timed step ends an epoch (whose norm
    // calibration and membership count are timed apart, below).
    let data = TrainData {
        query: (0..repeat + 2)
            .map(|_| SceneData::subsampled(&query, config.grid_m))
            .collect(),
        support: vec![SceneData::subsampled(&support, config.grid_m)],
    };
    let mut trainer = Trainer::new(config.clone(), data)?;
    let step = time_warm(repeat, || Ok(trainer.step()?))?;
    let start = Instant::now();
    let last = trainer.step()?;
    let epoch_end = start.elapsed();
    anyhow::ensure!(last.epoch_end, "the last step of the bench ends its epoch");
    // The running statistics the epoch's last steps averaged, and those of
    // k fresh patches, each against a reference of 32 fresh patches: how
    // few patches give the statistics a calibration gives.
    let of_steps = trainer.running_statistics()?;
    let start = Instant::now();
    trainer.calibrate_norms_on(CALIBRATION_REFERENCE, 11)?;
    let reference_secs = start.elapsed().as_secs_f64();
    let reference = trainer.running_statistics()?;
    let mut draws = Vec::new();
    for (i, k) in CALIBRATION_DRAWS.into_iter().enumerate() {
        trainer.calibrate_norms_on(k, 12 + i as u64)?;
        draws.push((k, trainer.running_statistics()?));
    }
    let relative = |a: &[f32], b: &[f32]| {
        let (d, n) = a.iter().zip(b).fold((0.0f64, 0.0f64), |(d, n), (&x, &y)| {
            (d + ((x - y) as f64).powi(2), n + (y as f64).powi(2))
        });
        (d / n.max(1e-30)).sqrt()
    };

    // The forward pass alone on one patch of the query scene.
    let t = tree(&query.positions_m);
    let seed = query.positions_m[query.len() / 2];
    let members = patch(&t, seed, points);
    let pts: Vec<[f32; 3]> = members
        .iter()
        .map(|&i| {
            let p = query.positions_m[i as usize];
            [p[0] - seed[0], p[1] - seed[1], p[2] - seed[2]]
        })
        .collect();
    let backbone = &config.backbone;
    let start = Instant::now();
    let pyramid = Pyramid::new(
        &pts,
        &backbone.ratios,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
    );
    let pyramid_secs = start.elapsed().as_secs_f64();
    // As training builds it: the first layer's lists from the scene's rows.
    let rows = SceneRows::new(&t, &query.positions_m);
    let start = Instant::now();
    let first = patch_neighbours(&rows, &members, &pts);
    let order = shuffled(pts.len(), &mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
    let from_rows = Pyramid::with_input_neighbours(&pts, &backbone.ratios, order, &first);
    let rows_secs = start.elapsed().as_secs_f64();
    anyhow::ensure!(from_rows.order == pyramid.order, "the same shuffle");
    let nh = Neighbourhoods::new(&pyramid, &trainer.model.device)?;
    let model = &trainer.model;
    let bank = model
        .bank()
        .context("the default objective has a proxy bank")?;
    let infer = time_warm(repeat, || {
        let emb = model.backbone.forward_t(&nh.xyz[0], &nh, Norm::Running)?;
        let sim = bank.similarity(&bank.logits(&emb)?)?;
        Ok((
            model.regression.forward(&emb)?.to_vec1::<f32>()?,
            sim.to_vec2::<f32>()?,
        ))
    })?;
    // What `travlab infer` runs: the same network without autograd.
    let (fused, fused_bank) = model.fused()?;
    let fused_bank = fused_bank.context("the default objective has a proxy bank")?;
    let features = nh.xyz[0].flatten_all()?.to_vec1::<f32>()?;
    let fused_infer = time_warm(repeat, || {
        let (emb, t) = fused.forward(&features, &pyramid)?;
        Ok((fused_bank.margin_and_nearest(&emb)?, t))
    })?;
    println!(
        "neighbourhoods (pyramid)      {pyramid_secs:>8.3} s   searched; {rows_secs:.3} s from the scene's rows, as training and inference build it"
    );
    println!(
        "training step                 {:>8.3} s   goal: faster than PyTorch on this CPU (app/bench/pytorch_step.py)",
        step.as_secs_f64()
    );
    let step_s = step.as_secs_f64();
    println!(
        "step that ends an epoch       {:>8.3} s   {:.2} steps, goal: under 2 (membership, the bank's health, re-initialisation)",
        epoch_end.as_secs_f64(),
        epoch_end.as_secs_f64() / step_s
    );
    let per_patch = reference_secs / CALIBRATION_REFERENCE as f64;
    println!(
        "norm calibration              {:>8.3} s   a fresh patch (a query and a support patch as one batch), as a fine-tune's end calibrates; relative RMS of the running statistics from {CALIBRATION_REFERENCE} patches':",
        per_patch
    );
    println!(
        "  the last {} steps' mean     {:>8.4}",
        config.norm_calibration_steps.min(trainer.steps_per_epoch()),
        relative(&of_steps, &reference)
    );
    for (k, d) in &draws {
        println!(
            "  {k:>2} fresh patches          {:>8.4}   {:.3} s",
            relative(d, &reference),
            *k as f64 * per_patch
        );
    }
    println!(
        "inference (candle forward)    {:>8.3} s   {:.0} points/s",
        infer.as_secs_f64(),
        points as f64 / infer.as_secs_f64()
    );
    println!(
        "inference (fused, as infer)   {:>8.3} s   {:.0} points/s",
        fused_infer.as_secs_f64(),
        points as f64 / fused_infer.as_secs_f64()
    );
    Ok(())
}

fn median(mut runs: Vec<Duration>) -> Duration {
    runs.sort();
    runs[runs.len() / 2]
}

/// [`time`] after one untimed run: the first run faults in the memory the
/// allocator then reuses, which no later step pays again.
fn time_warm<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<Duration> {
    std::hint::black_box(f()?);
    time(repeat, f)
}

fn time<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<Duration> {
    let mut runs = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        let start = Instant::now();
        std::hint::black_box(f()?);
        runs.push(start.elapsed());
    }
    Ok(median(runs))
}

struct Row {
    what: &'static str,
    secs: f64,
    goal: Option<String>,
    ok: Option<bool>,
}

fn io_bench(points: usize, repeat: usize, dir: Option<PathBuf>) -> Result<()> {
    let dir = dir.unwrap_or_else(|| {
        std::env::temp_dir().join(format!("travlab-bench-{}", std::process::id()))
    });
    fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let result = io_bench_in(&dir, points, repeat);
    let _ = fs::remove_file(dir.join("bench.ply"));
    for name in ["bench.bin", "bench.pcd", "bench.las", "bench.laz"] {
        let _ = fs::remove_file(dir.join(name));
    }
    let _ = fs::remove_dir(&dir);
    result
}

/// PCD (binary) and LAS/LAZ written and read as a user's files are; each
/// round trip checked.
/// Also their file sizes, a line each.
fn pcd_and_las_rows(dir: &Path, scene: &Scene, repeat: usize) -> Result<(Vec<Row>, Vec<String>)> {
    let (mut rows, mut sizes) = (Vec::new(), Vec::new());
    // LAZ is single-threaded and slow: fewer repeats.
    for (ext, what, repeat) in [
        ("pcd", "PCD", repeat),
        ("las", "LAS", repeat.min(3)),
        ("laz", "LAZ", repeat.min(3)),
    ] {
        let path = dir.join(format!("bench.{ext}"));
        let write = time(repeat, || Ok(io::write_scene(&path, scene)?))?;
        // As a user's files are read: LAS's classes become labels.
        let read = time(repeat, || Ok(read_labelled(&path)?))?;
        let back = read_labelled(&path)?.scene;
        anyhow::ensure!(
            back.len() == scene.len() && back.labels == scene.labels,
            "{what} round trip changed the scene"
        );
        let bytes = fs::metadata(&path)?.len() as f64;
        sizes.push(format!(
            "{what} file: {:.1} MB ({:.1} B/point)",
            bytes / 1e6,
            bytes / scene.len().max(1) as f64
        ));
        rows.push(Row {
            what: match ext {
                "pcd" => "PCD write (binary, atomic)",
                "las" => "LAS write (1.4, atomic)",
                _ => "LAZ write (1.4, atomic)",
            },
            secs: write.as_secs_f64(),
            goal: None,
            ok: None,
        });
        rows.push(Row {
            what: match ext {
                "pcd" => "PCD read (binary)",
                "las" => "LAS read",
                _ => "LAZ read",
            },
            secs: read.as_secs_f64(),
            goal: None,
            ok: None,
        });
    }
    Ok((rows, sizes))
}

fn io_bench_in(dir: &Path, points: usize, repeat: usize) -> Result<()> {
    let threads = rayon::current_num_threads();
    println!("travlab bench io: {points} points, median of {repeat} runs, {threads} threads");
    let mut rows = Vec::new();

    let start = Instant::now();
    let mut scene = synth_scene(1, points, Role::Eval, &RobotLimits::default());
    let synth_secs = start.elapsed().as_secs_f64();
    let per_4m = synth_secs * 4.0e6 / points as f64;
    rows.push(Row {
        what: "synth one scene",
        secs: synth_secs,
        goal: Some(format!("< 30 s per 4M points ({per_4m:.1} s per 4M)")),
        ok: Some(per_4m < 30.0),
    });
    // The layout of the goal: x, y, z, intensity float; label uchar (17 B/point).
    scene.traversability = None;
    scene.class_ids = None;

    let ply_path = dir.join("bench.ply");
    let write = time(repeat, || Ok(io::write_scene(&ply_path, &scene)?))?;
    let size = fs::metadata(&ply_path)?.len();
    let mpts = |d: Duration| points as f64 / d.as_secs_f64() / 1e6;
    rows.push(Row {
        what: "PLY write (binary, atomic)",
        secs: write.as_secs_f64(),
        goal: Some(">= 40 M points/s".into()),
        ok: Some(mpts(write) >= 40.0),
    });
    let encode = time(repeat, || {
        let mut out = Vec::new();
        ply::write_ply(&scene, &[], &mut out)?;
        Ok(out)
    })?;
    rows.push(Row {
        what: "  stream to memory (1 thread)",
        secs: encode.as_secs_f64(),
        goal: None,
        ok: None,
    });
    let plain = time(repeat, || {
        let mut w = std::io::BufWriter::new(fs::File::create(dir.join("plain.ply"))?);
        ply::write_ply(&scene, &[], &mut w)?;
        Ok(w.into_inner().map_err(|e| e.into_error())?)
    })?;
    rows.push(Row {
        what: "  stream to file (1 thread)",
        secs: plain.as_secs_f64(),
        goal: None,
        ok: None,
    });
    let _ = fs::remove_file(dir.join("plain.ply"));
    let read_fast = time(repeat, || {
        let bytes = io::read_file(&ply_path)?;
        Ok(ply::read_ply(&bytes)?)
    })?;
    rows.push(Row {
        what: "PLY read (fast path)",
        secs: read_fast.as_secs_f64(),
        goal: Some(">= 40 M points/s".into()),
        ok: Some(mpts(read_fast) >= 40.0),
    });
    let raw = time(repeat, || Ok(io::read_file(&ply_path)?))?;
    rows.push(Row {
        what: "  of which reading the file",
        secs: raw.as_secs_f64(),
        goal: None,
        ok: None,
    });
    let bytes = fs::read(&ply_path)?;
    let decode = time(repeat, || Ok(ply::read_ply(&bytes)?))?;
    rows.push(Row {
        what: "  of which decoding",
        secs: decode.as_secs_f64(),
        goal: None,
        ok: None,
    });
    let read_plyrs = time(repeat.min(3), || {
        let bytes = fs::read(&ply_path)?;
        Ok(ply::read_ply_generic(&bytes)?)
    })?;
    rows.push(Row {
        what: "PLY read (ply-rs parser)",
        secs: read_plyrs.as_secs_f64(),
        goal: None,
        ok: None,
    });
    let check: Scene = ply::read_ply(&fs::read(&ply_path)?)?.0;
    anyhow::ensure!(check == scene, "PLY round trip changed the scene");

    let bin_path = dir.join("bench.bin");
    io::write_atomic(&bin_path, |w| kitti::write_scan(&scene, w))?;
    let read_kitti = time(repeat, || {
        let bytes = io::read_file(&bin_path)?;
        Ok(kitti::read_scan(&bytes)?)
    })?;
    rows.push(Row {
        what: "SemanticKITTI .bin read",
        secs: read_kitti.as_secs_f64(),
        goal: None,
        ok: None,
    });
    let (more, sizes) = pcd_and_las_rows(dir, &scene, repeat)?;
    rows.extend(more);

    println!(
        "PLY file: {:.1} MB ({:.1} B/point)",
        size as f64 / 1e6,
        size as f64 / points as f64
    );
    for line in sizes {
        println!("{line}");
    }
    println!("{:<30} {:>9} {:>14}  goal", "step", "seconds", "M points/s");
    for r in rows {
        let verdict = match r.ok {
            Some(true) => " (met)",
            Some(false) => " (MISSED)",
            None => "",
        };
        println!(
            "{:<30} {:>9.3} {:>14.1}  {}{}",
            r.what,
            r.secs,
            points as f64 / r.secs / 1e6,
            r.goal.unwrap_or_default(),
            verdict
        );
    }
    Ok(())
}
