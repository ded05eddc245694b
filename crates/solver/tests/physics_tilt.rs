//! Static tilt: a box with gravity tilted by a fixed angle in the tank
//! frame, the fluid seeded directly in its tilted hydrostatic equilibrium;
//! the moment of the wall pressure about the pivot against the analytic
//! hydrostatic moment.

mod common;
use common::*;
use slosh_solver::Simulation;

#[test]
// Measured 2026-12-17 (8 across the depth, alpha 0.05, wall-tangential
// pressure gradient): wall-pressure moment 0.16263 N m against 0.16148
// analytic (0.71 %); the particles' own weight moment 0.16092. About 31 s
// on a loaded machine. (2026-12-15, hybrid form: 0.58 %; 0.20 % before the
// loads got their own wetness ramp.)
// (Averaged over 0.2-0.4 s only, a third of a slosh period, the same run
// read 3.5 %: the seeded staircase starts a slosh that must average out.)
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
            .replace("\\n", "\n")
    );
    let case = box_case(&spec);
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let mut sim = Simulation::new(&case).unwrap();
    let frame = tilted_frame(theta);
    // The lattice staircase of the seeded surface starts a small first-mode
    // slosh (period T1 from linear theory); average over two whole periods
    // after a short start-up so that its oscillation cancels.
    let k = std::f64::consts::PI / l;
    let t1 = 2.0 * std::f64::consts::PI / (g * k * (k * d).tanh()).sqrt();
    let (t_settle, t_end) = (0.1, 0.1 + 2.0 * t1);
    let mut my = Vec::new();
    let gf = tilted_gravity(theta, g);
    let mut mw = Vec::new();
    let mut count = 0usize;
    let r = run_until(&mut sim, &frame, t_end, |s, _| {
        if s.time() > t_settle {
            my.push(s.loads().moment[1]);
            count += 1;
            if count.is_multiple_of(10) {
                let snap = s.snapshot();
                mw.push(
                    (0..snap.mass.len())
                        .map(|i| {
                            let x = snap.position[i][0] as f64;
                            let z = snap.position[i][2] as f64 - zb;
                            snap.mass[i] as f64 * (z * gf[0] - x * gf[2])
                        })
                        .sum::<f64>(),
                );
            }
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
    // the particles themselves, sum m (r - O) x g_frame, averaged alike.
    let m_particles = mw.iter().sum::<f64>() / mw.len() as f64;
    eprintln!("tilt: particle weight moment {m_particles:.5}");
    eprintln!("tilt: M_y measured {measured:.5} N m, analytic {analytic:.5}, error {:.2} %, counters {:?}", 100.0 * err, sim.counters());
    // 2 % (issue 4). The wall moment must also match the weight moment of
    // the particles (static balance; the slosh averages out over whole
    // periods): 2 % too.
    assert!(err < 0.02, "moment error {err}");
    let balance = (measured - m_particles).abs() / m_particles;
    assert!(
        balance < 0.02,
        "wall moment vs particle weight moment {balance}"
    );
}
