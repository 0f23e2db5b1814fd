/**
 * The "Key poses" panel: the timeline list (start time, contact chips LF/RF/LH/RH that toggle the
 * contact, segment duration input) and the add / duplicate / delete / move buttons. Every edit
 * goes through the store as a command.
 */
import {
  addKeyPose, canDelete, canMove, deleteKeyPose, duplicateKeyPose, moveKeyPose, setDuration, toggleContact,
} from '../state/commands';
import { isContactActive, LIMB_NAME, LIMB_SHORT, LIMBS, timelineDuration } from '../state/Project';
import type { Store } from '../state/Store';
import { byId, el } from './el';

export class KeyPosePanel {
  private readonly list = byId<HTMLOListElement>('keyposes');
  private readonly total = byId<HTMLParagraphElement>('timeline-total');
  private readonly buttons = {
    add: byId<HTMLButtonElement>('kp-add'), duplicate: byId<HTMLButtonElement>('kp-duplicate'),
    del: byId<HTMLButtonElement>('kp-delete'), up: byId<HTMLButtonElement>('kp-up'), down: byId<HTMLButtonElement>('kp-down'),
  };
  private readonly unsubscribe: () => void;

  constructor(private readonly store: Store, private readonly onError: (message: string) => void) {
    const b = this.buttons;
    b.add.onclick = () => this.run(() => addKeyPose(store.project, store.selectedId));
    b.duplicate.onclick = () => this.run(() => duplicateKeyPose(store.project, store.selectedId));
    b.del.onclick = () => this.run(() => deleteKeyPose(store.project, store.selectedId));
    b.up.onclick = () => this.run(() => moveKeyPose(store.project, store.selectedId, -1));
    b.down.onclick = () => this.run(() => moveKeyPose(store.project, store.selectedId, 1));
    this.unsubscribe = store.subscribe(() => this.render());
    this.render();
  }

  private run(make: () => Parameters<Store['run']>[0]) {
    try {
      this.store.run(make());
    } catch (e) {
      this.onError(e instanceof Error ? e.message : String(e));
    }
  }

  render() {
    const p = this.store.project, sel = this.store.selectedId;
    const focusedId = (document.activeElement as HTMLElement | null)?.dataset?.focusKey;
    this.list.replaceChildren();
    let t = 0;
    p.keyPoses.forEach((k, i) => {
      const n = i + 1;
      const last = i === p.keyPoses.length - 1;
      const selected = k.id === sel;
      const select = el('button', {
        type: 'button', class: 'kp-select', 'aria-pressed': String(selected), 'data-focus-key': `${k.id}:select`,
        'aria-label': `Key pose ${n}`, title: `Select key pose ${n} (starts at ${t.toFixed(2)} s)`,
      }, el('span', { class: 'kp-index' }, String(n)), el('span', { class: 'kp-time' }, `${t.toFixed(2)} s`));
      select.onclick = () => this.store.select(k.id);
      const chips = el('div', { class: 'chips', role: 'group', 'aria-label': `Contacts of key pose ${n}` });
      for (const limb of LIMBS) {
        const on = isContactActive(k, limb);
        const chip = el('button', {
          type: 'button', class: 'chip', 'aria-pressed': String(on), 'data-limb': limb, 'data-focus-key': `${k.id}:${limb}`,
          'aria-label': `${LIMB_NAME[limb]} contact in key pose ${n}`,
          title: `${on ? 'Release' : 'Add'} the ${LIMB_NAME[limb]} contact in key pose ${n}`,
        }, LIMB_SHORT[limb]);
        chip.onclick = () => this.run(() => toggleContact(this.store.project, k.id, limb));
        chips.append(chip);
      }
      // Shown to the millisecond (an imported clip's 0.99996 s reads 1, not a cut-off 0.999).
      const shown = String(+k.duration.toFixed(3));
      const dur = el('input', {
        type: 'number', class: 'kp-duration', min: '0.05', max: '60', step: '0.05', value: last ? '' : shown,
        placeholder: last ? '—' : undefined,
        'data-focus-key': `${k.id}:duration`, disabled: last,
        'aria-label': `Duration after key pose ${n} (s)`,
        title: last ? 'The last key pose ends the motion: no segment follows it' : `Seconds from key pose ${n} to key pose ${n + 1}`,
      });
      dur.onchange = () => {
        const v = Number(dur.value);
        if (v === k.duration || dur.value === shown) return;
        try {
          this.store.run(setDuration(this.store.project, k.id, v));
        } catch (e) {
          dur.value = shown;
          this.onError(e instanceof Error ? e.message : String(e));
        }
      };
      const durLabel = el('label', { class: 'kp-duration-field', title: dur.title },
        el('span', { 'aria-hidden': 'true', class: 'kp-duration-caption' }, last ? 'End of motion' : `To key pose ${n + 1}`),
        dur, el('span', { 'aria-hidden': 'true' }, 's'));
      const li = el('li', { class: `kp${selected ? ' selected' : ''}${last ? ' last' : ''}`, 'data-id': k.id }, select, chips, durLabel);
      li.addEventListener('click', (e) => { if (e.target === li) this.store.select(k.id); });
      this.list.append(li);
      if (!last) t += k.duration;
    });
    this.total.textContent = `${p.keyPoses.length} key pose${p.keyPoses.length === 1 ? '' : 's'} · ${timelineDuration(p).toFixed(2)} s`;
    const b = this.buttons;
    b.del.disabled = !canDelete(p);
    b.up.disabled = !canMove(p, sel, -1);
    b.down.disabled = !canMove(p, sel, 1);
    if (focusedId) (this.list.querySelector(`[data-focus-key="${CSS.escape(focusedId)}"]`) as HTMLElement | null)?.focus();
  }

  dispose() {
    this.unsubscribe();
  }
}
