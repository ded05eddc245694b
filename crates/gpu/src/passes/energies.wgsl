// The energies of the time-series row (slosh-solver sim/outputs.rs,
// energies and potential_world), summed per workgroup into row_partials
// (see PARTIALS in common.wgsl), 2 words: the kinetic energy relative to
// the tank, m |u|^2 / 2, and the potential energy in the world frame,
// -m g . (R (x - O) + O + d), for the frame in the constants.

const PARTIAL_WORDS: u32 = 2u;

#entry_group(i, env.n)
    var ke = 0.0;
    var pe = 0.0;
    if (in_range) {
        let x = position_at(i);
        let u = velocity_at(i);
        let m = mass[i];
        ke = 0.5 * m * dot3(u, u);
        let rel = x - env.pivot.xyz;
        let xw = vec3<f32>(dot3(c.r0.xyz, rel), dot3(c.r1.xyz, rel), dot3(c.r2.xyz, rel)) + c.shift.xyz;
        pe = -m * dot3(c.gravity.xyz, xw);
    }
    partial_put(li, 0u, ke);
    partial_put(li, 1u, pe);
    partial_reduce(li, wg);
}
