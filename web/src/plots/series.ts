/**
 * The plotted series of a motion, per frame, in display units: balance residual (% body weight),
 * normal contact force per limb (N, Σ f·n over the limb's points), the worst joint torque (% of
 * its effort limit) and which joint it is, penetration into the scene, of the hands and feet in contact, and
 * self-penetration (mm). A series the motion does not hold (an older file) is all null.
 */
import type { CharacterInfo, ContactPointInfo, Motion } from '../planner/motion';

export type LimbName = ContactPointInfo['limb'];
export const PLOT_LIMBS: readonly LimbName[] = ['left_foot', 'right_foot', 'left_hand', 'right_hand'];

export interface MotionSeries {
  /** Frame times (s). */
  t: number[];
  residualPct: number[];
  /** Normal force (N) per limb, in `PLOT_LIMBS` order. */
  normalForce: Record<LimbName, number[]>;
  /** The largest |τ| / effort of a joint, % (100: at its limit). */
  torquePct: (number | null)[];
  /** The name of that joint, null where none has a limit or the motion does not say. */
  torqueJoint: (string | null)[];
  penetrationMm: number[];
  contactLimbPenetrationMm: (number | null)[];
  selfPenetrationMm: number[];
}

export function motionSeries(m: Motion, c: CharacterInfo): MotionSeries {
  const P = c.contactPoints.length;
  const normalForce = Object.fromEntries(PLOT_LIMBS.map((l) => [l, new Array<number>(m.frames).fill(0)])) as Record<LimbName, number[]>;
  for (let f = 0; f < m.frames; f++) {
    for (let p = 0; p < P; p++) {
      const i = (f * P + p) * 3;
      const fn = m.contactForces[i] * m.contactNormals[i] + m.contactForces[i + 1] * m.contactNormals[i + 1]
        + m.contactForces[i + 2] * m.contactNormals[i + 2];
      normalForce[c.contactPoints[p].limb][f] += fn;
    }
  }
  return {
    t: Array.from(m.t),
    residualPct: Array.from(m.metrics.forceResidualPct),
    normalForce,
    torquePct: optional(m.metrics.torqueRatio, m.frames, 100),
    torqueJoint: Array.from({ length: m.frames }, (_, f) => c.jointNames[m.metrics.torqueWorstJoint?.[f] ?? -1] ?? null),
    penetrationMm: Array.from(m.metrics.penetration, (x) => x * 1000),
    contactLimbPenetrationMm: optional(m.metrics.contactLimbPenetration, m.frames, 1000),
    selfPenetrationMm: Array.from(m.metrics.selfPenetration, (x) => x * 1000),
  };
}

/** `a` × `scale`, or `frames` nulls (no line drawn) when the motion lacks the series. */
function optional(a: Float64Array | undefined, frames: number, scale: number): (number | null)[] {
  return a ? Array.from(a, (x) => x * scale) : new Array<number | null>(frames).fill(null);
}

/** Summary figures for the Metrics table. */
export interface MotionSummary {
  /** Duration (s). */
  duration: number;
  frames: number;
  /** Frames per second (mean). */
  fps: number;
  maxResidualPct: number;
  meanResidualPct: number;
  /** Max moment residual (N·m). */
  maxMomentResidual: number;
  /** Max scene penetration (mm). */
  maxPenetrationMm: number;
  maxSelfPenetrationMm: number;
  /** Frames penetrating by more than 1 mm (scene or self). */
  penetratingFrames: number;
  /** Mean torque cost (N²·m²). */
  meanTorqueCost: number;
}

export function motionSummary(m: Motion): MotionSummary {
  const F = m.frames;
  const max = (a: Float64Array) => a.reduce((x, y) => Math.max(x, y), 0);
  const mean = (a: Float64Array) => a.reduce((x, y) => x + y, 0) / F;
  let pen = 0;
  for (let f = 0; f < F; f++) if (Math.max(m.metrics.penetration[f], m.metrics.selfPenetration[f]) > 1e-3) pen++;
  const duration = m.t[F - 1] - m.t[0];
  return {
    duration, frames: F, fps: F > 1 ? (F - 1) / duration : 0,
    maxResidualPct: max(m.metrics.forceResidualPct), meanResidualPct: mean(m.metrics.forceResidualPct),
    maxMomentResidual: max(m.metrics.momentResidual),
    maxPenetrationMm: max(m.metrics.penetration) * 1000, maxSelfPenetrationMm: max(m.metrics.selfPenetration) * 1000,
    penetratingFrames: pen, meanTorqueCost: mean(m.metrics.torqueCost),
  };
}
