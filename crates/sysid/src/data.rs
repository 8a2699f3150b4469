//! Sampled input/output records `u_k = u(k T_s)`, `y_k = y(k T_s)` and their CSV form.
//!
//! The CSV format is the one `aeroctl identify` writes and `aeroctl arx --data` reads:
//! a header line, then one sample per line, columns `k,u,y` (or just `u,y`; any order,
//! extra columns are ignored, blank lines and lines starting with `#` are skipped). If there is
//! a `k` column its integers must be consecutive. The sample time is not in the file; the
//! caller supplies it.

use crate::SysidError;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::Path;

/// One input/output record with its sample time `dt` (seconds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IoData {
    /// Input samples `u_0, …, u_{T−1}`.
    pub u: Vec<f64>,
    /// Output samples `y_0, …, y_{T−1}`.
    pub y: Vec<f64>,
    /// Sample period `T_s` in seconds.
    pub dt: f64,
}

impl IoData {
    /// Checked constructor: equal lengths, finite samples, `dt` finite and positive.
    pub fn new(u: Vec<f64>, y: Vec<f64>, dt: f64) -> Result<Self, SysidError> {
        let data = Self { u, y, dt };
        data.validate()?;
        Ok(data)
    }

    /// Check the invariants of [`IoData::new`] (the fields are public, so a record built
    /// directly is checked again by every consumer).
    pub fn validate(&self) -> Result<(), SysidError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(SysidError::InvalidSampleTime(self.dt));
        }
        if self.u.len() != self.y.len() {
            return Err(SysidError::LengthMismatch {
                u_len: self.u.len(),
                y_len: self.y.len(),
            });
        }
        for (signal, values) in [("u", &self.u), ("y", &self.y)] {
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SysidError::NonFinite {
                    signal,
                    index,
                    value,
                });
            }
        }
        Ok(())
    }

    /// Number of samples `T`.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// `true` for an empty record.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Split into an estimation record (the first `⌊fraction · T⌋` samples) and a validation
    /// record (the rest), e.g. to hold out the tail of a user's file for the free-run test.
    pub fn split(&self, fraction: f64) -> Result<(IoData, IoData), SysidError> {
        if !(fraction > 0.0 && fraction < 1.0) {
            return Err(SysidError::InvalidOption {
                name: "split fraction",
                value: fraction.to_string(),
                allowed: "a number strictly between 0 and 1".into(),
            });
        }
        let at = (fraction * self.len() as f64).floor() as usize;
        let part = |range: std::ops::Range<usize>| IoData {
            u: self.u[range.clone()].to_vec(),
            y: self.y[range].to_vec(),
            dt: self.dt,
        };
        Ok((part(0..at), part(at..self.len())))
    }

    /// Read a CSV record (see the module docs) from any reader.
    pub fn read_csv<R: BufRead>(reader: R, dt: f64) -> Result<Self, SysidError> {
        let mut lines = reader.lines().enumerate();
        let header = loop {
            match lines.next() {
                None => {
                    return Err(SysidError::EmptyCsv {
                        what: "header line",
                    })
                }
                Some((_, line)) => {
                    let line = line.map_err(|e| io_error("CSV input", e))?;
                    if !line.trim().is_empty() && !line.trim_start().starts_with('#') {
                        break line;
                    }
                }
            }
        };
        let names: Vec<String> = header
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_ascii_lowercase())
            .collect();
        let find = |column: &'static str| {
            names
                .iter()
                .position(|n| n == column)
                .ok_or_else(|| SysidError::MissingColumn {
                    column,
                    header: header.clone(),
                })
        };
        let iu = find("u")?;
        let iy = find("y")?;
        let ik = names.iter().position(|n| n == "k");
        let mut previous_k: Option<i64> = None;
        let (mut u, mut y) = (Vec::new(), Vec::new());
        for (index, line) in lines {
            let line = line.map_err(|e| io_error("CSV input", e))?;
            let line_no = index + 1;
            if line.trim().is_empty() || line.trim_start().starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != names.len() {
                return Err(SysidError::RaggedRow {
                    line: line_no,
                    expected: names.len(),
                    found: fields.len(),
                });
            }
            let parse = |i: usize| {
                let text = fields[i].trim();
                // `f64::from_str` accepts "NaN" and "inf"; a record must be finite.
                match text.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(SysidError::NotANumber {
                        line: line_no,
                        column: names[i].clone(),
                        text: text.to_string(),
                    }),
                }
            };
            if let Some(ik) = ik {
                // A gap or a shuffled row would silently corrupt every regressor row it touches.
                let text = fields[ik].trim();
                let k: i64 = text.parse().map_err(|_| SysidError::NotANumber {
                    line: line_no,
                    column: "k".into(),
                    text: text.to_string(),
                })?;
                if let Some(prev) = previous_k {
                    if k != prev + 1 {
                        return Err(SysidError::NonConsecutiveSample {
                            line: line_no,
                            expected: prev + 1,
                            found: k,
                        });
                    }
                }
                previous_k = Some(k);
            }
            u.push(parse(iu)?);
            y.push(parse(iy)?);
        }
        if u.is_empty() {
            return Err(SysidError::EmptyCsv {
                what: "data lines after the header",
            });
        }
        Self::new(u, y, dt)
    }

    /// Read a CSV file (see the module docs).
    pub fn read_csv_file(path: impl AsRef<Path>, dt: f64) -> Result<Self, SysidError> {
        let path = path.as_ref();
        let file =
            std::fs::File::open(path).map_err(|e| io_error(&path.display().to_string(), e))?;
        Self::read_csv(std::io::BufReader::new(file), dt)
    }

    /// Write the record as CSV with header `k,u,y`. Values use Rust's shortest round-trip
    /// formatting, so [`IoData::read_csv`] restores them bit for bit.
    pub fn write_csv<W: Write>(&self, mut writer: W) -> Result<(), SysidError> {
        let err = |e| io_error("CSV output", e);
        writeln!(writer, "k,u,y").map_err(err)?;
        for (k, (u, y)) in self.u.iter().zip(&self.y).enumerate() {
            writeln!(writer, "{k},{u},{y}").map_err(err)?;
        }
        writer.flush().map_err(err)
    }

    /// Write the record to a CSV file.
    pub fn write_csv_file(&self, path: impl AsRef<Path>) -> Result<(), SysidError> {
        let path = path.as_ref();
        let file =
            std::fs::File::create(path).map_err(|e| io_error(&path.display().to_string(), e))?;
        self.write_csv(std::io::BufWriter::new(file))
    }
}

fn io_error(path: &str, e: std::io::Error) -> SysidError {
    SysidError::Io {
        path: path.to_string(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_is_exact() {
        // Reference: the record itself; shortest round-trip formatting must restore every bit.
        let data =
            IoData::new(vec![0.1, -2.5e-7, 3.0], vec![1.0 / 3.0, 7e300, -0.0], 1e-3).unwrap();
        let mut buf = Vec::new();
        data.write_csv(&mut buf).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(text.starts_with("k,u,y\n0,0.1,"));
        let back = IoData::read_csv(buf.as_slice(), 1e-3).unwrap();
        assert_eq!(back, data);
    }

    #[test]
    fn csv_accepts_u_y_in_any_order_with_extra_columns() {
        let text = "t, y ,U\n0,2,1\n0.1,4,3\n";
        let data = IoData::read_csv(text.as_bytes(), 0.1).unwrap();
        assert_eq!(data.u, vec![1.0, 3.0]);
        assert_eq!(data.y, vec![2.0, 4.0]);
    }

    #[test]
    fn csv_errors_name_line_and_column() {
        let missing = IoData::read_csv("k,u\n0,1\n".as_bytes(), 1.0).unwrap_err();
        assert!(
            matches!(missing, SysidError::MissingColumn { column: "y", .. }),
            "{missing}"
        );
        let text = IoData::read_csv("k,u,y\n0,1,2\n1,abc,3\n".as_bytes(), 1.0).unwrap_err();
        assert_eq!(
            text,
            SysidError::NotANumber {
                line: 3,
                column: "u".into(),
                text: "abc".into()
            }
        );
        let nan = IoData::read_csv("u,y\n1,NaN\n".as_bytes(), 1.0).unwrap_err();
        assert!(
            matches!(nan, SysidError::NotANumber { line: 2, .. }),
            "{nan}"
        );
        let ragged = IoData::read_csv("u,y\n1,2,3\n".as_bytes(), 1.0).unwrap_err();
        assert!(matches!(
            ragged,
            SysidError::RaggedRow {
                line: 2,
                expected: 2,
                found: 3
            }
        ));
        let gap = IoData::read_csv("k,u,y\n5,1,2\n6,1,2\n8,1,2\n".as_bytes(), 1.0).unwrap_err();
        assert_eq!(
            gap,
            SysidError::NonConsecutiveSample {
                line: 4,
                expected: 7,
                found: 8
            }
        );
        let k_text = IoData::read_csv("k,u,y\n0.5,1,2\n".as_bytes(), 1.0).unwrap_err();
        assert!(
            matches!(k_text, SysidError::NotANumber { line: 2, .. }),
            "{k_text}"
        );
        let commented =
            IoData::read_csv("# from aeroctl\nk,u,y\n# note\n0,1,2\n".as_bytes(), 1.0).unwrap();
        assert_eq!(commented.u, vec![1.0]);
        let empty = IoData::read_csv("u,y\n".as_bytes(), 1.0).unwrap_err();
        assert!(matches!(empty, SysidError::EmptyCsv { .. }));
        assert!(matches!(
            IoData::read_csv("".as_bytes(), 1.0).unwrap_err(),
            SysidError::EmptyCsv { .. }
        ));
    }

    #[test]
    fn constructor_rejects_nan_length_and_dt() {
        let e = IoData::new(vec![1.0, f64::NAN], vec![0.0, 0.0], 1.0).unwrap_err();
        assert!(matches!(
            e,
            SysidError::NonFinite {
                signal: "u",
                index: 1,
                ..
            }
        ));
        let e = IoData::new(vec![1.0], vec![0.0, 0.0], 1.0).unwrap_err();
        assert_eq!(e, SysidError::LengthMismatch { u_len: 1, y_len: 2 });
        let e = IoData::new(vec![1.0], vec![0.0], 0.0).unwrap_err();
        assert_eq!(e, SysidError::InvalidSampleTime(0.0));
    }

    #[test]
    fn split_keeps_order() {
        let data = IoData::new((0..10).map(f64::from).collect(), vec![0.0; 10], 1.0).unwrap();
        let (a, b) = data.split(0.7).unwrap();
        assert_eq!(a.u, (0..7).map(f64::from).collect::<Vec<_>>());
        assert_eq!(b.u, vec![7.0, 8.0, 9.0]);
        assert!(data.split(1.0).is_err());
    }
}
