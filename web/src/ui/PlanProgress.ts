/**
 * The planning progress card (over the 3D view): one progress bar per planner phase (repair,
 * phases 1–3, metrics), each `role="progressbar"` with `aria-valuenow` (0–100) and a label, the
 * latest cost terms (once done, phase 3's last, with its iterations and why it stopped), the
 * elapsed time, and the planner's notes (diagnostics). Once a plan has finished, its bars (all
 * full) are hidden and the card keeps its summary and notes, so it covers less of the view; a
 * cancelled or failed plan keeps them, to show where it stopped.
 */
import { PHASES, type Phase, type PlanReport, type PlanResult, type Progress } from '../planner/protocol';
import { byId, el } from './el';

const LABELS: Record<Phase, string> = {
  repair: 'Repair key poses',
  phase1: 'Phase 1 · interpolate',
  phase2: 'Phase 2 · collision-free',
  phase3: 'Phase 3 · balance',
  metrics: 'Metrics',
};

/** Cost term names as the core reports them → short captions with units. */
function costText(name: string, v: number): string {
  const num = Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-2 && v !== 0) ? v.toExponential(2) : v.toFixed(3);
  if (name.endsWith('_m')) return `${name.slice(0, -2).replace(/_/g, ' ')} ${(v * 1000).toFixed(1)} mm`;
  return `${name.replace(/_/g, ' ')} ${num}`;
}

/** Why phase 3 stopped (result.json `phase3.stop`), in words. */
const STOPS: Record<string, string> = {
  Reached: 'quality bars reached', QualityStalled: 'quality stopped improving', Converged: 'converged',
  Stalled: 'cost stopped decreasing', MaxIterations: 'iteration limit', Interrupted: 'interrupted', NotFinite: 'numbers not finite',
};

/** The line the card ends on: phase 3's iterations, why it stopped and its final cost terms. */
export function phase3Summary(p: NonNullable<PlanReport['phase3']>): string {
  const from = p.start === 'previous_plan' ? ', from the last plan' : '';
  const terms = ['balance', 'collision', 'slip', 'torque'].filter((k) => Number.isFinite(p.worst?.[k]));
  const costs = terms.length ? `: ${terms.map((k) => costText(k, p.worst![k])).join(' · ')}` : '';
  return `${LABELS.phase3}, ${p.iterations} iterations (${STOPS[p.stop] ?? p.stop}${from})${costs}`;
}

export class PlanProgress {
  private readonly card = byId<HTMLElement>('progress');
  private readonly title = byId<HTMLElement>('progress-title');
  private readonly time = byId<HTMLElement>('progress-time');
  private readonly costs = byId<HTMLElement>('progress-costs');
  private readonly notes = byId<HTMLUListElement>('progress-notes');
  private readonly bars = new Map<Phase, { bar: HTMLElement; fill: HTMLElement; value: HTMLElement }>();
  private events = 0;

  constructor() {
    const list = byId<HTMLOListElement>('progress-phases');
    for (const p of PHASES) {
      const fill = el('div', { class: 'bar-fill' });
      const bar = el('div', {
        class: 'bar', role: 'progressbar', 'aria-label': LABELS[p], 'aria-valuemin': '0', 'aria-valuemax': '100',
        'aria-valuenow': '0', 'data-phase': p, title: `${LABELS[p]}: how much of this phase is done`,
      }, fill);
      const value = el('span', { class: 'phase-value', 'aria-hidden': 'true' }, '');
      list.append(el('li', { class: 'phase', 'data-phase': p }, el('span', { class: 'phase-name' }, LABELS[p]), bar, value));
      this.bars.set(p, { bar, fill, value });
    }
    byId<HTMLButtonElement>('progress-close').onclick = () => this.hide();
  }

  private set(p: Phase, fraction: number) {
    const b = this.bars.get(p)!;
    const pct = Math.round(Math.max(0, Math.min(1, fraction)) * 100);
    b.bar.setAttribute('aria-valuenow', String(pct));
    b.fill.style.width = `${pct}%`;
    b.value.textContent = `${pct}%`;
  }

  /** A new plan starts: every bar at 0. */
  start() {
    this.events = 0;
    for (const p of PHASES) this.set(p, 0);
    this.card.hidden = false;
    Object.assign(this.card.dataset, { state: 'running', phase: '', events: '0' });
    this.title.textContent = 'Planning…';
    this.time.textContent = '';
    this.costs.textContent = '';
    this.notes.replaceChildren();
  }

  /** A progress message: earlier phases are complete, this one at its fraction. */
  update(m: Progress) {
    const i = PHASES.indexOf(m.phase);
    if (i < 0) return;
    PHASES.forEach((p, j) => { if (j < i) this.set(p, 1); });
    this.set(m.phase, m.fraction);
    this.events++;
    Object.assign(this.card.dataset, { phase: m.phase, events: String(this.events) });
    this.time.textContent = `${(m.elapsedMs / 1000).toFixed(1)} s`;
    const terms = Object.entries(m.costs);
    if (terms.length) {
      this.costs.textContent = `${LABELS[m.phase]}, iteration ${m.iteration}: ${terms.map(([k, v]) => costText(k, v)).join(' · ')}`;
    }
  }

  /** The plan came back (finished or cancelled). */
  done(r: PlanResult) {
    this.card.dataset.state = r.cancelled ? 'cancelled' : 'done';
    this.title.textContent = r.cancelled ? 'Cancelled · best so far' : 'Planned';
    this.time.textContent = `${(r.elapsedMs / 1000).toFixed(1)} s`;
    // The last progress message is rate-limited and may be from long before the end.
    if (r.report.phase3) this.costs.textContent = phase3Summary(r.report.phase3);
    for (const d of r.report.diagnostics ?? []) this.notes.append(el('li', {}, d));
  }

  /** The plan failed or was stopped without a result. */
  stopped(message: string) {
    this.card.dataset.state = 'failed';
    this.title.textContent = message;
  }

  hide() {
    this.card.hidden = true;
  }

  /** Progress messages seen in the current plan. */
  get eventCount() { return this.events; }
}
