//! Synthetic off-road scene sets: a tracked robot on a mountain trail.
//!
//! Each scene is its own world ([`world`]): hilly terrain with a trail,
//! ditches, rough patches and steep banks; rocks of all sizes, trees whose
//! canopies may hang over the trail, bushes, tall grass and fallen logs.
//! The robot ([`robot`]) drives the trail; three LiDARs ([`lidar`]) scan
//! from poses along its path and the scans are accumulated, so density,
//! occlusion and range noise are those of a real accumulated scan
//! ([`raycast`]). Labels follow the scene's role:
//!
//! - query: points under the robot's footprint are positive, with
//!   traversability `a` from the vertical acceleration it felt; the rest is
//!   unlabeled;
//! - support: evident regions brushed positive / negative ([`truth`]);
//! - eval: every point's ground truth from the robot's limits (slope,
//!   clearance, height), `a` where the robot drove.
//!
//! The `class` property keeps each point's [`Material`].
//!
//! Two [`Regime`]s: `broad`, where support strokes fall on every material,
//! and `hard`, the paper's few-shot setting, where each support scene
//! brushes the robot's track, one other kind of evident ground
//! ([`hard_ground`]) and two kinds of unmistakable obstacle
//! ([`hard_obstacles`]), other kinds in other scenes, so that what support
//! shows grows with the support scenes; tall grass stands only in the
//! support world that brushes it, while query and eval worlds hold every
//! material.

pub mod lidar;
pub mod noise;
pub mod raycast;
pub mod robot;
pub mod shapes;
pub mod truth;
pub mod world;

use std::fs;
use std::path::{Path, PathBuf};

use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::io::{self, IoError};
use crate::morton::morton_order;
use crate::scene::Role;
use crate::scene::{Label, Scene};
use crate::sceneset::SceneSetFile;
pub use robot::RobotLimits;
pub use shapes::Material;

use lidar::{apply, beam_in_sensor, compose, robot_rig, rotation};
use noise::unit;
use robot::Drive;
use world::World;

/// The name of a synthetic scene's class id.
pub fn class_name(id: u16) -> Option<&'static str> {
    Material::ALL
        .iter()
        .find(|m| **m as u16 == id)
        .map(|m| m.name())
}

/// Bumped whenever the same configuration would generate other scenes, so
/// that a folder of scenes made by an older generator is not taken for
/// this one's (`travlab experiment` keeps it beside its scenes).
pub const GENERATOR_REVISION: u32 = 2;

/// Spacing of the scan poses along the robot's path.
const SCAN_SPACING_M: f32 = 0.5;

/// How much of the world the support scenes show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// Strokes on evident regions of every material.
    #[default]
    Broad,
    /// Strokes only on the robot's track and one ground kind (positive,
    /// [`hard_ground`]) and on two obstacle kinds (negative,
    /// [`hard_obstacles`]) a scene; tall grass only in the worlds that
    /// brush it. One support scene shows off-track terrain, trunks and
    /// rocks; tall grass and bushes take two, small rocks and logs three;
    /// canopies and steep ground none.
    Hard,
}

impl Regime {
    pub const ALL: [Regime; 2] = [Regime::Broad, Regime::Hard];

    pub fn name(self) -> &'static str {
        match self {
            Regime::Broad => "broad",
            Regime::Hard => "hard",
        }
    }

    pub fn from_name(name: &str) -> Option<Regime> {
        Regime::ALL.into_iter().find(|r| r.name() == name)
    }
}

/// The obstacle kinds the hard regime's support scene `index` brushes:
/// trunks and rocks in the first, rocks and bushes in the second, and so
/// on, so that one support scene covers two kinds, two cover three and
/// four cover four.
pub fn hard_obstacles(index: usize) -> [Material; 2] {
    const KINDS: [Material; 4] = [
        Material::Trunk,
        Material::Rock,
        Material::Bush,
        Material::Log,
    ];
    [KINDS[index % 4], KINDS[(index + 1) % 4]]
}

/// The evident ground the hard regime's support scene `index` brushes
/// positive beside the robot's track: off-track terrain in the first, tall
/// grass in the second, small rocks in the third, and round again. Support
/// that grows only in negatives teaches a model that more looks negative:
/// with the track alone positive, four scenes' bushes made tall grass
/// (a third of the eval) worse than one scene's trunks and rocks did.
pub fn hard_ground(index: usize) -> Material {
    const KINDS: [Material; 3] = [Material::Terrain, Material::Grass, Material::Pebble];
    KINDS[index % 3]
}

/// What `travlab synth` makes.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthConfig {
    pub seed: u64,
    /// Points per scene.
    pub points: usize,
    pub query: usize,
    pub support: usize,
    pub eval: usize,
    pub robot: RobotLimits,
    pub regime: Regime,
    /// Points per eval scene, where they differ from `points`.
    pub eval_points: Option<usize>,
}

impl Default for SynthConfig {
    fn default() -> SynthConfig {
        SynthConfig {
            seed: 0,
            points: 4_000_000,
            query: 8,
            support: 2,
            eval: 2,
            robot: RobotLimits::default(),
            regime: Regime::Broad,
            eval_points: None,
        }
    }
}

/// The seed of scene `index` of `role`: growing `--query` keeps the first scenes.
pub fn scene_seed(seed: u64, role: Role, index: usize) -> u64 {
    let r = role as u64 + 1;
    (unit(seed ^ r.wrapping_mul(0x9e37_79b9)) as f64 * 4.0e9) as u64
        ^ (index as u64).wrapping_mul(0x2545_f491_4f6c_dd1d)
        ^ seed.rotate_left(17)
        ^ r << 56
}

struct Hit {
    pos: [f32; 3],
    material: Material,
    intensity: f32,
}

/// Gaussian draw (Box-Muller) from two keyed uniforms.
fn gauss(key: u64) -> f32 {
    let u1 = unit(key ^ 0xa1).max(1e-7);
    let u2 = unit(key ^ 0xb2);
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

/// Accumulated scans along the drive: `azimuths` rays per beam per pose.
fn scan(world: &World, drive: &Drive, poses: &[usize], azimuths: usize, seed: u64) -> Vec<Hit> {
    let rig = robot_rig();
    let beams: Vec<(usize, f32)> = rig
        .iter()
        .enumerate()
        .flat_map(|(s, l)| l.elevations_rad.iter().map(move |&e| (s, e)))
        .collect();
    let per_pose = beams.len() * azimuths;
    let mounts: Vec<_> = rig
        .iter()
        .map(|l| rotation(l.mount_ypr_rad[0], l.mount_ypr_rad[1], l.mount_ypr_rad[2]))
        .collect();
    (0..poses.len() * per_pose)
        .into_par_iter()
        .filter_map(|r| {
            let pose = &drive.samples[poses[r / per_pose]];
            let (beam, az) = ((r % per_pose) / azimuths, r % azimuths);
            let (s, elevation) = beams[beam];
            let lidar = &rig[s];
            let key = seed ^ (r as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            // Each scan starts at its own azimuth, as a spinning sensor does.
            let start = unit(seed ^ (r / per_pose * 3 + s) as u64);
            let azimuth = (az as f32 + start) / azimuths as f32 * std::f32::consts::TAU;
            let body = rotation(pose.yaw_rad, pose.pitch_rad, pose.roll_rad);
            let m = lidar.mount_in_body_m;
            let off = apply(&body, m);
            let o = [pose.xy[0] + off[0], pose.xy[1] + off[1], pose.z_m + off[2]];
            let d = apply(
                &compose(&body, &mounts[s]),
                beam_in_sensor(elevation, azimuth),
            );
            let hit = raycast::cast(world, o, d, lidar.max_range_m, key)?;
            if hit.t_m < 0.4 {
                return None;
            }
            let range = hit.t_m + lidar.range_noise_m * gauss(key);
            let pos = [
                o[0] + range * d[0],
                o[1] + range * d[1],
                o[2] + range * d[2],
            ];
            let cos = -(d[0] * hit.normal[0] + d[1] * hit.normal[1] + d[2] * hit.normal[2]);
            let intensity = hit.material.reflectivity() * (0.35 + 0.65 * cos.abs())
                / (1.0 + hit.t_m / 60.0)
                + 0.03 * gauss(key ^ 0x77);
            Some(Hit {
                pos,
                material: hit.material,
                intensity: intensity.clamp(0.0, 1.0),
            })
        })
        .collect()
}

/// Generates one scene of `points` points (exactly, unless the world cannot
/// return that many hits) labelled for `role`, in the broad regime.
pub fn synth_scene(seed: u64, points: usize, role: Role, limits: &RobotLimits) -> Scene {
    synth_scene_in(seed, points, role, limits, Regime::Broad, 0)
}

/// [`synth_scene`] in `regime`; `index` is the scene's place among its
/// role's (the hard regime's support scenes brush by it).
pub fn synth_scene_in(
    seed: u64,
    points: usize,
    role: Role,
    limits: &RobotLimits,
    regime: Regime,
    index: usize,
) -> Scene {
    synth_scene_at(seed, points, role, limits, regime, index, None)
}

/// Scan `k` of `n` consecutive scans along the drive through the world of
/// `seed`: the poses of the `k`-th of `n` equal stretches of the drive,
/// with an eval scene's ground truth. `points` per scan.
pub fn sequence_scan(seed: u64, points: usize, limits: &RobotLimits, k: usize, n: usize) -> Scene {
    synth_scene_at(
        seed,
        points,
        Role::Eval,
        limits,
        Regime::Broad,
        0,
        Some((k, n)),
    )
}

/// [`synth_scene_in`], from every pose of the drive or (`stretch`, `(k,
/// n)`) from the `k`-th of `n` stretches of it.
fn synth_scene_at(
    seed: u64,
    points: usize,
    role: Role,
    limits: &RobotLimits,
    regime: Regime,
    index: usize,
    stretch: Option<(usize, usize)>,
) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut world = World::generate(&mut rng);
    let hard_support = regime == Regime::Hard && role == Role::Support;
    if hard_support && hard_ground(index) != Material::Grass {
        world.clear_grass();
    }
    let drive = Drive::along_trail(&world, limits, rng.random());
    let step = ((SCAN_SPACING_M / Drive::STEP_M) as usize).max(1);
    let mut poses: Vec<usize> = (0..drive.samples.len()).step_by(step).collect();
    if let Some((k, n)) = stretch {
        let n = n.max(1);
        let (from, to) = (poses.len() * k / n, poses.len() * (k + 1) / n);
        poses = poses[from..to.max(from + 1).min(poses.len())].to_vec();
    }
    // Each scan of a sequence starts at its own azimuths.
    let scan_seed = match stretch {
        Some((k, _)) => seed ^ (k as u64 + 1).wrapping_mul(0x2545_f491_4f6c_dd1d),
        None => seed,
    };
    // About half the rays come back; cast more if they fall short.
    let mut azimuths = (points as f64 / (poses.len() as f64 * 64.0 * 0.5))
        .ceil()
        .max(2.0) as usize;
    let mut hits = scan(&world, &drive, &poses, azimuths, scan_seed);
    for _ in 0..6 {
        if hits.len() >= points || hits.is_empty() {
            break;
        }
        azimuths = (azimuths as f64 * points as f64 / hits.len() as f64 * 1.05).ceil() as usize;
        hits = scan(&world, &drive, &poses, azimuths, scan_seed);
    }
    let mut keep: Vec<usize> = if hits.len() > points {
        sample(&mut rng, hits.len(), points).into_vec()
    } else {
        (0..hits.len()).collect()
    };
    keep.sort_unstable();
    let positions: Vec<[f32; 3]> = keep.iter().map(|&i| hits[i].pos).collect();
    let order = morton_order(&positions, 0.1);
    let hits: Vec<&Hit> = order.iter().map(|&k| &hits[keep[k]]).collect();

    let half_width = limits.width_m / 2.0;
    let (truth, under_robot): (Vec<Label>, Vec<f32>) = hits
        .par_iter()
        .map(|h| {
            let p = h.pos;
            let ground_like = matches!(
                h.material,
                Material::Terrain | Material::Trail | Material::Grass | Material::Pebble
            );
            let driven = ground_like && p[2] - world.height.sample(p[0], p[1]) < 0.9;
            let a = driven
                .then(|| drive.nearest(p[0], p[1], half_width))
                .flatten()
                .map_or(f32::NAN, |(k, _)| drive.samples[k].traversability);
            // Where the robot drove is traversable, by definition.
            let label = if a.is_nan() {
                truth::ground_truth(&world, limits, h.material, p)
            } else {
                Label::Positive
            };
            (label, a)
        })
        .unzip();

    let mut scene = Scene::from_positions(hits.iter().map(|h| h.pos).collect());
    scene.intensity = Some(hits.iter().map(|h| h.intensity).collect());
    scene.class_ids = Some(hits.iter().map(|h| h.material as u16).collect());
    match role {
        Role::Query => {
            scene.labels = under_robot
                .iter()
                .map(|a| {
                    if a.is_nan() {
                        Label::Unlabeled
                    } else {
                        Label::Positive
                    }
                })
                .collect();
            scene.traversability = Some(under_robot);
        }
        Role::Support if hard_support => {
            let (ground, kinds) = (hard_ground(index), hard_obstacles(index));
            let brushable: Vec<bool> = hits
                .iter()
                .zip(&truth)
                .zip(&under_robot)
                .map(|((h, l), a)| match l {
                    Label::Positive => !a.is_nan() || h.material == ground,
                    _ => kinds.contains(&h.material),
                })
                .collect();
            scene.labels =
                truth::brush_support_where(&scene.positions_m, &truth, &brushable, &mut rng);
        }
        Role::Support => {
            scene.labels = truth::brush_support(&scene.positions_m, &truth, &mut rng);
        }
        Role::Eval => {
            scene.labels = truth;
            scene.traversability = Some(under_robot);
        }
    }
    scene
}

/// Writes a scene set to `out`: `scenes.toml` and `query/`, `support/`,
/// `eval/`. `progress` hears of each scene as it is written.
pub fn write_set(
    out: &Path,
    config: &SynthConfig,
    mut progress: impl FnMut(Role, usize, &Path),
) -> Result<SceneSetFile, IoError> {
    fs::create_dir_all(out).map_err(|e| IoError::io(out, e))?;
    let mut set = SceneSetFile::default();
    for (role, count) in [
        (Role::Query, config.query),
        (Role::Support, config.support),
        (Role::Eval, config.eval),
    ] {
        if count == 0 {
            continue;
        }
        let dir = out.join(role.name());
        fs::create_dir_all(&dir).map_err(|e| IoError::io(&dir, e))?;
        for i in 0..count {
            let points = match role {
                Role::Eval => config.eval_points.unwrap_or(config.points),
                _ => config.points,
            };
            let scene = synth_scene_in(
                scene_seed(config.seed, role, i),
                points,
                role,
                &config.robot,
                config.regime,
                i,
            );
            let path = dir.join(format!("{}_{i:03}.ply", role.name()));
            io::write_scene(&path, &scene)?;
            progress(role, i, &path);
        }
        let pattern = vec![format!("{}/*.ply", role.name())];
        match role {
            Role::Query => set.query = pattern,
            Role::Support => set.support = pattern,
            Role::Eval => set.eval = pattern,
        }
    }
    set.write(out)?;
    Ok(set)
}

/// Writes `n` consecutive scans along one drive into `out` as
/// `scan_000.ply` ...: a sequence for the app and for `travlab simulate`,
/// each with an eval scene's ground truth (labels, traversability, class).
/// `progress` hears of each scan as it is written.
pub fn write_sequence(
    out: &Path,
    seed: u64,
    points: usize,
    n: usize,
    limits: &RobotLimits,
    mut progress: impl FnMut(usize, &Path),
) -> Result<Vec<PathBuf>, IoError> {
    fs::create_dir_all(out).map_err(|e| IoError::io(out, e))?;
    let mut paths = Vec::new();
    for k in 0..n {
        let scene = sequence_scan(seed, points, limits, k, n);
        let path = out.join(format!("scan_{k:03}.ply"));
        io::write_scene(&path, &scene)?;
        progress(k, &path);
        paths.push(path);
    }
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sequence_walks_the_drive_in_overlapping_scans() {
        let limits = RobotLimits::default();
        let scans: Vec<Scene> = (0..3)
            .map(|k| sequence_scan(5, 8000, &limits, k, 3))
            .collect();
        let centre = |s: &Scene| {
            let n = s.len() as f32;
            let sum = s
                .positions_m
                .iter()
                .fold([0.0f32; 2], |a, p| [a[0] + p[0], a[1] + p[1]]);
            [sum[0] / n, sum[1] / n]
        };
        let c: Vec<[f32; 2]> = scans.iter().map(centre).collect();
        let dist =
            |a: [f32; 2], b: [f32; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        // Consecutive scans move along the drive, each a step from the last.
        assert!(dist(c[0], c[2]) > dist(c[0], c[1]), "{c:?}");
        assert!(dist(c[0], c[1]) > 1.0, "{c:?}");
        for s in &scans {
            assert_eq!(s.len(), 8000);
            let [u, p, n] = s.label_counts();
            assert!(
                u == 0 && p > 0 && n > 0,
                "ground truth: {p} positive, {n} negative"
            );
        }
        assert!(
            sequence_scan(5, 8000, &limits, 1, 3) == scans[1],
            "deterministic"
        );
    }

    #[test]
    fn scenes_are_deterministic_and_exact_in_size() {
        let limits = RobotLimits::default();
        let a = synth_scene(7, 20_000, Role::Eval, &limits);
        let b = synth_scene(7, 20_000, Role::Eval, &limits);
        assert!(a == b, "same seed, different scenes");
        assert_eq!(a.len(), 20_000);
        assert!(a.check_lengths().is_ok());
        let c = synth_scene(8, 20_000, Role::Eval, &limits);
        assert_ne!(a.positions_m, c.positions_m);
    }

    #[test]
    fn roles_label_as_documented() {
        let limits = RobotLimits::default();
        let q = synth_scene(3, 30_000, Role::Query, &limits);
        let [u, p, n] = q.label_counts();
        assert_eq!(n, 0, "query scenes have no negatives");
        assert!(p > 100 && u > p, "query: {p} positive, {u} unlabeled");
        let t = q.traversability.as_ref().unwrap();
        for (l, a) in q.labels.iter().zip(t) {
            assert_eq!(*l == Label::Positive, !a.is_nan());
        }
        let e = synth_scene(3, 30_000, Role::Eval, &limits);
        let [u, p, n] = e.label_counts();
        assert_eq!(u, 0);
        assert!(p > 3000 && n > 3000, "eval: {p} positive, {n} negative");
        let s = synth_scene(3, 30_000, Role::Support, &limits);
        let [u, p, n] = s.label_counts();
        assert!(
            p > 500 && n > 500 && u > 0,
            "support: {p} positive, {n} negative, {u} unlabeled"
        );
        // Support labels agree with the ground truth where they are set.
        let truth = synth_scene(3, 30_000, Role::Eval, &limits).labels;
        for (l, t) in s.labels.iter().zip(&truth) {
            assert!(*l == Label::Unlabeled || l == t);
        }
    }

    #[test]
    fn the_hard_regime_brushes_only_the_track_its_ground_and_its_obstacles() {
        let limits = RobotLimits::default();
        let mut seen = Vec::new();
        let mut seen_ground = Vec::new();
        for index in 0..3 {
            let s = synth_scene_in(
                21 + index as u64,
                40_000,
                Role::Support,
                &limits,
                Regime::Hard,
                index,
            );
            let ids = s.class_ids.as_ref().unwrap();
            let ground = hard_ground(index);
            assert_eq!(
                ids.contains(&(Material::Grass as u16)),
                ground == Material::Grass,
                "tall grass stands only where it is brushed"
            );
            let kinds = hard_obstacles(index);
            // The scene's drive, drawn again as the generator draws it.
            let mut rng = ChaCha8Rng::seed_from_u64(21 + index as u64);
            let world = World::generate(&mut rng);
            let drive = Drive::along_trail(&world, &limits, rng.random());
            let half_width = limits.width_m / 2.0;
            let [_, p, n] = s.label_counts();
            assert!(
                p > 200 && n > 100,
                "scene {index}: {p} positive, {n} negative"
            );
            for ((l, &id), p) in s.labels.iter().zip(ids).zip(&s.positions_m) {
                let off_track = drive.nearest(p[0], p[1], half_width).is_none();
                match l {
                    // The track (trail, or the terrain, grass and small
                    // rocks under the tracks) or the scene's ground.
                    Label::Positive if off_track => {
                        assert_eq!(id, ground as u16, "an off-track positive on {id}");
                        seen_ground.push(id);
                    }
                    Label::Positive => assert!(
                        [Material::Trail, Material::Terrain, Material::Pebble, ground]
                            .iter()
                            .any(|m| *m as u16 == id),
                        "a track positive on {id}"
                    ),
                    Label::Negative => {
                        assert!(kinds.iter().any(|m| *m as u16 == id), "a negative on {id}");
                        seen.push(id);
                    }
                    Label::Unlabeled => {}
                }
            }
        }
        // Three scenes cover the four obstacle kinds; canopy never.
        for m in [
            Material::Trunk,
            Material::Rock,
            Material::Bush,
            Material::Log,
        ] {
            assert!(seen.contains(&(m as u16)), "no {} stroke", m.name());
        }
        assert!(!seen.contains(&(Material::Canopy as u16)));
        // Three scenes brush the three kinds of ground off the track.
        for m in [Material::Terrain, Material::Grass, Material::Pebble] {
            assert!(seen_ground.contains(&(m as u16)), "no {} stroke", m.name());
        }
        // The eval worlds hold what no support scene shows.
        let e = synth_scene_in(23, 40_000, Role::Eval, &limits, Regime::Hard, 0);
        let ids = e.class_ids.unwrap();
        assert!(
            ids.contains(&(Material::Grass as u16)) && ids.contains(&(Material::Canopy as u16))
        );
        // The broad regime's scenes are those of synth_scene.
        assert!(
            synth_scene_in(5, 5_000, Role::Support, &limits, Regime::Broad, 1)
                == synth_scene(5, 5_000, Role::Support, &limits)
        );
        assert_eq!(Regime::from_name("hard"), Some(Regime::Hard));
    }

    #[test]
    fn every_material_shows_up() {
        let s = synth_scene(11, 60_000, Role::Eval, &RobotLimits::default());
        let ids = s.class_ids.unwrap();
        for m in Material::ALL {
            assert!(ids.contains(&(m as u16)), "no {} points", m.name());
        }
    }
}
