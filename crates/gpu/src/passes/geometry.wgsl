// Geometry pass (slosh-solver passes/geometry.rs): the wall sums of each
// particle over the boundary elements in reach. E_w (wall_gradient) and the
// wall image always; with SHIFTING the shifting wall completion; with
// FREE_SURFACE the geometric Shepard factor gamma and the wall moment M.
//
// The Shepard term is the f32 form of slosh-solver walls.rs
// (shepard_term_fast::<f32>, element_solid_angle, triangle_solid_angle,
// kernel.rs shepard_p), operation for operation; the CPU pass evaluates
// the same expressions in f64.

// slosh_solver::params::SHIFT_R, GAMMA_FLOOR and
// slosh_solver::walls::POINT_ELEMENT_SIDES (a unit test of geometry.rs
// holds them equal).
const SHIFT_R: f32 = 0.2;
const GAMMA_FLOOR: f32 = 0.05;
const POINT_ELEMENT_SIDES: f32 = 4.0;
// f32::MIN_POSITIVE.
const MIN_POSITIVE: f32 = 1.17549435e-38;

fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

fn norm3(a: vec3<f32>) -> f32 {
    return sqrt(dot3(a, a));
}

// P(q) of the Shepard factor's kernel term (kernel.rs, shepard_p).
fn shepard_p(q: f32) -> f32 {
    if (q >= 2.0) {
        return 1.0 / (4.0 * PI * q * q * q);
    }
    let q2 = q * q;
    return 21.0 / (256.0 * PI)
        * (q2 * q2 * q / 4.0 - 15.0 * q2 * q2 / 7.0 + 20.0 * q2 * q / 3.0 - 8.0 * q2 + 16.0 / 3.0);
}

// Solid angle of the triangle (a, b, cc), corners relative to the
// viewpoint (walls.rs, triangle_solid_angle: Van Oosterom-Strackee).
fn triangle_solid_angle(a: vec3<f32>, b: vec3<f32>, cc: vec3<f32>) -> f32 {
    let la = norm3(a);
    let lb = norm3(b);
    let lc = norm3(cc);
    let num = dot3(a, cross3(b, cc));
    let den = la * lb * lc + dot3(a, b) * lc + dot3(a, cc) * lb + dot3(b, cc) * la;
    return 2.0 * atan2_accurate(num, den);
}

// Solid angle of the square element seen from x (walls.rs,
// element_solid_angle).
fn element_solid_angle(x: vec3<f32>, centroid: vec3<f32>, normal: vec3<f32>, tangent: vec3<f32>, area: f32) -> f32 {
    let tn = dot3(tangent, normal);
    let t0 = tangent - normal * tn;
    let lt = norm3(t0);
    let e1 = t0 / lt;
    let e2 = cross3(normal, e1);
    let a = 0.5 * sqrt(area);
    let r = centroid - x;
    let c0 = r + a * (-e1 - e2);
    let c1 = r + a * (e1 - e2);
    let c2 = r + a * (e1 + e2);
    let c3 = r + a * (-e1 + e2);
    return triangle_solid_angle(c0, c1, c2) + triangle_solid_angle(c0, c2, c3);
}

// One element's term of gamma - 1 (walls.rs, shepard_term).
fn shepard_term(x: vec3<f32>, centroid: vec3<f32>, normal: vec3<f32>, tangent: vec3<f32>, area: f32, h: f32) -> f32 {
    let r = centroid - x;
    let q = norm3(r) / h;
    return dot3(r, normal) * shepard_p(q) / (h * h * h) * area
        - element_solid_angle(x, centroid, normal, tangent, area) / (4.0 * PI);
}

// shepard_term with far elements as point elements (walls.rs,
// shepard_term_fast).
fn shepard_term_fast(x: vec3<f32>, centroid: vec3<f32>, normal: vec3<f32>, tangent: vec3<f32>, area: f32, h: f32) -> f32 {
    let r = centroid - x;
    let r2 = dot3(r, r);
    let sides = POINT_ELEMENT_SIDES;
    if (r2 > sides * sides * area) {
        let rl = sqrt(r2);
        return dot3(r, normal) * area * (shepard_p(rl / h) / (h * h * h) - 1.0 / (4.0 * PI * r2 * rl));
    }
    return shepard_term(x, centroid, normal, tangent, area, h);
}

#entry(i, env.n)
    let x = position_at(i);
    let h = env.h;
    let rho_i = env.rho0 + density[i];
    let p_i = pressure(density[i]);
    let g = frame_at(x, vec3<f32>(0.0));
    let ramp = 1.0 / max(rho_i * sqrt(dot3(g, g)) * env.dr, MIN_POSITIVE);
    var shepard = 1.0;
    var eg = vec3<f32>(0.0);
    var gs = vec3<f32>(0.0);
    var image: array<f32, 15>;
    for (var k = 0u; k < 15u; k++) {
        image[k] = 0.0;
    }
    var volume = 0.0;
    var m = array<f32, 6>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    #wall_neighbours(cell[i], x)
        let cb = element_centroid(b);
        let n = element_normal(b);
        let s = element_area(b);
        let wk = kernel_w(sqrt(r2));
        let ws = wk * s;
        eg += ws * n;
#if SHIFTING
        let q = wk * c.inv_w_dr;
        let q2 = q * q;
        gs += (ws * (1.0 + 0.2 * SHIFT_R * q2 * q2)) * n;
#endif
        let t = shepard_term_fast(x, cb, n, element_tangent(b), s, h);
        shepard += t;
        // The image's liquid ends at its own free surface.
        let p_b = p_i + rho_i * dot3(g, r);
        let wet = clamp(p_b * ramp + 0.5, 0.0, 1.0);
        volume -= wet * t;
        let wws = wet * ws;
        image[0] += r.x * n.x * wws;
        image[1] += r.y * n.y * wws;
        image[2] += r.z * n.z * wws;
        image[3] += 0.5 * (r.x * n.y + r.y * n.x) * wws;
        image[4] += 0.5 * (r.x * n.z + r.z * n.x) * wws;
        image[5] += 0.5 * (r.y * n.z + r.z * n.y) * wws;
        // A_b n_b = wet [-t n + (r + (r . n) n) W s / 2] (|n| = 1).
        let rn = dot3(r, n);
        let wt = wet * t;
        let an = -wt * n + 0.5 * (r + rn * n) * wws;
        for (var a = 0u; a < 3u; a++) {
            for (var l = 0u; l < 3u; l++) {
                image[6u + 3u * a + l] += an[a] * n[l];
            }
        }
#if FREE_SURFACE
        m[0] += r.x * n.x * ws;
        m[1] += r.y * n.y * ws;
        m[2] += r.z * n.z * ws;
        m[3] += 0.5 * (r.x * n.y + r.y * n.x) * ws;
        m[4] += 0.5 * (r.x * n.z + r.z * n.x) * ws;
        m[5] += 0.5 * (r.y * n.z + r.z * n.y) * ws;
#endif
    #end_neighbours
    for (var k = 0u; k < 3u; k++) {
        image[k] += volume;
    }
    wall_gradient_set(i, eg);
    wall_image_set(i, image);
#if SHIFTING
    shift_wall_set(i, gs);
#endif
#if FREE_SURFACE
    gamma[i] = max(shepard, GAMMA_FLOOR);
    wall_moment_set(i, m);
#endif
}
