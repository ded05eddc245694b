// Continuity pass (slosh-solver passes/continuity.rs): the density rate
//   -rho_i [sum_j (u_j - u_i) . gradW V_j - 2 u_i . E_w] + delta h c0 sum_j psi_ij . gradW V_j
//   (+ du_i . G_i with SHIFTING)
// with the δ term's form one of DIFFUSION_NONE / SIMPLE / FULL (reads G) /
// HYDROSTATIC. Products and sums in the CPU's order.

#entry(i, env.n)
    let xi = position_at(i);
    let ui = velocity_at(i);
    let drho_i = density[i];
    let rho_i = env.rho0 + drho_i;
#if DIFFUSION_HYDROSTATIC
    // rho0 g_frame / c0^2: the hydrostatic density gradient.
    let gh = c.hydrostatic_scale * frame_at(xi, vec3<f32>(0.0));
#endif
#if DIFFUSION_FULL
    let gi = density_gradient_at(i);
#endif
    var div = 0.0;
    var dif = 0.0;
    #fluid_neighbours(i, xi)
        let rho_j = env.rho0 + density[j];
        let fv = kernel_f(sqrt(r2)) * mass[j] / rho_j;
        div += dot3(velocity_at(j) - ui, r) * fv;
#if !DIFFUSION_NONE
        var d = density[j] - drho_i;
#if DIFFUSION_FULL
        let gj = density_gradient_at(j);
        d -= 0.5 * ((gi.x + gj.x) * r.x + (gi.y + gj.y) * r.y + (gi.z + gj.z) * r.z);
#endif
#if DIFFUSION_HYDROSTATIC
        d -= dot3(gh, r);
#endif
        dif += 2.0 * d * fv;
#endif
    #end_neighbours
    let ew = wall_gradient_at(i);
    let compression = -rho_i * div;
    let compression_wall = 2.0 * rho_i * dot3(ui, ew);
    var rate = compression + compression_wall;
#if !DIFFUSION_NONE
    rate += c.delta_h_c0 * dif;
#endif
#if SHIFTING
    rate += dot3(shifting_at(i), density_gradient_at(i));
#endif
    density_rate[i] = rate;
}
