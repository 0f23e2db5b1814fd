import { describe, expect, it } from 'vitest';
import { convexHull, forceArrowLength, frictionRatio, G, insideConvex, ratioColour } from './overlayMath';

describe('support polygon hull', () => {
  it('is the counter-clockwise hull without interior or collinear points', () => {
    const pts: [number, number][] = [[0, 0], [1, 0], [0.5, 0], [1, 1], [0, 1], [0.5, 0.5], [0.2, 0.7]];
    expect(convexHull(pts)).toEqual([[0, 0], [1, 0], [1, 1], [0, 1]]);
  });
  it('handles two feet of four corners each', () => {
    const foot = (x: number, y: number): [number, number][] => [[x - 0.1, y - 0.04], [x + 0.15, y - 0.04], [x + 0.15, y + 0.04], [x - 0.1, y + 0.04]];
    const h = convexHull([...foot(0, 0.1), ...foot(0.3, -0.1)]);
    expect(h).toHaveLength(6);
    expect(insideConvex(h, 0.15, 0)).toBe(true); // between the feet
    expect(insideConvex(h, 0, -0.1)).toBe(false); // beside the front foot's heel, outside
    expect(insideConvex(h, 0.45, -0.1)).toBe(true); // on the edge: inside within tolerance
  });
  it('degenerate inputs: duplicates and a single point have no inside', () => {
    expect(convexHull([[1, 2], [1, 2]])).toEqual([[1, 2]]);
    expect(insideConvex(convexHull([[0, 0], [1, 0]]), 0.5, 0)).toBe(false);
  });
});

describe('friction cone ratio and colour', () => {
  const n = [0, 0, 1];
  it('is |f_t| / (mu f_n)', () => {
    expect(frictionRatio([0, 0, 100], n, 0.5)).toBe(0);
    expect(frictionRatio([30, 40, 100], n, 0.5)).toBeCloseTo(1, 12);
    expect(frictionRatio([15, 0, 100], n, 0.6)).toBeCloseTo(0.25, 12);
    // a tilted normal: force along it has no tangential part
    const s = Math.SQRT1_2;
    expect(frictionRatio([50 * s, 0, 50 * s], [s, 0, s], 0.3)).toBeCloseTo(0, 12);
    expect(frictionRatio([10, 0, -5], n, 0.5)).toBe(Infinity);
    expect(frictionRatio([0, 0, 0], n, 0.5)).toBe(0);
  });
  it('is 0 for a grip (negative mu), which may pull and shear', () => {
    expect(frictionRatio([10, 0, -5], n, -1)).toBe(0);
    expect(frictionRatio([300, 0, 1], n, -1)).toBe(0);
  });
  it('goes green, yellow, red', () => {
    const [r0, g0, b0] = ratioColour(0);
    expect(g0).toBeGreaterThan(r0 + 0.3);
    expect(b0).toBeLessThan(0.2);
    const [r1, g1] = ratioColour(0.5);
    expect(Math.abs(r1 - g1)).toBeLessThan(1e-9); // yellow: red = green
    const [r2, g2] = ratioColour(1);
    expect(r2).toBeGreaterThan(g2 + 0.5);
    expect(ratioColour(3)).toEqual(ratioColour(1));
    expect(ratioColour(Infinity)).toEqual(ratioColour(1));
  });
});

describe('force arrow scaling', () => {
  it('is one metre per body weight by default', () => {
    expect(forceArrowLength(70 * G, 70)).toBeCloseTo(1, 12);
    expect(forceArrowLength(35 * G, 70)).toBeCloseTo(0.5, 12);
    expect(forceArrowLength(-35 * G, 70, 2)).toBeCloseTo(1, 12);
    expect(forceArrowLength(100, 0)).toBe(0);
  });
});
