//! Validated obstacles and their parry2d shapes.
//!
//! One [`Obstacle`] type serves the simulator (rapier2d colliders and repulsive forces), the
//! H-H-O obstacle nodes (nearest point within λ) and the collision metric (swept disc), so the
//! three can never disagree about where a lamp post is.
//!
//! Non-convex polygons (a building, the zara parked-car column) are stored as their closed
//! boundary, a parry2d `Polyline`, plus a winding-number point-in-polygon test for the interior.
//! We chose this over a convex decomposition because it is exact for any simple polygon (the
//! decomposition of hand-drawn UCY outlines is approximate and order-dependent), and every query
//! we need reduces to "distance to the boundary, or inside": a disc overlaps a solid polygon iff
//! its centre is inside or the boundary is within its radius.

use parry2d::math::{Pose, Vector};
use parry2d::query::{self, PointQuery};
use parry2d::shape::{Ball, Capsule, Cuboid, Polyline, Segment, Shape};
use parry2d::utils::point_in_poly2d;
use serde::{Deserialize, Serialize};

/// A point in the world frame, metres.
pub type Point = [f64; 2];

/// What an obstacle is; decides how it is drawn, which shape it has and how the simulator
/// treats it. `shop_entrance` is a wall with a door gap that agents use as origin/destination.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    Serialize,
    Deserialize,
    PartialOrd,
    Ord,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleKind {
    LampPost,
    Tree,
    Bench,
    Wall,
    Building,
    Car,
    ShopEntrance,
}

impl ObstacleKind {
    pub const ALL: [ObstacleKind; 7] = [
        ObstacleKind::LampPost,
        ObstacleKind::Tree,
        ObstacleKind::Bench,
        ObstacleKind::Wall,
        ObstacleKind::Building,
        ObstacleKind::Car,
        ObstacleKind::ShopEntrance,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ObstacleKind::LampPost => "lamp_post",
            ObstacleKind::Tree => "tree",
            ObstacleKind::Bench => "bench",
            ObstacleKind::Wall => "wall",
            ObstacleKind::Building => "building",
            ObstacleKind::Car => "car",
            ObstacleKind::ShopEntrance => "shop_entrance",
        }
    }
}

/// The door of a shop entrance: the gap left in its wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Door {
    /// Centre of the gap, on the wall line.
    pub center: Point,
    /// Gap width, metres.
    pub width_m: f64,
    /// Unit direction of the wall at the door (from the first wall point onwards).
    pub tangent: Point,
}

/// The geometry of an obstacle, in world metres.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A disc (lamp post, tree).
    Disc { center: Point, radius_m: f64 },
    /// A rotated rectangle (bench): `half_extents` along its own axes, rotated by `angle_rad`.
    Rect {
        center: Point,
        half_extents: [f64; 2],
        angle_rad: f64,
    },
    /// Open wall segments, each an open chain of at least two points (a wall, or the walls of a
    /// shop entrance on either side of its door).
    Walls { chains: Vec<Vec<Point>> },
    /// A solid simple polygon (building, car), vertices in counter-clockwise order.
    Polygon { points: Vec<Point> },
}

/// A validated static obstacle: kind, label, geometry and its parry2d shapes.
#[derive(Debug, Clone)]
pub struct Obstacle {
    pub kind: ObstacleKind,
    pub label: String,
    pub geometry: Geometry,
    /// Only for `shop_entrance`: the door in the wall.
    pub door: Option<Door>,
    parts: Vec<Part>,
}

/// One parry2d shape at its pose. Polygons keep their vertices for the interior test.
#[derive(Debug, Clone)]
struct Part {
    pose: Pose,
    shape: PartShape,
}

#[derive(Debug, Clone)]
enum PartShape {
    Ball(Ball),
    Cuboid(Cuboid),
    Polyline(Polyline),
    /// Closed boundary plus the vertices (f32, ccw) for `point_in_poly2d`.
    SolidPolygon(Polyline, Vec<Vector>),
}

impl PartShape {
    fn shape(&self) -> &dyn Shape {
        match self {
            PartShape::Ball(b) => b,
            PartShape::Cuboid(c) => c,
            PartShape::Polyline(p) | PartShape::SolidPolygon(p, _) => p,
        }
    }
}

fn v(p: Point) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32)
}

/// Twice the signed area of a polygon (positive when counter-clockwise).
pub fn signed_area2(points: &[Point]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let a = points[i];
            let b = points[(i + 1) % n];
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

impl Obstacle {
    /// Builds an obstacle from already-validated geometry (see `geometry::spec` for the checks).
    pub fn new(kind: ObstacleKind, label: String, geometry: Geometry, door: Option<Door>) -> Self {
        let geometry = match geometry {
            Geometry::Polygon { mut points } => {
                if signed_area2(&points) < 0.0 {
                    points.reverse();
                }
                Geometry::Polygon { points }
            }
            g => g,
        };
        let parts = match &geometry {
            Geometry::Disc { center, radius_m } => vec![Part {
                pose: Pose::from_translation(v(*center)),
                shape: PartShape::Ball(Ball::new(*radius_m as f32)),
            }],
            Geometry::Rect {
                center,
                half_extents,
                angle_rad,
            } => vec![Part {
                pose: Pose::new(v(*center), *angle_rad as f32),
                shape: PartShape::Cuboid(Cuboid::new(Vector::new(
                    half_extents[0] as f32,
                    half_extents[1] as f32,
                ))),
            }],
            Geometry::Walls { chains } => chains
                .iter()
                .map(|chain| Part {
                    pose: Pose::identity(),
                    shape: PartShape::Polyline(Polyline::new(
                        chain.iter().map(|p| v(*p)).collect(),
                        None,
                    )),
                })
                .collect(),
            Geometry::Polygon { points } => {
                let verts: Vec<Vector> = points.iter().map(|p| v(*p)).collect();
                let n = verts.len() as u32;
                let indices = (0..n).map(|i| [i, (i + 1) % n]).collect();
                vec![Part {
                    pose: Pose::identity(),
                    shape: PartShape::SolidPolygon(
                        Polyline::new(verts.clone(), Some(indices)),
                        verts,
                    ),
                }]
            }
        };
        Obstacle {
            kind,
            label,
            geometry,
            door,
            parts,
        }
    }

    /// Whether `p` lies strictly in the obstacle's solid interior. Walls have no interior.
    pub fn contains(&self, p: Point) -> bool {
        let q = v(p);
        self.parts.iter().any(|part| match &part.shape {
            PartShape::Ball(b) => b.contains_point(&part.pose, q),
            PartShape::Cuboid(c) => c.contains_point(&part.pose, q),
            PartShape::Polyline(_) => false,
            PartShape::SolidPolygon(_, verts) => point_in_poly2d(q, verts),
        })
    }

    /// Distance from `p` to the obstacle, 0 inside a solid one.
    pub fn distance(&self, p: Point) -> f64 {
        self.nearest_point(p).1
    }

    /// The obstacle point nearest to `p` and its distance (0 and `p` itself when `p` is inside a
    /// solid obstacle). For the H-H-O obstacle edges and the simulator's obstacle force.
    pub fn nearest_point(&self, p: Point) -> (Point, f64) {
        if self.contains(p) {
            return (p, 0.0);
        }
        self.nearest_on_boundary(p)
    }

    /// The boundary point nearest to `p` and the signed distance to it: negative when `p` is
    /// inside a solid obstacle (unlike [`Obstacle::nearest_point`], which answers `p` itself
    /// there). For the obstacle term of the training loss, which needs the way out of an
    /// obstacle as well as the way into one. Solid obstacles have one part, so an inside point's
    /// nearest boundary point is on the outline.
    pub fn boundary_point(&self, p: Point) -> (Point, f64) {
        let (b, d) = self.nearest_on_boundary(p);
        if self.contains(p) { (b, -d) } else { (b, d) }
    }

    /// The point of the parts' outlines nearest to `p`, and its distance (NaN and infinity for
    /// an obstacle without parts).
    fn nearest_on_boundary(&self, p: Point) -> (Point, f64) {
        let q = v(p);
        let mut best = ([f64::NAN, f64::NAN], f64::INFINITY);
        for part in &self.parts {
            let proj = match &part.shape {
                PartShape::Ball(s) => s.project_point(&part.pose, q, false),
                PartShape::Cuboid(s) => s.project_point(&part.pose, q, false),
                PartShape::Polyline(s) | PartShape::SolidPolygon(s, _) => {
                    s.project_point(&part.pose, q, false)
                }
            };
            let np = [proj.point.x as f64, proj.point.y as f64];
            let d = ((np[0] - p[0]).powi(2) + (np[1] - p[1]).powi(2)).sqrt();
            if d < best.1 {
                best = (np, d);
            }
        }
        best
    }

    /// Whether a disc of `radius_m` swept from `a` to `b` touches the obstacle (distance from the
    /// segment to the shape ≤ radius; a segment starting inside a solid obstacle also counts).
    pub fn swept_disc_hits(&self, a: Point, b: Point, radius_m: f64) -> bool {
        let capsule = Capsule::new(v(a), v(b), radius_m as f32);
        let ident = Pose::identity();
        self.parts.iter().any(|part| {
            if let PartShape::SolidPolygon(_, verts) = &part.shape
                && point_in_poly2d(v(a), verts)
            {
                return true;
            }
            query::intersection_test(&ident, &capsule, &part.pose, part.shape.shape())
                .map(|r| r.intersecting)
                .unwrap_or(false)
        })
    }

    /// Distance from the segment `a`–`b` to the obstacle (0 if it touches or starts inside).
    pub fn segment_distance(&self, a: Point, b: Point) -> f64 {
        let seg = Segment::new(v(a), v(b));
        let ident = Pose::identity();
        let mut best = f64::INFINITY;
        for part in &self.parts {
            if let PartShape::SolidPolygon(_, verts) = &part.shape
                && point_in_poly2d(v(a), verts)
            {
                return 0.0;
            }
            if let Ok(d) = query::distance(&ident, &seg, &part.pose, part.shape.shape()) {
                best = best.min(d.distance as f64);
            }
        }
        best
    }

    /// Whether the step `a`→`b` crosses a wall line (used to check tracks against walls, which
    /// have no interior to be "inside").
    pub fn segment_crosses_wall(&self, a: Point, b: Point) -> bool {
        match &self.geometry {
            Geometry::Walls { .. } => self.segment_distance(a, b) == 0.0,
            _ => false,
        }
    }

    /// Axis-aligned bounds `[min_x, min_y, max_x, max_y]`.
    pub fn bounds(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut add = |p: Point| {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].min(p[1]);
            b[2] = b[2].max(p[0]);
            b[3] = b[3].max(p[1]);
        };
        match &self.geometry {
            Geometry::Disc { center, radius_m } => {
                add([center[0] - radius_m, center[1] - radius_m]);
                add([center[0] + radius_m, center[1] + radius_m]);
            }
            Geometry::Rect { .. } => self.outline().into_iter().for_each(&mut add),
            Geometry::Walls { chains } => chains.iter().flatten().copied().for_each(&mut add),
            Geometry::Polygon { points } => points.iter().copied().for_each(&mut add),
        }
        b
    }

    /// The ground area the obstacle covers, m²: a disc's πr², a rectangle's length × depth, a
    /// polygon's area; 0 for walls (lines without thickness).
    pub fn area_m2(&self) -> f64 {
        match &self.geometry {
            Geometry::Disc { radius_m, .. } => std::f64::consts::PI * radius_m * radius_m,
            Geometry::Rect { half_extents, .. } => 4.0 * half_extents[0] * half_extents[1],
            Geometry::Walls { .. } => 0.0,
            Geometry::Polygon { points } => 0.5 * signed_area2(points).abs(),
        }
    }

    /// The corners of a rectangle, the vertices of a polygon; empty for discs and walls.
    pub fn outline(&self) -> Vec<Point> {
        match &self.geometry {
            Geometry::Rect {
                center,
                half_extents,
                angle_rad,
            } => {
                let (s, c) = angle_rad.sin_cos();
                [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
                    .iter()
                    .map(|[sx, sy]| {
                        let lx = sx * half_extents[0];
                        let ly = sy * half_extents[1];
                        [center[0] + c * lx - s * ly, center[1] + s * lx + c * ly]
                    })
                    .collect()
            }
            Geometry::Polygon { points } => points.clone(),
            _ => Vec::new(),
        }
    }

    /// The parry2d shapes of the obstacle with their poses, for building rapier2d colliders.
    /// Solid polygons are returned as their closed boundary polyline.
    pub fn shapes(&self) -> Vec<(Pose, parry2d::shape::SharedShape)> {
        use parry2d::shape::SharedShape;
        self.parts
            .iter()
            .map(|part| {
                let shape = match &part.shape {
                    PartShape::Ball(b) => SharedShape::new(*b),
                    PartShape::Cuboid(c) => SharedShape::new(*c),
                    PartShape::Polyline(p) | PartShape::SolidPolygon(p, _) => {
                        SharedShape::new(p.clone())
                    }
                };
                (part.pose, shape)
            })
            .collect()
    }
}

/// Whether `p` is inside any obstacle of the set.
pub fn inside_any(obstacles: &[Obstacle], p: Point) -> bool {
    obstacles.iter().any(|o| o.contains(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lamp(at: Point, r: f64) -> Obstacle {
        Obstacle::new(
            ObstacleKind::LampPost,
            "lamp".into(),
            Geometry::Disc {
                center: at,
                radius_m: r,
            },
            None,
        )
    }

    #[test]
    fn disc_contains_and_distance() {
        let o = lamp([1.0, 1.0], 0.5);
        assert!(o.contains([1.2, 1.0]));
        assert!(!o.contains([1.6, 1.0]));
        assert!((o.distance([3.0, 1.0]) - 1.5).abs() < 1e-6);
    }

    #[test]
    fn boundary_point_is_signed_and_on_the_outline() {
        let o = lamp([1.0, 1.0], 0.5);
        let (np, d) = o.boundary_point([1.2, 1.0]);
        assert!((d + 0.3).abs() < 1e-5, "{d}");
        assert!(
            (np[0] - 1.5).abs() < 1e-5 && (np[1] - 1.0).abs() < 1e-5,
            "{np:?}"
        );
        let (np, d) = o.boundary_point([2.0, 1.0]);
        assert!(
            (d - 0.5).abs() < 1e-5 && (np[0] - 1.5).abs() < 1e-5,
            "{d} {np:?}"
        );
        let square = Obstacle::new(
            ObstacleKind::Building,
            "b".into(),
            Geometry::Polygon {
                points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
            },
            None,
        );
        let (np, d) = square.boundary_point([1.9, 1.0]);
        assert!(
            (d + 0.1).abs() < 1e-5 && (np[0] - 2.0).abs() < 1e-5,
            "{d} {np:?}"
        );
    }

    #[test]
    fn polygon_is_solid_and_nonconvex() {
        // An L-shape: the notch at (1.5, 1.5) is outside.
        let o = Obstacle::new(
            ObstacleKind::Building,
            "L".into(),
            Geometry::Polygon {
                points: vec![
                    [0.0, 0.0],
                    [2.0, 0.0],
                    [2.0, 1.0],
                    [1.0, 1.0],
                    [1.0, 2.0],
                    [0.0, 2.0],
                ],
            },
            None,
        );
        assert!(o.contains([0.5, 0.5]));
        assert!(o.contains([0.5, 1.5]));
        assert!(!o.contains([1.5, 1.5]));
        assert!((o.distance([1.5, 1.5]) - 0.5).abs() < 1e-6);
        // A segment wholly inside still hits.
        assert!(o.swept_disc_hits([0.2, 0.2], [0.4, 0.4], 0.01));
    }

    #[test]
    fn rect_rotation() {
        let o = Obstacle::new(
            ObstacleKind::Bench,
            "b".into(),
            Geometry::Rect {
                center: [0.0, 0.0],
                half_extents: [1.0, 0.1],
                angle_rad: std::f64::consts::FRAC_PI_2,
            },
            None,
        );
        assert!(o.contains([0.0, 0.9]));
        assert!(!o.contains([0.9, 0.0]));
    }
}
