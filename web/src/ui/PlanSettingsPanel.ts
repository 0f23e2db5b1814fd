/**
 * The "Planner settings" section: the project's settings over the scenario's own (friction,
 * key-pose velocities, phase-3 iterations, time budget, seed; `ProjectSettings`). An empty field
 * is the scenario's value. Each change is one undoable edit; a value out of range is named under
 * the fields and changes nothing. The next plan sends them (`planParams`).
 */
import { setSetting } from '../state/commands';
import { checkSetting, type KeyVelocities, type NumericSetting, SETTING_RANGES } from '../state/Project';
import type { Store } from '../state/Store';
import { byId } from './el';

/** Each numeric field: its input's id and the name the messages and undo labels use. */
const FIELDS: { key: NumericSetting; id: string; name: string }[] = [
  { key: 'friction', id: 'setting-friction', name: 'friction' },
  { key: 'iterations', id: 'setting-iterations', name: 'phase-3 iterations' },
  { key: 'timeBudget', id: 'setting-time-budget', name: 'time budget' },
  { key: 'seed', id: 'setting-seed', name: 'seed' },
];

export class PlanSettingsPanel {
  private readonly velocities = byId<HTMLSelectElement>('setting-key-velocities');
  private readonly error = byId<HTMLElement>('settings-error');
  private readonly inputs = new Map<NumericSetting, HTMLInputElement>();

  constructor(private readonly store: Store) {
    for (const f of FIELDS) {
      const input = byId<HTMLInputElement>(f.id);
      const [lo, hi, , whole] = SETTING_RANGES[f.key];
      input.min = String(lo);
      input.max = String(hi);
      if (whole) input.step = '1';
      input.onchange = () => this.commit(f.key, f.name, input);
      this.inputs.set(f.key, input);
    }
    this.velocities.onchange = () => {
      const v = this.velocities.value;
      const next = v === '' ? undefined : (v as KeyVelocities);
      if (next !== store.project.settings.keyVelocities) store.run(setSetting(store.project, 'keyVelocities', next, 'key-pose velocities'));
    };
    // An undo, a redo or another project shows what the project holds; another edit leaves a
    // field the user is still correcting (marked invalid) as it is.
    store.subscribe((_, change) => { if (change.projectChanged) this.render(change.kind !== 'do'); });
    this.render(true);
  }

  /** A field was changed: the setting takes its value, or the message says what is wrong with it. */
  private commit(key: NumericSetting, name: string, input: HTMLInputElement) {
    const text = input.value.trim();
    let value: number | undefined;
    if (input.validity.badInput) {
      this.fail(input, key, `${capital(name)} must be a number`);
      return;
    }
    if (text !== '') {
      const c = checkSetting(key, Number(text));
      if ('problem' in c) {
        this.fail(input, key, `${capital(name)} ${c.problem}`);
        return;
      }
      value = c.value;
    }
    input.removeAttribute('aria-invalid');
    if (![...this.inputs.values()].some((i) => i.getAttribute('aria-invalid') === 'true')) this.error.textContent = '';
    if (value !== this.store.project.settings[key]) this.store.run(setSetting(this.store.project, key, value, name));
  }

  private fail(input: HTMLInputElement, key: NumericSetting, message: string) {
    input.setAttribute('aria-invalid', 'true');
    this.error.textContent = `${message}; the project keeps ${this.store.project.settings[key] ?? "the scenario's value"}.`;
  }

  /** Shows the project's settings; `all`: also over fields marked invalid (and their message). */
  private render(all: boolean) {
    const s = this.store.project.settings;
    for (const [key, input] of this.inputs) {
      if (!all && input.getAttribute('aria-invalid') === 'true') continue;
      const v = s[key];
      input.value = v === undefined ? '' : String(v);
      input.removeAttribute('aria-invalid');
    }
    this.velocities.value = s.keyVelocities ?? '';
    if (all) this.error.textContent = '';
  }
}

const capital = (s: string) => s[0].toUpperCase() + s.slice(1);
