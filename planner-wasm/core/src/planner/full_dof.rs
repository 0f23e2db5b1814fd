//! Phase 3: full-DOF optimisation of joint values and contact forces (the paper's Sec. 4.3,
//! Eq. 3-7), with the constraints the paper leaves out.
//!
//! Variables: every keyframe's q_i and q̇_i (nv each; the first and last q̇ stay at their phase-2
//! values, 0, so the motion starts and ends at rest, unless `free_end_velocities`), and for
//! every contact point held over a keyframe interval the coefficients β ≥ 0 of its
//! friction-pyramid edges at both ends of the interval. Forces are linear in β between
//! keyframes, so every force of every sample is a non-negative combination of cone edges: it
//! pushes and stays in its friction cone, exactly (the paper constrains neither); a gripping
//! hand's edges span every direction instead (`force_edges`). Forces of points not in contact
//! do not exist, so they are zero; at a key pose where a contact is made or broken the two
//! sides have separate values, so forces may jump there as they do in reality. Where a contact
//! persists the values are shared and forces are continuous.
//!
//! Cost, the mean over samples t (the output frames and keyframes) of
//! - balance `w_bal (‖r_f‖² + ‖r_m / ℓ‖²) / (m g)²`, r the Newton-Euler residual of Eq. 6;
//! - torque `w_tau Σ_j (τ_j / τ̄_j)²` over actuated joints (Eq. 7, normalised by each joint's
//!   torque limit τ̄_j) plus `w_lim Σ_j max(0, |τ_j| − τ̄_j)² / τ̄_j²` (torque limits);
//! - joint ranges `w_pos Σ_j (excess of q_j over [lower_j, upper_j])²` (the box constraints hold
//!   only the keyframes; this term holds the samples between them);
//! - contact slip `w_slip Σ_p ‖x_p(q) − x̂_p‖²` for held points at their surface targets, and
//!   their stillness `w_still Σ_p ‖ẋ_p(q, q̇)‖²`;
//! - collision `w_col C_col(q)` (Eq. 2, with margin), and smoothness `w_acc ‖q̈‖²`;
//!
//! plus `w_dev Σ_i ‖q_i − q_i^ref‖² / l` towards the phase-2 keyframes (key poses weighted
//! `w_key`). Joint position and velocity limits are the box constraints of L-BFGS-B (Sec. 4.4).
//!
//! The gradient is exact and analytic: dynamics derivatives from `algorithm::rnea_derivatives`
//! and `balance_derivatives` (as products with the cost's weights, `rnea_derivatives_vjp` and
//! `balance_derivatives_vjp`), collision from contact normals, all mapped to keyframes through the
//! Hermite weights. Intervals are evaluated in parallel and their gradients summed in interval
//! order, so the result does not depend on the thread count. `Gradient::Numerical` instead
//! computes central differences over each variable's local support, the paper's scheme, for
//! comparison on the same problem.

use std::cell::Cell;
use std::ops::ControlFlow;

use glam::DVec3;

use crate::algorithm::{
    balance_derivatives_vjp, balance_residual, rnea_derivatives_vjp, ContactForce,
};
use crate::collision::SelfCollisionPairs;
use crate::data::Data;
use crate::model::Model;
use crate::optim::lbfgsb::{minimize, LbfgsbReport, LbfgsbSettings};
use crate::parallel::{par_map, par_map_init};
use crate::planner::collision_cost::{add_point_gradient, CollisionCost, CollisionWorkspace};
use crate::planner::contact_forces::{
    force_edges, solve_contact_forces, ContactPoint, ForceSettings, ForceWorkspace,
};
use crate::planner::control::{Control, Progress};
use crate::planner::keyframe_vars::{KeyframeVars, Slot};
use crate::scene::Scene;
use crate::trajectory::{HermiteWeights, Trajectory};

mod curvature;
mod stall;

/// A contact point of an end-effector, fixed on a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPoint {
    /// Index into `Model::end_effectors`.
    pub effector: usize,
    /// Joint whose body carries the point.
    pub joint: usize,
    /// The point in that joint's frame (m).
    pub local: DVec3,
}

impl BodyPoint {
    /// End-effector `effector`'s contact point `cp` (m, in the effector's frame).
    pub fn on_effector(model: &Model, effector: usize, cp: DVec3) -> BodyPoint {
        let fr = &model.frames[model.end_effectors[effector].frame];
        BodyPoint {
            effector,
            joint: fr.joint,
            local: fr.placement.transform_point3(cp),
        }
    }
}

/// A contact held during a keyframe interval: which point, where it must stay, and the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldContact {
    /// Index into the problem's `points`.
    pub point: usize,
    /// Where the point must stay (world, m).
    pub target: DVec3,
    /// Unit surface normal (world), out of the surface into the character.
    pub normal: DVec3,
    /// The limb grips (`PlanParams::grip_limbs`): its force may point any way.
    pub grip: bool,
}

/// How gradients are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Gradient {
    /// Exact analytic derivatives (Poise).
    Analytic,
    /// Central finite differences over each variable's local support (the paper's Sec. 4.4).
    Numerical,
}

/// Weights and limits of phase 3.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FullDofSettings {
    pub balance_weight: f64,
    /// Lever arm ℓ (m) that turns moment residuals into force-like residuals.
    pub moment_lever: f64,
    pub torque_weight: f64,
    /// Weight of the squared excess of a joint torque over `1 − torque_margin` of its effort
    /// limit, per squared limit (dimensionless). Climb and crawl set 5000
    /// (`public/scenarios/climb.json`, `crawl.json`): at the default 100 their joint-frames over
    /// a limit were 361 and 252 (climb's right elbow up to 2.44 × its 75 N·m), at 5000 they are
    /// 50 and 27, crawl's worst force residual falls from 1.85 to 0.69 % of body weight (climb's
    /// goes from 0.78 to 0.93 %, its slip from 19.4 to 20.4 mm). On iron-beam 1e4 let the slip
    /// grow to 6 mm and the self-penetration to 40 mm, so it is not a default.
    pub torque_limit_weight: f64,
    /// Weight (1/rad² or 1/m²) of the squared excess of a joint position over its range at a
    /// sample (between keyframes, where the box constraints do not reach).
    pub position_limit_weight: f64,
    /// The torque-limit term acts beyond this fraction of each effort limit below it, and the
    /// range term this far (rad or m) inside each joint range, as the collision margin does for
    /// contacts: a squared penalty only drives an excess towards zero, so aiming inside the
    /// limits leaves the limits themselves kept (the metrics count any excess). The torque margin
    /// is 4 %: at 2 % the suitcase's wrist (15 kg on a 15 N·m joint) ended within a few tenths of
    /// a newton-metre of its limit, and a change of rounding alone put three frames over it.
    pub torque_margin: f64,
    pub range_margin: f64,
    /// Torque scale (N·m) of joints without a finite effort limit.
    pub default_torque_scale: f64,
    /// Slip weight (1/m²). Climb and crawl (`public/scenarios/climb.json`, `crawl.json`) set
    /// 6e5 (and `hold_velocity_weight`): at the default 1e5, without the velocity term, their
    /// held hands and feet slid up to 26.5 mm (climb, 117 frames over 2 mm) and 16.3 mm (crawl,
    /// 90 frames); at 6e5, 16.5 mm / 36 and 8.1 mm / 17, for a worst force residual of 0.67 % of
    /// body weight instead of 0.47 (crawl: 1.82 instead of 1.05) and twice the joint-frames over a
    /// torque limit (climb 343 instead of 162, crawl 233 instead of 121). At 1e6 crawl's residual
    /// passes 2 %; at 3e5 its quality stalled at iteration 52 (crawl now sets `stall_window` 0,
    /// as climb does).
    pub slip_weight: f64,
    /// Weight (s²/m²) of the squared velocity of held points: a held hand or foot is still, so
    /// where a limb takes or leaves a hold at a key pose it does so at rest instead of sweeping
    /// through its target (the slip term sees positions at the samples only). Default 0; climb
    /// and crawl set 1500 (about `slip_weight` × (50 ms)²): their slip fell from 16.5 mm with 36
    /// frames over 2 mm (climb) and 8.1 mm with 17 frames (crawl) to 19.4 mm with 25 and 4.3 mm
    /// with 2, at a worst residual of 0.78 % (climb, 0.67 before) and 1.85 % (crawl, 1.82). The
    /// worst left were where contacts change (climb's key pose 17, since handed over: see
    /// `schedule::HANDOVER_DISTANCE`; crawl's last frame before both hands let go at key pose
    /// 19). On iron-beam (a captured walk) it
    /// made phase 3 stall at 109 iterations with a joint over its range, so it is not a default.
    pub hold_velocity_weight: f64,
    /// Collision weight (1/m²). The RB-PRM scenarios whose key poses come from a kinematic
    /// planner with shins and thighs inside the holds (`public/scenarios/climb.json`,
    /// `crawl.json`) set 1e6: at the default 1e4 phase 3 traded penetration for balance, and
    /// 172 of climb's 481 frames (crawl: 53 of 609) ended more than 1 mm inside the scene; at 1e6,
    /// 1 (crawl: 8), for a worst force residual of 7.8 % of body weight instead of 4.3 (crawl:
    /// 9.9 instead of 10.5). Truck (its slip doubled) and the motion-capture scenarios (nothing
    /// penetrates there) keep the default.
    pub collision_weight: f64,
    /// Collision margin (m).
    pub margin: f64,
    /// Depth (m) the hand and foot capsules left out of the scene cost (of limbs holding,
    /// taking or leaving a contact in a keyframe interval) may reach before they cost anything;
    /// `None` (the default): they never do. Climb sets 0.03 m here and in phase 2 (a gripping
    /// hand sits 24 mm inside its hold): at `None` a hand or foot passed 67–76 mm through its
    /// hold in the 0.15 s before it touched down or after it lifted off (frames 204, 250, 273),
    /// at 0.03 the deepest is 30 mm and the worst force residual 0.41 % instead of 0.48 %.
    /// Crawl (deepest 25 mm) came out 0.96 % instead of 0.69 %, so it is not a default.
    pub contact_limb_allowance: Option<f64>,
    pub acceleration_weight: f64,
    pub deviation_weight: f64,
    pub key_pose_weight: f64,
    /// Optimise the first and last keyframes' velocities too, so the motion may start and end
    /// moving: for key poses cut from a longer motion (a step of a captured walk is not made from
    /// and to a standstill). False: they stay at rest, as the paper's.
    pub free_end_velocities: bool,
    /// Coulomb friction coefficient of every contact.
    pub friction: f64,
    /// Friction-pyramid edges per contact point.
    pub pyramid_edges: usize,
    pub max_iterations: usize,
    /// Cost samples per keyframe interval, evenly spaced from its start (0: the output frames
    /// and interval midpoints instead). Metrics are always measured at every output frame.
    pub samples_per_interval: usize,
    /// At most this many of an interval's samples are kept (evenly spread, both ends included),
    /// so that phase 3 costs the same whatever the output frame rate. Default 8: an interval is
    /// a cubic, and 8 samples see its forces and accelerations well (the mocap scenarios' 140
    /// frames/s had put about 21 in each; the RB-PRM ones have 5–7).
    pub max_samples_per_interval: usize,
    /// Correction pairs of L-BFGS.
    pub memory: usize,
    /// Scale each variable by the square root of the cost's Gauss-Newton curvature along it,
    /// measured at the start (`full_dof::curvature`), so that L-BFGS sees a problem whose
    /// variables bend the cost alike. False (the default): only velocities are scaled (by the
    /// keyframe spacing). On the RB-PRM scenarios it reaches in 300 iterations what took 2000
    /// without it; on the motion-capture ones it needs half the iterations, but moves the arms
    /// and head (which the balance hardly sees, so their steps are long) away from the capture:
    /// walk's RMS joint error against the real frames went from 9.4° to 10.4°, worse than
    /// phase 1's 9.5° (suitcase 9.6° → 10.0°). On push and iron-beam it halves the time and
    /// keeps them closer to the capture than phase 1 (push closer than without it). So the
    /// scenarios that want it say so (`public/scenarios/climb.json`, `push.json`,
    /// `iron-beam.json`).
    pub precondition: bool,
    /// Curvatures below this fraction of the median one are raised to it, so a variable the cost
    /// hardly sees at the start (a force on a contact that carries nothing yet) is not given
    /// steps a thousand times longer than the rest.
    pub curvature_floor: f64,
    /// Stop early once the worst sample's force residual is below this fraction of body
    /// weight, slip below `stop_slip` and penetration below `stop_penetration`.
    pub stop_force_residual: f64,
    pub stop_slip: f64,
    pub stop_penetration: f64,
    /// Stop early, too, once none of those three worst values (best so far) that is still over
    /// twice its bar has improved by the fraction `stall_improvement` in the last
    /// `stall_window` iterations (0: never). A problem that cannot be balanced stops there
    /// instead of running every iteration for nothing the metrics show: the truck's worst
    /// residual is 1.95 × its weight after 59 iterations and 1.83 after 300. A run on its way
    /// (climb and crawl improve at least 8 % per 50 iterations) is not stopped; see
    /// `full_dof::stall`. Climb sets 0 (`public/scenarios/climb.json`): its worst residual can
    /// rest for 50 iterations and fall again, and with its one stuck penetration (frame 322)
    /// that read as a stall: the browser's plan stopped at iteration 123 at 18.6 % of body
    /// weight (planned forces), and ran on to 8.0 % at 300; it now runs its 450. Iron-beam sets
    /// 0 too: since phase 2 keeps the stepping foot off the floor (`SegmentFreedom`), its
    /// self-penetration at the last key pose rests at 29 mm for 50 iterations before it goes,
    /// and at 50 the plan stopped at iteration 99 with it there (at 0 it reaches its bars at
    /// iteration 189; a window of 100 for everyone doubled the truck's time for nothing).
    pub stall_window: usize,
    pub stall_improvement: f64,
    pub gradient: Gradient,
}

impl Default for FullDofSettings {
    fn default() -> Self {
        FullDofSettings {
            balance_weight: 1e4,
            moment_lever: 0.2,
            torque_weight: 1e-1,
            torque_limit_weight: 1e2,
            position_limit_weight: 1e6,
            torque_margin: 0.04,
            range_margin: 0.002,
            default_torque_scale: 200.0,
            slip_weight: 1e5,
            hold_velocity_weight: 0.0,
            collision_weight: 1e4,
            margin: 0.005,
            contact_limb_allowance: None,
            acceleration_weight: 1e-4,
            deviation_weight: 1e-1,
            key_pose_weight: 1.0,
            free_end_velocities: false,
            friction: 0.8,
            pyramid_edges: 4,
            max_iterations: 300,
            samples_per_interval: 0,
            max_samples_per_interval: 8,
            memory: 50,
            precondition: false,
            curvature_floor: 0.1,
            stop_force_residual: 0.01,
            stop_slip: 0.0015,
            stop_penetration: 0.0005,
            stall_window: 50,
            stall_improvement: 0.02,
            gradient: Gradient::Analytic,
        }
    }
}

/// The problem of phase 3.
pub struct FullDofProblem<'a> {
    pub model: &'a Model,
    pub scene: &'a Scene,
    pub pairs: &'a SelfCollisionPairs,
    /// All contact points of the character.
    pub points: &'a [BodyPoint],
    /// Per keyframe interval (l − 1): the contacts held during it.
    pub held: &'a [Vec<HeldContact>],
    /// Per keyframe interval: capsules left out of the scene cost (limbs in contact).
    pub skip_scene: &'a [Vec<bool>],
    /// Keyframe index of each key pose.
    pub key_keyframes: &'a [usize],
    /// Times (s) where the cost is evaluated besides the keyframes (the output frames).
    pub sample_times: &'a [f64],
    /// Per keyframe: hold its q and q̇ at the initial values (a warm start keeps the segments an
    /// edit did not touch). Empty: every keyframe is optimised. An interval between two held
    /// keyframes is not evaluated at all: its forces are held too, at `kept_forces` where that
    /// has them for the same contacts.
    pub fixed_keyframes: &'a [bool],
    /// The previous plan's force coefficients (a warm start's), for the intervals held whole
    /// and for `warm_guess`.
    pub kept_forces: Option<&'a ForceCoefficients>,
    /// A second starting point (a warm start's: the previous plan moved by the edit), equal to
    /// the initial trajectory at the held keyframes; its forces are `kept_forces` where those
    /// have the same contacts. Phase 3 starts from whichever of the two costs less.
    pub warm_guess: Option<&'a Trajectory>,
    /// The previous plan's final trajectory (a warm start's; its forces are `kept_forces`).
    /// When the intervals phase 3 optimises hold the same contacts as there, the bars `stop_*`
    /// are raised to that plan's worst residual, slip and penetration over those intervals: a
    /// re-plan is done once the part it re-plans is as good as it was. The truck's plan, which
    /// nothing balances, stalled at 1.9 × body weight; a re-plan after a turned head ran on for
    /// 150 iterations of what it had already had.
    pub previous: Option<&'a Trajectory>,
}

/// Friction-pyramid coefficients of phase 3's forces (in units of m·g), per keyframe interval and
/// held contact, at the interval's start and end keyframe, with the contact point each belongs
/// to: what a warm start copies into the intervals it keeps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceCoefficients {
    /// Per interval: its held contact points (`HeldContact::point`), in order.
    pub points: Vec<Vec<usize>>,
    /// Per interval, per held contact: one coefficient per pyramid edge at the start keyframe.
    pub start: Vec<Vec<Vec<f64>>>,
    /// The same at the end keyframe.
    pub end: Vec<Vec<Vec<f64>>>,
}

/// Worst values over the samples of one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FullDofStats {
    /// Largest |force residual| / (m g).
    pub max_force_residual: f64,
    /// Largest |moment residual| (N·m).
    pub max_moment_residual: f64,
    /// Largest distance of a held point from its target (m).
    pub max_slip: f64,
    /// Deepest penetration, scene or self (m).
    pub max_penetration: f64,
    /// Mean balance, torque, slip, collision, smoothness cost terms (slip holds the held points'
    /// velocity term too, torque the joint-range term).
    pub balance: f64,
    pub torque: f64,
    pub slip: f64,
    pub collision: f64,
    pub smoothness: f64,
}

impl FullDofStats {
    fn merge(&mut self, o: &FullDofStats) {
        self.max_force_residual = self.max_force_residual.max(o.max_force_residual);
        self.max_moment_residual = self.max_moment_residual.max(o.max_moment_residual);
        self.max_slip = self.max_slip.max(o.max_slip);
        self.max_penetration = self.max_penetration.max(o.max_penetration);
        self.balance += o.balance;
        self.torque += o.torque;
        self.slip += o.slip;
        self.collision += o.collision;
        self.smoothness += o.smoothness;
    }
}

/// The result of phase 3.
#[derive(Clone, Debug)]
pub struct FullDofResult {
    /// The optimised trajectory.
    pub trajectory: Trajectory,
    /// Force layout and values: see [`ForceTrajectory`].
    pub forces: ForceTrajectory,
    /// The same forces as pyramid coefficients (a later warm start's `kept_forces`).
    pub coefficients: ForceCoefficients,
    /// Worst values at the end.
    pub stats: FullDofStats,
    /// The optimiser's report.
    pub report: LbfgsbReport,
    /// Why it stopped before the optimiser would have, if it did (the report's stop is then
    /// `Interrupted`, as for a cancel).
    pub early_stop: Option<EarlyStop>,
    /// It started from `FullDofProblem::warm_guess`, not from the initial trajectory.
    pub from_warm_guess: bool,
}

/// A stop of phase 3 on its own quality, not the optimiser's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EarlyStop {
    /// The worst residual, slip and penetration are all below their bars (`stop_*`).
    Reached,
    /// Those three stopped improving far from their bars (`FullDofSettings::stall_window`).
    QualityStalled,
}

/// Contact forces over the trajectory: per keyframe interval, the world force of each held
/// contact at the interval's start and end keyframe (N); linear in between.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceTrajectory {
    /// Per interval: forces at the start keyframe, one per held contact (same order as `held`).
    pub start: Vec<Vec<DVec3>>,
    /// Per interval: forces at the end keyframe.
    pub end: Vec<Vec<DVec3>>,
}

impl ForceTrajectory {
    /// Forces of interval k's held contacts at normalised time s in [0, 1].
    pub fn at(&self, k: usize, s: f64) -> impl Iterator<Item = DVec3> + '_ {
        self.start[k]
            .iter()
            .zip(&self.end[k])
            .map(move |(a, b)| *a * (1.0 - s) + *b * s)
    }
}

/// Index of each pyramid coefficient variable: per interval, per held contact, per edge, at the
/// start and end keyframe (offsets into the β block of x).
struct ForceLayout {
    start: Vec<Vec<usize>>,
    end: Vec<Vec<usize>>,
    count: usize,
    edges: usize,
    /// The intervals whose samples each β variable reaches (one or two).
    intervals_of: Vec<Vec<usize>>,
}

impl ForceLayout {
    fn new(held: &[Vec<HeldContact>], edges: usize) -> Self {
        let l1 = held.len();
        let (mut start, mut end) = (vec![vec![]; l1], vec![vec![]; l1]);
        let mut intervals_of: Vec<Vec<usize>> = vec![];
        for k in 0..l1 {
            // The start of interval k shares its values with the end of interval k − 1 for the
            // points held across the keyframe between them.
            for hc in &held[k] {
                let shared = k
                    .checked_sub(1)
                    .and_then(|p| held[p].iter().position(|o| o.point == hc.point));
                let first = match shared {
                    Some(pc) => end[k - 1][pc],
                    None => {
                        intervals_of.extend((0..edges).map(|_| vec![]));
                        intervals_of.len() - edges
                    }
                };
                (first..first + edges).for_each(|b| intervals_of[b].push(k));
                start[k].push(first);
            }
            for _ in &held[k] {
                let first = intervals_of.len();
                intervals_of.extend((0..edges).map(|_| vec![k]));
                end[k].push(first);
            }
        }
        ForceLayout {
            start,
            end,
            count: intervals_of.len(),
            edges,
            intervals_of,
        }
    }
}

/// Everything one evaluation needs that stays fixed during the optimisation.
struct Objective<'p, 'a> {
    p: &'p FullDofProblem<'a>,
    settings: FullDofSettings,
    vars: KeyframeVars,
    forces: ForceLayout,
    /// Pyramid edges per interval and held contact, world (unscaled: β in units of m g).
    edges: Vec<Vec<Vec<DVec3>>>,
    /// Samples per interval: (normalised time s, Hermite weights).
    samples: Vec<Vec<(f64, HermiteWeights)>>,
    sample_count: usize,
    reference: Vec<f64>,
    key_weight: Vec<f64>,
    base: Trajectory,
    weight: f64,
    torque_scale: Vec<f64>,
    /// Scratch workspaces reused across evaluations (one per concurrent task).
    pool: std::sync::Mutex<Vec<Work>>,
    /// The parallel tasks: (interval, range of its samples), none in a held interval.
    tasks: Vec<(usize, std::ops::Range<usize>)>,
    /// Per interval: both its keyframes are held (`FullDofProblem::fixed_keyframes`).
    held_whole: Vec<bool>,
}

/// Samples per parallel task at most: a fixed split, so the result does not depend on the
/// thread count (partial sums are added in task order).
const SAMPLES_PER_TASK: usize = 12;

struct Work {
    data: Data,
    col: CollisionWorkspace,
    contacts: Vec<ContactForce>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    gq: Vec<f64>,
    gqd: Vec<f64>,
    gqdd: Vec<f64>,
    gf: Vec<DVec3>,
    /// Torque-cost gradient per joint (∂cost/∂τ, nv) of the sample.
    h: Vec<f64>,
    /// A contact's joint and its ancestors (scratch).
    chain: Vec<usize>,
    traj: Trajectory,
}

/// One interval's contribution: cost, stats, and gradient blocks.
struct IntervalOut {
    cost: f64,
    stats: FullDofStats,
    /// Empty unless the gradient was asked for.
    grad: Blocks,
}

/// Per-variable values (gradient or curvature) of the variables one interval reaches.
struct Blocks {
    /// [q_k, q̇_k, q_{k+1}, q̇_{k+1}], 4 nv.
    keys: Vec<f64>,
    /// β at the interval's start and end, per held contact × edges.
    beta_start: Vec<f64>,
    beta_end: Vec<f64>,
}

impl Blocks {
    fn zeros(nv: usize, betas: usize) -> Blocks {
        Blocks {
            keys: vec![0.0; 4 * nv],
            beta_start: vec![0.0; betas],
            beta_end: vec![0.0; betas],
        }
    }

    fn empty() -> Blocks {
        Blocks {
            keys: vec![],
            beta_start: vec![],
            beta_end: vec![],
        }
    }
}

impl<'p, 'a> Objective<'p, 'a> {
    fn new(p: &'p FullDofProblem<'a>, initial: &Trajectory, settings: &FullDofSettings) -> Self {
        let model = p.model;
        let nv = model.nv();
        let l = initial.len();
        let vars = KeyframeVars::new(nv, l, |i, slot, _c| {
            settings.free_end_velocities || !(slot == Slot::Velocity && (i == 0 || i == l - 1))
        });
        let forces = ForceLayout::new(p.held, settings.pyramid_edges.max(3));
        let edges = p
            .held
            .iter()
            .map(|hs| {
                hs.iter()
                    .map(|h| {
                        force_edges(h.normal, settings.friction, h.grip, forces.edges).collect()
                    })
                    .collect()
            })
            .collect();
        let mut samples = vec![vec![]; l - 1];
        let mut push = |t: f64| {
            let (k, s) = initial.locate(t);
            samples[k].push((
                s,
                HermiteWeights::at(s, initial.times[k + 1] - initial.times[k]),
            ));
        };
        if settings.samples_per_interval == 0 {
            for &t in p.sample_times {
                push(t);
            }
            for k in 0..l - 1 {
                push(initial.times[k] + 0.5 * (initial.times[k + 1] - initial.times[k]));
            }
        } else {
            let n = settings.samples_per_interval;
            for k in 0..l - 1 {
                let h = initial.times[k + 1] - initial.times[k];
                for i in 0..n {
                    let s = i as f64 / n as f64;
                    samples[k].push((s, HermiteWeights::at(s, h)));
                }
            }
            let h = initial.times[l - 1] - initial.times[l - 2];
            samples[l - 2].push((1.0, HermiteWeights::at(1.0, h)));
        }
        for v in &mut samples {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-9);
            thin_samples(
                v,
                settings
                    .max_samples_per_interval
                    .clamp(2, MAX_SAMPLES_PER_INTERVAL),
            );
        }
        let sample_count = samples.iter().map(Vec::len).sum();
        let fixed = |i: usize| p.fixed_keyframes.get(i).copied().unwrap_or(false);
        let held_whole: Vec<bool> = (0..l - 1).map(|k| fixed(k) && fixed(k + 1)).collect();
        let tasks = samples
            .iter()
            .enumerate()
            .filter(|&(k, _)| !held_whole[k])
            .flat_map(|(k, v)| {
                (0..v.len())
                    .step_by(SAMPLES_PER_TASK)
                    .map(move |a| (k, a..(a + SAMPLES_PER_TASK).min(v.len())))
            })
            .collect();
        let mut key_weight = vec![settings.deviation_weight; l];
        for &k in p.key_keyframes {
            key_weight[k] = settings.key_pose_weight;
        }
        let torque_scale = model
            .joints
            .iter()
            .map(|j| {
                if j.limits.effort.is_finite() && j.limits.effort > 0.0 {
                    j.limits.effort
                } else {
                    settings.default_torque_scale
                }
            })
            .collect();
        Objective {
            p,
            settings: *settings,
            vars,
            forces,
            edges,
            samples,
            sample_count,
            reference: initial.q.clone(),
            key_weight,
            base: initial.clone(),
            weight: model.total_mass() * model.gravity.length(),
            torque_scale,
            pool: std::sync::Mutex::new(vec![]),
            tasks,
            held_whole,
        }
    }

    /// A workspace from the pool (or a new one); give it back with `put`.
    fn take(&self) -> Work {
        self.pool
            .lock()
            .ok()
            .and_then(|mut p| p.pop())
            .unwrap_or_else(|| self.work())
    }

    fn put(&self, w: Work) {
        if let Ok(mut p) = self.pool.lock() {
            p.push(w);
        }
    }

    fn n_vars(&self) -> usize {
        self.vars.len() + self.forces.count
    }

    fn work(&self) -> Work {
        let nv = self.p.model.nv();
        Work {
            data: Data::new(self.p.model),
            col: CollisionWorkspace::default(),
            contacts: Vec::with_capacity(16),
            q: vec![0.0; nv],
            qd: vec![0.0; nv],
            qdd: vec![0.0; nv],
            gq: vec![0.0; nv],
            gqd: vec![0.0; nv],
            gqdd: vec![0.0; nv],
            gf: Vec::with_capacity(16),
            h: vec![0.0; nv],
            chain: Vec::with_capacity(nv),
            traj: self.base.clone(),
        }
    }

    /// Forces (world, N) of interval k's held contacts at normalised time s, from x's β block.
    fn force(&self, x: &[f64], k: usize, c: usize, s: f64) -> DVec3 {
        let beta = &x[self.vars.len()..];
        let (a, b) = (self.forces.start[k][c], self.forces.end[k][c]);
        let mut f = DVec3::ZERO;
        for (e, g) in self.edges[k][c].iter().enumerate() {
            f += *g * ((1.0 - s) * beta[a + e] + s * beta[b + e]);
        }
        f * self.weight
    }

    /// The collision terms of every sample.
    fn collision_cost(&self) -> CollisionCost<'_> {
        CollisionCost {
            model: self.p.model,
            scene: self.p.scene,
            pairs: self.p.pairs,
            margin: self.settings.margin,
            self_weight: 1.0,
            skipped_allowance: crate::planner::collision_cost::skipped_allowance(
                self.settings.contact_limb_allowance,
            ),
        }
    }

    /// Weights of the squared force residual (per N²) and moment residual (per (N·m)²): the
    /// balance weight over the squared body weight, the moments over the lever arm too.
    fn balance_weights(&self) -> (f64, f64) {
        let (st, w2) = (&self.settings, self.weight * self.weight);
        (
            st.balance_weight / w2,
            st.balance_weight / (w2 * st.moment_lever * st.moment_lever),
        )
    }

    /// Puts the state at normalised time s of interval k into `w.q`, `w.qd`, `w.qdd` and the
    /// held contacts' forces into `w.contacts`. Evaluated in interval k itself, so that a sample
    /// at s = 1 has interval k's acceleration, the one its Hermite weights differentiate.
    fn load_sample(&self, x: &[f64], k: usize, s: f64, w: &mut Work) {
        w.traj.eval_in(k, s, &mut w.q, &mut w.qd, &mut w.qdd);
        w.contacts.clear();
        for (c, hc) in self.p.held[k].iter().enumerate() {
            let bp = self.p.points[hc.point];
            w.contacts.push(ContactForce {
                joint: bp.joint,
                point: bp.local,
                force: self.force(x, k, c, s),
            });
        }
    }

    /// Cost and (optionally) gradient blocks of the samples `part` of interval k. `x` must
    /// already be scattered into `w.traj` for keyframes k and k + 1.
    fn interval(
        &self,
        x: &[f64],
        k: usize,
        part: std::ops::Range<usize>,
        w: &mut Work,
        want_grad: bool,
    ) -> IntervalOut {
        let p = self.p;
        let model = p.model;
        let nv = model.nv();
        let st = &self.settings;
        let inv_n = 1.0 / self.sample_count.max(1) as f64;
        let held = &p.held[k];
        let ne = self.forces.edges;
        let mut out = IntervalOut {
            cost: 0.0,
            stats: FullDofStats::default(),
            grad: if want_grad {
                Blocks::zeros(nv, held.len() * ne)
            } else {
                Blocks::empty()
            },
        };
        let col = self.collision_cost();
        let (wf, wm) = self.balance_weights();
        for (s, hw) in &self.samples[k][part] {
            self.load_sample(x, k, *s, w);
            // The balance term's weights per residual row: its gradient is gᵀ ∂r/∂(q, q̇, q̈).
            let weights = |r: &crate::spatial::Force| {
                let gfv = r.linear * (2.0 * wf * inv_n);
                let gmv = r.angular * (2.0 * wm * inv_n);
                [gfv.x, gfv.y, gfv.z, gmv.x, gmv.y, gmv.z]
            };
            let r = if want_grad {
                balance_derivatives_vjp(
                    model,
                    &mut w.data,
                    &w.q,
                    &w.qd,
                    &w.qdd,
                    &w.contacts,
                    weights,
                    [&mut w.gq, &mut w.gqd, &mut w.gqdd],
                )
            } else {
                balance_residual(model, &mut w.data, &w.q, &w.qd, &w.qdd, &w.contacts)
            };
            let com = w.data.com;
            let (rf, rm) = (r.linear, r.angular);
            let bal = wf * rf.length_squared() + wm * rm.length_squared();
            out.stats.max_force_residual =
                out.stats.max_force_residual.max(rf.length() / self.weight);
            out.stats.max_moment_residual = out.stats.max_moment_residual.max(rm.length());
            if want_grad {
                let g = weights(&r);
                let (gfv, gmv) = (DVec3::new(g[0], g[1], g[2]), DVec3::new(g[3], g[4], g[5]));
                // ∂/∂f of g_f·r_f + g_m·(r × f) = g_f + g_m × r.
                w.gf.clear();
                for ct in &w.contacts {
                    let arm = w.data.omi[ct.joint].transform_point3(ct.point) - com;
                    w.gf.push(gfv + gmv.cross(arm));
                }
                w.h.iter_mut().for_each(|v| *v = 0.0);
            } else {
                // balance_residual ran the RNEA with contacts: data.tau holds the torques.
            }
            // Torques (Eq. 7) and torque limits.
            let mut torque = 0.0;
            let mut over = 0.0;
            for j in 0..nv {
                if !model.joints[j].actuated {
                    continue;
                }
                let (tau, scale) = (w.data.tau[j], self.torque_scale[j]);
                let excess =
                    (tau.abs() - (1.0 - st.torque_margin) * model.joints[j].limits.effort).max(0.0);
                torque += (tau / scale).powi(2);
                over += (excess / scale).powi(2);
                if want_grad {
                    let hj = inv_n
                        * (2.0 * st.torque_weight * tau / (scale * scale)
                            + 2.0 * st.torque_limit_weight * excess * tau.signum()
                                / (scale * scale));
                    w.h[j] = hj;
                }
            }
            if want_grad {
                // τ = … − Jᵀ f: ∂(h τ_j)/∂f = −h_j S_j × p for each contact below joint j (its
                // chain to the root, summed from the root down).
                for (ci, ct) in w.contacts.iter().enumerate() {
                    let pw = w.data.omi[ct.joint].transform_point3(ct.point);
                    w.chain.clear();
                    w.chain.extend(std::iter::successors(Some(ct.joint), |&j| {
                        model.joints[j].parent
                    }));
                    for &j in w.chain.iter().rev() {
                        if w.h[j] != 0.0 {
                            w.gf[ci] -= w.data.s[j].point_velocity(pw) * w.h[j];
                        }
                    }
                }
                // hᵀ ∂τ/∂(q, q̇, q̈) from balance_derivatives_vjp's derivative pass at this state.
                rnea_derivatives_vjp(model, &mut w.data, &w.h, &mut w.gq, &mut w.gqd, &mut w.gqdd);
            }
            // Joint positions outside their ranges (the box constraints hold only the keyframes;
            // this holds the samples between them).
            let mut beyond = 0.0;
            for j in 0..nv {
                let l = &model.joints[j].limits;
                let m = st.range_margin.min(0.25 * (l.upper - l.lower).max(0.0));
                let e = (w.q[j] - (l.upper - m)).max(0.0) - ((l.lower + m) - w.q[j]).max(0.0);
                if e != 0.0 {
                    beyond += e * e;
                    if want_grad {
                        w.gq[j] += 2.0 * st.position_limit_weight * inv_n * e;
                    }
                }
            }
            // Slip of held points.
            let mut slip = 0.0;
            for hc in held {
                let bp = p.points[hc.point];
                let pw = w.data.omi[bp.joint].transform_point3(bp.local);
                let d = pw - hc.target;
                slip += d.length_squared();
                out.stats.max_slip = out.stats.max_slip.max(d.length());
                if want_grad {
                    add_point_gradient(
                        model,
                        &w.data,
                        bp.joint,
                        pw,
                        d,
                        2.0 * st.slip_weight * inv_n,
                        &mut w.gq,
                    );
                }
            }
            // Held points stay still: ‖v_p‖², its gradient by `add_point_velocity_gradient`.
            let mut still = 0.0;
            if st.hold_velocity_weight > 0.0 {
                for hc in held {
                    let bp = p.points[hc.point];
                    let pw = w.data.omi[bp.joint].transform_point3(bp.local);
                    let vp = w.data.v[bp.joint].point_velocity(pw);
                    still += vp.length_squared();
                    if want_grad {
                        let scale = 2.0 * st.hold_velocity_weight * inv_n;
                        add_point_velocity_gradient(model, w, bp.joint, pw, vp, scale);
                    }
                }
            }
            // Collisions (data.omi holds this sample's placements).
            let rc = col.evaluate(
                &w.data,
                &p.skip_scene[k],
                &mut w.col,
                want_grad.then_some((&mut w.gq[..], st.collision_weight * inv_n)),
            );
            out.stats.max_penetration = out
                .stats
                .max_penetration
                .max(rc.scene_penetration)
                .max(rc.self_penetration);
            let acc: f64 = w.qdd.iter().map(|a| a * a).sum();
            if want_grad {
                for c in 0..nv {
                    w.gqdd[c] += 2.0 * st.acceleration_weight * inv_n * w.qdd[c];
                }
                for wi in 0..4 {
                    let blk = &mut out.grad.keys[wi * nv..(wi + 1) * nv];
                    for c in 0..nv {
                        blk[c] +=
                            hw.pos[wi] * w.gq[c] + hw.vel[wi] * w.gqd[c] + hw.acc[wi] * w.gqdd[c];
                    }
                }
                for (c, g) in w.gf.iter().enumerate() {
                    for (e, edge) in self.edges[k][c].iter().enumerate() {
                        let d = g.dot(*edge) * self.weight;
                        out.grad.beta_start[c * ne + e] += (1.0 - s) * d;
                        out.grad.beta_end[c * ne + e] += s * d;
                    }
                }
            }
            out.stats.balance += inv_n * bal;
            // The range term is reported with the torque terms (both are limits of the body).
            out.stats.torque += inv_n
                * (st.torque_weight * torque
                    + st.torque_limit_weight * over
                    + st.position_limit_weight * beyond);
            out.stats.slip += inv_n * (st.slip_weight * slip + st.hold_velocity_weight * still);
            out.stats.collision += inv_n * st.collision_weight * rc.cost;
            out.stats.smoothness += inv_n * st.acceleration_weight * acc;
            out.cost += inv_n
                * (bal
                    + st.torque_weight * torque
                    + st.torque_limit_weight * over
                    + st.position_limit_weight * beyond
                    + st.slip_weight * slip
                    + st.hold_velocity_weight * still
                    + st.collision_weight * rc.cost
                    + st.acceleration_weight * acc);
        }
        out
    }

    /// Cost, stats and gradient (when `grad` is given, length `n_vars`).
    fn evaluate(&self, x: &[f64], grad: Option<&mut [f64]>) -> (f64, FullDofStats) {
        self.evaluate_unless(x, grad, &|| false)
            .expect("an evaluation nobody stops ends")
    }

    /// `evaluate`, abandoned (None, `grad` untouched) when `stop()` is true as one of its
    /// interval tasks starts: a cancel does not wait for a whole evaluation.
    fn evaluate_unless(
        &self,
        x: &[f64],
        grad: Option<&mut [f64]>,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Option<(f64, FullDofStats)> {
        let nv = self.p.model.nv();
        let l = self.base.len();
        let want = grad.is_some();
        let outs: Vec<Option<(usize, IntervalOut)>> = par_map(&self.tasks, |(k, part)| {
            if stop() {
                return None;
            }
            let mut w = self.take();
            self.vars.scatter_keyframes(x, &mut w.traj, *k, k + 1);
            let out = self.interval(x, *k, part.clone(), &mut w, want);
            self.put(w);
            Some((*k, out))
        });
        let outs: Vec<(usize, IntervalOut)> = outs.into_iter().collect::<Option<_>>()?;
        let mut cost = 0.0;
        let mut stats = FullDofStats::default();
        let mut grad = grad;
        if let Some(g) = grad.as_deref_mut() {
            g.iter_mut().for_each(|v| *v = 0.0);
        }
        for &(k, ref o) in &outs {
            cost += o.cost;
            stats.merge(&o.stats);
            if let Some(g) = grad.as_deref_mut() {
                self.add_blocks(k, &o.grad, g);
            }
        }
        // Pull towards the reference keyframes.
        for i in 0..l {
            let wk = self.key_weight[i] / l as f64;
            for c in 0..nv {
                if let Some(v) = self.vars.var(i, Slot::Position, c) {
                    let d = x[v] - self.reference[i * nv + c];
                    cost += wk * d * d;
                    if let Some(g) = grad.as_deref_mut() {
                        g[v] += 2.0 * wk * d;
                    }
                }
            }
        }
        Some((cost, stats))
    }

    /// Adds interval k's blocks to the full vector `g` (length `n_vars`).
    fn add_blocks(&self, k: usize, b: &Blocks, g: &mut [f64]) {
        let nv = self.p.model.nv();
        let slots = [
            (k, Slot::Position),
            (k, Slot::Velocity),
            (k + 1, Slot::Position),
            (k + 1, Slot::Velocity),
        ];
        for (wi, (key, slot)) in slots.into_iter().enumerate() {
            for c in 0..nv {
                if let Some(v) = self.vars.var(key, slot, c) {
                    g[v] += b.keys[wi * nv + c];
                }
            }
        }
        let off = self.vars.len();
        let ne = self.forces.edges;
        for c in 0..self.p.held[k].len() {
            for e in 0..ne {
                g[off + self.forces.start[k][c] + e] += b.beta_start[c * ne + e];
                g[off + self.forces.end[k][c] + e] += b.beta_end[c * ne + e];
            }
        }
    }

    /// Central-difference gradient over each variable's local support (the paper's scheme),
    /// variables spread over the threads as in the paper's Sec. 4.4.
    fn numerical_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        let (f0, _) = self.evaluate(x, None);
        let h = 1e-6;
        let idx: Vec<usize> = (0..x.len()).collect();
        let init = || {
            let mut w = self.work();
            self.vars.scatter(x, &mut w.traj);
            (w, x.to_vec())
        };
        let g = par_map_init(&idx, init, |(w, xp), &v| {
            let orig = xp[v];
            xp[v] = orig + h;
            let fp = self.local_cost(xp, v, w);
            xp[v] = orig - h;
            let fm = self.local_cost(xp, v, w);
            xp[v] = orig;
            self.restore(xp, v, w);
            (fp - fm) / (2.0 * h)
        });
        grad.copy_from_slice(&g);
        f0
    }

    /// Puts variable v's keyframe back into `w.traj` after a perturbation.
    fn restore(&self, x: &[f64], v: usize, w: &mut Work) {
        if v < self.vars.len() {
            let i = self.vars.owners[v].0;
            self.vars.scatter_keyframes(x, &mut w.traj, i, i);
        }
    }

    /// The part of the cost that variable v influences: the intervals next to its keyframe (or
    /// its force interval) and its deviation term. `w.traj` must hold x except at v's keyframe.
    fn local_cost(&self, x: &[f64], v: usize, w: &mut Work) -> f64 {
        let nv = self.p.model.nv();
        let l = self.base.len();
        let mut cost = 0.0;
        if v < self.vars.len() {
            let (i, slot, c) = self.vars.owners[v];
            self.vars.scatter_keyframes(x, &mut w.traj, i, i);
            for k in [i.checked_sub(1), (i + 1 < l).then_some(i)]
                .into_iter()
                .flatten()
            {
                cost += self.interval(x, k, 0..self.samples[k].len(), w, false).cost;
            }
            if slot == Slot::Position {
                let d = x[v] - self.reference[i * nv + c];
                cost += self.key_weight[i] / l as f64 * d * d;
            }
        } else {
            for &k in &self.forces.intervals_of[v - self.vars.len()] {
                cost += self.interval(x, k, 0..self.samples[k].len(), w, false).cost;
            }
        }
        cost
    }

    /// Initial β: per interval end, the friction-pyramid forces that best balance the motion
    /// (`contact_forces`), shared values averaged; intervals `skip(k)` are left out (their β
    /// come from elsewhere: a warm start's).
    fn initial_forces(&self, x: &mut [f64], skip: impl Fn(usize) -> bool) {
        let p = self.p;
        let model = p.model;
        let mut w = self.work();
        self.vars.scatter(&x[..self.vars.len()], &mut w.traj);
        let mut fw = ForceWorkspace::default();
        let fs = ForceSettings {
            pyramid_edges: self.forces.edges,
            ..Default::default()
        };
        let off = self.vars.len();
        let mut sum = vec![0.0; self.forces.count];
        let mut count = vec![0usize; self.forces.count];
        for k in 0..p.held.len() {
            if p.held[k].is_empty() || skip(k) {
                continue;
            }
            for (end, t) in [(false, w.traj.times[k]), (true, w.traj.times[k + 1])] {
                w.traj.eval_into(t, &mut w.q, &mut w.qd, &mut w.qdd);
                let r0 = balance_residual(model, &mut w.data, &w.q, &w.qd, &w.qdd, &[]);
                let com = w.data.com;
                let pts: Vec<ContactPoint> = p.held[k]
                    .iter()
                    .map(|h| {
                        let bp = p.points[h.point];
                        ContactPoint {
                            position: w.data.omi[bp.joint].transform_point3(bp.local),
                            normal: h.normal,
                            friction: self.settings.friction,
                            grip: h.grip,
                        }
                    })
                    .collect();
                let sol = solve_contact_forces(
                    &pts,
                    com,
                    -r0.linear,
                    -r0.angular,
                    self.weight,
                    &fs,
                    &mut fw,
                );
                let idx = if end {
                    &self.forces.end[k]
                } else {
                    &self.forces.start[k]
                };
                for (c, &first) in idx.iter().enumerate() {
                    for e in 0..self.forces.edges {
                        sum[first + e] += sol.coefficients[c * self.forces.edges + e] / self.weight;
                        count[first + e] += 1;
                    }
                }
            }
        }
        for b in 0..self.forces.count {
            x[off + b] = if count[b] > 0 {
                sum[b] / count[b] as f64
            } else {
                0.0
            };
        }
    }

    /// x's β block per interval and held contact (see [`ForceCoefficients`]).
    fn coefficients(&self, x: &[f64]) -> ForceCoefficients {
        let beta = &x[self.vars.len()..];
        let ne = self.forces.edges;
        let of = |idx: &Vec<Vec<usize>>| -> Vec<Vec<Vec<f64>>> {
            idx.iter()
                .map(|cs| cs.iter().map(|&a| beta[a..a + ne].to_vec()).collect())
                .collect()
        };
        ForceCoefficients {
            points: self
                .p
                .held
                .iter()
                .map(|hs| hs.iter().map(|h| h.point).collect())
                .collect(),
            start: of(&self.forces.start),
            end: of(&self.forces.end),
        }
    }

    /// The variables of `traj` with forces: `kept`'s where an interval holds the same contacts
    /// there, solved afresh at the samples elsewhere (`initial_forces`).
    fn with_forces(&self, traj: &Trajectory, kept: Option<&ForceCoefficients>) -> Vec<f64> {
        let mut x = vec![0.0; self.n_vars()];
        x[..self.vars.len()].copy_from_slice(&self.vars.gather(traj));
        self.initial_forces(&mut x, |k| kept.is_some_and(|f| self.same_points(f, k)));
        if let Some(kept) = kept {
            self.copy_forces(kept, &mut x, |_| true);
        }
        x
    }

    /// Copies `kept`'s coefficients into x's β block for the intervals held whole whose contacts
    /// are the same in both.
    fn copy_kept_forces(&self, kept: &ForceCoefficients, x: &mut [f64]) {
        self.copy_forces(kept, x, |k| self.held_whole[k]);
    }

    /// Whether interval k holds the same contact points in `from` as here.
    fn same_points(&self, from: &ForceCoefficients, k: usize) -> bool {
        from.points
            .get(k)
            .is_some_and(|p| p.iter().copied().eq(self.p.held[k].iter().map(|h| h.point)))
    }

    /// Copies `from`'s coefficients into x's β block for the intervals `k` with `wanted(k)`
    /// whose contacts are the same in both.
    fn copy_forces(&self, from: &ForceCoefficients, x: &mut [f64], wanted: impl Fn(usize) -> bool) {
        let (kept, off, ne) = (from, self.vars.len(), self.forces.edges);
        for k in 0..self.p.held.len() {
            if !wanted(k) || !self.same_points(kept, k) {
                continue;
            }
            for (idx, from) in [
                (&self.forces.start, &kept.start),
                (&self.forces.end, &kept.end),
            ] {
                for (c, &a) in idx[k].iter().enumerate() {
                    if let Some(b) = from.get(k).and_then(|v| v.get(c)).filter(|b| b.len() == ne) {
                        x[off + a..off + a + ne].copy_from_slice(b);
                    }
                }
            }
        }
    }

    fn force_trajectory(&self, x: &[f64]) -> ForceTrajectory {
        let n = self.p.held.len();
        let mut ft = ForceTrajectory {
            start: Vec::with_capacity(n),
            end: Vec::with_capacity(n),
        };
        for k in 0..n {
            ft.start.push(
                (0..self.p.held[k].len())
                    .map(|c| self.force(x, k, c, 0.0))
                    .collect(),
            );
            ft.end.push(
                (0..self.p.held[k].len())
                    .map(|c| self.force(x, k, c, 1.0))
                    .collect(),
            );
        }
        ft
    }
}

/// The largest `max_samples_per_interval` honoured. An output frame rate far above the keyframe
/// spacing (a 10 000-frame request) would otherwise make every cost evaluation cost as many
/// frames, and one optimiser iteration outlast the time budget; beyond this many samples per
/// interval the cost does not change in any way that matters (the metrics still measure every
/// output frame).
pub const MAX_SAMPLES_PER_INTERVAL: usize = 64;

/// Adds `scale · v_p · ∂v_p/∂(q, q̇)` to `w.gq` and `w.gqd` for the velocity `v_p` of the world
/// point `p` moving with the body of `joint` (`w.data` holds the sample's kinematics and body
/// velocities). With S_k the motion subspaces on the path to the root and V the body velocities,
/// ∂v_p/∂q̇_k = S_k(p) and ∂v_p/∂q_k = [S_k × (V_b − V_k)](p) + ω_b × S_k(p): the subspaces
/// beyond k turn with q_k, and p moves with it.
fn add_point_velocity_gradient(
    model: &Model,
    w: &mut Work,
    joint: usize,
    p: DVec3,
    vp: DVec3,
    scale: f64,
) {
    let vb = w.data.v[joint];
    let mut k = Some(joint);
    while let Some(c) = k {
        let sc = w.data.s[c];
        let sp = sc.point_velocity(p);
        let turn = sc.cross(&(vb - w.data.v[c])).point_velocity(p);
        w.gqd[c] += scale * vp.dot(sp);
        w.gq[c] += scale * vp.dot(turn + vb.angular.cross(sp));
        k = model.joints[c].parent;
    }
}

/// Keeps at most `max` of the sorted samples `v`, evenly spread, the first and last included.
fn thin_samples<T: Copy>(v: &mut Vec<T>, max: usize) {
    if v.len() <= max || max < 2 {
        return;
    }
    let n = v.len();
    *v = (0..max).map(|i| v[i * (n - 1) / (max - 1)]).collect();
}

/// Runs phase 3 from `initial` (the collision-free trajectory).
pub fn full_dof(
    problem: &FullDofProblem,
    initial: &Trajectory,
    settings: &FullDofSettings,
    control: &Control,
) -> FullDofResult {
    let obj = Objective::new(problem, initial, settings);
    let n = obj.n_vars();
    let mut x = vec![0.0; n];
    x[..obj.vars.len()].copy_from_slice(&obj.vars.gather(initial));
    // The intervals held whole take a warm start's forces (where it has them), not new ones.
    let kept_whole =
        |k: usize| obj.held_whole[k] && problem.kept_forces.is_some_and(|f| obj.same_points(f, k));
    obj.initial_forces(&mut x, kept_whole);
    if let Some(kept) = problem.kept_forces {
        obj.copy_kept_forces(kept, &mut x);
    }
    let (mut lower, mut upper) = crate::planner::collision_free::bounds(problem.model, &obj.vars);
    // Start inside the box: an input slightly over a limit would otherwise be clamped silently.
    for (i, &(key, slot, c)) in obj.vars.owners.iter().enumerate() {
        let v = if slot == Slot::Position {
            initial.q[key * initial.nv + c]
        } else {
            initial.qd[key * initial.nv + c]
        };
        if problem.fixed_keyframes.get(key).copied().unwrap_or(false) {
            (lower[i], upper[i]) = (v, v);
        } else {
            lower[i] = lower[i].min(v);
            upper[i] = upper[i].max(v);
        }
    }
    lower.extend(std::iter::repeat_n(0.0, obj.forces.count));
    upper.extend(std::iter::repeat_n(f64::INFINITY, obj.forces.count));
    // A β that reaches an interval held whole is held too, so that interval's cost is a constant
    // and is left out of every evaluation.
    let nk = obj.vars.len();
    for (b, ks) in obj.forces.intervals_of.iter().enumerate() {
        if ks.iter().any(|&k| obj.held_whole[k]) {
            (lower[nk + b], upper[nk + b]) = (x[nk + b], x[nk + b]);
        }
    }
    let from_warm_guess = problem.warm_guess.is_some_and(|guess| {
        let mut xg = obj.with_forces(guess, problem.kept_forces);
        crate::optim::lbfgsb::project(&mut xg, &lower, &upper);
        let better = obj.evaluate(&xg, None).0 < obj.evaluate(&x, None).0;
        if better {
            x = xg;
        }
        better
    });
    // The bars: `stop_*`, raised to the previous plan's worst values over the optimised
    // intervals where it had the same contacts there.
    let mut bars = [
        settings.stop_force_residual,
        settings.stop_slip,
        settings.stop_penetration,
    ];
    if let (Some(prev), Some(kept)) = (problem.previous, problem.kept_forces) {
        let optimised = (0..problem.held.len()).filter(|&k| !obj.held_whole[k]);
        if optimised.clone().all(|k| obj.same_points(kept, k)) && prev.len() == initial.len() {
            let s = obj.evaluate(&obj.with_forces(prev, Some(kept)), None).1;
            for (b, v) in bars
                .iter_mut()
                .zip([s.max_force_residual, s.max_slip, s.max_penetration])
            {
                *b = b.max(v);
            }
        }
    }
    let last = Cell::new(FullDofStats::default());
    // The stats of the optimiser's current iterate (from its evaluation: the result's need not
    // be measured again), unknown until a first evaluation has ended.
    let accepted = Cell::new(None);
    let early_stop = Cell::new(None);
    let mut watch = stall::StallWatch::new(
        settings.stall_window,
        settings.stall_improvement,
        [
            settings.stop_force_residual,
            settings.stop_slip,
            settings.stop_penetration,
        ],
    );
    let lb = LbfgsbSettings {
        max_iterations: settings.max_iterations,
        memory: settings.memory,
        ..Default::default()
    };
    // The optimiser sees x / scale. Velocities are divided by the mean keyframe spacing, so
    // that every keyframe variable is in units of position (rad or m) and L-BFGS's scalar
    // initial Hessian fits them; preconditioned, every variable is further divided by the square
    // root of the cost's curvature along it, floored (see `FullDofSettings::precondition`).
    let spacing =
        (initial.times[initial.len() - 1] - initial.times[0]) / (initial.len() - 1) as f64;
    let mut scale: Vec<f64> = (0..n)
        .map(|v| match obj.vars.owners.get(v) {
            Some((_, Slot::Velocity, _)) => 1.0 / spacing,
            _ => 1.0,
        })
        .collect();
    let held: Vec<bool> = (0..n).map(|v| lower[v] == upper[v]).collect();
    if settings.precondition {
        let d = obj.curvature(&x);
        let bend = |v: usize| d[v] * scale[v] * scale[v];
        let mut free: Vec<f64> = (0..n)
            .filter(|&v| !held[v] && d[v] > 0.0)
            .map(bend)
            .collect();
        if !free.is_empty() {
            let mid = free.len() / 2;
            let floor =
                settings.curvature_floor * *free.select_nth_unstable_by(mid, f64::total_cmp).1;
            let factor: Vec<f64> = (0..n).map(|v| 1.0 / bend(v).max(floor).sqrt()).collect();
            scale.iter_mut().zip(factor).for_each(|(s, f)| *s *= f);
        }
    }
    // The optimiser sees only the variables that are not held (a warm re-plan holds all but a few
    // segments' keyframes and forces: climb's 2 of 21 segments are 1 020 of its 12 404
    // variables), each as x / scale.
    let x0 = x.clone();
    let free: Vec<usize> = (0..n).filter(|&v| !held[v]).collect();
    let to_opt = |x: &[f64]| -> Vec<f64> { free.iter().map(|&v| x[v] / scale[v]).collect() };
    let (mut z, lower, upper) = (to_opt(&x), to_opt(&lower), to_opt(&upper));
    let mut xp = x0.clone();
    let mut gx = vec![0.0; n];
    let report = minimize(
        &mut z,
        &lower,
        &upper,
        &lb,
        |z, g| {
            for (&v, zi) in free.iter().zip(z) {
                xp[v] = zi * scale[v];
            }
            let (c, s) = match settings.gradient {
                Gradient::Analytic => {
                    // Abandoned on a cancel: `minimize` asks `should_stop` after each
                    // evaluation and keeps its last iterate.
                    match obj.evaluate_unless(&xp, Some(&mut gx), &|| control.should_stop()) {
                        Some(r) => r,
                        None => return f64::NAN,
                    }
                }
                Gradient::Numerical => {
                    let c = obj.numerical_gradient(&xp, &mut gx);
                    (c, obj.evaluate(&xp, None).1)
                }
            };
            for (&v, gi) in free.iter().zip(g.iter_mut()) {
                *gi = gx[v] * scale[v];
            }
            last.set(s);
            if accepted.get().is_none() {
                accepted.set(Some(s)); // the starting point
            }
            c
        },
        |it, cost| {
            let s = last.get();
            accepted.set(Some(s)); // the last evaluation was the accepted step's
            control.report(Progress {
                phase: "phase3",
                fraction: it as f64 / settings.max_iterations.max(1) as f64,
                iteration: it,
                costs: vec![
                    ("total", cost),
                    ("balance", s.balance),
                    ("torque", s.torque),
                    ("slip", s.slip),
                    ("collision", s.collision),
                ],
            });
            let done = s.max_force_residual <= bars[0]
                && s.max_slip <= bars[1]
                && s.max_penetration <= bars[2];
            early_stop.set(if done {
                Some(EarlyStop::Reached)
            } else if watch.stalled([s.max_force_residual, s.max_slip, s.max_penetration]) {
                Some(EarlyStop::QualityStalled)
            } else {
                None
            });
            if early_stop.get().is_some() || control.should_stop() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
        || control.should_stop(),
    );
    // Held variables keep their values to the last bit (x / s · s need not be x).
    let mut x = x0;
    for (&v, zi) in free.iter().zip(&z) {
        x[v] = zi * scale[v];
    }
    let mut trajectory = initial.clone();
    obj.vars.scatter(&x[..obj.vars.len()], &mut trajectory);
    let stats = accepted.get().unwrap_or_else(|| obj.evaluate(&x, None).1);
    FullDofResult {
        trajectory,
        forces: obj.force_trajectory(&x),
        coefficients: obj.coefficients(&x),
        stats,
        report,
        early_stop: early_stop.get(),
        from_warm_guess,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exposes the objective for gradient tests.
    pub(crate) fn objective_gradient_check(
        problem: &FullDofProblem,
        initial: &Trajectory,
        settings: &FullDofSettings,
    ) -> (Vec<f64>, Vec<f64>) {
        let obj = Objective::new(problem, initial, settings);
        let mut x = vec![0.0; obj.n_vars()];
        x[..obj.vars.len()].copy_from_slice(&obj.vars.gather(initial));
        obj.initial_forces(&mut x, |_| false);
        // Perturb so that every term is active.
        for (i, v) in x.iter_mut().enumerate() {
            *v += 1e-3 * ((i * 7919 % 13) as f64 - 6.0);
        }
        let mut ga = vec![0.0; x.len()];
        obj.evaluate(&x, Some(&mut ga));
        let mut gn = vec![0.0; x.len()];
        obj.numerical_gradient(&x, &mut gn);
        (ga, gn)
    }

    /// The Gauss-Newton diagonal at the perturbed start of `objective_gradient_check`, the
    /// central second differences of the cost along each variable there, and how many of the
    /// variables are keyframe ones (the rest are force coefficients).
    pub(crate) fn objective_curvature_check(
        problem: &FullDofProblem,
        initial: &Trajectory,
        settings: &FullDofSettings,
    ) -> (Vec<f64>, Vec<f64>, usize) {
        let obj = Objective::new(problem, initial, settings);
        let mut x = vec![0.0; obj.n_vars()];
        x[..obj.vars.len()].copy_from_slice(&obj.vars.gather(initial));
        obj.initial_forces(&mut x, |_| false);
        for (i, v) in x.iter_mut().enumerate() {
            *v += 1e-3 * ((i * 7919 % 13) as f64 - 6.0);
        }
        let analytic = obj.curvature(&x);
        let (c0, _) = obj.evaluate(&x, None);
        let h = 1e-4;
        let numerical = (0..x.len())
            .map(|v| {
                let mut xe = x.clone();
                xe[v] = x[v] + h;
                let cp = obj.evaluate(&xe, None).0;
                xe[v] = x[v] - h;
                let cm = obj.evaluate(&xe, None).0;
                (cp - 2.0 * c0 + cm) / (h * h)
            })
            .collect();
        (analytic, numerical, obj.vars.len())
    }

    /// The number of optimisation variables of the problem.
    pub(crate) fn variable_count(
        problem: &FullDofProblem,
        initial: &Trajectory,
        settings: &FullDofSettings,
    ) -> usize {
        Objective::new(problem, initial, settings).n_vars()
    }
}

#[cfg(test)]
pub(crate) use tests::{objective_curvature_check, objective_gradient_check, variable_count};

#[cfg(test)]
mod standing {
    use super::*;
    use crate::algorithm::forward_kinematics;
    use crate::character::rocketbox::{build_rocketbox, RocketboxOptions};
    use crate::planner::control::unbounded;
    use crate::planner::min_jerk::{min_jerk, KeyPoses, KeyVelocities};

    const URDF: &str = include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf");

    struct Setup {
        model: Model,
        scene: Scene,
        pairs: SelfCollisionPairs,
        points: Vec<BodyPoint>,
        held: Vec<Vec<HeldContact>>,
        skip: Vec<Vec<bool>>,
        initial: Trajectory,
        times: Vec<f64>,
        keys: [usize; 2],
    }

    /// Rocketbox standing on both feet on flat ground (its q = 0 puts the soles at z = 0) with
    /// the pelvis shifted by `offset` (m) from where the URDF puts it.
    fn setup(offset: DVec3) -> Setup {
        setup_sway(offset, offset)
    }

    /// As `setup`, the pelvis moving from `from` to `to` (m, from the URDF's place) in 1 s, the
    /// feet held where q = 0 puts them.
    fn setup_sway(from: DVec3, to: DVec3) -> Setup {
        let model =
            build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
        let nv = model.nv();
        let shifted = |offset: DVec3| {
            let mut q = vec![0.0; nv];
            for (axis, &j) in model.root.translation.iter().enumerate() {
                q[j] += offset[axis];
            }
            q
        };
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &vec![0.0; nv]);
        let mut points = vec![];
        let mut targets = vec![];
        let mut skip_caps = vec![false; model.capsules.len()];
        for (ei, ee) in model.end_effectors.iter().enumerate() {
            if !matches!(
                ee.limb,
                crate::model::Limb::LeftFoot | crate::model::Limb::RightFoot
            ) {
                continue;
            }
            let joint = model.frames[ee.frame].joint;
            for cp in &ee.contact_points {
                let bp = BodyPoint::on_effector(&model, ei, *cp);
                targets.push(data.omi[bp.joint].transform_point3(bp.local));
                points.push(bp);
            }
            for (ci, c) in model.capsules.iter().enumerate() {
                if c.joint == joint {
                    skip_caps[ci] = true;
                }
            }
        }
        let held_all: Vec<HeldContact> = targets
            .iter()
            .enumerate()
            .map(|(i, t)| HeldContact {
                point: i,
                target: *t,
                normal: DVec3::Z,
                grip: false,
            })
            .collect();
        let poses = [shifted(from), shifted(to)].concat();
        let initial = min_jerk(
            &KeyPoses {
                nv,
                poses: &poses,
                durations: &[1.0],
                free: None,
            },
            2,
            KeyVelocities::Zero,
        )
        .unwrap();
        let l = initial.len();
        let scene = Scene::ground_plane(0.0).unwrap();
        let pairs = SelfCollisionPairs::new(&model);
        Setup {
            pairs,
            scene,
            points,
            held: vec![held_all; l - 1],
            skip: vec![skip_caps; l - 1],
            times: initial.frame_times(11),
            keys: [0, l - 1],
            initial,
            model,
        }
    }

    fn problem(s: &Setup) -> FullDofProblem<'_> {
        FullDofProblem {
            model: &s.model,
            scene: &s.scene,
            pairs: &s.pairs,
            points: &s.points,
            held: &s.held,
            skip_scene: &s.skip,
            key_keyframes: &s.keys,
            sample_times: &s.times,
            fixed_keyframes: &[],
            kept_forces: None,
            warm_guess: None,
            previous: None,
        }
    }

    #[test]
    fn analytic_gradient_matches_the_papers_numerical_one() {
        let s = setup(DVec3::new(0.03, -0.02, -0.01));
        // The rest pose sits on the lower bound (0) of the elbows' flexion range, where the
        // range term has a kink that central differences straddle; its own test below checks it.
        let settings = FullDofSettings {
            position_limit_weight: 0.0,
            ..FullDofSettings::default()
        };
        let (ga, gn) = objective_gradient_check(&problem(&s), &s.initial, &settings);
        let (scale, worst) = assert_gradient_matches(&ga, &gn, 1e-3, 1e-3);
        eprintln!(
            "worst relative gradient error {worst:.2e} of {} variables (scale {scale:.3e})",
            ga.len()
        );
    }

    /// Asserts that every entry of the analytic gradient `ga` is within `tol` of the numerical
    /// `gn`, relative to the entry's size plus `floor` × the largest; returns that largest and
    /// the worst relative error.
    #[track_caller]
    fn assert_gradient_matches(ga: &[f64], gn: &[f64], floor: f64, tol: f64) -> (f64, f64) {
        let scale = gn.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = (0.0, 0);
        for (i, (a, n)) in ga.iter().zip(gn).enumerate() {
            let e = (a - n).abs() / (floor * scale + n.abs());
            if e > worst.0 {
                worst = (e, i);
            }
        }
        assert!(
            worst.0 < tol,
            "variable {}: analytic {} vs numerical {} (scale {scale})",
            worst.1,
            ga[worst.1],
            gn[worst.1]
        );
        (scale, worst.0)
    }

    /// The held points' velocity term, alone, on a trajectory whose every joint moves (random
    /// keyframe positions and velocities), so that both parts of ∂v_p/∂q (subspaces turning,
    /// the point moving) are exercised.
    #[test]
    fn the_held_point_velocity_term_has_the_gradient_of_its_cost() {
        let mut s = setup_sway(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.05, 0.02, -0.01));
        let mut rng = crate::rng::SplitMix64::new(7);
        let mut noise = vec![0.0; s.initial.q.len()];
        rng.fill(&mut noise, 0.1);
        for (q, n) in s.initial.q.iter_mut().zip(&noise) {
            *q += n;
        }
        rng.fill(&mut s.initial.qd, 0.5);
        let only = FullDofSettings {
            balance_weight: 0.0,
            torque_weight: 0.0,
            torque_limit_weight: 0.0,
            position_limit_weight: 0.0,
            slip_weight: 0.0,
            hold_velocity_weight: 1.0,
            collision_weight: 0.0,
            acceleration_weight: 0.0,
            deviation_weight: 0.0,
            key_pose_weight: 0.0,
            free_end_velocities: true,
            ..FullDofSettings::default()
        };
        let (ga, gn) = objective_gradient_check(&problem(&s), &s.initial, &only);
        let (scale, _) = assert_gradient_matches(&ga, &gn, 1e-4, 1e-4);
        assert!(scale > 1e-2, "the held points move: {scale}");
    }

    #[test]
    fn the_joint_range_term_has_the_gradient_of_its_cost() {
        // Ranges that exclude the pose (0) on both sides: the samples pay for the excess.
        let mut s = setup(DVec3::new(0.03, -0.02, -0.01));
        let movable: Vec<usize> = (0..s.model.nv())
            .filter(|&j| s.model.joints[j].limits.lower.is_finite())
            .take(4)
            .collect();
        assert_eq!(movable.len(), 4);
        for (i, &j) in movable.iter().enumerate() {
            let l = &mut s.model.joints[j].limits;
            (l.lower, l.upper) = if i % 2 == 0 {
                (0.05, 0.5)
            } else {
                (-0.5, -0.02)
            };
        }
        let only = FullDofSettings {
            balance_weight: 0.0,
            torque_weight: 0.0,
            torque_limit_weight: 0.0,
            slip_weight: 0.0,
            collision_weight: 0.0,
            acceleration_weight: 0.0,
            deviation_weight: 0.0,
            ..FullDofSettings::default()
        };
        let (ga, gn) = objective_gradient_check(&problem(&s), &s.initial, &only);
        let scale = gn.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1.0, "the excess costs something: {scale}");
        for (i, (a, n)) in ga.iter().zip(&gn).enumerate() {
            assert!(
                (a - n).abs() <= 1e-4 * scale + 1e-6 * n.abs(),
                "variable {i}: analytic {a} vs numerical {n}"
            );
        }
    }

    /// The force coefficients enter the balance residual and the torques linearly, so the
    /// Gauss-Newton diagonal is their cost's exact second derivative (torque limits off: their
    /// penalty has a kink).
    #[test]
    fn the_curvature_along_the_forces_is_the_second_derivative_of_the_cost() {
        let s = setup(DVec3::new(0.03, -0.02, -0.01));
        let settings = FullDofSettings {
            position_limit_weight: 0.0,
            torque_limit_weight: 0.0,
            ..FullDofSettings::default()
        };
        let (da, dn, nk) = objective_curvature_check(&problem(&s), &s.initial, &settings);
        assert!(da.len() > nk, "there are force coefficients");
        let scale = dn[nk..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1.0, "the forces bend the cost: {scale}");
        for v in nk..da.len() {
            assert!(
                (da[v] - dn[v]).abs() <= 1e-4 * scale + 1e-3 * dn[v].abs(),
                "coefficient {}: Gauss-Newton {} vs second difference {}",
                v - nk,
                da[v],
                dn[v]
            );
        }
    }

    /// With only the terms that are squares of linear functions of the keyframes (accelerations,
    /// the pull towards the reference, joints beyond their ranges), the diagonal is exact for
    /// every variable.
    #[test]
    fn the_curvature_of_the_linear_least_squares_terms_is_exact() {
        let mut s = setup(DVec3::new(0.03, -0.02, -0.01));
        // Ranges well away from the pose, so every sample pays and none crosses a kink.
        for j in 6..s.model.nv() {
            let l = &mut s.model.joints[j].limits;
            if l.lower.is_finite() {
                (l.lower, l.upper) = if j % 2 == 0 { (0.2, 0.5) } else { (-0.5, -0.2) };
            }
        }
        let settings = FullDofSettings {
            balance_weight: 0.0,
            torque_weight: 0.0,
            torque_limit_weight: 0.0,
            slip_weight: 0.0,
            collision_weight: 0.0,
            acceleration_weight: 1e-2,
            ..FullDofSettings::default()
        };
        let (da, dn, nk) = objective_curvature_check(&problem(&s), &s.initial, &settings);
        let scale = dn[..nk].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1.0, "the range term bends the cost: {scale}");
        for v in 0..nk {
            assert!(
                (da[v] - dn[v]).abs() <= 1e-5 * scale + 1e-4 * dn[v].abs(),
                "variable {v}: Gauss-Newton {} vs second difference {}",
                da[v],
                dn[v]
            );
        }
    }

    #[test]
    fn the_gradient_holds_with_free_end_velocities() {
        let s = setup_sway(DVec3::new(0.0, -0.02, 0.0), DVec3::new(0.01, 0.02, -0.01));
        let settings = FullDofSettings {
            position_limit_weight: 0.0,
            free_end_velocities: true,
            ..FullDofSettings::default()
        };
        let (ga, gn) = objective_gradient_check(&problem(&s), &s.initial, &settings);
        let rest = variable_count(&problem(&s), &s.initial, &FullDofSettings::default());
        assert_eq!(
            ga.len(),
            rest + 2 * s.model.nv(),
            "both end velocities are variables"
        );
        let scale = gn.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (a, n)) in ga.iter().zip(&gn).enumerate() {
            assert!(
                (a - n).abs() <= 1e-3 * (1e-3 * scale + n.abs()),
                "variable {i}: analytic {a} vs numerical {n}"
            );
        }
    }

    #[test]
    fn a_sway_starts_and_ends_at_rest_unless_the_end_velocities_are_free() {
        // The pelvis sways 4 cm to the left over the held feet in 1 s.
        let s = setup_sway(DVec3::new(0.0, -0.02, 0.0), DVec3::new(0.0, 0.02, 0.0));
        let nv = s.model.nv();
        let y = s.model.root.translation[1];
        let plan = |free_end_velocities| {
            let settings = FullDofSettings {
                free_end_velocities,
                ..FullDofSettings::default()
            };
            unbounded(|c| full_dof(&problem(&s), &s.initial, &settings, c))
        };
        let (rest, free) = (plan(false), plan(true));
        let l = s.initial.len();
        let end_speed = |r: &FullDofResult| [r.trajectory.qd[y], r.trajectory.qd[(l - 1) * nv + y]];
        let ends = |r: &FullDofResult| -> Vec<f64> {
            [&r.trajectory.qd[..nv], &r.trajectory.qd[(l - 1) * nv..]].concat()
        };
        assert!(
            ends(&rest).iter().all(|v| *v == 0.0),
            "at rest: {:?}",
            end_speed(&rest)
        );
        for r in [&rest, &free] {
            assert!(
                r.stats.max_force_residual < 0.01 && r.stats.max_slip < 0.002,
                "{:?}",
                r.stats
            );
        }
        // Free, the pelvis is still moving left when the motion starts and ends.
        let [a, b] = end_speed(&free);
        assert!(a > 0.002 && b > 0.002, "end speeds {a} {b} m/s");
    }

    #[test]
    fn feet_that_grip_hold_the_body_from_a_surface_that_can_only_pull() {
        // The soles held against the underside of a ceiling (normal −z, into the character):
        // pushing contacts push the body down, a grip holds it up.
        let mut s = setup(DVec3::ZERO);
        let plan = |s: &mut Setup, grip: bool| {
            for h in s.held.iter_mut().flatten() {
                (h.normal, h.grip) = (-DVec3::Z, grip);
            }
            unbounded(|c| full_dof(&problem(s), &s.initial, &FullDofSettings::default(), c))
        };
        let push = plan(&mut s, false);
        assert!(push.stats.max_force_residual > 0.5, "{:?}", push.stats);
        let grip = plan(&mut s, true);
        assert!(grip.stats.max_force_residual < 0.01, "{:?}", grip.stats);
        let weight = s.model.total_mass() * 9.81;
        let fz: f64 = grip.forces.at(0, 0.5).map(|f| f.z).sum();
        assert!(
            (fz - weight).abs() < 0.02 * weight,
            "the grips carry {fz} N of {weight} N"
        );
        // The metrics take the pulling forces for what they are: fine from a grip, a violation
        // from a pushing contact.
        use crate::planner::metrics::{measure, ForceSource, MetricsProblem};
        let pulls = |s: &Setup| {
            let mp = MetricsProblem {
                model: &s.model,
                scene: &s.scene,
                pairs: &s.pairs,
                points: &s.points,
                held: &s.held,
                skip_scene: &s.skip,
                friction: 0.8,
                torque_margin: FullDofSettings::default().torque_margin,
            };
            measure(
                &mp,
                &grip.trajectory,
                &s.times,
                ForceSource::Planned(&grip.forces),
            )
            .summary
            .pull_violations
        };
        assert_eq!(pulls(&s), 0);
        for h in s.held.iter_mut().flatten() {
            h.grip = false;
        }
        assert!(pulls(&s) > 0);
    }

    #[test]
    fn standing_still_balances_with_forces_that_carry_the_weight() {
        // Start with the pelvis 4 cm forward: the optimiser must bring the centre of mass back
        // over the feet (or find forces for it) until the residual vanishes.
        let s = setup(DVec3::new(0.04, 0.0, 0.0));
        for precondition in [false, true] {
            let settings = FullDofSettings {
                precondition,
                ..FullDofSettings::default()
            };
            standing_still_balances(&s, &settings);
        }
    }

    #[test]
    fn phase_3_starts_from_a_warm_guess_only_when_it_costs_less() {
        // The pelvis 4 cm forward; phase 3 balances it. Started again with that result (and its
        // forces) as the guess, it takes the guess and is done at once; with a guess that puts
        // the pelvis 20 cm forward it keeps the initial trajectory.
        let s = setup(DVec3::new(0.04, 0.0, 0.0));
        let settings = FullDofSettings::default();
        let first = unbounded(|c| full_dof(&problem(&s), &s.initial, &settings, c));
        assert!(!first.from_warm_guess);
        let run = |guess: &Trajectory| {
            let p = FullDofProblem {
                warm_guess: Some(guess),
                previous: None,
                kept_forces: Some(&first.coefficients),
                ..problem(&s)
            };
            unbounded(|c| full_dof(&p, &s.initial, &settings, c))
        };
        let again = run(&first.trajectory);
        assert!(again.from_warm_guess);
        assert!(
            again.report.iterations < first.report.iterations / 4,
            "{:?} against {:?}",
            again.report,
            first.report
        );
        assert!(again.stats.max_force_residual <= settings.stop_force_residual);
        let mut far = s.initial.clone();
        let x = s.model.root.translation[0];
        for k in 0..far.len() {
            far.q[k * far.nv + x] += 0.2;
        }
        assert!(!run(&far).from_warm_guess);
    }

    #[test]
    fn a_re_plan_stops_once_it_is_as_good_as_the_previous_plan_was() {
        // Bars no plan reaches (a zero residual), no stall watch: the first plan runs all its
        // iterations. A re-plan from it, told it is the previous plan, is as good after its
        // first iteration and stops there; told nothing of it, it runs them all again.
        let s = setup(DVec3::new(0.04, 0.0, 0.0));
        let settings = FullDofSettings {
            stop_force_residual: 0.0,
            stop_slip: 0.0,
            stop_penetration: 0.0,
            stall_window: 0,
            max_iterations: 30,
            ..FullDofSettings::default()
        };
        let first = unbounded(|c| full_dof(&problem(&s), &s.initial, &settings, c));
        assert_eq!(first.report.iterations, 30, "{:?}", first.report);
        let run = |previous| {
            let p = FullDofProblem {
                warm_guess: Some(&first.trajectory),
                previous,
                kept_forces: Some(&first.coefficients),
                ..problem(&s)
            };
            unbounded(|c| full_dof(&p, &s.initial, &settings, c))
        };
        let again = run(Some(&first.trajectory));
        assert!(again.from_warm_guess);
        assert_eq!(again.early_stop, Some(EarlyStop::Reached));
        assert_eq!(again.report.iterations, 1, "{:?}", again.report);
        let (a, b) = (again.stats, first.stats);
        assert!(
            a.max_force_residual <= b.max_force_residual,
            "{a:?} against {b:?}"
        );
        assert!(a.max_slip <= b.max_slip && a.max_penetration <= b.max_penetration);
        let blind = run(None);
        assert_eq!(blind.early_stop, None);
        assert_eq!(blind.report.iterations, 30, "{:?}", blind.report);
    }

    #[test]
    fn a_run_stopped_inside_an_evaluation_keeps_its_last_iterate_and_that_iterates_stats() {
        use crate::optim::lbfgsb::Stop;
        use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
        let s = setup(DVec3::new(0.04, 0.0, 0.0));
        let settings = FullDofSettings {
            stall_window: 0,
            stop_force_residual: 0.0,
            ..FullDofSettings::default()
        };
        // A clock that ticks once per question: the run is asked once per interval task of an
        // evaluation, twice around each evaluation and once per iteration, so its deadline
        // falls inside an evaluation's tasks, after some iterations.
        let ticks = AtomicUsize::new(0);
        let now = || ticks.fetch_add(1, Ordering::Relaxed) as f64;
        let cancel = AtomicBool::new(false);
        let progress = |_: Progress| {};
        let control = Control {
            now: &now,
            deadline_ms: 200.5,
            cancel: &cancel,
            progress: &progress,
        };
        let stopped = full_dof(&problem(&s), &s.initial, &settings, &control);
        let k = stopped.report.iterations;
        assert_eq!(
            stopped.report.stop,
            Stop::Interrupted,
            "{:?}",
            stopped.report
        );
        assert!(k > 0, "{:?}", stopped.report);
        // The same run told to do k iterations ends where the stopped one did.
        let capped = FullDofSettings {
            max_iterations: k,
            ..settings
        };
        let done = unbounded(|c| full_dof(&problem(&s), &s.initial, &capped, c));
        assert_eq!(done.report.stop, Stop::MaxIterations);
        assert_eq!(done.trajectory.q, stopped.trajectory.q);
        assert_eq!(done.trajectory.qd, stopped.trajectory.qd);
        assert_eq!(done.coefficients, stopped.coefficients);
        assert_eq!(done.stats, stopped.stats);
        // The stats kept from the optimiser's evaluation are those of the result.
        let p = problem(&s);
        let obj = Objective::new(&p, &s.initial, &settings);
        let mut x = vec![0.0; obj.n_vars()];
        x[..obj.vars.len()].copy_from_slice(&obj.vars.gather(&stopped.trajectory));
        obj.copy_forces(&stopped.coefficients, &mut x, |_| true);
        let (_, fresh) = obj.evaluate(&x, None);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
        for (a, b) in [
            (fresh.max_force_residual, stopped.stats.max_force_residual),
            (fresh.max_slip, stopped.stats.max_slip),
            (fresh.balance, stopped.stats.balance),
            (fresh.torque, stopped.stats.torque),
        ] {
            assert!(close(a, b), "{fresh:?} against {:?}", stopped.stats);
        }
    }

    fn standing_still_balances(s: &Setup, settings: &FullDofSettings) {
        let r = unbounded(|c| full_dof(&problem(s), &s.initial, settings, c));
        eprintln!("{:?}\n{:?}", r.stats, r.report);
        assert!(
            r.stats.max_force_residual < 0.005,
            "{:?} {:?}",
            r.stats,
            r.report
        );
        assert!(r.stats.max_slip < 0.002, "{:?}", r.stats);
        let weight = s.model.total_mass() * 9.81;
        for k in 0..r.forces.start.len() {
            let fz: f64 = r.forces.at(k, 0.5).map(|f| f.z).sum();
            assert!(
                (fz - weight).abs() < 0.01 * weight,
                "interval {k}: feet carry {fz} N of {weight} N"
            );
            for f in r.forces.at(k, 0.5) {
                assert!(f.z >= 0.0 && f.truncate().length() <= 0.8 * f.z + 1e-9);
            }
        }
    }
}
