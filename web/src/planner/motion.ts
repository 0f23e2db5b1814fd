/**
 * The planned motion as the page receives it from the planner worker: flat typed arrays,
 * row-major, all copies (never views into wasm memory). Planner world frame: z-up, SI units
 * (m, s, N, N·m, rad). Convert to three.js with `viewport/frames.ts`, or add objects to the
 * viewport's `world` group, which is in planner coordinates.
 */

/** A collision capsule of the character, fixed to one body. */
export interface BodyCapsule {
  /** Segment name, e.g. "left_thigh". */
  name: string;
  /** Index of the body (joint) that carries it: row in `Motion.bodyPoses`. */
  body: number;
  /** End points in the body frame (m), [x, y, z]. */
  a: [number, number, number];
  b: [number, number, number];
  /** Radius (m). */
  radius: number;
}

/** One contact point of an end-effector (a corner of a sole or palm patch). */
export interface ContactPointInfo {
  /** End-effector name, e.g. "left_foot". */
  effector: string;
  /** Limb. */
  limb: 'left_foot' | 'right_foot' | 'left_hand' | 'right_hand';
  /** Index of the point within its patch (0..3). */
  index: number;
}

/** The static description of the character, sent once per plan. */
export interface CharacterInfo {
  name: string;
  /** Degrees of freedom (length of q). */
  nv: number;
  /** Joint names, length nv. */
  jointNames: string[];
  /** Parent body of each body (−1 for the world), length nv. */
  parents: number[];
  /** Total mass (kg), payloads included. */
  mass: number;
  capsules: BodyCapsule[];
  contactPoints: ContactPointInfo[];
  /**
   * For a character built from a glTF skin: per joint of the file's skin (skin order) the body
   * that drives it and its offset (4 × 4, column-major, planner coordinates, metres): the bone's
   * placement is `world(joint) · offset`. Absent for other characters.
   */
  skin?: SkinJoint[];
}

/** How one joint of a glTF skin follows the planner's character. */
export interface SkinJoint {
  name: string;
  /** Body (joint index) whose world pose drives the bone. */
  joint: number;
  offset: number[];
}

/** Per-frame quality figures, each of length `frames`. */
export interface FrameMetrics {
  /** Deepest penetration of the body into the scene (m, ≥ 0). */
  penetration: Float64Array;
  /** Deepest penetration between two body parts (m, ≥ 0). */
  selfPenetration: Float64Array;
  /**
   * Deepest penetration into the scene of the hands and feet that hold, take or leave a contact
   * (m, ≥ 0), which `penetration` leaves out; absent in motion files from before it was measured.
   */
  contactLimbPenetration?: Float64Array;
  /** |force part of the balance residual| as % of body weight. */
  forceResidualPct: Float64Array;
  /** |moment part of the balance residual about the CoM| (N·m). */
  momentResidual: Float64Array;
  /** Sum of squared actuated joint torques (N²·m²). */
  torqueCost: Float64Array;
  /**
   * The largest |τ| / effort limit of any joint (1: a joint at its limit); absent in motion files
   * from before it was measured.
   */
  torqueRatio?: Float64Array;
  /**
   * The joint of `torqueRatio`: its index in `CharacterInfo.jointNames`, −1 where no joint has an
   * effort limit; absent in motion files from before it was measured.
   */
  torqueWorstJoint?: Float64Array;
}

/** A sampled motion: `frames` frames at times `t`. */
export interface Motion {
  /** Number of frames. */
  frames: number;
  /** Frame times (s), length frames. */
  t: Float64Array;
  /** Configurations, frames × nv. */
  q: Float64Array;
  /** World pose of every body per frame: frames × nv × 7 = position (m) then quaternion (x, y, z, w). */
  bodyPoses: Float64Array;
  /** Centre of mass per frame, frames × 3 (m). */
  com: Float64Array;
  /** Contact point positions per frame, frames × P × 3 (m), P = contactPoints.length. */
  contactPositions: Float64Array;
  /** Force the environment exerts at each contact point, frames × P × 3 (N); 0 when inactive. */
  contactForces: Float64Array;
  /** 1 where the contact point is active in that frame, frames × P. */
  contactActive: Uint8Array;
  /** Friction coefficient of each active contact, frames × P (0 when inactive, −1 where the limb
   * grips: no cone, the force may point any way). */
  friction: Float64Array;
  /** Contact normal (out of the surface) per frame and point, frames × P × 3. */
  contactNormals: Float64Array;
  metrics: FrameMetrics;
}
