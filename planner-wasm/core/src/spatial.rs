//! Minimal spatial (6D) algebra on glam f64 types, Featherstone's conventions.
//!
//! All spatial vectors of the dynamics kernels are expressed in the world frame *at the world
//! origin*:
//! - a [`Motion`] `(angular, linear)` is a twist: `angular` is the angular velocity ω (rad/s) and
//!   `linear` is the velocity (m/s) of the body point currently at the world origin, so the
//!   velocity of a point `p` of the body is `linear + angular × p`;
//! - a [`Force`] `(angular, linear)` is a wrench: `linear` is the force (N) and `angular` the
//!   moment about the world origin (N·m), so a force `f` acting at `p` is `(p × f, f)`;
//! - a [`SpatialInertia`] maps a twist to the momentum `(angular momentum about the origin,
//!   linear momentum)`.
//!
//! Accelerations are "spatial accelerations" (time derivatives of the world-origin twist), as in
//! Featherstone's and Pinocchio's world-frame algorithms.

use glam::{DAffine3, DMat3, DVec3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A spatial motion vector (twist, spatial acceleration, or joint motion subspace column) at the
/// world origin. Units: rad/s and m/s for velocities (rad/s², m/s² for accelerations).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part ω, world axes.
    pub angular: DVec3,
    /// Linear part: velocity of the body point at the world origin, world axes.
    pub linear: DVec3,
}

/// A spatial force vector (wrench or momentum) at the world origin. Units: N·m and N for
/// wrenches (kg·m²/s and kg·m/s for momenta).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about the world origin, world axes.
    pub angular: DVec3,
    /// Force (or linear momentum), world axes.
    pub linear: DVec3,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        angular: DVec3::ZERO,
        linear: DVec3::ZERO,
    };

    /// Builds a motion from its angular and linear parts.
    #[inline]
    pub fn new(angular: DVec3, linear: DVec3) -> Self {
        Motion { angular, linear }
    }

    /// Motion cross product `self × m` (the derivative of `m` when it is carried by a body
    /// moving with twist `self`).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(m.angular),
            linear: self.angular.cross(m.linear) + self.linear.cross(m.angular),
        }
    }

    /// Dual cross product `self ×* f` (the derivative of a force `f` carried by a body moving
    /// with twist `self`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            angular: self.angular.cross(f.angular) + self.linear.cross(f.linear),
            linear: self.angular.cross(f.linear),
        }
    }

    /// Power pairing `self · f = ω·n + v·f` (W for a twist and a wrench).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(f.angular) + self.linear.dot(f.linear)
    }

    /// Velocity (m/s) of the point `p` (world coordinates, m) moving with this twist.
    #[inline]
    pub fn point_velocity(&self, p: DVec3) -> DVec3 {
        self.linear + self.angular.cross(p)
    }

    /// This motion, given in the frame `pose` maps from, expressed in the frame it maps into
    /// (both at their own origins): `ω' = R ω`, `v' = R v + t × R ω`.
    #[inline]
    pub fn transformed(&self, pose: &DAffine3) -> Motion {
        let angular = pose.matrix3 * self.angular;
        Motion {
            angular,
            linear: pose.matrix3 * self.linear + pose.translation.cross(angular),
        }
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        angular: DVec3::ZERO,
        linear: DVec3::ZERO,
    };

    /// Builds a force from its angular (moment) and linear parts.
    #[inline]
    pub fn new(angular: DVec3, linear: DVec3) -> Self {
        Force { angular, linear }
    }

    /// The wrench at the world origin of a pure force `f` (N) applied at point `p` (m, world).
    #[inline]
    pub fn at_point(p: DVec3, f: DVec3) -> Force {
        Force {
            angular: p.cross(f),
            linear: f,
        }
    }

    /// The moment of this wrench about point `p` (world, m) instead of the origin.
    #[inline]
    pub fn moment_about(&self, p: DVec3) -> DVec3 {
        self.angular - p.cross(self.linear)
    }

    /// This force, given in the frame `pose` maps from, expressed in the frame it maps into:
    /// `f' = R f`, `n' = R n + t × f'`.
    #[inline]
    pub fn transformed(&self, pose: &DAffine3) -> Force {
        let linear = pose.matrix3 * self.linear;
        Force {
            angular: pose.matrix3 * self.angular + pose.translation.cross(linear),
            linear,
        }
    }
}

macro_rules! impl_vec_ops {
    ($t:ident) => {
        impl Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t {
                    angular: self.angular + o.angular,
                    linear: self.linear + o.linear,
                }
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t {
                    angular: self.angular - o.angular,
                    linear: self.linear - o.linear,
                }
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t {
                    angular: -self.angular,
                    linear: -self.linear,
                }
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t {
                    angular: self.angular * s,
                    linear: self.linear * s,
                }
            }
        }
        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.angular += o.angular;
                self.linear += o.linear;
            }
        }
        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.angular -= o.angular;
                self.linear -= o.linear;
            }
        }
    };
}
impl_vec_ops!(Motion);
impl_vec_ops!(Force);

/// Spatial inertia of a rigid body (or a sum of bodies) in world coordinates about the world
/// origin, stored by its ten parameters. As a 6×6 matrix acting on `(ω, v)`:
/// `[[rotational, [first_moment]×], [−[first_moment]×, mass·1]]`.
///
/// The same parametrisation also holds time or configuration derivatives of an inertia (whose
/// mass part is then zero), see [`SpatialInertia::rate`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpatialInertia {
    /// Mass m (kg).
    pub mass: f64,
    /// First moment of mass m·c (kg·m), c the centre of mass in world coordinates.
    pub first_moment: DVec3,
    /// Rotational inertia about the world origin, world axes (kg·m²): I_c + m(|c|²1 − c cᵀ).
    pub rotational: DMat3,
}

impl SpatialInertia {
    /// The zero inertia.
    pub const ZERO: SpatialInertia = SpatialInertia {
        mass: 0.0,
        first_moment: DVec3::ZERO,
        rotational: DMat3::ZERO,
    };

    /// World spatial inertia of `body` (mass properties in a joint frame) when that joint frame
    /// sits at `pose` in the world.
    #[inline]
    pub fn from_body(body: &crate::model::Inertia, pose: &DAffine3) -> Self {
        let c = pose.transform_point3(body.com);
        let r = pose.matrix3;
        let rotational =
            r * body.inertia * r.transpose() + crate::model::parallel_axis(body.mass, c);
        SpatialInertia {
            mass: body.mass,
            first_moment: c * body.mass,
            rotational,
        }
    }

    /// Momentum `I m` of a body moving with twist `m`: (angular momentum about the origin,
    /// linear momentum).
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            angular: self.rotational * m.angular + self.first_moment.cross(m.linear),
            linear: m.linear * self.mass + m.angular.cross(self.first_moment),
        }
    }

    /// The rate of change `m ×* I − I m×` of this inertia when the body moves with twist `m`
    /// (also its derivative with respect to a joint whose motion subspace is `m`). The result has
    /// zero mass.
    #[inline]
    pub fn rate(&self, m: &Motion) -> SpatialInertia {
        let w = m.angular;
        let v = m.linear;
        let h = self.first_moment;
        let wx = skew(w);
        let hv = h.dot(v);
        let sym = DMat3::from_diagonal(DVec3::splat(2.0 * hv)) - outer(v, h) - outer(h, v);
        SpatialInertia {
            mass: 0.0,
            first_moment: v * self.mass + w.cross(h),
            rotational: wx * self.rotational - self.rotational * wx + sym,
        }
    }

    /// Centre of mass (m, world); the origin when the mass is zero.
    #[inline]
    pub fn com(&self) -> DVec3 {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            DVec3::ZERO
        }
    }
}

impl Add for SpatialInertia {
    type Output = SpatialInertia;
    #[inline]
    fn add(self, o: SpatialInertia) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl AddAssign for SpatialInertia {
    #[inline]
    fn add_assign(&mut self, o: SpatialInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// The cross-product matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew(a: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, a.z, -a.y),
        DVec3::new(-a.z, 0.0, a.x),
        DVec3::new(a.y, -a.x, 0.0),
    )
}

/// The outer product `a bᵀ`.
#[inline]
pub fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Inertia;
    use crate::rng::SplitMix64;

    fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).abs().max_element() <= tol * (1.0 + b.abs().max_element())
    }

    #[test]
    fn inertia_rate_is_dual_cross_minus_cross() {
        let mut rng = SplitMix64::new(3);
        for _ in 0..20 {
            let body = Inertia {
                mass: rng.range(0.1, 5.0),
                com: rng.vec3(0.5),
                inertia: rng.inertia_matrix(0.01, 0.3),
            };
            let pose = rng.pose(1.0);
            let inertia = SpatialInertia::from_body(&body, &pose);
            let s = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
            let m = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
            let rate = inertia.rate(&s).mul_motion(&m);
            let expect = s.cross_force(&inertia.mul_motion(&m)) - inertia.mul_motion(&s.cross(&m));
            assert!(close(rate.angular, expect.angular, 1e-12));
            assert!(close(rate.linear, expect.linear, 1e-12));
        }
    }

    #[test]
    fn momentum_matches_point_mass_sum() {
        // A body made of a point mass: I v must equal (c × m ċ, m ċ).
        let body = Inertia {
            mass: 2.0,
            com: DVec3::new(0.3, -0.1, 0.2),
            inertia: DMat3::ZERO,
        };
        let pose = DAffine3::from_translation(DVec3::new(1.0, 2.0, 3.0));
        let inertia = SpatialInertia::from_body(&body, &pose);
        let m = Motion::new(DVec3::new(0.1, 0.7, -0.3), DVec3::new(1.0, -2.0, 0.5));
        let c = inertia.com();
        let cdot = m.point_velocity(c);
        let h = inertia.mul_motion(&m);
        assert!(close(h.linear, cdot * 2.0, 1e-14));
        assert!(close(h.angular, c.cross(cdot * 2.0), 1e-14));
    }

    #[test]
    fn transforms_preserve_power() {
        let mut rng = SplitMix64::new(5);
        let pose = rng.pose(2.0);
        let m = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
        let f = Force::new(rng.vec3(1.0), rng.vec3(1.0));
        let p0 = m.dot(&f);
        let p1 = m.transformed(&pose).dot(&f.transformed(&pose));
        assert!((p0 - p1).abs() < 1e-12);
        // The cross products obey (a × b)·f = −b·(a ×* f).
        let b = Motion::new(rng.vec3(1.0), rng.vec3(1.0));
        assert!((m.cross(&b).dot(&f) + b.dot(&m.cross_force(&f))).abs() < 1e-12);
        assert!(close(
            skew(m.angular) * b.angular,
            m.angular.cross(b.angular),
            1e-15
        ));
    }
}
