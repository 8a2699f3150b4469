//! The sweep file: one JSON line naming the sweep, then one row per case, in case order.
//!
//! Every executor (the rayon sweep of `aeroctl sweep`, the Dask executor of the Python package)
//! writes through [`SweepFile`], which keeps three invariants:
//!
//! 1. **One writer.** The file is held under an exclusive advisory lock (`flock`) from open to
//!    drop; a second writer is refused with [`SweepError::Locked`], before it reads or writes a
//!    byte. The lock dies with its process, so a killed writer never leaves a stale lock.
//! 2. **A prefix of the sweep.** The file is the header and rows `0, 1, …, k−1` — exactly once
//!    each, in case order, with each row's overrides those of its case. Rows finished out of
//!    order wait in memory until every earlier row is written ([`SweepFile::push`]).
//! 3. **Whole lines.** Each row is one `write` of one line; a kill can leave at most a cut-off
//!    last line, which [`SweepFile::open`] removes.
//!
//! Resuming verifies the file line by line. A cut-off last line is dropped. Rows of this sweep
//! that break the order (a duplicate, a row out of place — as older versions without the lock
//! could leave) are repaired: the file is truncated before the first such row and the cases from
//! there on are run again (a case's row depends only on its inputs, so the rerun gives the same
//! bytes). Anything that is not a row of this sweep — another sweep's header, a line that is not
//! a row, a row whose overrides are not those of its index — is refused and the file left as it is.

use super::{grid::Grid, Row, SweepError, SweepHeader};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// What resuming found in an existing file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Resume {
    /// Rows already in the file: cases `0..done`.
    pub done: usize,
    /// Complete rows dropped by the repair (duplicated or out of order), to be run again.
    pub dropped_rows: usize,
    /// Bytes of a cut-off last line that were removed.
    pub dropped_bytes: u64,
}

impl Resume {
    /// One line for the user when the file needed a repair (`None` when it did not).
    pub fn repair_note(&self, path: &Path) -> Option<String> {
        match (self.dropped_rows, self.dropped_bytes) {
            (0, 0) => None,
            (0, b) => Some(format!(
                "{}: removed a cut-off last line ({b} bytes)",
                path.display()
            )),
            (r, _) => Some(format!(
                "{}: repaired: kept rows 0..{} in case order, dropped {r} duplicated or \
                 out-of-order row(s) after them; those cases are run again",
                path.display(),
                self.done
            )),
        }
    }
}

/// An open, locked sweep file (see the module docs).
#[derive(Debug)]
pub struct SweepFile {
    file: File,
    path: PathBuf,
    grid: Grid,
    /// The next case to write: the file holds rows `0..next`.
    next: usize,
    /// Rows finished ahead of `next`, serialized.
    pending: BTreeMap<usize, String>,
    resume: Resume,
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// How a line of an existing file relates to the sweep.
enum Line {
    /// The row of case `index`, overrides matching.
    Row(usize),
    /// Not a row of this sweep: the reason.
    Foreign(String),
}

fn classify(text: &str, grid: &Grid) -> Line {
    let row: Row = match serde_json::from_str(text) {
        Ok(r) => r,
        Err(e) => return Line::Foreign(format!("not a sweep row ({e})")),
    };
    if row.index >= grid.len() {
        return Line::Foreign(format!(
            "row index {} is past the grid's {} cases",
            row.index,
            grid.len()
        ));
    }
    let expected = grid.case(row.index);
    if row.overrides != expected {
        return Line::Foreign(format!(
            "row {} has overrides {:?}, case {} of this grid is {:?}",
            row.index, row.overrides, row.index, expected
        ));
    }
    Line::Row(row.index)
}

impl SweepFile {
    /// Open (or create) the sweep file `path` of the sweep `header` over `grid`: lock it, then
    /// write the header into a new file or verify (and if needed repair) an existing one.
    pub fn open(path: &Path, header: &SweepHeader, grid: &Grid) -> Result<Self, SweepError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        }
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(SweepError::Locked {
                    path: path.display().to_string(),
                })
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io_err(path, e)),
        }
        let mut text = Vec::new();
        file.read_to_end(&mut text).map_err(|e| io_err(path, e))?;
        let (resume, keep) = verify(&text, path, header, grid)?;
        file.set_len(keep).map_err(|e| io_err(path, e))?;
        file.seek(std::io::SeekFrom::End(0))
            .map_err(|e| io_err(path, e))?;
        if keep == 0 {
            let line = serde_json::to_string(header).expect("a header serializes") + "\n";
            file.write_all(line.as_bytes())
                .map_err(|e| io_err(path, e))?;
        }
        Ok(SweepFile {
            file,
            path: path.to_path_buf(),
            grid: grid.clone(),
            next: resume.done,
            pending: BTreeMap::new(),
            resume,
        })
    }

    /// What resuming found (`done` rows were already in the file).
    pub fn resume(&self) -> &Resume {
        &self.resume
    }

    /// The next case to be written (the file holds rows `0..next()`).
    pub fn next(&self) -> usize {
        self.next
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rows waiting for an earlier row before they can be written.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Accept the row of a finished case; it is written as soon as every earlier case is.
    /// A row that is already written or pending, past the grid, or whose overrides are not its
    /// case's is refused (an executor bug or a worker running something else).
    pub fn push(&mut self, row: &Row) -> Result<(), SweepError> {
        let refuse = |message: String| SweepError::Row {
            path: self.path.display().to_string(),
            message,
        };
        if row.index >= self.grid.len() {
            return Err(refuse(format!(
                "row index {} is past the grid's {} cases",
                row.index,
                self.grid.len()
            )));
        }
        if row.index < self.next || self.pending.contains_key(&row.index) {
            return Err(refuse(format!("row {} was already given", row.index)));
        }
        let expected = self.grid.case(row.index);
        if row.overrides != expected {
            return Err(refuse(format!(
                "row {} has overrides {:?}, its case is {:?}",
                row.index, row.overrides, expected
            )));
        }
        let line = serde_json::to_string(row).expect("a row serializes") + "\n";
        self.pending.insert(row.index, line);
        while let Some(line) = self.pending.remove(&self.next) {
            // One write per line, so a kill leaves at most one partial line at the end.
            self.file
                .write_all(line.as_bytes())
                .map_err(|e| io_err(&self.path, e))?;
            self.next += 1;
        }
        Ok(())
    }

    /// [`push`](Self::push) a row given as its JSON line (from another process).
    pub fn push_json(&mut self, line: &str) -> Result<(), SweepError> {
        let row: Row = serde_json::from_str(line.trim_end()).map_err(|e| SweepError::Row {
            path: self.path.display().to_string(),
            message: format!("not a sweep row ({e})"),
        })?;
        self.push(&row)
    }

    /// Flush to disk and release the lock; returns the number of rows in the file. Rows still
    /// pending (an earlier case never arrived) are an error naming the missing case.
    pub fn finish(self) -> Result<usize, SweepError> {
        self.file.sync_data().map_err(|e| io_err(&self.path, e))?;
        if let Some(&first) = self.pending.keys().next() {
            return Err(SweepError::Row {
                path: self.path.display().to_string(),
                message: format!(
                    "{} row(s) from case {first} on were not written: case {} never finished",
                    self.pending.len(),
                    self.next
                ),
            });
        }
        Ok(self.next)
    }
}

/// Verify the bytes of an existing file; returns what resuming keeps and the byte length kept.
fn verify(
    text: &[u8],
    path: &Path,
    header: &SweepHeader,
    grid: &Grid,
) -> Result<(Resume, u64), SweepError> {
    let mut resume = Resume::default();
    if text.is_empty() {
        return Ok((resume, 0));
    }
    let refuse = |line: usize, message: String| SweepError::Corrupt {
        path: path.display().to_string(),
        line,
        message,
    };
    // Complete lines, with their byte offsets; a last line without '\n' is cut off.
    let mut offset = 0usize;
    let mut lines = Vec::new();
    while let Some(n) = text[offset..].iter().position(|&b| b == b'\n') {
        lines.push((offset, &text[offset..offset + n]));
        offset += n + 1;
    }
    resume.dropped_bytes = (text.len() - offset) as u64;
    let Some(&(_, first)) = lines.first() else {
        // Only a cut-off header: nothing of the sweep is on file yet.
        return Ok((resume, 0));
    };
    let found: SweepHeader = std::str::from_utf8(first)
        .ok()
        .and_then(|s| serde_json::from_str(s).ok())
        .ok_or_else(|| SweepError::DifferentSweep {
            path: path.display().to_string(),
            found: "not an aeroctl sweep file".into(),
        })?;
    if &found != header {
        return Err(SweepError::DifferentSweep {
            path: path.display().to_string(),
            found: format!(
                "case {}, grid {:?}, overrides {:?}, stage {:?}",
                found.case, found.grid, found.overrides, found.stage
            ),
        });
    }
    let mut keep = offset;
    let mut broken = false;
    for (number, &(start, bytes)) in lines.iter().enumerate().skip(1) {
        let text =
            std::str::from_utf8(bytes).map_err(|_| refuse(number + 1, "not UTF-8 text".into()))?;
        match classify(text, grid) {
            Line::Foreign(message) => return Err(refuse(number + 1, message)),
            Line::Row(index) if !broken && index == resume.done => resume.done += 1,
            Line::Row(_) => {
                if !broken {
                    broken = true;
                    keep = start;
                }
                resume.dropped_rows += 1;
            }
        }
    }
    if broken {
        // The cut-off tail goes with the repaired part; report only the rows.
        resume.dropped_bytes = 0;
    }
    Ok((resume, keep as u64))
}

#[cfg(test)]
mod tests {
    use super::super::Stage;
    use super::*;

    fn sweep() -> (SweepHeader, Grid) {
        let specs = vec!["a.x=1..4".to_string()];
        let header = SweepHeader {
            case: "harmonic".into(),
            overrides: vec![],
            grid: specs.clone(),
            stage: Stage::Simulate,
            cases: 4,
        };
        (header, Grid::parse(&specs).unwrap())
    }

    fn row(grid: &Grid, index: usize) -> Row {
        Row {
            open_loop_amplitude: Some(index as f64 * 0.1),
            ..Row::empty(index, grid.case(index))
        }
    }

    fn line(grid: &Grid, index: usize) -> String {
        serde_json::to_string(&row(grid, index)).unwrap() + "\n"
    }

    fn header_line(h: &SweepHeader) -> String {
        serde_json::to_string(h).unwrap() + "\n"
    }

    /// Reference: the file written in one go, rows pushed in order.
    fn reference(h: &SweepHeader, g: &Grid) -> String {
        header_line(h) + &(0..4).map(|i| line(g, i)).collect::<String>()
    }

    fn finish_sweep(path: &Path, h: &SweepHeader, g: &Grid) -> Resume {
        let mut f = SweepFile::open(path, h, g).unwrap();
        let resume = f.resume().clone();
        for i in f.next()..g.len() {
            f.push(&row(g, i)).unwrap();
        }
        assert_eq!(f.finish().unwrap(), 4);
        resume
    }

    #[test]
    fn rows_out_of_order_are_written_in_case_order() {
        let (h, g) = sweep();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.jsonl");
        let mut f = SweepFile::open(&path, &h, &g).unwrap();
        for i in [2, 0, 3] {
            f.push(&row(&g, i)).unwrap();
        }
        assert_eq!((f.next(), f.pending()), (1, 2));
        // A row given twice, or with another case's overrides, is refused.
        assert!(f.push(&row(&g, 0)).is_err());
        assert!(f.push(&row(&g, 3)).is_err());
        let mut wrong = row(&g, 1);
        wrong.overrides = g.case(2);
        assert!(matches!(f.push(&wrong), Err(SweepError::Row { .. })));
        f.push(&row(&g, 1)).unwrap();
        f.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), reference(&h, &g));
    }

    #[test]
    fn a_missing_row_is_named_at_finish() {
        let (h, g) = sweep();
        let dir = tempfile::tempdir().unwrap();
        let mut f = SweepFile::open(&dir.path().join("s.jsonl"), &h, &g).unwrap();
        f.push(&row(&g, 1)).unwrap();
        let e = f.finish().unwrap_err().to_string();
        assert!(e.contains("case 0 never finished"), "{e}");
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_file() {
        let (h, g) = sweep();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.jsonl");
        let first = SweepFile::open(&path, &h, &g).unwrap();
        let e = SweepFile::open(&path, &h, &g).unwrap_err();
        assert!(matches!(e, SweepError::Locked { .. }), "{e}");
        assert!(e.to_string().contains("another"), "{e}");
        drop(first);
        assert_eq!(finish_sweep(&path, &h, &g).done, 0);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), reference(&h, &g));
    }

    /// Files as a kill or an unlocked older version could leave them: each resumes to the
    /// reference file, or (not this sweep's rows) is refused and left untouched.
    #[test]
    fn resume_repairs_duplicates_and_disorder_and_refuses_foreign_lines() {
        let (h, g) = sweep();
        let hl = header_line(&h);
        let l = |i| line(&g, i);
        let cut = |s: String| s[..s.len() - 5].to_string();
        let repairable: Vec<(String, usize, usize)> = vec![
            // (file, rows kept, rows dropped)
            (String::new(), 0, 0),
            (cut(hl.clone()), 0, 0),
            (hl.clone(), 0, 0),
            (hl.clone() + &l(0) + &cut(l(1)), 1, 0),
            (hl.clone() + &l(0) + &l(1) + &l(1) + &l(2), 2, 2),
            (hl.clone() + &l(0) + &l(2) + &l(1), 1, 2),
            (hl.clone() + &l(1) + &l(0), 0, 2),
            (hl.clone() + &l(0) + &l(0) + &cut(l(1)), 1, 1),
            (reference(&h, &g), 4, 0),
        ];
        let dir = tempfile::tempdir().unwrap();
        for (n, (content, kept, dropped)) in repairable.into_iter().enumerate() {
            let path = dir.path().join(format!("r{n}.jsonl"));
            std::fs::write(&path, &content).unwrap();
            let resume = finish_sweep(&path, &h, &g);
            assert_eq!(
                (resume.done, resume.dropped_rows),
                (kept, dropped),
                "{content}"
            );
            assert_eq!(std::fs::read_to_string(&path).unwrap(), reference(&h, &g));
        }
        let other = SweepHeader {
            stage: Stage::Identify,
            ..h.clone()
        };
        let mut foreign_row = row(&g, 1);
        foreign_row.overrides = vec!["a.x=7".into()];
        let foreign = serde_json::to_string(&foreign_row).unwrap() + "\n";
        let refused = [
            (header_line(&other) + &l(0), "different sweep"),
            ("{\"not\": 1}\n".to_string(), "different sweep"),
            (hl.clone() + &l(0) + "garbage\n", "line 3: not a sweep row"),
            (hl.clone() + &l(0) + &foreign, "line 3: row 1 has overrides"),
            (hl.clone() + &l(0) + &l(1) + &foreign, "line 4"),
        ];
        for (n, (content, message)) in refused.into_iter().enumerate() {
            let path = dir.path().join(format!("x{n}.jsonl"));
            std::fs::write(&path, &content).unwrap();
            let e = SweepFile::open(&path, &h, &g).unwrap_err().to_string();
            assert!(e.contains(message), "{e}");
            assert_eq!(std::fs::read_to_string(&path).unwrap(), content);
        }
    }
}
