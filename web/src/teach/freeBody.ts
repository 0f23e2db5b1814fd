/**
 * The free-body diagram of the character at one frame: the wrenches that must balance for the
 * motion to be physically possible (the paper's Eq. 6, Newton's part).
 *
 *   Σ f_i  +  m g  −  m c̈  =  residual      (N)
 *
 * with f_i the contact forces, m g the weight at the centre of mass and −m c̈ the inertia force
 * (d'Alembert). A static pose has c̈ = 0. Everything is in the planner's world frame (z-up, SI).
 */
import type { CharacterInfo, Motion } from '../planner/motion';
import type { StaticBalance, Vec3 } from '../planner/protocol';

export interface FreeBodyContact {
  limb: string;
  /** Where the force acts (m). */
  position: Vec3;
  /** The force of the surface on the character (N). */
  force: Vec3;
  /** Unit surface normal, into the character. */
  normal: Vec3;
  /** Friction coefficient of the cone. */
  mu: number;
}

export interface FreeBody {
  /** Centre of mass (m). */
  com: Vec3;
  /** Weight m g (N), pointing down. */
  gravity: Vec3;
  /** Inertia force −m c̈ (N); zero for a static pose. */
  inertia: Vec3;
  contacts: FreeBodyContact[];
  /** Σ f_i (N). */
  contactSum: Vec3;
  /** Σ f_i + m g − m c̈ (N): zero when balanced. */
  residual: Vec3;
  /** |residual| as % of the weight. */
  residualPct: number;
}

const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const scale = (a: Vec3, s: number): Vec3 => [a[0] * s, a[1] * s, a[2] * s];
export const norm = (a: Vec3) => Math.hypot(a[0], a[1], a[2]);
const G = 9.81;

function finish(com: Vec3, mass: number, accel: Vec3, contacts: FreeBodyContact[]): FreeBody {
  const gravity: Vec3 = [0, 0, -mass * G];
  const inertia = scale(accel, -mass);
  const contactSum = contacts.reduce<Vec3>((s, c) => add(s, c.force), [0, 0, 0]);
  const residual = add(add(contactSum, gravity), inertia);
  return { com, gravity, inertia, contacts, contactSum, residual, residualPct: 100 * norm(residual) / (mass * G) };
}

/** The diagram of a key pose from its static balance (c̈ = 0). */
export function fromStaticBalance(b: StaticBalance, mu: number): FreeBody {
  const mass = b.weight_n / G;
  return finish(b.com, mass, [0, 0, 0], b.points.map((p) => ({ limb: p.limb, position: p.position, force: p.force, normal: p.normal, mu: p.grip ? -1 : mu })));
}

/** The diagram of frame `f` of a planned motion; c̈ by central differences of the CoM path. */
export function fromMotion(m: Motion, c: CharacterInfo, f: number): FreeBody {
  const P = c.contactPoints.length;
  const at = (a: Float64Array, i: number): Vec3 => [a[3 * i], a[3 * i + 1], a[3 * i + 2]];
  const com = at(m.com, f);
  let accel: Vec3 = [0, 0, 0];
  if (m.frames >= 3) {
    const i = Math.min(Math.max(f, 1), m.frames - 2);
    const h1 = m.t[i] - m.t[i - 1], h2 = m.t[i + 1] - m.t[i];
    const a = at(m.com, i - 1), b = at(m.com, i), d = at(m.com, i + 1);
    accel = [0, 1, 2].map((k) => 2 * ((d[k] - b[k]) / h2 - (b[k] - a[k]) / h1) / (h1 + h2)) as Vec3;
  }
  const contacts: FreeBodyContact[] = [];
  for (let p = 0; p < P; p++) {
    if (!m.contactActive[f * P + p]) continue;
    contacts.push({
      limb: c.contactPoints[p].limb,
      position: at(m.contactPositions, f * P + p),
      force: at(m.contactForces, f * P + p),
      normal: at(m.contactNormals, f * P + p),
      mu: m.friction[f * P + p],
    });
  }
  return finish(com, c.mass, accel, contacts);
}

/** Contacts merged per limb: one force (the sum) at the force-weighted centre of its points. */
export function perLimb(fb: FreeBody): FreeBodyContact[] {
  const by = new Map<string, FreeBodyContact[]>();
  for (const c of fb.contacts) by.set(c.limb, [...(by.get(c.limb) ?? []), c]);
  return [...by.entries()].map(([limb, cs]) => {
    const force = cs.reduce<Vec3>((s, c) => add(s, c.force), [0, 0, 0]);
    const w = cs.map((c) => Math.max(1e-9, norm(c.force)));
    const wsum = w.reduce((a, b) => a + b, 0);
    const position = cs.reduce<Vec3>((s, c, i) => add(s, scale(c.position, w[i] / wsum)), [0, 0, 0]);
    const normal = cs.reduce<Vec3>((s, c) => add(s, c.normal), [0, 0, 0]);
    const n = norm(normal) || 1;
    return { limb, position, force, normal: scale(normal, 1 / n), mu: cs[0].mu };
  });
}
