//! A plain SVG picture of a scene (no font or system libraries needed): bounds, obstacles by
//! kind, doors (orange circles), origin (green) and destination (red) rectangles, standing groups
//! (dashed orange circles) and every recorded track (one colour per pedestrian).

use std::fmt::Write;

use crate::data::Recording;
use crate::geometry::{Geometry, ObstacleKind};
use crate::scenario::{Region, Scenario};

fn color(kind: ObstacleKind) -> &'static str {
    match kind {
        ObstacleKind::LampPost => "#444444",
        ObstacleKind::Tree => "#2e7d32",
        ObstacleKind::Bench => "#8d6e63",
        ObstacleKind::Wall => "#000000",
        ObstacleKind::Building => "#9e9e9e",
        ObstacleKind::Car => "#1565c0",
        ObstacleKind::ShopEntrance => "#6a1b9a",
    }
}

/// The picture: 40 px per metre, y up.
pub fn scene_svg(sc: &Scenario, rec: &Recording) -> String {
    let b = sc.bounds;
    let w = b.max[0] - b.min[0];
    let h = b.max[1] - b.min[1];
    let s = (1200.0 / w.max(h)).min(40.0);
    let m = 10.0;
    let x = |px: f64| m + (px - b.min[0]) * s;
    let y = |py: f64| m + (b.max[1] - py) * s;
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{:.0}" viewBox="0 0 {:.0} {:.0}">"#,
        w * s + 2.0 * m,
        h * s + 2.0 * m,
        w * s + 2.0 * m,
        h * s + 2.0 * m
    );
    let _ = writeln!(
        o,
        r##"<rect x="0" y="0" width="100%" height="100%" fill="#ffffff"/><rect x="{m}" y="{m}" width="{:.1}" height="{:.1}" fill="none" stroke="#bbbbbb"/>"##,
        w * s,
        h * s
    );
    for f in &sc.flows {
        for (r, c) in [(&f.origin, "#c8e6c9"), (&f.destination, "#ffcdd2")] {
            if let Region::Rect(r) = r {
                let _ = writeln!(
                    o,
                    r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{c}" fill-opacity="0.5"/>"#,
                    x(r.min[0]),
                    y(r.max[1]),
                    (r.max[0] - r.min[0]) * s,
                    (r.max[1] - r.min[1]) * s
                );
            }
        }
    }
    // Tracks, one colour per pedestrian.
    for (ped, track) in rec.tracks() {
        let hue = (ped * 137) % 360;
        let mut d = String::new();
        let mut last = i64::MIN;
        for (frame, p) in &track {
            let cmd = if *frame == last + rec.frame_step {
                'L'
            } else {
                'M'
            };
            let _ = write!(d, "{cmd}{:.1} {:.1} ", x(p[0]), y(p[1]));
            last = *frame;
        }
        let _ = writeln!(
            o,
            r#"<path d="{d}" fill="none" stroke="hsl({hue},70%,45%)" stroke-width="1" stroke-opacity="0.6"/>"#
        );
    }
    for ob in &sc.obstacles {
        let c = color(ob.kind);
        match &ob.geometry {
            Geometry::Disc { center, radius_m } => {
                let _ = writeln!(
                    o,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="{c}"/>"#,
                    x(center[0]),
                    y(center[1]),
                    radius_m * s
                );
            }
            Geometry::Rect { .. } | Geometry::Polygon { .. } => {
                let pts: Vec<String> = ob
                    .outline()
                    .iter()
                    .map(|p| format!("{:.1},{:.1}", x(p[0]), y(p[1])))
                    .collect();
                let _ = writeln!(
                    o,
                    r#"<polygon points="{}" fill="{c}" fill-opacity="0.8"/>"#,
                    pts.join(" ")
                );
            }
            Geometry::Walls { chains } => {
                for ch in chains {
                    let pts: Vec<String> = ch
                        .iter()
                        .map(|p| format!("{:.1},{:.1}", x(p[0]), y(p[1])))
                        .collect();
                    let _ = writeln!(
                        o,
                        r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="3"/>"#,
                        pts.join(" ")
                    );
                }
            }
        }
        if let Some(door) = &ob.door {
            let _ = writeln!(
                o,
                r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#ff6f00" stroke-width="2"/>"##,
                x(door.center[0]),
                y(door.center[1]),
                0.5 * door.width_m * s
            );
        }
    }
    for g in &sc.standing_groups {
        let _ = writeln!(
            o,
            r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#e65100" stroke-width="1.5" stroke-dasharray="4 3"/>"##,
            x(g.center[0]),
            y(g.center[1]),
            (g.spread_m + g.radius_m) * s
        );
    }
    let _ = writeln!(o, "</svg>");
    o
}
