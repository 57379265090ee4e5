//! The simulator: hand-checkable micro-scenes, routing around obstacles, doors, the frozen-state
//! step, bit-exact determinism, blow-up handling and the written dataset.

use std::path::{Path, PathBuf};
use std::process::Command;

use crowdbench::data::{Dataset, Part, windows_of};
use crowdbench::scenario::{Scenario, load_scenario, parse_scenario};
use crowdbench::sim::dataset::{dataset_files, write_dataset};
use crowdbench::sim::steer::{AgentState, Env, Grid, desired_velocities};
use crowdbench::sim::{SimError, simulate};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene(text: &str) -> Scenario {
    parse_scenario(Path::new("micro.json"), text.as_bytes()).unwrap_or_else(|e| panic!("{e}"))
}

fn run(sc: &Scenario) -> crowdbench::sim::SimOutput {
    simulate(sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

/// One pedestrian from a 1 m strip on the west to one on the east of a 20 m × 6 m street.
fn corridor(obstacles: &str, extra: &str) -> String {
    format!(
        r#"{{"name": "micro", "seed": 1,
        "bounds": {{"min": [0, 0], "max": [20, 6]}},
        "obstacles": [{obstacles}],
        "flows": [{{"origin": {{"rect": [0.5, 2.9, 0.6, 3.1]}}, "destination": {{"rect": [19, 0, 20, 6]}},
                   "initial_count": 1, "speed": {{"mean_m_s": 1.3, "std_m_s": 0}}{extra}}}],
        "simulation": {{"duration_s": 30, "stuck_after_s": 10}}}}"#
    )
}

#[test]
fn lone_walker_walks_at_desired_speed() {
    // No obstacles, nobody else: the driving term holds the speed at v0 = 1.3 m/s exactly (the
    // walker starts at v0 towards its waypoint), so every 0.4 s sample moves 0.52 m.
    let out = run(&scene(&corridor("", "")));
    assert_eq!(
        (out.stats.spawned, out.stats.finished, out.stats.stuck),
        (1, 1, 0)
    );
    let s = &out.speed;
    println!("speed {s:?}");
    assert!(s.samples >= 30);
    assert!((s.percentiles_m_s[0] - 1.3).abs() < 0.01 && (s.percentiles_m_s[4] - 1.3).abs() < 0.01);
}

#[test]
fn goal_behind_a_bench_is_reached_around_it() {
    // A 4 m bench straight across the walker's line (x = 10, y 1..5): the straight line is
    // blocked; the floor field routes around an end.
    let bench = r#"{"kind": "bench", "center": [10, 3], "size_m": [4, 0.5], "angle_deg": 90}"#;
    let sc = scene(&corridor(bench, ""));
    let out = run(&sc);
    println!("{:?}", out.stats);
    assert_eq!((out.stats.finished, out.stats.stuck), (1, 0));
    assert_eq!(out.stats.obstacle_penetrations, 0);
    // It passed the bench beyond one of its ends (|y − 3| > 2 + body radius).
    let at_bench: Vec<f64> = out
        .recording
        .rows
        .iter()
        .filter(|r| (r.x - 10.0).abs() < 0.3)
        .map(|r| r.y)
        .collect();
    assert!(
        !at_bench.is_empty() && at_bench.iter().all(|y| (y - 3.0).abs() > 2.2),
        "{at_bench:?}"
    );
}

#[test]
fn goal_across_a_building_is_reached_around_it() {
    // A non-convex (U-shaped) building open towards the walker: walking straight in is a dead
    // end; the walker must go round the outside.
    let building = r#"{"kind": "building", "points": [[8, 0.8], [12, 0.8], [12, 5.2], [8, 5.2], [8, 4.4], [11.2, 4.4], [11.2, 1.6], [8, 1.6]]}"#;
    let out = run(&scene(&corridor(building, "")));
    println!("{:?}", out.stats);
    assert_eq!((out.stats.finished, out.stats.stuck), (1, 0));
    assert_eq!(out.stats.obstacle_penetrations, 0);
}

#[test]
fn shop_door_is_origin_and_destination() {
    let text = r#"{"name": "shop", "seed": 2,
      "bounds": {"min": [0, 0], "max": [12, 8]},
      "obstacles": [{"kind": "shop_entrance", "label": "shop", "closed": true,
                     "points": [[2, 5], [10, 5], [10, 8], [2, 8]], "door_at_m": 4, "door_width_m": 1.5}],
      "flows": [
        {"origin": {"rect": [0, 0, 1, 4]}, "destination": {"door": "shop"}, "rate_per_min": 12},
        {"origin": {"door": "shop"}, "destination": {"rect": [11, 0, 12, 4]}, "rate_per_min": 12}
      ],
      "simulation": {"duration_s": 120}}"#;
    let out = run(&scene(text));
    println!("{:?}", out.stats);
    // Both flows moved people: at 12 + 12 per minute over 2 minutes, ~48 arrivals.
    assert!(out.stats.spawned >= 30, "{:?}", out.stats);
    assert!(out.stats.finished >= 25, "{:?}", out.stats);
    assert_eq!((out.stats.stuck, out.stats.obstacle_penetrations), (0, 0));
    // People stepping out of the door start there: some track begins within 0.3 m of (6, 5).
    let starts_at_door = out.recording.tracks().values().any(|t| {
        let p = t[0].1;
        ((p[0] - 6.0).powi(2) + (p[1] - 5.0).powi(2)).sqrt() < 0.6
    });
    assert!(starts_at_door);
}

fn some_agents() -> (Env, Vec<AgentState>) {
    let sc = load_scenario(&root().join("scenarios/stress/plaza_n50.json")).unwrap();
    let fields: Vec<_> = sc
        .flows
        .iter()
        .map(|f| (f.destination.clone(), f.radius_m))
        .collect();
    let env = Env::new(sc.social_force, &sc.bounds, sc.obstacles.clone(), &fields);
    // 60 agents on a jittered lattice around the central bench and lamp posts.
    let agents = (0..60)
        .map(|k| {
            let (i, j) = ((k % 10) as f64, (k / 10) as f64);
            let pos = [11.0 + 0.8 * i + 0.1 * j, 7.0 + 0.9 * j + 0.05 * i];
            AgentState {
                id: 1000 - 7 * k as i64,
                pos,
                vel: [if k % 2 == 0 { 1.2 } else { -1.1 }, 0.1 * j - 0.2],
                radius: 0.2,
                v0: 1.3,
                field: Some(k % 2),
                home: pos,
                group: (k % 7 == 0) as u32 * (1 + k as u32 / 20),
                wander_rad: 0.0,
            }
        })
        .collect();
    (env, agents)
}

#[test]
fn agent_order_does_not_change_the_step() {
    let (env, agents) = some_agents();
    let mut grid = Grid::default();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let ma = desired_velocities(&agents, &env, 0.04, &mut grid, &mut a);
    let mut shuffled = agents.clone();
    shuffled.reverse();
    shuffled.swap(3, 40);
    let mb = desired_velocities(&shuffled, &env, 0.04, &mut grid, &mut b);
    assert_eq!(ma, mb);
    for (s, v) in shuffled.iter().zip(&b) {
        let k = agents.iter().position(|x| x.id == s.id).unwrap();
        assert_eq!(a[k][0].to_bits(), v[0].to_bits());
        assert_eq!(a[k][1].to_bits(), v[1].to_bits());
    }
    // The agents interact: the step is not just the driving term of each.
    assert!(ma.min_pair_gap_m < 0.6, "{ma:?}");
}

#[test]
fn same_seed_gives_the_same_bytes() {
    let path = root().join("scenarios/hotel_like.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let short = text.replace("\"duration_s\": 3600.0", "\"duration_s\": 60.0");
    assert_ne!(short, text, "the scenario's duration was shortened");
    let sc = parse_scenario(&path, short.as_bytes()).unwrap();
    let a = dataset_files(&sc, &run(&sc));
    let b = dataset_files(&sc, &run(&sc));
    assert_eq!(a.len(), b.len());
    for ((pa, ba), (pb, bb)) in a.iter().zip(&b) {
        assert_eq!(pa, pb);
        assert!(ba == bb, "{} differs between two runs", pa.display());
    }
    let other = parse_scenario(
        &path,
        short.replace("\"seed\": 7", "\"seed\": 8").as_bytes(),
    )
    .unwrap();
    let c = dataset_files(&other, &run(&other));
    let test_file = |f: &[(PathBuf, Vec<u8>)]| {
        f.iter()
            .find(|(p, _)| p.ends_with("hotel_like.txt"))
            .unwrap()
            .1
            .clone()
    };
    assert_ne!(
        test_file(&a),
        test_file(&c),
        "another seed gives other tracks"
    );
}

#[test]
fn shipped_scenes_never_penetrate_obstacles() {
    for name in [
        "hotel_like",
        "zara_like",
        "eth_like",
        "univ_like",
        "stress/density_3_dense",
        "stress/plaza_n200",
    ] {
        let sc = load_scenario(&root().join(format!("scenarios/{name}.json"))).unwrap();
        let out = run(&sc);
        let s = &out.stats;
        println!("{name}: {s:?}");
        assert_eq!(s.obstacle_penetrations, 0, "{name}");
        assert!(s.min_clearance_m.unwrap_or(1.0) > -0.01, "{name}");
        // The calibrated scenes' crowds can block a walker for 20 s at a dwell spot (then it
        // is taken out and counted): zara_like 15 of 1827, univ_like 6 of 8165 (2026-12-17).
        assert!(s.stuck * 50 <= s.spawned, "{name}: {s:?}");
        // Independent check on the written tracks: no 0.4 s step of a (0.2 − 0.02) m disc
        // touches an obstacle (parry2d swept disc).
        for track in out.recording.tracks().values() {
            for w in track.windows(2) {
                for o in &sc.obstacles {
                    assert!(
                        !o.swept_disc_hits(w[0].1, w[1].1, 0.18),
                        "{name}: step {:?} → {:?} hits {}",
                        w[0],
                        w[1],
                        o.label
                    );
                }
            }
        }
    }
}

#[test]
fn blowup_names_agent_and_time() {
    // V0/σ overflows to infinity and exp(−b/σ) underflows to 0: the repulsion is NaN as soon as two
    // pedestrians are within range, which the run must catch rather than record. Such forces are
    // refused on entry now, so the values are set past validation.
    let text = corridor("", "").replace(
        "\"initial_count\": 1",
        "\"initial_count\": 2, \"initial_region\": {\"rect\": [0.5, 2, 1.5, 4]}",
    );
    let mut sc = scene(&text);
    sc.social_force.ped_v0_m2_s2 = 1e308;
    sc.social_force.ped_sigma_m = 1e-300;
    match simulate(&sc, &mut |_, _| {}) {
        Err(SimError::Blowup {
            agent,
            time_s,
            what,
        }) => {
            assert!(agent == 1 || agent == 2, "agent {agent}");
            assert!(time_s > 0.0 && time_s < 1.0, "t {time_s}");
            println!("{what}");
        }
        other => panic!("expected a blow-up, got {:?}", other.err()),
    }
    // In a file, the same forces are bad input: exit 2, the fields named.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("micro.json");
    let extreme = text.replacen(
        "\"simulation\"",
        "\"social_force\": {\"ped_v0_m2_s2\": 1e308, \"ped_sigma_m\": 1e-300}, \"simulation\"",
        1,
    );
    std::fs::write(&f, &extreme).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["validate".as_ref(), f.as_os_str()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("social_force.ped_v0_m2_s2") && err.contains("social_force.ped_sigma_m"),
        "{err}"
    );
}

/// Three walkers shut in a walled box: nobody can walk, so the run's own counts are impossible.
pub fn trapped_scene() -> String {
    r#"{"name": "boxed", "seed": 1,
     "bounds": {"min": [0, 0], "max": [20, 6]},
     "obstacles": [{"kind": "wall", "points": [[0.2, 2.0], [2.6, 2.0], [2.6, 4.0], [0.2, 4.0], [0.2, 2.0]]}],
     "flows": [{"origin": {"rect": [0.9, 2.5, 1.9, 3.5]}, "destination": {"rect": [19, 0, 20, 6]},
                "initial_count": 3, "speed": {"mean_m_s": 1.3, "std_m_s": 0}}],
     "simulation": {"duration_s": 30, "stuck_after_s": 100}}"#
        .to_string()
}

#[test]
fn a_frozen_crowd_fails_the_run_and_writes_nothing() {
    // Before: a crowd that never moved was written as a dataset with exit 0.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("boxed.json");
    std::fs::write(&f, trapped_scene()).unwrap();
    let ds = dir.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_bench"))
        .arg("simulate")
        .arg(&f)
        .arg("--out")
        .arg(&ds)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the crowd froze") && err.contains("boxed.json"),
        "{err}"
    );
    assert!(!ds.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary directory left"
    );
}

#[test]
fn dataset_loads_like_eth_ucy_and_cvm_scores_it() {
    let path = root().join("scenarios/zara_like.json");
    let full = std::fs::read_to_string(&path).unwrap();
    let text = full.replace("\"duration_s\": 3600.0", "\"duration_s\": 200.0");
    assert_ne!(text, full, "zara_like's duration is shortened");
    let sc = parse_scenario(&path, text.as_bytes()).unwrap();
    let out = run(&sc);
    let dir = tempfile::tempdir().unwrap();
    let ds_dir = dir.path().join("zara_like");
    write_dataset(&ds_dir, &sc, &out).unwrap();
    let ds = Dataset::open_dir(&ds_dir).unwrap();
    assert_eq!(ds.scenes(), vec!["zara_like".to_string()]);
    let mut frames = Vec::new();
    for part in [Part::Train, Part::Val, Part::Test] {
        let recs = ds.load("zara_like", part).unwrap();
        assert_eq!(recs.len(), 1);
        assert_eq!(
            recs[0].obstacles.len(),
            sc.obstacles.len(),
            "the camera's obstacles come along"
        );
        assert!(!sc.obstacles.is_empty());
        let f = recs[0].frames();
        frames.push((f[0], *f.last().unwrap()));
    }
    // Split by time, 0.7 / 0.1 / 0.2 of 500 samples: train frames 0..3490, val 3500..3990,
    // test 4000..4990.
    assert!(
        frames[0].1 < frames[1].0 && frames[1].1 < frames[2].0,
        "{frames:?}"
    );
    assert_eq!((frames[0].0, frames[2].1), (0, 4990));
    assert!(frames[1].0 >= 3500 && frames[2].0 >= 4000, "{frames:?}");
    let test = ds.load("zara_like", Part::Test).unwrap();
    let windows = windows_of(&test, &sc.protocol);
    assert!(windows.len() > 10, "{} windows", windows.len());
    let card: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ds_dir.join("dataset.json")).unwrap())
            .unwrap();
    assert_eq!(card["provenance"]["scenario_sha256"], sc.sha256.as_str());
    assert_eq!(card["provenance"]["seed"], sc.seed);
    assert_eq!(
        card["provenance"]["simulator_revision"],
        crowdbench::sim::REVISION
    );
    // The cache of `bench run` takes it for this scenario's dataset, and not once the card
    // names another revision of the simulator (or none, as cards written before it did).
    assert!(crowdbench::pipeline::simulate::is_current(&ds_dir, &sc));
    let mut stale = card.clone();
    stale["provenance"]["simulator_revision"] = serde_json::json!(0);
    let card_path = ds_dir.join("dataset.json");
    let original = std::fs::read(&card_path).unwrap();
    std::fs::write(&card_path, serde_json::to_vec_pretty(&stale).unwrap()).unwrap();
    assert!(!crowdbench::pipeline::simulate::is_current(&ds_dir, &sc));
    std::fs::write(&card_path, &original).unwrap();
    assert_eq!(card["statistics"]["run"]["obstacle_penetrations"], 0);
    let eval = Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--model", "cvm", "--dataset"])
        .arg(&ds_dir)
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&eval.stdout);
    assert_eq!(
        eval.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    let row = table.lines().find(|l| l.starts_with("cvm")).unwrap();
    let n: usize = row.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert_eq!(n, windows.len(), "{table}");
}

#[test]
fn walker_who_cannot_reach_the_goal_is_counted_stuck() {
    // The destination lies inside a closed box of walls (no door): the walker presses against the
    // wall, moves less than 0.5 m in 10 s (`stuck_after_s`), and is removed and counted.
    let walls = r#"{"kind": "wall", "points": [[14, 1], [18, 1], [18, 5], [14, 5], [14, 1]]}"#;
    let text = corridor(walls, "").replace("[19, 0, 20, 6]", "[15, 2, 17, 4]");
    let out = run(&scene(&text));
    println!("{:?}", out.stats);
    assert_eq!(
        (out.stats.spawned, out.stats.finished, out.stats.stuck),
        (1, 0, 1)
    );
    assert_eq!(out.stats.obstacle_penetrations, 0);
    assert_eq!(out.stats.unreachable_flows, vec!["flow0".to_string()]);
    // A reachable goal is not flagged.
    assert!(
        run(&scene(&corridor("", "")))
            .stats
            .unreachable_flows
            .is_empty()
    );
    // Nor is an origin whose centre is inside a bench but whose rest is walkable (calibrated
    // origins can straddle a wall: zara_like's shop door was flagged so, and its walkers
    // arrived): the walker spawned beside the bench arrives.
    let bench = r#"{"kind": "bench", "center": [1, 3], "size_m": [0.6, 1.2], "angle_deg": 0}"#;
    let text = corridor(bench, "").replace("[0.5, 2.9, 0.6, 3.1]", "[0.5, 1, 1.5, 5]");
    let out = run(&scene(&text));
    assert!(out.stats.unreachable_flows.is_empty(), "{:?}", out.stats);
    assert_eq!((out.stats.finished, out.stats.stuck), (1, 0));
}

#[test]
fn two_processes_write_the_same_dataset_bytes() {
    // Across processes (hash seeds, allocation addresses differ), not only within one.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/univ_like.json"))
        .unwrap()
        .replace("\"duration_s\": 300", "\"duration_s\": 40");
    let f = dir.path().join("univ_like.json");
    std::fs::write(&f, text).unwrap();
    let mut trees = Vec::new();
    for k in 0..2 {
        let out_dir = dir.path().join(format!("run{k}"));
        let out = Command::new(env!("CARGO_BIN_EXE_bench"))
            .arg("simulate")
            .arg(&f)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{err}");
        // stderr is a pipe here: the summary, but no progress bar.
        assert!(
            err.contains("agent-steps/s") && !err.contains(" steps ("),
            "{err}"
        );
        let mut files = Vec::new();
        let mut stack = vec![out_dir.clone()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    files.push((
                        p.strip_prefix(&out_dir).unwrap().to_path_buf(),
                        std::fs::read(&p).unwrap(),
                    ));
                }
            }
        }
        files.sort();
        trees.push(files);
    }
    assert_eq!(
        trees[0].len(),
        7,
        "{:?}",
        trees[0].iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (a, b) in trees[0].iter().zip(&trees[1]) {
        assert_eq!(a.0, b.0);
        assert!(
            a.1 == b.1,
            "{} differs between two processes",
            a.0.display()
        );
    }
}

#[test]
fn group_members_are_pulled_towards_their_group() {
    // Three walkers of one group heading east; the third lags 3 m behind the other two (beyond
    // the 2.5 m interaction cutoff). With the group id set, its step gains the cohesion pull
    // towards the centroid (east): 1 m/s² · 0.04 s = 0.04 m/s more eastward speed, capped
    // at 1.3 · v0 = 1.69 m/s, which it stays below.
    let (env, _) = some_agents();
    let walker = |id: i64, x: f64, y: f64, group: u32| AgentState {
        id,
        pos: [x, y],
        vel: [1.0, 0.0],
        radius: 0.2,
        v0: 1.3,
        field: Some(0),
        home: [x, y],
        group,
        wander_rad: 0.0,
    };
    let mut grid = Grid::default();
    let velocities = |group: u32, grid: &mut Grid| {
        let agents = [
            walker(1, 5.0, 3.0, group),
            walker(2, 5.0, 3.6, group),
            walker(3, 2.0, 3.3, group),
        ];
        let mut out = Vec::new();
        desired_velocities(&agents, &env, 0.04, grid, &mut out);
        out
    };
    let alone = velocities(0, &mut grid);
    let grouped = velocities(1, &mut grid);
    let gain = grouped[2][0] - alone[2][0];
    println!(
        "straggler vx alone {} grouped {}",
        alone[2][0], grouped[2][0]
    );
    assert!((gain - 0.04).abs() < 1e-3, "gain {gain}");
}

/// The longest run of consecutive recorded steps slower than 0.1 m/s of each track, seconds.
fn longest_stand_s(out: &crowdbench::sim::SimOutput) -> Vec<f64> {
    let dt = out.recording.dt_s;
    out.recording
        .tracks()
        .values()
        .map(|t| {
            let (mut best, mut run) = (0usize, 0usize);
            for w in t.windows(2) {
                let d = ((w[1].1[0] - w[0].1[0]).powi(2) + (w[1].1[1] - w[0].1[1]).powi(2)).sqrt();
                run = if d / dt < 0.1 { run + 1 } else { 0 };
                best = best.max(run);
            }
            best as f64 * dt
        })
        .collect()
}

#[test]
fn dweller_stops_for_the_drawn_time_and_walks_on() {
    // Every walker stops in the 1.5 m square around (10, 3) for exactly 8 s, then walks on to
    // the east. Coming to rest from 1.3 m/s (τ 0.5 s) takes about 1.3 s of the 8 below
    // 0.1 m/s, so the recorded stand is 8 s less the slowing down.
    let dwell = r#", "dwell": {"fraction": 1, "spots": [[10, 3]], "duration_s": [8, 8]}"#;
    let out = run(&scene(&corridor("", dwell)));
    println!("{:?}", out.stats);
    assert_eq!(
        (out.stats.spawned, out.stats.finished, out.stats.stuck),
        (1, 1, 0)
    );
    assert_eq!((out.stats.dwells, out.stats.pauses), (1, 0));
    let stand = longest_stand_s(&out);
    println!("longest stand {stand:?} s");
    assert!((6.0..=8.4).contains(&stand[0]), "{stand:?}");
    // It stood inside the square, and walked at its speed before and after.
    let track = out.recording.tracks().into_values().next().unwrap();
    let still: Vec<[f64; 2]> = track
        .windows(2)
        .filter(|w| ((w[1].1[0] - w[0].1[0]).abs() + (w[1].1[1] - w[0].1[1]).abs()) < 0.01)
        .map(|w| w[0].1)
        .collect();
    assert!(
        still
            .iter()
            .all(|p| (p[0] - 10.0).abs() < 1.5 && (p[1] - 3.0).abs() < 0.8),
        "{still:?}"
    );
    assert!(
        (out.speed.percentiles_m_s[4] - 1.3).abs() < 0.02,
        "{:?}",
        out.speed
    );
    // Without the dwell the same walker never stands.
    let plain = run(&scene(&corridor("", "")));
    assert_eq!(longest_stand_s(&plain), vec![0.0]);
}

#[test]
fn stop_and_go_walkers_pause_and_arrive() {
    // 30 pauses a minute of walking: the 15 s walk holds several (P(none) ≈ e^−7).
    let pauses = r#", "pauses": {"rate_per_min": 30, "duration_s": [2, 4]}"#;
    let out = run(&scene(&corridor("", pauses)));
    println!("{:?}", out.stats);
    assert_eq!((out.stats.finished, out.stats.stuck), (1, 0));
    assert!(out.stats.pauses >= 1, "{:?}", out.stats);
    let stand = longest_stand_s(&out);
    assert!(stand[0] >= 0.8 && stand[0] <= 4.0, "{stand:?}");
}

#[test]
fn standing_group_holds_still_while_walkers_pass() {
    // Four people stand 0.5 m around (10, 5) while 20 walkers a minute pass 1.5 m from them;
    // every simulation step is recorded (record_step_s = dt_s). Their mutual repulsion and the
    // passers-by's pushes stay inside the dead zone: nobody dithers. With the hold switched
    // off (slack 0, dead zone 0: the drift back to the spot of before) they do move.
    let text = |social: &str| {
        corridor("", "")
            .replace("\"initial_count\": 1", "\"rate_per_min\": 20")
            .replace(
                "\"simulation\": {",
                &format!("{social}\"standing_groups\": [{{\"center\": [10, 5.0], \"count\": 4}}], \"simulation\": {{\"record_step_s\": 0.04, "),
            )
    };
    let worst_step = |text: &str| {
        let out = run(&scene(text));
        println!("{:?}", out.stats);
        assert!(
            out.stats.spawned >= 8 && out.stats.standing == 4,
            "{:?}",
            out.stats
        );
        let tracks = out.recording.tracks();
        let mut worst = 0.0f64;
        for id in 1..=4 {
            for w in tracks[&id].windows(2) {
                let d = ((w[1].1[0] - w[0].1[0]).powi(2) + (w[1].1[1] - w[0].1[1]).powi(2)).sqrt();
                worst = worst.max(d);
            }
        }
        worst
    };
    let held = worst_step(&text(""));
    let loose = worst_step(&text(
        "\"social_force\": {\"hold_slack_m\": 0, \"hold_push_m_s2\": 0}, ",
    ));
    println!("largest step of a standing member: {held} m held, {loose} m without the hold");
    assert!(held < 0.002, "a standing member moved {held} m in one step");
    assert!(loose > 0.005, "without the hold: {loose} m");
}
