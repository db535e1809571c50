//! The viewport's camera: an orbit around a target point, z up (LiDAR
//! frames are z up), with the matrices the renderer and the brush share.

use eframe::egui::{Pos2, Rect, Vec2};

/// A 4x4 matrix, column-major as OpenGL takes it: `m[col][row]`.
pub type Mat4 = [[f32; 4]; 4];

/// Orbit camera. Angles in radians, distances in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub target: [f32; 3],
    /// Rotation about z, from +x towards +y.
    pub yaw: f32,
    /// Elevation above the xy plane; +pi/2 looks straight down.
    pub pitch: f32,
    pub distance_m: f32,
    pub fov_y: f32,
}

impl Default for Camera {
    fn default() -> Camera {
        Camera {
            target: [0.0; 3],
            yaw: -std::f32::consts::FRAC_PI_2,
            pitch: 0.8,
            distance_m: 50.0,
            fov_y: 50f32.to_radians(),
        }
    }
}

/// Looking straight down is singular for `look_at` with z up; stop short.
const MAX_PITCH: f32 = std::f32::consts::FRAC_PI_2 - 1e-3;

impl Camera {
    /// A camera that shows all of `bounds` from the default angle.
    pub fn framing(bounds: ([f32; 3], [f32; 3])) -> Camera {
        let (lo, hi) = bounds;
        let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let radius = 0.5
            * ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
        let mut camera = Camera {
            target: center,
            ..Camera::default()
        };
        camera.distance_m = (radius.max(1.0) / (0.5 * camera.fov_y).sin()) * 1.05;
        camera
    }

    /// [`Camera::framing`], then as close as `rect` still shows every corner.
    pub fn framing_in(bounds: ([f32; 3], [f32; 3]), rect: Rect) -> Camera {
        let mut camera = Camera::framing(bounds);
        let inner = rect.shrink(rect.width().min(rect.height()) * 0.04);
        let fits = |c: &Camera| {
            let p = c.projector(rect);
            (0..8).all(|i| {
                let corner = [0, 1, 2].map(|a| {
                    if i >> a & 1 == 1 {
                        bounds.1[a]
                    } else {
                        bounds.0[a]
                    }
                });
                p.project(corner).is_some_and(|(s, _)| inner.contains(s))
            })
        };
        for _ in 0..40 {
            let mut closer = camera;
            closer.zoom(0.95);
            if !fits(&closer) {
                break;
            }
            camera = closer;
        }
        camera
    }

    /// Looking straight down at the same target and distance.
    pub fn top(self) -> Camera {
        Camera {
            yaw: -std::f32::consts::FRAC_PI_2,
            pitch: MAX_PITCH,
            ..self
        }
    }

    /// Looking horizontally along +y.
    pub fn side(self) -> Camera {
        Camera {
            yaw: -std::f32::consts::FRAC_PI_2,
            pitch: 0.0,
            ..self
        }
    }

    pub fn eye(&self) -> [f32; 3] {
        let (cp, sp) = (self.pitch.cos(), self.pitch.sin());
        let (cy, sy) = (self.yaw.cos(), self.yaw.sin());
        [
            self.target[0] + self.distance_m * cp * cy,
            self.target[1] + self.distance_m * cp * sy,
            self.target[2] + self.distance_m * sp,
        ]
    }

    /// Unit vectors of the view: forward (eye to target), right, up.
    pub fn basis(&self) -> ([f32; 3], [f32; 3], [f32; 3]) {
        let eye = self.eye();
        let forward = normalize(sub(self.target, eye));
        let right = normalize(cross(forward, [0.0, 0.0, 1.0]));
        let up = cross(right, forward);
        (forward, right, up)
    }

    /// Drag by `delta` pixels rotates: a full viewport width is a half turn.
    pub fn orbit(&mut self, delta: Vec2, viewport_width: f32) {
        let per_px = std::f32::consts::PI / viewport_width.max(1.0);
        self.yaw -= delta.x * per_px;
        self.pitch = (self.pitch + delta.y * per_px).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target so the scene follows the pointer by `delta` pixels.
    pub fn pan(&mut self, delta: Vec2, viewport_height: f32) {
        let (_, right, up) = self.basis();
        let m_per_px = self.metres_per_pixel(viewport_height);
        for a in 0..3 {
            self.target[a] += (-delta.x * right[a] + delta.y * up[a]) * m_per_px;
        }
    }

    /// Multiplies the distance to the target by `factor`.
    pub fn zoom(&mut self, factor: f32) {
        self.distance_m = (self.distance_m * factor).clamp(0.05, 1.0e5);
    }

    /// Moves eye and target together, in view axes (forward, right, up), metres.
    pub fn fly(&mut self, forward_m: f32, right_m: f32, up_m: f32) {
        let (f, r, _) = self.basis();
        for a in 0..3 {
            self.target[a] += forward_m * f[a] + right_m * r[a];
        }
        self.target[2] += up_m;
    }

    /// Size of one pixel at the target's distance.
    pub fn metres_per_pixel(&self, viewport_height: f32) -> f32 {
        2.0 * self.distance_m * (0.5 * self.fov_y).tan() / viewport_height.max(1.0)
    }

    fn clip_planes(&self) -> (f32, f32) {
        let near = (self.distance_m * 1e-3).max(0.01);
        (near, self.distance_m * 100.0 + 1000.0)
    }

    pub fn view(&self) -> Mat4 {
        let eye = self.eye();
        let (f, r, u) = self.basis();
        [
            [r[0], u[0], -f[0], 0.0],
            [r[1], u[1], -f[1], 0.0],
            [r[2], u[2], -f[2], 0.0],
            [-dot(r, eye), -dot(u, eye), dot(f, eye), 1.0],
        ]
    }

    pub fn projection(&self, aspect: f32) -> Mat4 {
        let (near, far) = self.clip_planes();
        let t = 1.0 / (0.5 * self.fov_y).tan();
        [
            [t / aspect.max(1e-6), 0.0, 0.0, 0.0],
            [0.0, t, 0.0, 0.0],
            [0.0, 0.0, (far + near) / (near - far), -1.0],
            [0.0, 0.0, 2.0 * far * near / (near - far), 0.0],
        ]
    }

    /// Clip space from the scene's local frame, for a viewport of `aspect`.
    pub fn clip_from_local(&self, aspect: f32) -> Mat4 {
        mul(&self.projection(aspect), &self.view())
    }

    /// The projection of local points onto `rect` (screen points).
    pub fn projector(&self, rect: Rect) -> Projector {
        Projector {
            clip_from_local: self.clip_from_local(rect.width() / rect.height().max(1.0)),
            rect,
            near: self.clip_planes().0,
        }
    }
}

/// Local points to screen positions and view depth; one per viewport frame.
#[derive(Clone, Copy, Debug)]
pub struct Projector {
    pub clip_from_local: Mat4,
    pub rect: Rect,
    pub near: f32,
}

impl Projector {
    /// Screen position and depth (distance along the view axis) of `p`, or
    /// `None` behind the near plane.
    #[inline]
    pub fn project(&self, p: [f32; 3]) -> Option<(Pos2, f32)> {
        let m = &self.clip_from_local;
        let x = m[0][0] * p[0] + m[1][0] * p[1] + m[2][0] * p[2] + m[3][0];
        let y = m[0][1] * p[0] + m[1][1] * p[1] + m[2][1] * p[2] + m[3][1];
        let w = m[0][3] * p[0] + m[1][3] * p[1] + m[2][3] * p[2] + m[3][3];
        if w < self.near {
            return None;
        }
        let sx = self.rect.left() + (0.5 + 0.5 * x / w) * self.rect.width();
        let sy = self.rect.top() + (0.5 - 0.5 * y / w) * self.rect.height();
        Some((Pos2::new(sx, sy), w))
    }

    /// Pixels per metre at view depth `w`.
    #[inline]
    pub fn pixels_per_metre(&self, w: f32) -> f32 {
        0.5 * self.clip_from_local_scale_y() * self.rect.height() / w.max(1e-6)
    }

    fn clip_from_local_scale_y(&self) -> f32 {
        // |second row of the rotation part| is the projection's y scale.
        let m = &self.clip_from_local;
        (m[0][1] * m[0][1] + m[1][1] * m[1][1] + m[2][1] * m[2][1]).sqrt()
    }
}

pub fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut out = [[0.0; 4]; 4];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    out
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f32; 3]) -> [f32; 3] {
    let n = dot(a, a).sqrt().max(1e-12);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Bounds of all but the outermost 0.5 % of points on each axis: a few
/// stray returns far away should not shrink the scene to a dot.
pub fn framing_bounds(positions: &[[f32; 3]]) -> Option<([f32; 3], [f32; 3])> {
    if positions.is_empty() {
        return None;
    }
    let step = (positions.len() / 100_000).max(1);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for a in 0..3 {
        let mut v: Vec<f32> = positions.iter().step_by(step).map(|p| p[a]).collect();
        let n = v.len();
        let (l, h) = (n / 200, (n - 1) - n / 200);
        lo[a] = *v.select_nth_unstable_by(l, f32::total_cmp).1;
        hi[a] = *v.select_nth_unstable_by(h, f32::total_cmp).1;
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> Rect {
        Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(800.0, 600.0))
    }

    #[test]
    fn the_target_projects_to_the_centre() {
        let camera = Camera {
            target: [3.0, -2.0, 1.0],
            ..Camera::default()
        };
        let (pos, depth) = camera.projector(rect()).project(camera.target).unwrap();
        assert!((pos - rect().center()).length() < 1e-3, "{pos:?}");
        assert!((depth - camera.distance_m).abs() < 1e-3, "depth {depth}");
    }

    #[test]
    fn top_view_maps_x_right_and_y_up() {
        let camera = Camera {
            distance_m: 10.0,
            ..Camera::default()
        }
        .top();
        let p = camera.projector(rect());
        let (centre, _) = p.project([0.0, 0.0, 0.0]).unwrap();
        let (east, _) = p.project([1.0, 0.0, 0.0]).unwrap();
        let (north, _) = p.project([0.0, 1.0, 0.0]).unwrap();
        assert!(east.x > centre.x + 1.0 && (east.y - centre.y).abs() < 0.1);
        assert!(north.y < centre.y - 1.0 && (north.x - centre.x).abs() < 0.1);
        // One metre at 10 m with a 50 degree field of view over 600 px.
        let expected = 600.0 / (2.0 * 10.0 * (25f32).to_radians().tan());
        assert!(
            (east.x - centre.x - expected).abs() < 0.5,
            "{}",
            east.x - centre.x
        );
        assert!((p.pixels_per_metre(10.0) - expected).abs() < 0.5);
    }

    #[test]
    fn behind_the_camera_is_not_projected() {
        let camera = Camera::default();
        let eye = camera.eye();
        let away = [0, 1, 2].map(|a| eye[a] + (eye[a] - camera.target[a]));
        assert!(camera.projector(rect()).project(away).is_none());
    }

    #[test]
    fn pan_moves_the_scene_with_the_pointer() {
        let mut camera = Camera::default();
        let p0 = camera.projector(rect()).project([0.0; 3]).unwrap().0;
        camera.pan(Vec2::new(40.0, -25.0), rect().height());
        let p1 = camera.projector(rect()).project([0.0; 3]).unwrap().0;
        assert!(
            (p1 - p0 - Vec2::new(40.0, -25.0)).length() < 0.5,
            "{:?}",
            p1 - p0
        );
    }

    #[test]
    fn framing_shows_every_corner() {
        let bounds = ([-20.0, -5.0, -1.0], [30.0, 40.0, 8.0]);
        for camera in [Camera::framing(bounds), Camera::framing_in(bounds, rect())] {
            let p = camera.projector(rect());
            for i in 0..8 {
                let corner = [0, 1, 2].map(|a| {
                    if i >> a & 1 == 1 {
                        bounds.1[a]
                    } else {
                        bounds.0[a]
                    }
                });
                let (pos, _) = p.project(corner).unwrap();
                assert!(rect().expand(1.0).contains(pos), "{corner:?} at {pos:?}");
            }
        }
        let tight = Camera::framing_in(bounds, rect()).distance_m;
        assert!(tight < Camera::framing(bounds).distance_m * 0.9, "{tight}");
    }
}
