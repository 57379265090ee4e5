//! Running and recording: the whole run (warm-up, then the recorded duration) and each
//! recorded frame with its annotation noise. Split from `world.rs`: the same `Simulation`, its
//! state private to the world module.

use rand_distr::{Distribution, StandardNormal};

use super::{Row, RunStats, SimError, Simulation};

impl Simulation<'_> {
    /// Records the current positions as frame `sample · 10`.
    ///
    /// Walking agents' positions get the scenario's annotation noise (times the walker's
    /// [`noise_scale`](super::spawn::noise_scale)), drawn from a stream of their own so the
    /// simulated motion is the same with or without it.
    pub(super) fn record(&mut self, sample: i64) {
        let sigma = self.sc.timing.position_noise_m;
        for a in &self.agents {
            let round = |x: f64| (x * 1e4).round() / 1e4;
            let mut p = a.state.pos;
            if sigma > 0.0 && a.state.field.is_some() {
                let z: [f64; 2] = [
                    StandardNormal.sample(&mut self.noise_rng),
                    StandardNormal.sample(&mut self.noise_rng),
                ];
                let sigma = sigma * a.noise_scale;
                p = [p[0] + sigma * z[0], p[1] + sigma * z[1]];
            }
            self.rows.push(Row {
                frame: sample * 10,
                ped: a.state.id,
                x: round(p[0]),
                y: round(p[1]),
            });
        }
    }

    /// Runs the whole scenario: warm-up, then the recorded duration, sampling every
    /// `record_step_s`. `progress(step, total)` is called now and then.
    pub fn run(
        mut self,
        progress: &mut dyn FnMut(u64, u64),
    ) -> Result<(Vec<Row>, RunStats), SimError> {
        let tm = self.sc.timing;
        let warm = (tm.warmup_s / tm.dt_s).round() as u64;
        let spr = tm.steps_per_record as u64;
        let samples = ((tm.duration_s / tm.record_step_s) + 1e-9).floor() as u64;
        let total = warm + samples * spr;
        self.arrivals();
        for s in 0..=total {
            if s >= warm && (s - warm).is_multiple_of(spr) && (s - warm) / spr < samples {
                self.record(((s - warm) / spr) as i64);
            }
            if s < total {
                self.step()?;
            }
            if s % 50 == 0 {
                progress(s, total);
            }
        }
        progress(total, total);
        self.stats.active_at_end = self.agents.len() as u64;
        self.stats.waiting_at_end = self
            .flows
            .iter()
            .map(|f| f.pending.iter().map(|&n| n as u64).sum::<u64>())
            .sum();
        self.stats.steps = total;
        Ok((self.rows, self.stats))
    }
}
