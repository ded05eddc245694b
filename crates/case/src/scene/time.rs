//! `[time]`: run length and time stepping, and the end time a scene
//! implies when it gives none.

use super::{MotionTable, Scene, SceneError};
use serde::{Deserialize, Serialize};

/// Run length and time stepping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Time {
    /// End time (s); default: the motion's start, ramp and 20 periods, or
    /// 1 s without motion.
    pub end: Option<f64>,
    /// Courant number `C` of `dt = C h / (c0 + U_max)`.
    pub cfl: f64,
    /// Fixed time step (s), overriding the adaptive one (for studies).
    pub fixed_dt: Option<f64>,
    /// Largest time step (s).
    pub max_dt: Option<f64>,
}

impl Default for Time {
    fn default() -> Self {
        Time {
            end: None,
            cfl: 0.25,
            fixed_dt: None,
            max_dt: None,
        }
    }
}

impl Scene {
    /// The end time of the run (s): `time.end` when given, else the latest
    /// end of the motion laws (start, ramp and 20 periods), else the last
    /// time of the motion table, else 1 s.
    pub fn end_time(&self) -> Result<f64, SceneError> {
        if let Some(end) = self.time.end {
            return Ok(end);
        }
        let mut end: Option<f64> = None;
        let mut take = |t: f64| end = Some(end.map_or(t, |e: f64| e.max(t)));
        if let Some(r) = &self.motion.rotation {
            take(r.start + (r.ramp_periods + 20.0) / r.frequency);
        }
        if let Some(tr) = &self.motion.translation {
            take(tr.start + (tr.ramp_periods + 20.0) / tr.frequency);
        }
        if let Some(table) = &self.motion.table {
            let data = MotionTable::load(&table.path)?;
            take(*data.t.last().expect("a loaded table has rows"));
        }
        Ok(end.unwrap_or(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_time_defaults() {
        let mut s = Scene::default_scene();
        assert_eq!(s.end_time().unwrap(), 1.5);
        s.time.end = None;
        // start 0.5 s + (1 ramp + 20) periods of 1/0.57 s.
        assert!((s.end_time().unwrap() - (0.5 + 21.0 / 0.57)).abs() < 1e-12);
        s.motion = Default::default();
        assert_eq!(s.end_time().unwrap(), 1.0);
    }
}
