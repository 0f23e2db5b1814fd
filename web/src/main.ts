/**
 * Entry point of the Poise app: wires the project store (with autosave), the panels, the player,
 * the plots, the keyboard shortcuts and the planner worker together.
 */
import './style.css';
import { PlannerClient } from './planner/client';
import type { CharacterInfo, Motion } from './planner/motion';
import type { PlannerInfo, PlanResult } from './planner/protocol';
import { type Ghost, Player } from './player/Player';
import { Plots } from './plots/Plots';
import { AutosaveStore, Debouncer } from './state/Autosave';
import { setScenario } from './state/commands';
import { newProject } from './state/Project';
import { DEFAULT_SCENARIO, SCENARIO_IDS, SCENARIOS } from './state/scenarios';
import { Store } from './state/Store';
import { Alerts } from './ui/Alerts';
import { byId, el } from './ui/el';
import { KeyPosePanel } from './ui/KeyPosePanel';
import { MetricsPanel } from './ui/MetricsPanel';
import { OverlayPanel } from './ui/OverlayPanel';
import { ProjectFiles } from './ui/ProjectFiles';
import { askRestore } from './ui/RestoreDialog';
import { installShortcuts } from './ui/shortcuts';
import { Transport } from './ui/Transport';
import { Viewport } from './viewport/Viewport';

const status = byId<HTMLOutputElement>('status');
const viewport = new Viewport(byId('viewport'));
const planner = new PlannerClient();
const alerts = new Alerts();
const store = new Store(newProject(DEFAULT_SCENARIO));
const player = new Player(viewport);
const metrics = new MetricsPanel();
const plots = new Plots(byId('plots'), (t) => { player.clock.pause(); player.clock.seek(t); });
new KeyPosePanel(store, (message) => alerts.show('That edit is not possible', message));
new OverlayPanel(player);
new Transport(player.clock);
new ProjectFiles(store, alerts);

// ---- status line ----------------------------------------------------------------------------
let info: PlannerInfo | null = null;

function describeInfo(i: PlannerInfo) {
  return `${i.version} · ${i.threads} thread${i.threads === 1 ? '' : 's'}`;
}

function showInfo(i: PlannerInfo) {
  info = i;
  status.textContent = describeInfo(i);
  status.title = i.fallbackReason ? `Single-threaded because ${i.fallbackReason}` : 'Cross-origin isolated: threads enabled';
  Object.assign(status.dataset, { state: 'ready', build: i.build, threads: String(i.threads), version: i.version });
}

/** A message on the status line (the build info moves to its tooltip); keeps `data-state` as it is. */
function showNotice(text: string, notice: string) {
  status.textContent = text;
  status.title = info ? `${text} · ${describeInfo(info)}` : text;
  status.dataset.notice = notice;
}

function showError(what: string, e: unknown) {
  status.textContent = `${what}: ${e instanceof Error ? e.message : String(e)}`;
  status.dataset.state = 'error';
  console.warn(what, e);
}

const characterLoaded = viewport.loadCharacter('./characters/RiggedFigure.glb').catch((e) => {
  showError('Could not load the character RiggedFigure.glb', e);
});
const plannerReady = planner.hello().then(showInfo, (e) => showError('The planner did not start', e));

// ---- scenario picker ------------------------------------------------------------------------
const scenario = byId<HTMLSelectElement>('scenario');
for (const s of SCENARIOS) scenario.append(el('option', { value: s.id, title: s.description }, s.title));
scenario.onchange = () => {
  if (scenario.value !== store.project.scenario) store.run(setScenario(store.project, scenario.value));
};

// ---- undo / redo buttons --------------------------------------------------------------------
const undoButton = byId<HTMLButtonElement>('undo'), redoButton = byId<HTMLButtonElement>('redo');
undoButton.onclick = () => store.undo();
redoButton.onclick = () => store.redo();
function renderHistory() {
  undoButton.disabled = !store.canUndo;
  redoButton.disabled = !store.canRedo;
  undoButton.title = store.undoLabel ? `Undo: ${store.undoLabel} (Ctrl+Z)` : 'Nothing to undo (Ctrl+Z)';
  redoButton.title = store.redoLabel ? `Redo: ${store.redoLabel} (Ctrl+Shift+Z or Ctrl+Y)` : 'Nothing to redo (Ctrl+Shift+Z or Ctrl+Y)';
  scenario.value = store.project.scenario;
}
store.subscribe(renderHistory);
renderHistory();

// ---- autosave -------------------------------------------------------------------------------
const autosaveLabel = byId<HTMLSpanElement>('autosave');
const autosave = new AutosaveStore(indexedDB, 3, SCENARIO_IDS);
let saving: Promise<void> = Promise.resolve();
const saver = new Debouncer(() => {
  const project = store.project;
  saving = saving.then(() => autosave.save(project)).then(
    (rec) => {
      autosaveLabel.textContent = `Autosaved ${new Date(rec.savedAt).toLocaleTimeString()}`;
      autosaveLabel.dataset.state = 'saved';
      autosaveLabel.dataset.seq = String(rec.seq);
    },
    (e) => {
      autosaveLabel.textContent = 'Autosave failed';
      autosaveLabel.dataset.state = 'error';
      console.warn('autosave failed', e);
    },
  );
}, 1000);
store.subscribe((_, change) => {
  if (!change.projectChanged || change.kind === 'load') return;
  autosaveLabel.textContent = 'Unsaved changes…';
  autosaveLabel.dataset.state = 'pending';
  saver.poke();
});
addEventListener('pagehide', () => saver.flush());

/** Restores the newest good autosave; asks first when newer ones were corrupt. */
async function restoreAutosave() {
  const r = await autosave.recover();
  for (const why of r.rejected) console.warn(`rejected ${why}`);
  if (r.project && r.savedAt !== undefined) {
    const restore = r.newest || await askRestore(r.savedAt,
      `The newest autosave could not be read: ${r.rejected[0] ?? 'unknown reason'}. This is the last good version before it.`);
    if (restore) {
      store.load(r.project);
      autosaveLabel.textContent = `Restored autosave of ${new Date(r.savedAt).toLocaleTimeString()}`;
      autosaveLabel.dataset.state = 'restored';
      return;
    }
  } else if (r.rejected.length) {
    alerts.show('The autosaved project could not be restored', `${r.rejected[0]}. Starting with a new project.`);
  }
  autosaveLabel.dataset.state = 'fresh';
}
const restored = restoreAutosave().catch((e) => {
  console.warn('autosave unavailable', e);
  autosaveLabel.textContent = 'Autosave unavailable';
  autosaveLabel.dataset.state = 'error';
});

// ---- player, plots, metrics -----------------------------------------------------------------
player.subscribe(() => {
  plots.setMotion(player.motion, player.character);
  metrics.setMotion(player.motion);
});
player.clock.subscribe((c) => plots.setTime(c.time));

/** Shows a planned motion (the final one) with the other phases as ghosts. */
function showPlan(r: PlanResult) {
  player.load(r.motions.final, r.character);
  player.setGhosts([{ label: 'initial', motion: r.motions.initial }, { label: 'collision-free', motion: r.motions.collisionFree }]);
}

// ---- planning -------------------------------------------------------------------------------
const planButton = byId<HTMLButtonElement>('plan'), cancelButton = byId<HTMLButtonElement>('cancel');
let planning = false;
function setPlanning(on: boolean) {
  planning = on;
  planButton.disabled = on;
  cancelButton.disabled = !on;
}
planButton.onclick = async () => {
  await plannerReady;
  if (!info) return; // the status line already says why the planner did not start
  if (!info.requests.includes('plan')) {
    showNotice('Planning is not available in this build yet', 'plan-unavailable');
    return;
  }
  setPlanning(true);
  showNotice('Planning…', 'planning');
  const started = performance.now();
  try {
    showPlan(await planner.plan(store.project));
    showNotice(`Planned in ${((performance.now() - started) / 1000).toFixed(1)} s`, 'planned');
  } catch (e) {
    if (!planning) return; // cancelled: the notice is already shown
    showNotice(`Planning failed: ${e instanceof Error ? e.message : String(e)}`, 'plan-failed');
  } finally {
    setPlanning(false);
  }
};
cancelButton.onclick = () => {
  if (!planning) return;
  setPlanning(false);
  planner.cancel();
  showNotice('Planning cancelled', 'cancelled');
  planner.hello().then((i) => { info = i; }, (e) => showError('The planner did not restart', e));
};

// ---- keyboard -------------------------------------------------------------------------------
installShortcuts(document, {
  togglePlay: () => player.clock.toggle(),
  step: (d) => player.clock.step(d),
  first: () => player.clock.seekFrame(0),
  last: () => player.clock.seekFrame(player.clock.frames - 1),
  undo: () => store.undo(),
  redo: () => store.redo(),
});

/** Hooks for tests and the console. */
declare global {
  interface Window { poise: unknown }
}
window.poise = {
  planner,
  viewport,
  characterLoaded,
  store,
  autosave,
  /** Resolves once the autosave was looked at (restored or not). */
  restored,
  /** Resolves once the pending autosave (if any) is written. */
  async flushAutosave() { saver.flush(); await saving; },
  setCharacterVisible(v: boolean) {
    if (viewport.character) viewport.character.visible = v;
    viewport.requestRender();
  },
  player: {
    /** Loads a motion (test data or a saved plan): see `planner/motion.ts`. */
    load(motion: Motion, character: CharacterInfo) { player.load(motion, character); },
    setGhosts(ghosts: Ghost[]) { player.setGhosts(ghosts); },
    clear() { player.clear(); },
    setOverlay(id: Parameters<Player['setOverlayVisible']>[0], v: boolean) { player.setOverlayVisible(id, v); },
    get frame() { return player.frame; },
    get time() { return player.clock.time; },
    get playing() { return player.clock.playing; },
    get tinted() { return player.tinted; },
    get ghosts() { return player.ghostLabels; },
    get plots() { return plots.chartCount; },
    clock: player.clock,
  },
};
