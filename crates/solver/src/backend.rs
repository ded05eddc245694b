//! The seam between the run driver and a backend: what the driver asks of
//! a running simulation, whatever runs its passes (the CPU backend,
//! [`crate::Simulation`], or the GPU one). The driver is generic over it;
//! the passes themselves need no trait, since each backend runs the same
//! [`Plan`] its own way.

use crate::audit::EnergyAudit;
use crate::plan::Plan;
use crate::types::*;
use slosh_case::Case;

/// A simulation of one case that the run driver can step and observe.
pub trait Backend: Sized {
    /// Short name for reports ("cpu", "gpu").
    const NAME: &'static str;

    /// A fresh simulation of the case.
    fn start(case: &Case) -> Result<Self, SolverError>;

    /// The case continued from a checkpoint of the same case.
    fn resume(case: &Case, ck: &Checkpoint) -> Result<Self, SolverError>;

    /// Advance one time step; `frame(t)` gives the tank kinematics. On a
    /// guard trip the state is left at the last good step and the trip
    /// is returned as [`SolverError::Guard`].
    fn step(&mut self, frame: &dyn Fn(f64) -> FrameState) -> Result<StepInfo, SolverError>;

    /// The device it runs on, in words (the GPU adapter, the CPU's threads).
    fn device(&self) -> String;
    /// The plan of passes it runs.
    fn plan(&self) -> &Plan;
    /// Physical time (s).
    fn time(&self) -> f64;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// Fluid particles.
    fn n_particles(&self) -> usize;
    /// Boundary elements.
    fn n_elements(&self) -> usize;
    /// Guard counters.
    fn counters(&self) -> GuardCounters;

    /// Force and moment on the tank from the wall pressures, the wall
    /// shear's reaction and the wall bounce.
    fn loads(&self) -> Loads;
    /// The same loads from the fluid's momentum balance (a check).
    fn momentum_loads(&self) -> Loads;
    /// Kinetic and potential energy under `frame`.
    fn energies(&self, frame: &FrameState) -> Energies;
    /// The cumulative energy audit, when the scene asks for it.
    fn energy_audit(&self) -> Option<EnergyAudit>;
    /// Probe values in the scene's order.
    fn probe_values(&self) -> Vec<f64>;
    /// Per-particle fields in the case file's order.
    fn snapshot(&self) -> Snapshot;
    /// Everything needed to continue exactly.
    fn checkpoint(&self) -> Checkpoint;
}

impl Backend for crate::Simulation {
    const NAME: &'static str = "cpu";
    fn start(case: &Case) -> Result<Self, SolverError> {
        crate::Simulation::new(case)
    }
    fn resume(case: &Case, ck: &Checkpoint) -> Result<Self, SolverError> {
        crate::Simulation::from_checkpoint(case, ck)
    }
    fn step(&mut self, frame: &dyn Fn(f64) -> FrameState) -> Result<StepInfo, SolverError> {
        crate::Simulation::step(self, frame)
    }
    fn device(&self) -> String {
        format!("CPU, {} rayon threads", rayon::current_num_threads())
    }
    fn plan(&self) -> &Plan {
        crate::Simulation::plan(self)
    }
    fn time(&self) -> f64 {
        crate::Simulation::time(self)
    }
    fn steps(&self) -> u64 {
        crate::Simulation::steps(self)
    }
    fn n_particles(&self) -> usize {
        crate::Simulation::n_particles(self)
    }
    fn n_elements(&self) -> usize {
        crate::Simulation::n_elements(self)
    }
    fn counters(&self) -> GuardCounters {
        crate::Simulation::counters(self)
    }
    fn loads(&self) -> Loads {
        crate::Simulation::loads(self)
    }
    fn momentum_loads(&self) -> Loads {
        crate::Simulation::momentum_loads(self)
    }
    fn energies(&self, frame: &FrameState) -> Energies {
        crate::Simulation::energies(self, frame)
    }
    fn energy_audit(&self) -> Option<EnergyAudit> {
        crate::Simulation::energy_audit(self)
    }
    fn probe_values(&self) -> Vec<f64> {
        crate::Simulation::probe_values(self)
    }
    fn snapshot(&self) -> Snapshot {
        crate::Simulation::snapshot(self)
    }
    fn checkpoint(&self) -> Checkpoint {
        crate::Simulation::checkpoint(self)
    }
}
