/** The transport bar: play/pause, frame steps, loop, speed, the time scrubber and frame counter. */
import { type PlaybackClock, SPEEDS } from '../player/PlaybackClock';
import { byId, el } from './el';

export class Transport {
  private readonly play = byId<HTMLButtonElement>('play');
  private readonly back = byId<HTMLButtonElement>('step-back');
  private readonly forward = byId<HTMLButtonElement>('step-forward');
  private readonly loop = byId<HTMLInputElement>('loop');
  private readonly speed = byId<HTMLSelectElement>('speed');
  private readonly time = byId<HTMLInputElement>('time');
  private readonly frame = byId<HTMLOutputElement>('frame');

  constructor(private readonly clock: PlaybackClock) {
    for (const s of SPEEDS) this.speed.append(el('option', { value: String(s), selected: s === clock.speed }, `${s}×`));
    this.play.onclick = () => clock.toggle();
    this.back.onclick = () => clock.step(-1);
    this.forward.onclick = () => clock.step(1);
    this.loop.checked = clock.loop;
    this.loop.onchange = () => { clock.loop = this.loop.checked; };
    this.speed.onchange = () => { clock.speed = Number(this.speed.value); };
    this.time.oninput = () => clock.seek(Number(this.time.value));
    clock.subscribe(() => this.render());
    this.render();
  }

  render() {
    const c = this.clock, has = c.frames > 0;
    for (const b of [this.play, this.back, this.forward]) b.disabled = !has;
    this.time.disabled = !has;
    this.play.setAttribute('aria-pressed', String(c.playing));
    this.play.querySelector('path')!.setAttribute('d', c.playing ? 'M3.5 2.5h3v11h-3zM9.5 2.5h3v11h-3z' : 'M4 2.5v11l9-5.5z');
    this.play.title = c.playing ? 'Pause (Space)' : 'Play (Space)';
    this.time.min = String(c.start);
    this.time.max = String(c.end);
    if (document.activeElement !== this.time || c.playing) this.time.value = String(c.time);
    this.frame.textContent = has ? `${c.frame + 1} / ${c.frames} · ${c.time.toFixed(2)} s` : 'no motion';
    this.frame.dataset.frame = String(has ? c.frame : -1);
  }
}
