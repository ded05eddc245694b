// The particles' part of the time-series row's loads (slosh-solver
// sim/outputs.rs, loads and momentum_loads), summed per workgroup into
// row_partials (see PARTIALS in common.wgsl), 12 words:
//   0-5   the wall image's support, -m_i a_image,i, and with NO_SLIP the
//         wall shear -V_i s_ib on the elements near i: force and moment
//         about the pivot (the wall load, with the element pressures of
//         loads.wgsl and the bounce's impulse from the host);
//   6-11  the momentum balance m_i (g_frame(x_i, u_i) - a_i): force and
//         moment.

const PARTIAL_WORDS: u32 = 12u;

#entry_group(i, env.n)
    var fw = vec3<f32>(0.0);
    var mw = vec3<f32>(0.0);
    var fm = vec3<f32>(0.0);
    var mm = vec3<f32>(0.0);
    if (in_range) {
        let x = position_at(i);
        let u = velocity_at(i);
        let m = mass[i];
        let rho = env.rho0 + density[i];
        let o = env.pivot.xyz;
        let a_w = wall_image_acc(env.c2, rho, wall_image_at(i), density_gradient_at(i), frame_at(x, vec3<f32>(0.0)));
        fw = -m * a_w;
        mw = cross(x - o, fw);
#if NO_SLIP
        let v = m / rho;
        let ce = cell[i];
        #wall_neighbours(ce, x)
            let ws = kernel_w(sqrt(r2)) * element_area(b);
            let s = wall_shear(c.mu_wall, u, element_normal(b), r, ws, env.dr);
            let f = -v * s;
            fw += f;
            mw += cross(element_centroid(b) - o, f);
        #end_neighbours
#endif
        fm = m * (frame_at(x, u) - acceleration_at(i));
        mm = cross(x - o, fm);
    }
    partial_put3(li, 0u, fw);
    partial_put3(li, 3u, mw);
    partial_put3(li, 6u, fm);
    partial_put3(li, 9u, mm);
    partial_reduce(li, wg);
}
