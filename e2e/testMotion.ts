/**
 * Test data for the player: a small capsule chain (pelvis, two legs, torso, 4 bodies) that walks
 * 0.6 m along +x in 2 s (61 frames at 30 fps). Known facts the tests check:
 * - the left foot's 4 points are active in every frame, the right foot's only in frames 0–29;
 * - the torso leans (rotation about y) sinusoidally, so frames differ on screen;
 * - the body penetrates the scene by 5 mm in frames 40–49 (metrics.penetration), 0 elsewhere;
 * - contact forces carry the body weight, with a tangential part that grows with the frame.
 *
 * `loadTestMotion` runs in the page (passed to page.evaluate): it must be self-contained.
 */
export function loadTestMotion(opts: { ghosts: boolean }) {
  const F = 61, fps = 30, nv = 4, mass = 60, g = 9.81;
  const limbs = ['left_foot', 'right_foot'] as const;
  const contactPoints = limbs.flatMap((limb) => [0, 1, 2, 3].map((index) => ({ effector: limb, limb, index })));
  const P = contactPoints.length;
  const character = {
    name: 'test-chain', nv, mass,
    jointNames: ['pelvis', 'left_leg', 'right_leg', 'torso'],
    parents: [-1, 0, 0, 0],
    capsules: [
      { name: 'pelvis', body: 0, a: [0, -0.12, 0], b: [0, 0.12, 0], radius: 0.1 },
      { name: 'left_leg', body: 1, a: [0, 0, 0], b: [0, 0, -0.85], radius: 0.07 },
      { name: 'right_leg', body: 2, a: [0, 0, 0], b: [0, 0, -0.85], radius: 0.07 },
      { name: 'torso', body: 3, a: [0, 0, 0.05], b: [0, 0, 0.6], radius: 0.13 },
    ] as { name: string; body: number; a: [number, number, number]; b: [number, number, number]; radius: number }[],
    contactPoints,
  };
  const make = (shift: number) => {
    const t = new Float64Array(F), q = new Float64Array(F * nv), bodyPoses = new Float64Array(F * nv * 7);
    const com = new Float64Array(F * 3), contactPositions = new Float64Array(F * P * 3), contactForces = new Float64Array(F * P * 3);
    const contactActive = new Uint8Array(F * P), friction = new Float64Array(F * P), contactNormals = new Float64Array(F * P * 3);
    const penetration = new Float64Array(F), selfPenetration = new Float64Array(F), forceResidualPct = new Float64Array(F);
    const momentResidual = new Float64Array(F), torqueCost = new Float64Array(F);
    for (let f = 0; f < F; f++) {
      t[f] = f / fps;
      const x = (0.6 * f) / (F - 1) + shift, lean = 0.5 * Math.sin((2 * Math.PI * f) / (F - 1));
      const hip = [x, 0, 0.95];
      const pose = (b: number, p: number[], angleY: number) => {
        const o = (f * nv + b) * 7;
        bodyPoses.set([p[0], p[1], p[2], 0, Math.sin(angleY / 2), 0, Math.cos(angleY / 2)], o);
        q[f * nv + b] = angleY;
      };
      pose(0, hip, 0);
      pose(1, [x, 0.1, 0.95], -0.15);
      pose(2, [x, -0.1, 0.95], 0.2 * Math.sin(f / 5));
      pose(3, [x, 0, 1.0], lean);
      com.set([x + 0.1 * Math.sin(lean), 0.02, 1.02], f * 3);
      const active = [true, f < 30];
      const nActive = 4 * (active[0] ? 1 : 0) + 4 * (active[1] ? 1 : 0);
      limbs.forEach((_, l) => {
        const fx = x + (l === 0 ? 0.05 : -0.05), fy = l === 0 ? 0.1 : -0.1;
        const corners = [[-0.08, -0.04], [0.14, -0.04], [0.14, 0.04], [-0.08, 0.04]];
        corners.forEach(([cx, cy], k) => {
          const p = l * 4 + k, i = (f * P + p) * 3;
          contactPositions.set([fx + cx, fy + cy, active[l] ? 0 : 0.08], i);
          contactNormals.set([0, 0, 1], i);
          if (!active[l]) return;
          contactActive[f * P + p] = 1;
          friction[f * P + p] = 0.7;
          const fn = (mass * g) / nActive;
          contactForces.set([fn * 0.7 * (f / (F - 1)), 0, fn], i); // tangential share grows: green → red
        });
      });
      penetration[f] = f >= 40 && f < 50 ? 0.005 : 0;
      forceResidualPct[f] = 10 + 5 * Math.sin(f / 4);
      momentResidual[f] = 2 + Math.cos(f / 6);
      torqueCost[f] = 1e4 * (1 + 0.5 * Math.sin(f / 7));
    }
    return {
      frames: F, t, q, bodyPoses, com, contactPositions, contactForces, contactActive, friction, contactNormals,
      metrics: { penetration, selfPenetration, forceResidualPct, momentResidual, torqueCost },
    };
  };
  const poise = (window as any).poise;
  poise.player.load(make(0), character);
  if (opts.ghosts) {
    poise.player.setGhosts([{ label: 'initial', motion: make(-0.35) }, { label: 'collision-free', motion: make(0.35) }]);
  }
  return { frames: F, points: P };
}
