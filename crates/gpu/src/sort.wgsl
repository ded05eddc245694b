// Grid sort (slosh-solver neighbours.rs, CellSort::sort, and the GridSort
// pass's reorder); the stages are described in sort.rs. One define per
// stage: KEYS, UP, DOWN, PLACE, RANK, GATHER.

#if KEYS
fn nan_bits(b: u32) -> bool {
    return (b & 0x7f800000u) == 0x7f800000u && (b & 0x007fffffu) != 0u;
}

// Grid::cell_of on one axis: floor((x - o) / cell) clamped to the grid,
// NaN to 0.
fn axis_cell(x: f32, o: f32, n: u32) -> u32 {
    if (nan_bits(bitcast<u32>(x))) {
        return 0u;
    }
    var f = floor((x - o) * env.origin.w);
    if (f < 0.0) {
        f = 0.0;
    }
    return u32(min(f, f32(n - 1u)));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = gid.x + gid.y * nw.x * 64u;
    if (i >= env.n) {
        return;
    }
    let x = position_at(i);
    let cx = axis_cell(x.x, env.origin.x, env.dims.x);
    let cy = axis_cell(x.y, env.origin.y, env.dims.y);
    let cz = axis_cell(x.z, env.origin.z, env.dims.z);
    let key = cx + env.dims.x * (cy + env.dims.y * cz);
    sort_key[i] = key;
    sort_slot[i] = atomicAdd(&sort_scan[key], 1u);
}
#endif

#if UP
var<workgroup> part: array<u32, 64>;

// Exclusive scan of the level's block b (512 items) in place; the block's
// total to sort_scan[soff + b].
@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>,
        @builtin(local_invocation_index) li: u32) {
    let b = wid.x + wid.y * nw.x;
    let first = b * 512u + li * 8u;
    var v: array<u32, 8>;
    var sum = 0u;
    for (var q = 0u; q < 8u; q++) {
        let j = first + q;
        var x = 0u;
        if (j < c.len) {
            x = sort_scan[c.off + j];
        }
        v[q] = sum;
        sum += x;
    }
    part[li] = sum;
    workgroupBarrier();
    for (var s = 1u; s < 64u; s = s << 1u) {
        var t = 0u;
        if (li >= s) {
            t = part[li - s];
        }
        workgroupBarrier();
        part[li] += t;
        workgroupBarrier();
    }
    let before = part[li] - sum;
    for (var q = 0u; q < 8u; q++) {
        let j = first + q;
        if (j < c.len) {
            sort_scan[c.off + j] = before + v[q];
        }
    }
    if (li == 63u && b * 512u < c.len) {
        sort_scan[c.soff + b] = part[63];
    }
}
#endif

#if DOWN
// Add the scanned totals of the level above (none at the top); level 0
// lands in cell_start.
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let j = gid.x + gid.y * nw.x * 64u;
    if (j >= c.len) {
        return;
    }
    var add = 0u;
    if (c.top == 0u) {
        add = sort_scan[c.soff + j / 512u];
    }
    let v = sort_scan[c.off + j] + add;
    if (c.to_cells != 0u) {
        cell_start[j] = v;
    } else {
        sort_scan[c.off + j] = v;
    }
}
#endif

#if PLACE
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = gid.x + gid.y * nw.x * 64u;
    if (i >= env.n) {
        return;
    }
    sort_tmp[cell_start[sort_key[i]] + sort_slot[i]] = i;
}
#endif

#if RANK
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = gid.x + gid.y * nw.x * 64u;
    if (i >= env.n) {
        return;
    }
    let key = sort_key[i];
    let s = cell_start[key];
    let e = cell_start[key + 1u];
    var r = 0u;
    for (var l = s; l < e; l++) {
        if (sort_tmp[l] < i) {
            r++;
        }
    }
    sort_perm[s + r] = i;
    cell[s + r] = key;
}
#endif

#if GATHER
// dst[k] = src[perm[k]], comps words per item.
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let t = gid.x + gid.y * nw.x * 64u;
    if (t >= c.items) {
        return;
    }
    let k = t / c.comps;
    let w = t - k * c.comps;
    gather_dst[t] = gather_src[sort_perm[k] * c.comps + w];
}
#endif
