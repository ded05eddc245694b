//! Parity of the renormalisation pass with the CPU backend (see
//! `common/mod.rs` for the norm and the skip rule).

mod common;
use common::*;
use slosh_solver::plan::{Buffer, PassKind};

#[test]
fn renormalisation_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    assert!(sim.plan().has_buffer(Buffer::Lambda));
    let pass = slosh_gpu::passes::renorm::pass(sim.params());
    check_pass(&gpu, &mut sim, PassKind::Renormalisation, pass);
}
