//! Scenario files through parse and validate: no panic, no hang; either an error naming the
//! file or a scenario whose spec round-trips.
#![no_main]

use std::path::Path;

use crowdbench::scenario::{ScenarioSpec, parse_scenario};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match parse_scenario(Path::new("s.json"), data) {
        Ok(_) => {
            let spec: ScenarioSpec = serde_json::from_slice(data).expect("it parsed once");
            let text = serde_json::to_string(&spec).unwrap();
            let again: ScenarioSpec = serde_json::from_str(&text).expect("round trip");
            assert_eq!(again, spec);
            assert!(parse_scenario(Path::new("s.json"), text.as_bytes()).is_ok());
        }
        Err(e) => assert!(e.to_string().starts_with("s.json")),
    }
});
