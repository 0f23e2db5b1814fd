/**
 * Checks that a motion's arrays have the sizes `planner/motion.ts` promises for its character, so
 * a wrong reply fails loudly at load time instead of drawing garbage. Throws with the field's name.
 */
import type { CharacterInfo, Motion } from '../planner/motion';

export function checkMotion(m: Motion, c: CharacterInfo): void {
  const F = m.frames, nv = c.nv, P = c.contactPoints.length;
  if (!Number.isInteger(F) || F < 1) throw new Error(`motion.frames must be a positive integer, got ${F}`);
  if (c.jointNames.length !== nv) throw new Error(`character.jointNames has ${c.jointNames.length} names for nv = ${nv}`);
  if (c.parents.length !== nv) throw new Error(`character.parents has ${c.parents.length} entries for nv = ${nv}`);
  if (!(c.mass > 0)) throw new Error(`character.mass must be > 0 kg, got ${c.mass}`);
  c.capsules.forEach((k, i) => {
    if (!(k.body >= 0 && k.body < nv)) throw new Error(`character.capsules[${i}].body ${k.body} is not a body (nv = ${nv})`);
    if (!(k.radius > 0)) throw new Error(`character.capsules[${i}].radius must be > 0 m`);
  });
  const sizes: [string, ArrayLike<number>, number][] = [
    ['t', m.t, F], ['q', m.q, F * nv], ['bodyPoses', m.bodyPoses, F * nv * 7], ['com', m.com, F * 3],
    ['contactPositions', m.contactPositions, F * P * 3], ['contactForces', m.contactForces, F * P * 3],
    ['contactActive', m.contactActive, F * P], ['friction', m.friction, F * P], ['contactNormals', m.contactNormals, F * P * 3],
    ['metrics.penetration', m.metrics.penetration, F], ['metrics.selfPenetration', m.metrics.selfPenetration, F],
    ['metrics.forceResidualPct', m.metrics.forceResidualPct, F], ['metrics.momentResidual', m.metrics.momentResidual, F],
    ['metrics.torqueCost', m.metrics.torqueCost, F],
  ];
  for (const key of ['contactLimbPenetration', 'torqueRatio', 'torqueWorstJoint'] as const) {
    if (m.metrics[key] !== undefined) sizes.push([`metrics.${key}`, m.metrics[key], F]);
  }
  for (const [name, a, n] of sizes) {
    if (!a || a.length !== n) throw new Error(`motion.${name} has ${a?.length ?? 'no'} values, expected ${n}`);
  }
  for (let i = 1; i < F; i++) {
    if (!(m.t[i] > m.t[i - 1])) throw new Error(`motion.t must increase: t[${i}] = ${m.t[i]} after ${m.t[i - 1]}`);
  }
  m.metrics.torqueWorstJoint?.forEach((j, f) => {
    if (!Number.isInteger(j) || j < -1 || j >= nv) throw new Error(`motion.metrics.torqueWorstJoint[${f}] = ${j} is not a joint (nv = ${nv}) or −1`);
  });
}
