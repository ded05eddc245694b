//! The energy audit's bookkeeping and the frozen-positions reference of
//! the simulation (`output.energy_audit`, `physics.freeze_positions`).

use super::*;

impl Simulation {
    /// With frozen positions the seeded state is in general not at rest
    /// (its accelerations do not vanish exactly), and the frozen particles
    /// could never relax it: the accelerations are taken relative to those
    /// of the first evaluation, so that state is steady and the run shows
    /// how disturbances of it (seeded by the density rates of the first
    /// state) evolve on the fixed arrangement.
    pub(super) fn subtract_frozen_reference(&mut self) {
        if self.frozen_acc.is_empty() {
            self.frozen_acc = self.acc.clone();
            self.frozen_audit = self.audit_acc.clone();
        }
        for (a, a0) in self.acc.iter_mut().zip(&self.frozen_acc) {
            for k in 0..3 {
                a[k] -= a0[k];
            }
        }
        for (t, t0) in self.audit_acc.iter_mut().zip(&self.frozen_audit) {
            for (v, v0) in t.iter_mut().zip(t0) {
                for k in 0..3 {
                    v[k] -= v0[k];
                }
            }
        }
    }

    /// Audit of the kick and the guard (the backup holds `u_{n-1/2}`).
    pub(super) fn audit_kick(&mut self, dt: f64) {
        let b = &self.backup.vel;
        let w = crate::audit::kick_work(dt, &self.mass, b, &self.acc, &self.audit_acc);
        for (a, x) in self.audit.momentum.iter_mut().zip(w) {
            *a += x;
        }
    }

    /// Audit of the drift: the body force's work on the shifting
    /// displacement.
    pub(super) fn audit_shift_drift(&mut self, dt: f64) {
        if self.shift.is_empty() || self.params.freeze_positions {
            return;
        }
        let fr = self.last_frame_acc();
        let (pos, sh, m) = (&self.pos, &self.shift, &self.mass);
        self.audit.shifting_drift -= dt
            * (0..pos.len())
                .into_par_iter()
                .map(|i| m[i] as f64 * passes::dot(fr.at(pos[i], [0.0; 3]), sh[i]) as f64)
                .sum::<f64>();
    }

    /// Audit of the continuity rates of this step.
    pub(super) fn audit_continuity(&mut self, dt: f64) {
        let w = crate::audit::continuity_work(
            dt,
            &self.mass,
            &self.rho,
            &self.drho,
            &self.audit_rate,
            self.eos(),
        );
        for (a, x) in self.audit.continuity.iter_mut().zip(w) {
            *a += x;
        }
    }

    /// `(rho0, c0^2, p0)` in f64.
    pub(super) fn eos(&self) -> (f64, f64, f64) {
        let p = &self.params;
        (p.rho0, p.c0 * p.c0, p.p0)
    }

    /// The energy audit so far, with the internal energy of the current
    /// state (`None` when `output.energy_audit` is off).
    pub fn energy_audit(&self) -> Option<EnergyAudit> {
        self.params.energy_audit.then(|| EnergyAudit {
            internal: crate::audit::internal_energy(&self.mass, &self.rho, self.eos()),
            ..self.audit
        })
    }
}
