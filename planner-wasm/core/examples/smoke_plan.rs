use poise_core::algorithm::forward_kinematics;
use poise_core::data::Data;
use poise_core::planner::control::{Control, Progress};
use poise_core::planner::plan::{plan_repaired, PlanInput};
use poise_core::planner::problem::{ContactTarget, RepairedPose};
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
    let model = &sc.model;
    let mut data = Data::new(model);
    let poses: Vec<RepairedPose> = sc
        .poses
        .iter()
        .map(|p| {
            forward_kinematics(model, &mut data, &p.q);
            let contacts = p
                .contacts
                .iter()
                .filter(|c| c.active == Some(true))
                .filter_map(|c| {
                    let (ei, ee) = model
                        .end_effectors
                        .iter()
                        .enumerate()
                        .find(|(_, e)| e.limb == c.limb)?;
                    let fr = &model.frames[ee.frame];
                    let points = ee
                        .contact_points
                        .iter()
                        .map(|cp| {
                            data.omi[fr.joint].transform_point3(fr.placement.transform_point3(*cp))
                        })
                        .collect();
                    Some(ContactTarget {
                        limb: c.limb,
                        effector: ei,
                        points,
                        normal: glam::DVec3::Z,
                    })
                })
                .collect();
            RepairedPose {
                q: p.q.clone(),
                contacts,
            }
        })
        .collect();
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let cancel = AtomicBool::new(false);
    let progress = |p: Progress| {
        if p.phase == "phase3" && p.iteration % 20 == 0 {
            eprintln!("{} it {} {:?}", p.phase, p.iteration, p.costs);
        }
    };
    let control = Control {
        now: &now,
        deadline_ms: 1e9,
        cancel: &cancel,
        progress: &progress,
    };
    let out = plan_repaired(
        &PlanInput {
            model,
            scene: &sc.scene,
            poses: &poses,
            durations: &sc.durations,
            frames: spec.frames,
            params: &spec.params,
        },
        &control,
    )
    .unwrap();
    println!("{:?}", out.timings);
    println!(
        "m={} l={} phase3 its {} stop {}",
        out.inserted_per_segment, out.keyframes, out.phase3_iterations, out.phase3_stop
    );
    println!("initial {:?}", out.initial.summary);
    println!("cf      {:?}", out.collision_free.summary);
    println!("final   {:?}", out.final_.summary);
    println!("ms/frame {:.2}", out.timings.total_ms / spec.frames as f64);
}
