// Element pressures of the loads (slosh-solver passes/loads.rs,
// element_pressure): one invocation per boundary element,
// p_b = p0 + 2 sum_i (p_i - p0) W_bi V_i, into element_pressure; and the
// pressure load, f_b = s_b p_b n_b with its moment (c_b - O) x f_b about
// the pivot, summed per workgroup into row_partials (force, moment; see
// PARTIALS in common.wgsl). Both arrays are bound by hand (loads.rs).

const PARTIAL_WORDS: u32 = 6u;

// The cell of element b (the last of its words, a u32's bits).
fn element_cell(b: u32) -> u32 {
    return bitcast<u32>(elements[11u * b + 10u]);
}

#entry_group(e, env.n_elements)
    var f = vec3<f32>(0.0);
    var m = vec3<f32>(0.0);
    if (in_range) {
        let x = element_centroid(e);
        let ce = element_cell(e);
        var s = 0.0;
        #fluid_near(ce, x)
            let v = mass[j] / (env.rho0 + density[j]);
            s += env.c2 * density[j] * kernel_w(sqrt(r2)) * v;
        #end_neighbours
        let p = env.p0 + 2.0 * s;
        element_pressure[e] = p;
        f = (element_area(e) * p) * element_normal(e);
        m = cross(x - env.pivot.xyz, f);
    }
    partial_put3(li, 0u, f);
    partial_put3(li, 3u, m);
    partial_reduce(li, wg);
}
