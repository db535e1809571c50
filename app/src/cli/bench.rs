//! `travlab bench ...`: speed figures on this machine, against the goals.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Subcommand;
use travlab_core::io::{self, kitti, ply};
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
        BenchCommand::Knn { points, repeat } => knn_bench(points, repeat.max(1)),
    }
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

fn median(mut runs: Vec<Duration>) -> Duration {
    runs.sort();
    runs[runs.len() / 2]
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
    let _ = fs::remove_file(dir.join("bench.bin"));
    let _ = fs::remove_dir(&dir);
    result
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

    println!(
        "PLY file: {:.1} MB ({:.1} B/point)",
        size as f64 / 1e6,
        size as f64 / points as f64
    );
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
