//! Diagnostic run (ignored): prints the still-box history; EXTRA env var
//! adds TOML.
mod common;
use common::*;
use slosh_solver::{FrameState, Simulation};

#[test]
#[ignore]
fn diag() {
    let h_fill = 0.1;
    let dr = h_fill / 8.0;
    let wy: f64 = std::env::var("WIDTH")
        .ok()
        .and_then(|w| w.parse().ok())
        .unwrap_or(0.05);
    let lz: f64 = std::env::var("LZ")
        .ok()
        .and_then(|w| w.parse().ok())
        .unwrap_or(0.2);
    let mut spec = BoxSpec::new([0.15, wy, lz], dr, h_fill);
    spec.extra_toml = std::env::var("EXTRA")
        .unwrap_or_default()
        .replace("\\n", "\n");
    let case = box_case(&spec);
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let mut k = 0;
    let r = run_until(&mut sim, &frame, 1.0, |s, info| {
        k += 1;
        if k % 100 == 0 {
            let sn = s.snapshot();
            let (im, _) = sn
                .velocity
                .iter()
                .enumerate()
                .map(|(i, v)| (i, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
                .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            eprintln!(
                "  fastest {} at {:?} u {:?} rho {}",
                im, sn.position[im], sn.velocity[im], sn.density[im]
            );
            let dmax = sn
                .density
                .iter()
                .map(|d| (d - 1000.0).abs())
                .fold(0.0, f32::max);
            eprintln!(
                "t {:.3} dt {:.2e} umax {:.3e} KE {:.3e} Fz/W {:.4} drho_max {:.2} {:?}",
                s.time(),
                info.dt,
                info.u_max,
                s.energies(&frame(0.0)).kinetic,
                -s.loads().force[2] / (mass * 9.81),
                dmax,
                s.counters()
            );
        }
    });
    eprintln!("{r:?}");
}

#[test]
#[ignore]
fn diag_static() {
    let h_fill = 0.1;
    let dr = h_fill / 8.0;
    let mut spec = BoxSpec::new([0.15, 0.05, 0.2], dr, h_fill);
    spec.extra_toml = format!(
        "{}\n[time]\nfixed_dt = 1e-7",
        std::env::var("EXTRA")
            .unwrap_or_default()
            .replace("\\n", "\n")
    );
    let case = box_case(&spec);
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    sim.step(&frame).unwrap();
    let s = sim.snapshot();
    let gam = sim.shepard();
    let n0 = case.fluid.position.clone();
    for layer in 0..8 {
        let z = -0.1 + (layer as f32 + 0.5) * dr as f32;
        let mut line = format!("z {z:.4}:");
        for ix in 0..6 {
            let x = -0.075 + (ix as f32 + 0.5) * dr as f32;
            let i = (0..n0.len())
                .find(|&i| {
                    (n0[i][2] - z).abs() < 1e-5
                        && (n0[i][0] - x).abs() < 1e-5
                        && (n0[i][1] - (-0.025 + 0.5 * dr as f32)).abs() < 1e-5
                })
                .unwrap();
            line += &format!(
                " [g {:.3} az {:.2} ax {:.2} ay {:.2} dr/dt {:.1}]",
                gam[i],
                s.velocity[i][2] / 1e-7,
                s.velocity[i][0] / 1e-7,
                s.velocity[i][1] / 1e-7,
                (s.density[i] - case.fluid.density[i]) / 1e-7
            );
        }
        eprintln!("{line}");
    }
    let wp = sim.wall_pressure();
    let pmin = wp.iter().map(|x| x.1).fold(f32::MAX, f32::min);
    let pmax = wp.iter().map(|x| x.1).fold(f32::MIN, f32::max);
    eprintln!("p_b range {pmin} .. {pmax}");
    eprintln!(
        "loads {:?} weight {}",
        sim.loads(),
        case.fluid.mass.iter().map(|&m| m as f64).sum::<f64>() * 9.81
    );
}

#[test]
#[ignore]
fn diag_zero_g() {
    // Full box, no gravity, uniform density, a small random velocity: the
    // kinetic energy must decay.
    let dr = 0.0125;
    let mut spec = BoxSpec::new([0.1, 0.1, 0.1], dr, 0.1);
    spec.world_gravity = [0.0; 3];
    spec.hydrostatic = 0.0;
    spec.extra_toml = std::env::var("EXTRA")
        .unwrap_or_default()
        .replace("\\n", "\n");
    let mut case = box_case(&spec);
    let mut seed = 7u64;
    case.fluid.velocity = (0..case.fluid.position.len())
        .map(|_| {
            let mut r = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((seed >> 33) as f64 / (1u64 << 31) as f64 - 0.5) as f32 * 0.02
            };
            [r(), r(), r()]
        })
        .collect();
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let mut k = 0;
    let r = run_until(&mut sim, &frame, 0.5, |s, info| {
        k += 1;
        if k % 100 == 0 {
            eprintln!(
                "t {:.3} umax {:.3e} KE {:.3e} {:?}",
                s.time(),
                info.u_max,
                s.energies(&frame(0.0)).kinetic,
                s.counters()
            );
        }
    });
    eprintln!("{r:?}");
}
