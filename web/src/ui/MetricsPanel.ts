/** The "Metrics" table: summary figures of the loaded motion (a dash for each before one is loaded). */
import type { Motion } from '../planner/motion';
import type { PlanReport } from '../planner/protocol';
import { motionSummary } from '../plots/series';
import { byId, el } from './el';

const ROWS: { key: string; label: string; title: string; value: (s: ReturnType<typeof motionSummary>) => string }[] = [
  { key: 'duration', label: 'Duration', title: 'Length of the motion', value: (s) => `${s.duration.toFixed(2)} s` },
  { key: 'frames', label: 'Frames', title: 'Number of frames and mean frame rate', value: (s) => (s.frames > 1 ? `${s.frames} @ ${s.fps.toFixed(0)} fps` : `${s.frames} (a pose)`) },
  { key: 'maxResidual', label: 'Max residual', title: 'Largest force balance residual, % of body weight', value: (s) => `${s.maxResidualPct.toFixed(1)} % BW` },
  { key: 'meanResidual', label: 'Mean residual', title: 'Mean force balance residual, % of body weight', value: (s) => `${s.meanResidualPct.toFixed(1)} % BW` },
  { key: 'moment', label: 'Max moment residual', title: 'Largest moment residual about the centre of mass', value: (s) => `${s.maxMomentResidual.toFixed(1)} N·m` },
  { key: 'penetration', label: 'Max penetration', title: 'Deepest penetration into the scene', value: (s) => `${s.maxPenetrationMm.toFixed(1)} mm` },
  { key: 'self', label: 'Max self-penetration', title: 'Deepest penetration between two body parts', value: (s) => `${s.maxSelfPenetrationMm.toFixed(1)} mm` },
  { key: 'penFrames', label: 'Penetrating frames', title: 'Frames penetrating by more than 1 mm (scene or self)', value: (s) => String(s.penetratingFrames) },
  { key: 'torque', label: 'Mean torque cost', title: 'Mean over frames of the sum of squared joint torques', value: (s) => `${s.meanTorqueCost.toExponential(2)} N²·m²` },
];

/** Rows from the planner's own summary (result.json `metrics` and `timings_ms`). */
const REPORT_ROWS: { key: string; label: string; title: string; value: (r: PlanReport) => string; detail?: (r: PlanReport) => string }[] = [
  { key: 'planTime', label: 'Planning time', title: 'Wall time of the plan in the planner (result.json timings_ms.total)', value: (r) => `${(r.timings_ms.total / 1000).toFixed(2)} s` },
  { key: 'rmsResidual', label: 'RMS residual', title: 'Root mean square force balance residual over frames, % of body weight (planner summary)', value: (r) => `${r.metrics.rms_force_residual_pct_weight.toFixed(2)} % BW` },
  { key: 'slip', label: 'Max contact slip', title: 'Largest distance of a held contact point from its target (planner summary)', value: (r) => `${(r.metrics.max_contact_slip_m * 1000).toFixed(1)} mm` },
  {
    key: 'keyContacts', label: 'Key-pose contact miss',
    title: 'Farthest a contact a limb only touches at its key pose (a foot landing at the last one, lifting off at the first) ends from its spot there; the plan notes each over 2 cm (planner summary)',
    value: (r) => r.metrics.max_key_contact_miss_m === undefined ? '—' : `${(r.metrics.max_key_contact_miss_m * 1000).toFixed(1)} mm`,
  },
  {
    key: 'contactLimbs', label: 'Contact-limb depth',
    title: 'Deepest penetration into the scene of a hand or foot that holds, takes or leaves a contact; such limbs are left out of Max penetration, since a gripping hand wraps its hold (planner summary)',
    value: (r) => r.metrics.max_contact_limb_penetration_m === undefined ? '—' : `${(r.metrics.max_contact_limb_penetration_m * 1000).toFixed(1)} mm`,
  },
  { key: 'cones', label: 'Friction cone violations', title: 'Contact forces outside their friction cone (planner summary)', value: (r) => String(r.metrics.friction_cone_violations) },
  {
    key: 'limits', label: 'Limit violations',
    title: 'Frame·joints outside their position limits (and by how much at most) / over their torque limit (planner summary)',
    value: (r) => {
      const m = r.metrics;
      const by = m.joint_limit_violations > 0 ? ` (≤ ${((m.max_joint_limit_excess ?? 0) * 180 / Math.PI).toFixed(2)}°)` : '';
      return `${m.joint_limit_violations}${by} / ${m.torque_limit_violations}`;
    },
  },
  {
    key: 'peakTorque', label: 'Peak torque',
    title: 'The largest joint torque as a share of its effort limit (planner summary); hover the value for the joints over their limits',
    value: (r) => r.metrics.max_torque_ratio === undefined ? '—' : `${(r.metrics.max_torque_ratio * 100).toFixed(0)} % of limit`,
    detail: (r) => {
      const over = r.metrics.torque_limit_by_joint ?? [];
      if (over.length === 0) return r.metrics.max_torque_ratio === undefined ? '' : 'No joint over its torque limit';
      return `Over their torque limit: ${over.map((o) => `${o.joint} ${o.frames} frames (up to ${(o.max_ratio * 100).toFixed(0)} %)`).join(', ')}`;
    },
  },
  { key: 'rmsTorque', label: 'RMS torque', title: 'RMS over frames of the RMS actuated joint torque (planner summary)', value: (r) => `${r.metrics.rms_torque_nm.toFixed(1)} N·m` },
];

export class MetricsPanel {
  private readonly cells = new Map<string, HTMLTableCellElement>();

  constructor() {
    const body = byId<HTMLTableElement>('metrics').tBodies[0];
    for (const r of [...ROWS, ...REPORT_ROWS]) {
      const td = el('td', { 'data-metric': r.key }, '—');
      this.cells.set(r.key, td);
      body.append(el('tr', { title: r.title }, el('th', { scope: 'row' }, r.label), td));
    }
  }

  /** The planner's summary of the shown plan (null: none, e.g. a key pose is shown). */
  setReport(r: PlanReport | null) {
    for (const row of REPORT_ROWS) {
      const td = this.cells.get(row.key)!;
      td.textContent = r ? row.value(r) : '—';
      if (row.detail) td.title = r ? row.detail(r) : '';
    }
  }

  setMotion(m: Motion | null) {
    const s = m ? motionSummary(m) : null;
    for (const r of ROWS) this.cells.get(r.key)!.textContent = s ? r.value(s) : '—';
  }
}
