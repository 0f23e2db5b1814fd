//! A planning session in the browser: a loaded scenario, its key poses, and a plan job.
//!
//! Boundary contract (see ARCHITECTURE.md): everything crosses as JSON strings or freshly
//! allocated typed arrays (copies); no view into wasm memory escapes. In the threaded build a
//! plan runs on the rayon pool (`start`) while the worker polls `poll()` for progress and can
//! `cancel()`; in the single-threaded build `start` plans to the end before it returns.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use js_sys::{Float64Array, Object, Reflect, Uint32Array, Uint8Array};
use poise_core::io::result_json::{result_json, RunMeta};
use poise_core::model::Limb;
use poise_core::planner::control::{Control, Progress};
use poise_core::planner::display::display_frames;
use poise_core::planner::params::{PlanParams, Solver};
use poise_core::planner::pipeline::{plan_scenario, ScenarioPlan};
use poise_core::planner::plan::Snapshot;
use poise_core::planner::problem::{KeyPose, LimbContact};
use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario, ScenarioSpec};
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
    Ok(files_of(&spec))
}

fn files_of(spec: &ScenarioSpec) -> Vec<String> {
    use poise_core::scenario::{CharacterSpec, PosesSpec};
    let mut v = vec![];
    match &spec.character {
        CharacterSpec::RocketboxUrdf { file, .. } | CharacterSpec::Bvh { file, .. } => {
            v.push(file.clone())
        }
    }
    if let PosesSpec::Rbprm { file } = &spec.poses {
        v.push(file.clone());
    }
    v.extend(spec.scene.meshes.iter().map(|m| m.file.clone()));
    v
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
    /// `null`: detect.
    active: Option<bool>,
    position: Option<[f64; 3]>,
}

struct Job {
    cancel: AtomicBool,
    progress: Mutex<Option<Progress>>,
    result: Mutex<Option<Result<ScenarioPlan, Error>>>,
}

/// A loaded scenario and the state of its planning.
#[wasm_bindgen]
pub struct Session {
    sc: Arc<LoadedScenario>,
    job: Option<Arc<Job>>,
    last: Option<ScenarioPlan>,
    params: PlanParams,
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
            params,
        })
    }

    /// The character: name, nv, joint names, parents, mass, capsules, contact points (JSON,
    /// `CharacterInfo` of web/src/planner/motion.ts).
    pub fn character(&self) -> String {
        let m = &self.sc.model;
        let capsules: Vec<_> = m
            .capsules
            .iter()
            .map(|c| serde_json::json!({"name": c.name, "body": c.joint, "a": [c.a.x, c.a.y, c.a.z], "b": [c.b.x, c.b.y, c.b.z], "radius": c.radius}))
            .collect();
        let points: Vec<_> = m
            .end_effectors
            .iter()
            .flat_map(|ee| {
                (0..ee.contact_points.len()).map(
                    move |k| serde_json::json!({"effector": ee.name, "limb": ee.limb, "index": k}),
                )
            })
            .collect();
        serde_json::json!({
            "name": m.name,
            "nv": m.nv(),
            "jointNames": m.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
            "parents": m.joints.iter().map(|j| j.parent.map_or(-1, |p| p as i64)).collect::<Vec<_>>(),
            "mass": m.total_mass(),
            "capsules": capsules,
            "contactPoints": points,
        })
        .to_string()
    }

    /// The key poses (JSON list of `{q, contacts, duration}`).
    #[wasm_bindgen(js_name = keyPoses)]
    pub fn key_poses(&self) -> String {
        let n = self.sc.poses.len();
        let v: Vec<PageKeyPose> = self
            .sc
            .poses
            .iter()
            .enumerate()
            .map(|(i, p)| PageKeyPose {
                q: p.q.clone(),
                contacts: p
                    .contacts
                    .iter()
                    .map(|c| PageContact {
                        limb: c.limb,
                        active: c.active,
                        position: c.stated.map(|s| s.to_array()),
                    })
                    .collect(),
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
            let contacts = p
                .contacts
                .iter()
                .map(|c| LimbContact {
                    limb: c.limb,
                    active: c.active,
                    stated: c.position.map(Into::into),
                })
                .collect();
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
    /// indices: Uint32Array (T × 3)}`.
    #[wasm_bindgen(js_name = sceneMesh)]
    pub fn scene_mesh(&self) -> Object {
        let (mut pos, mut idx) = (vec![], vec![]);
        for part in self.sc.scene.parts() {
            let base = (pos.len() / 3) as u32;
            pos.extend(part.mesh.positions.iter().flat_map(|p| [p.x, p.y, p.z]));
            idx.extend(part.mesh.indices.iter().flat_map(|t| t.map(|i| i + base)));
        }
        let o = Object::new();
        set(&o, "positions", &Float64Array::from(&pos[..]).into());
        set(&o, "indices", &Uint32Array::from(&idx[..]).into());
        o
    }

    /// Starts planning with `params_json` (a partial `PlanParams`; `{}` for the scenario's).
    pub fn start(&mut self, params_json: &str) -> Result<(), JsError> {
        let mut params = self.sc.spec.params.clone();
        if !params_json.trim().is_empty() {
            let mut base =
                serde_json::to_value(&params).map_err(|e| JsError::new(&e.to_string()))?;
            let patch: serde_json::Value = serde_json::from_str(params_json)
                .map_err(|e| JsError::new(&format!("plan parameters: {e}")))?;
            merge(&mut base, patch);
            params = serde_json::from_value(base)
                .map_err(|e| JsError::new(&format!("plan parameters: {e}")))?;
        }
        self.params = params.clone();
        let job = Arc::new(Job {
            cancel: AtomicBool::new(false),
            progress: Mutex::new(None),
            result: Mutex::new(None),
        });
        self.job = Some(job.clone());
        let sc = self.sc.clone();
        let run = move || {
            let now = js_sys::Date::now;
            let start = now();
            let progress = |p: Progress| {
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
            let r = plan_scenario(&sc, &params, &control);
            if let Ok(mut slot) = job.result.lock() {
                *slot = Some(r);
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
        serde_json::json!({
            "done": done,
            "phase": p.as_ref().map(|p| p.phase),
            "fraction": p.as_ref().map(|p| p.fraction),
            "iteration": p.as_ref().map(|p| p.iteration),
            "costs": p.as_ref().map(|p| p.costs.iter().map(|(k, v)| (k.to_string(), *v)).collect::<std::collections::BTreeMap<_, _>>()),
        })
        .to_string()
    }

    /// Asks the running plan to stop; it returns its best result so far.
    pub fn cancel(&self) {
        if let Some(job) = &self.job {
            job.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// Takes the finished plan and returns result.json's content (JSON), or throws its error.
    pub fn finish(&mut self) -> Result<String, JsError> {
        let job = self
            .job
            .take()
            .ok_or_else(|| JsError::new("no plan was started"))?;
        let r = job
            .result
            .lock()
            .ok()
            .and_then(|mut r| r.take())
            .ok_or_else(|| JsError::new("the plan has not finished"))?;
        let plan = r.map_err(js_err)?;
        let meta = RunMeta {
            scenario: &self.sc.spec.name,
            solver: match self.params.solver {
                Solver::Fast => "fast",
                Solver::Paper => "paper",
            },
            threads: poise_core::thread_count(),
            seed: self.params.seed,
            dof: self.sc.model.nv(),
        };
        let json = result_json(&meta, &plan.output, &plan.repair).to_string();
        self.last = Some(plan);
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
        let model = &self.sc.model;
        let samples: Vec<_> = out.times.iter().map(|&t| snap.trajectory.eval(t)).collect();
        let disp = display_frames(model, samples.iter().map(|s| s.q.as_slice()));
        let q: Vec<f64> = samples.iter().flat_map(|s| s.q.iter().copied()).collect();
        let flat3 = |f: &dyn Fn(
            &poise_core::planner::metrics::FrameContacts,
        ) -> Vec<glam::DVec3>|
         -> Vec<f64> {
            snap.contacts
                .iter()
                .flat_map(|c| f(c).into_iter().flat_map(|v| [v.x, v.y, v.z]))
                .collect()
        };
        let positions = flat3(&|c| c.positions.clone());
        let forces = flat3(&|c| c.forces.clone());
        let normals = flat3(&|c| c.normals.clone());
        let active: Vec<u8> = snap
            .contacts
            .iter()
            .flat_map(|c| c.active.iter().map(|a| *a as u8))
            .collect();
        let mu = self.params.friction;
        let friction: Vec<f64> = snap
            .contacts
            .iter()
            .flat_map(|c| c.active.iter().map(move |a| if *a { mu } else { 0.0 }))
            .collect();
        let pf = &snap.per_frame;
        let metrics = Object::new();
        set(
            &metrics,
            "penetration",
            &Float64Array::from(&pf.penetration_m[..]).into(),
        );
        set(
            &metrics,
            "selfPenetration",
            &Float64Array::from(&pf.self_penetration_m[..]).into(),
        );
        set(
            &metrics,
            "forceResidualPct",
            &Float64Array::from(&pf.force_residual_pct_weight[..]).into(),
        );
        set(
            &metrics,
            "momentResidual",
            &Float64Array::from(&pf.moment_residual_nm[..]).into(),
        );
        set(
            &metrics,
            "torqueCost",
            &Float64Array::from(&pf.torque_cost[..]).into(),
        );
        let o = Object::new();
        set(&o, "frames", &JsValue::from(out.times.len() as u32));
        set(&o, "t", &Float64Array::from(&out.times[..]).into());
        set(&o, "q", &Float64Array::from(&q[..]).into());
        set(
            &o,
            "bodyPoses",
            &Float64Array::from(&disp.body_poses[..]).into(),
        );
        set(&o, "com", &Float64Array::from(&disp.com[..]).into());
        set(
            &o,
            "contactPositions",
            &Float64Array::from(&positions[..]).into(),
        );
        set(&o, "contactForces", &Float64Array::from(&forces[..]).into());
        set(&o, "contactActive", &Uint8Array::from(&active[..]).into());
        set(&o, "friction", &Float64Array::from(&friction[..]).into());
        set(
            &o,
            "contactNormals",
            &Float64Array::from(&normals[..]).into(),
        );
        set(&o, "metrics", &metrics.into());
        Ok(o)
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
