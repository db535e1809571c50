//! The robot's LiDARs: one 32-beam on top and two 16-beam at the front
//! corners, as on the paper's tracked platform.

/// A spinning multi-beam LiDAR mounted on the robot.
#[derive(Clone, Debug)]
pub struct Lidar {
    /// Mount position in the body frame (x forward, y left, z up), metres.
    pub mount_in_body_m: [f32; 3],
    /// Mount yaw, pitch (positive tilts the top forward) and roll, radians.
    pub mount_ypr_rad: [f32; 3],
    /// Beam elevations in the sensor frame, radians.
    pub elevations_rad: Vec<f32>,
    /// Range noise (1 sigma), metres.
    pub range_noise_m: f32,
    pub max_range_m: f32,
}

fn beams(lo_deg: f32, hi_deg: f32, n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| (lo_deg + (hi_deg - lo_deg) * i as f32 / (n - 1) as f32).to_radians())
        .collect()
}

/// The paper's rig: a 32-beam (VLP-32C-like, -25..+15 deg) on a mast and
/// two 16-beam (VLP-16-like, +-15 deg) on the front corners, tilted down
/// and outward to see the ground close to the tracks.
pub fn robot_rig() -> Vec<Lidar> {
    let corner = |side: f32| Lidar {
        mount_in_body_m: [0.45, 0.35 * side, 0.55],
        mount_ypr_rad: [(40.0f32 * side).to_radians(), 20.0f32.to_radians(), 0.0],
        elevations_rad: beams(-15.0, 15.0, 16),
        range_noise_m: 0.03,
        max_range_m: 40.0,
    };
    vec![
        Lidar {
            mount_in_body_m: [0.0, 0.0, 1.05],
            mount_ypr_rad: [0.0, 0.0, 0.0],
            elevations_rad: beams(-25.0, 15.0, 32),
            range_noise_m: 0.02,
            max_range_m: 40.0,
        },
        corner(1.0),
        corner(-1.0),
    ]
}

/// Row-major 3x3 rotation `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub type Rot = [[f32; 3]; 3];

pub fn rotation(yaw: f32, pitch: f32, roll: f32) -> Rot {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sr, cr) = roll.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

pub fn apply(r: &Rot, v: [f32; 3]) -> [f32; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

pub fn compose(a: &Rot, b: &Rot) -> Rot {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Unit direction of a beam at `elevation` and `azimuth` in the sensor frame.
pub fn beam_in_sensor(elevation: f32, azimuth: f32) -> [f32; 3] {
    let (se, ce) = elevation.sin_cos();
    let (sa, ca) = azimuth.sin_cos();
    [ce * ca, ce * sa, se]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // matrix indices read clearer
    fn rotation_is_orthonormal_and_yaw_turns_x_to_y() {
        let r = rotation(std::f32::consts::FRAC_PI_2, 0.0, 0.0);
        let v = apply(&r, [1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-6 && (v[1] - 1.0).abs() < 1e-6);
        let r = rotation(0.3, -0.2, 0.1);
        let rt = [
            [r[0][0], r[1][0], r[2][0]],
            [r[0][1], r[1][1], r[2][1]],
            [r[0][2], r[1][2], r[2][2]],
        ];
        let id = compose(&r, &rt);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((id[i][j] - e).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn rig_has_64_beams() {
        let n: usize = robot_rig().iter().map(|l| l.elevations_rad.len()).sum();
        assert_eq!(n, 64);
    }
}
