//! The plan: which passes run, in which order, reading and writing which
//! buffers. Built from [`Params`]; a switched-off term has no pass and no
//! buffer. [`Plan::validate`] checks that every input is produced earlier.

use crate::params::Params;
use crate::types::SolverError;
use serde::Serialize;
use slosh_case::scene::{Diffusion, PressureGradient, WallSlip};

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
    /// Shepard factor `gamma_i`.
    Gamma,
    /// `sum_b W_ib n_b s_b`.
    WallGradient,
    /// Wall part `sum_b (r_b - r_i) (x) n_b W_ib s_b` of `B_i` (symmetric part).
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
    /// Wall pressure `p_b` and wetness per element.
    WallPressure,
    /// Acceleration `du/dt`.
    Acceleration,
    /// `drho/dt`.
    DensityRate,
    /// Shifting velocity.
    Shifting,
    /// Fluid neighbour count per particle.
    NeighbourCount,
}

impl Buffer {
    /// f32 (or u32) components per item.
    pub fn components(self) -> usize {
        match self {
            Buffer::Position
            | Buffer::Velocity
            | Buffer::WallGradient
            | Buffer::CandidateNormal => 3,
            Buffer::Normal | Buffer::DensityGradient | Buffer::Acceleration | Buffer::Shifting => 3,
            Buffer::WallMoment | Buffer::Renormalisation => 6,
            Buffer::Elements => 11,
            _ => 1,
        }
    }

    /// Whether the buffer has one item per boundary element (else per particle).
    pub fn per_element(self) -> bool {
        matches!(self, Buffer::Elements | Buffer::WallPressure)
    }
}

/// Passes of one evaluation of the rates, plus the integrator steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PassKind {
    /// Counting sort of the particles by cell.
    GridSort,
    /// Shepard factor and wall sums of each particle (walls only).
    Geometry,
    /// `B_i`, `L_i`, `lambda_i` and candidate normals (fluid loop).
    Renormalisation,
    /// `G_i`, free-surface flags, `<grad lambda>` normals (fluid loop).
    Gradients,
    /// Wall pressure per element (fluid loop around each element).
    WallPressure,
    /// Momentum, shifting, surface tension (fluid and wall loops).
    Interaction,
    /// Leapfrog kick `u += dt a` and the penetration guard.
    Kick,
    /// Continuity with the δ term at the half-step velocity.
    Continuity,
    /// Leapfrog drift of positions and densities, and the guards.
    Integrate,
    /// Force and moment reduction over the elements.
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
        push(K::GridSort, vec![B::Position], vec![B::Cells], vec![]);
        push(
            K::WallPressure,
            vec![B::Position, B::Density, B::Mass, B::Cells, B::Elements],
            vec![B::WallPressure],
            vec![],
        );
        let mut geo_out = vec![B::Gamma, B::WallGradient];
        if p.free_surface {
            geo_out.push(B::WallMoment);
        }
        push(
            K::Geometry,
            vec![B::Position, B::Cells, B::Elements],
            geo_out,
            vec![],
        );
        if p.needs_renorm() {
            let mut inp = vec![B::Position, B::Density, B::Mass, B::Cells];
            let mut out = vec![B::Renormalisation];
            if p.free_surface {
                inp.extend([B::Gamma, B::WallGradient, B::WallMoment]);
                out.extend([B::Lambda, B::CandidateNormal]);
            }
            push(K::Renormalisation, inp, out, vec![]);
            let mut inp = vec![
                B::Position,
                B::Density,
                B::Mass,
                B::Cells,
                B::Renormalisation,
            ];
            let mut out = vec![];
            if p.diffusion == Diffusion::Full {
                out.push(B::DensityGradient);
            }
            if p.free_surface {
                inp.extend([B::Lambda, B::CandidateNormal]);
                out.push(B::FreeSurface);
                if p.normals {
                    out.push(B::Normal);
                }
            }
            push(K::Gradients, inp, out, vec![]);
        }
        let mut inp = vec![
            B::Position,
            B::Velocity,
            B::Density,
            B::Mass,
            B::Cells,
            B::Elements,
            B::Gamma,
            B::WallGradient,
            B::WallPressure,
        ];
        let mut out = vec![B::Acceleration, B::NeighbourCount];
        let mut opts: Vec<String> = vec![];
        if p.shifting {
            out.push(B::Shifting);
            opts.push("shifting".into());
            if p.free_surface {
                inp.push(B::FreeSurface);
                if p.normals {
                    inp.push(B::Normal);
                }
            }
        }
        match p.pressure_gradient {
            PressureGradient::Symmetric => {}
            PressureGradient::Hybrid => {
                inp.push(B::FreeSurface);
                opts.push("difference_pressure".into());
            }
            PressureGradient::WallTangential => {
                inp.push(B::FreeSurface);
                opts.push("wall_tangential_pressure".into());
            }
        }
        if p.sigma > 0.0 {
            inp.extend([B::Normal, B::Renormalisation]);
            opts.push("surface_tension".into());
        }
        if p.wall == WallSlip::NoSlip {
            opts.push("no_slip".into());
        }
        inp.sort_by_key(|b| *b as u32);
        inp.dedup();
        push(K::Interaction, inp, out, opts);
        let mut inp = vec![
            B::Position,
            B::Velocity,
            B::Density,
            B::Acceleration,
            B::DensityRate,
            B::NeighbourCount,
        ];
        if p.shifting {
            inp.push(B::Shifting);
        }
        push(
            K::Kick,
            vec![B::Velocity, B::Acceleration],
            vec![B::Velocity],
            vec![],
        );
        let mut cinp = vec![
            B::Position,
            B::Velocity,
            B::Density,
            B::Mass,
            B::Cells,
            B::Elements,
            B::Gamma,
            B::WallPressure,
        ];
        if p.diffusion == Diffusion::Full {
            cinp.push(B::DensityGradient);
        }
        push(
            K::Continuity,
            cinp,
            vec![B::DensityRate],
            vec![format!("diffusion={:?}", p.diffusion).to_lowercase()],
        );
        push(K::Integrate, inp, vec![B::Position, B::Density], vec![]);
        push(K::Loads, vec![B::WallPressure, B::Elements], vec![], vec![]);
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
