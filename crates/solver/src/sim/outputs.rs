//! What the simulation reports of its state: loads, energies, snapshots,
//! checkpoints, probes and diagnostics. The plan's output passes (`Loads`,
//! `Probes`) read their declared buffers from a store (`*_on`), so the plan
//! test can run them on a store that holds only those.

use super::*;
use crate::passes;
use crate::reduce::ordered;
use crate::store::Missing;
use slosh_case::scene::WallSlip;

/// The zero of a (force, moment) sum.
const ZERO_PAIR: ([f64; 3], [f64; 3]) = ([0.0; 3], [0.0; 3]);

/// Read-only view of the fluid state in `s`.
fn view_in(s: &Store) -> Result<FluidView<'_>, Missing> {
    let cells = s.cells()?;
    Ok(FluidView {
        pos: s.get(Buffer::Position)?,
        vel: s.get(Buffer::Velocity)?,
        rho: s.get(Buffer::Density)?,
        mass: s.get(Buffer::Mass)?,
        cell: &cells.cell,
        start: &cells.start,
    })
}

impl Simulation {
    /// Frame accelerations of the last evaluation (at rest before any).
    pub(super) fn last_frame_acc(&self) -> FrameAcc {
        let frame = self
            .last_frame
            .unwrap_or_else(|| FrameState::at_rest(self.t));
        let p = &self.ctx.params;
        FrameAcc::new(&frame, p.gravity, p.pivot)
    }

    /// Force and moment about the pivot on the tank, tank frame, at the
    /// current state: the element pressures ([`passes::loads`]), the
    /// reaction of the no-slip wall shear, the wall image's support, and
    /// the wall bounce of the last step.
    pub fn loads(&self) -> Loads {
        self.loads_on(&self.store)
            .expect("the store holds the loads' inputs")
    }

    /// [`Simulation::loads`] from the buffers of `s` (the `Loads` pass).
    pub fn loads_on(&self, s: &Store) -> Result<Loads, Missing> {
        let p = &self.ctx.params;
        let w = s.walls()?;
        let env = self.ctx.env(Some(w));
        let f = view_in(s)?;
        let o = p.pivot;
        let mut p_b = vec![0f32; w.len()];
        passes::loads::run(&env, &f, &mut p_b);
        let (mut force, mut moment) = passes::loads::pressure_load(&env, &p_b, o);
        if p.wall == WallSlip::NoSlip {
            let mu = p.mu as f32;
            let shear = (0..f.pos.len()).into_par_iter().map(|i| {
                let u = f.vel[i];
                let v = (f.mass[i] / (env.rho0 + f.rho[i])) as f64;
                let mut acc = ([0.0; 3], [0.0; 3]);
                passes::for_wall_neighbours(&env, f.pos[i], f.cell[i], |b, r, r2| {
                    let ws = env.k.w(r2.sqrt()) * w.area[b];
                    let s = passes::momentum::wall_shear(mu, u, w.normal[b], r, ws, env.dr);
                    let f = [-v * s[0] as f64, -v * s[1] as f64, -v * s[2] as f64];
                    acc = passes::loads::add_pair(
                        acc,
                        (f, passes::loads::moment_of(w.centroid[b], o, f)),
                    );
                });
                acc
            });
            let (fs, ms) = ordered(shear, ZERO_PAIR, passes::loads::add_pair);
            (force, moment) = passes::loads::add_pair((force, moment), (fs, ms));
        }
        let fr = self.last_frame_acc();
        let image = s.get::<passes::Image>(Buffer::WallImage)?;
        let grad = s.get::<V3>(Buffer::DensityGradient)?;
        let support = (0..f.pos.len()).into_par_iter().map(|i| {
            let a = passes::momentum::wall_image(
                env.c2,
                env.rho0 + f.rho[i],
                &image[i],
                grad[i],
                fr.at(f.pos[i], [0.0; 3]),
            );
            let m = f.mass[i] as f64;
            let f3 = [-m * a[0] as f64, -m * a[1] as f64, -m * a[2] as f64];
            (f3, passes::loads::moment_of(f.pos[i], o, f3))
        });
        let support = ordered(support, ZERO_PAIR, passes::loads::add_pair);
        (force, moment) = passes::loads::add_pair((force, moment), support);
        let b = self.ctx.tally.bounce;
        (force, moment) = passes::loads::add_pair((force, moment), (b.force, b.moment));
        Ok(Loads { force, moment })
    }

    /// Load on the tank from the fluid's momentum balance, tank frame:
    /// `F = sum_i m_i (g_frame,i - du_i/dt)`, `M = sum_i (r_i - O) x F_i`,
    /// from the rates of the last evaluation. It is the reaction the
    /// scheme itself applies (the volume integral of the computed pressure
    /// gradient, less viscous forces), so it is consistent with the motion
    /// of the fluid by construction; [`Simulation::loads`] integrates the
    /// extrapolated wall pressure instead, and the two should agree.
    pub fn momentum_loads(&self) -> Loads {
        self.momentum_loads_on(&self.store)
            .expect("the store holds the loads' inputs")
    }

    /// [`Simulation::momentum_loads`] from the buffers of `s`.
    pub fn momentum_loads_on(&self, s: &Store) -> Result<Loads, Missing> {
        let fr = self.last_frame_acc();
        let o = self.ctx.params.pivot;
        let (pos, vel, mass) = (
            s.get::<V3>(Buffer::Position)?,
            s.get::<V3>(Buffer::Velocity)?,
            s.get::<f32>(Buffer::Mass)?,
        );
        let acc = s.get::<V3>(Buffer::Acceleration)?;
        let items = (0..pos.len()).into_par_iter().map(|i| {
            let g = fr.at(pos[i], vel[i]);
            let m = mass[i] as f64;
            let f = [0, 1, 2].map(|k| m * (g[k] - acc[i][k]) as f64);
            (f, passes::loads::moment_of(pos[i], o, f))
        });
        let (force, moment) = ordered(items, ZERO_PAIR, passes::loads::add_pair);
        Ok(Loads { force, moment })
    }

    /// The potential energy of the start (world frame, at rest), which
    /// [`Simulation::energies`] subtracts.
    pub fn potential_reference(&self) -> f64 {
        self.potential_ref
    }

    pub(super) fn potential_world(&self, frame: &FrameState) -> f64 {
        let p = &self.ctx.params;
        let r = frame.rotation;
        let o = p.pivot;
        let d = frame.displacement;
        let g = p.gravity;
        let (pos, mass) = (self.pos(), self.f32s(Buffer::Mass));
        crate::reduce::sum(pos.len(), |i| {
            let x = pos[i];
            let rel = [x[0] as f64 - o[0], x[1] as f64 - o[1], x[2] as f64 - o[2]];
            let mut e = 0.0;
            for k in 0..3 {
                let xw = r[k][0] * rel[0] + r[k][1] * rel[1] + r[k][2] * rel[2] + o[k] + d[k];
                e -= mass[i] as f64 * g[k] * xw;
            }
            e
        })
    }

    /// Kinetic energy relative to the tank and potential energy in the
    /// world frame (`x_world = R (x - O) + O + d`, O the pivot), relative
    /// to the start.
    pub fn energies(&self, frame: &FrameState) -> Energies {
        let (vel, mass) = (self.v3s(Buffer::Velocity), self.f32s(Buffer::Mass));
        let kinetic = crate::reduce::sum(vel.len(), |i| {
            0.5 * mass[i] as f64 * passes::dot(vel[i], vel[i]) as f64
        });
        Energies {
            kinetic,
            potential: self.potential_world(frame) - self.potential_ref,
        }
    }

    pub(super) fn to_case_order<T: Copy + Default>(&self, v: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); v.len()];
        for (k, &i) in self.u32s(Buffer::Id).iter().enumerate() {
            out[i as usize] = v[k];
        }
        out
    }

    /// Per-particle fields in the case file's order.
    pub fn snapshot(&self) -> Snapshot {
        let rho0 = self.ctx.params.rho0 as f32;
        let env = self.env();
        let rho = self.f32s(Buffer::Density);
        let dens: Vec<f32> = rho.iter().map(|r| rho0 + r).collect();
        let pres: Vec<f32> = rho.iter().map(|r| env.pressure(*r)).collect();
        let opt3 = |b: Buffer| {
            let v = self.v3s(b);
            (!v.is_empty()).then(|| self.to_case_order(v))
        };
        let flags = self.u32s(Buffer::FreeSurface);
        Snapshot {
            t: self.t,
            position: self.to_case_order(self.pos()),
            velocity: self.to_case_order(self.v3s(Buffer::Velocity)),
            density: self.to_case_order(&dens),
            pressure: self.to_case_order(&pres),
            mass: self.to_case_order(self.f32s(Buffer::Mass)),
            free_surface: (!flags.is_empty()).then(|| self.to_case_order(flags)),
            normal: opt3(Buffer::Normal),
            shifting: opt3(Buffer::Shifting),
        }
    }

    /// Everything needed to continue exactly.
    pub fn checkpoint(&self) -> Checkpoint {
        let rho0 = self.ctx.params.rho0 as f32;
        let rho = self.f32s(Buffer::Density);
        Checkpoint {
            t: self.t,
            steps: self.steps,
            dt: self.dt_last,
            counters: self.counters,
            potential_ref: self.potential_ref,
            id: self.u32s(Buffer::Id).to_vec(),
            position: self.pos().to_vec(),
            velocity: self.v3s(Buffer::Velocity).to_vec(),
            density: rho.iter().map(|r| rho0 + r).collect(),
            mass: self.f32s(Buffer::Mass).to_vec(),
            // The leapfrog state (r_n, rho_n, u_{n-1/2}) determines the next
            // step fully: no rates are needed.
            rates: Vec::new(),
            density_excess: rho.to_vec(),
        }
    }

    /// Values of the scene's probes at the current state (heights in m,
    /// pressures in Pa), in the scene's order.
    pub fn probe_values(&self) -> Vec<f64> {
        self.probe_values_on(&self.store)
            .expect("the store holds the probes' inputs")
    }

    /// [`Simulation::probe_values`] from the buffers of `s` (the `Probes`
    /// pass).
    pub fn probe_values_on(&self, s: &Store) -> Result<Vec<f64>, Missing> {
        if self.probes.is_empty() {
            return Ok(Vec::new());
        }
        let env = self.ctx.env(Some(s.walls()?));
        let cells = s.cells()?;
        let f = FluidView {
            pos: s.get(Buffer::Position)?,
            vel: &[],
            rho: s.get(Buffer::Density)?,
            mass: s.get(Buffer::Mass)?,
            cell: &cells.cell,
            start: &cells.start,
        };
        Ok(crate::probes::values(
            &self.probes,
            &env,
            &f,
            &self.last_frame_acc(),
        ))
    }

    /// Pressure of each element at the current state, with the element's
    /// case-file index.
    pub fn wall_pressure(&self) -> Vec<(u32, f32)> {
        let mut p_b = vec![0f32; self.n_elements()];
        passes::loads::run(&self.env(), &self.view(), &mut p_b);
        self.walls().id.iter().copied().zip(p_b).collect()
    }

    /// Shepard factors from the last evaluation, in the case file's order.
    pub fn shepard(&self) -> Vec<f32> {
        self.to_case_order(self.f32s(Buffer::Gamma))
    }

    /// Whether the plan has a pass (shortcut for tests and reports).
    pub fn has_pass(&self, kind: PassKind) -> bool {
        self.plan.has_pass(kind)
    }

    /// Rate of change of the density, `drho/dt` (kg/m^3/s), at the current
    /// state under `frame`, in the case file's order (a diagnostic: the
    /// state does not move).
    pub fn density_rate(&mut self, frame: &FrameState) -> Result<Vec<f32>, SolverError> {
        self.evaluate(frame, true)?;
        Ok(self.to_case_order(self.f32s(Buffer::DensityRate)))
    }
}
