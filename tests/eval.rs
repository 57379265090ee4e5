//! Metrics: hand-computable cases, invariances, parry2d against brute force, a CVM fixture.

use crowdbench::data::{Protocol, Recording, Row, windows_of};
use crowdbench::eval::metrics::{ade, fde, path_hits_obstacles};
use crowdbench::eval::{MetricConfig, score};
use crowdbench::geometry::{Geometry, Obstacle, ObstacleKind, Point};
use crowdbench::model::{ModelName, predict_baseline};
use proptest::prelude::*;

fn lamp(center: Point, r: f64) -> Obstacle {
    Obstacle::new(
        ObstacleKind::LampPost,
        "lamp".into(),
        Geometry::Disc {
            center,
            radius_m: r,
        },
        None,
    )
}

fn hits(path: &[Point], obstacles: &[Obstacle], r: f64) -> bool {
    let b: Vec<[f64; 4]> = obstacles.iter().map(|o| o.bounds()).collect();
    path_hits_obstacles(path, obstacles, &b, r)
}

#[test]
fn path_brushing_a_lamp_post() {
    // Lamp post of radius 0.15 at the origin; a straight path passing at y = 0.15 + gap.
    let post = [lamp([0.0, 0.0], 0.15)];
    let path = |gap: f64| vec![[-2.0, 0.15 + gap], [0.0, 0.15 + gap], [2.0, 0.15 + gap]];
    assert!(
        hits(&path(0.19), &post, 0.2),
        "0.19 m from the surface, body 0.2: collides"
    );
    assert!(
        !hits(&path(0.21), &post, 0.2),
        "0.21 m from the surface: clear"
    );
}

fn rotate(p: Point, a: f64, t: Point) -> Point {
    let (s, c) = a.sin_cos();
    [c * p[0] - s * p[1] + t[0], s * p[0] + c * p[1] + t[1]]
}

proptest! {
    #[test]
    fn ade_fde_invariant_under_rigid_motion(
        pts in proptest::collection::vec((-20.0f64..20.0, -20.0f64..20.0, -20.0f64..20.0, -20.0f64..20.0), 12),
        angle in -3.2f64..3.2,
        tx in -100.0f64..100.0,
        ty in -100.0f64..100.0,
    ) {
        let gt: Vec<Point> = pts.iter().map(|p| [p.0, p.1]).collect();
        let pred: Vec<Point> = pts.iter().map(|p| [p.2, p.3]).collect();
        let gt2: Vec<Point> = gt.iter().map(|p| rotate(*p, angle, [tx, ty])).collect();
        let pred2: Vec<Point> = pred.iter().map(|p| rotate(*p, angle, [tx, ty])).collect();
        prop_assert!((ade(&pred, &gt) - ade(&pred2, &gt2)).abs() < 1e-9);
        prop_assert!((fde(&pred, &gt) - fde(&pred2, &gt2)).abs() < 1e-9);
    }

    /// parry2d's swept-disc test agrees with a brute-force check: sample the segment densely and
    /// compare point-to-obstacle distances (analytic for discs and rectangles) with the radius.
    /// Cases within 2 mm of the threshold are skipped (sampling resolution, f32 shapes).
    #[test]
    fn swept_disc_matches_brute_force(
        cx in -3.0f64..3.0, cy in -3.0f64..3.0, r in 0.05f64..1.0,
        hx in 0.05f64..1.0, hy in 0.05f64..1.0, angle in -3.2f64..3.2,
        ax in -5.0f64..5.0, ay in -5.0f64..5.0, bx in -5.0f64..5.0, by in -5.0f64..5.0,
        body in 0.0f64..0.5,
    ) {
        let disc = lamp([cx, cy], r);
        let rect = Obstacle::new(ObstacleKind::Bench, "b".into(), Geometry::Rect {
            center: [cy, cx], half_extents: [hx, hy], angle_rad: angle }, None);
        let disc_dist = |p: Point| (((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt() - r).max(0.0);
        let rect_dist = |p: Point| {
            let q = rotate([p[0] - cy, p[1] - cx], -angle, [0.0, 0.0]);
            let dx = (q[0].abs() - hx).max(0.0);
            let dy = (q[1].abs() - hy).max(0.0);
            (dx * dx + dy * dy).sqrt()
        };
        let n = 4000;
        let sample = |f: &dyn Fn(Point) -> f64| (0..=n).map(|i| {
            let t = i as f64 / n as f64;
            f([ax + t * (bx - ax), ay + t * (by - ay)])
        }).fold(f64::INFINITY, f64::min);
        for (o, d) in [(&disc, sample(&disc_dist)), (&rect, sample(&rect_dist))] {
            let seg_len = ((bx - ax).powi(2) + (by - ay).powi(2)).sqrt();
            let resolution = seg_len / n as f64;
            if (d - body).abs() < 2e-3 + resolution {
                continue;
            }
            prop_assert_eq!(o.swept_disc_hits([ax, ay], [bx, by], body), d <= body, "brute-force distance {}", d);
        }
    }
}

/// Three agents over exactly one 20-frame window, plus two partial neighbours:
/// - ped 1 walks +1 m/step along y = 0 all the time: CVM exact (error 0);
/// - ped 2 walks +0.5 m/step along x = -5 while observed, then stops at (-5, 3.5): CVM keeps
///   going, error 0.5·k at future step k, so ADE = 0.5·6.5 = 3.25, FDE = 0.5·12 = 6;
/// - ped 3 stands at (10, 10): error 0;
/// - ped 4 appears only in the prediction part, on ped 1's exact path: Trajnet++ drops such
///   neighbours, so no Col-II for ped 1;
/// - ped 5 stands 0.1 m from ped 3 in frames 60–100 (seen while observed): Col-II for ped 3,
///   for the prediction and the ground truth alike.
///
/// A lamp post (r 0.1) at (-5, 6) lies on ped 2's predicted path but 2.5 m beyond its real stop.
/// Expected: ADE = 3.25 / 3, FDE = 6 / 3, Col-II = 1/3, Col-I = 0, obstacle = 1/3, GT obstacle 0.
#[test]
fn cvm_three_agent_fixture() {
    let mut rows = Vec::new();
    for t in 0..20i64 {
        let f = t * 10;
        rows.push(Row {
            frame: f,
            ped: 1,
            x: t as f64,
            y: 0.0,
        });
        let y2 = 0.5 * t.min(7) as f64;
        rows.push(Row {
            frame: f,
            ped: 2,
            x: -5.0,
            y: y2,
        });
        rows.push(Row {
            frame: f,
            ped: 3,
            x: 10.0,
            y: 10.0,
        });
        if t >= 10 {
            rows.push(Row {
                frame: f,
                ped: 4,
                x: t as f64,
                y: 0.0,
            });
        }
        if (6..=10).contains(&t) {
            rows.push(Row {
                frame: f,
                ped: 5,
                x: 10.1,
                y: 10.0,
            });
        }
    }
    let mut rec = Recording::new("fixture".into(), 10, 0.4, rows);
    rec.obstacles = vec![lamp([-5.0, 6.0], 0.1)];
    let recs = vec![rec];
    let protocol = Protocol::default();
    let windows = windows_of(&recs, &protocol);
    assert_eq!(windows.len(), 1);
    assert_eq!(windows[0].agents.len(), 3);
    let preds = predict_baseline(ModelName::Cvm, &recs, &windows, &protocol).expect("a baseline");
    let row = score(&recs, &windows, &preds, &MetricConfig::default()).row("d", "s", "test", "cvm");
    let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-9;
    assert!(close(row.ade_m, 3.25 / 3.0), "{row:?}");
    assert!(close(row.fde_m, 2.0), "{row:?}");
    assert!(close(row.col_gt_pct, 100.0 / 3.0), "{row:?}");
    assert!(close(row.gt_col_gt_pct, 100.0 / 3.0), "{row:?}");
    assert!(close(row.col_pred_pct, 0.0), "{row:?}");
    assert!(close(row.obstacle_col_pct, 100.0 / 3.0), "{row:?}");
    assert!(close(row.gt_obstacle_col_pct, 0.0), "{row:?}");
    assert_eq!(row.min_ade_m, None);
}

#[test]
fn col_i_counts_predicted_head_on_meeting() {
    // Two agents walking towards each other on one line: CVM carries both into a collision.
    let mut rows = Vec::new();
    for t in 0..20i64 {
        let x = if t < 8 { t as f64 * 0.5 } else { 3.5 };
        rows.push(Row {
            frame: t * 10,
            ped: 1,
            x,
            y: 0.0,
        });
        rows.push(Row {
            frame: t * 10,
            ped: 2,
            x: 14.0 - x,
            y: 0.0,
        });
    }
    let recs = vec![Recording::new("headon".into(), 10, 0.4, rows)];
    let protocol = Protocol::default();
    let windows = windows_of(&recs, &protocol);
    let preds = predict_baseline(ModelName::Cvm, &recs, &windows, &protocol).expect("a baseline");
    let row = score(&recs, &windows, &preds, &MetricConfig::default()).row("d", "s", "test", "cvm");
    assert_eq!(row.col_pred_pct, Some(100.0));
    assert_eq!(row.gt_col_gt_pct, Some(0.0));
}
