/** The "Metrics" table: summary figures of the loaded motion (a dash for each before one is loaded). */
import type { Motion } from '../planner/motion';
import { motionSummary } from '../plots/series';
import { byId, el } from './el';

const ROWS: { key: string; label: string; title: string; value: (s: ReturnType<typeof motionSummary>) => string }[] = [
  { key: 'duration', label: 'Duration', title: 'Length of the motion', value: (s) => `${s.duration.toFixed(2)} s` },
  { key: 'frames', label: 'Frames', title: 'Number of frames and mean frame rate', value: (s) => `${s.frames} @ ${s.fps.toFixed(0)} fps` },
  { key: 'maxResidual', label: 'Max residual', title: 'Largest force balance residual, % of body weight', value: (s) => `${s.maxResidualPct.toFixed(1)} % BW` },
  { key: 'meanResidual', label: 'Mean residual', title: 'Mean force balance residual, % of body weight', value: (s) => `${s.meanResidualPct.toFixed(1)} % BW` },
  { key: 'moment', label: 'Max moment residual', title: 'Largest moment residual about the centre of mass', value: (s) => `${s.maxMomentResidual.toFixed(1)} N·m` },
  { key: 'penetration', label: 'Max penetration', title: 'Deepest penetration into the scene', value: (s) => `${s.maxPenetrationMm.toFixed(1)} mm` },
  { key: 'self', label: 'Max self-penetration', title: 'Deepest penetration between two body parts', value: (s) => `${s.maxSelfPenetrationMm.toFixed(1)} mm` },
  { key: 'penFrames', label: 'Penetrating frames', title: 'Frames penetrating by more than 1 mm (scene or self)', value: (s) => String(s.penetratingFrames) },
  { key: 'torque', label: 'Mean torque cost', title: 'Mean over frames of the sum of squared joint torques', value: (s) => `${s.meanTorqueCost.toExponential(2)} N²·m²` },
];

export class MetricsPanel {
  private readonly cells = new Map<string, HTMLTableCellElement>();

  constructor() {
    const body = byId<HTMLTableElement>('metrics').tBodies[0];
    for (const r of ROWS) {
      const td = el('td', { 'data-metric': r.key }, '—');
      this.cells.set(r.key, td);
      body.append(el('tr', { title: r.title }, el('th', { scope: 'row' }, r.label), td));
    }
  }

  setMotion(m: Motion | null) {
    const s = m ? motionSummary(m) : null;
    for (const r of ROWS) this.cells.get(r.key)!.textContent = s ? r.value(s) : '—';
  }
}
