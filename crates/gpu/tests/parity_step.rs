//! Parity of the passes that advance and sort the state (time step, kick
//! with the wall bounce, drift, grid sort) and of the guard reductions
//! with the CPU backend, on the seeded cylinder after a few CPU steps (see
//! `common/mod.rs` for the norm and the skip rule). Floats to 1e-6
//! relative; the sort's cells, starts, permutation and reordered arrays
//! bit for bit.

mod common;
use common::*;
use slosh_gpu::passes::{guards, integrate, kick, reduce, time_step};
use slosh_gpu::pipeline::{env_buffer, EnvUniform};
use slosh_gpu::sort::{GridSort, PERM};
use slosh_gpu::{Gpu, GpuBuffers};
use slosh_solver::kernel::Kernel;
use slosh_solver::neighbours::{permute, CellSort, Grid};
use slosh_solver::passes::{self as cpu, Env};
use slosh_solver::plan::{Buffer, PassKind};
use slosh_solver::store::{Data, Store};
use slosh_solver::Simulation;

const TOL: f64 = 1e-6;

fn env_for(gpu: &Gpu, sim: &Simulation, grid: &Grid) -> wgpu::Buffer {
    let n = sim.n_particles();
    let e = EnvUniform::new(sim.params(), grid, &sim.frame_acc(), n, sim.n_elements());
    env_buffer(gpu, &e)
}

/// The pass's declared buffers of `store` on the device.
fn upload(gpu: &Gpu, sim: &Simulation, kind: PassKind, store: &Store) -> GpuBuffers {
    let spec = sim.plan().pass(kind).unwrap();
    GpuBuffers::upload(gpu, &store.subset(&spec.buffers())).unwrap()
}

fn submit(gpu: &Gpu, f: impl FnOnce(&mut wgpu::CommandEncoder)) {
    let mut enc = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    f(&mut enc);
    gpu.queue.submit([enc.finish()]);
}

/// The 4-byte words of a buffer, for bitwise comparison.
fn words(d: &Data) -> Vec<u32> {
    match d {
        Data::F32(v) => v.iter().map(|x| x.to_bits()).collect(),
        Data::U32(v) => v.clone(),
        Data::V3(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
        Data::Sym(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
        Data::Image(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
        other => panic!("no words for {other:?}"),
    }
}

fn check(what: &str, got: &Data, want: &Data) {
    let err = rel_error(got, want);
    eprintln!("{what}: relative error {err:.2e}");
    assert!(err < TOL, "{what}: GPU differs from CPU by {err:.2e}");
}

fn v3(store: &Store, b: Buffer) -> Vec<[f32; 3]> {
    store.get::<[f32; 3]>(b).unwrap().to_vec()
}

#[test]
fn time_step_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    let env = env_for(&gpu, &sim, sim.grid());
    let n = sim.n_particles() as u32;
    let base = sim.params().clone();
    let store = sim.store().clone();
    let u_max = cpu::time_step::max_norm(store.get(Buffer::Velocity).unwrap());
    let a_max = cpu::time_step::max_norm(store.get(Buffer::Acceleration).unwrap());
    let dt0 = cpu::time_step::time_step(&base, u_max, a_max);
    // The CFL limit, then each other limit binding in turn.
    let mut cases = vec![("cfl", base.clone())];
    let mut p = base.clone();
    p.max_dt = Some(0.5 * dt0);
    cases.push(("max_dt", p));
    let mut p = base.clone();
    p.fixed_dt = Some(1.25e-4);
    cases.push(("fixed_dt", p));
    let mut p = base.clone();
    p.nu = 0.125 * p.h * p.h / (0.7 * dt0);
    cases.push(("viscous", p));
    for (what, p) in &cases {
        let want = cpu::time_step::time_step(p, u_max, a_max);
        let ts = time_step::TimeStep::new(&gpu, sim.plan(), p).unwrap();
        let mut bufs = upload(&gpu, &sim, PassKind::TimeStep, &store);
        reduce::ensure(&gpu, &mut bufs).unwrap();
        submit(&gpu, |enc| ts.record(&gpu, enc, &env, &bufs, n).unwrap());
        let Data::F64(got) = bufs.read(&gpu, Buffer::StepSize, 1).unwrap() else {
            panic!("step size")
        };
        let w = reduce::read(&gpu, &bufs).unwrap();
        assert_eq!(w[reduce::DT], (got[0] as f32).to_bits());
        let err = (got[0] - want).abs() / want;
        eprintln!("time step ({what}): {:.6e} s, relative error {err:.2e}", got[0]);
        assert!(err < TOL, "{what}: dt {} vs {want}", got[0]);
        if *what == "cfl" {
            assert_eq!(want, dt0);
            // The maxima themselves, bit for bit.
            let um = f32::from_bits(w[reduce::U2]).sqrt() as f64;
            let am = f32::from_bits(w[reduce::A2]).sqrt() as f64;
            assert_eq!((um, am), (u_max, a_max));
        } else {
            assert!(want < dt0, "{what} binds");
        }
    }
    // The acceleration limit: accelerations scaled up, CPU pass vs GPU.
    let mut big = store.clone();
    for a in big.get_mut::<[f32; 3]>(Buffer::Acceleration).unwrap() {
        *a = a.map(|x| x * 1e6);
    }
    let mut reference = big.clone();
    sim.run_pass_on(PassKind::TimeStep, &mut reference).unwrap();
    let want = reference.get::<f64>(Buffer::StepSize).unwrap()[0];
    let ts = time_step::TimeStep::new(&gpu, sim.plan(), &base).unwrap();
    let mut bufs = upload(&gpu, &sim, PassKind::TimeStep, &big);
    reduce::ensure(&gpu, &mut bufs).unwrap();
    submit(&gpu, |enc| ts.record(&gpu, enc, &env, &bufs, n).unwrap());
    let Data::F64(got) = bufs.read(&gpu, Buffer::StepSize, 1).unwrap() else {
        panic!("step size")
    };
    let err = (got[0] - want).abs() / want;
    eprintln!("time step (acceleration): {:.6e} s, relative error {err:.2e}", got[0]);
    assert!(want < 0.5 * dt0 && err < TOL);
}

/// Aim every `stride`-th particle that sits over an element at it, fast
/// enough that its step crosses the element's plane: the bounce fires.
fn aim_at_walls(sim: &Simulation, store: &mut Store, stride: usize) -> usize {
    let (grid, dr) = (*sim.grid(), sim.params().dr as f32);
    let dt = store.get::<f64>(Buffer::StepSize).unwrap()[0] as f32;
    let walls = store.walls().unwrap().clone();
    let cell = store.cells().unwrap().cell.clone();
    let pos = v3(store, Buffer::Position);
    let acc = v3(store, Buffer::Acceleration);
    let vel = store.get_mut::<[f32; 3]>(Buffer::Velocity).unwrap();
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (mut seen, mut aimed) = (0, 0);
    for i in 0..pos.len() {
        let mut over = None;
        grid.for_ranges(cell[i], &walls.start, |lo, hi| {
            for e in lo..hi {
                let r: [f32; 3] = std::array::from_fn(|k| walls.centroid[e][k] - pos[i][k]);
                let d = dot(r, walls.normal[e]);
                let lateral = dot(r, r) - d * d < 0.25 * walls.area[e];
                let near = dot(r, r) < 0.8 * grid.cell * grid.cell;
                if over.is_none() && d > 0.1 * dr && lateral && near {
                    over = Some((d, walls.normal[e]));
                }
            }
        });
        if let Some((d, n)) = over {
            seen += 1;
            if seen % stride == 0 {
                let un = 2.0 * d / dt + 0.05;
                vel[i] = std::array::from_fn(|k| un * n[k] - dt * acc[i][k] + 0.3 * vel[i][k]);
                aimed += 1;
            }
        }
    }
    aimed
}

#[test]
fn kick_and_drift_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    let p = sim.params().clone();
    assert!(p.penetration_guard && p.shifting);
    let env = env_for(&gpu, &sim, sim.grid());
    let n = sim.n_particles();
    let mut store = sim.store().clone();
    let aimed = aim_at_walls(&sim, &mut store, 97);
    assert!(aimed > 10, "{aimed} particles aimed at the walls");
    // The CPU: the pass as the schedule runs it, and its bounce totals.
    let mut reference = store.clone();
    sim.run_pass_on(PassKind::Kick, &mut reference).unwrap();
    let dt = store.get::<f64>(Buffer::StepSize).unwrap()[0];
    let want = {
        let s = store.clone();
        let walls = s.walls().unwrap();
        let env = Env {
            grid: sim.grid(),
            k: Kernel::new(p.h),
            walls,
            rho0: p.rho0 as f32,
            c2: (p.c0 * p.c0) as f32,
            p0: p.p0 as f32,
            dr: p.dr as f32,
        };
        let guard = cpu::kick::GuardIn {
            pos: s.get(Buffer::Position).unwrap(),
            cell: &s.cells().unwrap().cell,
            mass: s.get(Buffer::Mass).unwrap(),
        };
        let (mut u, mut a, mut sh) = (
            v3(&s, Buffer::Velocity),
            v3(&s, Buffer::Acceleration),
            v3(&s, Buffer::Shifting),
        );
        let c = cpu::kick::Consts::new(&p);
        cpu::kick::run(&env, &c, dt, &guard, &mut u, &mut a, &mut sh)
    };
    assert!(want.fired >= aimed as u64, "the bounce fires: {} of {aimed}", want.fired);
    let k = kick::Kick::new(&gpu, sim.plan(), &p, 4096).unwrap();
    let mut bufs = upload(&gpu, &sim, PassKind::Kick, &store);
    k.prepare(&gpu, &mut bufs).unwrap();
    submit(&gpu, |enc| k.record(&gpu, enc, &env, &bufs, n as u32).unwrap());
    for b in [Buffer::Velocity, Buffer::Acceleration, Buffer::Shifting] {
        let got = bufs.read(&gpu, b, n).unwrap();
        check(&format!("Kick {b:?}"), &got, reference.data(b).unwrap());
    }
    let (got, complete) = kick::bounce_out(&gpu, &bufs, dt, p.pivot).unwrap();
    eprintln!("bounce: fired {} (CPU {}), {aimed} aimed", got.fired, want.fired);
    assert!(complete);
    assert_eq!(got.fired, want.fired);
    let rel3 = |a: [f64; 3], b: [f64; 3]| {
        let s = b.iter().fold(0f64, |m, x| m.max(x.abs())).max(1e-30);
        (0..3).fold(0f64, |m, k| m.max((a[k] - b[k]).abs())) / s
    };
    let (ef, em) = (rel3(got.force, want.force), rel3(got.moment, want.moment));
    eprintln!("bounce force {:?}: relative error {ef:.2e}", got.force);
    eprintln!("bounce moment {:?}: relative error {em:.2e}", got.moment);
    assert!(ef < TOL && em < TOL);
    // The work is rounding (the reflection is elastic) but for the
    // shifting part: against the kinetic energy of all particles.
    let (m, u) = (store.get::<f32>(Buffer::Mass).unwrap(), v3(&reference, Buffer::Velocity));
    let ke: f64 = (0..n)
        .map(|i| 0.5 * m[i] as f64 * u[i].iter().map(|x| (x * x) as f64).sum::<f64>())
        .sum();
    let ew = (got.work - want.work).abs() / ke;
    eprintln!(
        "bounce work {:.3e} J (CPU {:.3e}, error {ew:.1e} of the kinetic energy)",
        got.work, want.work
    );
    assert!(ew < TOL, "bounce work");

    // The drift, from the CPU's kicked state.
    let kicked = reference;
    let mut drifted = kicked.clone();
    sim.run_pass_on(PassKind::Integrate, &mut drifted).unwrap();
    let pipe = integrate::pass(&p).compile(&gpu, sim.plan()).unwrap();
    let bufs = upload(&gpu, &sim, PassKind::Integrate, &kicked);
    submit(&gpu, |enc| {
        pipe.dispatch(&gpu, enc, &env, &bufs, n as u32).unwrap()
    });
    for b in [Buffer::Position, Buffer::Density] {
        let got = bufs.read(&gpu, b, n).unwrap();
        check(&format!("Integrate {b:?}"), &got, drifted.data(b).unwrap());
    }
    // The displacement alone (positions are ~1 m, steps ~1e-5 m).
    let x0 = v3(&kicked, Buffer::Position);
    let Data::V3(x) = bufs.read(&gpu, Buffer::Position, n).unwrap() else {
        panic!()
    };
    let disp = |x: &[[f32; 3]]| Data::V3((0..n).map(|i| std::array::from_fn(|k| x[i][k] - x0[i][k])).collect());
    check("Integrate displacement", &disp(&x), &disp(&v3(&drifted, Buffer::Position)));
}

/// Reorder every carried buffer of `store` by `perm`.
fn shuffle(sim: &Simulation, store: &mut Store, perm: &[u32]) {
    for &b in &sim.plan().pass(PassKind::GridSort).unwrap().outputs {
        match store.get_mut_data(b).unwrap() {
            Data::F32(v) => permute(v, &mut Vec::new(), perm),
            Data::U32(v) => permute(v, &mut Vec::new(), perm),
            Data::V3(v) => permute(v, &mut Vec::new(), perm),
            Data::Sym(v) => permute(v, &mut Vec::new(), perm),
            Data::Image(v) => permute(v, &mut Vec::new(), perm),
            Data::Cells(_) => {}
            other => panic!("{other:?}"),
        }
    }
}

/// The device sort of `store` on `grid` against `CellSort`, bit for bit.
fn check_sort(gpu: &Gpu, sim: &mut Simulation, store: &Store, grid: &Grid, reorder: bool) {
    let n = sim.n_particles();
    let mut cs = CellSort::new(grid, n);
    cs.sort(grid, store.get(Buffer::Position).unwrap());
    let moved = cs.perm.iter().enumerate().filter(|(k, &i)| *k != i as usize).count();
    let mut sort = GridSort::new(gpu, sim.plan(), grid, n).unwrap();
    let mut bufs = upload(gpu, sim, PassKind::GridSort, store);
    sort.prepare(gpu, &mut bufs).unwrap();
    let env = env_for(gpu, sim, grid);
    submit(gpu, |enc| sort.record(gpu, enc, &env, &mut bufs).unwrap());
    let read = |name: &str, len: usize| bufs.read_words(gpu, name, len).unwrap();
    assert_eq!(read("cell", n), cs.cell, "cell");
    assert_eq!(read("cell_start", grid.n_cells() + 1), cs.start, "cell_start");
    assert_eq!(read(PERM, n), cs.perm, "permutation");
    eprintln!(
        "sort on {} cells: cell, cell_start, permutation equal ({moved} of {n} particles move)",
        grid.n_cells()
    );
    assert!(moved > 0, "a sort that moves nothing tests little");
    if !reorder {
        return;
    }
    let mut reference = store.clone();
    sim.run_pass_on(PassKind::GridSort, &mut reference).unwrap();
    assert_eq!(reference.cells().unwrap().perm, cs.perm);
    let outputs = sim.plan().pass(PassKind::GridSort).unwrap().outputs.clone();
    for b in outputs.into_iter().filter(|&b| b != Buffer::Cells) {
        let got = bufs.read(gpu, b, n).unwrap();
        assert_eq!(words(&got), words(reference.data(b).unwrap()), "{b:?}");
        eprintln!("sort {b:?}: reordered bit for bit");
    }
}

#[test]
fn grid_sort_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    // One more step on a copy, up to the sort: the drifted, unsorted state.
    let mut store = sim.store().clone();
    for kind in sim.plan().passes.iter().map(|s| s.kind).collect::<Vec<_>>() {
        if kind == PassKind::GridSort {
            break;
        }
        sim.run_pass_on(kind, &mut store).unwrap();
    }
    let grid = *sim.grid();
    check_sort(&gpu, &mut sim, &store, &grid, true);
    // Scrambled order (stability within well-filled cells), a NaN and a
    // particle far outside (the clamping of cell_of).
    let n = sim.n_particles();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    let mut s = 12345u64;
    for k in (1..n).rev() {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        perm.swap(k, (s >> 33) as usize % (k + 1));
    }
    shuffle(&sim, &mut store, &perm);
    let pos = store.get_mut::<[f32; 3]>(Buffer::Position).unwrap();
    pos[5] = [f32::NAN, 0.1, 0.1];
    pos[7] = [1e6, -1e6, f32::INFINITY];
    check_sort(&gpu, &mut sim, &store, &grid, true);
    // A fine grid: three levels of the scan.
    let p = sim.params().clone();
    let mut h = p.h;
    let fine = loop {
        h *= 0.8;
        let g = Grid::new(p.tank_min, p.tank_max, h).unwrap();
        if g.n_cells() > 300_000 {
            break g;
        }
    };
    check_sort(&gpu, &mut sim, &store, &fine, false);
}

/// `check_guards`' reductions on the CPU: (first non-finite, (max excess,
/// at), (max |rho|, at), (max neighbours, at), u_max).
type GuardRef = (Option<usize>, (f64, usize), (f64, usize), (u32, usize), f64);

fn guard_reference(sim: &Simulation, s: &Store) -> GuardRef {
    let p = sim.params();
    let pos = s.get::<[f32; 3]>(Buffer::Position).unwrap();
    let vel = s.get::<[f32; 3]>(Buffer::Velocity).unwrap();
    let rho = s.get::<f32>(Buffer::Density).unwrap();
    let nb = s.get::<u32>(Buffer::NeighbourCount).unwrap();
    let bad = (0..pos.len()).find(|&i| {
        !(pos[i].iter().all(|c| c.is_finite())
            && vel[i].iter().all(|c| c.is_finite())
            && rho[i].is_finite())
    });
    let first_max = |f: &dyn Fn(usize) -> f64, init: f64| {
        (0..pos.len()).fold((init, 0), |a, i| if f(i) > a.0 { (f(i), i) } else { a })
    };
    let out = |i: usize| {
        (0..3)
            .map(|k| (p.tank_min[k] - pos[i][k] as f64).max(pos[i][k] as f64 - p.tank_max[k]))
            .fold(f64::MIN, f64::max)
    };
    let ex = first_max(&out, f64::MIN);
    let rh = first_max(&|i| (rho[i] as f64).abs(), 0.0);
    let nbm = first_max(&|i| nb[i] as f64, 0.0);
    let u_max = cpu::time_step::max_norm(vel);
    (bad, ex, rh, (nbm.0 as u32, nbm.1), u_max)
}

#[test]
fn guards_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let sim = stepped(&seeded_cylinder());
    let p = sim.params().clone();
    let n = sim.n_particles();
    let env = env_for(&gpu, &sim, sim.grid());
    let g = guards::Guards::new(&gpu, &p).unwrap();
    let scale = p.tank_min.iter().chain(&p.tank_max).fold(0f64, |m, x| m.max(x.abs()));
    let run = |what: &str, s: &Store, trip: Option<(&str, usize)>| {
        let mut bufs = GpuBuffers::upload(&gpu, &s.subset(&guards::INPUTS)).unwrap();
        reduce::ensure(&gpu, &mut bufs).unwrap();
        submit(&gpu, |enc| g.record(&gpu, enc, &env, &bufs, n as u32).unwrap());
        let r = guards::GuardReport::from_words(&reduce::read(&gpu, &bufs).unwrap());
        let (bad, ex, rh, nb, u_max) = guard_reference(&sim, s);
        let eo = (r.excess as f64 - ex.0).abs() / scale;
        eprintln!(
            "guards ({what}): non-finite {:?}, excess {:.6e} m at {:?} (CPU {:.6e} at {}, error {eo:.1e} of the box), \
             |rho - rho0| {} at {:?}, neighbours {} at {:?}, u_max {:.6e}",
            r.non_finite, r.excess, r.excess_at, ex.0, ex.1, r.rho, r.rho_at, r.neighbours,
            r.neighbours_at, r.u_max
        );
        assert_eq!(r.non_finite, bad);
        if bad.is_none() {
            assert!(eo < TOL, "excess");
            // The first particle with the f32 maximum: the CPU's, or one
            // whose f64 excess is within rounding of the CPU's maximum.
            let w = r.excess_at.unwrap();
            let pos = s.get::<[f32; 3]>(Buffer::Position).unwrap();
            let ew = (0..3)
                .map(|k| (p.tank_min[k] - pos[w][k] as f64).max(pos[w][k] as f64 - p.tank_max[k]))
                .fold(f64::MIN, f64::max);
            assert!(w == ex.1 || (ex.0 - ew) / scale < TOL, "worst leak particle");
            assert_eq!((r.rho as f64, r.rho_at), (rh.0, Some(rh.1)));
            assert_eq!((r.neighbours, r.neighbours_at), (nb.0, Some(nb.1)));
            assert_eq!(r.u_max, u_max);
        }
        let tripped = r.trip(&p, |k| k as u32);
        let got = tripped.as_ref().map(|t| (t.0, t.2.unwrap()));
        eprintln!("guards ({what}): {:?}", tripped.map(|t| t.1));
        assert_eq!(got, trip);
    };
    let base = sim.store().clone();
    run("stepped", &base, None);
    let mut s = base.clone();
    s.get_mut::<[f32; 3]>(Buffer::Position).unwrap()[n / 3][2] = p.tank_max[2] as f32 + 3.0 * p.h as f32;
    run("leak", &s, Some(("leak", n / 3)));
    let mut s = base.clone();
    s.get_mut::<f32>(Buffer::Density).unwrap()[n / 2] =
        -1.5 * (p.max_density_deviation * p.rho0) as f32;
    run("density", &s, Some(("density", n / 2)));
    let mut s = base.clone();
    s.get_mut::<u32>(Buffer::NeighbourCount).unwrap()[n / 4] = p.max_neighbours as u32 + 5;
    run("neighbours", &s, Some(("neighbours", n / 4)));
    let mut s = base.clone();
    s.get_mut::<[f32; 3]>(Buffer::Velocity).unwrap()[n - 2][1] = f32::NAN;
    s.get_mut::<f32>(Buffer::Density).unwrap()[n / 5] = f32::INFINITY;
    run("non-finite", &s, Some(("non_finite", n / 5)));
}
