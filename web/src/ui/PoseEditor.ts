/**
 * The pose editor: drag an end-effector of the shown key pose with a gizmo while the planner's
 * inverse kinematics keeps the other active contacts where they are, and the pose's static
 * balance (balanced or not, and why) shown live.
 *
 * Picking a limb ("Drag" buttons, or clicking nothing else) attaches a three.js TransformControls
 * (translate) to a handle at that limb's contact-patch centre. While the handle moves, the editor
 * sends `drag` requests to the worker, one at a time (the newest target wins), and shows each
 * answer's pose and its balance forces; the answer of one drag step is the start of the next, so
 * the IK follows the hand. Letting go commits one undoable command (`dragEndEffector`).
 *
 * Frames: the handle lives in the viewport's `world` group, so its position is in planner world
 * coordinates (z-up, m), as the worker wants them.
 */
import * as THREE from 'three';
import { TransformControls } from 'three/addons/controls/TransformControls.js';
import type { PlannerClient } from '../planner/client';
import type { CharacterInfo, Motion } from '../planner/motion';
import type { DragReply, DragTarget, PoseMotion, SessionKeyPose, StaticBalance, Vec3 } from '../planner/protocol';
import { dragEndEffector } from '../state/commands';
import { isContactActive, type KeyPose, type Limb, LIMB_NAME, LIMBS } from '../state/Project';
import type { Store } from '../state/Store';
import type { Viewport } from '../viewport/Viewport';
import { byId, el } from './el';

/** The key pose on screen, as the page shows it. */
export interface ShownPose {
  /** Index of the key pose in the project. */
  index: number;
  pose: KeyPose;
  /** The pose as the worker draws it, with its static balance. */
  motion: PoseMotion;
  character: CharacterInfo;
}

export interface PoseEditorHost {
  /** Shows a working (not yet committed) pose: same character, no camera move. */
  showWorking(motion: Motion): void;
  /** Reports a failure the user should see. */
  onError(message: string): void;
}

/** Index of the body that carries the pelvis: the last floating-base joint. */
const ROOT_BODY = 5;

/** Where a drag handle sits in frame 0 of `m` (planner world, m): a limb's patch centre, or the body's root. */
export function handleAt(m: Motion, c: CharacterInfo, target: DragTarget): Vec3 | null {
  if (target !== 'body') return patchCentre(m, c, target);
  if (c.nv <= ROOT_BODY) return null;
  const o = ROOT_BODY * 7;
  return [m.bodyPoses[o], m.bodyPoses[o + 1], m.bodyPoses[o + 2]];
}

/** Mean position (planner world, m) of `limb`'s contact points in frame 0 of `m`. */
export function patchCentre(m: Motion, c: CharacterInfo, limb: Limb): Vec3 | null {
  const s: Vec3 = [0, 0, 0];
  let n = 0;
  c.contactPoints.forEach((p, i) => {
    if (p.limb !== limb) return;
    for (let k = 0; k < 3; k++) s[k] += m.contactPositions[3 * i + k];
    n++;
  });
  return n ? [s[0] / n, s[1] / n, s[2] / n] : null;
}

const toSession = (k: KeyPose, q: readonly number[] = k.q): SessionKeyPose => ({
  q: [...q], contacts: k.contacts, duration: k.duration,
});

export class PoseEditor {
  private readonly gizmo: TransformControls;
  private readonly handle = new THREE.Object3D();
  private readonly buttons = new Map<DragTarget, HTMLButtonElement>();
  private readonly output = byId<HTMLOutputElement>('balance');
  private readonly detail = byId<HTMLParagraphElement>('balance-detail');
  private shown: ShownPose | null = null;
  /** Another key pose than the shown one is on its way to the screen (see `expect`). */
  private stale = false;
  private limb: DragTarget | null = null;
  /** The pose being dragged: its id, and the configuration of the newest answer. */
  private drag: { id: string; index: number; pose: KeyPose; q: number[]; last: DragReply | null } | null = null;
  private inFlight: Promise<void> | null = null;
  private pendingTarget: Vec3 | null = null;
  /** Drag answers received (for tests). */
  dragSteps = 0;
  /** The balance shown (for tests and the teaching view). */
  balance: StaticBalance | null = null;
  private readonly balanceListeners = new Set<(b: StaticBalance | null) => void>();

  constructor(
    private readonly viewport: Viewport,
    private readonly store: Store,
    private readonly planner: PlannerClient,
    private readonly host: PoseEditorHost,
  ) {
    this.gizmo = new TransformControls(viewport.camera, viewport.renderer.domElement);
    this.gizmo.setMode('translate');
    this.gizmo.setSize(0.8);
    this.gizmo.enabled = false;
    this.handle.name = 'drag-handle';
    viewport.world.add(this.handle);
    const helper = this.gizmo.getHelper();
    helper.visible = false;
    viewport.scene.add(helper);
    this.gizmo.addEventListener('change', () => viewport.requestRender());
    this.gizmo.addEventListener('dragging-changed', (e) => {
      const dragging = (e as unknown as { value: boolean }).value;
      viewport.controls.enabled = !dragging;
      if (dragging) this.beginDrag();
      else void this.endDrag();
    });
    this.gizmo.addEventListener('objectChange', () => {
      const p = this.handle.position;
      this.moveTo([p.x, p.y, p.z]);
    });

    const group = byId<HTMLDivElement>('drag-limbs');
    for (const limb of [...LIMBS, 'body'] as DragTarget[]) {
      const name = limb === 'body' ? 'body' : LIMB_NAME[limb];
      const b = el('button', {
        type: 'button', class: 'chip', 'aria-pressed': 'false', 'data-limb': limb, 'aria-label': `Drag ${name}`,
        title: limb === 'body'
          ? 'Drag the hips with the arrows in the view (every contact stays put, the limbs bend)'
          : `Drag the ${name} with the arrows in the view (the other contacts stay put)`,
      }, name);
      b.onclick = () => this.select(this.limb === limb ? null : limb);
      this.buttons.set(limb, b);
      group.append(b);
    }
    this.render();
  }

  /** What the handle drags, if shown. */
  get selectedLimb(): DragTarget | null { return this.limb; }

  /** Whether a drag is in progress. */
  get dragging(): boolean { return this.drag !== null; }

  /** Listens to balance updates (null: no key pose shown). */
  onBalance(l: (b: StaticBalance | null) => void): () => void {
    this.balanceListeners.add(l);
    return () => this.balanceListeners.delete(l);
  }

  /** Picks what to drag (null: nothing). */
  select(limb: DragTarget | null) {
    this.limb = limb;
    this.placeHandle();
    this.render();
  }

  /** The key pose the handle is on (index and id), or null while none is or another is on its way. */
  get shownPose(): { index: number; id: string } | null {
    return this.shown && !this.stale ? { index: this.shown.index, id: this.shown.pose.id } : null;
  }

  /**
   * Key pose `id` is about to be shown (its motion comes from the worker a few milliseconds later):
   * if another one is on screen, its handle hides until then, so a drag begun meanwhile cannot
   * edit the pose that was shown before.
   */
  expect(id: string) {
    if (this.drag || !this.shown || this.shown.pose.id === id) return;
    this.stale = true;
    this.placeHandle();
  }

  /** A key pose is on screen (null: something else is, e.g. a plan): re-place the handle, re-check the balance. */
  setShown(s: ShownPose | null) {
    if (this.drag) return; // the drag's own answers are on screen
    this.shown = s;
    this.stale = false;
    this.placeHandle();
    this.render();
    this.refreshBalance();
  }

  /** The handle's position (planner world, m), or null when no handle is shown. */
  handlePosition(): Vec3 | null {
    if (!this.gizmo.enabled) return null;
    const p = this.handle.position;
    return [p.x, p.y, p.z];
  }

  /** The handle's screen position (CSS px, relative to the canvas) for tests; null when hidden. */
  handleScreenPosition(): { x: number; y: number } | null {
    if (!this.gizmo.enabled) return null;
    const v = this.handle.getWorldPosition(new THREE.Vector3()).project(this.viewport.camera);
    const r = this.viewport.renderer.domElement.getBoundingClientRect();
    return { x: (v.x + 1) / 2 * r.width, y: (1 - v.y) / 2 * r.height };
  }

  /**
   * Drags programmatically (tests, keyboard nudges): from the handle's position to `target`
   * (planner world, m) in `steps` steps, as a mouse drag would, and commits.
   */
  async dragTo(target: Vec3, steps = 5): Promise<DragReply | null> {
    if (!this.gizmo.enabled) throw new Error('select a limb of a shown key pose first');
    const from = this.handle.position.clone();
    this.beginDrag();
    for (let s = 1; s <= steps; s++) {
      const t = s / steps;
      this.moveTo([from.x + (target[0] - from.x) * t, from.y + (target[1] - from.y) * t, from.z + (target[2] - from.z) * t]);
      await this.inFlight;
    }
    return this.endDrag();
  }

  private placeHandle() {
    const s = this.stale ? null : this.shown, limb = this.limb;
    const at = s && limb ? handleAt(s.motion, s.character, limb) : null;
    if (at) {
      this.handle.position.set(at[0], at[1], at[2]);
      this.handle.updateMatrixWorld();
      if (this.gizmo.object !== this.handle) this.gizmo.attach(this.handle);
    } else if (this.gizmo.object) {
      this.gizmo.detach();
    }
    this.gizmo.enabled = at !== null;
    this.gizmo.getHelper().visible = at !== null;
    this.viewport.requestRender();
  }

  private beginDrag() {
    const s = this.shown;
    if (!s || this.stale || !this.limb) return;
    // The store's pose, not the one drawn: an edit of it (an undo, a contact toggled) may have
    // been made since, its new motion still on the way.
    const index = this.store.project.keyPoses.findIndex((k) => k.id === s.pose.id);
    if (index < 0) return;
    const pose = this.store.project.keyPoses[index];
    this.drag = { id: pose.id, index, pose, q: [...pose.q], last: null };
  }

  private moveTo(target: Vec3) {
    if (!this.drag) return;
    this.pendingTarget = target;
    if (!this.inFlight) this.inFlight = this.pump();
  }

  /** Sends the newest target until none is pending. */
  private async pump(): Promise<void> {
    const d = this.drag, limb = this.limb;
    try {
      while (d && limb && this.pendingTarget) {
        const target = this.pendingTarget;
        this.pendingTarget = null;
        // Each step starts from the last one's pose and holds the contacts where the drag began.
        const r = await this.planner.drag(d.index, toSession(d.pose, d.q), limb, target, this.store.project.settings, d.pose.q);
        d.q = r.q;
        d.last = r;
        this.dragSteps++;
        if (this.drag === d) {
          this.host.showWorking(r.motion);
          this.showBalance(r.motion.balance);
          if (this.shown) this.shown = { ...this.shown, motion: r.motion };
        }
      }
    } catch (e) {
      this.pendingTarget = null;
      this.host.onError(e instanceof Error ? e.message : String(e));
    } finally {
      this.inFlight = null;
    }
  }

  /** Lets go: waits for the last answer and commits it as one undoable edit. */
  private async endDrag(): Promise<DragReply | null> {
    const d = this.drag;
    if (!d) return null;
    while (this.inFlight) await this.inFlight;
    this.drag = null;
    const r = d.last, limb = this.limb;
    if (!r || !limb) return null;
    const active = limb !== 'body' && isContactActive(d.pose, limb);
    try {
      this.store.run(dragEndEffector(this.store.project, d.id, limb, r.q, active ? (r.snapped_to ?? r.patch_centre) : null));
    } catch (e) {
      this.host.onError(e instanceof Error ? e.message : String(e));
    }
    return r;
  }

  /** The balance of the shown key pose (it comes with its motion). */
  private refreshBalance() {
    const s = this.shown;
    this.showBalance(s && s.pose.q.length > 0 ? s.motion.balance : null);
  }

  private showBalance(b: StaticBalance | null) {
    this.balance = b;
    const o = this.output;
    if (!b) {
      o.textContent = 'Select a key pose to see its balance';
      delete o.dataset.balanced;
      delete o.dataset.verdict;
      this.detail.textContent = '';
    } else {
      o.textContent = b.explanation;
      o.dataset.balanced = String(b.balanced);
      o.dataset.verdict = b.verdict.kind;
      const carried = b.points.reduce((s, p) => s + p.force[2], 0);
      this.detail.textContent = b.points.length
        ? `Contacts carry ${carried.toFixed(0)} N of ${b.weight_n.toFixed(0)} N; residual ${b.residual_pct_weight.toFixed(1)} % of the weight.`
        : '';
    }
    for (const l of this.balanceListeners) l(b);
  }

  private render() {
    const available = this.shown !== null;
    for (const [limb, b] of this.buttons) {
      b.setAttribute('aria-pressed', String(this.limb === limb));
      b.disabled = !available;
    }
  }
}
