/** The "Overlays" checkboxes: each toggles one of the player's overlays. */
import type { OverlayId } from '../overlays/Overlay';
import type { Player } from '../player/Player';
import { byId, el } from './el';

export const OVERLAY_LABELS: { id: OverlayId; label: string; title: string }[] = [
  { id: 'contacts', label: 'Contact points', title: 'Contact points: amber when active, grey when free' },
  { id: 'forces', label: 'Contact forces', title: 'Force arrows, 1 m per body weight; green → red as the force nears the friction cone’s edge' },
  { id: 'com', label: 'Centre of mass', title: 'Centre of mass and its vertical projection on the ground' },
  { id: 'support', label: 'Support polygon', title: 'Convex hull of the active contacts on the ground; green when the centre of mass projects inside' },
  { id: 'cones', label: 'Friction cones', title: 'Cones of half-angle atan μ at active contacts' },
  { id: 'gravity', label: 'Gravity', title: 'Body weight m·g at the centre of mass, 1 m per body weight' },
  { id: 'residual', label: 'Balance residual', title: 'The force Newton’s law still lacks, at the centre of mass (1 m per body weight)' },
  { id: 'penetration', label: 'Penetrations', title: 'Tint the character red in frames that penetrate the scene or itself by more than 1 mm' },
  { id: 'ghosts', label: 'Ghosts of phases', title: 'Translucent characters of the planner’s phases: initial, collision-free' },
];

export class OverlayPanel {
  constructor(player: Player) {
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
  }
}
