//! Saving and loading a roadmap: a versioned JSON file tied to the C-space it was built on.
//!
//! ```json
//! {"format": "twolink-roadmap", "version": 1,
//!  "scene": {"fingerprint": "9f0c…", "shape": [351, 351], "resolution_rad": 0.017453…},
//!  "params": {"nodes": 1000, "neighbors": 15, "connection": "knn", "joint_weights": [1.0, 1.0], "max_draws": null},
//!  "draws": 1712,
//!  "nodes": [[i, j], …],            // C-space cells, in placement order
//!  "edges": [[a, b], …]}            // node indices, a < b, sorted
//! ```
//! Nodes are stored as cells, so positions come back exactly (`CSpace::center`). Loading checks
//! the format and version, that the fingerprint is the given C-space's (else
//! [`Error::SceneMismatch`] naming what differs), and the content: cells in range, free and
//! distinct, edges between existing distinct nodes, sorted and unique, each accepted by the
//! segment check. A corrupt file is an error, never a panic or a colliding edge.

use std::path::Path;

use serde::{Deserialize, Serialize};
use twolink_cspace::CSpace;
use twolink_kin::JointMetric;

use crate::roadmap::{Roadmap, SceneKey};
use crate::spec::{Connection, RoadmapParams};
use crate::{Error, Result};

const FORMAT: &str = "twolink-roadmap";
/// The roadmap file format version this build writes and reads.
pub const FILE_VERSION: u64 = 1;

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScene {
    fingerprint: String,
    shape: [usize; 2],
    resolution_rad: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileParams {
    nodes: usize,
    neighbors: usize,
    connection: Connection,
    joint_weights: [f64; 2],
    max_draws: Option<u64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    format: String,
    version: u64,
    scene: FileScene,
    params: FileParams,
    draws: u64,
    nodes: Vec<[u32; 2]>,
    edges: Vec<[u32; 2]>,
}

impl Roadmap {
    /// Writes the roadmap to `path` (see the module doc for the format).
    ///
    /// # Errors
    /// [`Error::File`] when the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        let p = &self.params;
        let file = File {
            format: FORMAT.into(),
            version: FILE_VERSION,
            scene: FileScene {
                fingerprint: format!("{:016x}", self.scene.fingerprint),
                shape: self.scene.shape,
                resolution_rad: self.scene.resolution_rad,
            },
            params: FileParams {
                nodes: p.nodes,
                neighbors: p.neighbors,
                connection: p.connection,
                joint_weights: p.metric.weights(),
                max_draws: p.max_draws,
            },
            draws: self.stats.draws,
            nodes: self.cells.clone(),
            edges: self.edges.clone(),
        };
        let text = serde_json::to_string(&file).map_err(|e| Error::file(path, e.to_string()))?;
        std::fs::write(path, text).map_err(|e| Error::file(path, format!("cannot write: {e}")))
    }

    /// Reads a roadmap saved by [`Roadmap::save`] for use on `cspace`.
    ///
    /// # Errors
    /// [`Error::File`] for an unreadable, unparsable or inconsistent file, [`Error::Version`]
    /// for another format version, [`Error::SceneMismatch`] when it was built on another scene.
    ///
    /// # Examples
    /// ```
    /// use rand_chacha::ChaCha8Rng;
    /// use rand_chacha::rand_core::SeedableRng;
    /// use twolink_cspace::{CSpace, CSpaceParams, Obstacles};
    /// use twolink_kin::Arm;
    /// use twolink_prm::{Error, Roadmap, RoadmapParams};
    ///
    /// let arm = Arm::sim();
    /// let none = Obstacles::from_specs(&arm, &[], ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &none, &CSpaceParams::default()).unwrap();
    /// let rm = Roadmap::build(&cs, &RoadmapParams { nodes: 100, ..Default::default() }, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    /// let path = std::env::temp_dir().join("twolink-prm-doctest-roadmap.json");
    /// rm.save(&path).unwrap();
    /// let back = Roadmap::load(&path, &cs).unwrap();
    /// assert_eq!((back.nodes(), back.edges()), (rm.nodes(), rm.edges()));
    /// // another resolution is another scene
    /// let cs2 = CSpace::build(&arm, &none, &CSpaceParams { resolution_rad: 2f64.to_radians(), ..Default::default() }).unwrap();
    /// let e = Roadmap::load(&path, &cs2).unwrap_err();
    /// assert!(matches!(e, Error::SceneMismatch { .. }));
    /// assert!(e.to_string().contains("resolution 1° in the file, 2° here"), "{e}");
    /// # std::fs::remove_file(&path).ok();
    /// ```
    pub fn load(path: &Path, cspace: &CSpace) -> Result<Roadmap> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
        let header: Header = serde_json::from_str(&text)
            .map_err(|e| Error::file(path, format!("not a roadmap file ({e})")))?;
        if header.format != FORMAT {
            return Err(Error::file(path, format!("format is {:?}, expected {FORMAT:?}", header.format)));
        }
        if header.version != FILE_VERSION {
            return Err(Error::Version {
                path: path.to_path_buf(),
                found: header.version,
                supported: FILE_VERSION,
            });
        }
        let file: File = serde_json::from_str(&text).map_err(|e| Error::file(path, e.to_string()))?;
        let fingerprint = u64::from_str_radix(&file.scene.fingerprint, 16).map_err(|_| {
            Error::file(path, format!("scene.fingerprint {:?} is not a hex number", file.scene.fingerprint))
        })?;
        let theirs =
            SceneKey { fingerprint, shape: file.scene.shape, resolution_rad: file.scene.resolution_rad };
        let here = SceneKey::of(cspace);
        if let Some(what) = theirs.mismatch(&here, "in the file") {
            return Err(Error::SceneMismatch { path: Some(path.to_path_buf()), what });
        }
        let fp = &file.params;
        let metric =
            JointMetric::new(fp.joint_weights).map_err(|e| Error::file(path, format!("params.{e}")))?;
        let params = RoadmapParams {
            nodes: fp.nodes,
            neighbors: fp.neighbors,
            connection: fp.connection,
            metric,
            max_draws: fp.max_draws,
        };
        params.validate().map_err(|e| Error::file(path, e.to_string()))?;
        let [n1, n2] = cspace.shape();
        let mut seen = vec![false; n1 * n2];
        let mut nodes = Vec::with_capacity(file.nodes.len());
        for (k, &[i, j]) in file.nodes.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            if i >= n1 || j >= n2 {
                return Err(Error::file(
                    path,
                    format!("nodes[{k}] = [{i}, {j}] is outside the {n1} × {n2} grid"),
                ));
            }
            if !cspace.is_free_cell(i, j) {
                return Err(Error::file(path, format!("nodes[{k}] = [{i}, {j}] is not a free cell")));
            }
            if std::mem::replace(&mut seen[i * n2 + j], true) {
                return Err(Error::file(path, format!("nodes[{k}] = [{i}, {j}] repeats an earlier node")));
            }
            nodes.push(cspace.center(i, j));
        }
        for (k, &[a, b]) in file.edges.iter().enumerate() {
            if a >= b || b as usize >= nodes.len() {
                return Err(Error::file(
                    path,
                    format!("edges[{k}] = [{a}, {b}] must join two nodes below {} with a < b", nodes.len()),
                ));
            }
            if k > 0 && file.edges[k - 1] >= [a, b] {
                return Err(Error::file(
                    path,
                    format!("edges[{k}] = [{a}, {b}] is out of order or repeated"),
                ));
            }
            if !cspace.segment_free(nodes[a as usize], nodes[b as usize]) {
                return Err(Error::file(
                    path,
                    format!("edges[{k}] = [{a}, {b}] is not collision-free in this C-space"),
                ));
            }
        }
        Ok(Roadmap::assemble(here, params, file.nodes, nodes, file.edges, file.draws, None))
    }
}
