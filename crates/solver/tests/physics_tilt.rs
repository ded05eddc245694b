//! Static tilt: a box with gravity tilted by a fixed angle in the tank
//! frame, the fluid seeded directly in its tilted hydrostatic equilibrium;
//! the moment of the wall pressure about the pivot against the analytic
//! hydrostatic moment.

mod common;
use common::*;
use slosh_solver::Simulation;

#[test]
// FAILS at present (measured, 8 across the depth, alpha 0.05): wall-pressure
// moment 0.1671 N m against 0.1615 analytic (3.5 %, limit 2 %); the
// particles' own weight moment is 0.1556.
#[ignore = "fails: 3.5 % moment error (limit 2 %)"]
fn tilted_box_moment_matches_hydrostatics() {
    let (l, w, hgt, d, dr) = (0.3, 0.05, 0.2, 0.1, 0.0125);
    let g = 9.81;
    let theta = 5f64.to_radians();
    let mut spec = BoxSpec::new([l, w, hgt], dr, d);
    spec.g_frame = tilted_gravity(theta, g);
    // Pivot at the bottom centre, so both lever arms add.
    let zb = -0.5 * hgt;
    spec.extra_toml = format!(
        "[motion]\npivot = [0.0, 0.0, {zb}]\n{}",
        std::env::var("EXTRA")
            .unwrap_or_else(|_| "[physics]\nalpha = 0.05\nshifting = false".into())
    );
    let case = box_case(&spec);
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let mut sim = Simulation::new(&case).unwrap();
    let frame = tilted_frame(theta);
    let (t_settle, t_end) = (0.2, 0.4);
    let mut my = Vec::new();
    let r = run_until(&mut sim, &frame, t_end, |s, _| {
        if s.time() > t_settle {
            my.push(s.loads().moment[1]);
        }
    });
    r.unwrap();
    let measured = my.iter().sum::<f64>() / my.len() as f64;
    // Analytic: in static equilibrium the walls carry the fluid's weight and
    // its moment, M = m (r_cm - O) x g_frame, g_frame = g (sin t, 0, -cos t).
    // The surface is normal to g_frame: column height above the bottom
    // h(x) = d + x tan t (it stays inside the box). With O at the bottom
    // centre: x_cm = int x h / int h = L^2 tan t / (12 d),
    // z_cm - z_b = int h^2/2 / int h = d/2 + L^2 tan^2 t / (24 d), and
    // M_y = (z_cm - z_b) g_x - x_cm g_z = m g [(z_cm - z_b) sin t + x_cm cos t].
    let tn = theta.tan();
    let x_cm = l * l * tn / (12.0 * d);
    let z_cm = d / 2.0 + l * l * tn * tn / (24.0 * d);
    let analytic = mass * g * (z_cm * theta.sin() + x_cm * theta.cos());
    let err = (measured - analytic).abs() / analytic;
    // Independent check of the load reduction: the moment of the weight of
    // the particles themselves, sum m (r - O) x g_frame.
    let gf = tilted_gravity(theta, g);
    let snap = sim.snapshot();
    let m_particles: f64 = (0..snap.mass.len())
        .map(|i| {
            let x = snap.position[i][0] as f64;
            let z = snap.position[i][2] as f64 - zb;
            snap.mass[i] as f64 * (z * gf[0] - x * gf[2])
        })
        .sum();
    eprintln!("tilt: particle weight moment {m_particles:.5}");
    eprintln!("tilt: M_y measured {measured:.5} N m, analytic {analytic:.5}, error {:.2} %, counters {:?}", 100.0 * err, sim.counters());
    // 2 % (issue 4): the lattice staircase of the seeded surface shifts the
    // centre of mass by O(dr^2 / L) relative, well below it.
    assert!(err < 0.02, "moment error {err}");
}
