/**
 * Entry point of the Poise app: wires the project store (with autosave), the panels, the player,
 * the plots, the keyboard shortcuts and the planner worker together.
 *
 * The worker's session follows the project's scenario: on load and whenever the scenario changes
 * the worker loads it (scenario file and the files it names), and the page draws its scene and
 * the selected key pose. Plan sends the project; the result's three snapshots go to the player.
 */
import './style.css';
import { PlannerClient } from './planner/client';
import type { CharacterInfo, Motion } from './planner/motion';
import type { ExportFile, ExportFormat, LoadedScenario, PlannerInfo, PlanResult, PoseMotion, SessionKeyPose } from './planner/protocol';
import { type Ghost, Player } from './player/Player';
import { Plots } from './plots/Plots';
import { AutosaveStore, Debouncer } from './state/Autosave';
import { replaceProject, setScenario, toggleContact } from './state/commands';
import { gltfCharacterFile, sessionKey, sessionSource } from './state/customScenario';
import { SkinnedCharacter } from './player/SkinnedCharacter';
import { CUSTOM_SCENARIO, isContactActive, type KeyPose, newProject, type Project } from './state/Project';
import { DEFAULT_SCENARIO, fetchScenarios, type Scenario, SCENARIO_BASE } from './state/scenarios';
import { Store } from './state/Store';
import { Alerts } from './ui/Alerts';
import { byId, el } from './ui/el';
import { KeyPosePanel } from './ui/KeyPosePanel';
import { MetricsPanel } from './ui/MetricsPanel';
import { OverlayPanel } from './ui/OverlayPanel';
import { PlanProgress } from './ui/PlanProgress';
import { Importer } from './ui/Importer';
import { PayloadPanel } from './ui/PayloadPanel';
import { PlanSettingsPanel } from './ui/PlanSettingsPanel';
import { patchCentre, PoseEditor } from './ui/PoseEditor';
import { TeachPanel, type TeachSubject } from './ui/TeachPanel';
import { ProjectFiles } from './ui/ProjectFiles';
import { askRestore } from './ui/RestoreDialog';
import { SharePanel } from './ui/SharePanel';
import { installShortcuts } from './ui/shortcuts';
import { Transport } from './ui/Transport';
import { Viewport } from './viewport/Viewport';

const status = byId<HTMLOutputElement>('status');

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

const message = (e: unknown) => (e instanceof Error ? e.message : String(e));

const viewport = new Viewport(byId('viewport'));
const planner = new PlannerClient();
const alerts = new Alerts();
const plannerReady = planner.hello().then(showInfo, (e) => showError('The planner did not start', e));

// The scenario list comes from public/scenarios/index.json; without it only the default is offered.
const SCENARIOS: Scenario[] = await fetchScenarios().catch((e) => {
  alerts.show('Could not read the scenario list', `${message(e)}. Only the default scenario is offered.`);
  return [{ name: DEFAULT_SCENARIO, title: DEFAULT_SCENARIO, description: '' }];
});
const SCENARIO_IDS = SCENARIOS.map((s) => s.name);
/** The URL of a built-in scenario's file. */
const scenarioUrl = (name: string) => new URL(`${SCENARIO_BASE}${name}.json`, document.baseURI).href;

const store = new Store(newProject(DEFAULT_SCENARIO));
const player = new Player(viewport);
const metrics = new MetricsPanel();
const progress = new PlanProgress();
const plots = new Plots(byId('plots'), (t) => { player.clock.pause(); player.clock.seek(t); });
new KeyPosePanel(store, (m) => alerts.show('That edit is not possible', m));
const overlayPanel = new OverlayPanel(player, (v) => viewport.setSceneSeeThrough(v));
new Transport(player.clock);
const followBox = byId<HTMLInputElement>('follow');
followBox.onchange = () => player.setFollow(followBox.checked);
async function currentScenario() {
  const p = store.project;
  if (p.scenario === CUSTOM_SCENARIO && p.custom) return p.custom;
  const r = await fetch(scenarioUrl(p.scenario));
  if (!r.ok) throw new Error(`could not read the scenario ${p.scenario} (HTTP ${r.status})`);
  return { title: SCENARIOS.find((s) => s.name === p.scenario)?.title ?? p.scenario, scenario: await r.json() as Record<string, unknown> };
}
const importer = new Importer(store, alerts, {
  check: (name, bytes) => planner.checkFile(name, bytes),
  load: (p) => ensureSession(p),
  toProjectPoses: (poses) => toProjectPoses(poses),
  currentScenario,
});
new PayloadPanel(store, importer, { currentScenario }, alerts);
new PlanSettingsPanel(store);
new ProjectFiles(store, alerts, SCENARIO_IDS, (f) => void importer.import(f));
const poseEditor = new PoseEditor(viewport, store, planner, {
  showWorking: (m) => { if (loaded) player.replaceMotion(m, loaded.info.character); },
  onError: (m) => alerts.show('The drag did not work', m),
});
const share = new SharePanel(store, alerts, player);

// ---- scenario picker ------------------------------------------------------------------------
const scenario = byId<HTMLSelectElement>('scenario');
for (const s of SCENARIOS) scenario.append(el('option', { value: s.name, title: s.description }, s.title));

// ---- undo / redo buttons --------------------------------------------------------------------
const undoButton = byId<HTMLButtonElement>('undo'), redoButton = byId<HTMLButtonElement>('redo');
undoButton.onclick = () => store.undo();
redoButton.onclick = () => store.redo();
function renderHistory() {
  undoButton.disabled = !store.canUndo;
  redoButton.disabled = !store.canRedo;
  undoButton.title = store.undoLabel ? `Undo: ${store.undoLabel} (Ctrl+Z)` : 'Nothing to undo (Ctrl+Z)';
  redoButton.title = store.redoLabel ? `Redo: ${store.redoLabel} (Ctrl+Shift+Z or Ctrl+Y)` : 'Nothing to redo (Ctrl+Shift+Z or Ctrl+Y)';
  renderScenarioPicker();
}

/** What the user calls the project's scenario. */
function scenarioTitle(p: Project): string {
  return p.scenario === CUSTOM_SCENARIO ? (p.custom?.title ?? 'imported') : p.scenario;
}

/** The picker lists the built-in scenarios, and the project's own when it has one. */
function renderScenarioPicker() {
  const p = store.project;
  let own = scenario.querySelector<HTMLOptionElement>(`option[value="${CUSTOM_SCENARIO}"]`);
  if (p.scenario === CUSTOM_SCENARIO) {
    own ??= scenario.appendChild(el('option', { value: CUSTOM_SCENARIO }));
    own.textContent = scenarioTitle(p);
    own.title = 'A scenario made of imported files (they are kept in the project)';
  } else {
    own?.remove();
  }
  scenario.value = p.scenario;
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
// A share link (#project=…) opens its project on top of the restored one (undo brings that back).
const shared = restored.then(() => share.openFromLocation(SCENARIO_IDS));
addEventListener('hashchange', () => void share.openFromLocation(SCENARIO_IDS));

// ---- player, plots, metrics -----------------------------------------------------------------
player.subscribe(() => {
  plots.setMotion(player.motion, player.character);
  metrics.setMotion(player.motion);
});
player.clock.subscribe((c) => { plots.setTime(c.time); teach.update(); });

/** What the player shows: a key pose of the loaded scenario, or a plan. */
let shown: 'none' | 'pose' | 'plan' | 'external' = 'none';
/** Whether the view shows something the session's key poses must not replace (a plan, or a motion loaded from outside). */
const viewKept = () => shown === 'plan' || shown === 'external';
let lastPlan: PlanResult | null = null;
// ---- teaching mode --------------------------------------------------------------------------
const teach = new TeachPanel({
  subject(): TeachSubject | null {
    if (shown === 'pose') return { kind: 'pose', balance: poseEditor.balance, mu: Math.max(0, ...(player.motion?.friction ?? [0])) };
    if (player.motion && player.character && shown !== 'none') {
      return { kind: 'motion', motion: player.motion, character: player.character, frame: player.frame };
    }
    return null;
  },
  viewRight() {
    const e = viewport.camera.matrixWorld.elements; // column 0: the camera's right, three.js coordinates
    const r: [number, number, number] = [e[0], -e[2], 0]; // planner (x, y, z) = three (x, −z, y), flattened
    const n = Math.hypot(r[0], r[1]) || 1;
    return [r[0] / n, r[1] / n, 0];
  },
  lessons: {
    useScenario,
    async selectKeyPose(i) {
      const k = store.project.keyPoses[i];
      if (!k) return;
      store.select(k.id);
      await showSelectedPose();
    },
    focusView: () => player.focus(),
    setContact(i, limb, active) {
      const k = store.project.keyPoses[i];
      if (k && isContactActive(k, limb) !== active) store.run(toggleContact(store.project, k.id, limb));
    },
    dragLimb: (limb) => poseEditor.select(limb),
    async addWallBesideRightHand() {
      const m = player.motion, c = player.character;
      const hand = m && c ? patchCentre(m, c, 'right_hand') : null;
      if (!m || !hand) throw new Error('show a key pose first');
      const com = [m.com[0], m.com[1]];
      // The wall's inner face 3 cm beyond the hand, across the horizontal axis the hand is furthest out along.
      const d = [hand[0] - com[0], hand[1] - com[1]];
      const axis = Math.abs(d[0]) > Math.abs(d[1]) ? 0 : 1, sign = Math.sign(d[axis]) || 1;
      const center: [number, number, number] = [hand[0], hand[1], 1.1];
      center[axis] = hand[axis] + sign * 0.08;
      const half: [number, number, number] = [1.2, 1.2, 1.1];
      half[axis] = 0.05;
      const cur = await currentScenario();
      const sc = cur.scenario as { scene?: { boxes?: unknown[] } };
      const custom = {
        title: `${cur.title.replace(/^Imported: /, '')} beside a wall`,
        scenario: { ...cur.scenario, scene: { ...(sc.scene ?? {}), boxes: [...(sc.scene?.boxes ?? []), { name: 'wall', center, half_extents: half }] } },
        files: 'files' in cur ? cur.files : {},
      };
      await importer.apply(custom, true);
      await showSelectedPose();
    },
    setOverlay: (id, on) => player.setOverlayVisible(id, on),
  },
  onError: (m) => alerts.show('The lesson could not start', m),
});
poseEditor.onBalance(() => teach.update());

const showPlanButton = byId<HTMLButtonElement>('show-plan');
showPlanButton.onclick = () => { if (lastPlan) showPlan(lastPlan); };
const exportButtons = [...byId<HTMLDivElement>('exports').querySelectorAll<HTMLButtonElement>('button[data-format]')];
function setExportsEnabled(on: boolean) {
  for (const b of exportButtons) b.disabled = !on;
}
const glbButton = exportButtons.find((b) => b.dataset.format === 'glb');
const glbTitle = glbButton?.title ?? '';
/** The GLB button's tooltip names the character it exports (see `exportGlb`). */
function describeGlbExport() {
  const skin = lastPlan ? player.skinFor(lastPlan.character) : null;
  if (glbButton) {
    glbButton.title = skin
      ? `Download the planned motion as an animated glTF (GLB) of your own character's skinned mesh (${skin.label})`
      : glbTitle;
  }
}

/** Shows a planned motion (the final one) with the other phases as ghosts. */
function showPlan(r: PlanResult) {
  player.loadPlan(r);
  metrics.setReport(r.report);
  shown = 'plan';
  lastPlan = r;
  setExportsEnabled(true);
  describeGlbExport();
  showPlanButton.disabled = false;
  poseEditor.setShown(null);
}

// ---- the worker's session follows the project's scenario ------------------------------------
let loaded: { name: string; info: LoadedScenario } | null = null;
/** The camera's direction for a scenario without `view_from`: front right, above (planner frame). */
const DEFAULT_VIEW_FROM: [number, number, number] = [2.8, -3.6, 1.9];
let loading: { name: string; promise: Promise<LoadedScenario> } | null = null;
let resolveCharacter: () => void = () => {};
/** Resolves once the scenario's character is first drawn (in a key pose). */
const characterLoaded = new Promise<void>((r) => { resolveCharacter = r; });



/** A scenario key pose in the project's format (ids k1, k2, …; the last pose keeps the previous duration). */
function toProjectPoses(poses: SessionKeyPose[]): KeyPose[] {
  return poses.map((k, i) => ({
    id: `k${i + 1}`,
    q: [...k.q],
    contacts: k.contacts.map((c) => ({
      limb: c.limb, active: c.active,
      ...(Array.isArray(c.position) ? { position: [c.position[0], c.position[1], c.position[2]] as [number, number, number] } : {}),
      ...(c.detected ? { detected: true } : {}),
    })),
    duration: k.duration > 0 ? k.duration : (i > 0 && poses[i - 1].duration > 0 ? poses[i - 1].duration : 1),
  }));
}

/**
 * For a character built from the user's glTF: that file's own mesh, which the player draws
 * instead of the capsules (it follows the same motion); otherwise none.
 */
function attachSkin(p: Project, i: LoadedScenario) {
  const file = gltfCharacterFile(p);
  if (!file || !i.character.skin?.length) {
    player.setSkin(null);
    return;
  }
  SkinnedCharacter.fromFile(file.bytes, file.name, i.character).then(
    (s) => {
      if (loaded?.info === i) player.setSkin(s); else s.dispose();
      describeGlbExport();
    },
    (e) => {
      player.setSkin(null);
      showNotice(`${message(e)}; the character is drawn as its capsules`, 'skin-failed');
    },
  );
}

/**
 * Loads the project's scenario into the worker unless it is loaded or loading; draws its scene when
 * it arrives. While another scenario is on its way in (it will replace the one loaded), this one
 * loads after it.
 */
function ensureSession(p: Project): Promise<LoadedScenario> {
  const { key: name, url, custom } = sessionSource(p, scenarioUrl);
  if (loading && loading.name !== name) {
    const after = () => ensureSession(p);
    return loading.promise.then(after, after);
  }
  if (loaded?.name === name) return Promise.resolve(loaded.info);
  if (loading?.name === name) return loading.promise;
  const promise = planner.load(name, url, custom).then((i) => {
    loaded = { name, info: i };
    attachSkin(p, i);
    viewport.setScene(i.scene.positions, i.scene.indices, i.scene.groundZ);
    viewport.setViewDirection(...(i.viewFrom ?? DEFAULT_VIEW_FROM));
    overlayPanel.setSeeThrough(i.seeThrough);
    lastPlan = null;
    showPlanButton.disabled = true;
    setExportsEnabled(false);
    return i;
  });
  loading = { name, promise };
  const done = () => { if (loading?.promise === promise) loading = null; };
  promise.then(done, done);
  return promise;
}

/**
 * After the session for the project's scenario is loaded: with `adopt`, take its key poses if the
 * project has none of its own (only rest-pose placeholders: a new project, or one of an earlier
 * version); then show the selected key pose. Undo and redo never adopt (they restore poses).
 */
async function syncSession(adopt: boolean): Promise<void> {
  const name = sessionKey(store.project);
  const i = await ensureSession(store.project);
  // Changed meanwhile (an undo, then a redo while the undo's scenario loaded): sync that one.
  if (sessionKey(store.project) !== name) return syncSession(false);
  if (adopt && store.project.keyPoses.every((k) => k.q.length === 0)) {
    // A new project (or one of an earlier version): its key poses are rest-pose placeholders.
    const next = { ...store.project, keyPoses: toProjectPoses(i.keyPoses) };
    if (store.canUndo || store.canRedo) store.run(replaceProject(store.project, next, `Use the key poses of ${store.project.scenario}`));
    else store.load(next);
  }
  if (!viewKept()) await showSelectedPose();
}

let poseToken = 0;
/** Draws the selected key pose (a one-frame motion from the worker). */
async function showSelectedPose() {
  const name = sessionKey(store.project);
  if (!loaded || loaded.name !== name) return;
  const token = ++poseToken;
  const ks = store.project.keyPoses;
  const index = Math.max(0, ks.findIndex((k) => k.id === store.selectedId));
  poseEditor.expect(ks[index].id);
  let motion: PoseMotion;
  try {
    motion = await planner.pose(index, ks[index], store.project.settings);
  } catch (e) {
    if (token === poseToken) showNotice(`Cannot show key pose ${index + 1}: ${message(e)}`, 'pose-failed');
    return;
  }
  if (token !== poseToken || viewKept() || loaded?.name !== name) return;
  // Another pose of the same character (an edit, another key pose): no camera move, unless the
  // pose is not wholly in view (a key pose high on climb's wall): the view then centres on it.
  if (shown === 'pose') {
    player.replaceMotion(motion, loaded.info.character);
    player.keepInView();
  } else player.load(motion, loaded.info.character);
  metrics.setReport(null);
  shown = 'pose';
  poseEditor.setShown({ index, pose: ks[index], motion, character: loaded.info.character });
  resolveCharacter();
}

function syncFailed(e: unknown) {
  if (message(e) === 'cancelled') return; // the worker was restarted; onRestart syncs again
  alerts.show(`Could not load the scenario “${scenarioTitle(store.project)}”`, message(e));
}

/** Any project change: a different scenario reloads the session; a key-pose edit redraws the pose shown. */
store.subscribe((_, change) => {
  // The scenario the worker has, or will have once the one on its way is in.
  if (sessionKey(store.project) !== (loading?.name ?? loaded?.name)) {
    shown = viewKept() ? 'none' : shown;
    syncSession(change.kind !== 'undo' && change.kind !== 'redo').catch(syncFailed);
  } else if (change.kind === 'select' && viewKept()) {
    // Picking a key pose while a plan plays goes back to editing it ("Show planned motion" returns).
    shown = 'none';
    void showSelectedPose();
  } else if (shown === 'pose' || (shown === 'none' && change.projectChanged)) {
    void showSelectedPose();
  }
});

/** Switches the project to built-in scenario `name` with its key poses (one undoable edit) and shows it. */
async function useScenario(name: string): Promise<void> {
  if (name === store.project.scenario) {
    if (shown !== 'pose') { shown = 'none'; await showSelectedPose(); }
    return;
  }
  scenario.disabled = true;
  try {
    const i = await ensureSession({ ...store.project, scenario: name, custom: undefined });
    shown = 'none';
    store.run(setScenario(store.project, name, toProjectPoses(i.keyPoses)));
    await showSelectedPose();
  } catch (e) {
    scenario.value = store.project.scenario;
    syncSession(false).catch(syncFailed);
    throw e;
  } finally {
    scenario.disabled = planning;
  }
}

scenario.onchange = () => {
  const name = scenario.value;
  useScenario(name).catch((e) => alerts.show(`Could not load the scenario “${name}”`, message(e)));
};

// First load: after the autosave check and a share link (the project may be a restored or shared one).
void Promise.all([plannerReady, shared]).then(() => syncSession(true)).catch(syncFailed);

// ---- planning -------------------------------------------------------------------------------
const planButton = byId<HTMLButtonElement>('plan'), cancelButton = byId<HTMLButtonElement>('cancel');
let planning = false;
/** Set when Cancel terminated the (single-threaded) worker: the plan's rejection is expected. */
let terminated = false;
function setPlanning(on: boolean) {
  planning = on;
  planButton.disabled = on;
  cancelButton.disabled = !on;
  scenario.disabled = on;
}
planner.onProgress = (p) => progress.update(p);
planner.onRestart = () => {
  // A new worker has no session: load the project's scenario again, keep what is on screen.
  loaded = null;
  loading = null;
  setExportsEnabled(false);
  planner.hello().then((i) => { info = i; }, (e) => showError('The planner did not restart', e));
  ensureSession(store.project).then(() => { if (!viewKept()) void showSelectedPose(); }, syncFailed);
};

planButton.onclick = async () => {
  await plannerReady;
  if (!info) return; // the status line already says why the planner did not start
  if (!info.requests.includes('plan')) {
    showNotice('Planning is not available in this build yet', 'plan-unavailable');
    return;
  }
  setPlanning(true);
  terminated = false;
  progress.start();
  showNotice('Planning…', 'planning');
  try {
    await ensureSession(store.project);
    const r = await planner.plan(sessionKey(store.project), store.project);
    showPlan(r);
    progress.done(r);
    const secs = (r.elapsedMs / 1000).toFixed(1);
    if (r.cancelled) showNotice(`Cancelled after ${secs} s: best so far`, 'cancelled');
    else showNotice(`Planned in ${secs} s${reuseNote(r)}`, 'planned');
  } catch (e) {
    if (terminated) return; // cancelled: the notice is already shown
    progress.stopped('Planning failed');
    showNotice(`Planning failed: ${message(e)}`, 'plan-failed');
  } finally {
    if (!terminated) setPlanning(false);
  }
};
/** " · re-optimised segments 3–4 of 7, from the last plan" when a re-plan kept the segments an edit
 * did not touch (and phase 3 started those it re-planned from the last plan, moved by the edit). */
function reuseNote(r: PlanResult): string {
  const re = r.report.phase3?.reoptimised_segments, segments = r.motions.final.frames > 0 ? store.project.keyPoses.length - 1 : 0;
  if (!re || re.length === segments || segments <= 0) return '';
  if (re.length === 0) return ' · nothing changed, the last plan is kept';
  const span = re.length === 1 ? `segment ${re[0] + 1}` : `segments ${re[0] + 1}–${re[re.length - 1] + 1}`;
  const from = r.report.phase3?.start === 'previous_plan' ? ', from the last plan' : '';
  return ` · re-optimised ${span} of ${segments}${from}, kept the rest`;
}

cancelButton.onclick = () => {
  if (!planning) return;
  if (info?.build === 'threads') {
    // The plan checks the flag between optimiser iterations and returns its best so far.
    cancelButton.disabled = true;
    showNotice('Cancelling…', 'cancelling');
    planner.stopPlan().catch((e) => console.warn('cancel', e));
    return;
  }
  // Single-threaded: the worker is inside wasm and cannot read a message; replace it.
  terminated = true;
  setPlanning(false);
  planner.cancel();
  progress.stopped('Cancelled');
  showNotice('Planning cancelled', 'cancelled');
};

// ---- export ---------------------------------------------------------------------------------
/**
 * The GLB of the last plan: when the user's own glTF character is what is drawn for it, that
 * file's skinned mesh animated by the final motion (`export/skinnedGlb.ts`, loaded on demand);
 * otherwise the planner's capsule character.
 */
async function exportGlb(): Promise<ExportFile> {
  const skin = lastPlan ? player.skinFor(lastPlan.character) : null;
  if (!lastPlan || !skin) return planner.exportFile('glb');
  const { skinnedGlb } = await import('./export/skinnedGlb');
  const p = store.project;
  const scenarioName = String((p.scenario === CUSTOM_SCENARIO ? p.custom?.scenario.name : undefined) ?? p.scenario);
  const bytes = await skinnedGlb(skin.exportSource(), lastPlan.motions.final, scenarioName);
  const safe = (s: string) => s.replace(/[^\w.-]+/g, '_');
  return { name: `poise-${safe(scenarioName)}-${safe(skin.label)}.glb`, mime: 'model/gltf-binary', bytes };
}

for (const b of exportButtons) {
  b.onclick = async () => {
    const format = b.dataset.format as ExportFormat;
    try {
      const f = format === 'glb' ? await exportGlb() : await planner.exportFile(format);
      const url = URL.createObjectURL(new Blob([f.bytes as BlobPart], { type: f.mime }));
      const a = el('a', { href: url, download: f.name });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10_000);
    } catch (e) {
      alerts.show(`Could not export ${format.toUpperCase()}`, message(e));
    }
  };
}

// ---- keyboard -------------------------------------------------------------------------------
installShortcuts(document, {
  togglePlay: () => player.clock.toggle(),
  step: (d) => player.clock.step(d),
  first: () => player.clock.seekFrame(0),
  last: () => player.clock.seekFrame(player.clock.frames - 1),
  undo: () => store.undo(),
  redo: () => store.redo(),
  toggleFollow: () => { followBox.checked = !followBox.checked; player.setFollow(followBox.checked); },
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
  /** Resolves once a share link in the URL was opened (true) or there was none or it was bad (false). */
  shared,
  /** Resolves once the pending autosave (if any) is written. */
  async flushAutosave() { saver.flush(); await saving; },
  /** Shows or hides the drawn character (the player's, or the glTF figure without one). */
  setCharacterVisible(v: boolean) {
    if (player.motion) player.setCharacterVisible(v);
    else if (viewport.character) viewport.character.visible = v;
    viewport.requestRender();
  },
  /** The drawn character's box on screen (CSS px), or null. */
  characterScreenBox() { return player.characterScreenBox() ?? viewport.characterScreenBox(); },
  setSceneVisible(v: boolean) { viewport.setSceneVisible(v); },
  get sceneSeeThrough() { return viewport.sceneSeeThrough; },
  get sceneTriangles() { return viewport.sceneTriangles; },
  get loadedScenario() { return loaded?.name ?? null; },
  get shown() { return shown; },
  /** The final motion of the last plan (tests compare re-plans). */
  get lastPlanMotion() { return lastPlan?.motions.final ?? null; },
  get lastPlan() { return lastPlan ? { report: lastPlan.report, cancelled: lastPlan.cancelled, elapsedMs: lastPlan.elapsedMs, frames: lastPlan.motions.final.frames } : null; },
  progress: { get events() { return progress.eventCount; } },
  poseEditor,
  importer,
  teach,
  player: {
    /** Loads a motion (test data or a saved plan): see `planner/motion.ts`. */
    load(motion: Motion, character: CharacterInfo) {
      player.load(motion, character); shown = 'external'; metrics.setReport(null); poseEditor.setShown(null);
    },
    setGhosts(ghosts: Ghost[]) { player.setGhosts(ghosts); },
    clear() { player.clear(); },
    setOverlay(id: Parameters<Player['setOverlayVisible']>[0], v: boolean) { player.setOverlayVisible(id, v); },
    get motion() { return player.motion; },
    get character() { return player.character; },
    get frame() { return player.frame; },
    get time() { return player.clock.time; },
    get playing() { return player.clock.playing; },
    get tinted() { return player.tinted; },
    get ghosts() { return player.ghostLabels; },
    get plots() { return plots.chartCount; },
    /** Whether the character is drawn with the user's glTF mesh (see `Player.setSkin`). */
    get skinned() { return player.skinned; },
    skinAndCapsuleBoxes() { return player.skinAndCapsuleBoxes(); },
    clock: player.clock,
  },
};
