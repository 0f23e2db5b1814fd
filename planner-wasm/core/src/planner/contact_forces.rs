//! Contact forces of one frame: the forces that best balance the required centroidal wrench
//! while every force pushes and stays inside its friction cone.
//!
//! Given the motion, the Newton-Euler balance (the paper's Eq. 6) asks the contact forces for the
//! wrench `w_req = (m (c̈ − g), L̇_G)`: linear momentum rate minus gravity, and angular momentum rate
//! about the centre of mass G. Each contact point's force is written as a non-negative
//! combination of the K edges of a pyramid inscribed in its Coulomb cone,
//! f = Σ_k β_k (n + μ (cos θ_k t₁ + sin θ_k t₂)), β ≥ 0, θ_k = 2πk/K,
//! so unilaterality and friction hold by construction (the paper constrains neither). A *grip*
//! (a hand closed around a hold or a bar) can pull as well as push: its K edges span every
//! direction (`force_edges`), so its force is free. The β solve
//! min ‖A β − w_req‖²_W + ε ‖β‖² with β ≥ 0 is a small NNLS (`optim::nnls`); with a prior
//! (`solve_contact_forces_near`: phase 3's planned forces when the final frames are resolved),
//! the load is spread like the prior's instead of by ε.

use glam::DVec3;

use crate::optim::nnls::{nnls_gram, NnlsWorkspace};

/// One active contact point of a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// Position in the world frame (m).
    pub position: DVec3,
    /// Unit surface normal in the world frame, pointing out of the surface into the character:
    /// the direction of a pure pushing force on the character.
    pub normal: DVec3,
    /// Coulomb friction coefficient (≥ 0).
    pub friction: f64,
    /// The limb grips what it touches: the force may point any way (see `force_edges`).
    pub grip: bool,
}

/// Settings of the force solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceSettings {
    /// Edges of the friction pyramid per contact point (≥ 3). Edges lie on the cone.
    pub pyramid_edges: usize,
    /// Weight of the moment rows relative to the force rows (1/m: converts N·m to N).
    pub moment_weight: f64,
    /// Tikhonov weight ε on the coefficients, relative to the squared body weight scale:
    /// spreads the load over the points instead of putting it all on a few.
    pub regularization: f64,
}

impl Default for ForceSettings {
    fn default() -> Self {
        ForceSettings {
            pyramid_edges: 4,
            moment_weight: 2.0,
            regularization: 1e-4,
        }
    }
}

/// The forces of one frame and how well they balance.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceSolution {
    /// Force the environment exerts on the character at each contact point (world, N), in the
    /// order of the points given.
    pub forces: Vec<DVec3>,
    /// Σ f − F_req (world, N): the force part of the balance residual.
    pub force_residual: DVec3,
    /// Σ (p − G) × f − M_req (world, N·m, about G): the moment part.
    pub moment_residual: DVec3,
    /// The pyramid coefficients β (N), `pyramid_edges` per point, point-major.
    pub coefficients: Vec<f64>,
}

/// Reusable buffers of the force solve.
#[derive(Clone, Debug)]
pub struct ForceWorkspace {
    edges: Vec<DVec3>,
    columns: Vec<[f64; 6]>,
    gram: Vec<f64>,
    rhs: Vec<f64>,
    beta: Vec<f64>,
    row: Vec<f64>,
    nonzero: Vec<usize>,
    nnls: NnlsWorkspace,
}

impl Default for ForceWorkspace {
    fn default() -> Self {
        ForceWorkspace {
            edges: vec![],
            columns: vec![],
            gram: vec![],
            rhs: vec![],
            beta: vec![],
            row: vec![],
            nonzero: vec![],
            nnls: NnlsWorkspace::new(64),
        }
    }
}

/// The `k` (≥ 3) edges whose non-negative combinations are the forces a contact with unit normal
/// `n` and friction `mu` can exert on the character.
///
/// A pushing contact: the friction pyramid n + μ (cos θ_e t₁ + sin θ_e t₂), θ_e = 2πe/k. Edges lie
/// on the Coulomb cone, so every combination is inside it; not normalised: a coefficient β gives a
/// normal force β.
///
/// A grip (`grip`, k ≥ 4): −n and k − 1 unit edges around n at arccos(1/3) from it (for k = 4 a
/// regular tetrahedron). They positively span space (their sum with weights 1 / (k − 1) on the
/// ring and 1/3 on −n is 0), so every force is a combination: the hand pulls as well as pushes. A
/// grip with k = 3 has the pushing edges: three vectors cannot span space positively.
pub fn force_edges(n: DVec3, mu: f64, grip: bool, k: usize) -> impl Iterator<Item = DVec3> {
    let (t1, t2) = tangents(n);
    let mu = mu.max(0.0);
    let grip = grip && k >= 4;
    let ring = if grip { k - 1 } else { k };
    let (along, across) = if grip {
        (1.0 / 3.0, (8.0f64 / 9.0).sqrt())
    } else {
        (1.0, mu)
    };
    (0..k).map(move |e| {
        if grip && e == ring {
            return -n;
        }
        let th = std::f64::consts::TAU * e as f64 / ring as f64;
        n * along + (t1 * th.cos() + t2 * th.sin()) * across
    })
}

/// Two unit tangents completing `n` to a right-handed frame.
pub fn tangents(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t1 = n.cross(helper).normalize();
    (t1, n.cross(t1))
}

/// The contact forces that best produce the wrench (`force_required` (N), `moment_required`
/// (N·m about `com`)) from `points`, all in the world frame. `weight_scale` (N, e.g. m·|g|) sets
/// the regularisation scale. With no points the forces are empty and the residual is −w_req.
pub fn solve_contact_forces(
    points: &[ContactPoint],
    com: DVec3,
    force_required: DVec3,
    moment_required: DVec3,
    weight_scale: f64,
    settings: &ForceSettings,
    ws: &mut ForceWorkspace,
) -> ForceSolution {
    solve_contact_forces_near(
        points,
        com,
        (force_required, moment_required),
        weight_scale,
        settings,
        ForceGoals::default(),
        ws,
    )
}

/// A prior for [`solve_contact_forces_near`]: forces to stay close to, one per point (world, N),
/// and the weight of ‖f − f_prior‖² against the squared wrench residual (N², the moment rows
/// scaled by `ForceSettings::moment_weight`); dimensionless.
#[derive(Clone, Copy, Debug)]
pub struct ForcePrior<'a> {
    pub forces: &'a [DVec3],
    pub weight: f64,
}

/// More least-squares rows for [`solve_contact_forces_near`]: row r asks
/// Σ_i a_{r,i} · f_i = `targets[r]`, each with `weight` (per squared unit of the rows), the
/// a_{r,i} in `coefficients[r * points + i]` (zero for a point the row does not see). Joint
/// torques over their limits are such rows: τ_j = τ0_j − Σ_i S_j(p_i) · f_i.
#[derive(Clone, Copy, Debug)]
pub struct ForceRows<'a> {
    pub coefficients: &'a [DVec3],
    pub targets: &'a [f64],
    pub weight: f64,
}

/// What [`solve_contact_forces_near`] asks of the forces besides balance.
#[derive(Clone, Copy, Debug, Default)]
pub struct ForceGoals<'a> {
    pub prior: Option<ForcePrior<'a>>,
    pub rows: Option<ForceRows<'a>>,
}

/// [`solve_contact_forces`] for `wrench_required` = (force (N), moment (N·m about `com`)), and,
/// with a `goals.prior`, min ‖A β − w_req‖²_W + w_p Σ_i ‖f_i(β) − f_prior,i‖² + ε ‖β‖², β ≥ 0: of the
/// forces that balance equally well, those nearest the prior (a small `w_p` keeps the residual
/// almost as low as without it); `goals.rows` add their weighted squares to that.
pub fn solve_contact_forces_near(
    points: &[ContactPoint],
    com: DVec3,
    wrench_required: (DVec3, DVec3),
    weight_scale: f64,
    settings: &ForceSettings,
    goals: ForceGoals,
    ws: &mut ForceWorkspace,
) -> ForceSolution {
    let (force_required, moment_required) = wrench_required;
    let ForceGoals { prior, rows } = goals;
    let k = settings.pyramid_edges.max(3);
    let nvar = points.len() * k;
    ws.edges.clear();
    ws.columns.clear();
    let wm = settings.moment_weight;
    for p in points {
        let r = p.position - com;
        for g in force_edges(p.normal.normalize_or_zero(), p.friction, p.grip, k) {
            let m = r.cross(g) * wm;
            ws.edges.push(g);
            ws.columns.push([g.x, g.y, g.z, m.x, m.y, m.z]);
        }
    }
    let target = [
        force_required.x,
        force_required.y,
        force_required.z,
        moment_required.x * wm,
        moment_required.y * wm,
        moment_required.z * wm,
    ];
    ws.gram.clear();
    ws.gram.resize(nvar * nvar, 0.0);
    ws.rhs.clear();
    ws.rhs.resize(nvar, 0.0);
    ws.beta.clear();
    ws.beta.resize(nvar, 0.0);
    // With a prior, that spreads the load instead; ε then only keeps the Gram matrix positive
    // definite (a pyramid's edges are one more than a force's three components).
    let spread = if prior.is_some() { 1e-6 } else { 1.0 };
    let eps = settings.regularization.max(1e-12) * spread * (1.0 + weight_scale.abs() * 1e-3);
    for i in 0..nvar {
        let ci = &ws.columns[i];
        ws.rhs[i] = (0..6).map(|r| ci[r] * target[r]).sum();
        for j in 0..=i {
            let cj = &ws.columns[j];
            let v: f64 = (0..6).map(|r| ci[r] * cj[r]).sum();
            ws.gram[i * nvar + j] = v;
            ws.gram[j * nvar + i] = v;
        }
        ws.gram[i * nvar + i] += eps;
    }
    if let Some(pr) = prior {
        assert_eq!(pr.forces.len(), points.len(), "one prior force per point");
        // w_p Σ_i ‖E_i β_i − f_i‖²: adds w_p E_iᵀE_i to point i's diagonal block, w_p E_iᵀ f_i to
        // its rows of the right-hand side.
        for (pi, f) in pr.forces.iter().enumerate() {
            for a in 0..k {
                let (ia, ea) = (pi * k + a, ws.edges[pi * k + a]);
                ws.rhs[ia] += pr.weight * ea.dot(*f);
                for b in 0..k {
                    let ib = pi * k + b;
                    ws.gram[ia * nvar + ib] += pr.weight * ea.dot(ws.edges[ib]);
                }
            }
        }
    }
    if let Some(r) = rows.filter(|_| !points.is_empty()) {
        let np = points.len();
        assert_eq!(
            r.coefficients.len(),
            r.targets.len() * np,
            "a coefficient per row and point"
        );
        let row = &mut ws.row;
        let wr = r.weight;
        for (a, &target) in r.coefficients.chunks(np).zip(r.targets) {
            // The row over β, and where it is not zero.
            row.clear();
            row.extend((0..nvar).map(|b| a[b / k].dot(ws.edges[b])));
            ws.nonzero.clear();
            ws.nonzero.extend((0..nvar).filter(|&b| row[b] != 0.0));
            for &i in &ws.nonzero {
                ws.rhs[i] += wr * row[i] * target;
                for &j in &ws.nonzero {
                    ws.gram[i * nvar + j] += wr * row[i] * row[j];
                }
            }
        }
    }
    if nvar > 0 && nnls_gram(&ws.gram, &ws.rhs, &mut ws.beta, &mut ws.nnls).is_none() {
        // Cannot happen for ε > 0 (G is positive definite); keep the feasible iterate found.
        ws.beta.iter_mut().for_each(|b| *b = b.max(0.0));
    }
    let mut sol = ForceSolution {
        forces: Vec::with_capacity(points.len()),
        ..Default::default()
    };
    let (mut fsum, mut msum) = (DVec3::ZERO, DVec3::ZERO);
    for (pi, p) in points.iter().enumerate() {
        let f: DVec3 = (0..k)
            .map(|e| ws.edges[pi * k + e] * ws.beta[pi * k + e])
            .sum();
        fsum += f;
        msum += (p.position - com).cross(f);
        sol.forces.push(f);
    }
    sol.coefficients = ws.beta.clone();
    sol.force_residual = fsum - force_required;
    sol.moment_residual = msum - moment_required;
    sol
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feet(z: f64) -> Vec<ContactPoint> {
        // Two 0.16 × 0.26 m soles, 0.2 m apart, on flat ground.
        let mut v = vec![];
        for y in [-0.1, 0.1] {
            for (dx, dy) in [(-0.08, -0.05), (0.18, -0.05), (0.18, 0.05), (-0.08, 0.05)] {
                v.push(ContactPoint {
                    position: DVec3::new(dx, y + dy, z),
                    normal: DVec3::Z,
                    friction: 0.7,
                    grip: false,
                });
            }
        }
        v
    }

    #[test]
    fn standing_forces_carry_the_weight_exactly() {
        let (m, g) = (75.0, 9.81);
        let com = DVec3::new(0.05, 0.0, 0.95);
        let sol = solve_contact_forces(
            &feet(0.0),
            com,
            DVec3::new(0.0, 0.0, m * g),
            DVec3::ZERO,
            m * g,
            &ForceSettings::default(),
            &mut ForceWorkspace::default(),
        );
        assert!(
            sol.force_residual.length() < 1e-3 * m * g,
            "{:?}",
            sol.force_residual
        );
        assert!(
            sol.moment_residual.length() < 1e-2,
            "{:?}",
            sol.moment_residual
        );
        let total: f64 = sol.forces.iter().map(|f| f.z).sum();
        assert!((total - m * g).abs() < 1.0);
        for f in &sol.forces {
            assert!(f.z >= 0.0, "pushes");
            assert!(f.truncate().length() <= 0.7 * f.z + 1e-9, "inside the cone");
        }
    }

    #[test]
    fn a_prior_chooses_among_forces_that_balance_equally_well() {
        // Standing: the forces without a prior, then the same with a squeeze added between two
        // points of the second sole (10 N along the line joining them, towards each other: no
        // net force, no moment). With that as the prior the solve keeps the squeeze and still
        // balances; with the unbalanced prior "no force at all" it still balances.
        let (m, g) = (75.0, 9.81);
        let com = DVec3::new(0.05, 0.0, 0.95);
        let w = (DVec3::new(0.0, 0.0, m * g), DVec3::ZERO);
        let mut ws = ForceWorkspace::default();
        let pts = feet(0.0);
        let s = ForceSettings::default();
        let plain =
            solve_contact_forces_near(&pts, com, w, m * g, &s, ForceGoals::default(), &mut ws);
        let mut squeezed = plain.forces.clone();
        // Points 4 and 5, of the second sole: (−0.08, 0.05) and (0.18, 0.05).
        squeezed[4] += DVec3::X * 10.0;
        squeezed[5] -= DVec3::X * 10.0;
        for (prior, kept) in [
            (squeezed.clone(), true),
            (vec![DVec3::ZERO; pts.len()], false),
        ] {
            let p = ForcePrior {
                forces: &prior,
                weight: 1e-3,
            };
            let sol = solve_contact_forces_near(
                &pts,
                com,
                w,
                m * g,
                &s,
                ForceGoals {
                    prior: Some(p),
                    rows: None,
                },
                &mut ws,
            );
            assert!(
                sol.force_residual.length() < 1e-3 * m * g,
                "{:?}",
                sol.force_residual
            );
            assert!(
                sol.moment_residual.length() < 0.05,
                "{:?}",
                sol.moment_residual
            );
            let off = |a: &[DVec3], b: &[DVec3]| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| x.distance(*y))
                    .fold(0.0, f64::max)
            };
            if kept {
                assert!(
                    off(&sol.forces, &squeezed) < 0.05,
                    "{}",
                    off(&sol.forces, &squeezed)
                );
                assert!(off(&plain.forces, &squeezed) > 9.0);
            }
        }
    }

    #[test]
    fn a_com_outside_the_support_cannot_be_balanced_statically() {
        // The centre of mass 0.5 m in front of the toes: no pushing force can hold it.
        let (m, g) = (75.0, 9.81);
        let com = DVec3::new(0.7, 0.0, 0.95);
        let sol = solve_contact_forces(
            &feet(0.0),
            com,
            DVec3::new(0.0, 0.0, m * g),
            DVec3::ZERO,
            m * g,
            &ForceSettings::default(),
            &mut ForceWorkspace::default(),
        );
        let residual = sol.force_residual.length() + sol.moment_residual.length();
        assert!(residual > 0.05 * m * g, "{sol:?}");
        assert!(sol.forces.iter().all(|f| f.z >= 0.0));
    }

    /// Four points on a slope of `angle` rad around the centre of mass's vertical.
    fn slope(angle: f64, friction: f64) -> Vec<ContactPoint> {
        let n = DVec3::new(-angle.sin(), 0.0, angle.cos());
        let (t1, t2) = (DVec3::new(angle.cos(), 0.0, angle.sin()), DVec3::Y);
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(a, b)| ContactPoint {
                position: (t1 * a + t2 * b) * 0.1,
                normal: n,
                friction,
                grip: false,
            })
            .collect()
    }

    #[test]
    fn friction_holds_on_a_slope_only_when_mu_exceeds_its_tangent() {
        // A body on a 30° slope stays put iff μ ≥ tan 30° ≈ 0.577. Eight pyramid edges keep
        // μ cos(π/8) of the cone in every direction.
        let (m, g) = (10.0, 9.81);
        let settings = ForceSettings {
            pyramid_edges: 8,
            ..Default::default()
        };
        let com = DVec3::new(0.0, 0.0, 0.3);
        let hold = |mu: f64| {
            solve_contact_forces(
                &slope(30f64.to_radians(), mu),
                com,
                DVec3::new(0.0, 0.0, m * g),
                DVec3::ZERO,
                m * g,
                &settings,
                &mut ForceWorkspace::default(),
            )
        };
        let grip = hold(0.8);
        assert!(grip.force_residual.length() < 1e-2 * m * g, "{grip:?}");
        for f in &grip.forces {
            let n = DVec3::new(-0.5, 0.0, 3f64.sqrt() / 2.0);
            let fn_ = f.dot(n);
            assert!(fn_ >= 0.0 && (*f - n * fn_).length() <= 0.8 * fn_ + 1e-9);
        }
        let slip = hold(0.4);
        assert!(slip.force_residual.length() > 0.05 * m * g, "{slip:?}");
    }

    #[test]
    fn grip_edges_span_every_direction_and_push_edges_only_the_cone() {
        let n = DVec3::new(0.3, -0.2, 0.9).normalize();
        for k in [4, 5, 8] {
            let e: Vec<DVec3> = force_edges(n, 0.5, true, k).collect();
            assert_eq!(e.len(), k);
            // 1/(k−1) of each ring edge and 1/3 of −n cancel: the origin is inside their hull.
            let sum: DVec3 = e[..k - 1].iter().sum::<DVec3>() / (k - 1) as f64 + e[k - 1] / 3.0;
            assert!(sum.length() < 1e-12, "k {k}: {sum:?}");
            assert!(e.iter().all(|v| (v.length() - 1.0).abs() < 1e-12));
        }
        assert!(force_edges(n, 0.5, false, 4).all(|v| v.dot(n) > 0.0));
        // Three edges cannot span space: a grip of three keeps the pyramid.
        let three: Vec<DVec3> = force_edges(n, 0.5, true, 3).collect();
        assert_eq!(three, force_edges(n, 0.5, false, 3).collect::<Vec<_>>());
    }

    #[test]
    fn hanging_from_a_bar_needs_hands_that_grip() {
        // Two hands on top of a bar 1 m above the centre of mass, palms facing the bar's front
        // (normal −x, out of the bar towards the body): pushing hands cannot hold the weight,
        // gripping ones carry it exactly, pulling against their normals.
        let (m, g) = (75.0, 9.81);
        let hands = |grip: bool| -> Vec<ContactPoint> {
            let mut v = vec![];
            for y in [-0.25, 0.25] {
                for (dy, dz) in [(-0.04, -0.03), (0.04, -0.03), (0.04, 0.03), (-0.04, 0.03)] {
                    v.push(ContactPoint {
                        position: DVec3::new(0.0, y + dy, 1.0 + dz),
                        normal: -DVec3::X,
                        friction: 0.8,
                        grip,
                    });
                }
            }
            v
        };
        let hang = |grip: bool| {
            solve_contact_forces(
                &hands(grip),
                DVec3::new(-0.05, 0.0, 0.0),
                DVec3::new(0.0, 0.0, m * g),
                DVec3::ZERO,
                m * g,
                &ForceSettings::default(),
                &mut ForceWorkspace::default(),
            )
        };
        let push = hang(false);
        assert!(push.force_residual.length() > 0.2 * m * g, "{push:?}");
        let grip = hang(true);
        // Within what the solve's regularisation leaves (the 37 N·m of the body hanging 5 cm
        // behind the bar is a couple of x-forces 6 cm apart).
        assert!(grip.force_residual.length() < 5e-3 * m * g, "{grip:?}");
        assert!(grip.moment_residual.length() < 1.0, "{grip:?}");
        let up: f64 = grip.forces.iter().map(|f| f.z).sum();
        assert!((up - m * g).abs() < 5e-3 * m * g, "the hands carry {up} N");
        assert!(
            grip.forces.iter().any(|f| f.dot(-DVec3::X) < -50.0),
            "some points pull"
        );
    }
}
