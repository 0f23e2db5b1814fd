/**
 * The project store: the current project, the selected key pose, and undo/redo stacks of
 * commands. Listeners hear about every change (edit, undo, redo, selection, load).
 */
import type { Command } from './commands';
import type { Project } from './Project';

/** Why the store changed. `load` replaces the project without an undo entry (autosave restore). */
export type ChangeKind = 'do' | 'undo' | 'redo' | 'select' | 'load';

export interface StoreChange {
  kind: ChangeKind;
  /** The command that ran (do/undo/redo). */
  command?: Command;
  /** Whether the project itself changed (false for a pure selection change). */
  projectChanged: boolean;
}

export type StoreListener = (store: Store, change: StoreChange) => void;

export class Store {
  private current: Project;
  private selected: string;
  private readonly undoStack: Command[] = [];
  private readonly redoStack: Command[] = [];
  private readonly listeners = new Set<StoreListener>();

  /** `limit`: how many undo steps are kept (the oldest are dropped). */
  constructor(project: Project, private readonly limit = 200) {
    this.current = project;
    this.selected = project.keyPoses[0].id;
  }

  get project(): Project { return this.current; }
  /** Id of the selected key pose (always one of the project's). */
  get selectedId(): string { return this.selected; }
  get canUndo(): boolean { return this.undoStack.length > 0; }
  get canRedo(): boolean { return this.redoStack.length > 0; }
  /** Label of the command `undo` would revert, if any. */
  get undoLabel(): string | undefined { return this.undoStack.at(-1)?.label; }
  get redoLabel(): string | undefined { return this.redoStack.at(-1)?.label; }

  /** Runs a command and records it for undo; clears the redo stack. */
  run(command: Command) {
    this.current = command.do(this.current);
    this.undoStack.push(command);
    if (this.undoStack.length > this.limit) this.undoStack.shift();
    this.redoStack.length = 0;
    this.reselect(command.selectAfterDo);
    this.emit({ kind: 'do', command, projectChanged: true });
  }

  undo(): boolean {
    const c = this.undoStack.pop();
    if (!c) return false;
    this.current = c.undo(this.current);
    this.redoStack.push(c);
    this.reselect(c.selectAfterUndo);
    this.emit({ kind: 'undo', command: c, projectChanged: true });
    return true;
  }

  redo(): boolean {
    const c = this.redoStack.pop();
    if (!c) return false;
    this.current = c.do(this.current);
    this.undoStack.push(c);
    this.reselect(c.selectAfterDo);
    this.emit({ kind: 'redo', command: c, projectChanged: true });
    return true;
  }

  select(id: string) {
    if (id === this.selected || !this.current.keyPoses.some((k) => k.id === id)) return;
    this.selected = id;
    this.emit({ kind: 'select', projectChanged: false });
  }

  /** Replaces the project and forgets the history (a restored autosave, "Start fresh"). */
  load(project: Project) {
    this.current = project;
    this.undoStack.length = 0;
    this.redoStack.length = 0;
    this.selected = project.keyPoses[0].id;
    this.emit({ kind: 'load', projectChanged: true });
  }

  /** Adds a listener; returns the function that removes it. */
  subscribe(l: StoreListener): () => void {
    this.listeners.add(l);
    return () => this.listeners.delete(l);
  }

  private reselect(preferred: string | undefined) {
    const ks = this.current.keyPoses;
    if (preferred && ks.some((k) => k.id === preferred)) this.selected = preferred;
    else if (!ks.some((k) => k.id === this.selected)) this.selected = ks[0].id;
  }

  private emit(change: StoreChange) {
    for (const l of this.listeners) l(this, change);
  }
}
