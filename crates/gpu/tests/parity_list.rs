//! The neighbour list against the cell loop: the fluid sums walk the same
//! neighbours in the same order either way, so a run with the list, and a
//! run whose list starts too short and is grown (the step redone), give
//! the cell loop's bits exactly.

mod common;
use common::*;
use slosh_gpu::GpuSimulation;
use slosh_solver::plan::Buffer;
use slosh_solver::{Backend, FrameState, Simulation};

fn tilted(t: f64) -> FrameState {
    let th: f64 = 0.02 * (t / 0.01).min(1.0);
    let mut f = FrameState::at_rest(t);
    let (c, s) = (th.cos(), th.sin());
    f.rotation = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
    f
}

#[test]
fn the_list_gives_the_cell_loops_bits() {
    let Some(gpu) = gpu() else { return };
    let case = seeded_cylinder();
    let steps = 8;
    let run = |cap: Option<u32>| {
        let gpu = common::gpu().unwrap();
        let mut sim = GpuSimulation::on_with(Simulation::new(&case).unwrap(), gpu, cap).unwrap();
        for _ in 0..steps {
            sim.step(&tilted).unwrap();
        }
        let cap = sim.list_capacity();
        let nb_max = {
            let host = sim.host().unwrap();
            let nb = host.store().get::<u32>(Buffer::NeighbourCount).unwrap();
            nb.iter().copied().max().unwrap()
        };
        (Backend::snapshot(&sim), Backend::loads(&sim), cap, nb_max)
    };
    drop(gpu);
    let (cells, loads_cells, cap0, _) = run(None);
    assert_eq!(cap0, 0, "no list asked for");
    // The default capacity, and one far too short (8 entries, where the
    // seeded particles have up to ~250 neighbours).
    for start in [None, Some(8)] {
        let cap = start.unwrap_or_else(|| {
            let p = Simulation::new(&case).unwrap().params().clone();
            slosh_gpu::passes::neighbours::capacity_for(
                slosh_gpu::passes::neighbours::lattice_count(2.0 * p.h, p.dr),
            )
        });
        let (snap, loads, grown, nb_max) = run(Some(cap));
        eprintln!("list from {cap} entries: {grown} after {steps} steps (largest count {nb_max})");
        assert!(
            grown >= nb_max,
            "capacity {grown} below a count of {nb_max}"
        );
        if cap < nb_max {
            assert!(grown > cap, "the short list was not grown");
        }
        let bits = |v: &[[f32; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&snap.position), bits(&cells.position), "positions");
        assert_eq!(bits(&snap.velocity), bits(&cells.velocity), "velocities");
        let rho = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(rho(&snap.density), rho(&cells.density), "densities");
        assert_eq!(loads.force, loads_cells.force, "wall force");
        assert_eq!(loads.moment, loads_cells.moment, "wall moment");
    }
}
