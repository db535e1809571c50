//! The solid and porous shapes of a synthetic world, and rays against them.

/// What a point was hit on; stored as the scene's `class` property.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum Material {
    Terrain = 0,
    Trail = 1,
    Grass = 2,
    /// A rock low enough to drive over.
    Pebble = 3,
    Rock = 4,
    Trunk = 5,
    Canopy = 6,
    Bush = 7,
    Log = 8,
}

impl Material {
    pub const ALL: [Material; 9] = [
        Material::Terrain,
        Material::Trail,
        Material::Grass,
        Material::Pebble,
        Material::Rock,
        Material::Trunk,
        Material::Canopy,
        Material::Bush,
        Material::Log,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Material::Terrain => "terrain",
            Material::Trail => "trail",
            Material::Grass => "tall-grass",
            Material::Pebble => "small-rock",
            Material::Rock => "rock",
            Material::Trunk => "trunk",
            Material::Canopy => "canopy",
            Material::Bush => "bush",
            Material::Log => "log",
        }
    }

    /// LiDAR reflectivity in [0, 1].
    pub fn reflectivity(self) -> f32 {
        match self {
            Material::Terrain => 0.30,
            Material::Trail => 0.42,
            Material::Grass => 0.55,
            Material::Pebble | Material::Rock => 0.62,
            Material::Trunk | Material::Log => 0.33,
            Material::Canopy | Material::Bush => 0.48,
        }
    }
}

/// A shape of the world. Porous shapes (foliage) stop a ray somewhere
/// inside with a free path drawn from `density_per_m`.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Ellipsoid {
        center: [f32; 3],
        radii: [f32; 3],
    },
    /// Vertical cylinder from `z0` to `z1`.
    Cylinder {
        center_xy: [f32; 2],
        radius: f32,
        z0: f32,
        z1: f32,
    },
    /// Cylinder between two end points (a lying log).
    Capsule {
        a: [f32; 3],
        b: [f32; 3],
        radius: f32,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub shape: Shape,
    pub material: Material,
    /// Extinction per metre for foliage; `None` for solid shapes.
    pub density_per_m: Option<f32>,
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Entry and exit distances of a ray through a quadric `a t^2 + 2 b t + c`.
fn quadratic_span(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    if a.abs() < 1e-12 {
        return None;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = ((-b - s) / a, (-b + s) / a);
    Some((t0.min(t1), t0.max(t1)))
}

impl Shape {
    /// Distances along the ray `o + t d` where it enters and leaves the
    /// shape (`t0` may be negative when `o` is inside).
    pub fn span(&self, o: [f32; 3], d: [f32; 3]) -> Option<(f32, f32)> {
        match self {
            Shape::Ellipsoid { center, radii } => {
                let oc = sub(o, *center);
                let os = [oc[0] / radii[0], oc[1] / radii[1], oc[2] / radii[2]];
                let ds = [d[0] / radii[0], d[1] / radii[1], d[2] / radii[2]];
                quadratic_span(dot(ds, ds), dot(os, ds), dot(os, os) - 1.0)
            }
            Shape::Cylinder {
                center_xy,
                radius,
                z0,
                z1,
            } => {
                let (ox, oy) = (o[0] - center_xy[0], o[1] - center_xy[1]);
                let c = ox * ox + oy * oy - radius * radius;
                let a = d[0] * d[0] + d[1] * d[1];
                let (t0, t1) = if a < 1e-12 {
                    // Parallel to the axis: inside the circle or not at all.
                    if c > 0.0 {
                        return None;
                    }
                    (f32::NEG_INFINITY, f32::INFINITY)
                } else {
                    quadratic_span(a, ox * d[0] + oy * d[1], c)?
                };
                // Clip by the caps.
                let (mut lo, mut hi) = (t0, t1);
                if d[2].abs() > 1e-9 {
                    let (ta, tb) = ((z0 - o[2]) / d[2], (z1 - o[2]) / d[2]);
                    lo = lo.max(ta.min(tb));
                    hi = hi.min(ta.max(tb));
                } else if o[2] < *z0 || o[2] > *z1 {
                    return None;
                }
                (lo <= hi).then_some((lo, hi))
            }
            Shape::Capsule { a, b, radius } => {
                let axis = sub(*b, *a);
                let len2 = dot(axis, axis);
                let oa = sub(o, *a);
                // Components perpendicular to the axis.
                let dp = sub(d, scale(axis, dot(d, axis) / len2));
                let op = sub(oa, scale(axis, dot(oa, axis) / len2));
                let (t0, t1) =
                    quadratic_span(dot(dp, dp), dot(op, dp), dot(op, op) - radius * radius)?;
                // Keep the part between the end planes.
                let da = dot(d, axis);
                let oa_ax = dot(oa, axis);
                let (mut lo, mut hi) = (t0, t1);
                if da.abs() > 1e-9 {
                    let (ta, tb) = ((0.0 - oa_ax) / da, (len2 - oa_ax) / da);
                    lo = lo.max(ta.min(tb));
                    hi = hi.min(ta.max(tb));
                } else if oa_ax < 0.0 || oa_ax > len2 {
                    return None;
                }
                (lo <= hi).then_some((lo, hi))
            }
        }
    }

    /// Outward surface normal at a point on (or near) the surface.
    pub fn normal(&self, p: [f32; 3]) -> [f32; 3] {
        let n = match self {
            Shape::Ellipsoid { center, radii } => {
                let q = sub(p, *center);
                [
                    q[0] / (radii[0] * radii[0]),
                    q[1] / (radii[1] * radii[1]),
                    q[2] / (radii[2] * radii[2]),
                ]
            }
            Shape::Cylinder { center_xy, .. } => [p[0] - center_xy[0], p[1] - center_xy[1], 0.0],
            Shape::Capsule { a, b, .. } => {
                let axis = sub(*b, *a);
                let q = sub(p, *a);
                sub(q, scale(axis, dot(q, axis) / dot(axis, axis)))
            }
        };
        normalize(n)
    }

    /// The xy box the shape covers.
    pub fn bounds_xy(&self) -> ([f32; 2], [f32; 2]) {
        match self {
            Shape::Ellipsoid { center, radii } => (
                [center[0] - radii[0], center[1] - radii[1]],
                [center[0] + radii[0], center[1] + radii[1]],
            ),
            Shape::Cylinder {
                center_xy, radius, ..
            } => (
                [center_xy[0] - radius, center_xy[1] - radius],
                [center_xy[0] + radius, center_xy[1] + radius],
            ),
            Shape::Capsule { a, b, radius } => (
                [a[0].min(b[0]) - radius, a[1].min(b[1]) - radius],
                [a[0].max(b[0]) + radius, a[1].max(b[1]) + radius],
            ),
        }
    }

    /// Lowest and highest z of the shape on the vertical line at `(x, y)`.
    pub fn vertical_span(&self, x: f32, y: f32) -> Option<(f32, f32)> {
        // Start just below the shape: f32 quadratics lose millimetres far away.
        let z0 = match self {
            Shape::Ellipsoid { center, radii } => center[2] - radii[2],
            Shape::Cylinder { z0, .. } => *z0,
            Shape::Capsule { a, b, radius } => a[2].min(b[2]) - radius,
        } - 1.0;
        self.span([x, y, z0], [0.0, 0.0, 1.0])
            .map(|(a, b)| (z0 + a.max(0.0), z0 + b))
    }
}

fn scale(a: [f32; 3], s: f32) -> [f32; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn normalize(a: [f32; 3]) -> [f32; 3] {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        scale(a, 1.0 / n)
    } else {
        [0.0, 0.0, 1.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_span() {
        let s = Shape::Ellipsoid {
            center: [5.0, 0.0, 0.0],
            radii: [1.0, 1.0, 1.0],
        };
        let (t0, t1) = s.span([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
        assert!((t0 - 4.0).abs() < 1e-5 && (t1 - 6.0).abs() < 1e-5);
        assert!(s.span([0.0, 2.0, 0.0], [1.0, 0.0, 0.0]).is_none());
        let n = s.normal([4.0, 0.0, 0.0]);
        assert!((n[0] + 1.0).abs() < 1e-6);
    }

    #[test]
    fn cylinder_is_capped() {
        let c = Shape::Cylinder {
            center_xy: [0.0, 0.0],
            radius: 0.5,
            z0: 0.0,
            z1: 2.0,
        };
        let (t0, _) = c.span([-3.0, 0.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
        assert!((t0 - 2.5).abs() < 1e-5);
        assert!(c.span([-3.0, 0.0, 3.0], [1.0, 0.0, 0.0]).is_none());
        let (lo, hi) = c.vertical_span(0.1, 0.1).unwrap();
        assert!((lo - 0.0).abs() < 1e-3 && (hi - 2.0).abs() < 1e-3);
        assert!(c.vertical_span(1.0, 0.0).is_none());
    }

    #[test]
    fn capsule_span_and_ends() {
        let c = Shape::Capsule {
            a: [0.0, 0.0, 0.3],
            b: [4.0, 0.0, 0.3],
            radius: 0.3,
        };
        let (t0, t1) = c.span([2.0, -5.0, 0.3], [0.0, 1.0, 0.0]).unwrap();
        assert!((t0 - 4.7).abs() < 1e-4 && (t1 - 5.3).abs() < 1e-4);
        assert!(c.span([5.0, -5.0, 0.3], [0.0, 1.0, 0.0]).is_none());
        let (lo, hi) = c.vertical_span(1.0, 0.0).unwrap();
        assert!(lo.abs() < 1e-3 && (hi - 0.6).abs() < 1e-3);
    }
}
