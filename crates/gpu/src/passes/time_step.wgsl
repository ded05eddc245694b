// Time-step pass (slosh-solver passes/time_step.rs). Without FINAL: the
// largest |u|^2 and |a|^2 of each workgroup (a tree in shared memory),
// then atomicMax on their f32 bits. With FINAL: one invocation turns them
// into dt = min(C h / (c0 + U_max), 0.25 sqrt(h / |a|max), the constant bound: the
// viscous 0.125 h^2 / nu and the capillary 0.25 sqrt(rho0 h^3 / (2 pi sigma))),
// or the fixed step, capped by max_dt (time_step()).

var<workgroup> red: array<vec2<u32>, 64>;

#if !FINAL
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>,
        @builtin(local_invocation_index) li: u32) {
    let i = gid.x + gid.y * nw.x * 64u;
    var m = vec2<u32>(0u, 0u);
    if (i < env.n) {
        let u = velocity_at(i);
        let a = acceleration_at(i);
        m = vec2<u32>(max_bits(u.x * u.x + u.y * u.y + u.z * u.z),
                      max_bits(a.x * a.x + a.y * a.y + a.z * a.z));
    }
    red[li] = m;
    workgroupBarrier();
    for (var s = 32u; s > 0u; s = s >> 1u) {
        if (li < s) {
            red[li] = max(red[li], red[li + s]);
        }
        workgroupBarrier();
    }
    if (li == 0u) {
        atomicMax(&reductions[RED_U2], red[0].x);
        atomicMax(&reductions[RED_A2], red[0].y);
    }
}
#else
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x != 0u || gid.y != 0u) {
        return;
    }
    var dt: f32;
    if ((c.flags & 1u) != 0u) {
        dt = c.fixed_dt;
    } else {
        let u_max = sqrt(bitcast<f32>(atomicLoad(&reductions[RED_U2])));
        let a_max = sqrt(bitcast<f32>(atomicLoad(&reductions[RED_A2])));
        dt = c.cfl_h / (c.c0 + u_max);
        if (a_max > 0.0) {
            dt = min(dt, 0.25 * sqrt(c.h / a_max));
        }
        if (c.has_visc != 0u) {
            dt = min(dt, c.visc_dt);
        }
        if ((c.flags & 2u) != 0u) {
            dt = min(dt, c.max_dt);
        }
    }
    step_size[0] = dt;
    atomicStore(&reductions[RED_DT], bitcast<u32>(dt));
}
#endif
