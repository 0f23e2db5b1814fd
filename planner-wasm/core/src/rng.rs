//! A tiny seeded pseudo-random generator (SplitMix64) for tests, test models and benchmarks.
//! Deterministic on every platform; not for cryptography.

use glam::{DAffine3, DMat3, DQuat, DVec3};

/// SplitMix64 (Steele, Lea and Flood 2014): 64 bits of state, full period 2⁶⁴.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed` (any value, including 0).
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    /// A standard normal sample (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A vector with each component uniform in [−scale, scale).
    pub fn vec3(&mut self, scale: f64) -> DVec3 {
        DVec3::new(
            self.range(-scale, scale),
            self.range(-scale, scale),
            self.range(-scale, scale),
        )
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vec3(&mut self) -> DVec3 {
        loop {
            let v = self.vec3(1.0);
            let n = v.length_squared();
            if n > 1e-4 && n <= 1.0 {
                return v / n.sqrt();
            }
        }
    }

    /// A uniformly distributed rotation.
    pub fn rotation(&mut self) -> DQuat {
        loop {
            let q = DQuat::from_xyzw(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let n = q.length_squared();
            if n > 1e-4 && n <= 1.0 {
                return q.normalize();
            }
        }
    }

    /// A random rigid pose: uniform rotation, translation components in [−scale, scale).
    pub fn pose(&mut self, scale: f64) -> DAffine3 {
        let r = self.rotation();
        DAffine3::from_rotation_translation(r, self.vec3(scale))
    }

    /// A physically valid rotational inertia about the centre of mass (kg·m²) of a solid box of
    /// mass `mass` (kg) with random side lengths in (0.1, 1]·`size` (m), randomly rotated.
    pub fn inertia_matrix(&mut self, mass: f64, size: f64) -> DMat3 {
        let d = DVec3::new(
            self.range(0.1, 1.0),
            self.range(0.1, 1.0),
            self.range(0.1, 1.0),
        ) * size;
        let sq = d * d;
        let diag = DVec3::new(sq.y + sq.z, sq.x + sq.z, sq.x + sq.y) * (mass / 12.0);
        let r = DMat3::from_quat(self.rotation());
        r * DMat3::from_diagonal(diag) * r.transpose()
    }

    /// Fills `out` with values uniform in [−scale, scale).
    pub fn fill(&mut self, out: &mut [f64], scale: f64) {
        for x in out.iter_mut() {
            *x = self.range(-scale, scale);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_in_range() {
        let mut a = SplitMix64::new(42);
        let mut b = SplitMix64::new(42);
        let mut c = SplitMix64::new(43);
        let mut differs = false;
        for _ in 0..1000 {
            let x = a.uniform();
            assert_eq!(x, b.uniform());
            assert!((0.0..1.0).contains(&x));
            differs |= x != c.uniform();
        }
        assert!(differs);
        assert!((a.unit_vec3().length() - 1.0).abs() < 1e-12);
    }
}
