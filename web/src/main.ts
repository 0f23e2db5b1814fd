/** Entry point of the Poise app: the viewport, the planner worker and the status line. */
import './style.css';
import { PlannerClient } from './planner/client';
import type { PlannerInfo } from './planner/protocol';
import { Viewport } from './viewport/Viewport';

const status = document.getElementById('status') as HTMLOutputElement;
const viewport = new Viewport(document.getElementById('viewport') as HTMLElement);
const planner = new PlannerClient();

function showInfo(info: PlannerInfo) {
  const threads = `${info.threads} thread${info.threads === 1 ? '' : 's'}`;
  status.textContent = `${info.version} · ${info.build} build · ${threads}`;
  status.title = info.fallbackReason ? `Single-threaded because ${info.fallbackReason}` : 'Cross-origin isolated: threads enabled';
  Object.assign(status.dataset, { state: 'ready', build: info.build, threads: String(info.threads), version: info.version });
}

function showError(what: string, e: unknown) {
  status.textContent = `${what}: ${e instanceof Error ? e.message : String(e)}`;
  status.dataset.state = 'error';
  console.warn(what, e);
}

const characterLoaded = viewport.loadCharacter('./characters/RiggedFigure.glb').catch((e) => {
  showError('Could not load the character RiggedFigure.glb', e);
});
planner.hello().then(showInfo, (e) => showError('The planner did not start', e));

/** Hooks for tests and the console. */
declare global {
  interface Window { poise: unknown }
}
window.poise = {
  planner,
  viewport,
  characterLoaded,
  setCharacterVisible(v: boolean) {
    if (viewport.character) viewport.character.visible = v;
    viewport.requestRender();
  },
};
