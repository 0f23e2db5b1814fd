import { describe, expect, it } from 'vitest';
import {
  addKeyPose, canDelete, canMove, type Command, deleteKeyPose, duplicateKeyPose, moveKeyPose, replaceProject,
  dragEndEffector, setDuration, setScenario, setSetting, toggleContact,
} from './commands';
import { isContactActive, newProject, parseProject, type Project, ProjectError, serialiseProject, validateProject } from './Project';
import { readFileSync } from 'node:fs';
import { parseScenarioIndex } from './scenarios';

const SCENARIO_IDS = parseScenarioIndex(JSON.parse(readFileSync('public/scenarios/index.json', 'utf8'))).map((s) => s.name);
import { Store } from './Store';

/** A project with three distinguishable key poses k1, k2, k3. */
function sample(): Project {
  const p = newProject('walk');
  return {
    ...p,
    keyPoses: [
      { id: 'k1', q: [0, 0, 0.9], contacts: [{ limb: 'left_foot', active: true }, { limb: 'right_foot', active: true }], duration: 1 },
      { id: 'k2', q: [0.3, 0, 0.9], contacts: [{ limb: 'left_foot', active: true, position: [0.3, 0.1, 0] }], duration: 0.5 },
      { id: 'k3', q: [0.6, 0, 0.9], contacts: [{ limb: 'right_foot', active: true }], duration: 2 },
    ],
    payloads: [{ name: 'suitcase', body: 'right_hand', mass: 8, offset: [0, 0, -0.2] }],
  };
}

const ids = (s: Store) => s.project.keyPoses.map((k) => k.id);

/** Runs `make(project)` on a store, checks it changed, undo restores exactly, redo re-applies exactly. */
function roundTrip(make: (p: Project) => Command) {
  const s = new Store(sample());
  const before = structuredClone(s.project);
  s.run(make(s.project));
  const after = structuredClone(s.project);
  expect(after).not.toEqual(before);
  expect(s.undo()).toBe(true);
  expect(s.project).toEqual(before);
  expect(s.redo()).toBe(true);
  expect(s.project).toEqual(after);
  expect(s.undo()).toBe(true);
  expect(s.project).toEqual(before);
  return { s, after };
}

describe('commands undo and redo', () => {
  it('add key pose after the selection', () => {
    const { after } = roundTrip((p) => addKeyPose(p, 'k1'));
    expect(after.keyPoses.map((k) => k.id)).toEqual(['k1', 'k4', 'k2', 'k3']);
    expect(after.keyPoses[1].q).toEqual([0, 0, 0.9]);
    expect(isContactActive(after.keyPoses[1], 'left_foot')).toBe(true);
  });
  it('add key pose at the end', () => {
    const { after } = roundTrip((p) => addKeyPose(p));
    expect(after.keyPoses.map((k) => k.id)).toEqual(['k1', 'k2', 'k3', 'k4']);
  });
  it('duplicate copies everything but the id', () => {
    const { after } = roundTrip((p) => duplicateKeyPose(p, 'k2'));
    expect(after.keyPoses.map((k) => k.id)).toEqual(['k1', 'k2', 'k4', 'k3']);
    expect({ ...after.keyPoses[2], id: 'k2' }).toEqual(after.keyPoses[1]);
    expect(after.keyPoses[2].contacts[0].position).not.toBe(after.keyPoses[1].contacts[0].position);
  });
  it('delete and undo puts the pose back in place', () => {
    const { after } = roundTrip((p) => deleteKeyPose(p, 'k2'));
    expect(after.keyPoses.map((k) => k.id)).toEqual(['k1', 'k3']);
  });
  it('move up and down', () => {
    expect(roundTrip((p) => moveKeyPose(p, 'k2', -1)).after.keyPoses.map((k) => k.id)).toEqual(['k2', 'k1', 'k3']);
    expect(roundTrip((p) => moveKeyPose(p, 'k2', 1)).after.keyPoses.map((k) => k.id)).toEqual(['k1', 'k3', 'k2']);
  });
  it('set duration', () => {
    expect(roundTrip((p) => setDuration(p, 'k1', 0.75)).after.keyPoses[0].duration).toBe(0.75);
    expect(() => setDuration(sample(), 'k1', 0)).toThrow(/duration/);
  });
  it('set a planner setting, and back to the scenario\'s', () => {
    const { s, after } = roundTrip((p) => setSetting(p, 'friction', 0.3, 'friction'));
    expect(after.settings).toEqual({ friction: 0.3 });
    s.run(setSetting(s.project, 'friction', 0.3, 'friction'));
    s.run(setSetting(s.project, 'friction', undefined, 'friction'));
    expect(s.project.settings).toEqual({});
    expect(s.undo()).toBe(true);
    expect(s.project.settings).toEqual({ friction: 0.3 });
    expect(setSetting(sample(), 'seed', undefined, 'seed').label).toBe("Set seed to the scenario's");
  });
  it('toggle contact on, off, and a limb without an entry', () => {
    expect(isContactActive(roundTrip((p) => toggleContact(p, 'k1', 'left_foot')).after.keyPoses[0], 'left_foot')).toBe(false);
    const on = roundTrip((p) => toggleContact(p, 'k1', 'left_hand')).after.keyPoses[0];
    expect(isContactActive(on, 'left_hand')).toBe(true);
    // the target position survives a release
    const rel = roundTrip((p) => toggleContact(p, 'k2', 'left_foot')).after.keyPoses[1];
    expect(rel.contacts[0]).toEqual({ limb: 'left_foot', active: false, position: [0.3, 0.1, 0] });
  });
  it('drag an end-effector: new q, the snapped target of an active contact, detected flag gone', () => {
    const moved = roundTrip((p) => dragEndEffector(p, 'k2', 'left_foot', [0.4, 0, 0.9], [0.5, 0.1, 0])).after.keyPoses[1];
    expect(moved.q).toEqual([0.4, 0, 0.9]);
    expect(moved.contacts[0]).toEqual({ limb: 'left_foot', active: true, position: [0.5, 0.1, 0] });
    // A free limb (no contact entry) only moves; other contacts keep their targets.
    const hand = roundTrip((p) => dragEndEffector(p, 'k2', 'right_hand', [0.2, 0, 0.9], null)).after.keyPoses[1];
    expect(hand.contacts).toEqual(sample().keyPoses[1].contacts);
    expect(() => dragEndEffector(sample(), 'k1', 'left_foot', [Number.NaN], null)).toThrow(/not finite/);
  });
  it('set scenario', () => {
    expect(roundTrip((p) => setScenario(p, 'truck')).after.scenario).toBe('truck');
  });
  it('set scenario with its key poses: undo brings back both', () => {
    const poses = [
      { id: 'k1', q: [1, 2], contacts: [{ limb: 'left_hand' as const, active: true, detected: true }], duration: 2 },
      { id: 'k2', q: [3, 4], contacts: [], duration: 1 },
    ];
    const { after } = roundTrip((p) => setScenario(p, 'climb', poses));
    expect(after.scenario).toBe('climb');
    expect(after.keyPoses).toEqual(poses);
  });
  it('toggling a detected contact makes it stated', () => {
    const p = sample();
    const withDetected = { ...p, keyPoses: [{ ...p.keyPoses[0], contacts: [{ limb: 'left_foot' as const, active: true, detected: true }] }, ...p.keyPoses.slice(1)] };
    const s = new Store(withDetected);
    s.run(toggleContact(s.project, 'k1', 'left_foot'));
    expect(s.project.keyPoses[0].contacts[0]).toEqual({ limb: 'left_foot', active: false });
    expect(validateProject(JSON.parse(JSON.stringify(withDetected)), SCENARIO_IDS).keyPoses[0].contacts[0].detected).toBe(true);
  });
  it('a legacy scenario id opens in its replacement', () => {
    expect(validateProject({ ...sample(), scenario: 'flat' }, SCENARIO_IDS).scenario).toBe('walk');
    expect(validateProject({ ...sample(), scenario: 'stepladder' }, SCENARIO_IDS).scenario).toBe('climb');
  });
  it('replace project (open a file)', () => {
    expect(roundTrip((p) => replaceProject(p, newProject('crawl'), 'Open x')).after.scenario).toBe('crawl');
  });
  it('guards: last pose cannot be deleted, ends cannot move out', () => {
    const one = newProject('walk');
    expect(canDelete(one)).toBe(false);
    expect(() => deleteKeyPose(one, 'k1')).toThrow(/at least one/);
    expect(canMove(sample(), 'k1', -1)).toBe(false);
    expect(canMove(sample(), 'k3', 1)).toBe(false);
    expect(() => moveKeyPose(sample(), 'k3', 1)).toThrow();
  });
});

describe('store', () => {
  it('a new command clears redo; selection follows commands', () => {
    const s = new Store(sample());
    s.select('k2');
    s.run(duplicateKeyPose(s.project, 'k2'));
    expect(s.selectedId).toBe('k4');
    s.undo();
    expect(s.selectedId).toBe('k2');
    expect(s.canRedo).toBe(true);
    s.run(deleteKeyPose(s.project, 'k3'));
    expect(s.canRedo).toBe(false);
    expect(s.redo()).toBe(false);
    expect(ids(s)).toEqual(['k1', 'k2']);
  });
  it('notifies listeners with the change kind', () => {
    const s = new Store(sample());
    const kinds: string[] = [];
    const off = s.subscribe((_, c) => kinds.push(`${c.kind}:${c.projectChanged}`));
    s.run(setScenario(s.project, 'truck'));
    s.undo();
    s.redo();
    s.select('k3');
    s.load(newProject('walk'));
    off();
    s.select('k1');
    expect(kinds).toEqual(['do:true', 'undo:true', 'redo:true', 'select:false', 'load:true']);
    expect(s.canUndo).toBe(false);
  });
  it('keeps at most `limit` undo steps', () => {
    const s = new Store(sample(), 2);
    for (const d of [1.1, 1.2, 1.3]) s.run(setDuration(s.project, 'k1', d));
    expect(s.undo()).toBe(true);
    expect(s.undo()).toBe(true);
    expect(s.undo()).toBe(false);
    expect(s.project.keyPoses[0].duration).toBe(1.1);
  });
  it('does not mutate old projects', () => {
    const s = new Store(sample());
    const p0 = s.project;
    const frozen = structuredClone(p0);
    s.run(toggleContact(p0, 'k1', 'right_hand'));
    s.run(moveKeyPose(s.project, 'k1', 1));
    expect(p0).toEqual(frozen);
  });
});

describe('project file', () => {
  it('round-trips through text', () => {
    const p = sample();
    expect(parseProject(serialiseProject(p), SCENARIO_IDS)).toEqual(p);
  });
  it('drops unknown fields', () => {
    const v = { ...JSON.parse(serialiseProject(sample())), extra: 1 };
    expect('extra' in validateProject(v)).toBe(false);
  });
  const broken: [string, (j: any) => void, RegExp][] = [
    ['format', (j) => { j.format = 'x'; }, /^format must be "poise-project"/],
    ['version', (j) => { j.version = 3; }, /^version is 3: the file was written by a newer Poise/],
    ['scenario', (j) => { j.scenario = 'moon'; }, /^scenario must be one of/],
    ['keyPoses', (j) => { j.keyPoses = []; }, /^keyPoses must hold at least one/],
    ['duration', (j) => { j.keyPoses[1].duration = -1; }, /^keyPoses\[1\]\.duration must be between/],
    ['duration type', (j) => { j.keyPoses[2].duration = '2'; }, /^keyPoses\[2\]\.duration must be a number \(s\)/],
    ['q length', (j) => { j.keyPoses[1].q = [1]; }, /^keyPoses\[1\]\.q has 1 values/],
    ['q value', (j) => { j.keyPoses[0].q[2] = null; }, /^keyPoses\[0\]\.q\[2\] must be a number/],
    ['duplicate id', (j) => { j.keyPoses[2].id = 'k1'; }, /^keyPoses\[2\]\.id "k1" is used twice/],
    ['limb', (j) => { j.keyPoses[0].contacts[0].limb = 'tail'; }, /^keyPoses\[0\]\.contacts\[0\]\.limb must be one of/],
    ['limb twice', (j) => { j.keyPoses[0].contacts[1].limb = 'left_foot'; }, /^keyPoses\[0\]\.contacts\[1\]\.limb left_foot appears twice/],
    ['active', (j) => { j.keyPoses[0].contacts[0].active = 1; }, /^keyPoses\[0\]\.contacts\[0\]\.active must be true or false/],
    ['position', (j) => { j.keyPoses[1].contacts[0].position = [0, 1]; }, /^keyPoses\[1\]\.contacts\[0\]\.position must be \[x, y, z\]/],
    ['payload mass', (j) => { j.payloads[0].mass = 0; }, /^payloads\[0\]\.mass must be between/],
    ['settings', (j) => { delete j.settings; }, /^settings must be an object/],
    ['iterations', (j) => { j.settings.iterations = 10_000; }, /^settings\.iterations must be between 1 and 5000/],
    ['friction', (j) => { j.settings.friction = 'high'; }, /^settings\.friction must be a number/],
  ];
  for (const [what, breakIt, message] of broken) {
    it(`names the field when ${what} is wrong`, () => {
      const j = JSON.parse(serialiseProject(sample()));
      breakIt(j);
      let err: unknown;
      try { validateProject(j, SCENARIO_IDS); } catch (e) { err = e; }
      expect(err).toBeInstanceOf(ProjectError);
      expect((err as Error).message).toMatch(message);
    });
  }
  it('reports bad JSON', () => {
    expect(() => parseProject('{"format": ')).toThrow(/not valid JSON/);
  });
});
