//! What the simulation reports of its state: loads, energies, snapshots,
//! checkpoints, probes and diagnostics.

use super::*;

impl Simulation {
    /// Frame accelerations of the last evaluation (at rest before any).
    pub(super) fn last_frame_acc(&self) -> FrameAcc {
        let frame = self
            .last_frame
            .unwrap_or_else(|| FrameState::at_rest(self.t));
        FrameAcc::new(&frame, self.params.gravity, self.params.pivot)
    }

    /// Force and moment about the pivot on the tank, tank frame, at the
    /// current state: the element pressures ([`passes::loads`]), the
    /// reaction of the no-slip wall shear, and the wall bounce of the last
    /// step.
    pub fn loads(&self) -> Loads {
        let p = &self.params;
        let env = self.env();
        let view = self.view();
        let w = &self.walls;
        let o = p.pivot;
        let mut p_b = vec![0f32; w.len()];
        passes::loads::run(&env, &view, &mut p_b);
        let (mut force, mut moment) = passes::loads::pressure_load(&env, &p_b, o);
        if p.wall == WallSlip::NoSlip {
            let mu = p.mu as f32;
            let (fs, ms) = (0..self.pos.len())
                .into_par_iter()
                .map(|i| {
                    let x = self.pos[i];
                    let u = self.vel[i];
                    let v = (self.mass[i] / (p.rho0 as f32 + self.rho[i])) as f64;
                    let mut acc = ([0.0; 3], [0.0; 3]);
                    passes::for_wall_neighbours(&env, x, self.sort.cell[i], |b, r, r2| {
                        let ws = env.k.w(r2.sqrt()) * w.area[b];
                        let s = passes::momentum::wall_shear(mu, u, w.normal[b], r, ws, env.dr);
                        let f = [-v * s[0] as f64, -v * s[1] as f64, -v * s[2] as f64];
                        acc = passes::loads::add_pair(
                            acc,
                            (f, passes::loads::moment_of(w.centroid[b], o, f)),
                        );
                    });
                    acc
                })
                .reduce(|| ([0.0; 3], [0.0; 3]), passes::loads::add_pair);
            (force, moment) = passes::loads::add_pair((force, moment), (fs, ms));
        }
        let c2 = env.c2;
        let rho0 = env.rho0;
        let fr = self.last_frame_acc();
        let support = (0..self.pos.len())
            .into_par_iter()
            .map(|i| {
                let a = passes::momentum::wall_image(
                    c2,
                    rho0 + self.rho[i],
                    &self.wall_image[i],
                    self.grad_rho[i],
                    fr.at(self.pos[i], [0.0; 3]),
                );
                let m = self.mass[i] as f64;
                let f = [-m * a[0] as f64, -m * a[1] as f64, -m * a[2] as f64];
                (f, passes::loads::moment_of(self.pos[i], o, f))
            })
            .reduce(|| ([0.0; 3], [0.0; 3]), passes::loads::add_pair);
        (force, moment) = passes::loads::add_pair((force, moment), support);
        (force, moment) = passes::loads::add_pair(
            (force, moment),
            (self.bounce_load.force, self.bounce_load.moment),
        );
        Loads { force, moment }
    }

    /// Load on the tank from the fluid's momentum balance, tank frame:
    /// `F = sum_i m_i (g_frame,i - du_i/dt)`, `M = sum_i (r_i - O) x F_i`,
    /// from the rates of the last evaluation. It is the reaction the
    /// scheme itself applies (the volume integral of the computed pressure
    /// gradient, less viscous forces), so it is consistent with the motion
    /// of the fluid by construction; [`Simulation::loads`] integrates the
    /// extrapolated wall pressure instead, and the two should agree.
    pub fn momentum_loads(&self) -> Loads {
        let p = &self.params;
        let fr = self.last_frame_acc();
        let o = p.pivot;
        let (force, moment) = (0..self.pos.len())
            .into_par_iter()
            .map(|i| {
                let g = fr.at(self.pos[i], self.vel[i]);
                let m = self.mass[i] as f64;
                let f = [
                    m * (g[0] - self.acc[i][0]) as f64,
                    m * (g[1] - self.acc[i][1]) as f64,
                    m * (g[2] - self.acc[i][2]) as f64,
                ];
                (f, passes::loads::moment_of(self.pos[i], o, f))
            })
            .reduce(|| ([0.0; 3], [0.0; 3]), passes::loads::add_pair);
        Loads { force, moment }
    }

    pub(super) fn view(&self) -> FluidView<'_> {
        view_of(&self.pos, &self.vel, &self.rho, &self.mass, &self.sort)
    }

    pub(super) fn potential_world(&self, frame: &FrameState) -> f64 {
        let p = &self.params;
        let r = frame.rotation;
        let o = p.pivot;
        let d = frame.displacement;
        let g = p.gravity;
        (0..self.pos.len())
            .into_par_iter()
            .map(|i| {
                let x = self.pos[i];
                let rel = [x[0] as f64 - o[0], x[1] as f64 - o[1], x[2] as f64 - o[2]];
                let mut e = 0.0;
                for k in 0..3 {
                    let xw = r[k][0] * rel[0] + r[k][1] * rel[1] + r[k][2] * rel[2] + o[k] + d[k];
                    e -= self.mass[i] as f64 * g[k] * xw;
                }
                e
            })
            .sum()
    }

    /// Kinetic energy relative to the tank and potential energy in the
    /// world frame (`x_world = R (x - O) + O + d`, O the pivot), relative
    /// to the start.
    pub fn energies(&self, frame: &FrameState) -> Energies {
        let kinetic = (0..self.pos.len())
            .into_par_iter()
            .map(|i| 0.5 * self.mass[i] as f64 * passes::dot(self.vel[i], self.vel[i]) as f64)
            .sum();
        Energies {
            kinetic,
            potential: self.potential_world(frame) - self.potential_ref,
        }
    }

    pub(super) fn to_case_order<T: Copy + Default>(&self, v: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); v.len()];
        for (k, &i) in self.id.iter().enumerate() {
            out[i as usize] = v[k];
        }
        out
    }

    /// Per-particle fields in the case file's order.
    pub fn snapshot(&self) -> Snapshot {
        let rho0 = self.params.rho0 as f32;
        let env = self.env();
        let dens: Vec<f32> = self.rho.iter().map(|r| rho0 + r).collect();
        let pres: Vec<f32> = self.rho.iter().map(|r| env.pressure(*r)).collect();
        let opt3 = |v: &Vec<V3>| (!v.is_empty()).then(|| self.to_case_order(v));
        Snapshot {
            t: self.t,
            position: self.to_case_order(&self.pos),
            velocity: self.to_case_order(&self.vel),
            density: self.to_case_order(&dens),
            pressure: self.to_case_order(&pres),
            mass: self.to_case_order(&self.mass),
            free_surface: (!self.free_surface.is_empty())
                .then(|| self.to_case_order(&self.free_surface)),
            normal: opt3(&self.normal),
            shifting: opt3(&self.shift),
        }
    }

    /// Everything needed to continue exactly.
    pub fn checkpoint(&self) -> Checkpoint {
        let rho0 = self.params.rho0 as f32;
        Checkpoint {
            t: self.t,
            steps: self.steps,
            dt: self.dt_last,
            counters: self.counters,
            potential_ref: self.potential_ref,
            id: self.id.clone(),
            position: self.pos.clone(),
            velocity: self.vel.clone(),
            density: self.rho.iter().map(|r| rho0 + r).collect(),
            mass: self.mass.clone(),
            // The leapfrog state (r_n, rho_n, u_{n-1/2}) determines the next
            // step fully: no rates are needed.
            rates: Vec::new(),
            density_excess: self.rho.clone(),
        }
    }

    /// Values of the scene's probes at the current state (heights in m,
    /// pressures in Pa), in the scene's order.
    pub fn probe_values(&self) -> Vec<f64> {
        crate::probes::values(
            &self.probes,
            &self.env(),
            &self.view(),
            &self.last_frame_acc(),
        )
    }

    /// Pressure of each element at the current state, with the element's
    /// case-file index.
    pub fn wall_pressure(&self) -> Vec<(u32, f32)> {
        let mut p_b = vec![0f32; self.walls.len()];
        passes::loads::run(&self.env(), &self.view(), &mut p_b);
        self.walls.id.iter().copied().zip(p_b).collect()
    }

    /// Shepard factors from the last evaluation, in the case file's order.
    pub fn shepard(&self) -> Vec<f32> {
        self.to_case_order(&self.gamma)
    }

    /// Whether the plan has a pass (shortcut for tests and reports).
    pub fn has_pass(&self, kind: PassKind) -> bool {
        self.plan.has_pass(kind)
    }

    /// Rate of change of the density, `drho/dt` (kg/m^3/s), at the current
    /// state under `frame`, in the case file's order (a diagnostic: the
    /// state does not move).
    pub fn density_rate(&mut self, frame: &FrameState) -> Vec<f32> {
        self.evaluate(frame);
        self.continuity();
        self.to_case_order(&self.drho)
    }
}
