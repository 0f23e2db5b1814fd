//! Plans one built-in scenario natively and prints timings and quality:
//! `cargo run --release -p poise-core --features parallel --example smoke_plan -- climb`.
use poise_core::planner::control::{Control, Progress};
use poise_core::planner::pipeline::plan_scenario;
use poise_core::scenario::{load_scenario, parse_scenario};
use std::sync::atomic::AtomicBool;

fn main() {
    let name = std::env::args().nth(1).unwrap_or("climb".into());
    let dir = std::path::Path::new("public/scenarios");
    let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
    let spec = parse_scenario(&text, &name).unwrap();
    let sc = load_scenario(&spec, &|p: &str| {
        std::fs::read(dir.join(p)).map_err(|e| poise_core::Error::new(p, "", e.to_string()))
    })
    .unwrap();
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let cancel = AtomicBool::new(false);
    let progress = |p: Progress| {
        if p.phase == "phase3" && p.iteration.is_multiple_of(50) {
            eprintln!("{} it {} {:?}", p.phase, p.iteration, p.costs);
        }
    };
    let control = Control {
        now: &now,
        deadline_ms: 1e9,
        cancel: &cancel,
        progress: &progress,
    };
    let plan = plan_scenario(&sc, &spec.params, &control).unwrap_or_else(|e| panic!("{e}"));
    let out = &plan.output;
    if std::env::var("SEGMENTS").is_ok() {
        per_segment(out, &sc.durations, &plan.repaired);
    }
    if std::env::var("JUMPS").is_ok() {
        pose_jumps(&sc.model, &plan.repaired);
    }
    for w in plan.repaired.windows(2) {
        for a in &w[0].contacts {
            if let Some(b) = w[1].contacts.iter().find(|b| b.limb == a.limb) {
                let ca: glam::DVec3 = a.points.iter().copied().sum::<glam::DVec3>() / 4.0;
                let cb: glam::DVec3 = b.points.iter().copied().sum::<glam::DVec3>() / 4.0;
                print!("{:?} moves {:.3} m; ", a.limb, ca.distance(cb));
            }
        }
        println!();
    }
    for r in &plan.repair {
        let c: Vec<String> = r
            .contacts
            .iter()
            .map(|c| {
                format!(
                    "{:?}:{}{}",
                    c.limb,
                    if c.active { "on" } else { "off" },
                    c.note
                        .as_deref()
                        .map(|n| format!(" ({n})"))
                        .unwrap_or_default()
                )
            })
            .collect();
        println!(
            "pose {}: {} pen {:.3}->{:.3} {:?}",
            r.pose,
            c.join(", "),
            r.penetration_before_m,
            r.penetration_after_m,
            r.warnings
        );
    }
    println!("repair {:.0} ms, {:?}", plan.repair_ms, out.timings);
    println!(
        "m={} l={} phase3 its {} stop {}",
        out.inserted_per_segment, out.keyframes, out.phase3_iterations, out.phase3_stop
    );
    println!("initial {:?}", out.initial.summary);
    println!("cf      {:?}", out.collision_free.summary);
    println!("final   {:?}", out.final_.summary);
    println!("ms/frame {:.2}", out.timings.total_ms / spec.frames as f64);
    worst(
        "initial slip",
        &out.initial.per_frame.contact_slip_m,
        &out.times,
    );
    worst(
        "final slip",
        &out.final_.per_frame.contact_slip_m,
        &out.times,
    );
    worst(
        "final force residual",
        &out.final_.per_frame.force_residual_pct_weight,
        &out.times,
    );
    worst(
        "final penetration",
        &out.final_.per_frame.penetration_m,
        &out.times,
    );
    worst(
        "final self penetration",
        &out.final_.per_frame.self_penetration_m,
        &out.times,
    );
}

#[allow(dead_code)]
fn worst(name: &str, v: &[f64], t: &[f64]) {
    let (i, x) = v
        .iter()
        .enumerate()
        .fold((0, 0.0), |a, (i, x)| if *x > a.1 { (i, *x) } else { a });
    println!("{name}: worst {x:.4} at frame {i} (t = {:.3})", t[i]);
}

#[allow(dead_code)]
fn pose_jumps(model: &poise_core::Model, poses: &[poise_core::planner::problem::RepairedPose]) {
    for (j, w) in poses.windows(2).enumerate() {
        let mut d: Vec<(f64, &str)> = (0..model.nv())
            .map(|c| ((w[1].q[c] - w[0].q[c]).abs(), model.joints[c].name.as_str()))
            .collect();
        d.sort_by(|a, b| b.0.total_cmp(&a.0));
        println!("segment {j}: {:?}", &d[..3]);
    }
}

#[allow(dead_code)]
fn per_segment(
    out: &poise_core::planner::plan::PlanOutput,
    durations: &[f64],
    repaired: &[poise_core::planner::problem::RepairedPose],
) {
    let mut t0 = 0.0;
    for (j, d) in durations.iter().enumerate() {
        let idx: Vec<usize> = (0..out.times.len())
            .filter(|&f| out.times[f] >= t0 && out.times[f] <= t0 + d)
            .collect();
        let m = idx
            .iter()
            .map(|&f| out.final_.per_frame.force_residual_pct_weight[f])
            .fold(0.0, f64::max);
        let i = idx
            .iter()
            .map(|&f| out.initial.per_frame.force_residual_pct_weight[f])
            .fold(0.0, f64::max);
        let held: Vec<String> = repaired[j]
            .contacts
            .iter()
            .filter(|a| {
                repaired[j + 1]
                    .contacts
                    .iter()
                    .any(|b| b.effector == a.effector && b.points[0].distance(a.points[0]) < 0.02)
            })
            .map(|a| format!("{:?}", a.limb))
            .collect();
        println!("segment {j}: residual initial {i:.1}% final {m:.1}%  held {held:?}");
        t0 += d;
    }
}
