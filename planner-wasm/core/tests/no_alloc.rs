//! The kernels must not allocate after `Data::new`: counted with a per-thread counting
//! allocator (this file is its own test binary, so the allocator sees only this test).

use poise_core::algorithm::*;
use poise_core::data::Data;
use poise_core::rng::SplitMix64;
use poise_core::test_models::random_humanoid;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn kernels_do_not_allocate() {
    let model = random_humanoid(1);
    let nv = model.nv();
    let mut rng = SplitMix64::new(1);
    let mut x = vec![0.0; 3 * nv];
    rng.fill(&mut x, 1.0);
    let (q, rest) = x.split_at(nv);
    let (v, a) = rest.split_at(nv);
    let contacts = vec![
        ContactForce {
            joint: 12,
            point: rng.vec3(0.1),
            force: rng.vec3(100.0)
        };
        4
    ];
    let mut data = Data::new(&model);
    let mut jac = vec![0.0; 6 * nv];
    let mut out = vec![0.0; nv];
    let (mut gq, mut gv, mut ga) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv]);
    let before = allocations();
    forward_kinematics_va(&model, &mut data, q, v, a);
    frame_jacobian(&model, &data, 3, &mut jac);
    point_jacobian(&model, &data, 7, rng.vec3(0.1), &mut jac[..3 * nv]);
    com_jacobian(&model, &mut data, q);
    centroidal_momentum_derivative(&model, &mut data, q, v, a);
    rnea(&model, &mut data, q, v, a, &contacts);
    rnea_contact_derivative(&model, &data, 12, rng.vec3(0.1), &mut jac[..3 * nv]);
    crba(&model, &mut data, q);
    rnea_derivatives(&model, &mut data, q, v, a, &contacts);
    balance_residual(&model, &mut data, q, v, a, &contacts);
    joint_torques(&model, &mut data, q, v, a, &contacts, &mut out);
    balance_derivatives(&model, &mut data, q, v, a, &contacts);
    balance_derivatives_vjp(
        &model,
        &mut data,
        q,
        v,
        a,
        &contacts,
        |_| [1.0; 6],
        [&mut gq, &mut gv, &mut ga],
    );
    balance_contact_derivative(&model, &data, &contacts[0]);
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "kernels allocated {} times",
        after - before
    );
    // The counter works: a Vec allocates.
    let probe: Vec<u8> = Vec::with_capacity(16);
    assert!(allocations() > after && probe.capacity() >= 16);
}
