/**
 * The motion player: draws a planned motion's character as capsules in the viewport's `world`
 * group (planner coordinates) — or, for a character made from the user's glTF, that file's own
 * skinned mesh (`setSkin`) — its overlays, and up to three ghost motions (phase snapshots) as
 * translucent capsule characters at the same clock time. Plays at display rate; the shown frame is the
 * clock's floor frame (no interpolation). With `follow` on, the camera travels with the character's
 * centre of mass from frame to frame (the user still orbits and zooms about it).
 */
import * as THREE from 'three';
import { BalanceResidual } from '../overlays/BalanceResidual';
import { CentreOfMass } from '../overlays/CentreOfMass';
import { CentreOfMassPath } from '../overlays/CentreOfMassPath';
import { ContactForces } from '../overlays/ContactForces';
import { ContactPoints } from '../overlays/ContactPoints';
import { FrictionCones } from '../overlays/FrictionCones';
import { GravityWrench } from '../overlays/GravityWrench';
import type { Overlay, OverlayId } from '../overlays/Overlay';
import { PenetrationHighlight } from '../overlays/PenetrationHighlight';
import { SupportPolygon } from '../overlays/SupportPolygon';
import type { CharacterInfo, Motion } from '../planner/motion';
import type { PlanResult } from '../planner/protocol';
import type { Viewport } from '../viewport/Viewport';
import { CapsuleCharacter } from './CapsuleCharacter';
import { checkMotion } from './checkMotion';
import { PlaybackClock } from './PlaybackClock';
import type { SkinnedCharacter } from './SkinnedCharacter';

/** A phase snapshot shown as a ghost. */
export interface Ghost {
  /** "initial", "collision-free", "final". */
  label: string;
  motion: Motion;
}

/** Ghost colours by order. */
const GHOST_COLOURS = [0x8e7cc3, 0x3fa796, 0x9aa3ad];
export const MAX_GHOSTS = 3;

/** Which overlays are on when the app starts. */
export const DEFAULT_OVERLAYS: Record<OverlayId, boolean> = {
  contacts: true, forces: true, cones: false, com: true, path: false, support: true, gravity: false, residual: true,
  penetration: true, ghosts: false,
};

export class Player {
  readonly clock = new PlaybackClock();
  private main: CapsuleCharacter | null = null;
  private skin: SkinnedCharacter | null = null;
  private ghosts: { ghost: Ghost; view: CapsuleCharacter }[] = [];
  private motion_: Motion | null = null;
  private character_: CharacterInfo | null = null;
  private readonly overlays: Overlay[];
  private readonly penetration = new PenetrationHighlight();
  private readonly visible: Record<OverlayId, boolean> = { ...DEFAULT_OVERLAYS };
  private raf = 0;
  private lastTick = 0;
  private shownFrame = -1;
  private readonly listeners = new Set<() => void>();
  private readonly overlayListeners = new Set<(id: OverlayId, visible: boolean) => void>();
  private follow_ = false;
  /** With `follow`: the frame the camera was last moved to and its centre of mass (planner frame, m). */
  private followed: { frame: number; com: THREE.Vector3 } | null = null;

  constructor(private readonly viewport: Viewport) {
    this.overlays = [
      new SupportPolygon(), new ContactPoints(), new ContactForces(), new FrictionCones(), new CentreOfMass(),
      new CentreOfMassPath(), new GravityWrench(), new BalanceResidual(), this.penetration,
    ];
    for (const o of this.overlays) {
      o.setVisible(this.visible[o.id]);
      viewport.world.add(o.object);
    }
    this.clock.subscribe(() => this.onClock());
  }

  get motion(): Motion | null { return this.motion_; }
  get character(): CharacterInfo | null { return this.character_; }
  /** The frame on screen (−1 before a motion is loaded). */
  get frame(): number { return this.shownFrame; }
  get ghostLabels(): string[] { return this.ghosts.map((g) => g.ghost.label); }

  /** Loads a motion of a character (checked against the contract first) and shows its first frame. */
  load(motion: Motion, character: CharacterInfo) {
    checkMotion(motion, character);
    this.clearCharacter();
    this.motion_ = motion;
    this.character_ = character;
    this.main = new CapsuleCharacter(character);
    this.viewport.world.add(this.main.object);
    this.applySkin();
    for (const o of this.overlays) o.setMotion(motion, character);
    if (this.viewport.character) this.viewport.character.visible = false; // the glTF figure gives way
    this.followed = null;
    this.shownFrame = -1;
    this.focus();
    this.clock.setTimes(motion.t);
    this.emit();
  }

  /**
   * Replaces the motion by another of the same character (a pose being dragged): the meshes stay,
   * the camera does not move. Falls back to `load` for another character.
   */
  replaceMotion(motion: Motion, character: CharacterInfo) {
    if (!this.main || this.character_ !== character) {
      this.load(motion, character);
      return;
    }
    checkMotion(motion, character);
    this.motion_ = motion;
    for (const o of this.overlays) o.setMotion(motion, character);
    this.shownFrame = -1;
    this.clock.setTimes(motion.t);
    this.emit();
  }

  /**
   * The user's glTF character (null: none): drawn instead of the capsules for the motions of the
   * character it was made from; the capsules come back for any other. The player owns it.
   */
  setSkin(skin: SkinnedCharacter | null) {
    if (skin === this.skin) return;
    if (this.skin) {
      this.penetration.setTargets(this.main ? [this.main] : []);
      this.viewport.scene.remove(this.skin.object);
      this.skin.dispose();
    }
    this.skin = skin;
    if (skin) this.viewport.scene.add(skin.object);
    this.applySkin();
  }

  /** The user's glTF character when it is the one drawn for `c`'s motions (null: capsules). */
  skinFor(c: CharacterInfo): SkinnedCharacter | null {
    return this.skin?.fits(c) ? this.skin : null;
  }

  /** Whether the shown character is drawn with the user's glTF mesh. */
  get skinned(): boolean { return !!this.skin?.object.visible; }

  /** The boxes (scene coordinates, [min, max]) of the drawn skin and of the capsules, hidden or not. */
  skinAndCapsuleBoxes(): { skin: number[][]; capsules: number[][] } | null {
    if (!this.skin?.object.visible || !this.main) return null;
    const corners = (b: THREE.Box3) => [b.min.toArray(), b.max.toArray()];
    this.viewport.scene.updateMatrixWorld();
    return { skin: corners(this.skin.box()), capsules: corners(new THREE.Box3().setFromObject(this.main.object)) };
  }

  private applySkin() {
    const on = !!(this.skin && this.main && this.character_ && this.skin.fits(this.character_));
    if (this.skin) this.skin.object.visible = on;
    if (this.main) this.main.object.visible = !on;
    this.penetration.setTargets([this.main, on ? this.skin : null].filter((t) => t !== null));
    this.shownFrame = -1;
    // Redraw now when the clock already runs on this motion (a skin that arrived after it);
    // `load` sets the clock's times next, which redraws anyway.
    if (this.motion_ && this.clock.frames === this.motion_.frames) this.onClock();
  }

  /** Shows a plan: its final motion, with the initial and collision-free phases as ghosts. */
  loadPlan(r: PlanResult) {
    this.load(r.motions.final, r.character);
    this.setGhosts([{ label: 'initial', motion: r.motions.initial }, { label: 'collision-free', motion: r.motions.collisionFree }]);
  }

  /** Replaces the ghosts (at most three, same character as the main motion). */
  setGhosts(ghosts: Ghost[]) {
    if (!this.character_) throw new Error('load a motion before its ghosts');
    if (ghosts.length > MAX_GHOSTS) throw new Error(`at most ${MAX_GHOSTS} ghosts, got ${ghosts.length}`);
    for (const g of ghosts) checkMotion(g.motion, this.character_);
    this.clearGhosts();
    this.ghosts = ghosts.map((ghost, i) => {
      const view = new CapsuleCharacter(this.character_!, { color: GHOST_COLOURS[i], opacity: 0.28 });
      view.object.visible = this.visible.ghosts;
      this.viewport.world.add(view.object);
      return { ghost, view };
    });
    this.shownFrame = -1;
    this.onClock();
  }

  /** Removes the motion, ghosts and overlays' contents; the glTF figure shows again. */
  clear() {
    this.stopLoop();
    this.clearCharacter();
    for (const o of this.overlays) o.setMotion(null, null);
    this.motion_ = this.character_ = null;
    this.clock.setTimes(new Float64Array(0));
    if (this.viewport.character) this.viewport.character.visible = true;
    this.viewport.requestRender();
    this.emit();
  }

  isOverlayVisible(id: OverlayId): boolean { return this.visible[id]; }

  setOverlayVisible(id: OverlayId, v: boolean) {
    this.visible[id] = v;
    for (const o of this.overlays) if (o.id === id) o.setVisible(v);
    if (id === 'ghosts') for (const g of this.ghosts) g.view.object.visible = v;
    this.viewport.requestRender();
    for (const l of this.overlayListeners) l(id, v);
  }

  /** Called whenever an overlay is switched on or off (from any caller). */
  onOverlayChange(l: (id: OverlayId, visible: boolean) => void): () => void {
    this.overlayListeners.add(l);
    return () => this.overlayListeners.delete(l);
  }

  /** The drawn character's box on screen (CSS px of the page), or null without a motion. */
  characterScreenBox() {
    return this.main ? this.viewport.characterScreenBox(this.main.object) : null;
  }

  /** Shows or hides the drawn character (not its ghosts or overlays); for tests. */
  setCharacterVisible(v: boolean) {
    if (this.main) this.main.object.visible = v;
    this.viewport.requestRender();
  }

  /** Whether the penetration highlight tints the drawn character (capsules or skin) in the shown frame. */
  get tinted(): boolean { return (this.skinned ? this.skin?.isTinted : this.main?.isTinted) ?? false; }

  /** Called after load/clear (for the UI). */
  subscribe(l: () => void): () => void {
    this.listeners.add(l);
    return () => this.listeners.delete(l);
  }

  private emit() {
    for (const l of this.listeners) l();
  }

  private onClock() {
    const m = this.motion_;
    if (m && this.main) {
      const f = this.clock.frame;
      if (f !== this.shownFrame) {
        this.shownFrame = f;
        if (this.follow_) this.track(m, f);
        this.main.showFrame(m, f);
        if (this.skin?.object.visible) {
          this.viewport.world.updateWorldMatrix(true, false);
          this.skin.showFrame(m, f, this.viewport.world.matrixWorld);
        }
        for (const o of this.overlays) o.update(f);
        const t = this.clock.time;
        for (const { ghost, view } of this.ghosts) view.showFrame(ghost.motion, floorFrame(ghost.motion.t, t));
        this.viewport.requestRender();
      }
    }
    if (this.clock.playing) this.startLoop();
    else this.stopLoop();
  }

  private startLoop() {
    if (this.raf) return;
    this.lastTick = performance.now();
    const tick = (now: number) => {
      this.raf = 0;
      const dt = Math.min(0.1, Math.max(0, (now - this.lastTick) / 1000)); // a hidden tab does not jump
      this.lastTick = now;
      if (this.clock.playing) {
        this.raf = requestAnimationFrame(tick);
        this.clock.advance(dt);
      }
    };
    this.raf = requestAnimationFrame(tick);
  }

  private stopLoop() {
    if (this.raf) cancelAnimationFrame(this.raf);
    this.raf = 0;
  }

  /** Whether the camera travels with the character as frames change (`setFollow`). */
  get follow(): boolean { return this.follow_; }

  /**
   * Makes the camera travel with the character's centre of mass from frame to frame, keeping the
   * direction and distance the user gave it; turning it on frames the character as it stands in
   * the shown frame. Turning it off leaves the camera where it is.
   */
  setFollow(on: boolean) {
    if (on === this.follow_) return;
    this.follow_ = on;
    this.followed = null;
    if (on) {
      this.focus();
      if (this.motion_ && this.shownFrame >= 0) this.track(this.motion_, this.shownFrame);
    }
  }

  /**
   * Frames the camera: on the whole motion (the box swept by its capsules over sampled frames), or
   * with `follow` on, on the character in the shown frame (the first before one is shown).
   */
  focus() {
    const m = this.motion_, c = this.character_;
    if (!m || !c) return;
    if (this.follow_) {
      this.frameShown(this.shownBox(m, c));
      return;
    }
    const frames: number[] = [];
    for (let f = 0, step = Math.max(1, Math.floor(m.frames / 24)); f < m.frames; f += step) frames.push(f);
    const box = this.capsuleBox(m, c, frames, new THREE.Box3(new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, 0))); // keep the origin's ground in view
    const centre = box.getCenter(new THREE.Vector3());
    const radius = 0.5 * box.getSize(new THREE.Vector3()).length();
    this.viewport.frameSphere(centre.x, centre.y, centre.z, Math.max(0.5, radius)); // the whole box, head to feet
  }

  /**
   * Moves the view, looking from the same direction, so that the character in the shown frame is
   * wholly in it when it is not: centred on it at the same distance, or farther back if it does
   * not fit there.
   */
  keepInView() {
    const m = this.motion_, c = this.character_;
    const shown = this.characterScreenBox();
    if (!m || !c || !shown || this.viewport.showsWhole(shown)) return;
    const box = this.shownBox(m, c);
    if (box.isEmpty()) return;
    const centre = box.getCenter(new THREE.Vector3());
    this.viewport.centreOn(centre.x, centre.y, centre.z);
    const again = this.characterScreenBox();
    if (again && !this.viewport.showsWhole(again)) this.frameShown(box);
  }

  /** The box of the character's capsules in the shown frame (the first before one is shown). */
  private shownBox(m: Motion, c: CharacterInfo): THREE.Box3 {
    const f = Math.max(0, Math.min(this.shownFrame, m.frames - 1));
    return this.capsuleBox(m, c, [f], new THREE.Box3());
  }

  /** Aims the camera at `box` (one frame's character) so that it fills the view with a margin. */
  private frameShown(box: THREE.Box3) {
    const centre = box.getCenter(new THREE.Vector3());
    this.viewport.frameSphere(centre.x, centre.y, centre.z, Math.max(0.5, 0.6 * box.getSize(new THREE.Vector3()).length()));
  }

  /** `box` grown over the character's capsules in `frames` (planner coordinates). */
  private capsuleBox(m: Motion, c: CharacterInfo, frames: number[], box: THREE.Box3): THREE.Box3 {
    const q = new THREE.Quaternion(), p = new THREE.Vector3(), v = new THREE.Vector3();
    for (const f of frames) {
      for (const k of c.capsules) {
        const o = (f * c.nv + k.body) * 7;
        p.set(m.bodyPoses[o], m.bodyPoses[o + 1], m.bodyPoses[o + 2]);
        q.set(m.bodyPoses[o + 3], m.bodyPoses[o + 4], m.bodyPoses[o + 5], m.bodyPoses[o + 6]);
        for (const e of [k.a, k.b]) {
          v.set(e[0], e[1], e[2]).applyQuaternion(q).add(p);
          box.expandByPoint(v.clone().addScalar(k.radius));
          box.expandByPoint(v.addScalar(-k.radius));
        }
      }
    }
    return box;
  }

  /**
   * With `follow` on: moves the camera by the centre of mass's travel since the frame it was last
   * moved to. A motion replaced under the same frame (a pose being dragged) only re-anchors.
   */
  private track(m: Motion, f: number) {
    const com = new THREE.Vector3(m.com[3 * f], m.com[3 * f + 1], m.com[3 * f + 2]);
    if (!Number.isFinite(com.x + com.y + com.z)) return;
    const last = this.followed;
    if (last && last.frame !== f) this.viewport.translateView(com.x - last.com.x, com.y - last.com.y, com.z - last.com.z);
    this.followed = { frame: f, com };
  }

  private clearGhosts() {
    for (const g of this.ghosts) {
      this.viewport.world.remove(g.view.object);
      g.view.dispose();
    }
    this.ghosts = [];
  }

  private clearCharacter() {
    this.clearGhosts();
    this.penetration.setTargets([]);
    if (this.main) {
      this.viewport.world.remove(this.main.object);
      this.main.dispose();
      this.main = null;
    }
    if (this.skin) this.skin.object.visible = false;
  }

  dispose() {
    this.stopLoop();
    this.clearCharacter();
    this.setSkin(null);
    for (const o of this.overlays) {
      this.viewport.world.remove(o.object);
      o.dispose();
    }
  }
}

/** The last index with times[i] ≤ t (clamped), for a ghost's own frame times. */
export function floorFrame(times: Float64Array, t: number): number {
  let lo = 0, hi = times.length - 1;
  if (hi < 0) return 0;
  if (t >= times[hi]) return hi;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (times[mid] <= t + 1e-9) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}
