//! The simulation: state in cell-sorted structure-of-arrays order, the
//! buffers the plan asks for, and one step of the scheme.

use crate::audit::{self, AccTerms, EnergyAudit, RateTerms};
use crate::integrate;
use crate::kernel::Kernel;
use crate::neighbours::{permute, CellSort, Grid};
use crate::params::Params;
use crate::passes::{self, Env, FluidView, FrameAcc, Sym, V3};
use crate::plan::{Buffer, PassKind, Plan};
use crate::types::*;
use crate::walls::Walls;
use rayon::prelude::*;
use slosh_case::scene::WallSlip;
use slosh_case::Case;
use std::time::Instant;

mod ledger;
mod outputs;

/// Wall time spent in each pass since the start (s).
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct PassTimes {
    /// Wall sums (and the Shepard factor) per particle.
    pub geometry: f64,
    /// Renormalisation matrix and `lambda`.
    pub renormalisation: f64,
    /// Density gradient and free-surface flags.
    pub gradients: f64,
    /// Shifting velocities.
    pub shifting: f64,
    /// Momentum.
    pub momentum: f64,
    /// Continuity.
    pub continuity: f64,
    /// Kick, drift and penetration guard.
    pub integrate: f64,
    /// Cell sort and permutation.
    pub sort: f64,
    /// Guards and the backup of the state.
    pub guards: f64,
}

/// Copy of the state before a step, restored when a guard trips.
#[derive(Debug, Clone, Default)]
struct Backup {
    id: Vec<u32>,
    pos: Vec<V3>,
    vel: Vec<V3>,
    rho: Vec<f32>,
    mass: Vec<f32>,
    counters: GuardCounters,
}

/// A running SPH simulation of one case (see method.md).
pub struct Simulation {
    params: Params,
    plan: Plan,
    grid: Grid,
    kernel: Kernel,
    walls: Walls,
    sort: CellSort,
    // State, cell-sorted.
    id: Vec<u32>,
    pos: Vec<V3>,
    vel: Vec<V3>,
    rho: Vec<f32>,
    mass: Vec<f32>,
    // Rates of the last evaluation (used by the next predictor).
    acc: Vec<V3>,
    drho: Vec<f32>,
    shift: Vec<V3>,
    // Outputs of the evaluation.
    neighbours: Vec<u32>,
    gamma: Vec<f32>,
    wall_gradient: Vec<V3>,
    shift_wall: Vec<V3>,
    wall_image: Vec<passes::Image>,
    wall_moment: Vec<Sym>,
    renorm: Vec<Sym>,
    lambda: Vec<f32>,
    cand: Vec<V3>,
    free_surface: Vec<u32>,
    normal: Vec<V3>,
    grad_rho: Vec<V3>,
    // Load of the wall bounce in the last step.
    bounce_load: Loads,
    probes: Vec<crate::probes::Resolved>,
    backup: Backup,
    // Energy audit: per-particle term rates of the last evaluation and the
    // cumulative work (empty and unused when the audit is off).
    audit_acc: Vec<AccTerms>,
    audit_rate: Vec<RateTerms>,
    audit: EnergyAudit,
    // Frozen positions: the accelerations of the first evaluation.
    frozen_acc: Vec<V3>,
    frozen_audit: Vec<AccTerms>,
    scratch3: Vec<V3>,
    scratch1: Vec<f32>,
    scratch_u: Vec<u32>,
    t: f64,
    steps: u64,
    dt_last: f64,
    counters: GuardCounters,
    potential_ref: f64,
    pairs_total: u64,
    last_frame: Option<FrameState>,
    fluid_passes: u64,
    times: PassTimes,
}

fn alloc<T: Clone>(on: bool, n: usize, v: T) -> Vec<T> {
    if on {
        vec![v; n]
    } else {
        Vec::new()
    }
}

impl Simulation {
    /// Validate the case, build and check the plan, allocate the planned
    /// buffers and sort the particles.
    pub fn new(case: &Case) -> Result<Simulation, SolverError> {
        let params = Params::from_case(case)?;
        let plan = Plan::build(&params);
        plan.validate()?;
        let fl = &case.fluid;
        let n = fl.position.len();
        if n == 0 {
            return Err(SolverError::InvalidCase(
                "fluid_position: no fluid particles".into(),
            ));
        }
        if case.meta.n_fluid != n {
            return Err(SolverError::InvalidCase(format!(
                "meta.n_fluid = {} but fluid_position has {n} rows",
                case.meta.n_fluid
            )));
        }
        for (name, len) in [
            ("fluid_density", fl.density.len()),
            ("fluid_mass", fl.mass.len()),
        ] {
            if len != n {
                return Err(SolverError::InvalidCase(format!(
                    "{name} has {len} rows, fluid_position has {n}"
                )));
            }
        }
        if !fl.velocity.is_empty() && fl.velocity.len() != n {
            return Err(SolverError::InvalidCase(format!(
                "fluid_velocity has {} rows, fluid_position has {n}",
                fl.velocity.len()
            )));
        }
        for i in 0..n {
            let ok = fl.position[i].iter().all(|c| c.is_finite())
                && fl.density[i].is_finite()
                && fl.density[i] > 0.0
                && fl.mass[i].is_finite()
                && fl.mass[i] > 0.0
                && (fl.velocity.is_empty() || fl.velocity[i].iter().all(|c| c.is_finite()));
            if !ok {
                return Err(SolverError::InvalidCase(format!(
                    "fluid particle {i}: non-finite or non-positive position/density/mass"
                )));
            }
        }
        if case.boundary.centroid.len() != case.meta.n_boundary {
            return Err(SolverError::InvalidCase(format!(
                "meta.n_boundary = {} but boundary_centroid has {} rows",
                case.meta.n_boundary,
                case.boundary.centroid.len()
            )));
        }
        let grid = Grid::new(params.tank_min, params.tank_max, params.h)?;
        let walls = Walls::new(&case.boundary, &grid)?;
        let kernel = Kernel::new(params.h);
        let rho0 = params.rho0 as f32;
        let fs = params.free_surface;
        let sh = params.shifting;
        // Renormalisation, gradients and momentum always; shifting if on.
        let fluid_passes = 3 + sh as u64;
        let mut sim = Simulation {
            sort: CellSort::new(&grid, n),
            id: (0..n as u32).collect(),
            pos: fl.position.clone(),
            vel: if fl.velocity.is_empty() {
                vec![[0.0; 3]; n]
            } else {
                fl.velocity.clone()
            },
            rho: fl.density.iter().map(|r| r - rho0).collect(),
            mass: fl.mass.clone(),
            acc: vec![[0.0; 3]; n],
            drho: vec![0.0; n],
            shift: alloc(sh, n, [0.0; 3]),
            neighbours: vec![0; n],
            gamma: alloc(fs, n, 1.0),
            wall_gradient: vec![[0.0; 3]; n],
            shift_wall: alloc(sh, n, [0.0; 3]),
            wall_image: vec![[0.0; 15]; n],
            wall_moment: alloc(fs, n, [0.0; 6]),
            renorm: vec![passes::SYM_I; n],
            lambda: alloc(fs, n, 1.0),
            cand: alloc(fs, n, [0.0; 3]),
            free_surface: alloc(fs, n, 0),
            normal: alloc(params.normals, n, [0.0; 3]),
            grad_rho: vec![[0.0; 3]; n],
            bounce_load: Loads::default(),
            probes: Vec::new(),
            backup: Backup::default(),
            audit_acc: alloc(params.energy_audit, n, [[0.0; 3]; audit::N_ACC]),
            audit_rate: alloc(params.energy_audit, n, [0.0; audit::N_RATE]),
            audit: EnergyAudit::default(),
            frozen_acc: Vec::new(),
            frozen_audit: Vec::new(),
            scratch3: Vec::with_capacity(n),
            scratch1: Vec::with_capacity(n),
            scratch_u: Vec::with_capacity(n),
            t: 0.0,
            steps: 0,
            dt_last: 0.0,
            counters: GuardCounters::default(),
            potential_ref: 0.0,
            pairs_total: 0,
            last_frame: None,
            fluid_passes,
            times: PassTimes::default(),
            params,
            plan,
            grid,
            kernel,
            walls,
        };
        sim.potential_ref = sim.potential_world(&FrameState::at_rest(0.0));
        sim.probes = crate::probes::resolve(
            &case.meta.scene.probes,
            &sim.env(),
            sim.params.tank_min,
            sim.params.tank_max,
        )?;
        sim.sort_particles();
        Ok(sim)
    }

    /// Continue from a checkpoint of the same case (exact when the
    /// checkpoint carries `rates` and `density_excess`).
    pub fn from_checkpoint(case: &Case, ck: &Checkpoint) -> Result<Simulation, SolverError> {
        let mut sim = Simulation::new(case)?;
        let n = sim.pos.len();
        let bad = |what: &str, len: usize| {
            SolverError::InvalidCase(format!(
                "checkpoint: {what} has {len} rows, the case has {n} particles"
            ))
        };
        for (what, len) in [
            ("id", ck.id.len()),
            ("position", ck.position.len()),
            ("velocity", ck.velocity.len()),
            ("density", ck.density.len()),
            ("mass", ck.mass.len()),
        ] {
            if len != n {
                return Err(bad(what, len));
            }
        }
        if !ck.rates.is_empty() && ck.rates.len() != n {
            return Err(bad("rates", ck.rates.len()));
        }
        if !ck.density_excess.is_empty() && ck.density_excess.len() != n {
            return Err(bad("density_excess", ck.density_excess.len()));
        }
        let mut seen = vec![false; n];
        for &i in &ck.id {
            if (i as usize) >= n || seen[i as usize] {
                return Err(SolverError::InvalidCase(format!(
                    "checkpoint: id {i} out of range or repeated"
                )));
            }
            seen[i as usize] = true;
        }
        let rho0 = sim.params.rho0 as f32;
        sim.id = ck.id.clone();
        sim.pos = ck.position.clone();
        sim.vel = ck.velocity.clone();
        sim.mass = ck.mass.clone();
        sim.rho = if ck.density_excess.is_empty() {
            ck.density.iter().map(|r| r - rho0).collect()
        } else {
            ck.density_excess.clone()
        };
        sim.t = ck.t;
        sim.steps = ck.steps;
        sim.dt_last = ck.dt;
        sim.counters = ck.counters;
        sim.potential_ref = ck.potential_ref;
        sim.sort_particles();
        Ok(sim)
    }

    /// The plan of passes.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The resolved parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Physical time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Last time step (s).
    pub fn last_dt(&self) -> f64 {
        self.dt_last
    }

    /// Number of fluid particles.
    pub fn n_particles(&self) -> usize {
        self.pos.len()
    }

    /// Number of boundary elements.
    pub fn n_elements(&self) -> usize {
        self.walls.len()
    }

    /// Wall time spent in each pass so far.
    pub fn pass_times(&self) -> PassTimes {
        self.times
    }

    /// Fluid-fluid pairs one fluid pass visits per step, at the last step.
    pub fn pairs_per_pass(&self) -> u64 {
        self.neighbours.iter().map(|&n| n as u64).sum()
    }

    /// Guard counters.
    pub fn counters(&self) -> GuardCounters {
        self.counters
    }

    /// Cumulative fluid-fluid pair evaluations (all fluid passes).
    pub fn pair_interactions(&self) -> u64 {
        self.pairs_total
    }

    /// Buffers actually allocated: (plan name, items, f32/u32 components).
    pub fn buffers(&self) -> Vec<(Buffer, usize, usize)> {
        let mut v = vec![
            (Buffer::Position, self.pos.len(), 3),
            (Buffer::Velocity, self.vel.len(), 3),
            (Buffer::Density, self.rho.len(), 1),
            (Buffer::Mass, self.mass.len(), 1),
            (Buffer::Id, self.id.len(), 1),
            (Buffer::Elements, self.walls.len(), 11),
            (Buffer::Cells, self.sort.cell.len(), 1),
            (Buffer::Gamma, self.gamma.len(), 1),
            (Buffer::WallGradient, self.wall_gradient.len(), 3),
            (Buffer::ShiftWall, self.shift_wall.len(), 3),
            (Buffer::WallImage, self.wall_image.len(), 15),
            (Buffer::WallMoment, self.wall_moment.len(), 6),
            (Buffer::Renormalisation, self.renorm.len(), 6),
            (Buffer::Lambda, self.lambda.len(), 1),
            (Buffer::CandidateNormal, self.cand.len(), 3),
            (Buffer::FreeSurface, self.free_surface.len(), 1),
            (Buffer::Normal, self.normal.len(), 3),
            (Buffer::DensityGradient, self.grad_rho.len(), 3),
            (Buffer::Acceleration, self.acc.len(), 3),
            (Buffer::DensityRate, self.drho.len(), 1),
            (Buffer::Shifting, self.shift.len(), 3),
            (Buffer::NeighbourCount, self.neighbours.len(), 1),
        ];
        v.retain(|b| b.1 > 0);
        v
    }

    fn sort_particles(&mut self) {
        self.sort.sort(&self.grid, &self.pos);
        let p = &self.sort.perm;
        permute(&mut self.pos, &mut self.scratch3, p);
        permute(&mut self.vel, &mut self.scratch3, p);
        permute(&mut self.shift, &mut self.scratch3, p);
        permute(&mut self.rho, &mut self.scratch1, p);
        permute(&mut self.mass, &mut self.scratch1, p);
        permute(&mut self.id, &mut self.scratch_u, p);
        permute(&mut self.neighbours, &mut self.scratch_u, p);
        permute(&mut self.free_surface, &mut self.scratch_u, p);
        permute(&mut self.normal, &mut self.scratch3, p);
    }

    fn env(&self) -> Env<'_> {
        env_of(&self.grid, self.kernel, &self.walls, &self.params)
    }

    /// Evaluate the accelerations (and the shifting velocities) at the
    /// current (sorted) state. Returns the fluid pairs visited.
    fn evaluate(&mut self, frame: &FrameState) -> u64 {
        let p = &self.params;
        let fr = FrameAcc::new(frame, p.gravity, p.pivot);
        let env = env_of(&self.grid, self.kernel, &self.walls, p);
        let view = view_of(&self.pos, &self.vel, &self.rho, &self.mass, &self.sort);
        let fs = p.free_surface;
        let t0 = Instant::now();
        passes::geometry::run(
            &env,
            &passes::geometry::Consts::new(p, &self.kernel),
            &view,
            &fr,
            passes::geometry::Outputs {
                wall_gradient: &mut self.wall_gradient,
                shift_wall: &mut self.shift_wall,
                wall_image: &mut self.wall_image,
                gamma: &mut self.gamma,
                wall_moment: &mut self.wall_moment,
            },
        );
        let t1 = Instant::now();
        self.times.geometry += (t1 - t0).as_secs_f64();
        let wp = fs.then(|| passes::renorm::WallParts {
            gamma: &self.gamma,
            wall_gradient: &self.wall_gradient,
            wall_moment: &self.wall_moment,
        });
        passes::renorm::run(
            &env,
            &view,
            wp,
            &mut self.renorm,
            &mut self.lambda,
            &mut self.cand,
        );
        let t3 = Instant::now();
        self.times.renormalisation += (t3 - t1).as_secs_f64();
        let si = fs.then(|| passes::gradients::SurfaceIn {
            lambda: &self.lambda,
            cand: &self.cand,
            wall_gradient: &self.wall_gradient,
        });
        passes::gradients::run(
            &env,
            &view,
            &self.renorm,
            si,
            &mut self.grad_rho,
            &mut self.free_surface,
            &mut self.normal,
        );
        let t4 = Instant::now();
        self.times.gradients += (t4 - t3).as_secs_f64();
        if p.shifting {
            let inp = passes::shifting::Inputs {
                shift_wall: &self.shift_wall,
                free_surface: &self.free_surface,
                normal: &self.normal,
            };
            let c = passes::shifting::Consts::new(p, &self.kernel);
            self.counters.shifting_capped +=
                passes::shifting::run(&env, &c, &view, &inp, &mut self.shift);
        }
        let t5 = Instant::now();
        self.times.shifting += (t5 - t4).as_secs_f64();
        let inputs = passes::momentum::Inputs {
            wall_gradient: &self.wall_gradient,
            wall_image: &self.wall_image,
            grad_rho: &self.grad_rho,
            shift: &self.shift,
            normal: &self.normal,
            l: &self.renorm,
        };
        let pairs = passes::momentum::run(
            &env,
            &passes::momentum::Consts::new(p),
            &view,
            &inputs,
            &fr,
            passes::momentum::Outputs {
                acc: &mut self.acc,
                neighbours: &mut self.neighbours,
                audit: &mut self.audit_acc,
            },
        );
        self.times.momentum += t5.elapsed().as_secs_f64();
        self.last_frame = Some(*frame);
        pairs * self.fluid_passes
    }

    /// Continuity pass at the current positions and velocities into `drho`.
    fn continuity(&mut self) {
        let p = &self.params;
        let env = env_of(&self.grid, self.kernel, &self.walls, p);
        let view = view_of(&self.pos, &self.vel, &self.rho, &self.mass, &self.sort);
        let inp = passes::continuity::Inputs {
            wall_gradient: &self.wall_gradient,
            grad_rho: &self.grad_rho,
            shift: &self.shift,
        };
        let fr = self.last_frame_acc();
        passes::continuity::run(
            &env,
            &passes::continuity::Consts::new(p),
            &view,
            &inp,
            &fr,
            &mut self.drho,
            &mut self.audit_rate,
        );
    }

    /// Advance one time step (see [`integrate`]); `frame(t)` gives the tank
    /// kinematics. On a guard trip the state is left at the last good step.
    pub fn step(&mut self, frame: &dyn Fn(f64) -> FrameState) -> Result<StepInfo, SolverError> {
        let pairs_pass = self.evaluate(&frame(self.t));
        if self.params.freeze_positions {
            self.subtract_frozen_reference();
        }
        let pairs = pairs_pass + pairs_pass / self.fluid_passes;
        let u_max = integrate::max_norm(&self.vel);
        let a_max = integrate::max_norm(&self.acc);
        let dt = integrate::time_step(&self.params, u_max, a_max);
        if !(dt.is_finite() && dt >= self.params.min_dt) {
            return Err(self.trip(
                "dt_collapse",
                format!(
                    "time step {dt:.3e} s below the floor {:.3e} s",
                    self.params.min_dt
                ),
                None,
            ));
        }
        let t0 = Instant::now();
        self.save_backup();
        let t1 = Instant::now();
        self.times.guards += (t1 - t0).as_secs_f64();
        if self.params.energy_audit {
            self.audit_kick(dt);
        }
        let b = integrate::kick_and_bounce(
            &self.grid,
            &self.walls,
            self.params.penetration_guard,
            dt,
            self.params.dr as f32,
            &self.pos,
            &self.sort.cell,
            &self.mass,
            self.params.pivot,
            &mut self.vel,
            &mut self.acc,
            &mut self.shift,
        );
        self.counters.penetration += b.fired;
        self.audit.guard += b.work;
        self.bounce_load = Loads {
            force: b.force,
            moment: b.moment,
        };
        let t2 = Instant::now();
        self.continuity();
        let t3 = Instant::now();
        self.times.continuity += (t3 - t2).as_secs_f64();
        if self.params.energy_audit {
            self.audit_continuity(dt);
            self.audit_shift_drift(dt);
        }
        integrate::drift(
            dt,
            &mut self.pos,
            &mut self.rho,
            &self.vel,
            &self.shift,
            &self.drho,
            !self.params.freeze_positions,
        );
        let t4 = Instant::now();
        self.times.integrate += (t4 - t3 + (t2 - t1)).as_secs_f64();
        self.sort_particles();
        let t5 = Instant::now();
        self.times.sort += (t5 - t4).as_secs_f64();
        let t_new = self.t + dt;
        let tripped = self.check_guards();
        self.times.guards += t5.elapsed().as_secs_f64();
        if let Some((guard, cause, worst)) = tripped {
            let trip = GuardTrip {
                guard: guard.into(),
                cause,
                step: self.steps + 1,
                t: t_new,
                particle: worst.map(|k| (self.id[k] as usize, self.pos[k])),
            };
            self.restore_backup();
            return Err(SolverError::Guard(trip));
        }
        self.t = t_new;
        self.steps += 1;
        self.dt_last = dt;
        self.pairs_total += pairs;
        Ok(StepInfo {
            dt,
            t: self.t,
            pairs,
            u_max: integrate::max_norm(&self.vel),
        })
    }

    fn trip(&self, guard: &str, cause: String, worst: Option<usize>) -> SolverError {
        SolverError::Guard(GuardTrip {
            guard: guard.into(),
            cause,
            step: self.steps,
            t: self.t,
            particle: worst.map(|k| (self.id[k] as usize, self.pos[k])),
        })
    }

    fn save_backup(&mut self) {
        let b = &mut self.backup;
        b.id.clone_from(&self.id);
        b.pos.clone_from(&self.pos);
        b.vel.clone_from(&self.vel);
        b.rho.clone_from(&self.rho);
        b.mass.clone_from(&self.mass);
        b.counters = self.counters;
    }

    fn restore_backup(&mut self) {
        let b = &self.backup;
        self.id.clone_from(&b.id);
        self.pos.clone_from(&b.pos);
        self.vel.clone_from(&b.vel);
        self.rho.clone_from(&b.rho);
        self.mass.clone_from(&b.mass);
        self.counters = b.counters;
        self.sort_particles();
    }

    /// First guard that trips at the current state: (name, cause, worst index).
    fn check_guards(&self) -> Option<(&'static str, String, Option<usize>)> {
        let p = &self.params;
        let n = self.pos.len();
        let bad = (0..n).into_par_iter().find_first(|&i| {
            !(self.pos[i].iter().all(|c| c.is_finite())
                && self.vel[i].iter().all(|c| c.is_finite())
                && self.rho[i].is_finite())
        });
        if let Some(i) = bad {
            return Some((
                "non_finite",
                format!(
                    "particle {} has a non-finite position, velocity or density",
                    self.id[i]
                ),
                Some(i),
            ));
        }
        let pad = 2.0 * p.h;
        let out = |i: usize| -> f64 {
            let x = self.pos[i];
            (0..3)
                .map(|k| (p.tank_min[k] - x[k] as f64).max(x[k] as f64 - p.tank_max[k]))
                .fold(f64::MIN, f64::max)
        };
        let (wi, wo) = (0..n)
            .into_par_iter()
            .map(|i| (i, out(i)))
            .reduce(|| (0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        if wo > pad {
            return Some((
                "leak",
                format!(
                    "particle {} is {wo:.4} m outside the tank box (limit 2h = {pad:.4} m)",
                    self.id[wi]
                ),
                Some(wi),
            ));
        }
        let (di, dv) = (0..n)
            .into_par_iter()
            .map(|i| (i, (self.rho[i] as f64).abs()))
            .reduce(|| (0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let dev = dv / p.rho0;
        if dev > p.max_density_deviation {
            return Some((
                "density",
                format!(
                    "density deviation {:.2} % > {:.2} %",
                    100.0 * dev,
                    100.0 * p.max_density_deviation
                ),
                Some(di),
            ));
        }
        let (ni, nv) = (0..n)
            .into_par_iter()
            .map(|i| (i, self.neighbours[i]))
            .reduce(|| (0, 0), |a, b| if b.1 > a.1 { b } else { a });
        if nv as usize > p.max_neighbours {
            return Some((
                "neighbours",
                format!("{nv} fluid neighbours > budget {}", p.max_neighbours),
                Some(ni),
            ));
        }
        None
    }
}

/// The passes' shared constants and geometry, from the fields they borrow
/// (a free function, so that a caller can mutate other fields meanwhile).
fn env_of<'a>(grid: &'a Grid, k: Kernel, walls: &'a Walls, p: &Params) -> Env<'a> {
    Env {
        grid,
        k,
        walls,
        rho0: p.rho0 as f32,
        c2: (p.c0 * p.c0) as f32,
        p0: p.p0 as f32,
        dr: p.dr as f32,
    }
}

/// Read-only view of the cell-sorted fluid arrays.
fn view_of<'a>(
    pos: &'a [V3],
    vel: &'a [V3],
    rho: &'a [f32],
    mass: &'a [f32],
    sort: &'a CellSort,
) -> FluidView<'a> {
    FluidView {
        pos,
        vel,
        rho,
        mass,
        cell: &sort.cell,
        start: &sort.start,
    }
}
