//! The plan: which passes run, in which order, reading and writing which
//! buffers. Built from [`Params`]; a switched-off term has no pass and no
//! buffer. [`Plan::validate`] checks that every input is produced earlier.
//!
//! The plan is the schedule: a backend runs `plan.passes` in order every
//! step and `plan.outputs` when it reports, each pass taking exactly its
//! declared buffers from the store (`crate::store`). `tests/physics_plan.rs`
//! runs every pass on a store that holds only its declared buffers.

use crate::params::Params;
use crate::store::Data;
use crate::types::SolverError;
use serde::Serialize;
use slosh_case::scene::{Diffusion, WallSlip};

/// Buffers of the solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Buffer {
    /// Particle positions (state).
    Position,
    /// Particle velocities (state).
    Velocity,
    /// Density excess `rho - rho0` (state).
    Density,
    /// Particle masses (state).
    Mass,
    /// Case-file index of each particle (state).
    Id,
    /// Boundary elements: centroid, normal, tangent, area, cell (fixed).
    Elements,
    /// Cell of each particle and cell start array.
    Cells,
    /// `E_w = sum_b W_ib n_b s_b`.
    WallGradient,
    /// `sum_b W^_ib n_b s_b`, the wall completion of the shifting sum.
    ShiftWall,
    /// Wall image `A_i` (symmetric, 6 components) and `C_i` (9).
    WallImage,
    /// Shepard factor `gamma_i` (free-surface detection).
    Gamma,
    /// Wall moment `M_i`, the symmetric part of `sum_b (r_b - r_i) (x) n_b W_ib s_b`.
    WallMoment,
    /// Renormalisation matrix `L_i` (symmetric, 6 components).
    Renormalisation,
    /// Smallest eigenvalue of the wall-completed `B_i`.
    Lambda,
    /// Marrone's candidate normal `-nu_i / |nu_i|`.
    CandidateNormal,
    /// Free-surface flag.
    FreeSurface,
    /// Unit surface normal from `<grad lambda>`.
    Normal,
    /// Renormalised density gradient `G_i`.
    DensityGradient,
    /// Shifting velocity.
    Shifting,
    /// Acceleration `du/dt`.
    Acceleration,
    /// Fluid neighbour count per particle.
    NeighbourCount,
    /// `drho/dt`.
    DensityRate,
    /// The time step (one f64).
    StepSize,
    /// Energy audit: each particle's acceleration by term.
    AccTerms,
    /// Energy audit: each particle's density rate by term.
    RateTerms,
}

/// What a buffer has one item of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Items {
    /// One per fluid particle.
    Particle,
    /// One per boundary element.
    Element,
    /// The cell of each particle and the start of each cell.
    Grid,
    /// A single value.
    One,
}

impl Buffer {
    /// Every buffer, in declaration order (`ALL[b as usize] == b`).
    pub const ALL: [Buffer; 25] = [
        Buffer::Position,
        Buffer::Velocity,
        Buffer::Density,
        Buffer::Mass,
        Buffer::Id,
        Buffer::Elements,
        Buffer::Cells,
        Buffer::WallGradient,
        Buffer::ShiftWall,
        Buffer::WallImage,
        Buffer::Gamma,
        Buffer::WallMoment,
        Buffer::Renormalisation,
        Buffer::Lambda,
        Buffer::CandidateNormal,
        Buffer::FreeSurface,
        Buffer::Normal,
        Buffer::DensityGradient,
        Buffer::Shifting,
        Buffer::Acceleration,
        Buffer::NeighbourCount,
        Buffer::DensityRate,
        Buffer::StepSize,
        Buffer::AccTerms,
        Buffer::RateTerms,
    ];

    /// 4-byte words per item.
    pub fn components(self) -> usize {
        match self {
            Buffer::Position
            | Buffer::Velocity
            | Buffer::WallGradient
            | Buffer::ShiftWall
            | Buffer::CandidateNormal
            | Buffer::Normal
            | Buffer::DensityGradient
            | Buffer::Acceleration
            | Buffer::Shifting => 3,
            Buffer::WallMoment | Buffer::Renormalisation => 6,
            Buffer::WallImage => 15,
            Buffer::Elements => 11,
            Buffer::StepSize => 2,
            Buffer::AccTerms => 3 * crate::audit::N_ACC,
            Buffer::RateTerms => crate::audit::N_RATE,
            _ => 1,
        }
    }

    /// What the buffer has one item of.
    pub fn items(self) -> Items {
        match self {
            Buffer::Elements => Items::Element,
            Buffer::Cells => Items::Grid,
            Buffer::StepSize => Items::One,
            _ => Items::Particle,
        }
    }

    /// `n` items at the buffer's value before any pass writes it (a Shepard
    /// factor and `lambda` of 1, the identity for `L`, zeros otherwise).
    /// Not for `Elements` and `Cells`, which the backend builds.
    pub fn initial(self, n: usize) -> Data {
        use Buffer as B;
        match self {
            B::Position
            | B::Velocity
            | B::WallGradient
            | B::ShiftWall
            | B::CandidateNormal
            | B::Normal
            | B::DensityGradient
            | B::Shifting
            | B::Acceleration => Data::V3(vec![[0.0; 3]; n]),
            B::Density | B::Mass | B::DensityRate => Data::F32(vec![0.0; n]),
            B::Gamma | B::Lambda => Data::F32(vec![1.0; n]),
            B::Id | B::FreeSurface | B::NeighbourCount => Data::U32(vec![0; n]),
            B::WallMoment => Data::Sym(vec![[0.0; 6]; n]),
            B::Renormalisation => Data::Sym(vec![crate::passes::SYM_I; n]),
            B::WallImage => Data::Image(vec![[0.0; 15]; n]),
            B::StepSize => Data::F64(vec![0.0; n]),
            B::AccTerms => Data::AccTerms(vec![[[0.0; 3]; crate::audit::N_ACC]; n]),
            B::RateTerms => Data::RateTerms(vec![[0.0; crate::audit::N_RATE]; n]),
            B::Elements | B::Cells => panic!("{self:?} is built by the backend"),
        }
    }
}

/// Passes of one step, in the order they run, and the output passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PassKind {
    /// Wall sums of each particle.
    Geometry,
    /// `B_i`, `L_i`, `lambda_i` and candidate normals (fluid loop).
    Renormalisation,
    /// `G_i`, free-surface flags, `<grad lambda>` normals (fluid loop).
    Gradients,
    /// Shifting velocities (fluid loop).
    Shifting,
    /// Accelerations (fluid loop).
    Momentum,
    /// The time step from the largest speed and acceleration (a reduction).
    TimeStep,
    /// Leapfrog kick `u += dt a` and the wall bounce.
    Kick,
    /// Continuity with the δ term at the half-step velocity.
    Continuity,
    /// Leapfrog drift of positions and densities.
    Integrate,
    /// Counting sort of the particles by cell, carrying the buffers read
    /// after the step.
    GridSort,
    /// Element pressures and the force and moment on the tank (on output).
    Loads,
    /// Height gauges and wall pressure sensors (on output).
    Probes,
}

/// One pass with its declared inputs and outputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PassSpec {
    /// What it does.
    pub kind: PassKind,
    /// Buffers read.
    pub inputs: Vec<Buffer>,
    /// Buffers written.
    pub outputs: Vec<Buffer>,
    /// Options that change what the pass computes (for reports).
    pub options: Vec<String>,
}

impl PassSpec {
    /// Declared inputs and outputs, each once.
    pub fn buffers(&self) -> Vec<Buffer> {
        let mut v: Vec<Buffer> = self.inputs.iter().chain(&self.outputs).copied().collect();
        v.sort_by_key(|b| *b as u32);
        v.dedup();
        v
    }
}

/// A buffer the plan allocates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BufferSpec {
    /// Which buffer.
    pub buffer: Buffer,
    /// 4-byte words per item.
    pub components: usize,
    /// What it has one item of.
    pub items: Items,
}

/// The ordered passes and the buffers they need.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Passes of one step, in execution order.
    pub passes: Vec<PassSpec>,
    /// Passes run when the backend reports (after a step).
    pub outputs: Vec<PassSpec>,
    /// Buffers allocated (the state buffers first).
    pub buffers: Vec<BufferSpec>,
}

/// Buffers that exist before any pass runs: the state, the elements, and
/// the cells of the sorted state.
pub const STATE: [Buffer; 7] = [
    Buffer::Position,
    Buffer::Velocity,
    Buffer::Density,
    Buffer::Mass,
    Buffer::Id,
    Buffer::Elements,
    Buffer::Cells,
];

/// Collects pass specifications.
struct Passes(Vec<PassSpec>);

impl Passes {
    fn push(&mut self, kind: PassKind, inputs: Vec<Buffer>, outputs: Vec<Buffer>) -> &mut PassSpec {
        self.0.push(PassSpec {
            kind,
            inputs,
            outputs,
            options: vec![],
        });
        self.0.last_mut().expect("pushed")
    }
}

/// `v` with `b` appended when `on`.
fn with(mut v: Vec<Buffer>, on: bool, b: &[Buffer]) -> Vec<Buffer> {
    if on {
        v.extend_from_slice(b);
    }
    v
}

impl Plan {
    /// The plan for these parameters.
    pub fn build(p: &Params) -> Plan {
        let mut step = Passes(Vec::new());
        Self::evaluation(p, &mut step);
        Self::integration(p, &mut step);
        let mut out = Passes(Vec::new());
        Self::reports(p, &mut out);
        let (mut passes, mut outputs) = (step.0, out.0);
        for pass in passes.iter_mut().chain(outputs.iter_mut()) {
            for v in [&mut pass.inputs, &mut pass.outputs] {
                v.sort_by_key(|b| *b as u32);
                v.dedup();
            }
        }
        let mut buffers: Vec<BufferSpec> = STATE
            .iter()
            .map(|&b| BufferSpec {
                buffer: b,
                components: b.components(),
                items: b.items(),
            })
            .collect();
        for pass in passes.iter().chain(&outputs) {
            for b in pass.buffers() {
                if !buffers.iter().any(|s| s.buffer == b) {
                    buffers.push(BufferSpec {
                        buffer: b,
                        components: b.components(),
                        items: b.items(),
                    });
                }
            }
        }
        Plan {
            passes,
            outputs,
            buffers,
        }
    }

    /// The passes that evaluate the rates at the current state.
    fn evaluation(p: &Params, s: &mut Passes) {
        use Buffer as B;
        use PassKind as K;
        let fs = p.free_surface;
        let sh = p.shifting;
        let fluid = vec![B::Position, B::Density, B::Mass, B::Cells];
        s.push(
            K::Geometry,
            vec![B::Position, B::Density, B::Cells, B::Elements],
            with(
                with(vec![B::WallGradient, B::WallImage], sh, &[B::ShiftWall]),
                fs,
                &[B::Gamma, B::WallMoment],
            ),
        );
        // L and G always: the walls' image needs G (and so do the full δ
        // term, shifting's transport and free-surface detection).
        s.push(
            K::Renormalisation,
            with(
                fluid.clone(),
                fs,
                &[B::Gamma, B::WallGradient, B::WallMoment],
            ),
            with(
                vec![B::Renormalisation],
                fs,
                &[B::Lambda, B::CandidateNormal],
            ),
        );
        s.push(
            K::Gradients,
            with(
                with(fluid.clone(), true, &[B::Renormalisation]),
                fs,
                &[B::Lambda, B::CandidateNormal, B::WallGradient],
            ),
            with(
                with(vec![B::DensityGradient], fs, &[B::FreeSurface]),
                fs && p.normals,
                &[B::Normal],
            ),
        );
        if sh {
            s.push(
                K::Shifting,
                with(
                    with(fluid.clone(), true, &[B::ShiftWall]),
                    p.normals,
                    &[B::FreeSurface, B::Normal],
                ),
                vec![B::Shifting],
            );
        }
        let mut inp = fluid;
        inp.extend([
            B::Velocity,
            B::WallGradient,
            B::WallImage,
            B::DensityGradient,
        ]);
        // Shifting's transport `(du . grad) u` is L-renormalised.
        let inp = with(inp, sh, &[B::Shifting, B::Renormalisation]);
        let inp = with(inp, p.sigma > 0.0, &[B::Normal, B::Renormalisation]);
        let inp = with(inp, p.wall == WallSlip::NoSlip, &[B::Elements]);
        let out = with(
            vec![B::Acceleration, B::NeighbourCount],
            p.energy_audit,
            &[B::AccTerms],
        );
        let m = s.push(K::Momentum, inp, out);
        for (on, o) in [
            (sh, "consistent_shifting"),
            (p.sigma > 0.0, "surface_tension"),
            (p.wall == WallSlip::NoSlip, "no_slip"),
            (p.freeze_positions, "frozen_reference"),
        ] {
            if on {
                m.options.push(o.into());
            }
        }
    }

    /// The passes that advance the state by one step and sort it.
    fn integration(p: &Params, s: &mut Passes) {
        use Buffer as B;
        use PassKind as K;
        let sh = p.shifting;
        let audit = p.energy_audit;
        let guard = p.penetration_guard;
        s.push(
            K::TimeStep,
            vec![B::Velocity, B::Acceleration],
            vec![B::StepSize],
        );
        let inp = vec![B::Velocity, B::Acceleration, B::StepSize];
        let inp = with(inp, guard, &[B::Position, B::Mass, B::Cells, B::Elements]);
        let inp = with(inp, guard && sh, &[B::Shifting]);
        let inp = with(inp, audit, &[B::Mass, B::AccTerms]);
        let out = with(
            vec![B::Velocity, B::Acceleration],
            guard && sh,
            &[B::Shifting],
        );
        let k = s.push(K::Kick, inp, out);
        if guard {
            k.options.push("wall_bounce".into());
        }
        let inp = vec![
            B::Position,
            B::Density,
            B::Mass,
            B::Cells,
            B::Velocity,
            B::WallGradient,
        ];
        // G: the full δ term's, and the shifting transport's `du . G`.
        let inp = with(
            inp,
            p.diffusion == Diffusion::Full || sh,
            &[B::DensityGradient],
        );
        let inp = with(inp, sh, &[B::Shifting]);
        // The audit integrates the rates' work over the step.
        let inp = with(inp, audit, &[B::StepSize]);
        let out = with(vec![B::DensityRate], audit, &[B::RateTerms]);
        s.push(K::Continuity, inp, out)
            .options
            .push(format!("diffusion={:?}", p.diffusion).to_lowercase());
        let inp = vec![
            B::Position,
            B::Velocity,
            B::Density,
            B::DensityRate,
            B::StepSize,
            B::NeighbourCount,
        ];
        let inp = with(inp, sh, &[B::Shifting]);
        let inp = with(inp, sh && audit, &[B::Mass]);
        let out = with(vec![B::Density], !p.freeze_positions, &[B::Position]);
        s.push(K::Integrate, inp, out);
        let carried = Self::carried(&s.0);
        let mut inp = vec![B::Position, B::Cells];
        inp.extend(&carried);
        let mut out = vec![B::Cells];
        out.extend(&carried);
        s.push(K::GridSort, inp, out);
    }

    /// Per-particle buffers the sort reorders with the particles: the state
    /// and what is read after the step (by the outputs, the guards and
    /// the snapshots) before a pass rewrites it.
    fn carried(passes: &[PassSpec]) -> Vec<Buffer> {
        use Buffer as B;
        let planned = |b: B| passes.iter().any(|s| s.outputs.contains(&b));
        let mut v = vec![B::Position, B::Velocity, B::Density, B::Mass, B::Id];
        for b in [
            B::Acceleration,
            B::NeighbourCount,
            B::WallImage,
            B::DensityGradient,
            B::Gamma,
            B::FreeSurface,
            B::Normal,
            B::Shifting,
        ] {
            if planned(b) {
                v.push(b);
            }
        }
        v
    }

    /// The passes run when the backend reports.
    fn reports(p: &Params, s: &mut Passes) {
        use Buffer as B;
        use PassKind as K;
        s.push(
            K::Loads,
            vec![
                B::Position,
                B::Velocity,
                B::Density,
                B::Mass,
                B::Cells,
                B::Elements,
                B::WallImage,
                B::DensityGradient,
                B::Acceleration,
            ],
            vec![],
        );
        if p.probes {
            s.push(
                K::Probes,
                vec![B::Position, B::Density, B::Mass, B::Cells, B::Elements],
                vec![],
            );
        }
    }

    /// Check that every pass's inputs are state buffers or produced by an
    /// earlier pass, and the outputs' by the step.
    pub fn validate(&self) -> Result<(), SolverError> {
        let mut have: Vec<Buffer> = STATE.to_vec();
        for (k, pass) in self.passes.iter().chain(&self.outputs).enumerate() {
            for b in &pass.inputs {
                if !have.contains(b) {
                    return Err(SolverError::Plan(format!(
                        "pass {k} ({:?}) reads {:?}, which no earlier pass writes",
                        pass.kind, b
                    )));
                }
            }
            have.extend(pass.outputs.iter().copied());
        }
        Ok(())
    }

    /// Fluid-pair loops of one step (the evaluation's fluid passes and
    /// continuity): what one fluid pass's pair count is multiplied by for
    /// the step's pair interactions.
    pub fn fluid_loops(&self) -> u64 {
        use PassKind as K;
        self.passes
            .iter()
            .filter(|p| {
                matches!(
                    p.kind,
                    K::Renormalisation | K::Gradients | K::Shifting | K::Momentum | K::Continuity
                )
            })
            .count() as u64
    }

    /// Whether the plan has a pass of this kind.
    pub fn has_pass(&self, kind: PassKind) -> bool {
        self.passes
            .iter()
            .chain(&self.outputs)
            .any(|p| p.kind == kind)
    }

    /// The pass of this kind.
    pub fn pass(&self, kind: PassKind) -> Option<&PassSpec> {
        self.passes
            .iter()
            .chain(&self.outputs)
            .find(|p| p.kind == kind)
    }

    /// Whether the plan allocates this buffer.
    pub fn has_buffer(&self, b: Buffer) -> bool {
        self.buffers.iter().any(|s| s.buffer == b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_lists_every_buffer_at_its_index() {
        for (k, b) in Buffer::ALL.iter().enumerate() {
            assert_eq!(*b as usize, k, "{b:?}");
        }
        // The last variant is the last of ALL: none is missing at the end.
        assert_eq!(Buffer::RateTerms as usize + 1, Buffer::ALL.len());
    }
}
