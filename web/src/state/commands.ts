/**
 * Edits of a project, each a command with `do` and `undo`. Both are pure: they take a project and
 * return a new one (the input is not changed). Key poses are addressed by id, so a command stays
 * correct whatever the selection is when it is undone.
 */
import {
  CUSTOM_SCENARIO, type CustomScenario, freshKeyPoseId, type KeyContact, type KeyPose, type Limb, LIMB_NAME, type Project,
  type ProjectSettings, standingContacts,
} from './Project';

export interface Command {
  /** What the edit does, for the undo/redo tooltips ("Delete key pose 2"). */
  readonly label: string;
  do(p: Project): Project;
  undo(p: Project): Project;
  /** The key pose to select after `do` (undefined: keep the selection). */
  readonly selectAfterDo?: string;
  /** The key pose to select after `undo`. */
  readonly selectAfterUndo?: string;
}

function indexOf(p: Project, id: string): number {
  const i = p.keyPoses.findIndex((k) => k.id === id);
  if (i < 0) throw new Error(`no key pose "${id}" in the project`);
  return i;
}

function withKeyPoses(p: Project, keyPoses: KeyPose[]): Project {
  return { ...p, keyPoses };
}

function insertAt<T>(a: readonly T[], i: number, v: T): T[] {
  return [...a.slice(0, i), v, ...a.slice(i)];
}

function copyPose(k: KeyPose, id: string): KeyPose {
  return {
    id, q: [...k.q], duration: k.duration,
    contacts: k.contacts.map((c) => ({ ...c, ...(c.position ? { position: [...c.position] as [number, number, number] } : {}) })),
  };
}

/**
 * Adds a key pose after `afterId` (or at the end). It starts from the configuration of the pose
 * it follows (the user then edits it), standing on both feet, with that pose's segment duration.
 */
export function addKeyPose(p: Project, afterId?: string): Command {
  const id = freshKeyPoseId(p);
  const at = afterId === undefined ? p.keyPoses.length : indexOf(p, afterId) + 1;
  const prev = p.keyPoses[at - 1];
  const pose: KeyPose = { id, q: prev ? [...prev.q] : [], contacts: standingContacts(), duration: prev?.duration ?? 1 };
  return {
    label: `Add key pose ${at + 1}`,
    selectAfterDo: id,
    selectAfterUndo: prev?.id,
    do: (s) => withKeyPoses(s, insertAt(s.keyPoses, afterId === undefined ? s.keyPoses.length : indexOf(s, afterId) + 1, pose)),
    undo: (s) => withKeyPoses(s, s.keyPoses.filter((k) => k.id !== id)),
  };
}

/** Inserts an exact copy of key pose `id` (new id) right after it. */
export function duplicateKeyPose(p: Project, id: string): Command {
  const i = indexOf(p, id);
  const copy = copyPose(p.keyPoses[i], freshKeyPoseId(p));
  return {
    label: `Duplicate key pose ${i + 1}`,
    selectAfterDo: copy.id,
    selectAfterUndo: id,
    do: (s) => withKeyPoses(s, insertAt(s.keyPoses, indexOf(s, id) + 1, copy)),
    undo: (s) => withKeyPoses(s, s.keyPoses.filter((k) => k.id !== copy.id)),
  };
}

/** Deletes key pose `id`. The last remaining key pose cannot be deleted (`canDelete`). */
export function deleteKeyPose(p: Project, id: string): Command {
  const i = indexOf(p, id);
  if (p.keyPoses.length <= 1) throw new Error('a project keeps at least one key pose');
  const removed = p.keyPoses[i];
  const neighbour = p.keyPoses[i + 1] ?? p.keyPoses[i - 1];
  return {
    label: `Delete key pose ${i + 1}`,
    selectAfterDo: neighbour.id,
    selectAfterUndo: id,
    do: (s) => withKeyPoses(s, s.keyPoses.filter((k) => k.id !== id)),
    undo: (s) => withKeyPoses(s, insertAt(s.keyPoses, i, removed)),
  };
}

export const canDelete = (p: Project): boolean => p.keyPoses.length > 1;
export const canMove = (p: Project, id: string, delta: -1 | 1): boolean => {
  const i = p.keyPoses.findIndex((k) => k.id === id);
  return i >= 0 && i + delta >= 0 && i + delta < p.keyPoses.length;
};

/** Moves key pose `id` one place earlier (−1) or later (+1). */
export function moveKeyPose(p: Project, id: string, delta: -1 | 1): Command {
  const i = indexOf(p, id);
  if (!canMove(p, id, delta)) throw new Error(`key pose ${i + 1} cannot move ${delta < 0 ? 'up' : 'down'}`);
  const swap = (s: Project, d: number): Project => {
    const j = indexOf(s, id);
    const a = [...s.keyPoses];
    [a[j], a[j + d]] = [a[j + d], a[j]];
    return withKeyPoses(s, a);
  };
  return {
    label: `Move key pose ${i + 1} ${delta < 0 ? 'up' : 'down'}`,
    selectAfterDo: id,
    selectAfterUndo: id,
    do: (s) => swap(s, delta),
    undo: (s) => swap(s, -delta),
  };
}

function mapPose(s: Project, id: string, f: (k: KeyPose) => KeyPose): Project {
  return withKeyPoses(s, s.keyPoses.map((k) => (k.id === id ? f(k) : k)));
}

/** Sets the segment duration (s) of key pose `id`. */
export function setDuration(p: Project, id: string, seconds: number): Command {
  const i = indexOf(p, id);
  if (!(Number.isFinite(seconds) && seconds >= 1e-3 && seconds <= 3600)) {
    throw new Error(`a segment duration must be between 0.001 and 3600 s, got ${seconds}`);
  }
  const before = p.keyPoses[i].duration;
  return {
    label: `Set duration of key pose ${i + 1} to ${seconds} s`,
    do: (s) => mapPose(s, id, (k) => ({ ...k, duration: seconds })),
    undo: (s) => mapPose(s, id, (k) => ({ ...k, duration: before })),
  };
}

/** Sets one planner setting (`undefined`: back to the scenario's); `label` names it for undo. */
export function setSetting<K extends keyof ProjectSettings>(p: Project, key: K, value: ProjectSettings[K], label: string): Command {
  const before = p.settings[key];
  const put = (s: Project, v: ProjectSettings[K]): Project => {
    const settings = { ...s.settings };
    if (v === undefined) delete settings[key];
    else settings[key] = v;
    return { ...s, settings };
  };
  return {
    label: value === undefined ? `Set ${label} to the scenario's` : `Set ${label} to ${value}`,
    do: (s) => put(s, value),
    undo: (s) => put(s, before),
  };
}

/** Switches a limb's contact on or off in key pose `id` (keeping any target position). */
export function toggleContact(p: Project, id: string, limb: Limb): Command {
  const i = indexOf(p, id);
  const before = p.keyPoses[i].contacts;
  const old = before.find((c) => c.limb === limb);
  const after: KeyContact[] = old
    ? before.map((c) => (c.limb === limb ? stated({ ...c, active: !c.active }) : c))
    : [...before, { limb, active: true }];
  const on = !(old?.active ?? false);
  return {
    label: `${on ? 'Add' : 'Release'} ${LIMB_NAME[limb]} contact in key pose ${i + 1}`,
    do: (s) => mapPose(s, id, (k) => ({ ...k, contacts: after })),
    undo: (s) => mapPose(s, id, (k) => ({ ...k, contacts: before })),
  };
}

/** The contact without the `detected` flag: the user stated it. */
function stated(c: KeyContact): KeyContact {
  const { detected: _, ...rest } = c;
  return rest;
}

/**
 * Changes the scenario; with `keyPoses` (the new scenario's own), the key poses too. Undo brings
 * back the scenario and the key poses as they were.
 */
export function setScenario(p: Project, scenario: string, keyPoses?: KeyPose[]): Command {
  const before = p.scenario, beforePoses = p.keyPoses, beforeCustom = p.custom;
  return {
    label: `Change scenario to ${scenario}`,
    selectAfterDo: keyPoses?.[0]?.id,
    selectAfterUndo: keyPoses ? beforePoses[0]?.id : undefined,
    do: (s) => ({ ...withoutCustom(s), scenario, ...(keyPoses ? { keyPoses } : {}) }),
    undo: (s) => ({ ...withoutCustom(s), scenario: before, ...(beforeCustom ? { custom: beforeCustom } : {}), ...(keyPoses ? { keyPoses: beforePoses } : {}) }),
  };
}

function withoutCustom(p: Project): Project {
  const { custom: _, ...rest } = p;
  return rest;
}

/** Replaces the whole project (opening a file): undo brings the previous project back. */
export function replaceProject(p: Project, next: Project, label: string): Command {
  return {
    label,
    selectAfterDo: next.keyPoses[0]?.id,
    selectAfterUndo: p.keyPoses[0]?.id,
    do: () => next,
    undo: () => p,
  };
}

/**
 * The result of dragging `limb` in key pose `id`: its new configuration `q`, and, for an active
 * contact, its new target `position` (where the patch snapped; planner world, m), which makes
 * that contact stated (no longer `detected`). Other contacts, and a free limb's, stay as they are.
 */
export function dragEndEffector(
  p: Project, id: string, limb: Limb | 'body', q: readonly number[], position: [number, number, number] | null,
): Command {
  const i = indexOf(p, id);
  if (q.length === 0 || !q.every(Number.isFinite)) throw new Error(`key pose ${i + 1}: the dragged pose is not finite`);
  const before = p.keyPoses[i];
  const contacts = before.contacts.map((c) =>
    c.limb === limb && c.active && position ? { ...stated(c), position: [...position] as [number, number, number] } : c);
  const after: KeyPose = { ...before, q: [...q], contacts };
  return {
    label: `Drag ${limb === 'body' ? 'the body' : LIMB_NAME[limb]} in key pose ${i + 1}`,
    do: (s) => mapPose(s, id, () => after),
    undo: (s) => mapPose(s, id, () => before),
  };
}

/**
 * Makes the project's scenario its own (`custom`, imported files) with that scenario's key
 * poses. Undo brings back the previous scenario (built-in or custom) and key poses.
 */
export function setCustomScenario(p: Project, custom: CustomScenario, keyPoses: KeyPose[]): Command {
  const before = { scenario: p.scenario, custom: p.custom, keyPoses: p.keyPoses };
  const put = (s: Project, v: typeof before): Project => {
    const { custom: _, ...rest } = s;
    return { ...rest, scenario: v.scenario, ...(v.custom ? { custom: v.custom } : {}), keyPoses: v.keyPoses };
  };
  return {
    label: `Import ${custom.title.replace(/^Imported: /, '')}`,
    selectAfterDo: keyPoses[0]?.id,
    selectAfterUndo: before.keyPoses[0]?.id,
    do: (s) => put(s, { scenario: CUSTOM_SCENARIO, custom, keyPoses }),
    undo: (s) => put(s, before),
  };
}
