/**
 * The playback clock of a sampled motion: a time (s) within [t[0], t[frames−1]], playing or
 * paused, looping or not, at a speed. It never interpolates: the shown frame is the last one whose
 * time is at or before the clock (floor). The owner calls `advance(dt)` once per display frame.
 */
export type ClockListener = (clock: PlaybackClock) => void;

/** Speeds offered by the transport (multiples of real time). */
export const SPEEDS: readonly number[] = [0.25, 0.5, 1, 1.5, 2];

export class PlaybackClock {
  private times: Float64Array = new Float64Array(0);
  private t = 0;
  private playing_ = false;
  private readonly listeners = new Set<ClockListener>();
  /** Repeat from the start at the end. */
  loop = true;
  private speed_ = 1;

  /** Frame times (s), increasing; an empty array means no motion. Resets to the first frame. */
  setTimes(times: Float64Array) {
    this.times = times;
    this.t = times.length ? times[0] : 0;
    this.playing_ = false;
    this.emit();
  }

  get frames(): number { return this.times.length; }
  get start(): number { return this.times.length ? this.times[0] : 0; }
  get end(): number { return this.times.length ? this.times[this.times.length - 1] : 0; }
  /** Current time (s). */
  get time(): number { return this.t; }
  get playing(): boolean { return this.playing_; }
  get speed(): number { return this.speed_; }
  set speed(s: number) {
    if (!(s > 0 && Number.isFinite(s))) throw new Error(`speed must be > 0, got ${s}`);
    this.speed_ = s;
    this.emit();
  }

  /** Index of the frame shown at the current time: the last frame with t[i] ≤ time (floor). */
  get frame(): number { return this.frameAt(this.t); }

  /** The last frame with t[i] ≤ time (+1 ns for rounding), clamped to [0, frames − 1]. */
  frameAt(time: number): number {
    const ts = this.times;
    if (ts.length === 0) return 0;
    let lo = 0, hi = ts.length - 1;
    if (time >= ts[hi] - 1e-9) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (ts[mid] <= time + 1e-9) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  play() {
    if (this.frames < 2) return;
    if (this.t >= this.end - 1e-9) this.t = this.start; // play at the end starts again
    this.playing_ = true;
    this.emit();
  }

  pause() {
    if (!this.playing_) return;
    this.playing_ = false;
    this.emit();
  }

  toggle() {
    if (this.playing_) this.pause();
    else this.play();
  }

  /** Moves to a time (clamped). Does not change playing. */
  seek(time: number) {
    const c = Math.min(this.end, Math.max(this.start, Number.isFinite(time) ? time : this.start));
    if (c === this.t) return;
    this.t = c;
    this.emit();
  }

  /** Shows frame `i` (clamped): the clock moves to that frame's time. Pauses. */
  seekFrame(i: number) {
    if (this.frames === 0) return;
    const f = Math.min(this.frames - 1, Math.max(0, Math.round(i)));
    this.playing_ = false;
    this.t = this.times[f];
    this.emit();
  }

  /** One frame forward (+1) or back (−1) from the shown frame; pauses. */
  step(delta: number) {
    this.seekFrame(this.frame + delta);
  }

  /**
   * Advances by `dt` seconds of wall time (× speed) when playing. At the end it wraps when
   * looping, else stops on the last frame. Returns whether the shown frame changed.
   */
  advance(dt: number): boolean {
    if (!this.playing_ || this.frames < 2) return false;
    const before = this.frame;
    let t = this.t + dt * this.speed_;
    const span = this.end - this.start;
    if (t > this.end) {
      if (this.loop && span > 0) t = this.start + ((t - this.start) % span);
      else {
        t = this.end;
        this.playing_ = false;
      }
    }
    this.t = t;
    const changed = this.frame !== before || !this.playing_;
    this.emit();
    return changed;
  }

  /** Adds a listener called after every change; returns its remover. */
  subscribe(l: ClockListener): () => void {
    this.listeners.add(l);
    return () => this.listeners.delete(l);
  }

  private emit() {
    for (const l of this.listeners) l(this);
  }
}
