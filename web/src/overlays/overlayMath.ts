/**
 * Pure maths of the overlays, in the planner world frame (z-up, m, N): the support polygon,
 * friction-cone utilisation and its colour, force-arrow scaling, the ground plane.
 */
import type { Motion } from '../planner/motion';

/** Standard gravity (m/s²); the planner's model uses the same value. */
export const G = 9.81;

/** Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise, no collinear points. */
export function convexHull(points: readonly [number, number][]): [number, number][] {
  const p = [...points].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length <= 2) return p.filter((v, i) => i === 0 || v[0] !== p[0][0] || v[1] !== p[0][1]);
  const cross = (o: [number, number], a: [number, number], b: [number, number]) =>
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower: [number, number][] = [];
  for (const v of p) {
    while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], v) <= 1e-12) lower.pop();
    lower.push(v);
  }
  const upper: [number, number][] = [];
  for (let i = p.length - 1; i >= 0; i--) {
    const v = p[i];
    while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], v) <= 1e-12) upper.pop();
    upper.push(v);
  }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}

/**
 * Whether a point lies inside (or on the edge of, within `tol` m) a counter-clockwise convex
 * polygon. A polygon of fewer than 3 vertices has no inside.
 */
export function insideConvex(poly: readonly [number, number][], x: number, y: number, tol = 1e-9): boolean {
  if (poly.length < 3) return false;
  for (let i = 0; i < poly.length; i++) {
    const [ax, ay] = poly[i], [bx, by] = poly[(i + 1) % poly.length];
    const ex = bx - ax, ey = by - ay;
    const len = Math.hypot(ex, ey);
    if ((ex * (y - ay) - ey * (x - ax)) / len < -tol) return false;
  }
  return true;
}

/**
 * How close a contact force is to the edge of its friction cone: |f_t| / (μ f_n), with f_n the
 * component along the unit normal n and f_t the rest. 0 = pushing straight along the normal,
 * 1 = on the cone's edge, > 1 = outside (slipping). Infinity when f_n ≤ 0 with a tangential part
 * (pulling or sliding), 0 for a zero force. A negative μ marks a grip (a hand closed around a
 * hold), whose force may point any way: always 0.
 */
export function frictionRatio(f: readonly number[], n: readonly number[], mu: number): number {
  if (mu < 0) return 0;
  const fn = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
  const tx = f[0] - fn * n[0], ty = f[1] - fn * n[1], tz = f[2] - fn * n[2];
  const ft = Math.hypot(tx, ty, tz);
  if (ft < 1e-12 && Math.abs(fn) < 1e-12) return 0;
  if (fn <= 0 || mu <= 0) return ft < 1e-12 && fn > 0 ? 0 : Infinity;
  return ft / (mu * fn);
}

/**
 * Colour of a friction ratio as RGB in [0, 1]: green at 0, yellow at 0.5, red at 1 and above
 * (hue 120° → 0° linearly in the ratio, full saturation, medium lightness).
 */
export function ratioColour(ratio: number): [number, number, number] {
  const r = Math.min(1, Math.max(0, Number.isFinite(ratio) ? ratio : 1));
  const hue = 120 * (1 - r); // degrees
  return hslToRgb(hue / 360, 0.75, 0.45);
}

function hslToRgb(h: number, s: number, l: number): [number, number, number] {
  const a = s * Math.min(l, 1 - l);
  const f = (k: number) => {
    const m = (k + h * 12) % 12;
    return l - a * Math.max(-1, Math.min(m - 3, 9 - m, 1));
  };
  return [f(0), f(8), f(4)];
}

/** Arrow length (m) for a force (N): `metresPerBodyWeight` metres per body weight (mass·g). */
export function forceArrowLength(forceN: number, massKg: number, metresPerBodyWeight = 1): number {
  if (!(massKg > 0)) return 0;
  return (Math.abs(forceN) / (massKg * G)) * metresPerBodyWeight;
}

/** Active contact points of frame `f` as planner-frame positions. */
export function activeContacts(m: Motion, f: number, pointCount: number): [number, number, number][] {
  const out: [number, number, number][] = [];
  for (let p = 0; p < pointCount; p++) {
    if (!m.contactActive[f * pointCount + p]) continue;
    const i = (f * pointCount + p) * 3;
    out.push([m.contactPositions[i], m.contactPositions[i + 1], m.contactPositions[i + 2]]);
  }
  return out;
}

/** Height (m) of the ground plane in a frame: the lowest active contact point's z, or 0 if none. */
export function groundHeight(active: readonly [number, number, number][]): number {
  return active.length ? Math.min(...active.map((p) => p[2])) : 0;
}

/** The support polygon of a frame (hull of the active contacts' ground projections) and its plane. */
export function supportPolygon(m: Motion, f: number, pointCount: number): { hull: [number, number][]; z: number } {
  const act = activeContacts(m, f, pointCount);
  return { hull: convexHull(act.map((p) => [p[0], p[1]] as [number, number])), z: groundHeight(act) };
}

/**
 * The balance residual force (N) in frame `f` derived from the motion: m·a_com − (Σ f_contact +
 * m·g), a_com by central differences of the CoM (one-sided at the ends). Its direction orients
 * the residual arrow; the arrow's length comes from `metrics.forceResidualPct` (the planner's value).
 */
export function residualForce(m: Motion, f: number, pointCount: number, mass: number): [number, number, number] {
  const n = m.frames;
  const acc = [0, 0, 0];
  if (n >= 3) {
    const i = Math.min(n - 2, Math.max(1, f));
    const h0 = m.t[i] - m.t[i - 1], h1 = m.t[i + 1] - m.t[i];
    for (let k = 0; k < 3; k++) {
      const v0 = (m.com[i * 3 + k] - m.com[(i - 1) * 3 + k]) / h0;
      const v1 = (m.com[(i + 1) * 3 + k] - m.com[i * 3 + k]) / h1;
      acc[k] = (v1 - v0) / ((h0 + h1) / 2);
    }
  }
  const sum = [0, 0, -mass * G];
  for (let p = 0; p < pointCount; p++) {
    const i = (f * pointCount + p) * 3;
    for (let k = 0; k < 3; k++) sum[k] += m.contactForces[i + k];
  }
  return [mass * acc[0] - sum[0], mass * acc[1] - sum[1], mass * acc[2] - sum[2]];
}
