// Element pressures of the loads (slosh-solver passes/loads.rs,
// element_pressure): one invocation per boundary element,
// p_b = p0 + 2 sum_i (p_i - p0) W_bi V_i, into element_pressure (bound by
// hand, see loads.rs).

// The cell of element b (the last of its words, a u32's bits).
fn element_cell(b: u32) -> u32 {
    return bitcast<u32>(elements[11u * b + 10u]);
}

#entry(e, env.n_elements)
    let x = element_centroid(e);
    let ce = element_cell(e);
    var s = 0.0;
    #fluid_near(ce, x)
        let v = mass[j] / (env.rho0 + density[j]);
        s += env.c2 * density[j] * kernel_w(sqrt(r2)) * v;
    #end_neighbours
    element_pressure[e] = env.p0 + 2.0 * s;
}
