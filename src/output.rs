//! The output folder, staged: every file of a run is written into a temporary folder inside the
//! output folder and renamed to its final name only when the whole run has succeeded, so a
//! failure never leaves a file under a final name (SCENE.md). Also the two plain formats:
//! `cspace.npy` (numpy's format 1.0, `uint8`) and `trajectory_<k>.csv`.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use twolink_ctrl::Table;
use twolink_sim::{COLUMNS, Run};

use crate::{Error, Result};

/// Name patterns of the per-query files a run writes (`<prefix><k><suffix>`): stale ones from an
/// earlier run with more queries are removed when a run commits.
const PER_QUERY: [(&str, &str); 6] = [
    ("trajectory_", ".csv"),
    ("run_", ".mcap"),
    ("tracking_", ".png"),
    ("tracking_", ".svg"),
    ("torque_", ".png"),
    ("torque_", ".svg"),
];

/// A run's files, being written.
#[derive(Debug)]
pub struct Staging {
    out_dir: PathBuf,
    dir: tempfile::TempDir,
    names: Vec<String>,
}

impl Staging {
    /// Creates `out_dir` (and its parents) if needed and a temporary folder inside it.
    ///
    /// # Errors
    /// [`Error::OutputDir`] if either cannot be created.
    pub fn new(out_dir: &Path) -> Result<Staging> {
        let err = |error| Error::OutputDir { path: out_dir.to_path_buf(), error };
        fs::create_dir_all(out_dir).map_err(err)?;
        let dir = tempfile::Builder::new().prefix(".plan-").tempdir_in(out_dir).map_err(err)?;
        Ok(Staging { out_dir: out_dir.to_path_buf(), dir, names: Vec::new() })
    }

    /// The staged path of a file that will be `out_dir/name`; records the name.
    pub fn path(&mut self, name: &str) -> PathBuf {
        if !self.names.iter().any(|n| n == name) {
            self.names.push(name.to_string());
        }
        self.dir.path().join(name)
    }

    /// Where `name` will be once committed: `out_dir/name`.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.out_dir.join(name)
    }

    /// Opens a staged file for writing.
    ///
    /// # Errors
    /// [`Error::Write`].
    pub fn create(&mut self, name: &str) -> Result<BufWriter<fs::File>> {
        let path = self.path(name);
        let f = fs::File::create(&path).map_err(|error| Error::Write { path, error })?;
        Ok(BufWriter::new(f))
    }

    /// The names staged so far, sorted.
    pub fn names(&self) -> Vec<String> {
        let mut n = self.names.clone();
        n.sort();
        n
    }

    /// Moves every staged file to its final name (`summary.json` last, so that its presence
    /// means the run is complete), after removing per-query files of an earlier run that this
    /// run does not write; then removes the temporary folder.
    ///
    /// # Errors
    /// [`Error::Write`] if a rename fails.
    pub fn commit(self) -> Result<()> {
        if let Ok(entries) = fs::read_dir(&self.out_dir) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let ours = PER_QUERY.iter().any(|(p, s)| {
                    name.strip_prefix(p)
                        .and_then(|r| r.strip_suffix(s))
                        .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
                });
                if ours && !self.names.contains(&name) {
                    let _ = fs::remove_file(e.path());
                }
            }
        }
        let mut names = self.names.clone();
        names.sort_by_key(|n| n == "summary.json");
        for n in &names {
            let from = self.dir.path().join(n);
            let to = self.out_dir.join(n);
            fs::rename(&from, &to).map_err(|error| Error::Write { path: to.clone(), error })?;
        }
        Ok(())
    }
}

/// Writes a 2-D `uint8` array in numpy's `.npy` format 1.0 (C order).
///
/// # Panics
/// If `data.len() != rows * cols`.
///
/// ```
/// let mut buf = Vec::new();
/// twolink::output::write_npy_u8(&mut buf, 2, 3, &[1, 0, 1, 1, 1, 0]).unwrap();
/// assert_eq!(&buf[..6], b"\x93NUMPY");
/// assert_eq!(buf.len() % 64, 6 % 64);              // 64-byte aligned header + 6 bytes
/// assert!(String::from_utf8_lossy(&buf).contains("'shape': (2, 3)"));
/// ```
pub fn write_npy_u8<W: Write>(mut w: W, rows: usize, cols: usize, data: &[u8]) -> std::io::Result<()> {
    assert_eq!(data.len(), rows * cols, "npy data does not match its shape");
    let mut header = format!("{{'descr': '|u1', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // magic (6) + version (2) + length (2) + header, padded with spaces to a multiple of 64,
    // ending in a newline
    let total = (10 + header.len() + 1).div_ceil(64) * 64;
    while 10 + header.len() + 1 < total {
        header.push(' ');
    }
    header.push('\n');
    w.write_all(b"\x93NUMPY\x01\x00")?;
    w.write_all(&(header.len() as u16).to_le_bytes())?;
    w.write_all(header.as_bytes())?;
    w.write_all(data)?;
    w.flush()
}

/// Writes `trajectory_<k>.csv`: the reference table's columns (`t_s, q1_rad, ...`, one row per
/// reference sample) and, with a run, sim's measured and controller columns of the run step at
/// the same time.
///
/// # Errors
/// The writer's.
pub fn write_trajectory_csv<W: Write>(
    mut w: W,
    table: &Table,
    run: Option<&Run>,
    step_s: f64,
) -> std::io::Result<()> {
    write!(w, "{}", Table::CSV_HEADER)?;
    if run.is_some() {
        for c in COLUMNS {
            write!(w, ",{c}")?;
        }
    }
    writeln!(w)?;
    for s in table.rows() {
        Table::write_row(&mut w, s)?;
        if let Some(run) = run {
            let k = ((s.t_s / step_s).round() as usize).min(run.samples.len().saturating_sub(1));
            for v in run.row(k) {
                write!(w, ",{v}")?;
            }
        }
        writeln!(w)?;
    }
    w.flush()
}
