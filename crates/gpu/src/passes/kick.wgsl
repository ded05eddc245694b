// Kick pass (slosh-solver passes/kick.rs): u += dt a; with BOUNCE the wall
// bounce: a particle over an element (laterally within BOUNCE_LATERAL
// sides of its centroid, in front of its plane or less than dr behind it)
// whose step dt (u + du) would cross that plane has its normal velocity
// reflected and (SHIFTING) the normal part of its shifting velocity
// removed; the velocity change over dt is added to a. Each particle it
// turns counts in RED_FIRED and is listed in bounce_list.

const BOUNCE_LATERAL: f32 = 0.75;
const BOUNCE_WORDS: u32 = 11u;

#entry(i, env.n)
    let dt = step_size[0];
    var u = velocity_at(i);
    var a = acceleration_at(i);
    let kicked = vec3<f32>(u.x + dt * a.x, u.y + dt * a.y, u.z + dt * a.z);
    u = kicked;
#if BOUNCE
    let x = position_at(i);
    var s = vec3<f32>(0.0);
#if SHIFTING
    s = shifting_at(i);
#endif
    // The grid's cell, 2h, squared.
    let reach = 2.0 * env.h;
    let reach2 = reach * reach;
    var fired = false;
    for (var k = 0u; k < 9u; k++) {
        let range = element_range(cell[i], k);
        for (var e = range.x; e < range.y; e++) {
            let r = element_centroid(e) - x;
            let r2 = dot3(r, r);
            if (r2 >= reach2) {
                continue;
            }
            let n = element_normal(e);
            let d = dot3(r, n);
            let side2 = BOUNCE_LATERAL * BOUNCE_LATERAL * element_area(e);
            if (d < -env.dr || r2 - d * d >= side2) {
                continue;
            }
            let un = dot3(u, n);
            let sn = dot3(s, n);
            if (un + sn <= 0.0 || d - dt * (un + sn) >= 0.0) {
                continue;
            }
            if (un > 0.0) {
                u = u - (2.0 * un) * n;
            }
            if (sn > 0.0) {
                s = s - sn * n;
            }
            fired = true;
        }
    }
    if (fired) {
        let du = u - kicked;
        a = a + du / dt;
        let slot = atomicAdd(&reductions[RED_FIRED], 1u);
        if (slot < arrayLength(&bounce_list) / BOUNCE_WORDS) {
            let o = slot * BOUNCE_WORDS;
            var w = array<f32, 10>(x.x, x.y, x.z, mass[i], u.x, u.y, u.z,
                                   kicked.x, kicked.y, kicked.z);
            bounce_list[o] = i;
            for (var q = 0u; q < 10u; q++) {
                bounce_list[o + 1u + q] = bitcast<u32>(w[q]);
            }
        }
    }
#if SHIFTING
    shifting_set(i, s);
#endif
#endif
    velocity_set(i, u);
    acceleration_set(i, a);
}
