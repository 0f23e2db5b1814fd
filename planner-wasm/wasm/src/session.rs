//! A planning session in the browser: a loaded scenario, its key poses, and a plan job.
//!
//! Boundary contract (see ARCHITECTURE.md): everything crosses as JSON strings or freshly
//! allocated typed arrays (copies); no view into wasm memory escapes. In the threaded build a
//! plan runs on the rayon pool (`start`) while the worker polls `poll()` for progress and can
//! `cancel()`; in the single-threaded build `start` plans to the end before it returns.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use js_sys::{Float64Array, Object, Reflect, Uint32Array, Uint8Array};
use poise_core::algorithm::kinematics::{forward_kinematics, frame_placement};
use poise_core::data::Data;
use poise_core::io::result_json::{result_json, RunMeta};
use poise_core::io::{
    motion_bvh::motion_bvh, motion_csv::motion_csv, motion_glb::motion_glb,
    motion_json::motion_json, urdf_export::export_urdf,
};
use poise_core::model::Limb;
use poise_core::planner::control::{Control, Progress};
use poise_core::planner::display::{
    character_value, display_frames, motion_arrays, scene_display, snapshot_arrays, MotionArrays,
    MotionMetrics,
};
use poise_core::planner::metrics::{pose_penetrations, FrameContacts};
use poise_core::planner::params::{PlanParams, Solver};
use poise_core::planner::pipeline::{plan_scenario_warm, ScenarioPlan};
use poise_core::planner::plan::{Snapshot, WarmStart};
use poise_core::planner::pose_drag::{drag_holding, DragHandle};
use poise_core::planner::problem::{KeyPose, LimbContact, PoseRepair};
use poise_core::planner::repair::repair;
use poise_core::planner::static_balance::static_balance;
use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario};
use poise_core::Error;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

fn js_err(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

fn set(o: &Object, k: &str, v: &JsValue) {
    let _ = Reflect::set(o, &JsValue::from_str(k), v);
}

/// The files a scenario needs, relative to the scenario file.
#[wasm_bindgen(js_name = scenarioFiles)]
pub fn scenario_files(scenario_json: &str, name: &str) -> Result<Vec<String>, JsError> {
    let spec = parse_scenario(scenario_json, name).map_err(js_err)?;
    Ok(spec.files())
}

/// A key pose as the page edits it.
#[derive(Serialize, Deserialize)]
struct PageKeyPose {
    q: Vec<f64>,
    contacts: Vec<PageContact>,
    /// Seconds to the next key pose (ignored on the last).
    duration: f64,
}

#[derive(Serialize, Deserialize)]
struct PageContact {
    limb: Limb,
    /// `null`: detect. `keyPoses` never returns `null`: it reports what detection decided, with
    /// `detected: true`.
    active: Option<bool>,
    position: Option<[f64; 3]>,
    /// True when the input did not state this contact and `active` is what detection found
    /// (output only; on input, send `active: null` to have it detected again).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    detected: bool,
}

/// Fraction of the body weight the static-balance residual may reach (1 %).
const BALANCE_TOLERANCE: f64 = 0.01;

impl PageContact {
    /// The planner's view of the contact (`null` active: detect).
    fn to_core(&self) -> LimbContact {
        LimbContact {
            limb: self.limb,
            active: self.active,
            stated: self.position.map(Into::into),
        }
    }
}

struct Job {
    /// When `start` was called (`Date.now()`, ms).
    started_at: f64,
    /// The parameters the plan runs with.
    params: PlanParams,
    cancel: AtomicBool,
    /// When `cancel` was first called (`Date.now()`, ms).
    cancelled_at: Mutex<Option<f64>>,
    progress: Mutex<Option<Progress>>,
    /// The plan's outcome and when it returned (`Date.now()`, ms): with `cancelled_at`, the
    /// planner's own stop time, `cancel_to_return_ms` in `finish`'s JSON.
    result: Mutex<Option<(Result<ScenarioPlan, Error>, f64)>>,
}

/// A loaded scenario and the state of its planning.
#[wasm_bindgen]
pub struct Session {
    sc: Arc<LoadedScenario>,
    job: Option<Arc<Job>>,
    last: Option<ScenarioPlan>,
    /// result.json of `last`.
    last_result: String,
    /// The parameters `last` was planned with.
    last_params: PlanParams,
    /// The parameters of the pose checks and drags (`setParams`), and of the last `start`.
    params: PlanParams,
    /// The last finished (not cancelled) plan as a warm start, with its parameters (JSON): the
    /// next plan with the same parameters keeps the segments an edit did not touch.
    warm: Option<(String, Arc<WarmStart>)>,
}

#[wasm_bindgen]
impl Session {
    /// Loads a scenario from its JSON text and the files it names (`paths[i]` ↔ `blobs[i]`).
    #[wasm_bindgen(constructor)]
    pub fn new(
        scenario_json: &str,
        name: &str,
        paths: Vec<String>,
        blobs: Vec<Uint8Array>,
    ) -> Result<Session, JsError> {
        let spec = parse_scenario(scenario_json, name).map_err(js_err)?;
        let files: Vec<(String, Vec<u8>)> = paths
            .into_iter()
            .zip(blobs.iter().map(|b| b.to_vec()))
            .collect();
        let read = |p: &str| -> Result<Vec<u8>, Error> {
            files
                .iter()
                .find(|(n, _)| n == p)
                .map(|(_, b)| b.clone())
                .ok_or_else(|| Error::new(p, "", "was not provided"))
        };
        let sc = load_scenario(&spec, &read).map_err(js_err)?;
        let params = spec.params.clone();
        Ok(Session {
            sc: Arc::new(sc),
            job: None,
            last: None,
            last_result: String::new(),
            last_params: params.clone(),
            params,
            warm: None,
        })
    }

    /// The character: name, nv, joint names, parents, mass, capsules, contact points (JSON,
    /// `CharacterInfo` of web/src/planner/motion.ts), `report`: how the character was built
    /// from its file (bone mapping, scale), plain lines, and for a glTF character `skin`: per
    /// joint of the file's skin (skin order) the model joint that drives it and its `offset`
    /// (4 × 4, column-major, model space: bone = world(joint) · offset).
    pub fn character(&self) -> String {
        let mut v = character_value(&self.sc.model);
        v["report"] = serde_json::json!(self.sc.character_report);
        if !self.sc.skin.is_empty() {
            v["skin"] = self
                .sc
                .skin
                .iter()
                .map(|j| {
                    serde_json::json!({
                        "name": j.name,
                        "joint": j.joint,
                        "offset": glam::DMat4::from(j.offset).to_cols_array(),
                    })
                })
                .collect();
        }
        v.to_string()
    }

    /// The key poses (JSON list of `{q, contacts, duration}`). Every limb with an end-effector
    /// is listed: stated contacts as stated, the others with what detection (the repair's rule)
    /// decides for them and `detected: true`.
    #[wasm_bindgen(js_name = keyPoses)]
    pub fn key_poses(&self) -> String {
        let n = self.sc.poses.len();
        let decided = repair(
            &self.sc.model,
            &self.sc.scene,
            &self.sc.poses,
            &self.params.repair,
        )
        .map(|(_, reports)| reports)
        .ok();
        let v: Vec<PageKeyPose> = self
            .sc
            .poses
            .iter()
            .enumerate()
            .map(|(i, p)| PageKeyPose {
                q: p.q.clone(),
                contacts: self.page_contacts(p, decided.as_ref().and_then(|r| r.get(i))),
                duration: if i + 1 < n { self.sc.durations[i] } else { 0.0 },
            })
            .collect();
        serde_json::to_string(&v).unwrap_or_default()
    }

    /// Replaces the key poses (JSON as `keyPoses` returns; an empty `q` keeps the scenario's).
    #[wasm_bindgen(js_name = setKeyPoses)]
    pub fn set_key_poses(&mut self, json: &str) -> Result<(), JsError> {
        let v: Vec<PageKeyPose> =
            serde_json::from_str(json).map_err(|e| JsError::new(&format!("key poses: {e}")))?;
        if v.len() < 2 {
            return Err(JsError::new("a motion needs at least 2 key poses"));
        }
        let nv = self.sc.model.nv();
        let mut poses = vec![];
        for (i, p) in v.iter().enumerate() {
            let q = if p.q.is_empty() {
                self.sc
                    .poses
                    .get(i)
                    .map(|k| k.q.clone())
                    .unwrap_or_else(|| vec![0.0; nv])
            } else {
                p.q.clone()
            };
            if q.len() != nv || q.iter().any(|x| !x.is_finite()) {
                return Err(JsError::new(&format!(
                    "key pose {i}: needs {nv} finite values, got {}",
                    q.len()
                )));
            }
            let contacts = p.contacts.iter().map(PageContact::to_core).collect();
            poses.push(KeyPose { q, contacts });
        }
        let durations: Vec<f64> = v[..v.len() - 1].iter().map(|p| p.duration).collect();
        if let Some((i, d)) = durations
            .iter()
            .enumerate()
            .find(|(_, d)| !(**d > 0.0 && d.is_finite()))
        {
            return Err(JsError::new(&format!(
                "segment {i}: duration must be positive, got {d}"
            )));
        }
        let mut sc = LoadedScenario {
            poses,
            durations,
            reference_motion: vec![],
            ..(*self.sc).clone()
        };
        sc.spec.duration_s = sc.durations.iter().sum();
        self.sc = Arc::new(sc);
        Ok(())
    }

    /// The scene's triangles for display: `{positions: Float64Array (V × 3, m, world z-up),
    /// indices: Uint32Array (T × 3), groundZ: number | null}`. Half-spaces are left out of the
    /// triangles (their display square is 100 m wide); a horizontal one (a floor) is reported as
    /// `groundZ`, the height of its surface (m).
    #[wasm_bindgen(js_name = sceneMesh)]
    pub fn scene_mesh(&self) -> Object {
        let s = scene_display(&self.sc.scene);
        let o = Object::new();
        set(
            &o,
            "positions",
            &Float64Array::from(&s.positions[..]).into(),
        );
        set(&o, "indices", &Uint32Array::from(&s.indices[..]).into());
        set(
            &o,
            "groundZ",
            &s.ground_z.map_or(JsValue::NULL, JsValue::from_f64),
        );
        o
    }

    /// One key pose as a one-frame `Motion` (for showing it before anything is planned).
    /// `pose_json` is one entry as `keyPoses` returns it; an empty `q` is key pose `index` of the
    /// session. Contacts stated active are active; `null` ones are detected as repair would.
    /// The forces are those of the pose's static balance, which the object also carries as
    /// `balance` (the JSON of `poise_core::planner::static_balance::StaticBalance`: `{balanced,
    /// verdict: {kind, limb?}, explanation, weight_n, com, support_polygon, com_margin_m, points:
    /// [{limb, position, normal, force}], force_residual, moment_residual, residual_pct_weight}`,
    /// m, N, N·m, world frame, z up); of the per-frame metrics, the residuals and the
    /// penetrations (`metrics::pose_penetrations`) are measured, the torques left zero.
    #[wasm_bindgen(js_name = poseMotion)]
    pub fn pose_motion(&self, index: usize, pose_json: &str) -> Result<Object, JsError> {
        let (q, active) = self.page_pose(index, pose_json)?;
        let model = &self.sc.model;
        let balance = static_balance(
            model,
            &q,
            &active,
            &self.params.grip_limbs,
            self.params.friction,
            BALANCE_TOLERANCE,
        )
        .map_err(js_err)?;
        let mut forces = balance.points.iter().map(|p| p.force);
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &q);
        let mut fc = FrameContacts::default();
        for ee in &model.end_effectors {
            let m = frame_placement(model, &data, ee.frame);
            let on = active.contains(&ee.limb) && !ee.contact_points.is_empty();
            let n = -(m.matrix3 * ee.normal).normalize_or_zero();
            for cp in &ee.contact_points {
                fc.positions.push(m.transform_point3(*cp));
                fc.forces.push(if on {
                    forces.next().unwrap_or_default()
                } else {
                    glam::DVec3::ZERO
                });
                fc.active.push(on);
                fc.normals.push(if on { n } else { glam::DVec3::ZERO });
                fc.grips
                    .push(on && self.params.grip_limbs.contains(&ee.limb));
            }
        }
        let [scene, limbs, own] = pose_penetrations(model, &self.sc.scene, &q, &active);
        let metrics = MotionMetrics {
            penetration: vec![scene],
            contact_limb_penetration: vec![limbs],
            self_penetration: vec![own],
            force_residual_pct: vec![balance.residual_pct_weight],
            moment_residual: vec![balance.moment_residual.length()],
            ..MotionMetrics::zeros(1)
        };
        let display = display_frames(model, std::slice::from_ref(&q));
        let o = motion_object(&motion_arrays(
            &[0.0],
            &[q],
            display,
            std::slice::from_ref(&fc),
            self.params.friction,
            metrics,
        ));
        let json = serde_json::to_string(&balance).map_err(|e| JsError::new(&e.to_string()))?;
        let parsed = js_sys::JSON::parse(&json).map_err(|_| JsError::new("balance: bad JSON"))?;
        set(&o, "balance", &parsed);
        Ok(o)
    }

    /// Drags `limb`'s contact patch of a key pose (or with `limb` "body", the pelvis) to
    /// `(x, y, z)` (m, world) with the pose's other active contacts held; an active dragged
    /// contact snaps onto the surface under it. `hold` (nv, optional): the configuration whose
    /// contact patches are held, the pose as the drag began, so that the steps of a drag, each
    /// from the last one's result, do not let the held contacts creep (`drag_holding`); empty:
    /// the scenario's key pose `index` (a page pose that has not been edited); absent: the
    /// pose's own. Returns JSON `{q, reached, max_point_error_m, snapped_to, patch_centre}`
    /// (`poise_core::planner::pose_drag::DragResult`).
    #[wasm_bindgen(js_name = dragPose)]
    #[allow(clippy::too_many_arguments)]
    pub fn drag_pose(
        &self,
        index: usize,
        pose_json: &str,
        limb: &str,
        x: f64,
        y: f64,
        z: f64,
        hold: Option<Vec<f64>>,
    ) -> Result<String, JsError> {
        let handle = if limb == "body" {
            DragHandle::Body
        } else {
            DragHandle::Limb(
                serde_json::from_value(serde_json::Value::String(limb.into()))
                    .map_err(|_| JsError::new(&format!("drag: unknown limb \"{limb}\"")))?,
            )
        };
        let (q, active) = self.page_pose(index, pose_json)?;
        let hold = match hold {
            Some(h) if h.is_empty() => self.sc.poses.get(index).map(|k| k.q.clone()),
            h => h,
        };
        let r = drag_holding(
            &self.sc.model,
            &self.sc.scene,
            &q,
            hold.as_deref().unwrap_or(&q),
            handle,
            glam::DVec3::new(x, y, z),
            &active,
            &self.params.repair,
        )
        .map_err(js_err)?;
        serde_json::to_string(&r).map_err(|e| JsError::new(&e.to_string()))
    }

    /// Sets the parameters the pose checks and drags use (the friction of their static
    /// balance): `params_json` is a partial `PlanParams` over the scenario's (`{}` for the
    /// scenario's). A running plan keeps its own; `start` sets them too.
    #[wasm_bindgen(js_name = setParams)]
    pub fn set_params(&mut self, params_json: &str) -> Result<(), JsError> {
        self.params = self.merged_params(params_json)?;
        Ok(())
    }

    /// Starts planning with `params_json` (a partial `PlanParams`; `{}` for the scenario's).
    pub fn start(&mut self, params_json: &str) -> Result<(), JsError> {
        let params = self.merged_params(params_json)?;
        self.params = params.clone();
        let key = serde_json::to_string(&params).unwrap_or_default();
        let warm = self
            .warm
            .as_ref()
            .filter(|(k, _)| *k == key)
            .map(|(_, w)| w.clone());
        let job = Arc::new(Job {
            started_at: js_sys::Date::now(),
            params: params.clone(),
            cancel: AtomicBool::new(false),
            cancelled_at: Mutex::new(None),
            progress: Mutex::new(None),
            result: Mutex::new(None),
        });
        self.job = Some(job.clone());
        let sc = self.sc.clone();
        let run = move || {
            let now = js_sys::Date::now;
            let start = now();
            let progress = |p: Progress| {
                #[cfg(not(feature = "threads"))]
                report_to_page(&p);
                if let Ok(mut slot) = job.progress.lock() {
                    *slot = Some(p);
                }
            };
            let control = Control {
                now: &now,
                deadline_ms: start + params.time_budget_s * 1e3,
                cancel: &job.cancel,
                progress: &progress,
            };
            let r = plan_scenario_warm(&sc, &params, warm.as_deref(), &control);
            // Free what only this run holds before the result is published: once `finish` has
            // it, the session drops its own copy of the previous warm start, and a clone still
            // held here would keep that (about a megabyte) alive on this thread for a moment, so
            // the heap measured right after a plan would now and then count it.
            drop(warm);
            drop(params);
            if let Ok(mut slot) = job.progress.lock() {
                *slot = None;
            }
            if let Ok(mut slot) = job.result.lock() {
                *slot = Some((r, now()));
            }
        };
        #[cfg(feature = "threads")]
        rayon::spawn(run);
        #[cfg(not(feature = "threads"))]
        run();
        Ok(())
    }

    /// Progress of the running plan: JSON `{done, phase, fraction, iteration, costs}`.
    pub fn poll(&mut self) -> String {
        let Some(job) = &self.job else {
            return "{\"done\":true,\"idle\":true}".into();
        };
        let done = job.result.lock().map(|r| r.is_some()).unwrap_or(true);
        let p = job.progress.lock().ok().and_then(|p| p.clone());
        progress_json(done, p.as_ref()).to_string()
    }

    /// Asks the running plan to stop; it returns its best result so far.
    pub fn cancel(&self) {
        if let Some(job) = &self.job {
            if let Ok(mut at) = job.cancelled_at.lock() {
                at.get_or_insert_with(js_sys::Date::now);
            }
            job.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// Takes the finished plan and returns result.json's content (JSON), or throws its error.
    pub fn finish(&mut self) -> Result<String, JsError> {
        let job = self
            .job
            .take()
            .ok_or_else(|| JsError::new("no plan was started"))?;
        let (r, returned_at) = job
            .result
            .lock()
            .ok()
            .and_then(|mut r| r.take())
            .ok_or_else(|| JsError::new("the plan has not finished"))?;
        let plan = r.map_err(js_err)?;
        let params = job.params.clone();
        let meta = RunMeta {
            scenario: &self.sc.spec.name,
            solver: match params.solver {
                Solver::Fast => "fast",
                Solver::Paper => "paper",
            },
            threads: poise_core::thread_count(),
            seed: params.seed,
            dof: self.sc.model.nv(),
        };
        let mut value = result_json(&meta, &plan.output, &plan.repair);
        if let Some(o) = value.as_object_mut() {
            // The plan's plain-language findings, when result_json does not carry them itself.
            o.entry("diagnostics")
                .or_insert_with(|| serde_json::json!(plan.output.diagnostics));
            // The input repair's time and the whole run's, from start to result (ms), as
            // `poise plan` writes them.
            o.insert("repair_ms".into(), serde_json::json!(plan.repair_ms));
            o.insert(
                "wall_ms".into(),
                serde_json::json!(returned_at - job.started_at),
            );
            // How long the planner took to stop after `cancel` (ms), when it was cancelled.
            let cancelled_at = job.cancelled_at.lock().ok().and_then(|t| *t);
            if let (true, Some(c)) = (plan.output.cancelled, cancelled_at) {
                o.insert(
                    "cancel_to_return_ms".into(),
                    serde_json::json!(returned_at - c),
                );
            }
        }
        let json = value.to_string();
        self.warm = (!plan.output.cancelled).then(|| {
            let key = serde_json::to_string(&params).unwrap_or_default();
            (key, Arc::new(plan.warm_start()))
        });
        self.last = Some(plan);
        self.last_params = params;
        self.last_result = json.clone();
        Ok(json)
    }

    /// A sampled motion of the last plan: `which` is "initial", "collision_free" or "final".
    /// Returns the `Motion` object of web/src/planner/motion.ts (typed-array copies).
    pub fn motion(&self, which: &str) -> Result<Object, JsError> {
        let plan = self
            .last
            .as_ref()
            .ok_or_else(|| JsError::new("nothing has been planned yet"))?;
        let out = &plan.output;
        let snap: &Snapshot = match which {
            "initial" => &out.initial,
            "collision_free" => &out.collision_free,
            "final" => &out.final_,
            _ => return Err(JsError::new(&format!("unknown motion \"{which}\""))),
        };
        Ok(motion_object(&snapshot_arrays(
            out,
            snap,
            self.last_params.friction,
        )))
    }

    /// A file of the last plan: `which` is "glb" (animated capsule character, motion.glb),
    /// "bvh" (motion.bvh), "json" (result.json), "urdf" (model.urdf), "csv" (motion.csv) or
    /// "motion" (motion.json: the final motion, its character and scene, playable without the
    /// planner; see `poise_core::io::motion_json`). Returns the bytes (a fresh `Uint8Array`;
    /// UTF-8 for the text formats).
    #[wasm_bindgen(js_name = exportFile)]
    pub fn export_file(&self, which: &str) -> Result<Uint8Array, JsError> {
        let plan = self
            .last
            .as_ref()
            .ok_or_else(|| JsError::new("nothing has been planned yet"))?;
        let model = &self.sc.model;
        let samples = &plan.output.samples;
        let bytes: Vec<u8> = match which {
            "glb" => motion_glb(model, samples, &self.sc.spec.name).map_err(js_err)?,
            "bvh" => {
                let t = &plan.output.times;
                let frame_time = if t.len() > 1 {
                    (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
                } else {
                    1.0 / 30.0
                };
                motion_bvh(model, samples, frame_time)
                    .map_err(js_err)?
                    .into_bytes()
            }
            "json" => self.last_result.clone().into_bytes(),
            "motion" => {
                let m =
                    snapshot_arrays(&plan.output, &plan.output.final_, self.last_params.friction);
                motion_json(&self.sc.spec.name, model, &self.sc.scene, &m)
                    .to_string()
                    .into_bytes()
            }
            "urdf" => export_urdf(model).into_bytes(),
            "csv" => {
                let forces: Vec<Vec<glam::DVec3>> = plan
                    .output
                    .final_
                    .contacts
                    .iter()
                    .map(|c| c.forces.clone())
                    .collect();
                motion_csv(model, samples, &forces).into_bytes()
            }
            _ => return Err(JsError::new(&format!("unknown export \"{which}\""))),
        };
        Ok(Uint8Array::from(&bytes[..]))
    }
}
impl Session {
    /// The scenario's parameters with `params_json` (a partial `PlanParams`) merged over them.
    fn merged_params(&self, params_json: &str) -> Result<PlanParams, JsError> {
        let params = self.sc.spec.params.clone();
        if params_json.trim().is_empty() {
            return Ok(params);
        }
        let mut base = serde_json::to_value(&params).map_err(|e| JsError::new(&e.to_string()))?;
        let patch: serde_json::Value = serde_json::from_str(params_json)
            .map_err(|e| JsError::new(&format!("plan parameters: {e}")))?;
        merge(&mut base, patch);
        serde_json::from_value(base).map_err(|e| JsError::new(&format!("plan parameters: {e}")))
    }

    /// The configuration and active limbs of a page key pose (`poseMotion`'s rules): an empty
    /// `q` is the session's key pose `index`; contacts stated active are active, `null` ones
    /// are detected as the repair would.
    fn page_pose(&self, index: usize, pose_json: &str) -> Result<(Vec<f64>, Vec<Limb>), JsError> {
        let p: PageKeyPose =
            serde_json::from_str(pose_json).map_err(|e| JsError::new(&format!("key pose: {e}")))?;
        let model = &self.sc.model;
        let q = if p.q.is_empty() {
            self.sc
                .poses
                .get(index)
                .map(|k| k.q.clone())
                .ok_or_else(|| JsError::new(&format!("no key pose {index}")))?
        } else {
            p.q.clone()
        };
        if q.len() != model.nv() || q.iter().any(|x| !x.is_finite()) {
            return Err(JsError::new(&format!(
                "key pose {index}: needs {} finite values, got {}",
                model.nv(),
                q.len()
            )));
        }
        let pose = KeyPose {
            q: q.clone(),
            contacts: p.contacts.iter().map(PageContact::to_core).collect(),
        };
        let undecided = pose.contacts.len() < Limb::ALL.len()
            || pose.contacts.iter().any(|c| c.active.is_none());
        let decided = if undecided {
            repair(
                model,
                &self.sc.scene,
                std::slice::from_ref(&pose),
                &self.params.repair,
            )
            .map(|(_, r)| r)
            .ok()
        } else {
            None
        };
        let active = Limb::ALL
            .into_iter()
            .filter(|&limb| {
                match pose
                    .contacts
                    .iter()
                    .find(|c| c.limb == limb)
                    .and_then(|c| c.active)
                {
                    Some(a) => a,
                    None => decided
                        .as_ref()
                        .and_then(|r| r.first())
                        .and_then(|r| r.contacts.iter().find(|c| c.limb == limb))
                        .is_some_and(|c| c.active),
                }
            })
            .collect();
        Ok((q, active))
    }

    /// The page's view of a pose's contacts: every limb with an end-effector, stated ones as they
    /// are, the others as `report` (the pose's repair) decided them.
    fn page_contacts(&self, p: &KeyPose, report: Option<&PoseRepair>) -> Vec<PageContact> {
        let mut out = vec![];
        for limb in Limb::ALL {
            if !self.sc.model.end_effectors.iter().any(|e| e.limb == limb) {
                continue;
            }
            let stated = p.contacts.iter().find(|c| c.limb == limb);
            match stated {
                Some(c) if c.active.is_some() => out.push(PageContact {
                    limb,
                    active: c.active,
                    position: c.stated.map(|s| s.to_array()),
                    detected: false,
                }),
                _ => {
                    let on = report
                        .and_then(|r| r.contacts.iter().find(|c| c.limb == limb))
                        .is_some_and(|c| c.active);
                    out.push(PageContact {
                        limb,
                        active: Some(on),
                        position: stated.and_then(|c| c.stated.map(|s| s.to_array())),
                        detected: true,
                    });
                }
            }
        }
        out
    }
}

/// The `Motion` object of web/src/planner/motion.ts of `m` (typed-array copies only).
fn motion_object(m: &MotionArrays) -> Object {
    let f64s = |v: &[f64]| -> JsValue { Float64Array::from(v).into() };
    let metrics = Object::new();
    for (key, v) in m.metrics.named() {
        set(&metrics, key, &f64s(v));
    }
    let o = Object::new();
    set(&o, "frames", &JsValue::from(m.times.len() as u32));
    set(&o, "t", &f64s(&m.times));
    set(&o, "q", &f64s(&m.q));
    set(&o, "bodyPoses", &f64s(&m.display.body_poses));
    set(&o, "com", &f64s(&m.display.com));
    set(&o, "contactPositions", &f64s(&m.contact_positions));
    set(&o, "contactForces", &f64s(&m.contact_forces));
    set(
        &o,
        "contactActive",
        &Uint8Array::from(&m.contact_active[..]).into(),
    );
    set(&o, "friction", &f64s(&m.friction));
    set(&o, "contactNormals", &f64s(&m.contact_normals));
    set(&o, "metrics", &metrics.into());
    o
}

/// The progress report of `poll` (and of `poiseProgress` in the single-threaded build).
fn progress_json(done: bool, p: Option<&Progress>) -> serde_json::Value {
    serde_json::json!({
        "done": done,
        "phase": p.map(|p| p.phase),
        "fraction": p.map(|p| p.fraction),
        "iteration": p.map(|p| p.iteration),
        "costs": p.map(|p| p.costs.iter().map(|(k, v)| (k.to_string(), *v)).collect::<std::collections::BTreeMap<_, _>>()),
    })
}

#[cfg(not(feature = "threads"))]
#[wasm_bindgen]
extern "C" {
    /// `globalThis.poiseProgress(json)`, if the worker defines it: in the single-threaded build
    /// the worker is inside `start` until the plan ends and cannot poll, so the plan reports.
    #[wasm_bindgen(js_namespace = globalThis, js_name = poiseProgress, catch)]
    fn poise_progress(json: &str) -> Result<(), JsValue>;
}

/// Sends `p` to the worker at most every 50 ms (and at the end of each phase).
#[cfg(not(feature = "threads"))]
fn report_to_page(p: &Progress) {
    use std::sync::atomic::AtomicU64;
    static LAST_MS: AtomicU64 = AtomicU64::new(0);
    let now = js_sys::Date::now();
    let last = f64::from_bits(LAST_MS.load(Ordering::Relaxed));
    if now - last >= 50.0 || p.fraction >= 1.0 {
        LAST_MS.store(now.to_bits(), Ordering::Relaxed);
        let _ = poise_progress(&progress_json(false, Some(p)).to_string());
    }
}

/// Recursively overwrites `base` with the fields of `patch`.
fn merge(base: &mut serde_json::Value, patch: serde_json::Value) {
    match (base, patch) {
        (serde_json::Value::Object(b), serde_json::Value::Object(p)) => {
            for (k, v) in p {
                merge(b.entry(k).or_insert(serde_json::Value::Null), v);
            }
        }
        (b, p) => *b = p,
    }
}
