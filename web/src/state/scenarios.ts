/**
 * The scenarios a project can be set in: the scenes of Park & Manocha's experiments that the
 * planner's scene module reads (ITOMP and HPP fixtures), plus flat ground. The `id` is what the
 * project stores and what the planner's `plan` request receives.
 */
export interface Scenario {
  /** Stable id stored in projects. */
  id: string;
  /** Shown in the picker. */
  title: string;
  /** One sentence for the tooltip. */
  description: string;
}

export const SCENARIOS: readonly Scenario[] = [
  { id: 'flat', title: 'Flat ground', description: 'Level ground with no obstacles.' },
  { id: 'truck', title: 'Climb onto a truck', description: 'Climb onto the bed of a truck using hands and feet (ITOMP truck scene).' },
  { id: 'dodge', title: 'Dodge obstacles', description: 'Step through a set of obstacles without touching them (ITOMP dodge scene).' },
  { id: 'tunnel', title: 'Crouch through a tunnel', description: 'Pass through a low tunnel (ITOMP tunnel scene).' },
  { id: 'stepladder', title: 'Climb a stepladder', description: 'Climb the steps of a ladder (HPP stepladder scene).' },
];

export const SCENARIO_IDS: readonly string[] = SCENARIOS.map((s) => s.id);
export const DEFAULT_SCENARIO = 'flat';
