//! The raw scenario file as serde reads it (`deny_unknown_fields`, nothing validated yet).
//!
//! [`super::validate`] turns a [`ScenarioSpec`] into a [`super::Scenario`]; the JSON Schema in
//! `scenarios/scenario.schema.json` is generated from these types ([`schema_json`]).

use serde::{Deserialize, Serialize};

use crate::geometry::ObstacleSpec;

/// A scenario file, `scenarios/<name>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Optional `$schema` pointer for editors (ignored).
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// Scenario name: lower-case letters, digits and `_` (names the dataset directory).
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Seed of every random draw (arrivals, speeds, spawn points).
    pub seed: u64,
    /// The walkable area; an agent leaving it is an error.
    pub bounds: BoundsSpec,
    /// The paired real ETH/UCY scene (`eth`, `hotel`, `univ`, `zara1`, `zara2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub real: Option<String>,
    /// Static obstacles, in the JSON obstacle format of the real scenes.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Pedestrian flows from an origin to a destination.
    #[serde(default)]
    pub flows: Vec<FlowSpec>,
    /// Groups of people standing still (talking, waiting).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub standing_groups: Vec<StandingGroupSpec>,
    /// Scene-wide waves of arrivals: every flow's rate rises and falls together (default: none,
    /// steady rates).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arrival_waves: Option<ArrivalWavesSpec>,
    /// Social-force parameters; every missing one takes the Helbing–Molnár default.
    #[serde(default)]
    pub social_force: SocialForceSpec,
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// Fractions of the recorded time for train / val / test (default 0.7 / 0.1 / 0.2).
    #[serde(default)]
    pub split: SplitSpec,
    /// Prediction protocol: observed and predicted steps; must be 8 / 12, the ETH/UCY protocol
    /// that `train` and `eval` use (kept so that files which spell it out still read).
    #[serde(default)]
    pub protocol: ProtocolSpec,
}

/// The scene's rectangle, metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundsSpec {
    /// Lower-left corner [x, y].
    pub min: [f64; 2],
    /// Upper-right corner [x, y].
    pub max: [f64; 2],
}

/// Where a flow starts or ends: exactly one of `rect`, `door`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Axis-aligned rectangle [min_x, min_y, max_x, max_y], metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rect: Option<[f64; 4]>,
    /// The label of a `shop_entrance` obstacle: pedestrians step out of / walk into its door.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub door: Option<String>,
}

/// A normal desired-speed distribution, m/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpeedSpec {
    /// Mean desired speed (default 1.34).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_m_s: Option<f64>,
    /// Standard deviation (default 0.26); draws are clipped to [0.3, 2.5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std_m_s: Option<f64>,
}

/// Walking groups: some arrivals bring companions who share their destination and speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// Probability that an arrival is a group rather than a single pedestrian, 0..1.
    pub fraction: f64,
    /// Smallest and largest group size (≥ 2).
    pub size: [u32; 2],
}

/// One pedestrian flow.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FlowSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    pub origin: RegionSpec,
    pub destination: RegionSpec,
    /// Poisson arrivals per minute at the origin (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_per_min: Option<f64>,
    /// Pedestrians already walking at t = 0, placed at random free points of `initial_region`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_count: Option<u32>,
    /// Where the initial pedestrians are placed (default: the origin; must be a `rect`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_region: Option<RegionSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedSpec>,
    /// Body radius, metres (default 0.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<GroupSpec>,
    /// Stops on the way: some arrivals stop at a spot for a while (a bench, a shop window, a
    /// meeting point) and then walk on to their destination (default: nobody stops).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dwell: Option<DwellSpec>,
    /// Stop-and-go: short pauses wherever the walker happens to be (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pauses: Option<PauseSpec>,
    /// Arrivals in bursts (people off a tram, out of a lecture) instead of one at a time
    /// (default: none, plain Poisson arrivals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bursts: Option<BurstSpec>,
}

/// Bursty arrivals: the flow's Poisson events come at `rate_per_min / mean_size`, and each
/// brings a burst of arrivals (lone walkers or walking groups, as `groups` draws them) whose
/// size is geometric with mean `mean_size`, spread uniformly over `within_s` after the event.
/// The mean arrival rate stays `rate_per_min`; the count of people in view varies more.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BurstSpec {
    /// Mean arrivals per burst, 1 ≤ m ≤ 20 (1: plain Poisson arrivals).
    pub mean_size: f64,
    /// Time over which a burst's arrivals spread, s (default 5; with `arrival_waves`, seconds
    /// of the waves' clock, so a burst arriving on a wave of factor m spreads over `within_s / m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub within_s: Option<f64>,
}

/// Waves of arrivals shared by every flow (a tram stopping, a lecture ending, traffic lights
/// changing): all arrival rates are multiplied by one factor m(t) of mean 1, so the mean rates
/// stay the flows' and the count of people in view varies more, over the whole view at once
/// (unlike a flow's `bursts`, which bring people along one route together). Give one of two
/// shapes: `sd`, log-normal waves, m = exp(sd·x(t) − sd²/2) with x a stationary
/// Ornstein–Uhlenbeck process of unit spread and correlation time `tau_s`; or `on_share`,
/// on/off waves, m = 1/on_share while on and 0 while off, switching as a two-state Markov
/// process that is on for that share of the time and whose correlation time is `tau_s` (lulls
/// with nobody arriving, then arrivals at a steady, higher rate). Every arrival, bursts'
/// included, runs on the clock t' = ∫ m dt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArrivalWavesSpec {
    /// Log-normal waves: spread of the log arrival rate, 0 ≤ sd ≤ 2 (0: steady rates). Not
    /// with `on_share`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
    /// On/off waves: the share of the time arrivals are on, 0.1 ≤ share ≤ 1 (1: steady rates).
    /// Not with `sd`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub on_share: Option<f64>,
    /// Correlation time of the waves, s, 1 ≤ τ ≤ 600 (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_s: Option<f64>,
}

/// Stopping at a spot on the way. A walking group decides, picks and stays as one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DwellSpec {
    /// Probability that an arrival (a lone walker or a whole group) stops, 0..1.
    pub fraction: f64,
    /// Where they stop, points [x, y] in metres; each stopping arrival picks one at random.
    pub spots: Vec<[f64; 2]>,
    /// A walker stops on entering the square of this half-side around its spot, metres
    /// (default 0.75), so stoppers spread out instead of queueing for one point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spread_m: Option<f64>,
    /// Shortest and longest stay [min, max], s, drawn log-uniformly between them.
    pub duration_s: [f64; 2],
}

/// Short pauses while walking (looking around, a phone call), at Poisson times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PauseSpec {
    /// Pauses per minute of walking (a walking group pauses together).
    pub rate_per_min: f64,
    /// Shortest and longest pause [min, max], s, drawn log-uniformly between them.
    pub duration_s: [f64; 2],
}

/// People standing still around a point for the whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StandingGroupSpec {
    pub center: [f64; 2],
    /// Number of people (≥ 1).
    pub count: u32,
    /// They stand on a circle of this radius around `center`, metres (default 0.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spread_m: Option<f64>,
    /// Body radius, metres (default 0.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
}

/// Social-force parameters (Helbing & Molnár 1995 defaults in brackets).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SocialForceSpec {
    /// Relaxation time of the driving term, s [0.5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_s: Option<f64>,
    /// Speed cap as a multiple of the desired speed [1.3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_max_factor: Option<f64>,
    /// Pedestrian repulsion strength V0, m²/s² [2.1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ped_v0_m2_s2: Option<f64>,
    /// Pedestrian repulsion range σ, m [0.3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ped_sigma_m: Option<f64>,
    /// Look-ahead of the elliptical potential (the other's step v·Δt), s [2.0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ped_step_s: Option<f64>,
    /// Obstacle repulsion strength U0, m²/s² [10].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_u0_m2_s2: Option<f64>,
    /// Obstacle repulsion range R, m [0.2].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_r_m: Option<f64>,
    /// Field of view, degrees [200].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov_deg: Option<f64>,
    /// Weight of pedestrian repulsion from outside the field of view [0.5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov_outside_weight: Option<f64>,
    /// Pull of a walking-group member back towards the group's centroid, m/s² (an extension
    /// after Moussaïd et al. 2010; 0 switches it off) [1.0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group_cohesion_m_s2: Option<f64>,
    /// A standing agent (standing group, dwelling or pausing walker) pushed less than this far
    /// from its spot stays where it is instead of being pulled back, m [0.3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_slack_m: Option<f64>,
    /// Pedestrian, obstacle and group pushes on a standing agent are ignored up to this
    /// strength (a dead zone, so standing people do not dither), m/s² [1.5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_push_m_s2: Option<f64>,
    /// The overlap bound: after each physics step overlapping bodies are pushed apart (a
    /// position projection, `sim::contact`), so they do not interpenetrate under a dense
    /// crowd's pushing [false].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub separate_bodies: Option<bool>,
    /// Anticipatory avoidance (the power law of Karamouzas et al. 2014): strength k of the
    /// time-to-collision energy k/τ²·exp(−τ/τ0), m²/s²; 0 switches it off (only the elliptical
    /// repulsion then) [0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anticipation_k_m2_s2: Option<f64>,
    /// Time scale τ0 of the anticipation's exponential cut-off, s [3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anticipation_t0_s: Option<f64>,
    /// Collisions further ahead than this are not anticipated, s [4].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anticipation_horizon_s: Option<f64>,
    /// Neighbours farther than this are not anticipated, m (at least the elliptical
    /// repulsion's 2.5 m cut-off) [5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anticipation_range_m: Option<f64>,
    /// Cap on one neighbour's anticipation acceleration, m/s² [5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anticipation_max_m_s2: Option<f64>,
    /// Wandering: stationary spread of a smooth drift of each walker's desired direction off
    /// its shortest path (with `wander_turns`: the spread of each re-aim), degrees (real paths
    /// bend; `sim::wander`); 0 switches it off [0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wander_deg: Option<f64>,
    /// Correlation time of the drift (by turns: the mean time between turns), s [4].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wander_tau_s: Option<f64>,
    /// Wandering by turns: each walker holds a heading and walks straight along it, re-aiming
    /// at random times (on average every `wander_tau_s`) at its route's direction turned by a
    /// draw of spread `wander_deg`, or at once when the held heading is more than 45° off its
    /// route; a walking group re-aims together. Needs `wander_deg` > 0. Paths run straight and
    /// turn now and then instead of bending at every step (`sim::wander`) [false].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wander_turns: Option<bool>,
}

/// Simulation timing.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Physics and social-force step, s [0.04].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    /// Simulated but not recorded time before the recording starts, s [0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warmup_s: Option<f64>,
    /// Recorded time, s [300].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Sampling step of the written tracks, s; a whole number of `dt_s` [0.4].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub record_step_s: Option<f64>,
    /// A pedestrian who has moved less than 0.5 m in this long is counted as stuck, s [20].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stuck_after_s: Option<f64>,
    /// Annotation noise: a normal error of this standard deviation per coordinate is added to
    /// every written position of a walking pedestrian (not of someone standing, whose annotated
    /// position stays put in the real data; not to the simulated state), m [0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_noise_m: Option<f64>,
    /// Walker-to-walker spread of the annotation noise: each walker's noise is scaled by
    /// `exp(s·z − s²)`, `z` a standard normal drawn once per walker, so the mean noise variance
    /// stays `position_noise_m²` while some tracks come out clean and some rough, as in the
    /// hand-clicked BIWI recordings (real eth's per-track median acceleration varies twice as
    /// much between tracks as one noise level gives); needs `position_noise_m` > 0 [0].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_noise_spread: Option<f64>,
}

/// Split fractions of the recorded time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SplitSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test: Option<f64>,
}

/// The prediction protocol.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProtocolSpec {
    /// Observed steps [8].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obs: Option<usize>,
    /// Predicted steps [12].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pred: Option<usize>,
}

/// The JSON Schema of the scenario format, pretty-printed with a final newline (the text of
/// `scenarios/scenario.schema.json`).
pub fn schema_json() -> String {
    let schema = schemars::schema_for!(ScenarioSpec);
    let mut s = serde_json::to_string_pretty(&schema).unwrap_or_default();
    s.push('\n');
    s
}
