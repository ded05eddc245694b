//! The energy audit's report (`output.energy_audit`); the passes add up
//! the work of each term as they run (see [`super::schedule`]).

use super::*;
use crate::audit::EnergyAudit;

impl Simulation {
    /// `(rho0, c0^2, p0)` in f64.
    pub(super) fn eos(&self) -> (f64, f64, f64) {
        let p = &self.ctx.params;
        (p.rho0, p.c0 * p.c0, p.p0)
    }

    /// The energy audit so far, with the internal energy of the current
    /// state (`None` when `output.energy_audit` is off).
    pub fn energy_audit(&self) -> Option<EnergyAudit> {
        self.ctx.params.energy_audit.then(|| EnergyAudit {
            internal: crate::audit::internal_energy(
                self.f32s(Buffer::Mass),
                self.f32s(Buffer::Density),
                self.eos(),
            ),
            ..self.ctx.tally.audit
        })
    }
}
