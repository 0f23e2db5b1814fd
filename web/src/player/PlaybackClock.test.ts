import { describe, expect, it } from 'vitest';
import { PlaybackClock } from './PlaybackClock';

const times = (n: number, fps: number) => Float64Array.from({ length: n }, (_, i) => i / fps);

describe('PlaybackClock', () => {
  it('shows the floor frame and never interpolates', () => {
    const c = new PlaybackClock();
    c.setTimes(times(11, 10)); // 0 .. 1 s
    expect(c.frame).toBe(0);
    c.seek(0.25);
    expect(c.frame).toBe(2);
    c.seek(0.2999);
    expect(c.frame).toBe(2);
    c.seek(0.3); // exactly on a sample (0.3 is not exact in binary)
    expect(c.frame).toBe(3);
    c.seek(7);
    expect(c.time).toBe(1);
    expect(c.frame).toBe(10);
    c.seek(-1);
    expect(c.frame).toBe(0);
  });
  it('plays at speed and stops at the end without loop', () => {
    const c = new PlaybackClock();
    c.setTimes(times(11, 10));
    c.loop = false;
    c.speed = 0.5;
    c.play();
    expect(c.advance(0.4)).toBe(true);
    expect(c.time).toBeCloseTo(0.2, 12);
    expect(c.advance(0.01)).toBe(false);
    c.advance(5);
    expect(c.playing).toBe(false);
    expect(c.frame).toBe(10);
    c.play(); // from the end: starts again
    expect(c.time).toBe(0);
    expect(c.playing).toBe(true);
  });
  it('wraps when looping', () => {
    const c = new PlaybackClock();
    c.setTimes(times(11, 10));
    c.play();
    c.advance(1.25);
    expect(c.playing).toBe(true);
    expect(c.time).toBeCloseTo(0.25, 12);
    expect(c.frame).toBe(2);
  });
  it('steps frames, pausing, clamped at both ends', () => {
    const c = new PlaybackClock();
    c.setTimes(times(5, 4));
    c.play();
    c.step(1);
    expect(c.playing).toBe(false);
    expect(c.frame).toBe(1);
    c.step(-3);
    expect(c.frame).toBe(0);
    c.seekFrame(99);
    expect(c.frame).toBe(4);
    expect(c.time).toBe(1);
  });
  it('handles irregular times, no motion, bad speed; notifies', () => {
    const c = new PlaybackClock();
    let n = 0;
    c.subscribe(() => n++);
    expect(c.frame).toBe(0);
    c.play();
    expect(c.playing).toBe(false);
    c.setTimes(Float64Array.from([0, 0.1, 0.5, 0.55]));
    c.seek(0.52);
    expect(c.frame).toBe(2);
    expect(() => { c.speed = 0; }).toThrow();
    expect(n).toBe(2);
  });
});
