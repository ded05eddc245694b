//! Probes of a scene (`[[probes]]`): water-height gauges and wall pressure
//! sensors, sampled into the time series as `probe_<name>` columns.

use serde::{Deserialize, Serialize};

/// What a probe measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProbeKind {
    /// Water height above `point` along the tank frame's `+z` (m): the
    /// first height at which the liquid fraction of the kernel
    /// interpolation falls below one half.
    Height,
    /// Pressure on the wall at `point` (Pa), the mean over the boundary
    /// elements within `radius` of it.
    Pressure,
}

/// One probe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Name; the time-series column is `probe_<name>`.
    pub name: String,
    /// Kind of probe.
    pub kind: ProbeKind,
    /// Foot of a height gauge, or the sensor's point on the wall (tank
    /// frame, m).
    pub point: [f64; 3],
    /// Sensor radius of a pressure probe (m); default: the particle
    /// spacing.
    #[serde(default)]
    pub radius: Option<f64>,
    /// A measured or computed series to compare the probe with; the run
    /// reports the RMS difference in `run.json` (`errors`).
    #[serde(default)]
    pub reference: Option<ProbeReference>,
}

/// A reference series for a probe: a column of a text table (comma- or
/// whitespace-separated, one header line; a header name may carry a unit
/// in parentheses, `H2 (m)`, and the first column, or one named `t`,
/// `time` or `Time`, is the time in s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeReference {
    /// The table, relative to the scene file's directory.
    pub path: std::path::PathBuf,
    /// The column to compare with (its header name without the unit).
    pub column: String,
    /// A scale the RMS difference is also given over (e.g. the water
    /// column's height for heights), in the probe's unit; default: none.
    #[serde(default)]
    pub scale: Option<f64>,
}

/// Checks of the probes' own fields (positions are checked against the
/// tank where it is built): names unique, non-empty and made of letters,
/// digits, `_` and `-`; finite points; positive radii, only on pressure
/// probes. Returns the dotted field and the message of the first problem.
pub fn check(probes: &[Probe]) -> Result<(), (String, String)> {
    for (i, p) in probes.iter().enumerate() {
        let field = |f: &str| format!("probes[{i}].{f}");
        if p.name.is_empty()
            || !p
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err((
                field("name"),
                format!(
                    "{:?}: must be non-empty letters, digits, `_` or `-` (it names a CSV column)",
                    p.name
                ),
            ));
        }
        if probes[..i].iter().any(|q| q.name == p.name) {
            return Err((field("name"), format!("{:?} is used twice", p.name)));
        }
        if p.point.iter().any(|v| !v.is_finite()) {
            return Err((field("point"), format!("{:?}: must be finite", p.point)));
        }
        match (p.kind, p.radius) {
            (ProbeKind::Height, Some(_)) => {
                return Err((field("radius"), "only pressure probes have a radius".into()))
            }
            (ProbeKind::Pressure, Some(r)) if !(r.is_finite() && r > 0.0) => {
                return Err((field("radius"), format!("must be > 0 (got {r})")))
            }
            _ => {}
        }
        if let Some(r) = &p.reference {
            if r.column.trim().is_empty() {
                return Err((field("reference.column"), "must name a column".into()));
            }
            if let Some(sc) = r.scale {
                if !(sc.is_finite() && sc > 0.0) {
                    return Err((field("reference.scale"), format!("must be > 0 (got {sc})")));
                }
            }
        }
    }
    Ok(())
}
