//! Scenario files (stage: `scenarios/<name>.json` → [`Scenario`]).
//!
//! [`spec`] holds the raw serde types (`deny_unknown_fields`); [`load_scenario`] parses them
//! (serde_json's line and column on a syntax or type error) and [`validate`] checks every field,
//! collecting all problems (field path, value, expected) before failing. The simulator only ever
//! sees a validated [`Scenario`].

pub mod limits;
pub mod spec;
mod validate;

use std::path::{Path, PathBuf};

pub use limits::Limits;
pub use spec::{ScenarioSpec, schema_json};
pub use validate::validate;

use crate::data::Protocol;
use crate::error::InvalidFile;
use crate::geometry::{Obstacle, Point};

/// Errors from reading a scenario file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The OS error is printed once, in the message (it is not also the error's source).
    #[error("{path}: cannot read: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    #[error("{path}: line {line}, column {column}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error(transparent)]
    Invalid(#[from] InvalidFile),
}

/// The real ETH/UCY scenes a scenario can be paired with.
pub const REAL_SCENES: [&str; 5] = ["eth", "hotel", "univ", "zara1", "zara2"];

/// An axis-aligned rectangle `[min_x, min_y, max_x, max_y]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub min: Point,
    pub max: Point,
}

impl Rect {
    pub fn contains(&self, p: Point) -> bool {
        p[0] >= self.min[0] && p[0] <= self.max[0] && p[1] >= self.min[1] && p[1] <= self.max[1]
    }
    pub fn center(&self) -> Point {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        ]
    }
}

/// A validated origin or destination.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    Rect(Rect),
    /// The door of a shop entrance: index into `Scenario::obstacles`, its centre and width.
    Door {
        obstacle: usize,
        center: Point,
        width_m: f64,
    },
}

impl Region {
    /// Whether a pedestrian at `p` has arrived (inside the rectangle; within half the door width
    /// of the door centre).
    pub fn reached(&self, p: Point) -> bool {
        match self {
            Region::Rect(r) => r.contains(p),
            Region::Door {
                center, width_m, ..
            } => {
                let d = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
                d <= 0.5 * width_m
            }
        }
    }
}

/// Walking groups of a flow.
#[derive(Debug, Clone, PartialEq)]
pub struct Groups {
    pub fraction: f64,
    pub min_size: u32,
    pub max_size: u32,
}

/// A validated pedestrian flow.
#[derive(Debug, Clone, PartialEq)]
pub struct Flow {
    pub label: String,
    pub origin: Region,
    pub destination: Region,
    pub rate_per_min: f64,
    pub initial_count: u32,
    pub initial_region: Rect,
    pub speed_mean_m_s: f64,
    pub speed_std_m_s: f64,
    pub radius_m: f64,
    pub groups: Option<Groups>,
    pub dwell: Option<Dwell>,
    pub pauses: Option<Pauses>,
    pub bursts: Option<Bursts>,
}

impl Flow {
    /// The dwell spots' squares (none without `dwell`).
    pub fn dwell_spots(&self) -> &[Rect] {
        self.dwell.as_ref().map_or(&[], |d| &d.spots)
    }
}

/// Stops at spots on the way, validated (see `spec::DwellSpec`).
#[derive(Debug, Clone, PartialEq)]
pub struct Dwell {
    pub fraction: f64,
    /// Each spot as the square region whose entering starts the stay.
    pub spots: Vec<Rect>,
    pub min_s: f64,
    pub max_s: f64,
}

/// Stop-and-go pauses, validated (see `spec::PauseSpec`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pauses {
    pub rate_per_min: f64,
    pub min_s: f64,
    pub max_s: f64,
}

/// Bursty arrivals, validated (see `spec::BurstSpec`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bursts {
    pub mean_size: f64,
    pub within_s: f64,
}

/// Scene-wide waves of arrivals, validated (see `spec::ArrivalWavesSpec`); only present with
/// `sd > 0` or an `on_share` below 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArrivalWaves {
    pub shape: WaveShape,
    pub tau_s: f64,
}

/// How the arrival rates' common factor varies ([`crate::sim::waves`]). Serialized as its one
/// key, `{"sd": …}` or `{"on_share": …}`, as in `arrival_waves`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum WaveShape {
    /// `exp(sd·x − sd²/2)`, `x` an Ornstein–Uhlenbeck process.
    LogNormal { sd: f64 },
    /// `1/on_share` while on, 0 while off: a two-state Markov process on a share `on_share` of
    /// the time.
    OnOff { on_share: f64 },
}

/// People standing still around a point.
#[derive(Debug, Clone, PartialEq)]
pub struct StandingGroup {
    pub center: Point,
    pub count: u32,
    pub spread_m: f64,
    pub radius_m: f64,
}

/// Social-force parameters, validated (see `spec::SocialForceSpec` for meaning and defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocialForce {
    pub tau_s: f64,
    pub v_max_factor: f64,
    pub ped_v0_m2_s2: f64,
    pub ped_sigma_m: f64,
    pub ped_step_s: f64,
    pub obstacle_u0_m2_s2: f64,
    pub obstacle_r_m: f64,
    pub fov_deg: f64,
    pub fov_outside_weight: f64,
    pub group_cohesion_m_s2: f64,
    pub hold_slack_m: f64,
    pub hold_push_m_s2: f64,
    /// Push overlapping bodies apart after each step ([`crate::sim::contact`]).
    pub separate_bodies: bool,
    /// Anticipatory avoidance ([`crate::sim::forces::anticipation`]); `k = 0`: off.
    pub anticipation_k_m2_s2: f64,
    pub anticipation_t0_s: f64,
    pub anticipation_horizon_s: f64,
    pub anticipation_range_m: f64,
    pub anticipation_max_m_s2: f64,
    /// Stationary spread of a walker's smooth drift off its shortest path (by turns: of each
    /// re-aim), degrees ([`crate::sim::wander`]); 0: off.
    pub wander_deg: f64,
    /// Correlation time of the drift (by turns: the mean time between turns), s.
    pub wander_tau_s: f64,
    /// Wandering by turns: a held heading, re-aimed at random times, instead of the smooth
    /// drift ([`crate::sim::wander::WanderStep::turns`]).
    pub wander_turns: bool,
}

impl Default for SocialForce {
    /// Helbing & Molnár (1995), as DESIGN.md lists them.
    fn default() -> Self {
        SocialForce {
            tau_s: 0.5,
            v_max_factor: 1.3,
            ped_v0_m2_s2: 2.1,
            ped_sigma_m: 0.3,
            ped_step_s: 2.0,
            obstacle_u0_m2_s2: 10.0,
            obstacle_r_m: 0.2,
            fov_deg: 200.0,
            fov_outside_weight: 0.5,
            group_cohesion_m_s2: 1.0,
            hold_slack_m: 0.3,
            hold_push_m_s2: 1.5,
            separate_bodies: false,
            anticipation_k_m2_s2: 0.0,
            anticipation_t0_s: 3.0,
            anticipation_horizon_s: 4.0,
            anticipation_range_m: 5.0,
            anticipation_max_m_s2: 5.0,
            wander_deg: 0.0,
            wander_tau_s: 4.0,
            wander_turns: false,
        }
    }
}

/// Simulation timing, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub dt_s: f64,
    pub warmup_s: f64,
    pub duration_s: f64,
    pub record_step_s: f64,
    /// Simulation steps per recorded sample (`record_step_s / dt_s`, a whole number).
    pub steps_per_record: u32,
    pub stuck_after_s: f64,
    /// Standard deviation of the annotation noise on written walking positions, m.
    pub position_noise_m: f64,
    /// Log-spread of each walker's noise scale (0: every walker the same), see
    /// [`spec::SimulationSpec::position_noise_spread`].
    pub position_noise_spread: f64,
}

/// Fractions of the recorded time per split part; they sum to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    pub train: f64,
    pub val: f64,
    pub test: f64,
}

/// A validated scenario: everything the simulator needs.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub seed: u64,
    pub bounds: Rect,
    pub real: Option<String>,
    pub obstacles: Vec<Obstacle>,
    /// The obstacles as written (for the dataset's obstacle file).
    pub obstacle_specs: Vec<crate::geometry::ObstacleSpec>,
    pub flows: Vec<Flow>,
    pub standing_groups: Vec<StandingGroup>,
    pub arrival_waves: Option<ArrivalWaves>,
    pub social_force: SocialForce,
    pub timing: Timing,
    pub split: Split,
    pub protocol: Protocol,
    /// SHA-256 of the scenario file's bytes (hex).
    pub sha256: String,
    /// Where it was read from.
    pub path: PathBuf,
}

impl Scenario {
    /// Another draw of the same crowd: the scenario at `seed`, named `<name>_seed<seed>` so that
    /// its dataset and training runs are filed apart from the scenario's own draw (`bench run
    /// --seeds`). Its SHA-256 stays the file's, and the dataset card records the seed beside it
    /// (checked by `pipeline::simulate::is_current`). At the scenario's own seed it is the
    /// scenario unchanged.
    pub fn with_seed(&self, seed: u64) -> Scenario {
        if seed == self.seed {
            return self.clone();
        }
        Scenario {
            name: format!("{}_seed{seed}", self.name),
            seed,
            ..self.clone()
        }
    }
}

/// The default [`Limits`], or none with `--allow-large`.
pub fn limits_of(allow_large: bool) -> Limits {
    if allow_large {
        Limits::none()
    } else {
        Limits::default()
    }
}

/// Reads, parses and validates a scenario file, within the default [`Limits`].
pub fn load_scenario(path: &Path) -> Result<Scenario, ScenarioError> {
    load_scenario_with(path, &Limits::default())
}

/// Reads, parses and validates a scenario file; its estimated cost must be within `limits`.
pub fn load_scenario_with(path: &Path, limits: &Limits) -> Result<Scenario, ScenarioError> {
    let bytes = std::fs::read(path).map_err(|cause| ScenarioError::Io {
        path: path.to_path_buf(),
        cause,
    })?;
    parse_scenario_with(path, &bytes, limits)
}

/// Parses and validates scenario bytes read from `path`, within the default [`Limits`].
pub fn parse_scenario(path: &Path, bytes: &[u8]) -> Result<Scenario, ScenarioError> {
    parse_scenario_with(path, bytes, &Limits::default())
}

/// Parses and validates scenario bytes read from `path`; every field problem, explicit
/// `null` and exceeded limit is reported at once.
pub fn parse_scenario_with(
    path: &Path,
    bytes: &[u8],
    limits: &Limits,
) -> Result<Scenario, ScenarioError> {
    let parse_error = |e: serde_json::Error| ScenarioError::Parse {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: crate::error::json_message(&e),
    };
    let spec: ScenarioSpec = serde_json::from_slice(bytes).map_err(parse_error)?;
    // serde reads `"duration_s": null` as a missing field, i.e. the default: a user who wrote
    // null meant something else, so it is refused rather than silently defaulted.
    let value: serde_json::Value = serde_json::from_slice(bytes).map_err(parse_error)?;
    let mut problems = Vec::new();
    explicit_nulls("", &value, &mut problems);
    let mut s = match validate(&spec) {
        Ok(s) if problems.is_empty() => s,
        Ok(_) => return Err(InvalidFile::new(path, problems).into()),
        Err(p) => {
            problems.extend(p);
            return Err(InvalidFile::new(path, problems).into());
        }
    };
    let over = limits::check(&limits::estimate(&s), limits);
    if !over.is_empty() {
        return Err(InvalidFile::new(path, over).into());
    }
    s.sha256 = crate::data::ethucy::sha256_hex(bytes);
    s.path = path.to_path_buf();
    Ok(s)
}

/// A problem for every `null` in `v` (field path `at`).
fn explicit_nulls(at: &str, v: &serde_json::Value, problems: &mut Vec<crate::error::Problem>) {
    use serde_json::Value;
    match v {
        Value::Null => problems.push(crate::error::Problem::new(
            if at.is_empty() { "(file)" } else { at },
            "null",
            "a value, or the field left out for its default (null is not a default)",
        )),
        Value::Object(m) => {
            for (k, x) in m {
                let sub = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                explicit_nulls(&sub, x, problems);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                explicit_nulls(&format!("{at}[{i}]"), x, problems);
            }
        }
        _ => {}
    }
}
