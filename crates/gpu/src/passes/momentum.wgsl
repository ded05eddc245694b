// Momentum pass (slosh-solver passes/momentum.rs): the acceleration
//   g_frame - [sum_j (p_i + p_j) gradW V_j + 2 p_i E_w] / rho_i + a_wall_image
//   + (mu K sum_j pi_ij gradW V_j + wall shear) / rho_i + a_ST + a_shift
// and the fluid-neighbour count. Switches: SHIFTING (consistent-shifting
// transport, reads shifting and L), NO_SLIP (wall shear over the
// elements), SURFACE_TENSION (twice the colour-gradient force of Morris
// 2000, the free surface as a mirror image; reads normal and L).
// Products and sums in the CPU's order (dot products written out, not the
// builtin), so the two agree to rounding.

#entry(i, env.n)
    let xi = position_at(i);
    let ui = velocity_at(i);
    let rho_i = env.rho0 + density[i];
    let p_i = pressure(density[i]);
    let h2_eps = 0.01 * env.h * env.h;
    var accp = vec3<f32>(0.0);
    var vis = vec3<f32>(0.0);
#if SURFACE_TENSION
    let ni = normal_at(i);
    let li = renormalisation_at(i);
    var col = vec3<f32>(0.0);
    var divn = 0.0;
#endif
#if SHIFTING
    let ldu = sym_mul(renormalisation_at(i), shifting_at(i));
    var tr = vec3<f32>(0.0);
#endif
    var nb = 0u;
    #fluid_neighbours(i, xi)
        nb += 1u;
        let fv = kernel_f(sqrt(r2)) * mass[j] / (env.rho0 + density[j]);
        let p_j = pressure(density[j]);
        accp += ((p_i + p_j) * fv) * r;
        let uj = velocity_at(j);
        let du = uj - ui;
        vis += (dot3(du, r) / (r2 + h2_eps) * fv) * r;
#if SURFACE_TENSION
        col += fv * r;
        let lr = sym_mul(li, r);
        divn += dot3(normal_at(j) - ni, lr) * fv;
#endif
#if SHIFTING
        let a = dot3(ldu, r) * fv;
        tr += (uj - ui) * a;
#endif
    #end_neighbours
    let ew = wall_gradient_at(i);
    let accw = (2.0 * p_i) * ew;
    var shear = vec3<f32>(0.0);
#if NO_SLIP
    let ce = cell[i];
    #wall_neighbours(ce, xi)
        let ws = kernel_w(sqrt(r2)) * element_area(b);
        shear += wall_shear(c.mu_wall, ui, element_normal(b), r, ws, env.dr);
    #end_neighbours
#endif
    let inv_rho = 1.0 / rho_i;
    let g = frame_at(xi, ui);
    let a_w = wall_image_acc(env.c2, rho_i, wall_image_at(i), density_gradient_at(i), frame_at(xi, vec3<f32>(0.0)));
    let a_vis = (c.mu_k * vis + shear) * inv_rho;
    var acc = g - (accp + accw) * inv_rho + a_w + a_vis;
#if SURFACE_TENSION
    let cc = col + ew;
    acc += (-2.0 * c.sigma * inv_rho * divn * sqrt(dot3(cc, cc))) * ni;
#endif
#if SHIFTING
    acc += tr;
#endif
    acceleration_set(i, acc);
    neighbour_count[i] = nb;
}
