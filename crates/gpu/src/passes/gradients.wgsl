// Gradients pass (slosh-solver passes/gradients.rs): the renormalised
// density gradient G_i = L_i sum_j (rho_j - rho_i) F_ij r_ij V_j; with
// FREE_SURFACE the flag of Marrone et al. (lambda thresholds, the umbrella
// test on candidates, the wall-facing rule); with NORMALS the unit normal
// along L_i <grad lambda>_i.

const LAMBDA_SURFACE: f32 = 0.2;
const LAMBDA_INTERIOR: f32 = 0.75;

// a . b summed left to right, as the CPU's dot.
#entry(i, env.n)
    let xi = position_at(i);
    let rhoi = density[i];
    let h = env.h;
    var gsum = vec3<f32>(0.0);
#if FREE_SURFACE
    var lsum = vec3<f32>(0.0);
    let lam_i = lambda[i];
    let n_c = candidate_normal_at(i);
    let candidate = lam_i > LAMBDA_SURFACE && lam_i <= LAMBDA_INTERIOR;
    let umbrella = xi + h * n_c;
    let two_h2 = 2.0 * h * h;
    let h2 = h * h;
    var occupied = false;
#endif
    #fluid_neighbours(i, xi)
        let v = mass[j] / (env.rho0 + density[j]);
        let fv = kernel_f(sqrt(r2)) * v;
        gsum += ((density[j] - rhoi) * fv) * r;
#if FREE_SURFACE
        lsum += (-(lambda[j] - lam_i) * fv) * r;
        if (candidate && !occupied) {
            if (r2 >= two_h2) {
                let d = position_at(j) - umbrella;
                occupied = dot3(d, d) < h2;
            } else {
                // angle(r, n) < pi/4  <=>  r.n > |r| cos(pi/4)
                let rn = dot3(r, n_c);
                occupied = rn > 0.0 && rn * rn > 0.5 * r2;
            }
        }
#endif
    #end_neighbours
    let li = renormalisation_at(i);
    density_gradient_set(i, sym_mul(li, gsum));
#if FREE_SURFACE
    // Interior above 0.75, free surface at or below 0.2; a candidate in
    // between is free unless its umbrella holds a neighbour, it has no
    // normal, or its normal faces a wall (within 45 degrees of the wall
    // sum's direction).
    let w = wall_gradient_at(i);
    let wn = dot3(w, n_c);
    let faces_wall = wn > 0.0 && wn * wn > 0.5 * dot3(w, w);
    let candidate_free = candidate && any(n_c != vec3<f32>(0.0)) && !occupied && !faces_wall;
    free_surface[i] = select(0u, 1u, lam_i <= LAMBDA_SURFACE || candidate_free);
#endif
#if NORMALS
    let g = sym_mul(li, lsum);
    let gn = sqrt(dot3(g, g));
    // |grad lambda| ~ 1/h across the surface layer; below 1e-3 / h the
    // direction is noise.
    var nrm = vec3<f32>(0.0);
    if (gn * h > 1e-3) {
        nrm = (1.0 / gn) * g;
    }
    normal_set(i, nrm);
#endif
}
