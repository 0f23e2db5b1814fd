/**
 * The "Overlays" checkboxes: each toggles one of the player's overlays; and "See-through scene",
 * which draws the scene translucent (a scenario may start with it on: `see_through`).
 */
import type { OverlayId } from '../overlays/Overlay';
import type { Player } from '../player/Player';
import { byId, el } from './el';

const SEE_THROUGH_TITLE = 'Draw the scene translucent, to see the character inside it (the truck)';

export const OVERLAY_LABELS: { id: OverlayId; label: string; title: string }[] = [
  { id: 'contacts', label: 'Contact points', title: 'Contact points: amber when active, grey when free' },
  { id: 'forces', label: 'Contact forces', title: 'Force arrows, 1 m per body weight; green → red as the force nears the friction cone’s edge' },
  { id: 'com', label: 'Centre of mass', title: 'Centre of mass and its vertical projection on the ground' },
  { id: 'path', label: 'Centre-of-mass path', title: 'Where the centre of mass goes over the whole motion: full colour up to the shown frame, faded after it' },
  { id: 'support', label: 'Support polygon', title: 'Convex hull of the active contacts on the ground; green when the centre of mass projects inside' },
  { id: 'cones', label: 'Friction cones', title: 'Cones of half-angle atan μ at active contacts' },
  { id: 'gravity', label: 'Gravity', title: 'Body weight m·g at the centre of mass, 1 m per body weight' },
  { id: 'residual', label: 'Balance residual', title: 'The force Newton’s law still lacks, at the centre of mass (1 m per body weight)' },
  { id: 'penetration', label: 'Penetrations', title: 'Tint the character red in frames that penetrate the scene or itself by more than 1 mm' },
  { id: 'ghosts', label: 'Ghosts of phases', title: 'Translucent characters of the planner’s phases: initial, collision-free' },
];

export class OverlayPanel {
  private readonly seeThrough: HTMLInputElement;

  constructor(player: Player, private readonly onSeeThrough: (v: boolean) => void) {
    const box = byId<HTMLDivElement>('overlays');
    const inputs = new Map<OverlayId, HTMLInputElement>();
    for (const o of OVERLAY_LABELS) {
      const input = el('input', { type: 'checkbox', 'data-overlay': o.id, title: o.title, checked: player.isOverlayVisible(o.id) });
      input.onchange = () => player.setOverlayVisible(o.id, input.checked);
      inputs.set(o.id, input);
      box.append(el('label', { class: 'check', title: o.title }, input, ` ${o.label}`));
    }
    player.onOverlayChange((id, v) => {
      const input = inputs.get(id);
      if (input) input.checked = v;
    });
    this.seeThrough = el('input', { type: 'checkbox', 'data-view': 'see-through', title: SEE_THROUGH_TITLE });
    this.seeThrough.onchange = () => onSeeThrough(this.seeThrough.checked);
    box.append(el('label', { class: 'check', title: SEE_THROUGH_TITLE }, this.seeThrough, ' See-through scene'));
  }

  /** Sets the see-through switch (a scenario's default as it loads) and applies it. */
  setSeeThrough(v: boolean) {
    this.seeThrough.checked = v;
    this.onSeeThrough(v);
  }
}
