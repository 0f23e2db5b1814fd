//! Rigid-body algorithms: free functions over an immutable `Model` and a preallocated `Data`,
//! one algorithm per file. All spatial quantities are in the world frame (see `crate::spatial`).
//! None allocates; all assume slices of length `model.nv()` and a `Data` made from `model`.

pub mod balance;
pub mod balance_derivatives;
pub mod centroidal;
pub mod com;
pub mod contact;
pub mod crba;
pub mod jacobian;
pub mod kinematics;
pub mod rnea;
pub mod rnea_derivatives;

pub use balance::{actuated_count, balance_residual, joint_torques};
pub use balance_derivatives::{
    balance_contact_derivative, balance_derivatives, balance_derivatives_vjp,
};
pub use centroidal::{centroidal_momentum, centroidal_momentum_derivative};
pub use com::{center_of_mass, center_of_mass_placed, com_jacobian};
pub use contact::ContactForce;
pub use crba::crba;
pub use jacobian::{frame_jacobian, point_jacobian, world_point_jacobian};
pub use kinematics::{
    forward_kinematics, forward_kinematics_v, forward_kinematics_va, frame_placement,
    point_acceleration, point_position,
};
pub use rnea::{rnea, rnea_contact_derivative};
pub use rnea_derivatives::{rnea_derivative_matrices, rnea_derivatives, rnea_derivatives_vjp};
