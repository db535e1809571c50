//! `travlab bench brush`: selecting the points under one brush event.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use eframe::egui::{Pos2, Rect, Vec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use travlab_core::synth::{RobotLimits, synth_scene};
use travlab_core::{Role, Scene};

use crate::gui::view::camera::Camera;
use crate::gui::view::select::{Filter, ScreenIndex, ScreenRegion};

/// The goal for one brush event on a 4M-point scene.
const GOAL_MS: f64 = 10.0;

pub fn run(points: usize, events: usize, scene: Option<PathBuf>) -> Result<()> {
    let scene: Scene = match &scene {
        Some(path) => {
            travlab_core::sceneset::read_labelled(path)
                .with_context(|| "reading the scene")?
                .scene
        }
        None => {
            eprintln!("synthesising a {points}-point scene...");
            synth_scene(3, points, Role::Eval, &RobotLimits::default())
        }
    };
    let bounds = scene.bounds_m().context("the scene is empty")?;
    println!("{} points", scene.len());
    // The viewport of a 1280 x 800 window with the side panels.
    let rect = Rect::from_min_size(Pos2::new(260.0, 30.0), Vec2::new(755.0, 740.0));
    let whole = Camera::framing_in(bounds, rect);
    let mut close = whole;
    close.zoom(0.25);
    let views = [
        ("whole scene, oblique", whole),
        ("whole scene, top", whole.top()),
        ("close up (1/4 distance)", close),
    ];
    let mut worst = 0.0f64;
    let mut worst_build = 0.0f64;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let filter = Filter::default();
    for (name, camera) in views {
        let projector = camera.projector(rect);
        // Built once per view, while the view holds still; best of 3.
        let mut build_ms = f64::INFINITY;
        let mut index = None;
        for _ in 0..3 {
            let t = Instant::now();
            index = Some(ScreenIndex::new(&scene.positions_m, &projector, &filter));
            build_ms = build_ms.min(t.elapsed().as_secs_f64() * 1e3);
        }
        let index = index.context("no index")?;
        worst_build = worst_build.max(build_ms);
        println!(
            "{name}: {} points on screen, screen index built in {build_ms:.0} ms (once per view)",
            index.len()
        );
        println!(
            "  {:>7} {:>9} {:>9} {:>9} {:>13}",
            "radius", "median", "p95", "max", "points/event"
        );
        for radius in [10.0, 24.0, 80.0] {
            let mut times = Vec::with_capacity(events);
            let mut taken = 0usize;
            let mut done = 0;
            while done < events {
                // Brush where the scene is on screen, as an annotator does.
                let p = scene.positions_m[rng.random_range(0..scene.len())];
                let Some((center, _)) = projector.project(p) else {
                    continue;
                };
                if !rect.contains(center) {
                    continue;
                }
                let region = ScreenRegion::Circle { center, radius };
                let t = Instant::now();
                let hits = index.select_unsorted(&region, filter.visible_only);
                times.push(t.elapsed().as_secs_f64() * 1e3);
                taken += hits.len();
                done += 1;
            }
            times.sort_by(f64::total_cmp);
            let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
            worst = worst.max(at(0.95));
            println!(
                "  {radius:>4} px {:>6.2} ms {:>6.2} ms {:>6.2} ms {:>13}",
                at(0.5),
                at(0.95),
                times[times.len() - 1],
                taken / events
            );
        }
    }
    let verdict = if worst < GOAL_MS { "met" } else { "missed" };
    println!(
        "brush event (visible points only): worst p95 {worst:.3} ms; goal under {GOAL_MS} ms on 4M points: {verdict}"
    );
    println!(
        "screen index after the view moves ({} threads): up to {worst_build:.0} ms, built while the view holds still",
        rayon::current_num_threads()
    );
    Ok(())
}
