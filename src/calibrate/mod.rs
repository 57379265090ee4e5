//! Calibration (stage: real `Recording[]` → [`ScenarioSpec`]): a scenario fitted to a real
//! scene, so that its synthetic crowd has the real one's flows, speeds, stops and noise.
//!
//! What is read from the real tracks ([`measure`], rules in [`tracks`] and [`regions`]):
//!
//! - the **view**: the box of every annotated position; the scenario's bounds;
//! - **flows**: walkers' first and last positions clustered into entry/exit regions (people
//!   appear and vanish where the camera's view and the scene let them); one flow per
//!   (entry, exit) pair with at least [`MIN_FLOW_TRACKS`] tracks (`bench calibrate
//!   --min-flow-tracks`), its Poisson rate from its
//!   arrivals over the recording's length (a walking group is one arrival). Until 2026-12-18
//!   a flow also needed 2 % of the walkers: on univ that left 255 of the 842 walkers (26 pairs
//!   of 6–16 tracks) unsimulated, their time in view given to the large flows' rates, and with
//!   them the shorter trips between neighbouring regions (start-to-end displacement p50
//!   14.2 m synthetic against 10.5 m real);
//! - **desired speeds** per flow: mean and spread of the tracks' median walking speeds;
//! - **walking groups**: companions (side by side for at least 5 samples);
//! - **waiting**: stops of walkers (speed under the standing threshold for 2 steps or more):
//!   those of [`tracks::DWELL_FROM_S`] or longer become dwells at the clustered stop places
//!   (share of arrivals, duration range), shorter ones stop-and-go pauses (rate per minute of
//!   walking); people who barely move in their whole track are visitors ([`visits`]): they
//!   appear at their clustered places at the real rate, stand for the real durations and
//!   vanish there;
//! - **annotation noise** ([`tracks::annotation_noise_m`]);
//! - the overlap bound ([`crate::sim::contact`]) is switched on: real bodies do not overlap.
//!
//! Three factors are then **fitted** ([`fit`]): the scenario is simulated, and the desired
//! speeds are scaled by real / synthetic median walking speed, the arrival rates by real /
//! synthetic walkers in view, the dwelling share (or with `--dwell-by duration` the stays,
//! [`spec::DwellFit`]) by real / synthetic standing share, for a few
//! rounds (avoidance and crowding slow walkers below their desired speed, so the measured
//! figures alone miss); the round that came closest is kept. The fit is run with each of two
//! **avoidances** ([`avoidance`]: the elliptical repulsion, or a weak one with anticipation),
//! and the one whose walking motion (turning, acceleration, straightness, spacing) is closer to
//! the real recording is written; then a **drift** of the walking direction ([`wander`]:
//! smooth, or by turns) is tried at a few spreads: of those that keep the median turn per step
//! in every neighbour band within 1° of the real one (or no further off than straight
//! walkers), the closest, refitted, is kept if its motion is closer still; last, if the crowd's
//! count of people varies less than the real one, scene-wide **arrival waves** ([`waves`])
//! are tried at a few spreads and the closest in motion and people per frame is kept if
//! closer than steady rates; with `--steering` and the elliptical repulsion, its **steering** ([`steering`]:
//! the relaxation time and the repulsion's strength) is tried on a grid, over three seeds, and
//! the closest in motion whose band medians stay as close as the defaults' is kept if closer;
//! and where noise is written, its **spread between walkers**
//! ([`noise`]: some tracks clean, some rough) is tried at a few log-spreads and the closest in
//! motion and speed kept if closer than one level (the search itself: [`search`]).
//! Nothing is tuned on a train/val/test split: calibration reads the whole recording of the
//! scene, which is what `bench stats` compares against.

pub mod avoidance;
pub mod fit;
pub mod flows;
pub mod noise;
pub mod regions;
pub mod search;
pub mod spec;
pub mod steering;
pub mod tracks;
pub mod visits;
pub mod wander;
pub mod waves;

pub use fit::CalibrateError;
pub use flows::MeasuredFlow;
pub use search::{CalibrateRequest, calibrate};

use serde::Serialize;

use crate::data::Recording;
use crate::data::stats::{CrowdStats, quantile_sorted};
use crate::geometry::Point;
use crate::scenario::spec::ScenarioSpec;
use avoidance::AvoidanceTrial;
use regions::{cluster, exit_rect, nearest, rect_of};
use tracks::{Track, companion_groups, tracks_of};

/// A flow needs at least this many tracks, unless the request says otherwise
/// ([`CalibrateRequest::min_flow_tracks`]). Every shipped scene but calibrated/zara1 is fitted
/// at 3: a rate from one or two arrivals is a noisy one. On a short recording the pairs of one
/// or two tracks can be a tenth of the walkers (zara1, 6 minutes: 16 of 148, most of them the
/// short trips between neighbouring edges), and leaving them out takes those trips out of the
/// crowd (README, "Calibrated scenes").
pub const MIN_FLOW_TRACKS: usize = 3;
/// Margin of the bounds around the annotated positions, m.
pub const VIEW_MARGIN_M: f64 = 0.5;
/// Leader radius of the entry/exit clustering, as a share of the view's shorter side (at
/// least 2 m): about a third of the way across, so the two ends of a street or the sides of a
/// plaza come out as separate regions and one edge is not cut into many small ones.
pub const ENDS_RADIUS_SHARE: f64 = 0.3;
/// Annotation noise is written only from this estimate up, m: below it the estimator does not
/// tell noise from the smooth curvature of walking (UCY's spline-smoothed tracks give 8–11 mm,
/// BIWI's hand-clicked ones 29–47 mm).
pub const NOISE_FROM_M: f64 = 0.02;
/// Smallest side of an entry/exit region, m.
pub const REGION_MIN_SIDE_M: f64 = 1.0;

/// Everything calibration read from a real scene.
#[derive(Debug, Clone, Serialize)]
pub struct Measured {
    pub view: [f64; 4],
    pub recorded_s: f64,
    pub tracks: usize,
    pub walkers: usize,
    pub standers: usize,
    /// Walkers of no kept flow (entry and exit in the same region, or a rare pair).
    pub walkers_left_out: usize,
    pub flows: Vec<MeasuredFlow>,
    /// Places where people stand a while ([`visits`]).
    pub visits: Vec<visits::MeasuredVisit>,
    pub noise_m: f64,
    pub noise_samples: usize,
}

/// One round of the fit: the factors it simulated with and what came out.
#[derive(Debug, Clone, Serialize)]
pub struct FitRound {
    pub speed_scale: f64,
    pub rate_scale: f64,
    pub dwell_scale: f64,
    /// Mean arrivals per burst of the walking flows (1: plain Poisson arrivals).
    pub burst_size: f64,
    pub got: Targets,
    /// Sum of |ln(synthetic / real)| over the fit's figures (three, four with `--bursts`);
    /// the written scenario is the round with the smallest.
    pub miss: f64,
}

/// The three figures the fit matches.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// Median of the speed samples of at least [`tracks::WALKING_ABOVE_M_S`], m/s.
    pub walking_p50_m_s: f64,
    /// Share of speed samples under the standing speed.
    pub standing_share: f64,
    /// Mean people per frame.
    pub people_per_frame: f64,
    /// Variance over mean of the people per frame (1 for independent Poisson arrivals of lone
    /// walkers; groups and bursts raise it).
    pub people_dispersion: f64,
}

/// A calibrated scenario with its evidence.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    pub spec: ScenarioSpec,
    pub measured: Measured,
    pub real: Targets,
    /// The real recordings' crowd statistics the targets were read from.
    #[serde(skip)]
    pub real_stats: CrowdStats,
    /// The rounds of the chosen avoidance's fit.
    pub fit: Vec<FitRound>,
    /// What the rounds' dwelling factor scaled.
    pub dwell_by: spec::DwellFit,
    /// Both avoidances' fits, the chosen one marked ([`avoidance`]).
    pub avoidance: Vec<AvoidanceTrial>,
    /// The drifts tried at the chosen avoidance, the written one marked (none: no drift)
    /// ([`wander`]).
    pub wander: Vec<wander::WanderTrial>,
    /// The arrival waves tried last, the written one marked (empty: the fitted scene's count
    /// of people already varied as much as the real one) ([`waves`]).
    pub waves: Vec<waves::WaveTrial>,
    /// The mean score of steady rates the waves were compared with (`None`: not tried).
    pub waves_steady_score: Option<f64>,
    /// The relaxation times and repulsion strengths tried after the waves, the written one
    /// marked (empty: the scene walks with the anticipation) ([`steering`]).
    pub steering: Vec<steering::SteeringTrial>,
    /// The defaults' score the steerings were compared with (`None`: not tried).
    pub steering_defaults_score: Option<steering::SeedsScore>,
    /// The spreads of the annotation noise between walkers tried last, the first one level
    /// for all (spread 0, the scenario as the waves left it), the written one marked (empty:
    /// the scene has no noise) ([`noise`]).
    pub noise: Vec<noise::NoiseTrial>,
}

fn round_to(x: f64, step: f64) -> f64 {
    (x / step).round() * step
}

fn p10_p90(mut v: Vec<f64>, floor: f64) -> [f64; 2] {
    v.sort_by(f64::total_cmp);
    let q = |f| quantile_sorted(&v, f).unwrap_or(floor).max(floor);
    let (lo, hi) = (q(0.1), q(0.9));
    [round_to(lo, 0.1), round_to(hi.max(lo + 0.4), 0.1)]
}

fn view_of(tracks: &[Track]) -> [f64; 4] {
    let mut v = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in tracks.iter().flat_map(|t| &t.points) {
        v = [
            v[0].min(p[0]),
            v[1].min(p[1]),
            v[2].max(p[0]),
            v[3].max(p[1]),
        ];
    }
    let m = VIEW_MARGIN_M;
    [
        round_to(v[0] - m, 0.1),
        round_to(v[1] - m, 0.1),
        round_to(v[2] + m, 0.1),
        round_to(v[3] + m, 0.1),
    ]
}

/// Reads the crowd of `recordings` (see the module doc).
pub fn measure(recordings: &[Recording], min_flow_tracks: usize) -> Measured {
    let tracks = tracks_of(recordings);
    let view = view_of(&tracks);
    let recorded_s: f64 = recordings
        .iter()
        .map(|r| {
            let f = r.frames();
            match (f.first(), f.last()) {
                (Some(a), Some(b)) => ((b - a) / r.frame_step.max(1) + 1) as f64 * r.dt_s,
                _ => 0.0,
            }
        })
        .sum();
    let (noise_m, noise_samples) = tracks::annotation_noise_m(&tracks);
    let (standers, walkers): (Vec<usize>, Vec<usize>) =
        (0..tracks.len()).partition(|&i| tracks[i].is_stander());
    // Entry and exit regions: every walker's first and last position, clustered together.
    let short = (view[2] - view[0]).min(view[3] - view[1]);
    let radius = (ENDS_RADIUS_SHARE * short).max(2.0);
    let ends: Vec<Point> = walkers
        .iter()
        .flat_map(|&i| {
            [
                tracks[i].points[0],
                *tracks[i].points.last().unwrap_or(&[0.0; 2]),
            ]
        })
        .collect();
    let clusters = cluster(&ends, radius);
    let centers: Vec<Point> = clusters.iter().map(|c| c.center).collect();
    let group_of = companion_groups(&tracks, &walkers);
    let mut pairs: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
    for (wi, &ti) in walkers.iter().enumerate() {
        let t = &tracks[ti];
        let o = nearest(&centers, t.points[0]);
        let d = nearest(&centers, *t.points.last().unwrap_or(&[0.0; 2]));
        if o != d {
            pairs.entry((o, d)).or_default().push(wi);
        }
    }
    let region = |c: usize| {
        let pts: Vec<Point> = clusters[c].members.iter().map(|&m| ends[m]).collect();
        let r = rect_of(&pts, REGION_MIN_SIDE_M, view, 0.25);
        r.map(|x| round_to(x, 0.01))
    };
    let mut flows = Vec::new();
    let mut kept = 0;
    let time_of = |w: usize| tracks[walkers[w]].duration_s();
    let mut kept_time = 0.0;
    for ((o, _), members) in &pairs {
        if members.len() < min_flow_tracks {
            continue;
        }
        kept += members.len();
        for &w in members {
            kept_time += time_of(w);
        }
        flows.push(flows::measure_flow(
            &tracks,
            &walkers,
            members,
            &group_of,
            region(*o),
            view,
            recorded_s,
        ));
    }
    // The left-out walkers' time in view is given to the kept flows: their rates are scaled
    // by all walkers' summed time over the kept walkers' (so as many walk at once as in the real
    // scene; the fit refines it).
    let all_time: f64 = (0..walkers.len()).map(time_of).sum();
    if kept_time > 0.0 {
        for f in &mut flows {
            f.rate_per_min *= all_time / kept_time;
        }
    }
    let visits = visits::visits(&tracks, &standers, recorded_s, view);
    Measured {
        view,
        recorded_s,
        tracks: tracks.len(),
        walkers: walkers.len(),
        standers: standers.len(),
        walkers_left_out: walkers.len() - kept,
        flows,
        visits,
        noise_m,
        noise_samples,
    }
}

/// The destination of a flow whose tracks are `ts` and mean walking speed `speed_m_s`: where
/// they were last seen, on the way they arrived (their last 2 s), see [`exit_rect`].
fn exit_of(ts: &[&Track], speed_m_s: f64, view: [f64; 4]) -> [f64; 4] {
    let last: Vec<Point> = ts.iter().filter_map(|t| t.points.last().copied()).collect();
    let mut approach = [0.0; 2];
    for t in ts {
        let n = t.points.len();
        if n < 2 {
            continue;
        }
        let back = ((2.0 / t.dt_s).round() as usize).clamp(1, n.saturating_sub(1).max(1));
        let (a, b) = (t.points[n.saturating_sub(1 + back)], t.points[n - 1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        if len > 1e-9 {
            approach = [approach[0] + d[0] / len, approach[1] + d[1] / len];
        }
    }
    let dt = ts.first().map_or(0.4, |t| t.dt_s);
    exit_rect(&last, approach, 0.5 * speed_m_s * dt, view, 0.25).map(|x| round_to(x, 0.01))
}

/// The fit's figures of a set of crowd statistics.
pub fn targets_of(st: &CrowdStats) -> Targets {
    let speed = st.get("speed_m_s").map(|s| &s.sorted[..]).unwrap_or(&[]);
    let start = speed.partition_point(|&v| v < tracks::WALKING_ABOVE_M_S);
    let mean = |name: &str| st.get(name).and_then(|s| s.summary.mean).unwrap_or(0.0);
    let ppf = st.get("people_per_frame").map(|s| &s.summary);
    let dispersion = match ppf.and_then(|s| Some((s.mean?, s.std?))) {
        Some((m, sd)) if m > 0.0 => sd * sd / m,
        _ => 0.0,
    };
    Targets {
        walking_p50_m_s: quantile_sorted(&speed[start..], 0.5).unwrap_or(0.0),
        standing_share: mean("standing"),
        people_per_frame: mean("people_per_frame"),
        people_dispersion: dispersion,
    }
}
