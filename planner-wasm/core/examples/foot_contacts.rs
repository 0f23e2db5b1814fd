//! Prints the foot contacts detected in a BVH clip, its double-support frames, and the pairs of
//! them between which one foot steps while the other stays (how the walk scenarios' key frames
//! 233 and 288 of CMU 131_02 were chosen):
//! `cargo run -p poise-core --example foot_contacts -- public/mocap/131_02.bvh`.
use poise_core::character::from_bvh::{build_from_bvh, bvh_frame_to_q, BvhOptions};
use poise_core::io::bvh::parse_bvh;
use poise_core::planner::contact_detection::{detect_contacts, DetectionSettings};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "public/mocap/131_02.bvh".into());
    let text = std::fs::read_to_string(&path).expect("read the BVH file");
    let bvh = parse_bvh(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let ch = build_from_bvh(&bvh, &path, &BvhOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let qs: Vec<Vec<f64>> = (0..bvh.frames.len())
        .map(|f| bvh_frame_to_q(&ch, &bvh, f).unwrap())
        .collect();
    let det = detect_contacts(
        &ch.model,
        &qs,
        bvh.frame_time,
        &DetectionSettings::default(),
    );
    println!(
        "ground z = {:.3} m, {} frames at {:.4} s",
        det.ground_z,
        qs.len(),
        bvh.frame_time
    );
    for t in &det.tracks {
        let mut runs = vec![];
        let mut start = None;
        for (f, d) in t.down.iter().enumerate() {
            match (d, start) {
                (true, None) => start = Some(f),
                (false, Some(s)) => {
                    runs.push((s, f - 1));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            runs.push((s, t.down.len() - 1));
        }
        println!("{:?}: down in {:?}", t.limb, runs);
    }
    let ds = det.double_support();
    let mut runs: Vec<(usize, usize)> = vec![];
    for &f in &ds {
        match runs.last_mut() {
            Some(r) if r.1 + 1 == f => r.1 = f,
            _ => runs.push((f, f)),
        }
    }
    println!("double support: {} frames in runs {:?}", ds.len(), runs);
    steps(&ch.model, &qs, &ds);
}

/// Pairs of double-support frames (a, b) between which one foot stays (< 1.5 cm) and the other
/// steps (> 20 cm), printed for choosing the key frames of a walking scenario.
fn steps(model: &poise_core::Model, qs: &[Vec<f64>], ds: &[usize]) {
    use poise_core::algorithm::forward_kinematics;
    let mut data = poise_core::data::Data::new(model);
    let centre = |data: &mut poise_core::data::Data, q: &[f64], e: usize| {
        forward_kinematics(model, data, q);
        let ee = &model.end_effectors[e];
        let fr = &model.frames[ee.frame];
        data.omi[fr.joint].transform_point3(fr.placement.translation)
    };
    let feet: Vec<usize> = (0..model.end_effectors.len())
        .filter(|&e| {
            matches!(
                model.end_effectors[e].limb,
                poise_core::model::Limb::LeftFoot | poise_core::model::Limb::RightFoot
            )
        })
        .collect();
    for &a in ds.iter().step_by(4) {
        for &b in ds.iter().filter(|&&b| b > a + 50 && b < a + 160).step_by(4) {
            let d: Vec<f64> = feet
                .iter()
                .map(|&e| centre(&mut data, &qs[a], e).distance(centre(&mut data, &qs[b], e)))
                .collect();
            if d.iter().any(|x| *x < 0.015) && d.iter().any(|x| *x > 0.2) {
                println!(
                    "step {a} -> {b}: foot moves {:?}",
                    d.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>()
                );
            }
        }
    }
}
