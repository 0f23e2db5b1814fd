/**
 * The plots strip: four uPlot charts of a motion (balance residual, normal force per limb, the
 * worst joint torque against its limit, penetration), sharing the time axis with the player. A
 * cursor line follows the clock; clicking a chart seeks to the clicked time.
 */
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import type { CharacterInfo, Motion } from '../planner/motion';
import { type MotionSeries, motionSeries } from './series';

interface ChartSpec {
  id: string;
  title: string;
  unit: string;
  series: { label: string; stroke: string; dash?: number[]; values: (s: MotionSeries) => (number | null)[] }[];
  /** What the caption says about frame `f` under the cursor, if anything. */
  readout?: (s: MotionSeries, f: number) => string;
}

const SPECS: ChartSpec[] = [
  { id: 'residual', title: 'Balance residual', unit: '% body weight', series: [{ label: 'residual', stroke: '#c0307a', values: (s) => s.residualPct }] },
  {
    id: 'forces', title: 'Normal contact force', unit: 'N', series: [
      { label: 'LF', stroke: '#3a6fb0', values: (s) => s.normalForce.left_foot },
      { label: 'RF', stroke: '#c8733a', values: (s) => s.normalForce.right_foot },
      { label: 'LH', stroke: '#7fa8dc', values: (s) => s.normalForce.left_hand },
      { label: 'RH', stroke: '#e3a97a', values: (s) => s.normalForce.right_hand },
    ],
  },
  {
    id: 'torque', title: 'Joint torque', unit: '% of limit', series: [
      { label: 'worst joint', stroke: '#4a5a6c', values: (s) => s.torquePct },
      { label: 'limit', stroke: '#d93a3a', dash: [4, 4], values: (s) => s.t.map(() => 100) },
    ],
    readout: (s, f) => {
      const joint = s.torqueJoint[f], pct = s.torquePct[f];
      return joint && pct !== null ? `${joint} ${Math.round(pct)} %` : '';
    },
  },
  {
    id: 'penetration', title: 'Penetration', unit: 'mm', series: [
      { label: 'scene', stroke: '#d93a3a', values: (s) => s.penetrationMm },
      { label: 'contact limbs', stroke: '#8a5cc2', values: (s) => s.contactLimbPenetrationMm },
      { label: 'self', stroke: '#e39a3a', values: (s) => s.selfPenetrationMm },
    ],
  },
];

const AXIS = { stroke: '#5b6573', grid: { stroke: '#e3e7ec', width: 1 }, ticks: { stroke: '#d4d9df', width: 1 }, font: '11px system-ui, sans-serif' };

/** Axis tick labels: 12.5, 250, 1.2k, 35k, 1.5M; below 0.01 as 2e-3 (0.002 is wider than the gutter). */
export function compact(v: number): string {
  const a = Math.abs(v);
  if (a > 0 && a < 0.01) {
    const e = Math.floor(Math.log10(a));
    return `${+(v / 10 ** e).toPrecision(2)}e${e}`;
  }
  if (a >= 1e6) return `${+(v / 1e6).toPrecision(3)}M`;
  if (a >= 1e3) return `${+(v / 1e3).toPrecision(3)}k`;
  return String(+v.toPrecision(3));
}

/** The index of the time in increasing `t` nearest to `x`. */
export function nearestFrame(t: readonly number[], x: number): number {
  let lo = 0, hi = t.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= x) lo = mid; else hi = mid;
  }
  return hi > lo && Math.abs(t[hi] - x) < Math.abs(x - t[lo]) ? hi : lo;
}

export class Plots {
  private charts: { plot: uPlot; cursor: HTMLDivElement; cell: HTMLElement; readout?: () => void }[] = [];
  private series: MotionSeries | null = null;
  /** The frame under the cursor (nearest to the clock's time). */
  private frame = 0;
  private readonly empty: HTMLElement;
  private readonly resizeObserver: ResizeObserver;
  private time = 0;

  /** `onSeek(t)` is called with a time (s) when a chart is clicked. */
  constructor(private readonly container: HTMLElement, private readonly onSeek: (t: number) => void) {
    this.empty = document.createElement('p');
    this.empty.className = 'plots-empty';
    this.empty.textContent = 'Plots of balance, contact forces, joint torque and penetration appear here once a motion is loaded.';
    container.append(this.empty);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
  }

  get chartCount(): number { return this.charts.length; }

  /** Shows the series of a motion (replacing any previous charts). */
  setMotion(m: Motion | null, c: CharacterInfo | null) {
    this.destroyCharts();
    this.empty.hidden = !!m;
    this.series = null;
    if (!m || !c) return;
    const s = motionSeries(m, c);
    this.series = s;
    for (const spec of SPECS) {
      const cell = document.createElement('figure');
      cell.className = 'plot';
      cell.dataset.plot = spec.id;
      cell.title = `${spec.title} (${spec.unit}) per frame — click to seek`;
      const caption = document.createElement('figcaption');
      const title = document.createElement('span');
      title.className = 'plot-title';
      title.textContent = spec.title;
      const unit = document.createElement('span');
      unit.className = 'plot-unit';
      unit.textContent = spec.unit;
      caption.append(title, unit);
      if (spec.series.length > 1) {
        for (const x of spec.series) {
          const key = document.createElement('span');
          key.className = 'plot-key';
          key.style.setProperty('--c', x.stroke);
          key.textContent = x.label;
          caption.append(key);
        }
      }
      let readout: (() => void) | undefined;
      if (spec.readout) {
        const text = document.createElement('span');
        text.className = 'plot-readout';
        caption.append(text);
        const say = spec.readout;
        readout = () => { text.textContent = say(s, this.frame); };
      }
      cell.append(caption);
      this.container.append(cell);
      const { width, height } = this.cellSize(cell);
      const plot = new uPlot({
        width, height,
        legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { show: false }, y: false },
        // One frame (a key pose) would get uPlot's default 0–100 s: show a second about it instead.
        scales: { x: s.t.length > 1 ? { time: false } : { time: false, range: [s.t[0] - 0.5, s.t[0] + 0.5] } },
        axes: [{ ...AXIS, size: 26 }, { ...AXIS, size: 46, values: (_u: uPlot, v: number[]) => v.map(compact) }],
        series: [{ label: 't (s)' }, ...spec.series.map((x) => ({ label: x.label, stroke: x.stroke, width: 1.5, dash: x.dash }))],
        // Its scales are set when uPlot first commits, after this constructor: place the cursor then.
        hooks: { ready: [() => this.setTime(this.time)] },
      }, [s.t, ...spec.series.map((x) => x.values(s))], cell);
      const cursor = document.createElement('div');
      cursor.className = 'plot-cursor';
      plot.over.append(cursor);
      plot.over.addEventListener('click', (e) => {
        const t = plot.posToVal(e.offsetX, 'x');
        if (Number.isFinite(t)) this.onSeek(t);
      });
      this.charts.push({ plot, cursor, cell, readout });
    }
    this.setTime(this.time);
  }

  /** Moves every chart's cursor line to time `t` (s). */
  setTime(t: number) {
    this.time = t;
    if (this.series) this.frame = nearestFrame(this.series.t, t);
    for (const { plot, cursor, readout } of this.charts) {
      const x = plot.valToPos(t, 'x');
      cursor.style.transform = `translateX(${Math.round(x)}px)`;
      readout?.();
    }
  }

  private cellSize(cell: HTMLElement) {
    const caption = cell.querySelector('figcaption') as HTMLElement;
    return {
      width: Math.max(120, cell.clientWidth - 4),
      height: Math.max(60, cell.clientHeight - caption.offsetHeight - 8),
    };
  }

  private resize() {
    for (const { plot, cell } of this.charts) plot.setSize(this.cellSize(cell));
    this.setTime(this.time);
  }

  private destroyCharts() {
    for (const { plot, cell } of this.charts) {
      plot.destroy();
      cell.remove();
    }
    this.charts = [];
  }

  dispose() {
    this.resizeObserver.disconnect();
    this.destroyCharts();
  }
}
