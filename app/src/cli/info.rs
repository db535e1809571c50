//! `travlab info PATH`: a scene or a scene set, as text or JSON.

use std::path::Path;

use anyhow::Result;
use serde::Serialize;
use travlab_core::describe::{SceneInfo, describe_scene};
use travlab_core::{ClassMap, Role, SceneSet};

#[derive(Serialize)]
struct RoleInfo {
    scenes: usize,
    points: usize,
    unlabeled: usize,
    positive: usize,
    negative: usize,
    files: Vec<SceneInfo>,
}

#[derive(Serialize)]
struct SetInfo {
    path: String,
    /// `None`: each file's format's own map (SemanticKITTI's, ASPRS for LAS).
    class_map: Option<ClassMap>,
    query: RoleInfo,
    support: RoleInfo,
    eval: RoleInfo,
    support_ratio: Option<f64>,
}

pub fn run(path: &Path, json: bool) -> Result<()> {
    let is_set = path.is_dir() || path.extension().is_some_and(|e| e == "toml");
    if is_set {
        let set = SceneSet::open(path)?;
        let role_info = |role: Role| -> Result<RoleInfo> {
            let mut files = Vec::new();
            for p in set.scenes(role) {
                files.push(describe_scene(&set.load(p, role)?));
            }
            Ok(RoleInfo {
                scenes: files.len(),
                points: files.iter().map(|f| f.points).sum(),
                unlabeled: files.iter().map(|f| f.labels.unlabeled).sum(),
                positive: files.iter().map(|f| f.labels.positive).sum(),
                negative: files.iter().map(|f| f.labels.negative).sum(),
                files,
            })
        };
        let (query, support, eval) = (
            role_info(Role::Query)?,
            role_info(Role::Support)?,
            role_info(Role::Eval)?,
        );
        let info = SetInfo {
            path: set.path.display().to_string(),
            class_map: set.class_map.clone(),
            support_ratio: (query.scenes > 0).then(|| support.scenes as f64 / query.scenes as f64),
            query,
            support,
            eval,
        };
        if json {
            println!("{}", serde_json::to_string_pretty(&info)?);
        } else {
            print_set(&info);
        }
    } else {
        let info = describe_scene(&travlab_core::sceneset::read_labelled(path)?);
        if json {
            println!("{}", serde_json::to_string_pretty(&info)?);
        } else {
            print_scene(&info);
        }
    }
    Ok(())
}

fn print_set(info: &SetInfo) {
    println!("scene set {}", info.path);
    if let Some(r) = info.support_ratio {
        println!("  support ratio {r:.3}");
    }
    for (name, role) in [
        ("query", &info.query),
        ("support", &info.support),
        ("eval", &info.eval),
    ] {
        println!(
            "  {name:<8} {:>3} scenes {:>11} points   unlabeled {:>10}  positive {:>10}  negative {:>10}",
            role.scenes, role.points, role.unlabeled, role.positive, role.negative
        );
        for f in &role.files {
            println!(
                "    {:<40} {:>10} points   u {:>9}  p {:>9}  n {:>9}",
                f.path, f.points, f.labels.unlabeled, f.labels.positive, f.labels.negative
            );
        }
    }
}

fn print_scene(info: &SceneInfo) {
    println!("{}", info.path);
    println!("  format          {}", info.format);
    println!("  points          {}", info.points);
    if info.dropped_nan > 0 {
        println!(
            "  dropped         {} points with a NaN coordinate (an organised cloud's holes)",
            info.dropped_nan
        );
    }
    println!(
        "  origin          {} {} {}",
        info.origin_m[0], info.origin_m[1], info.origin_m[2]
    );
    let (lo, hi) = (info.bounds_min_m, info.bounds_max_m);
    println!(
        "  bounds (m)      x {:.3} .. {:.3}   y {:.3} .. {:.3}   z {:.3} .. {:.3}",
        lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
    );
    let props: Vec<String> = info
        .properties
        .iter()
        .map(|(n, t)| format!("{n} ({t})"))
        .collect();
    println!("  properties      {}", props.join(", "));
    println!(
        "  labels          unlabeled {}  positive {}  negative {}   (from {})",
        info.labels.unlabeled, info.labels.positive, info.labels.negative, info.labels_from
    );
    if let Some(t) = &info.traversability {
        println!(
            "  traversability  known {}  min {:.3}  mean {:.3}  max {:.3}",
            t.known, t.min, t.mean, t.max
        );
    }
    if !info.classes.is_empty() {
        println!("  classes");
        for c in &info.classes {
            println!(
                "    {:>5} {:<22} {:>10}",
                c.id,
                c.name.unwrap_or("?"),
                c.count
            );
        }
    }
}
