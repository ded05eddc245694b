//! The CPU backend's schedule: each pass of the plan run on a [`Store`],
//! taking exactly the buffers the pass's switches (its `Consts`) name,
//! which are the buffers the plan declares for it.

use super::PassTimes;
use crate::audit::{self, AccTerms, EnergyAudit, RateTerms};
use crate::kernel::Kernel;
use crate::neighbours::{permute, Grid};
use crate::params::Params;
use crate::passes::{self, Env, FluidView, FrameAcc, Image, Sym, V3};
use crate::plan::{Buffer as B, PassKind, PassSpec};
use crate::store::{Data, Item, Missing, Store};
use crate::types::*;
use crate::walls::Walls;
use std::time::Instant;

/// The constants of every pass, built once from the parameters.
#[derive(Debug, Clone, Copy)]
pub struct PassConsts {
    /// Geometry.
    pub geometry: passes::geometry::Consts,
    /// Renormalisation.
    pub renorm: passes::renorm::Consts,
    /// Gradients.
    pub gradients: passes::gradients::Consts,
    /// Shifting.
    pub shifting: passes::shifting::Consts,
    /// Momentum.
    pub momentum: passes::momentum::Consts,
    /// Kick.
    pub kick: passes::kick::Consts,
    /// Continuity.
    pub continuity: passes::continuity::Consts,
    /// Integrate.
    pub integrate: passes::integrate::Consts,
}

impl PassConsts {
    /// From the resolved parameters.
    pub fn new(p: &Params, k: &Kernel) -> PassConsts {
        PassConsts {
            geometry: passes::geometry::Consts::new(p, k),
            renorm: passes::renorm::Consts::new(p),
            gradients: passes::gradients::Consts::new(p),
            shifting: passes::shifting::Consts::new(p, k),
            momentum: passes::momentum::Consts::new(p),
            kick: passes::kick::Consts::new(p),
            continuity: passes::continuity::Consts::new(p),
            integrate: passes::integrate::Consts::new(p),
        }
    }
}

/// What the passes of a step add up besides buffers.
#[derive(Debug, Clone, Copy, Default)]
pub struct Tally {
    /// Fluid pairs of the last momentum pass.
    pub pairs: u64,
    /// Shifting velocities capped.
    pub shifting_capped: u64,
    /// Particles the wall bounce turned.
    pub penetration: u64,
    /// Load of the wall bounce in the last kick.
    pub bounce: Loads,
    /// Cumulative work of the terms (the energy audit).
    pub audit: EnergyAudit,
    /// The limit that set the last time step.
    pub limit: StepLimit,
}

/// The frozen-positions reference: the accelerations of the first
/// evaluation (see [`Ctx::subtract_frozen`]).
#[derive(Debug, Clone, Default)]
pub struct Frozen {
    acc: Vec<V3>,
    terms: Vec<AccTerms>,
}

/// Reusable scratch of the permutation, one per item type.
#[derive(Debug, Clone, Default)]
struct Scratch {
    f32: Vec<f32>,
    u32: Vec<u32>,
    v3: Vec<V3>,
    sym: Vec<Sym>,
    image: Vec<Image>,
}

/// Everything a pass needs besides the store's buffers.
pub struct Ctx {
    /// Parameters.
    pub params: Params,
    /// Grid.
    pub grid: Grid,
    /// Kernel.
    pub kernel: Kernel,
    /// Constants of the passes.
    pub consts: PassConsts,
    /// Frame accelerations of the evaluation.
    pub frame: FrameAcc,
    /// Totals of the passes.
    pub tally: Tally,
    /// Wall time per pass.
    pub times: PassTimes,
    frozen: Frozen,
    scratch: Scratch,
    no_walls: Walls,
}

/// Read-only view of the fluid state in the store: positions, densities,
/// masses and cells, velocities with `vel`.
fn view(s: &Store, vel: bool) -> Result<FluidView<'_>, Missing> {
    view_of(s, vel, true)
}

fn view_of(s: &Store, vel: bool, mass: bool) -> Result<FluidView<'_>, Missing> {
    let cells = s.cells()?;
    Ok(FluidView {
        pos: s.get(B::Position)?,
        vel: get_if(s, vel, B::Velocity)?,
        rho: s.get(B::Density)?,
        mass: get_if(s, mass, B::Mass)?,
        cell: &cells.cell,
        start: &cells.start,
    })
}

/// `s.take(b)` when `on`, else an empty vector.
fn take_if<T: Item>(s: &mut Store, on: bool, b: B) -> Result<Vec<T>, Missing> {
    if on {
        s.take(b)
    } else {
        Ok(Vec::new())
    }
}

/// `s.get(b)` when `on`, else an empty slice.
fn get_if<T: Item>(s: &Store, on: bool, b: B) -> Result<&[T], Missing> {
    if on {
        s.get(b)
    } else {
        Ok(&[])
    }
}

/// Puts back what a pass took (empty vectors of switched-off outputs stay
/// out).
fn put_if<T: Item>(s: &mut Store, on: bool, b: B, v: Vec<T>) {
    if on {
        s.put(b, v);
    }
}

/// The step size the time-step pass wrote.
fn step_size(s: &Store) -> Result<f64, Missing> {
    s.get::<f64>(B::StepSize)?
        .first()
        .copied()
        .ok_or(Missing(B::StepSize))
}

impl Ctx {
    /// The context of a simulation.
    pub fn new(params: Params, grid: Grid, kernel: Kernel) -> Ctx {
        let consts = PassConsts::new(&params, &kernel);
        let frame = FrameAcc::new(&FrameState::at_rest(0.0), params.gravity, params.pivot);
        Ctx {
            params,
            grid,
            kernel,
            consts,
            frame,
            tally: Tally::default(),
            times: PassTimes::default(),
            frozen: Frozen::default(),
            scratch: Scratch::default(),
            no_walls: Walls::default(),
        }
    }

    /// The passes' environment; `walls` are the store's elements for a pass
    /// that declares them, none otherwise.
    pub fn env<'a>(&'a self, walls: Option<&'a Walls>) -> Env<'a> {
        let p = &self.params;
        Env {
            grid: &self.grid,
            k: self.kernel,
            walls: walls.unwrap_or(&self.no_walls),
            rho0: p.rho0 as f32,
            c2: (p.c0 * p.c0) as f32,
            p0: p.p0 as f32,
            dr: p.dr as f32,
            plates: &p.plates,
        }
    }

    /// Run one pass of the plan on `s`.
    pub fn execute(&mut self, spec: &PassSpec, s: &mut Store) -> Result<(), SolverError> {
        let t0 = Instant::now();
        match spec.kind {
            PassKind::Geometry => self.geometry(s)?,
            PassKind::Renormalisation => self.renorm(s)?,
            PassKind::Gradients => self.gradients(s)?,
            PassKind::Shifting => self.shifting(s)?,
            PassKind::Momentum => self.momentum(s)?,
            PassKind::TimeStep => self.time_step(s)?,
            PassKind::Kick => self.kick(s)?,
            PassKind::Continuity => self.continuity(s)?,
            PassKind::Integrate => self.integrate(s)?,
            PassKind::GridSort => self.grid_sort(spec, s)?,
            PassKind::Loads | PassKind::Probes => {
                return Err(SolverError::Plan(format!(
                    "{:?} is an output pass, not a pass of the step",
                    spec.kind
                )))
            }
        }
        let dt = t0.elapsed().as_secs_f64();
        let t = &mut self.times;
        *match spec.kind {
            PassKind::Geometry => &mut t.geometry,
            PassKind::Renormalisation => &mut t.renormalisation,
            PassKind::Gradients => &mut t.gradients,
            PassKind::Shifting => &mut t.shifting,
            PassKind::Momentum => &mut t.momentum,
            PassKind::Continuity => &mut t.continuity,
            PassKind::GridSort => &mut t.sort,
            _ => &mut t.integrate,
        } += dt;
        Ok(())
    }

    fn geometry(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.geometry;
        let (sh, fs) = (c.shifting != 0, c.free_surface != 0);
        let mut wg = s.take::<V3>(B::WallGradient)?;
        let mut wi = s.take::<Image>(B::WallImage)?;
        let mut sw = take_if::<V3>(s, sh, B::ShiftWall)?;
        let mut ga = take_if::<f32>(s, fs, B::Gamma)?;
        let mut wm = take_if::<Sym>(s, fs, B::WallMoment)?;
        let env = self.env(Some(s.walls()?));
        let out = passes::geometry::Outputs {
            wall_gradient: &mut wg,
            shift_wall: &mut sw,
            wall_image: &mut wi,
            gamma: &mut ga,
            wall_moment: &mut wm,
        };
        passes::geometry::run(&env, &c, &view_of(s, false, false)?, &self.frame, out);
        s.put(B::WallGradient, wg);
        s.put(B::WallImage, wi);
        put_if(s, sh, B::ShiftWall, sw);
        put_if(s, fs, B::Gamma, ga);
        put_if(s, fs, B::WallMoment, wm);
        Ok(())
    }

    fn renorm(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.renorm;
        let fs = c.free_surface != 0;
        let mut l = s.take::<Sym>(B::Renormalisation)?;
        let mut lambda = take_if::<f32>(s, fs, B::Lambda)?;
        let mut cand = take_if::<V3>(s, fs, B::CandidateNormal)?;
        let wp = passes::renorm::WallParts {
            gamma: get_if(s, fs, B::Gamma)?,
            wall_gradient: get_if(s, fs, B::WallGradient)?,
            wall_moment: get_if(s, fs, B::WallMoment)?,
        };
        let env = self.env(None);
        passes::renorm::run(
            &env,
            &c,
            &view(s, false)?,
            &wp,
            &mut l,
            &mut lambda,
            &mut cand,
        );
        s.put(B::Renormalisation, l);
        put_if(s, fs, B::Lambda, lambda);
        put_if(s, fs, B::CandidateNormal, cand);
        Ok(())
    }

    fn gradients(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.gradients;
        let (fs, nm) = (c.free_surface != 0, c.normals != 0);
        let mut g = s.take::<V3>(B::DensityGradient)?;
        let mut flags = take_if::<u32>(s, fs, B::FreeSurface)?;
        let mut normal = take_if::<V3>(s, nm, B::Normal)?;
        let sf = passes::gradients::SurfaceIn {
            lambda: get_if(s, fs, B::Lambda)?,
            cand: get_if(s, fs, B::CandidateNormal)?,
            wall_gradient: get_if(s, fs, B::WallGradient)?,
        };
        let env = self.env(None);
        let l = s.get::<Sym>(B::Renormalisation)?;
        let f = view(s, false)?;
        let out = passes::gradients::Outputs {
            grad_rho: &mut g,
            free_surface: &mut flags,
            normal: &mut normal,
        };
        passes::gradients::run(&env, &c, &f, l, &sf, out);
        s.put(B::DensityGradient, g);
        put_if(s, fs, B::FreeSurface, flags);
        put_if(s, nm, B::Normal, normal);
        Ok(())
    }

    fn shifting(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.shifting;
        let surface = c.surface != 0;
        let mut du = s.take::<V3>(B::Shifting)?;
        let inp = passes::shifting::Inputs {
            shift_wall: s.get(B::ShiftWall)?,
            free_surface: get_if(s, surface, B::FreeSurface)?,
            normal: get_if(s, surface, B::Normal)?,
        };
        let env = self.env(None);
        self.tally.shifting_capped +=
            passes::shifting::run(&env, &c, &view(s, false)?, &inp, &mut du);
        s.put(B::Shifting, du);
        Ok(())
    }

    fn momentum(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.momentum;
        let (st, audit) = (c.surface_tension != 0, c.audit != 0);
        let mut acc = s.take::<V3>(B::Acceleration)?;
        let mut nb = s.take::<u32>(B::NeighbourCount)?;
        let mut terms = take_if::<AccTerms>(s, audit, B::AccTerms)?;
        let inp = passes::momentum::Inputs {
            wall_gradient: s.get(B::WallGradient)?,
            wall_image: s.get(B::WallImage)?,
            grad_rho: s.get(B::DensityGradient)?,
            shift: get_if(s, c.shifting != 0, B::Shifting)?,
            normal: get_if(s, st, B::Normal)?,
            l: get_if(s, st || c.shifting != 0, B::Renormalisation)?,
        };
        let walls = if c.no_slip != 0 {
            Some(s.walls()?)
        } else {
            None
        };
        let env = self.env(walls);
        let out = passes::momentum::Outputs {
            acc: &mut acc,
            neighbours: &mut nb,
            audit: &mut terms,
        };
        self.tally.pairs = passes::momentum::run(&env, &c, &view(s, true)?, &inp, &self.frame, out);
        if self.params.freeze_positions {
            self.subtract_frozen(&mut acc, &mut terms);
        }
        s.put(B::Acceleration, acc);
        s.put(B::NeighbourCount, nb);
        put_if(s, audit, B::AccTerms, terms);
        Ok(())
    }

    /// With frozen positions the seeded state is in general not at rest
    /// (its accelerations do not vanish exactly), and the frozen particles
    /// could never relax it: the accelerations are taken relative to those
    /// of the first evaluation, so that state is steady and the run shows
    /// how disturbances of it (seeded by the density rates of the first
    /// state) evolve on the fixed arrangement.
    fn subtract_frozen(&mut self, acc: &mut [V3], terms: &mut [AccTerms]) {
        let fz = &mut self.frozen;
        if fz.acc.is_empty() {
            fz.acc = acc.to_vec();
            fz.terms = terms.to_vec();
        }
        for (a, a0) in acc.iter_mut().zip(&fz.acc) {
            for k in 0..3 {
                a[k] -= a0[k];
            }
        }
        for (t, t0) in terms.iter_mut().zip(&fz.terms) {
            for (v, v0) in t.iter_mut().zip(t0) {
                for k in 0..3 {
                    v[k] -= v0[k];
                }
            }
        }
    }

    fn time_step(&mut self, s: &mut Store) -> Result<(), SolverError> {
        let u_max = passes::time_step::max_norm(s.get(B::Velocity)?);
        let a_max = passes::time_step::max_norm(s.get(B::Acceleration)?);
        let (dt, limit) = passes::time_step::time_step_limit(&self.params, u_max, a_max);
        self.tally.limit = limit;
        if !(dt.is_finite() && dt >= self.params.min_dt) {
            return Err(SolverError::Guard(GuardTrip {
                guard: "dt_collapse".into(),
                cause: format!(
                    "time step {dt:.3e} s below the floor {:.3e} s",
                    self.params.min_dt
                ),
                step: 0,
                t: 0.0,
                particle: None,
            }));
        }
        s.put(B::StepSize, vec![dt]);
        Ok(())
    }

    fn kick(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.kick;
        let (bounce, sh) = (c.bounce != 0, c.shifting != 0);
        let dt = step_size(s)?;
        if self.params.energy_audit {
            let w = audit::kick_work(
                dt,
                s.get(B::Mass)?,
                s.get(B::Velocity)?,
                s.get(B::Acceleration)?,
                s.get(B::AccTerms)?,
            );
            for (a, x) in self.tally.audit.momentum.iter_mut().zip(w) {
                *a += x;
            }
        }
        let mut vel = s.take::<V3>(B::Velocity)?;
        let mut acc = s.take::<V3>(B::Acceleration)?;
        let mut du = take_if::<V3>(s, sh, B::Shifting)?;
        let guard = passes::kick::GuardIn {
            pos: get_if(s, bounce, B::Position)?,
            cell: if bounce { &s.cells()?.cell } else { &[] },
            mass: get_if(s, bounce, B::Mass)?,
        };
        let walls = if bounce { Some(s.walls()?) } else { None };
        let env = self.env(walls);
        let b = passes::kick::run(&env, &c, dt, &guard, &mut vel, &mut acc, &mut du);
        s.put(B::Velocity, vel);
        s.put(B::Acceleration, acc);
        put_if(s, sh, B::Shifting, du);
        self.tally.penetration += b.fired;
        self.tally.audit.guard += b.work;
        self.tally.bounce = Loads {
            force: b.force,
            moment: b.moment,
        };
        Ok(())
    }

    fn continuity(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.continuity;
        let audit = c.audit != 0;
        let full = c.diffusion == passes::continuity::DIFFUSION_FULL;
        let sh = c.shifting != 0;
        let mut drho = s.take::<f32>(B::DensityRate)?;
        let mut terms = take_if::<RateTerms>(s, audit, B::RateTerms)?;
        let inp = passes::continuity::Inputs {
            wall_gradient: s.get(B::WallGradient)?,
            grad_rho: get_if(s, full || sh, B::DensityGradient)?,
            shift: get_if(s, sh, B::Shifting)?,
        };
        let env = self.env(None);
        let f = view(s, true)?;
        passes::continuity::run(&env, &c, &f, &inp, &self.frame, &mut drho, &mut terms);
        if audit {
            let p = &self.params;
            let w = audit::continuity_work(
                step_size(s)?,
                s.get(B::Mass)?,
                s.get(B::Density)?,
                &drho,
                &terms,
                (p.rho0, p.c0 * p.c0, p.p0),
            );
            for (a, x) in self.tally.audit.continuity.iter_mut().zip(w) {
                *a += x;
            }
        }
        s.put(B::DensityRate, drho);
        put_if(s, audit, B::RateTerms, terms);
        Ok(())
    }

    fn integrate(&mut self, s: &mut Store) -> Result<(), Missing> {
        let c = self.consts.integrate;
        let dt = step_size(s)?;
        let moving = c.move_particles != 0;
        let sh = c.shifting != 0 && moving;
        if sh && self.params.energy_audit {
            // The body force's work on the shifting displacement.
            let fr = self.frame;
            let (pos, du, m) = (
                s.get::<V3>(B::Position)?,
                s.get::<V3>(B::Shifting)?,
                s.get::<f32>(B::Mass)?,
            );
            self.tally.audit.shifting_drift -= dt
                * crate::reduce::sum(pos.len(), |i| {
                    m[i] as f64 * passes::dot(fr.at(pos[i], [0.0; 3]), du[i]) as f64
                });
        }
        let mut pos = take_if::<V3>(s, moving, B::Position)?;
        let mut rho = s.take::<f32>(B::Density)?;
        passes::integrate::run(
            &c,
            dt,
            &mut pos,
            &mut rho,
            get_if(s, moving, B::Velocity)?,
            get_if(s, sh, B::Shifting)?,
            s.get(B::DensityRate)?,
            s.get(B::NeighbourCount)?,
        );
        put_if(s, moving, B::Position, pos);
        s.put(B::Density, rho);
        Ok(())
    }

    /// Sort the particles by cell and reorder every buffer the pass
    /// carries.
    pub fn grid_sort(&mut self, spec: &PassSpec, s: &mut Store) -> Result<(), Missing> {
        let mut cells = match s.remove(B::Cells) {
            Some(Data::Cells(c)) => c,
            _ => return Err(Missing(B::Cells)),
        };
        cells.sort(&self.grid, s.get(B::Position)?);
        let perm = &cells.perm;
        let sc = &mut self.scratch;
        for &b in &spec.outputs {
            if b == B::Cells {
                continue;
            }
            let d = s.get_mut_data(b)?;
            match d {
                Data::F32(v) => permute(v, &mut sc.f32, perm),
                Data::U32(v) => permute(v, &mut sc.u32, perm),
                Data::V3(v) => permute(v, &mut sc.v3, perm),
                Data::Sym(v) => permute(v, &mut sc.sym, perm),
                Data::Image(v) => permute(v, &mut sc.image, perm),
                _ => {
                    return Err(Missing(b));
                }
            }
        }
        s.set(B::Cells, Data::Cells(cells));
        Ok(())
    }
}
