//! The plan: which passes run, in which order, reading and writing which
//! buffers. Built from [`Params`]; a switched-off term has no pass and no
//! buffer. [`Plan::validate`] checks that every input is produced earlier.

use crate::params::Params;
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
}

impl Buffer {
    /// f32 (or u32) components per item.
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
            _ => 1,
        }
    }

    /// Whether the buffer has one item per boundary element (else per particle).
    pub fn per_element(self) -> bool {
        matches!(self, Buffer::Elements)
    }
}

/// Passes of one step, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PassKind {
    /// Counting sort of the particles by cell.
    GridSort,
    /// Wall sums of each particle (walls only).
    Geometry,
    /// `B_i`, `L_i`, `lambda_i` and candidate normals (fluid loop).
    Renormalisation,
    /// `G_i`, free-surface flags, `<grad lambda>` normals (fluid loop).
    Gradients,
    /// Shifting velocities (fluid loop).
    Shifting,
    /// Accelerations (fluid loop).
    Momentum,
    /// Leapfrog kick `u += dt a` and the wall bounce.
    Kick,
    /// Continuity with the δ term at the half-step velocity.
    Continuity,
    /// Leapfrog drift of positions and densities, and the guards.
    Integrate,
    /// Element pressures and the force and moment on the tank (on output).
    Loads,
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

/// A buffer the plan allocates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BufferSpec {
    /// Which buffer.
    pub buffer: Buffer,
    /// Components per item.
    pub components: usize,
    /// Whether it has one item per element (else per particle).
    pub per_element: bool,
}

/// The ordered passes and the buffers they need.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Passes in execution order.
    pub passes: Vec<PassSpec>,
    /// Buffers allocated (the state buffers first).
    pub buffers: Vec<BufferSpec>,
}

/// Buffers that exist before any pass runs.
pub const STATE: [Buffer; 6] = [
    Buffer::Position,
    Buffer::Velocity,
    Buffer::Density,
    Buffer::Mass,
    Buffer::Id,
    Buffer::Elements,
];

impl Plan {
    /// The plan for these parameters.
    pub fn build(p: &Params) -> Plan {
        use Buffer as B;
        use PassKind as K;
        let mut passes = Vec::new();
        let mut push = |kind, inputs: Vec<Buffer>, outputs: Vec<Buffer>, options: Vec<String>| {
            passes.push(PassSpec {
                kind,
                inputs,
                outputs,
                options,
            })
        };
        let fs = p.free_surface;
        let full = p.diffusion == Diffusion::Full;
        push(K::GridSort, vec![B::Position], vec![B::Cells], vec![]);
        let mut out = vec![B::WallGradient, B::WallImage];
        if p.shifting {
            out.push(B::ShiftWall);
        }
        if fs {
            out.extend([B::Gamma, B::WallMoment]);
        }
        push(
            K::Geometry,
            vec![B::Position, B::Density, B::Cells, B::Elements],
            out,
            vec![],
        );
        let fluid = [B::Position, B::Density, B::Mass, B::Cells];
        // L and G: always, the walls' image needs G (and the full δ term,
        // shifting's transport and free-surface detection).
        let mut inp = fluid.to_vec();
        let mut out = vec![B::Renormalisation];
        if fs {
            inp.extend([B::Gamma, B::WallGradient, B::WallMoment]);
            out.extend([B::Lambda, B::CandidateNormal]);
        }
        push(K::Renormalisation, inp, out, vec![]);
        let mut inp = fluid.to_vec();
        inp.push(B::Renormalisation);
        let mut out = vec![B::DensityGradient];
        if fs {
            inp.extend([B::Lambda, B::CandidateNormal, B::WallGradient]);
            out.push(B::FreeSurface);
            if p.normals {
                out.push(B::Normal);
            }
        }
        push(K::Gradients, inp, out, vec![]);
        if p.shifting {
            let mut inp = fluid.to_vec();
            inp.push(B::ShiftWall);
            if p.normals {
                inp.extend([B::FreeSurface, B::Normal]);
            }
            push(K::Shifting, inp, vec![B::Shifting], vec![]);
        }
        let mut inp = fluid.to_vec();
        inp.extend([
            B::Velocity,
            B::WallGradient,
            B::WallImage,
            B::DensityGradient,
        ]);
        let mut opts: Vec<String> = vec![];
        if p.shifting {
            inp.push(B::Shifting);
            opts.push("consistent_shifting".into());
        }
        if p.sigma > 0.0 {
            inp.extend([B::Normal, B::Renormalisation]);
            opts.push("surface_tension".into());
        }
        if p.wall == WallSlip::NoSlip {
            inp.push(B::Elements);
            opts.push("no_slip".into());
        }
        push(
            K::Momentum,
            inp,
            vec![B::Acceleration, B::NeighbourCount],
            opts,
        );
        let mut inp = vec![B::Velocity, B::Acceleration, B::Position, B::Mass, B::Cells];
        let mut out = vec![B::Velocity, B::Acceleration];
        if p.penetration_guard {
            inp.push(B::Elements);
            opts_push(&mut out, p.shifting, B::Shifting);
        }
        if p.shifting {
            inp.push(B::Shifting);
        }
        push(K::Kick, inp, out, vec![]);
        let mut inp = fluid.to_vec();
        inp.extend([B::Velocity, B::WallGradient]);
        // G: the full δ term's, and the shifting transport's `du . G`.
        if full || p.shifting {
            inp.push(B::DensityGradient);
        }
        if p.shifting {
            inp.push(B::Shifting);
        }
        push(
            K::Continuity,
            inp,
            vec![B::DensityRate],
            vec![format!("diffusion={:?}", p.diffusion).to_lowercase()],
        );
        let mut inp = vec![
            B::Position,
            B::Velocity,
            B::Density,
            B::DensityRate,
            B::NeighbourCount,
        ];
        if p.shifting {
            inp.push(B::Shifting);
        }
        push(K::Integrate, inp, vec![B::Position, B::Density], vec![]);
        push(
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
            vec![],
        );
        for pass in &mut passes {
            pass.inputs.sort_by_key(|b| *b as u32);
            pass.inputs.dedup();
        }
        let mut buffers: Vec<BufferSpec> = Vec::new();
        for pass in &passes {
            for b in pass.inputs.iter().chain(pass.outputs.iter()) {
                if !buffers.iter().any(|s| s.buffer == *b) {
                    buffers.push(BufferSpec {
                        buffer: *b,
                        components: b.components(),
                        per_element: b.per_element(),
                    });
                }
            }
        }
        Plan { passes, buffers }
    }

    /// Check that every pass's inputs are state buffers or produced by an
    /// earlier pass.
    pub fn validate(&self) -> Result<(), SolverError> {
        let mut have: Vec<Buffer> = STATE.to_vec();
        for (k, pass) in self.passes.iter().enumerate() {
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

    /// Whether the plan has a pass of this kind.
    pub fn has_pass(&self, kind: PassKind) -> bool {
        self.passes.iter().any(|p| p.kind == kind)
    }

    /// Whether the plan allocates this buffer.
    pub fn has_buffer(&self, b: Buffer) -> bool {
        self.buffers.iter().any(|s| s.buffer == b)
    }
}

/// Pushes `b` onto `v` when `on`.
fn opts_push(v: &mut Vec<Buffer>, on: bool, b: Buffer) {
    if on {
        v.push(b);
    }
}
