//! Still tank (validation.md, solver, CI coarse): a half-full closed box at
//! rest. The default walls (energy-conserving boundary integrals with the
//! wall image), no shifting (see below).

mod common;
use common::*;
use slosh_solver::{FrameState, Simulation};

/// What one still-box run measured.
struct Still {
    /// Largest time-averaged layer pressure error, relative to rho0 g H.
    layer_err: f64,
    /// Mean height change of the top layer (m).
    drift: f64,
    /// Relative error of the mean vertical load against the weight.
    load_err: f64,
    /// The same for the momentum-balance load.
    load_err_fluid: f64,
    /// Mean kinetic energy over the first and the last quarter (J).
    ke_first: f64,
    ke_last: f64,
    /// `M g H` (J).
    mgh: f64,
    /// Particles outside the box.
    outside: usize,
    /// Share of particle-steps on which the wall bounce acted.
    guard_share: f64,
    dr: f64,
}

/// Box 0.15 x 0.05 x 0.2 m filled to H = 0.1 m with `n` particles across
/// the depth, at rest for `periods * sqrt(H / g)`.
fn still_box(n: f64, periods: f64) -> Still {
    let h_fill = 0.1;
    let dr = h_fill / n;
    let size = [0.15, 0.05, 0.2];
    let mut spec = BoxSpec::new(size, dr, h_fill);
    // alpha = 0.05 (upper end of method.md's range) damps the start-up
    // transient at this coarse resolution. Shifting off: the box is a
    // hand-built lattice without gaps, which needs none (with the former
    // walls and shifting, 12 across: layer error 7.5 %, drift 0.28 dr,
    // load error 3.9 %).
    spec.extra_toml = "[physics]\nalpha = 0.05\nshifting = false".into();
    let case = box_case(&spec);
    let g = 9.81;
    let rho0 = 1000.0;
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let zb = z_bottom(&spec);
    let top_count = ((size[0] / dr).round() * (size[1] / dr).round()) as usize;
    let top_mean = |s: &slosh_solver::Snapshot| {
        let mut z: Vec<f32> = s.position.iter().map(|p| p[2]).collect();
        z.sort_by(|a, b| b.partial_cmp(a).unwrap());
        z[..top_count].iter().map(|&v| v as f64).sum::<f64>() / top_count as f64
    };
    let z0 = top_mean(&sim.snapshot());
    let t_end = periods * (h_fill / g).sqrt();
    let mut ke = Vec::new();
    let mut fz = Vec::new();
    let mut fz_fluid = Vec::new();
    // Time-averaged pressure per dr-thick depth layer over the last quarter
    // (sum of p, sum of depth, count): an acoustic (breathing) mode of a
    // few per cent makes instantaneous particle values a measure of that
    // mode rather than of the hydrostatic field.
    let mut layers = Layers::new(dr, 0.5 * dr, h_fill);
    let mut k = 0usize;
    run_until(&mut sim, &frame, t_end, |s, _| {
        k += 1;
        ke.push(s.energies(&frame(s.time())).kinetic);
        if s.time() > 0.5 * t_end {
            fz.push(s.loads().force[2]);
            fz_fluid.push(s.momentum_loads().force[2]);
        }
        if s.time() > 0.75 * t_end && k.is_multiple_of(5) {
            let sn = s.snapshot();
            for i in 0..sn.mass.len() {
                let depth = zb + h_fill - sn.position[i][2] as f64;
                layers.add(depth, sn.pressure[i] as f64);
            }
        }
    })
    .unwrap();
    // Layers deeper than 2 dr (the top two hold the free surface).
    let layer_err = layers.worst_error(rho0 * g, rho0 * g * h_fill, "rho0 g H", 2.0 * dr);
    let snap = sim.snapshot();
    let drift = top_mean(&snap) - z0;
    let load_err = (mean(&fz) + mass * g).abs() / (mass * g);
    let load_err_fluid = (mean(&fz_fluid) + mass * g).abs() / (mass * g);
    let nq = ke.len() / 4;
    print_tenths("KE (J)", &ke);
    let ke_first = mean(&ke[..nq]);
    let ke_last = mean(&ke[ke.len() - nq..]);
    let outside = snap
        .position
        .iter()
        .filter(|p| (0..3).any(|k| (p[k] as f64).abs() > 0.5 * spec.size[k]))
        .count();
    let r = Still {
        layer_err,
        drift,
        load_err,
        load_err_fluid,
        ke_first,
        ke_last,
        mgh: mass * g * h_fill,
        outside,
        guard_share: sim.counters().penetration as f64
            / (sim.steps() as f64 * sim.n_particles() as f64),
        dr,
    };
    eprintln!(
        "still box {n} across, {periods} sqrt(H/g): {} particles, {} steps, layer pressure error {:.4}, drift {:+.3} dr, load error {:.4} (momentum balance {:.4}), KE first {:.3e} last {:.3e} (M g H = {:.3e}), outside {outside}, penetration guard per particle-step {:.4}",
        sim.n_particles(),
        sim.steps(),
        r.layer_err,
        r.drift / dr,
        r.load_err,
        r.load_err_fluid,
        r.ke_first,
        r.ke_last,
        r.mgh,
        r.guard_share
    );
    r
}

#[test]
fn still_box_stays_hydrostatic() {
    // 12 across, 30 sqrt(H/g) = 3 s, long enough to see the start-up
    // transient die. Measured 2026-12-17 with the energy-conserving walls
    // and the wall image (each element's share with its own normal): layer
    // error 1.16 % (every layer 0.5-1.1 % high, the deepest -0.5 %), drift
    // -0.17 dr, load error 0.00 % (momentum balance 0.00 %), KE first
    // quarter 6.3e-6 J, last 5.3e-7 J, wall bounce on 0.00 % of
    // particle-steps, 95 s. With one combined normal for the image the
    // edges of this narrow box went wrong: layer error 30 %, KE growing
    // to 8.3e-4 J. The wall-tangential form (the default before) gave
    // 0.90 % / -0.23 dr / 0.52 % with the guard on 16 % of particle-steps.
    let r = still_box(12.0, 30.0);
    // The interior reads about 1 % of rho0 g H high: the symmetric
    // pressure gradient does not hold the hydrostatic field at a free
    // surface (its truncated kernel asks the top layers for more pressure,
    // docs/solver.md), and the excess carries down the column. It is a
    // resolution error: at 8 across it is 2.87 % (measured), so it falls
    // faster than dr (12/8 = 1.5); the check below runs both.
    assert!(
        r.layer_err < 0.015,
        "interior pressure error {}",
        r.layer_err
    );
    let coarse = still_box(8.0, 30.0);
    assert!(
        r.layer_err < coarse.layer_err / 1.5,
        "the layer error does not converge: {} at 8 across, {} at 12",
        coarse.layer_err,
        r.layer_err
    );
    assert!(r.drift.abs() < 0.5 * r.dr, "surface drift {}", r.drift);
    assert!(r.load_err < 0.01, "vertical load error {}", r.load_err);
    assert!(
        r.load_err_fluid < 0.01,
        "momentum-balance vertical load error {}",
        r.load_err_fluid
    );
    // Small: the kinetic energy stays below 1e-4 of M g H, i.e. velocities
    // below 1.4 % of sqrt(g H).
    assert!(r.ke_last < 1e-4 * r.mgh, "kinetic energy {}", r.ke_last);
    // Decaying: the last quarter's mean below half the first quarter's
    // (measured 0.08; the hybrid form gave 2.2).
    assert!(
        r.ke_last < 0.5 * r.ke_first,
        "kinetic energy not decaying: first quarter {}, last {}",
        r.ke_first,
        r.ke_last
    );
    assert_eq!(r.outside, 0);
    // The wall bounce is a safety net: under 1 % of particle-steps.
    assert!(r.guard_share < 0.01, "wall bounce share {}", r.guard_share);
}
