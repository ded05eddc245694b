// Shifting pass (slosh-solver passes/shifting.rs, Sun et al. 2019):
// du_i = -U_ref 2h [ sum_j (1 + R (W_ij / W(dr))^4) F_ij r_ij V_j
//                    + sum_b W^_ib n_b s_b ],
// zero on the free surface and without its normal part next to it
// (SURFACE), capped at U_ref / 2.

const SHIFT_R: f32 = 0.2;

// a . b summed left to right, as the CPU's dot.
// (W(r), F(r)) together for r < 2h, in the CPU's operation order
// (kernel.rs, Kernel::w_f; not kernel_w and kernel_f, which round
// differently).
fn shifting_w_f(r: f32) -> vec2<f32> {
    let q = r * env.inv_h;
    let t = max(1.0 - 0.5 * q, 0.0);
    let t3 = t * t * t;
    return vec2<f32>(env.w_scale * t3 * t * (1.0 + 2.0 * q), env.f_scale * t3);
}

#entry(i, env.n)
    let xi = position_at(i);
    var sum = shift_wall_at(i);
#if SURFACE
    var near_surface = false;
#endif
    #fluid_neighbours(i, xi)
        let wf = shifting_w_f(sqrt(r2));
        let q = wf.x * c.inv_w_dr;
        let q2 = q * q;
        let fv = wf.y * mass[j] / (env.rho0 + density[j]);
        sum += ((1.0 + SHIFT_R * q2 * q2) * fv) * r;
#if SURFACE
        if (free_surface[j] != 0u) {
            near_surface = true;
        }
#endif
    #end_neighbours
    var du = (-c.scale) * sum;
#if SURFACE
    if (free_surface[i] != 0u) {
        shifting_set(i, vec3<f32>(0.0));
        return;
    }
    if (near_surface) {
        let n = normal_at(i);
        let dn = dot3(du, n);
        du = du - dn * n;
    }
#endif
    let m2 = dot3(du, du);
    if (m2 > c.cap * c.cap) {
        du = (c.cap / sqrt(m2)) * du;
    }
    shifting_set(i, du);
}
