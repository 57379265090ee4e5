//! The 4-column trajectory reader: no panic; either an error naming the file or rows that
//! round-trip through the writer.
#![no_main]

use std::path::Path;

use crowdbench::data::ethucy::{format_trajectories, parse_trajectories};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_trajectories(Path::new("f.txt"), text, 10) {
        Ok(rows) => {
            let again = parse_trajectories(Path::new("f.txt"), &format_trajectories(&rows), 10)
                .expect("what was written reads back");
            assert_eq!(again, rows);
        }
        Err(e) => assert!(e.to_string().starts_with("f.txt")),
    }
});
