//! Whether checkpoints form one seed ensemble: runs of one model, config, dataset, scene,
//! training data and training revision that differ only in their seed, no two at one seed.
//! A refusal names the member, the member it was compared with and each field they differ in.

use serde_json::Value;

use super::PipelineError;
use super::predictor::Checkpoint;

/// How many differing fields a refusal lists before it says how many more there are.
const LISTED: usize = 6;

/// Refuses (exit 2) members that are not one seed ensemble.
pub fn check_members(members: &[Checkpoint]) -> Result<(), PipelineError> {
    let Some(first) = members.first() else {
        return Err(PipelineError::Usage(
            "an ensemble needs at least one checkpoint".into(),
        ));
    };
    let base = unseeded(first);
    for (i, c) in members.iter().enumerate().skip(1) {
        let mut differ = Vec::new();
        differences("", &unseeded(c), &base, &mut differ);
        if !differ.is_empty() {
            let more = differ.len().saturating_sub(LISTED);
            differ.truncate(LISTED);
            let more = if more > 0 {
                format!(", and {more} more")
            } else {
                String::new()
            };
            return Err(PipelineError::Usage(format!(
                "checkpoint {}: its run differs from {}'s in more than the seed ({}{more}); expected the members of one seed ensemble (one model, config and training data, trained at different seeds)",
                c.dir.display(),
                first.dir.display(),
                differ.join("; ")
            )));
        }
        let seed = c.info.config.seed;
        if let Some(earlier) = members[..i].iter().find(|m| m.info.config.seed == seed) {
            return Err(PipelineError::Usage(format!(
                "checkpoint {}: seed {seed} again (the seed of {}); expected members trained at different seeds (`bench train --seed`)",
                c.dir.display(),
                earlier.dir.display()
            )));
        }
    }
    Ok(())
}

/// What must be equal between members: the run record without its seeds.
fn unseeded(c: &Checkpoint) -> Value {
    let mut cfg = c.info.config.clone();
    cfg.set_seed(0);
    serde_json::json!({
        "dataset": c.info.dataset,
        "scene": c.info.scene,
        "data_digest": c.info.data_digest,
        "augment": c.info.augment,
        "training_revision": c.info.training_revision,
        "config": serde_json::to_value(&cfg).unwrap_or(Value::Null),
    })
}

/// Appends `field: a against b` for every leaf where `a` and `b` differ.
fn differences(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    let at = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                differences(&at(k), va, y.get(k).unwrap_or(&Value::Null), out);
            }
            for (k, vb) in y.iter().filter(|(k, _)| !x.contains_key(*k)) {
                out.push(format!("{}: absent against {vb}", at(k)));
            }
        }
        _ if a != b => out.push(format!("{path}: {a} against {b}")),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_each_leaf() {
        let a = serde_json::json!({"config": {"epochs": 4, "lr": 0.001}, "scene": "hotel"});
        let b = serde_json::json!({"config": {"epochs": 8, "lr": 0.001}, "scene": "hotel"});
        let mut out = Vec::new();
        differences("", &a, &b, &mut out);
        assert_eq!(out, vec!["config.epochs: 4 against 8".to_string()]);
        let mut none = Vec::new();
        differences("", &a, &a, &mut none);
        assert!(none.is_empty());
    }
}
