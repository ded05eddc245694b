//! Particle snapshots: `snapshots/snap_NNNNN.vtu` and `snapshots.pvd`.

use super::*;

/// A particle field a snapshot can hold (`output.fields`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotField {
    /// Velocity relative to the tank (m/s).
    Velocity,
    /// Pressure (Pa).
    Pressure,
    /// Density (kg/m^3).
    Density,
    /// Mass (kg).
    Mass,
    /// Free-surface flag.
    FreeSurface,
    /// Surface normal.
    Normal,
    /// Shifting velocity (m/s).
    Shifting,
}

impl SnapshotField {
    /// Every field, in output order.
    pub const ALL: [SnapshotField; 7] = [
        SnapshotField::Velocity,
        SnapshotField::Pressure,
        SnapshotField::Density,
        SnapshotField::Mass,
        SnapshotField::FreeSurface,
        SnapshotField::Normal,
        SnapshotField::Shifting,
    ];

    /// Name as in the scene and the VTU file.
    pub fn name(self) -> &'static str {
        match self {
            SnapshotField::Velocity => "velocity",
            SnapshotField::Pressure => "pressure",
            SnapshotField::Density => "density",
            SnapshotField::Mass => "mass",
            SnapshotField::FreeSurface => "free_surface",
            SnapshotField::Normal => "normal",
            SnapshotField::Shifting => "shifting",
        }
    }

    /// Parse the scene's `output.fields`.
    pub fn parse_list(names: &[String]) -> Result<Vec<SnapshotField>, SolverError> {
        let mut out: Vec<SnapshotField> = Vec::new();
        for n in names {
            let f = SnapshotField::ALL
                .into_iter()
                .find(|f| f.name() == n)
                .ok_or_else(|| {
                    SolverError::InvalidCase(format!(
                        "output.fields: unknown field `{n}`, expected any of {}",
                        SnapshotField::ALL.map(|f| f.name()).join(", ")
                    ))
                })?;
            if !out.contains(&f) {
                out.push(f);
            }
        }
        Ok(out)
    }
}

/// Write one snapshot as VTU with the given fields (positions are always
/// the points). Returns the names of requested fields the snapshot lacks
/// (the plan did not compute them); they are skipped.
pub fn write_snapshot_vtu(
    path: &Path,
    snap: &Snapshot,
    fields: &[SnapshotField],
) -> Result<Vec<&'static str>, SolverError> {
    use slosh_case::vtu::VtuField;
    let mut missing = Vec::new();
    let mut out: Vec<VtuField> = Vec::new();
    for &f in fields {
        match f {
            SnapshotField::Velocity => out.push(VtuField::Vector("velocity", &snap.velocity)),
            SnapshotField::Pressure => out.push(VtuField::Scalar("pressure", &snap.pressure)),
            SnapshotField::Density => out.push(VtuField::Scalar("density", &snap.density)),
            SnapshotField::Mass => out.push(VtuField::Scalar("mass", &snap.mass)),
            SnapshotField::FreeSurface => match &snap.free_surface {
                Some(v) => out.push(VtuField::Int("free_surface", v)),
                None => missing.push(f.name()),
            },
            SnapshotField::Normal => match &snap.normal {
                Some(v) => out.push(VtuField::Vector("normal", v)),
                None => missing.push(f.name()),
            },
            SnapshotField::Shifting => match &snap.shifting {
                Some(v) => out.push(VtuField::Vector("shifting", v)),
                None => missing.push(f.name()),
            },
        }
    }
    slosh_case::vtu::write_points_vtu(path, &snap.position, &out).map_err(|e| io_err(path, e))?;
    Ok(missing)
}

/// Writes numbered snapshots into `snapshots/` of a run folder and keeps
/// `snapshots.pvd` valid after each one (rewritten atomically).
#[derive(Debug, Clone)]
pub struct SnapshotWriter {
    dir: PathBuf,
    fields: Vec<SnapshotField>,
    entries: Vec<(f64, String)>,
    missing: Vec<&'static str>,
}

impl SnapshotWriter {
    /// A writer for run folder `dir`, continuing after `entries` (time,
    /// path relative to `dir`) of earlier snapshots; creates `snapshots/`.
    pub fn new(
        dir: &Path,
        fields: Vec<SnapshotField>,
        entries: Vec<(f64, String)>,
    ) -> Result<SnapshotWriter, SolverError> {
        let sub = dir.join(SNAPSHOTS_DIR);
        std::fs::create_dir_all(&sub).map_err(|e| io_err(&sub, e))?;
        let w = SnapshotWriter {
            dir: dir.to_path_buf(),
            fields,
            entries,
            missing: Vec::new(),
        };
        w.write_pvd()?;
        Ok(w)
    }

    fn write_pvd(&self) -> Result<(), SolverError> {
        let path = self.dir.join(SNAPSHOTS_PVD);
        slosh_case::vtu::write_pvd(&path, &self.entries).map_err(|e| io_err(&path, e))
    }

    /// Write the next snapshot and update the collection; returns its path
    /// relative to the run folder.
    pub fn write(&mut self, snap: &Snapshot) -> Result<String, SolverError> {
        let rel = format!("{SNAPSHOTS_DIR}/snap_{:05}.vtu", self.entries.len() + 1);
        let missing = write_snapshot_vtu(&self.dir.join(&rel), snap, &self.fields)?;
        for m in missing {
            if !self.missing.contains(&m) {
                self.missing.push(m);
            }
        }
        self.entries.push((snap.t, rel.clone()));
        self.write_pvd()?;
        Ok(rel)
    }

    /// Snapshots so far (time, relative path).
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Requested fields the solver did not provide.
    pub fn missing_fields(&self) -> &[&'static str] {
        &self.missing
    }
}
