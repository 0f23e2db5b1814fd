import { describe, expect, it } from 'vitest';
import { migrateProject, newProject, parseProject, PROJECT_VERSION, type ProjectMigration, serialiseProject } from './Project';

describe('project versions', () => {
  it('reads the current version as it is', () => {
    const p = newProject('walk');
    expect(parseProject(serialiseProject(p))).toEqual(p);
    expect(p.version).toBe(PROJECT_VERSION);
  });

  it('migrates an older file step by step before validating it', () => {
    // A made-up history: version 1 files had `frameRate` at the top, version 2 moved it.
    const steps: Record<number, ProjectMigration> = {
      1: ({ frameRate, ...p }) => ({ ...p, version: 2, settings: { frameRate, friction: 0.7 } }),
      2: (p) => ({ ...p, version: 3, payloads: p.payloads ?? [] }),
    };
    const old = { format: 'poise-project', version: 1, scenario: 'walk', frameRate: 60, keyPoses: [] };
    expect(migrateProject(old, steps, 3)).toEqual({
      format: 'poise-project', version: 3, scenario: 'walk', keyPoses: [], settings: { frameRate: 60, friction: 0.7 }, payloads: [],
    });
  });

  it('migrates a version-1 file: its settings, which never reached the planner, go', () => {
    const v1 = { ...newProject('walk'), version: 1, settings: { frameRate: 30, friction: 0.7 } };
    const p = parseProject(JSON.stringify(v1));
    expect(p.version).toBe(2);
    expect(p.settings).toEqual({});
    expect(p.keyPoses).toEqual(v1.keyPoses);
  });

  it('reads each setting, and names a wrong one', () => {
    const text = (settings: unknown) => JSON.stringify({ ...newProject('walk'), settings });
    const all = { friction: 0.3, keyVelocities: 'zero', iterations: 50, timeBudget: 2.5, seed: 0 };
    expect(parseProject(text(all)).settings).toEqual(all);
    expect(() => parseProject(text({ friction: 0 }))).toThrow(/^settings\.friction must be between 0\.05 and 2, got 0$/);
    expect(() => parseProject(text({ iterations: 2.5 }))).toThrow(/^settings\.iterations must be a whole number, got 2\.5$/);
    expect(() => parseProject(text({ timeBudget: 'long' }))).toThrow(/^settings\.timeBudget must be a number \(s\), got "long"$/);
    expect(() => parseProject(text({ keyVelocities: 'fast' }))).toThrow(/^settings\.keyVelocities must be "free_limbs" or "zero"/);
  });

  it('names a version it cannot read', () => {
    const text = (version: unknown) => JSON.stringify({ ...newProject('walk'), version });
    expect(() => parseProject(text(PROJECT_VERSION + 1))).toThrow(/^version is 3: the file was written by a newer Poise/);
    expect(() => parseProject(text(undefined))).toThrow(/^version must be a whole number from 1 to 2, got nothing/);
    expect(() => parseProject(text(0.5))).toThrow(/^version must be a whole number/);
    expect(() => migrateProject({ format: 'poise-project', version: 1 }, {}, 2)).toThrow(/cannot migrate version 1 files/);
  });
});
