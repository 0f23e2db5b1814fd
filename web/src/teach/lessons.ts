/**
 * Short lessons on balance, each built on a scenario: what to look at and what to try, beside the
 * live free-body diagram. `setup` puts the app into the lesson's starting state through the
 * host (every step is an ordinary, undoable edit).
 */
import type { DragTarget } from '../planner/protocol';
import type { Limb } from '../state/Project';

export interface LessonHost {
  /** Switches to a built-in scenario (its key poses) and waits until it is shown. */
  useScenario(name: string): Promise<void>;
  /** Selects key pose `index` (0-based); resolves once it is shown. */
  selectKeyPose(index: number): Promise<void>;
  /** Frames the camera on what is shown, head to feet. */
  focusView(): void;
  /** Sets a limb's contact in key pose `index`. */
  setContact(index: number, limb: Limb, active: boolean): void;
  /** Picks what the drag handle moves (a limb, or the body). */
  dragLimb(limb: DragTarget | null): void;
  /** Adds a wall beside the character's right hand in the current scenario (a box, 10 cm thick). */
  addWallBesideRightHand(): Promise<void>;
  /** Shows or hides an overlay of the 3-D view. */
  setOverlay(id: 'cones' | 'forces' | 'support' | 'com', on: boolean): void;
}

export interface Lesson {
  id: string;
  title: string;
  /** The lesson's page: a few short paragraphs. */
  text: string[];
  setup(host: LessonHost): Promise<void>;
}

export const LESSONS: Lesson[] = [
  {
    id: 'one-foot',
    title: 'Standing on one foot',
    text: [
      'A body at rest is balanced when the forces from the ground can cancel its weight. On flat ground they can only push, so their sum acts inside the support polygon — the outline around the feet on the ground (green or red on the floor).',
      'The right foot has just been lifted. The yellow ball is the centre of mass; the line below it meets the ground where the weight acts. It is outside the polygon of the left foot alone, so no pushing force can hold the body: the diagram shows a residual, the part of the weight nothing carries.',
      'Try it: "body" is picked in the Pose section. Drag the arrows to move the hips over the left foot (the foot stays where it is, the legs bend) — when the centre of mass is above the foot, the answer turns to balanced. Then pick "left foot" and drag the foot away from under the body: the support polygon leaves the centre of mass behind.',
    ],
    async setup(h) {
      await h.useScenario('walk');
      await h.selectKeyPose(0);
      h.setContact(0, 'right_foot', false);
      h.setOverlay('support', true);
      h.setOverlay('com', true);
      h.dragLimb('body');
    },
  },
  {
    id: 'wall',
    title: 'Leaning on a wall',
    text: [
      'A hand on a wall pushes along the wall\'s normal, sideways, and can only hold up weight through friction: the force must stay inside the friction cone drawn at each contact (its half-angle is atan μ).',
      'A wall now stands beside the right hand. Switch on the right hand\'s contact (RH in the key pose), pick "right hand" and drag it onto the wall: it snaps flat against it. The diagram shows how much the hand carries.',
      'Lean further: drag the feet away from the wall. The feet and the hand share the load; when the hand would need more friction than the wall gives, the answer says the force leaves its cone.',
    ],
    async setup(h) {
      await h.useScenario('walk');
      await h.selectKeyPose(0);
      await h.addWallBesideRightHand();
      h.setOverlay('cones', true);
      h.setOverlay('forces', true);
      h.dragLimb('right_hand');
    },
  },
  {
    id: 'climb',
    title: 'Climbing with hands',
    text: [
      'On the climbing wall there is no floor: hands and feet on the holds carry the whole body. The forces at the holds are drawn as arrows at the contacts; the feet have friction cones.',
      'A foot on a hold can only push, inside its cone. The hands grip: closed around a hold, a hand can pull as well, which is what keeps the body from falling back off the wall (hands that only push could not hold key poses 13 to 18 of this climb). A gripping hand has no cone.',
      'Step through the key poses, then press Plan and scrub: in motion the inertia force (−m c̈) joins the weight in the diagram, and the planner chooses forces the hands can grip and the feet can push.',
    ],
    async setup(h) {
      await h.useScenario('climb');
      await h.selectKeyPose(14); // the body hangs off the wall: only gripping hands hold it
      h.focusView(); // high up the wall, out of the first view
      h.setOverlay('cones', true);
      h.setOverlay('forces', true);
    },
  },
  {
    id: 'suitcase',
    title: 'Carrying a suitcase',
    text: [
      'A 15 kg suitcase in the right hand moves the centre of mass of body and suitcase towards the right. Compare the diagram with that of the plain walk: the weight is larger and acts further right.',
      'To stay balanced while one foot is in the air, the body must lean away from the suitcase so that the centre of mass stays over the standing foot. Press Plan: the planner finds that lean, and the balance residual plot stays near zero.',
      'In the Payload section, change the mass and plan again; watch how far the body has to lean and how the force under each foot changes.',
    ],
    async setup(h) {
      await h.useScenario('suitcase');
      await h.selectKeyPose(0);
      h.setOverlay('forces', true);
      h.setOverlay('com', true);
    },
  },
];
