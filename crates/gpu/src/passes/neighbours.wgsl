// Neighbour list of the step (no CPU twin: the CPU walks the cells in each
// pass). For particle i, the fluid neighbours j != i within the support,
// in the order of the cell loop (`#fluid_neighbours` without the list):
// neighbour_list[i] is their count and the k-th of them, for
// k < env.list_cap, is at n + i * list_stride_i + k * list_stride_k (row
// by row on a CPU adapter, column by column on a GPU; see neighbours.rs).
// The largest count goes to RED_LIST; past the capacity the host redoes
// the step with a longer list.

#entry(i, env.n)
    let xi = position_at(i);
    var k = 0u;
    #fluid_neighbours(i, xi)
        if (k < env.list_cap) {
            neighbour_list[env.n + i * env.list_stride_i + k * env.list_stride_k] = j;
        }
        k += 1u;
    #end_neighbours
    neighbour_list[i] = k;
    atomicMax(&reductions[RED_LIST], k);
}
