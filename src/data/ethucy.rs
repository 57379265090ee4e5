//! Reader and writer of the 4-column ETH/UCY (Social-GAN) trajectory format.
//!
//! One observation per line: `frame_id ped_id x y`, separated by tabs or spaces, no header.
//! Ids may be written as `780.0` or `780` and must be whole numbers; positions are metres.
//! The writer emits tab-separated integers and Rust's shortest round-trip float text, so
//! `read(write(r)) == r` bit for bit.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use sha2::{Digest, Sha256};

use super::DataError;
use super::recording::{Provenance, Recording, Row};

/// Parses column `column` of `line` as a finite number; `expected` says what it should be.
fn parse_number(
    path: &Path,
    line: usize,
    column: usize,
    text: &str,
    what: &str,
    expected: &str,
) -> Result<f64, DataError> {
    let problem = if let Ok(x) = text.parse::<f64>() {
        if x.is_finite() {
            return Ok(x);
        }
        "is not finite"
    } else {
        "is not a number"
    };
    Err(DataError::Parse {
        path: path.display().to_string(),
        line,
        message: format!("column {column} ({what}): `{text}` {problem}; expected {expected}"),
    })
}

fn parse_id(
    path: &Path,
    line: usize,
    column: usize,
    text: &str,
    what: &str,
) -> Result<i64, DataError> {
    const EXPECTED: &str = "a whole number such as 780 or 780.0";
    let x = parse_number(path, line, column, text, what, EXPECTED)?;
    if x.fract() != 0.0 || x.abs() > 9.0e15 {
        return Err(DataError::Parse {
            path: path.display().to_string(),
            line,
            message: format!(
                "column {column} ({what}): `{text}` is not a whole number; expected {EXPECTED}"
            ),
        });
    }
    Ok(x as i64)
}

/// The largest position, in metres, a trajectory file may hold: 100 km (no pedestrian scene is
/// larger, and beyond it the models' f32 inputs lose centimetres).
pub const MAX_COORD_M: f64 = 1.0e5;

fn parse_coord(
    path: &Path,
    line: usize,
    column: usize,
    text: &str,
    what: &str,
) -> Result<f64, DataError> {
    const EXPECTED: &str = "a finite position in metres, at most 100 km (1e5) from the origin";
    let x = parse_number(path, line, column, text, what, EXPECTED)?;
    if x.abs() > MAX_COORD_M {
        return Err(DataError::Parse {
            path: path.display().to_string(),
            line,
            message: format!(
                "column {column} ({what}): `{text}` is out of range; expected {EXPECTED}"
            ),
        });
    }
    Ok(x)
}

/// Parses trajectory text. `path` is only used in error messages.
///
/// Checks: 4 columns per line; whole-number ids; finite positions; no duplicate
/// (frame, ped); each pedestrian's frames on its `frame_step` grid; at least one row.
pub fn parse_trajectories(path: &Path, text: &str, frame_step: i64) -> Result<Vec<Row>, DataError> {
    if frame_step < 1 {
        return Err(DataError::Invalid {
            path: path.display().to_string(),
            field: "format.frame_step".into(),
            value: frame_step.to_string(),
            expected: "a whole number of frames ≥ 1 between a pedestrian's samples".into(),
        });
    }
    let mut rows = Vec::new();
    // (frame, ped) → line, for the duplicate message.
    let mut seen: HashMap<(i64, i64), usize> = HashMap::new();
    // ped → (first frame, line of the first frame).
    let mut first: HashMap<i64, (i64, usize)> = HashMap::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let raw = raw.trim_end_matches('\r');
        if raw.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = raw.split([' ', '\t']).filter(|c| !c.is_empty()).collect();
        if cols.len() != 4 {
            return Err(DataError::Parse {
                path: path.display().to_string(),
                line,
                message: format!(
                    "{} column{}; expected 4 (frame_id ped_id x y, tab or space separated)",
                    cols.len(),
                    if cols.len() == 1 { "" } else { "s" }
                ),
            });
        }
        let frame = parse_id(path, line, 1, cols[0], "frame_id")?;
        let ped = parse_id(path, line, 2, cols[1], "ped_id")?;
        let x = parse_coord(path, line, 3, cols[2], "x")?;
        let y = parse_coord(path, line, 4, cols[3], "y")?;
        if let Some(prev) = seen.insert((frame, ped), line) {
            return Err(DataError::Parse {
                path: path.display().to_string(),
                line,
                message: format!(
                    "duplicate observation of pedestrian {ped} in frame {frame} (first on line {prev}); expected each (frame, ped) once"
                ),
            });
        }
        let (f0, l0) = *first.entry(ped).or_insert((frame, line));
        if (frame - f0).rem_euclid(frame_step) != 0 {
            return Err(DataError::Parse {
                path: path.display().to_string(),
                line,
                message: format!(
                    "pedestrian {ped} in frame {frame} is off its frame step: its frames must differ by multiples of {frame_step} from frame {f0} (line {l0})"
                ),
            });
        }
        rows.push(Row { frame, ped, x, y });
    }
    if rows.is_empty() {
        return Err(DataError::Empty {
            path: path.display().to_string(),
        });
    }
    Ok(rows)
}

/// Reads a trajectory file into a `Recording` named after the file stem (no obstacles).
pub fn read_recording(path: &Path, frame_step: i64, dt_s: f64) -> Result<Recording, DataError> {
    let bytes = std::fs::read(path).map_err(|cause| DataError::Io {
        path: path.display().to_string(),
        cause,
    })?;
    let text = String::from_utf8(bytes.clone()).map_err(|e| DataError::Parse {
        path: path.display().to_string(),
        line: bytes[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|b| **b == b'\n')
            .count()
            + 1,
        message: "not UTF-8 text; expected a 4-column text file".into(),
    })?;
    let rows = parse_trajectories(path, text.trim_start_matches('\u{feff}'), frame_step)?;
    let lines = rows.len();
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut rec = Recording::new(name, frame_step, dt_s, rows);
    rec.provenance = Provenance {
        source: path.display().to_string(),
        lines,
        sha256: sha256_hex(&bytes),
    };
    Ok(rec)
}

/// SHA-256 of bytes, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// Formats rows in the 4-column format (tab separated, LF, final newline).
pub fn format_trajectories(rows: &[Row]) -> String {
    let mut s = String::with_capacity(rows.len() * 32);
    for r in rows {
        let _ = writeln!(s, "{}\t{}\t{}\t{}", r.frame, r.ped, r.x, r.y);
    }
    s
}

/// Writes a recording's rows atomically.
pub fn write_recording(path: &Path, rec: &Recording) -> Result<(), DataError> {
    crate::fsutil::write_atomic(path, format_trajectories(&rec.rows).as_bytes()).map_err(|cause| {
        DataError::Write {
            path: path.display().to_string(),
            cause,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<Row>, DataError> {
        parse_trajectories(Path::new("t.txt"), text, 10)
    }

    #[test]
    fn accepts_both_id_spellings_and_separators() {
        let rows = parse("780.0\t1.0\t8.46\t3.59\n790 1 9.57  3.79\n").unwrap();
        assert_eq!(
            rows[1],
            Row {
                frame: 790,
                ped: 1,
                x: 9.57,
                y: 3.79
            }
        );
    }

    #[test]
    fn format_round_trips_bits() {
        let rows = vec![
            Row {
                frame: 0,
                ped: 1,
                x: 13.4487205051,
                y: 0.1 + 0.2,
            },
            Row {
                frame: 10,
                ped: 1,
                x: -1e-7,
                y: 99_999.999_999_999_98,
            },
        ];
        let back = parse(&format_trajectories(&rows)).unwrap();
        assert_eq!(back, rows);
    }
}
