/**
 * Teaching mode: a free-body diagram of the character at what is on screen (a key pose, or the
 * current frame of a plan), with the numbers, the live balance answer, and short lessons.
 *
 * The diagram is drawn as seen from the camera (the plane of the camera's right direction and
 * the vertical): gravity at the centre of mass, the inertia force −m c̈ (in motion), each limb's
 * contact force with its friction cone, the sum of the contact forces, and the residual (what
 * nothing carries). While a pose is dragged it follows the drag (`PoseEditor.onBalance`).
 */
import type { CharacterInfo, Motion } from '../planner/motion';
import type { StaticBalance, Vec3 } from '../planner/protocol';
import { type FreeBody, fromMotion, fromStaticBalance, norm, perLimb } from '../teach/freeBody';
import { type LessonHost, LESSONS } from '../teach/lessons';
import { LIMB_NAME, type Limb } from '../state/Project';
import { byId, el } from './el';

/** What the diagram shows. */
export type TeachSubject =
  | { kind: 'pose'; balance: StaticBalance | null; mu: number }
  | { kind: 'motion'; motion: Motion; character: CharacterInfo; frame: number };

export interface TeachHost {
  subject(): TeachSubject | null;
  /** The camera's right direction in planner coordinates (horizontal, unit). */
  viewRight(): Vec3;
  lessons: LessonHost;
  onError(message: string): void;
}

const SVG = 'http://www.w3.org/2000/svg';
const W = 320, H = 260;
/** A motion frame counts as balanced when the residual is at most this % of the weight (the planner's target). */
const MOTION_BALANCED_PCT = 2;

function svg<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number>, text?: string) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

export class TeachPanel {
  private readonly card = byId<HTMLElement>('teach');
  private readonly toggle = byId<HTMLButtonElement>('teach-toggle');
  private readonly diagram = byId<HTMLDivElement>('teach-diagram');
  private readonly numbers = byId<HTMLTableElement>('teach-numbers');
  private readonly answer = byId<HTMLOutputElement>('teach-answer');
  private readonly lessonSelect = byId<HTMLSelectElement>('teach-lesson');
  private readonly lessonText = byId<HTMLDivElement>('teach-text');
  private frameRequested = false;
  /** The diagram last drawn (for tests). */
  last: FreeBody | null = null;

  constructor(private readonly host: TeachHost) {
    this.toggle.onclick = () => this.setOpen(!this.open);
    byId<HTMLButtonElement>('teach-close').onclick = () => this.setOpen(false);
    for (const l of LESSONS) this.lessonSelect.append(el('option', { value: l.id }, l.title));
    this.lessonSelect.onchange = () => this.showLessonText();
    byId<HTMLButtonElement>('teach-start').onclick = () => void this.startLesson();
    this.showLessonText();
  }

  get open(): boolean { return !this.card.hidden; }

  setOpen(on: boolean) {
    this.card.hidden = !on;
    this.toggle.setAttribute('aria-pressed', String(on));
    if (on) this.update();
  }

  /** Something on screen changed: redraw at the next animation frame (when open). */
  update() {
    if (!this.open || this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      this.render();
    });
  }

  private showLessonText() {
    const l = LESSONS.find((x) => x.id === this.lessonSelect.value) ?? LESSONS[0];
    this.lessonText.replaceChildren(...l.text.map((t) => el('p', {}, t)));
  }

  private async startLesson() {
    const l = LESSONS.find((x) => x.id === this.lessonSelect.value) ?? LESSONS[0];
    try {
      await l.setup(this.host.lessons);
    } catch (e) {
      this.host.onError(e instanceof Error ? e.message : String(e));
    }
    this.update();
  }

  private render() {
    const s = this.host.subject();
    let fb: FreeBody | null = null;
    let verdict = 'Select a key pose, or play a plan, to see its forces.';
    let balanced: boolean | null = null;
    if (s?.kind === 'pose' && s.balance) {
      fb = fromStaticBalance(s.balance, s.mu);
      verdict = s.balance.explanation;
      balanced = s.balance.balanced;
    } else if (s?.kind === 'motion') {
      fb = fromMotion(s.motion, s.character, Math.max(0, s.frame));
      balanced = fb.residualPct <= MOTION_BALANCED_PCT;
      verdict = balanced
        ? `Balanced at this frame: contact forces, weight and inertia cancel (residual ${fb.residualPct.toFixed(1)} % of the weight).`
        : `Not balanced at this frame: ${fb.residualPct.toFixed(0)} % of the weight is carried by nothing.`;
    }
    this.last = fb;
    this.answer.textContent = verdict;
    if (balanced === null) delete this.answer.dataset.balanced;
    else this.answer.dataset.balanced = String(balanced);
    this.drawNumbers(fb);
    this.drawDiagram(fb);
  }

  private drawNumbers(fb: FreeBody | null) {
    const rows: [string, string][] = [];
    if (fb) {
      const n = (v: Vec3) => `${norm(v).toFixed(0)} N`;
      rows.push(['Weight m g', n(fb.gravity)]);
      rows.push(['Inertia −m c̈', n(fb.inertia)]);
      for (const c of perLimb(fb)) rows.push([`Force at the ${LIMB_NAME[c.limb as Limb] ?? c.limb}`, n(c.force)]);
      rows.push(['Sum of contact forces', n(fb.contactSum)]);
      rows.push(['Residual', `${n(fb.residual)} (${fb.residualPct.toFixed(1)} %)`]);
    }
    this.numbers.tBodies[0]?.remove();
    const body = this.numbers.createTBody();
    for (const [k, v] of rows) {
      const tr = body.insertRow();
      tr.insertCell().textContent = k;
      tr.insertCell().textContent = v;
    }
  }

  private drawDiagram(fb: FreeBody | null) {
    const root = svg('svg', { viewBox: `0 0 ${W} ${H}`, width: '100%', role: 'img', 'aria-label': 'Free-body diagram' });
    const defs = svg('defs', {});
    for (const [id, colour] of [['g', '#c0392b'], ['i', '#8e44ad'], ['f', '#2563eb'], ['s', '#16a34a'], ['r', '#ea580c']]) {
      const m = svg('marker', { id: `teach-arrow-${id}`, viewBox: '0 0 10 10', refX: 9, refY: 5, markerWidth: 6, markerHeight: 6, orient: 'auto-start-reverse' });
      m.append(svg('path', { d: 'M0,0 L10,5 L0,10 z', fill: colour }));
      defs.append(m);
    }
    root.append(defs);
    if (!fb) {
      root.append(svg('text', { x: W / 2, y: H / 2, 'text-anchor': 'middle', class: 'teach-empty' }, 'No forces to show'));
      this.diagram.replaceChildren(root);
      return;
    }
    const right = this.host.viewRight();
    const u = (p: Vec3) => p[0] * right[0] + p[1] * right[1] + p[2] * right[2];
    const limbs = perLimb(fb);
    const pts = [fb.com, ...limbs.map((c) => c.position)];
    const us = pts.map(u), vs = pts.map((p) => p[2]);
    const cu = (Math.min(...us) + Math.max(...us)) / 2, cv = (Math.min(...vs) + Math.max(...vs)) / 2;
    const span = Math.max(0.8, Math.max(...us) - Math.min(...us), Math.max(...vs) - Math.min(...vs));
    const px = (H * 0.55) / span;
    const X = (p: Vec3) => W / 2 + (u(p) - cu) * px, Y = (p: Vec3) => H / 2 - (p[2] - cv) * px;
    const weight = Math.max(1, norm(fb.gravity));
    const fpx = (H * 0.3) / weight;
    const arrow = (from: Vec3, f: Vec3, id: string, colour: string, label: string, dash = false) => {
      const x0 = X(from), y0 = Y(from), x1 = x0 + u(f) * fpx, y1 = y0 - f[2] * fpx;
      root.append(svg('line', {
        x1: x0, y1: y0, x2: x1, y2: y1, stroke: colour, 'stroke-width': 2.5, 'marker-end': `url(#teach-arrow-${id})`,
        ...(dash ? { 'stroke-dasharray': '5 3' } : {}), 'data-arrow': id,
      }));
      root.append(svg('text', { x: x1 + 4, y: y1 + (y1 > y0 ? 12 : -4), fill: colour, class: 'teach-label' }, label));
    };
    // Friction cones and ground.
    for (const c of limbs) {
      if (c.mu < 0) continue; // a grip: no cone
      const half = Math.atan(Math.max(0, c.mu));
      const nu = u(c.normal), nv = c.normal[2];
      const len = 40;
      for (const s of [-1, 1]) {
        const a = Math.atan2(nv, nu) + s * half;
        root.append(svg('line', {
          x1: X(c.position), y1: Y(c.position), x2: X(c.position) + Math.cos(a) * len, y2: Y(c.position) - Math.sin(a) * len,
          stroke: '#94a3b8', 'stroke-width': 1, 'data-cone': c.limb,
        }));
      }
    }
    const feet = limbs.filter((c) => c.normal[2] > 0.9);
    if (feet.length) {
      const z = Math.min(...feet.map((c) => c.position[2]));
      const yy = H / 2 - (z - cv) * px;
      root.append(svg('line', { x1: 8, y1: yy, x2: W - 8, y2: yy, stroke: '#64748b', 'stroke-width': 1.5 }));
    }
    // The body as its centre of mass.
    root.append(svg('circle', { cx: X(fb.com), cy: Y(fb.com), r: 7, fill: '#facc15', stroke: '#1f2937', 'stroke-width': 1.5 }));
    arrow(fb.com, fb.gravity, 'g', '#c0392b', `m g ${weight.toFixed(0)} N`);
    if (norm(fb.inertia) > 0.01 * weight) arrow(fb.com, fb.inertia, 'i', '#8e44ad', `−m c̈ ${norm(fb.inertia).toFixed(0)} N`);
    for (const c of limbs) arrow(c.position, c.force, 'f', '#2563eb', `${norm(c.force).toFixed(0)} N`);
    arrow(fb.com, fb.contactSum, 's', '#16a34a', `Σf ${norm(fb.contactSum).toFixed(0)} N`, true);
    if (fb.residualPct > 0.5) arrow(fb.com, fb.residual, 'r', '#ea580c', `residual ${norm(fb.residual).toFixed(0)} N`);
    this.diagram.replaceChildren(root);
  }
}
