/**
 * The scenarios a project can be set in, as listed by `public/scenarios/index.json` (one entry per
 * scenario file `public/scenarios/<name>.json`). The `name` is what the project stores and what
 * the planner worker loads.
 */
export interface Scenario {
  /** Stable id stored in projects: the scenario file's name without `.json`. */
  name: string;
  /** Shown in the picker. */
  title: string;
  /** One sentence for the tooltip. */
  description: string;
}

/** The scenario a new project starts in. */
export const DEFAULT_SCENARIO = 'walk';

/** Where the scenario files are, relative to the page. */
export const SCENARIO_BASE = './scenarios/';

/**
 * Scenario ids of earlier versions of the app and the scenario that replaces each: projects
 * saved with them open in the replacement.
 */
export const LEGACY_SCENARIOS: Readonly<Record<string, string>> = {
  flat: 'walk', dodge: 'crawl', tunnel: 'crawl', stepladder: 'climb',
};

/** Checks the parsed `index.json` (a list of `{name, title, description}`). */
export function parseScenarioIndex(json: unknown): Scenario[] {
  if (!Array.isArray(json) || json.length === 0) throw new Error('scenarios/index.json must be a non-empty list');
  const seen = new Set<string>();
  return json.map((s, i) => {
    const at = `scenarios/index.json[${i}]`;
    if (typeof s !== 'object' || s === null) throw new Error(`${at} must be an object`);
    const { name, title, description } = s as Record<string, unknown>;
    if (typeof name !== 'string' || !/^[a-z0-9][a-z0-9-]*$/.test(name)) throw new Error(`${at}.name must be a file name like "walk", got ${JSON.stringify(name)}`);
    if (seen.has(name)) throw new Error(`${at}.name "${name}" is listed twice`);
    seen.add(name);
    if (typeof title !== 'string' || !title) throw new Error(`${at}.title must be a non-empty string`);
    return { name, title, description: typeof description === 'string' ? description : '' };
  });
}

/** Fetches and checks the scenario list. */
export async function fetchScenarios(base = SCENARIO_BASE): Promise<Scenario[]> {
  const r = await fetch(`${base}index.json`);
  if (!r.ok) throw new Error(`${base}index.json: HTTP ${r.status}`);
  return parseScenarioIndex(await r.json());
}

/** The scenario a stored id means today: itself if known, its replacement if it is a legacy id. */
export function migrateScenario(id: string, known: readonly string[]): string {
  if (known.includes(id)) return id;
  const next = LEGACY_SCENARIOS[id];
  return next !== undefined && known.includes(next) ? next : id;
}
