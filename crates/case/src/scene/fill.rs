//! `[fill]`: where the liquid is at `t = 0`.

use serde::{Deserialize, Serialize};

/// The fill: exactly one of `level` and `fraction`; or a `region` box
/// (`region_min` and `region_max`), optionally cut at a `level`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fill {
    /// Height `z` of the free surface in the tank frame (m).
    pub level: Option<f64>,
    /// Liquid volume over tank volume, in (0, 1).
    pub fraction: Option<f64>,
    /// Lower corner of the box the liquid is restricted to (tank frame, m),
    /// e.g. a dam-break water column. Given together with `region_max`.
    pub region_min: Option<[f64; 3]>,
    /// Upper corner of the liquid box (tank frame, m).
    pub region_max: Option<[f64; 3]>,
}
