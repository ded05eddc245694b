//! Seeding: particle count and mass of the seed's tank, the lattice filter
//! against a brute-force search, fill fractions, mesh tanks, obstacles,
//! and refused scenes.

use slosh_case::scene::{Axis, Baffle, Fill, Heads, Obstacle, Resolution, Tank, Transform};
use slosh_case::Scene;
use slosh_geom::{Aabb, CylinderAxis, MeshSdf, Sdf, Shape};
use slosh_seed::{analytic_tank, build_tank, lattice, Cut, Lattice, Search, SeedError};
use std::f64::consts::PI;
use std::path::Path;

const R: f64 = 0.175;
const L: f64 = 0.89;

/// A still scene in the given tank, filled to `fill`, with `n` particles
/// across the depth, left on the lattice (these tests check the lattice
/// and its volumes; `relax.rs` tests the relaxed seeding).
fn scene(tank: Tank, fill: Fill, n: f64) -> Scene {
    let mut s = Scene::default_scene();
    s.tank = tank;
    s.fill = fill;
    s.motion = Default::default();
    s.resolution = Resolution {
        dr: None,
        particles_across_depth: Some(n),
        relax: false,
        ..Resolution::default()
    };
    s
}

fn cylinder(heads: Heads) -> Tank {
    Tank::Cylinder {
        radius: R,
        length: L,
        axis: Axis::X,
        heads,
        crown_radius: None,
        knuckle_radius: None,
        baffles: Vec::new(),
    }
}

fn level(z: f64) -> Fill {
    Fill {
        level: Some(z),
        ..Fill::default()
    }
}

fn fraction(f: f64) -> Fill {
    Fill {
        fraction: Some(f),
        ..Fill::default()
    }
}

fn field_of(e: SeedError) -> String {
    e.field()
        .map(str::to_string)
        .unwrap_or_else(|| format!("<{e}>"))
}

#[test]
fn seed_tank_half_full_count_mass_and_state() {
    let s = scene(cylinder(Heads::Flat), level(0.0), 15.0);
    let (case, report) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    let m = &case.meta;
    // 15 particles across the depth on the centre plane: the lattice
    // (anchored at the bounding box) has a line on the plane y = 0 when
    // D / dr is odd, dr = R / 15.5; at R / 15 the lines next to the plane
    // lose their bottom point to the dr/2 clearance of the curved shell.
    let dr = R / 15.5;
    assert!((m.dr - dr).abs() < 1e-15, "{}", m.dr);
    let column = case
        .fluid
        .position
        .iter()
        .filter(|p| (p[1] as f64).abs() < 0.25 * dr && (p[0] as f64).abs() < 0.5 * dr)
        .count();
    assert_eq!(column, 15, "particles on the vertical line at the centre");
    let n = m.n_fluid;
    // The check: within 10 % of the published 28,074.
    assert!((n as f64 / 28_074.0 - 1.0).abs() < 0.10, "{n}");
    println!(
        "seed tank, half full, 15 across: {n} particles, {} elements",
        m.n_boundary
    );
    println!("{}", slosh_seed::format_report(&report));
    // Keeping points dr/2 inside the wall erodes the curved shell by dr/2;
    // at dr = R / 15.5 the top layer lies a full dr below the surface (the
    // next one is on it), so a particle's cell reaches z = -dr/2. The cross
    // section is then the segment of the circle of radius rho = R - dr/2
    // below z = -dr/2, times the number of lattice planes along x (the
    // first dr/2 from one cap, floor(L/dr) in all). The lattice count of a
    // disc of radius ~15 dr fluctuates by ~2 % about its area (Gauss circle
    // problem), hence 4 %.
    let (rho, d) = (R - 0.5 * dr, 0.5 * dr);
    let segment = rho * rho * (d / rho).acos() - d * (rho * rho - d * d).sqrt();
    let estimate = segment / (dr * dr) * (L / dr).floor();
    println!(
        "estimate {estimate:.0}; published 28,074 ({:+.1} %)",
        100.0 * (n as f64 / 28_074.0 - 1.0)
    );
    assert!(
        ((n as f64) / estimate - 1.0).abs() < 0.04,
        "{n} vs {estimate}"
    );
    // Mass after the volume correction: rho0 x the exact half cylinder
    // (f32 masses summed in f64: relative error ~1e-7).
    let exact = PI * R * R * L / 2.0;
    assert!((m.liquid_volume - exact).abs() < 1e-14 * exact);
    let total: f64 = case.fluid.mass.iter().map(|&x| x as f64).sum();
    assert!(
        (total - 1000.0 * exact).abs() < 1e-3 * 1000.0 * exact,
        "{total}"
    );
    assert!((m.lattice_volume - n as f64 * dr.powi(3)).abs() < 1e-15);
    // Every particle dr/2 inside the wall and below the level.
    let shape = Shape::default_tank();
    for p in &case.fluid.position {
        let q = [p[0] as f64, p[1] as f64, p[2] as f64];
        // f32 positions move points by up to 3e-8 m: allow that.
        assert!(shape.signed_distance(q) < -0.5 * dr + 1e-7, "{q:?}");
        assert!(q[2] < 0.0);
    }
    // Hydrostatic state: c0 = 10 sqrt(g H), H = R; rho = rho0 + rho0 g (0 - z) / c0^2.
    let c0 = 10.0 * (9.81 * R).sqrt();
    assert!((m.c0 - c0).abs() < 1e-12 * c0);
    for (p, &rho) in case
        .fluid
        .position
        .iter()
        .zip(&case.fluid.density)
        .take(500)
    {
        let expect = 1000.0 * (1.0 + 9.81 * (0.0 - p[2] as f64) / (c0 * c0));
        assert!((rho as f64 - expect).abs() < 1e-4, "{rho} vs {expect}");
    }
    assert!(case.fluid.velocity.is_empty());
    assert!((m.h - 2.0 * dr).abs() < 1e-15);
    assert!((report.expected_neighbours - 4.0 / 3.0 * PI * 64.0).abs() < 1e-9);
    // Resolved scene: dr, level and c0 written back.
    assert_eq!(m.scene.resolution.dr, Some(m.dr));
    assert_eq!(m.scene.resolution.particles_across_depth, None);
    assert_eq!(m.scene.fill.level, Some(0.0));
    assert_eq!(m.scene.fluid.sound_speed, Some(m.c0));
    case.check(Path::new("<memory>")).unwrap();
    // Boundary elements: areas sum to the tessellated wall (which converges
    // to 2 pi R L + 2 pi R^2 at second order: 0.1 % at this size), and the
    // divergence theorem sum (c . n) a / 3 gives the enclosed volume.
    let b = &case.boundary;
    let area: f64 = b.area.iter().map(|&a| a as f64).sum();
    let exact_area = 2.0 * PI * R * L + 2.0 * PI * R * R;
    assert!(
        (area - exact_area).abs() < 2e-3 * exact_area,
        "{area} vs {exact_area}"
    );
    let vol: f64 = (0..b.area.len())
        .map(|i| {
            let (c, nn) = (b.centroid[i], b.normal[i]);
            (c[0] * nn[0] + c[1] * nn[1] + c[2] * nn[2]) as f64 * b.area[i] as f64 / 3.0
        })
        .sum();
    assert!(
        (vol - PI * R * R * L).abs() < 5e-3 * PI * R * R * L,
        "{vol}"
    );
    assert_eq!(m.group_names, ["head_min", "shell", "head_max"]);
}

#[test]
fn seed_tank_at_dr_0_0111_matches_validation_range() {
    // validation.md: "a lattice at dr near 0.0111 gives 29,000 to 31,000".
    let mut s = scene(cylinder(Heads::Flat), level(0.0), 15.0);
    s.resolution.dr = Some(0.0111);
    s.resolution.particles_across_depth = None;
    let (case, _) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    println!("dr = 0.0111: {} particles", case.meta.n_fluid);
    assert!((29_000..=31_000).contains(&case.meta.n_fluid));
}

#[test]
fn reseeding_the_resolved_scene_gives_the_same_case() {
    let s = scene(cylinder(Heads::Torispherical), fraction(0.3), 8.0);
    let (a, _) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    let (b, _) = slosh_seed::seed(&a.meta.scene, Path::new(".")).unwrap();
    assert_eq!(a.fluid, b.fluid);
    assert_eq!(a.boundary, b.boundary);
    assert_eq!(a.meta.scene, b.meta.scene);
}

#[test]
fn coarse_search_equals_brute_force() {
    // Several tanks: analytic (with baffles), and a mesh SDF.
    let tori = analytic_tank(&cylinder(Heads::Torispherical)).unwrap();
    let baffled = analytic_tank(&Tank::Box {
        size: [0.6, 0.3, 0.25],
        baffles: vec![
            Baffle {
                position: 0.05,
                hole_radius: 0.04,
            },
            Baffle {
                position: -0.2,
                hole_radius: 0.0,
            },
        ],
    })
    .unwrap();
    let sphere = Shape::Sphere { radius: 0.2 };
    let mesh = sphere.tessellate(0.02).unwrap();
    let msdf = MeshSdf::new(&mesh).unwrap();
    let vertical = Shape::Cylinder {
        radius: 0.1,
        length: 0.2,
        axis: CylinderAxis::Z,
        heads: slosh_geom::Heads::Ellipsoidal,
    };
    let cases: Vec<(&dyn Sdf, Aabb, f64, f64)> = vec![
        (&tori, tori.bbox(), R / 9.0, 0.05),
        (&baffled, baffled.bbox(), 0.011, 0.08),
        (&msdf, mesh.bbox(), 0.013, 0.1),
        (&vertical, vertical.bbox(), 0.007, 0.1),
    ];
    for (sdf, bb, dr, lvl) in cases {
        let lat = Lattice::over(&bb, dr);
        let cut = Cut {
            margin: 0.5 * dr,
            level: lvl,
            region: None,
        };
        let fast = lattice::fill(sdf, &lat, &cut, Search::Coarse);
        let slow = lattice::fill(sdf, &lat, &cut, Search::BruteForce);
        let key = |v: &[[f64; 3]]| {
            let mut k: Vec<[u64; 3]> = v.iter().map(|p| p.map(f64::to_bits)).collect();
            k.sort_unstable();
            k
        };
        assert!(!slow.points.is_empty());
        assert_eq!(key(&fast.points), key(&slow.points));
        println!(
            "{} points: {} SDF queries coarse vs {} brute force",
            slow.points.len(),
            fast.sdf_queries,
            slow.sdf_queries
        );
        assert!(fast.sdf_queries < slow.sdf_queries);
    }
}

#[test]
fn fill_fractions_on_torispherical_cylinder() {
    for axis in [Axis::X, Axis::Z] {
        for f in [0.05, 0.5, 0.95] {
            let mut t = cylinder(Heads::Torispherical);
            if let Tank::Cylinder { axis: a, .. } = &mut t {
                *a = axis;
            }
            let s = scene(t.clone(), fraction(f), 6.0);
            let (case, report) = slosh_seed::seed(&s, Path::new(".")).unwrap();
            // Check with the geometry layer directly.
            let shape = analytic_tank(&t).unwrap();
            let got = shape.volume_below(case.meta.fill_level) / shape.volume();
            assert!((got - f).abs() <= 1e-6 * f, "{axis:?} {f}: {got}");
            assert!((report.fill_fraction - f).abs() <= 1e-6 * f);
            assert_eq!(
                case.meta.scene.tank,
                match t {
                    Tank::Cylinder {
                        radius,
                        length,
                        axis,
                        heads,
                        baffles,
                        ..
                    } => Tank::Cylinder {
                        radius,
                        length,
                        axis,
                        heads,
                        crown_radius: Some(2.0 * R),
                        knuckle_radius: Some(0.2 * R),
                        baffles,
                    },
                    _ => unreachable!(),
                }
            );
        }
    }
}
#[test]
fn mesh_tank_in_millimetres_with_transform() {
    let dir = tempfile::tempdir().unwrap();
    // A sphere of radius 200 mm written in mm, centred at (0, 0, 0), then
    // scaled by 0.5 and shifted up by 0.3 m: radius 0.1 m at z = 0.3.
    let mut mesh = Shape::Sphere { radius: 200.0 }.tessellate(10.0).unwrap();
    let exact_poly = mesh.volume() * 1e-9 * 0.125;
    mesh.triangles.iter_mut().take(7).for_each(|t| t.swap(1, 2)); // orient repairs these
    slosh_geom::io::write_stl(&dir.path().join("ball.stl"), &mesh).unwrap();
    let tank = Tank::Mesh {
        path: "ball.stl".into(),
        units: slosh_case::scene::LengthUnit::Mm,
        transform: Transform {
            scale: 0.5,
            rotate_deg: [10.0, 20.0, 30.0],
            translate: [0.0, 0.0, 0.3],
        },
        orient: true,
        weld_tolerance: 1e-9,
    };
    let s = scene(tank, fraction(0.5), 10.0);
    let geo = build_tank(&s, dir.path()).unwrap();
    // STL soups are welded; the polyhedron volume is that of the mesh.
    let v = geo.volume;
    assert!(
        (v - exact_poly).abs() < 1e-6 * exact_poly,
        "{v} vs {exact_poly}"
    );
    assert!((geo.bbox.max[2] - 0.4).abs() < 1e-3 && (geo.bbox.min[2] - 0.2).abs() < 1e-3);
    assert!(geo.warnings.iter().any(|w| w.contains("re-oriented")));
    let (case, report) = slosh_seed::seed(&s, dir.path()).unwrap();
    let m = &case.meta;
    // Depth at the centre: from the bottom (0.2) to the level (0.3 +- mesh).
    assert!((m.fill_level - 0.3).abs() < 2e-3, "{}", m.fill_level);
    // dr = depth / 10, or depth / 10.5 where that puts 10 particles on the
    // vertical line at the centre (curved bottom).
    let depth = m.fill_level - 0.2;
    assert!(
        (m.dr - depth / 10.0).abs() < 2e-4 || (m.dr - depth / 10.5).abs() < 2e-4,
        "{} for a depth {depth}",
        m.dr
    );
    assert!((m.liquid_volume - 0.5 * v).abs() < 1e-6 * v);
    let total: f64 = case.fluid.mass.iter().map(|&x| x as f64).sum();
    assert!((total - 1000.0 * m.liquid_volume).abs() < 1e-3 * total);
    assert_eq!(m.input_hashes.len(), 1);
    let hash = &m.input_hashes["ball.stl"];
    assert_eq!(hash.len(), 64);
    println!("{}", slosh_seed::format_report(&report));
    case.check(Path::new("<memory>")).unwrap();
}

#[test]
fn obstacle_and_liquid_region_in_a_box() {
    // A dam-break-like box: liquid column in the x < -0.2 part, an obstacle
    // on the floor downstream.
    let tank = Tank::Box {
        size: [1.0, 0.4, 0.5],
        baffles: Vec::new(),
    };
    let mut s = scene(tank, Fill::default(), 10.0);
    s.fill.region_min = Some([-0.5, -0.2, -0.25]);
    s.fill.region_max = Some([-0.2, 0.2, 0.05]);
    s.resolution = Resolution {
        dr: Some(0.02),
        particles_across_depth: None,
        relax: false,
        ..Resolution::default()
    };
    s.obstacles.push(Obstacle {
        name: Some("block".into()),
        min: [0.2, -0.1, -0.25],
        max: [0.3, 0.1, -0.1],
    });
    s.obstacles.push(Obstacle {
        name: None,
        min: [-0.45, -0.05, -0.25],
        max: [-0.35, 0.05, -0.15],
    });
    let (case, _) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    let m = &case.meta;
    // Liquid: the region box minus the part of obstacle 1 inside it.
    let exact = 0.3 * 0.4 * 0.3 - 0.1 * 0.1 * 0.1;
    assert!(
        (m.liquid_volume - exact).abs() < 1e-14,
        "{}",
        m.liquid_volume
    );
    assert!((m.fill_level - 0.05).abs() < 1e-15);
    let dr = 0.02;
    for p in &case.fluid.position {
        let q = [p[0] as f64, p[1] as f64, p[2] as f64];
        assert!(q[0] < -0.2 && q[2] < 0.05);
        // dr/2 away from the obstacle inside the region.
        let o = Aabb {
            min: [-0.45, -0.05, -0.25],
            max: [-0.35, 0.05, -0.15],
        };
        let d = (0..3)
            .map(|k| (o.min[k] - q[k]).max(q[k] - o.max[k]))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(d > 0.5 * dr - 1e-6, "{q:?} inside the obstacle margin");
    }
    // Lattice: 15 x 20 x 15 points in the region (the layers dr/2 from the
    // tank walls are kept), minus the points on or inside the obstacle:
    // x in {-0.45 .. -0.35} (6), y in {-0.05 .. 0.05} (6), z in
    // {-0.24 .. -0.16} (5); the next layers are dr/2 away and kept.
    assert_eq!(m.n_fluid, 15 * 20 * 15 - 6 * 6 * 5);
    assert_eq!(
        m.group_names[6..],
        ["block".to_string(), "obstacle1".to_string()]
    );
    // Obstacle elements point into the box (out of the fluid).
    let b = &case.boundary;
    let g = m.group_names.iter().position(|n| n == "block").unwrap() as u32;
    for i in 0..b.group.len() {
        if b.group[i] == g {
            let c = b.centroid[i];
            let n = b.normal[i];
            let into = [0.25 - c[0], 0.0 - c[1], -0.175 - c[2]];
            assert!(n[0] * into[0] + n[1] * into[1] + n[2] * into[2] > 0.0);
        }
    }
}

#[test]
fn bad_scenes_are_refused_naming_the_field() {
    let base = scene(cylinder(Heads::Flat), level(0.0), 15.0);
    // Negative dr (the scene's own validation).
    let mut s = base.clone();
    s.resolution.dr = Some(-0.01);
    s.resolution.particles_across_depth = None;
    assert_eq!(
        field_of(slosh_seed::seed(&s, Path::new(".")).unwrap_err()),
        "resolution.dr"
    );
    // Fill above the tank.
    let mut s = base.clone();
    s.fill.level = Some(0.4);
    let e = slosh_seed::seed(&s, Path::new(".")).unwrap_err();
    assert!(
        e.to_string().contains("0.4") && e.to_string().contains("0.175"),
        "{e}"
    );
    assert_eq!(field_of(e), "fill.level");
    // Memory budget.
    let mut s = base.clone();
    s.resolution.dr = Some(0.0005);
    s.resolution.particles_across_depth = None;
    s.resolution.memory_budget_mib = 1000.0;
    let e = slosh_seed::seed(&s, Path::new(".")).unwrap_err();
    assert_eq!(field_of(e), "resolution.dr");
    // Gravity not along -z.
    let mut s = base.clone();
    s.gravity = [1.0, 0.0, -9.81];
    assert_eq!(
        field_of(slosh_seed::seed(&s, Path::new(".")).unwrap_err()),
        "gravity"
    );
    // Mesh file missing.
    let mut s = base.clone();
    s.tank = Tank::Mesh {
        path: "no-such-tank.stl".into(),
        units: Default::default(),
        transform: Transform::default(),
        orient: true,
        weld_tolerance: 1e-9,
    };
    assert_eq!(
        field_of(slosh_seed::seed(&s, Path::new(".")).unwrap_err()),
        "tank.path"
    );
    // Obstacle sticking out of the tank.
    let mut s = base.clone();
    s.obstacles.push(Obstacle {
        name: None,
        min: [0.0, 0.0, 0.0],
        max: [0.1, 0.1, 0.3],
    });
    assert_eq!(
        field_of(slosh_seed::seed(&s, Path::new(".")).unwrap_err()),
        "obstacles[0]"
    );
    // No gravity and no speed scale: no sound speed can be derived.
    let mut s = base.clone();
    s.gravity = [0.0; 3];
    assert_eq!(
        field_of(slosh_seed::seed(&s, Path::new(".")).unwrap_err()),
        "fluid.sound_speed"
    );
    // A liquid region in a cylinder (no exact volume).
    let mut s = base.clone();
    s.fill = Fill {
        level: None,
        fraction: None,
        region_min: Some([-0.1, -0.1, -0.2]),
        region_max: Some([0.1, 0.1, 0.0]),
    };
    assert_eq!(
        field_of(slosh_seed::seed(&s, Path::new(".")).unwrap_err()),
        "fill.region_min"
    );
}

#[test]
fn baffles_keep_particles_away_and_give_two_sided_elements() {
    let tank = Tank::Box {
        size: [0.6, 0.3, 0.2],
        baffles: vec![Baffle {
            position: 0.1,
            hole_radius: 0.05,
        }],
    };
    let mut s = scene(tank, level(0.05), 10.0);
    s.resolution.element_size = 1.0;
    let (case, _) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    let m = &case.meta;
    let dr = m.dr;
    // Exact volume: the plate has no thickness.
    assert!((m.liquid_volume - 0.6 * 0.3 * 0.15).abs() < 1e-15);
    let mut in_hole = 0;
    for p in &case.fluid.position {
        let q = [p[0] as f64, p[1] as f64, p[2] as f64];
        let dx = (q[0] - 0.1).abs();
        let rho = q[1].hypot(q[2]);
        // Off the hole, a particle is dr/2 from the plate's plane; in the
        // hole, dr/2 from its rim.
        let d = dx.hypot((0.05 - rho).max(0.0));
        assert!(d > 0.5 * dr - 1e-6, "{q:?} too close to the baffle");
        if dx < 0.5 * dr && rho < 0.05 {
            in_hole += 1;
        }
    }
    assert!(in_hole > 0, "liquid passes through the hole");
    // Both sides of the plate carry elements with opposite normals and
    // equal areas (plate area minus the hole, up to the polygonal hole).
    let g = m.group_names.iter().position(|n| n == "baffle_0").unwrap() as u32;
    let b = &case.boundary;
    let (mut plus, mut minus) = (0.0, 0.0);
    for i in 0..b.group.len() {
        if b.group[i] == g {
            if b.normal[i][0] > 0.0 {
                plus += b.area[i] as f64;
            } else {
                minus += b.area[i] as f64;
            }
        }
    }
    let exact = 0.3 * 0.2 - PI * 0.05 * 0.05;
    assert!((plus - minus).abs() < 1e-6 * exact);
    assert!((plus - exact).abs() < 5e-3 * exact, "{plus} vs {exact}");
}

/// Particle volumes `m / rho0` of a seeded case.
fn volumes(case: &slosh_case::Case) -> Vec<f64> {
    let rho0 = case.meta.rho0;
    case.fluid.mass.iter().map(|&m| m as f64 / rho0).collect()
}

#[test]
fn particle_volumes_take_the_gap_below_the_level() {
    // A box 0.2 x 0.1 x 0.2 (centred), dr = 0.01: every wall is a lattice
    // cell face. The level z = 0.005 lands on the layer at 0.005, which is
    // dropped, so the top layer's cells end half a cell below the surface;
    // that half cell belongs to them: 1.5 dr^3 each, dr^3 for every other
    // particle (the sub-samples at z = 0.00125 and 0.00375 lie below the
    // level, 0.00625 above: the split is exact here).
    let tank = Tank::Box {
        size: [0.2, 0.1, 0.2],
        baffles: Vec::new(),
    };
    let mut s = scene(tank, level(0.005), 10.0);
    s.resolution.dr = Some(0.01);
    s.resolution.particles_across_depth = None;
    let (case, report) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    let dr3 = 1e-6;
    let v = volumes(&case);
    assert_eq!(v.len(), 20 * 10 * 10);
    let top = case
        .fluid
        .position
        .iter()
        .map(|p| p[2])
        .fold(f32::MIN, f32::max);
    assert!((top as f64 + 0.005).abs() < 1e-7, "top layer at {top}");
    for (p, &vi) in case.fluid.position.iter().zip(&v) {
        let want = if p[2] == top { 1.5 * dr3 } else { dr3 };
        // f32 masses: relative rounding 6e-8.
        assert!((vi - want).abs() < 1e-6 * want, "{p:?}: {vi:e}");
    }
    assert!(report.sampled_volume_error.abs() < 1e-12);
    assert!((report.volume_range[0] - 1.0).abs() < 1e-9);
    assert!((report.volume_range[1] - 1.5).abs() < 1e-9);
}

#[test]
fn particle_volumes_put_the_liquid_where_it_is() {
    // The seed's half-full cylinder at 8 across: the lattice covers 79 % of
    // the liquid. Weighted by their volumes, the particles must carry the
    // liquid's exact centroid height, -4 R / (3 pi) (and its exact volume).
    // Equal masses miss it (measured: 0.059 dr low): the half cell below
    // the level (the layer on the level is dropped at this dr) and the
    // gaps along the shell are spread over the whole lattice.
    let s = scene(cylinder(Heads::Flat), level(0.0), 8.0);
    let (case, report) = slosh_seed::seed(&s, Path::new(".")).unwrap();
    let dr = case.meta.dr;
    let v = volumes(&case);
    let total: f64 = v.iter().sum();
    let exact = PI * R * R * L / 2.0;
    assert!((total - exact).abs() < 1e-6 * exact, "{total} vs {exact}");
    let z_of = |w: &dyn Fn(usize) -> f64| {
        let (mut s, mut z) = (0.0, 0.0);
        for (i, p) in case.fluid.position.iter().enumerate() {
            s += w(i);
            z += w(i) * p[2] as f64;
        }
        z / s
    };
    let z_exact = -4.0 * R / (3.0 * PI);
    let z_weighted = z_of(&|i| v[i]);
    let z_equal = z_of(&|_| 1.0);
    println!(
        "centroid: exact {z_exact:.5} m, volume-weighted {z_weighted:.5} m ({:+.3} dr), equal \
         masses {z_equal:.5} m ({:+.3} dr); {}",
        (z_weighted - z_exact) / dr,
        (z_equal - z_exact) / dr,
        slosh_seed::format_report(&report)
    );
    // A sample goes to a particle up to ~1.4 dr away, so the split keeps a
    // bias of its own; measured 0.009 dr, a sixth of the equal masses'.
    // It must stay five times better than they are.
    assert!(
        (z_weighted - z_exact).abs() < 0.2 * (z_equal - z_exact).abs(),
        "weighted {z_weighted}, equal {z_equal}, exact {z_exact}"
    );
    assert!(report.sampled_volume_error.abs() < 0.01);
}

#[test]
fn a_liquid_thinner_than_the_kernel_is_warned_of() {
    // A box floor covered 2 spacings deep: the deepest particle is half a
    // spacing below the level and above the floor, the kernel's support
    // spans the layer. Four spacings deep holds particles 1.5 dr inside.
    let tank = Tank::Box {
        size: [0.2, 0.2, 0.2],
        baffles: Vec::new(),
    };
    let warned = |depth_dr: f64| {
        let mut s = scene(tank.clone(), level(-0.1 + depth_dr * 0.01), 1.0);
        s.resolution.particles_across_depth = None;
        s.resolution.dr = Some(0.01);
        let (_, r) = slosh_seed::seed(&s, Path::new(".")).unwrap();
        r.warnings.iter().any(|w| w.contains("the liquid is thin"))
    };
    assert!(warned(2.0));
    assert!(!warned(4.0));
}
