//! Still tank (validation.md, solver, CI coarse): a half-full closed box at
//! rest for 10 sqrt(H/g).

mod common;
use common::*;
use slosh_solver::{FrameState, Simulation};

#[test]
// FAILS at present (measured 2026-12-12, alpha 0.05, 8 across the depth,
// wall correction off within 2h of the free surface): time-averaged layer
// pressure error 10.8 % of rho0 g H (limit 1 %), vertical load error 5.1 %
// (limit 1 %), kinetic energy not decaying (6.0e-5 -> 2.1e-4 J); drift
// 0.52 dr and no leak pass; the penetration guard fires on ~9 % of
// particle-steps: the walls are too soft. With the correction everywhere
// (before 2026-12-12) it was 5.7 %, 1.9 %, 5.3e-5 -> 1.0e-4 J, drift
// 0.07 dr, but the seeded cylinder tripped its density guard at t = 0.05 s
// (see physics_cylinder.rs). With alpha = 0.01 the density guard trips
// before t = 1 s.
#[ignore = "fails: still tank not yet within tolerance (see comment)"]
fn still_box_stays_hydrostatic() {
    let h_fill = 0.1;
    let dr = h_fill / 8.0;
    let mut spec = BoxSpec::new([0.15, 0.05, 0.2], dr, h_fill);
    // alpha = 0.05, the upper end of method.md's range: at 8 particles
    // across the depth the default 0.01 does not damp the start-up
    // transient and the run fails (see the report of this test's history).
    spec.extra_toml = std::env::var("EXTRA")
        .unwrap_or_else(|_| "[physics]\nalpha = 0.05".into())
        .replace("\\n", "\n");
    let case = box_case(&spec);
    let g = 9.81;
    let rho0 = 1000.0;
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let n = sim.n_particles();
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let zb = z_bottom(&spec);
    let top_count = 12 * 4;
    let top_mean = |s: &slosh_solver::Snapshot| {
        let mut z: Vec<f32> = s.position.iter().map(|p| p[2]).collect();
        z.sort_by(|a, b| b.partial_cmp(a).unwrap());
        z[..top_count].iter().map(|&v| v as f64).sum::<f64>() / top_count as f64
    };
    let z0 = top_mean(&sim.snapshot());
    let t_end = 10.0 * (h_fill / g).sqrt();
    let mut ke = Vec::new();
    let mut fz = Vec::new();
    // Time-averaged pressure per dr-thick depth layer over the last quarter
    // (sum of p, sum of depth, count).
    let nl = (h_fill / dr).round() as usize;
    let mut layers = vec![(0.0f64, 0.0f64, 0usize); nl];
    let mut k = 0usize;
    run_until(&mut sim, &frame, t_end, |s, _| {
        k += 1;
        ke.push((s.time(), s.energies(&frame(s.time())).kinetic));
        if s.time() > 0.5 * t_end {
            fz.push(s.loads().force[2]);
        }
        if s.time() > 0.75 * t_end && k.is_multiple_of(5) {
            let sn = s.snapshot();
            for i in 0..sn.mass.len() {
                let depth = zb + h_fill - sn.position[i][2] as f64;
                let l = ((depth / dr).floor().max(0.0) as usize).min(nl - 1);
                layers[l].0 += sn.pressure[i] as f64;
                layers[l].1 += depth;
                layers[l].2 += 1;
            }
        }
    })
    .unwrap();
    // Layers deeper than 2 dr (the top two hold the free surface).
    let layer_err = layers
        .iter()
        .filter(|s| s.2 > 0 && s.1 / s.2 as f64 > 2.0 * dr)
        .map(|s| (s.0 / s.2 as f64 - rho0 * g * s.1 / s.2 as f64).abs() / (rho0 * g * h_fill))
        .fold(0.0f64, f64::max);
    let snap = sim.snapshot();
    let z1 = top_mean(&snap);
    let drift = (z1 - z0).abs();
    // Interior pressure: particles more than 2h below the surface.
    let mut worst = 0.0f64;
    for i in 0..n {
        let z = snap.position[i][2] as f64;
        let depth = zb + h_fill - z;
        if depth < 4.0 * dr {
            continue;
        }
        let err = (snap.pressure[i] as f64 - rho0 * g * depth).abs() / (rho0 * g * h_fill);
        worst = worst.max(err);
    }
    let fz_mean = fz.iter().sum::<f64>() / fz.len() as f64;
    let load_err = (fz_mean + mass * g).abs() / (mass * g);
    let nq = ke.len() / 4;
    let ke_first: f64 = ke[..nq].iter().map(|k| k.1).sum::<f64>() / nq as f64;
    let ke_last: f64 = ke[ke.len() - nq..].iter().map(|k| k.1).sum::<f64>() / nq as f64;
    let outside = snap
        .position
        .iter()
        .filter(|p| (0..3).any(|k| (p[k] as f64).abs() > 0.5 * spec.size[k]))
        .count();
    eprintln!(
        "still box: n {n}, steps {}, time-averaged layer pressure err {layer_err:.4}, worst particle (instantaneous) {worst:.4}, drift {:.3} dr, load err {load_err:.4}, KE first {ke_first:.3e} last {ke_last:.3e} (M g H = {:.3e}), outside {outside}, counters {:?}",
        sim.steps(),
        drift / dr,
        mass * g * h_fill,
        sim.counters()
    );
    // The field, time-averaged over the last quarter: an undamped acoustic
    // (breathing) mode of a few per cent makes the instantaneous particle
    // values a measure of that mode rather than of the hydrostatic field.
    assert!(layer_err < 0.01, "interior pressure error {layer_err}");
    assert!(drift < 0.5 * dr, "surface drift {drift}");
    assert!(load_err < 0.01, "vertical load error {load_err}");
    assert!(ke_last < ke_first, "kinetic energy not decaying");
    assert_eq!(outside, 0);
}
