//! The obstacle JSON format: no panic; either an error naming the file or obstacles that
//! round-trip through serialisation.
#![no_main]

use std::path::Path;

use crowdbench::geometry::ObstacleFile;
use crowdbench::geometry::spec::parse_obstacles;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_obstacles(Path::new("o.json"), text) {
        Ok(parsed) => {
            let file: ObstacleFile =
                serde_json::from_str(text.trim_start_matches('\u{feff}')).expect("it parsed once");
            let again =
                parse_obstacles(Path::new("o.json"), &serde_json::to_string(&file).unwrap())
                    .expect("round trip");
            assert_eq!(again.len(), parsed.len());
            for (a, b) in again.iter().zip(&parsed) {
                assert_eq!(a.geometry, b.geometry);
                assert_eq!(a.door, b.door);
            }
        }
        Err(e) => assert!(e.to_string().starts_with("o.json")),
    }
});
