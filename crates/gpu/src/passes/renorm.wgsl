// Renormalisation pass (slosh-solver passes/renorm.rs): B_i, L_i = B_i^-1
// (identity where ill-conditioned); with FREE_SURFACE also lambda_i and
// Marrone's candidate normal from the wall-completed matrix.

const MIN_DET: f32 = 0.05;

#entry(i, env.n)
    let xi = position_at(i);
    var b = array<f32, 6>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    var nu = vec3<f32>(0.0);
    #fluid_neighbours(i, xi)
        let v = mass[j] / (env.rho0 + density[j]);
        let fv = kernel_f(sqrt(r2)) * v;
        b[0] += r.x * r.x * fv;
        b[1] += r.y * r.y * fv;
        b[2] += r.z * r.z * fv;
        b[3] += r.x * r.y * fv;
        b[4] += r.x * r.z * fv;
        b[5] += r.y * r.z * fv;
        nu += fv * r;
    #end_neighbours
    // B ~ gamma I next to walls: the threshold is relative to tr(B) / 3.
    let t = (b[0] + b[1] + b[2]) / 3.0;
    renormalisation_set(i, sym_inverse_or_identity(b, MIN_DET * t * t * t));
#if FREE_SURFACE
    let g = gamma[i];
    let m = wall_moment_at(i);
    var bc: array<f32, 6>;
    for (var k = 0u; k < 6u; k++) {
        bc[k] = (b[k] + m[k]) / g;
    }
    lambda[i] = sym_min_eigenvalue(bc);
    let lc = sym_inverse_or_identity(bc, MIN_DET);
    let v = sym_mul(lc, nu + wall_gradient_at(i));
    let n = sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    var cand = vec3<f32>(0.0);
    if (n > 1e-12) {
        cand = (-1.0 / n) * v;
    }
    candidate_normal_set(i, cand);
#endif
}
