/**
 * `<poise-player>`: a planned motion playing in any page, in a shadow DOM of its own, with its own
 * renderer (`Viewport`), `Player` and clock, so several can play on one page.
 *
 * Attributes:
 * - `src`: a playable motion file (`motion.json`: `poise plan`, or the app's "Motion JSON"
 *   export), played as it is; or a project file (`.poise.json`) or an app share link
 *   (`…#project=…`), which the element plans first in a worker with the single-threaded wasm
 *   build (loaded only then; no cross-origin isolation needed).
 * - `autoplay`: play once loaded. `loop`: start again at the end. `follow`: the camera travels
 *   with the character (F toggles it once the view has focus).
 * - `overlays`: comma list of the app's overlay names (`contacts, forces, cones, com, support,
 *   gravity, residual, penetration, ghosts`); absent: the app's defaults; empty: none.
 * - `camera`: `default`, `front`, `back`, `left`, `right`, `top`, or `x,y,z` (a point in the
 *   planner's frame, m, to look from at the motion).
 *
 * Scripting: `play()`, `pause()`, `currentTime`, `duration`, `frame`, `frames`, `paused`,
 * `state` (`empty`, `loading`, `planning`, `ready`, `error`), `error`; events `load` and
 * `error` (a CustomEvent whose `detail` is the message).
 */
import type { OverlayId } from '../overlays/Overlay';
import type { Progress } from '../planner/protocol';
import { Player } from '../player/Player';
import { installShortcuts } from '../ui/shortcuts';
import { Transport } from '../ui/Transport';
import { Viewport } from '../viewport/Viewport';
import { type Camera, OVERLAY_IDS, parseCamera, parseOverlays } from './options';
import css from './player.css?inline';
import { readSource } from './source';

export type PlayerState = 'empty' | 'loading' | 'planning' | 'ready' | 'error';

const PHASE_NAMES: Record<Progress['phase'], string> = {
  repair: 'repairing the key poses', phase1: 'phase 1 (interpolation)', phase2: 'phase 2 (collisions)',
  phase3: 'phase 3 (balance)', metrics: 'measuring',
};

const message = (e: unknown) => (e instanceof Error ? e.message : String(e));

function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, html = ''): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (html) e.innerHTML = html;
  return e;
}

export class PoisePlayerElement extends HTMLElement {
  static readonly observedAttributes = ['src', 'loop', 'overlays', 'camera', 'follow'];

  /** Where the scenario files are (a project names one); the entry module sets it beside its own folder. */
  static scenarioBase = new URL('scenarios/', document.baseURI);

  private readonly root: ShadowRoot;
  private readonly group: HTMLDivElement;
  private readonly stage: HTMLDivElement;
  private readonly status: HTMLDivElement;
  private readonly failure: HTMLDivElement;
  private readonly playButton: HTMLButtonElement;
  private readonly scrubber: HTMLInputElement;
  private readonly counter: HTMLOutputElement;
  private view: { viewport: Viewport; player: Player; unbind: () => void } | null = null;
  private loading: AbortController | null = null;
  private state_: PlayerState = 'empty';
  private error_ = '';

  constructor() {
    super();
    this.root = this.attachShadow({ mode: 'open' });
    const style = h('style');
    style.textContent = css;
    this.group = h('div', { class: 'frame', role: 'group', 'aria-label': 'Motion player' });
    this.stage = h('div', { class: 'stage' });
    this.status = h('div', { class: 'message', role: 'status', 'aria-live': 'polite', hidden: '' });
    this.failure = h('div', { class: 'message error', role: 'alert', hidden: '' });
    this.stage.append(this.status, this.failure);
    this.playButton = h('button', { type: 'button', class: 'play', 'aria-label': 'Play', 'aria-pressed': 'false', title: 'Play (Space)', disabled: '' },
      '<svg aria-hidden="true" viewBox="0 0 16 16" width="14" height="14"><path d="M4 2.5v11l9-5.5z" fill="currentColor"/></svg>');
    this.scrubber = h('input', { type: 'range', class: 'time', min: '0', max: '0', step: 'any', value: '0', 'aria-label': 'Time', title: 'Time (Home / End jump to the ends)', disabled: '' });
    this.counter = h('output', { class: 'counter', 'aria-label': 'Frame', title: 'Shown frame / number of frames, and time' }, '–');
    const controls = h('div', { class: 'controls', role: 'toolbar', 'aria-label': 'Playback' });
    controls.append(this.playButton, this.scrubber, this.counter);
    this.group.append(this.stage, controls);
    this.root.append(style, this.group);
  }

  // ---- scripting API -------------------------------------------------------------------------
  get state(): PlayerState { return this.state_; }
  /** The message shown when `state` is `error`. */
  get error(): string { return this.error_; }
  get currentTime(): number { return this.view?.player.clock.time ?? 0; }
  set currentTime(t: number) { this.view?.player.clock.seek(t); }
  get duration(): number {
    const c = this.view?.player.clock;
    return c && c.frames ? c.end - c.start : 0;
  }
  get frame(): number { return this.view?.player.frame ?? -1; }
  get frames(): number { return this.view?.player.clock.frames ?? 0; }
  get paused(): boolean { return !(this.view?.player.clock.playing ?? false); }
  play() { this.view?.player.clock.play(); }
  pause() { this.view?.player.clock.pause(); }

  // ---- lifecycle -----------------------------------------------------------------------------
  connectedCallback() {
    if (this.view) return;
    const viewport = new Viewport(this.stage);
    viewport.controls.enableZoom = false; // the wheel scrolls the page the player sits in
    viewport.renderer.domElement.tabIndex = 0; // keys (Space, arrows) act once the view has focus
    this.stage.prepend(viewport.renderer.domElement);
    const player = new Player(viewport);
    const c = player.clock;
    new Transport(c, { play: this.playButton, time: this.scrubber, frame: this.counter });
    const unbind = installShortcuts(this.root, {
      togglePlay: () => c.toggle(), step: (d) => c.step(d), first: () => c.seekFrame(0), last: () => c.seekFrame(c.frames - 1),
      undo: () => {}, redo: () => {}, toggleFollow: () => player.setFollow(!player.follow),
    });
    this.view = { viewport, player, unbind };
    this.applyOverlays();
    this.applyLoop();
    this.applyFollow();
    this.applyCamera(false);
    void this.load();
  }

  disconnectedCallback() {
    this.loading?.abort();
    this.loading = null;
    if (!this.view) return;
    this.view.unbind();
    this.view.player.dispose();
    this.view.viewport.dispose();
    this.view = null;
  }

  attributeChangedCallback(name: string, old: string | null, value: string | null) {
    if (!this.view || old === value) return;
    if (name === 'src') void this.load();
    else if (name === 'loop') this.applyLoop();
    else if (name === 'overlays') this.applyOverlays();
    else if (name === 'camera') this.applyCamera(true);
    else if (name === 'follow') this.applyFollow();
  }

  // ---- attributes ----------------------------------------------------------------------------
  private applyLoop() {
    if (this.view) this.view.player.clock.loop = this.hasAttribute('loop');
  }

  private applyFollow() {
    if (this.view) this.view.player.setFollow(this.hasAttribute('follow'));
  }

  private applyOverlays() {
    if (!this.view) return;
    const { visible, unknown } = parseOverlays(this.getAttribute('overlays'));
    if (unknown.length) console.warn(`<poise-player>: unknown overlays ${unknown.join(', ')} (known: ${OVERLAY_IDS.join(', ')})`);
    for (const id of Object.keys(visible) as OverlayId[]) this.view.player.setOverlayVisible(id, visible[id]);
  }

  private camera(): Camera {
    try {
      return parseCamera(this.getAttribute('camera'));
    } catch (e) {
      console.warn(`<poise-player>: ${message(e)}; using the default view`);
      return parseCamera(null);
    }
  }

  /** Points the camera; `refit`: frame the loaded motion again (a preset keeps only the direction). */
  private applyCamera(refit: boolean) {
    if (!this.view) return;
    const cam = this.camera(), { viewport, player } = this.view;
    if ('direction' in cam) {
      viewport.setViewDirection(...cam.direction);
      if (refit) player.focus();
    } else if (player.motion) {
      viewport.lookFrom(...cam.position);
    }
  }

  // ---- loading -------------------------------------------------------------------------------
  private setState(s: PlayerState, text = '') {
    this.state_ = s;
    this.status.hidden = !(s === 'loading' || s === 'planning');
    if (!this.status.hidden) this.status.textContent = text;
    this.failure.hidden = s !== 'error';
  }

  private fail(src: string, e: unknown) {
    const name = decodeURIComponent(new URL(src, document.baseURI).pathname.split('/').pop() || src);
    this.error_ = `Could not play “${name}”: ${message(e)}.`.replace(/\.\.$/, '.');
    const text = h('p');
    text.textContent = this.error_;
    this.failure.replaceChildren(h('strong', {}, 'This motion cannot be shown'), text);
    this.setState('error');
    this.group.setAttribute('aria-label', 'Motion player (error)');
    console.warn('<poise-player>', this.error_);
    this.dispatchEvent(new CustomEvent('error', { detail: this.error_ }));
  }

  private async load() {
    const view = this.view;
    if (!view) return;
    this.loading?.abort();
    const ctl = new AbortController();
    this.loading = ctl;
    const { player, viewport } = view;
    player.clear();
    viewport.setScene(new Float64Array(0), new Uint32Array(0), null);
    const src = this.getAttribute('src')?.trim() ?? '';
    if (!src) {
      this.setState('empty');
      return;
    }
    this.error_ = '';
    this.setState('loading', 'Loading the motion…');
    try {
      const source = await readSource(src, PoisePlayerElement.scenarioBase, ctl.signal);
      if (ctl.signal.aborted) return;
      let title: string;
      if (source.kind === 'motion') {
        const { playable } = source;
        viewport.setScene(playable.scene.positions, playable.scene.indices, playable.scene.groundZ);
        player.load(playable.motion, playable.character);
        title = playable.scenario;
      } else {
        this.setState('planning', 'Planning the motion…');
        const { planProject } = await import('./planProject');
        const onProgress = (p: Progress) => this.setState('planning', `Planning: ${PHASE_NAMES[p.phase]}, ${Math.round(p.fraction * 100)} %`);
        const { result, scene } = await planProject(source.project, PoisePlayerElement.scenarioBase, onProgress, ctl.signal);
        if (ctl.signal.aborted) return;
        viewport.setScene(scene.positions, scene.indices, scene.groundZ);
        player.loadPlan(result);
        title = source.project.scenario;
      }
      this.applyCamera(false);
      this.group.setAttribute('aria-label', `Motion player: ${title}`);
      this.setState('ready');
      this.dispatchEvent(new Event('load'));
      if (this.hasAttribute('autoplay')) player.clock.play();
    } catch (e) {
      if (!ctl.signal.aborted) this.fail(src, e);
    } finally {
      if (this.loading === ctl) this.loading = null;
    }
  }
}
