/**
 * Keyboard shortcuts of the page: Space play/pause, ←/→ one frame, Home/End first/last frame,
 * F camera follows the character (where the page has it), Ctrl+Z undo, Ctrl+Shift+Z and Ctrl+Y redo (⌘ on macOS). None act while the user types in a
 * text or number field or a text area (a focused select keeps its keys but not Ctrl+Z); Space
 * and arrows are left to a focused button, checkbox or slider, which use them natively.
 */
export interface ShortcutActions {
  togglePlay(): void;
  step(delta: -1 | 1): void;
  first(): void;
  last(): void;
  undo(): void;
  redo(): void;
  /** Switches the camera's following of the character on or off. */
  toggleFollow?(): void;
}

const NATIVE_KEYS_INPUTS = new Set(['checkbox', 'radio', 'range', 'button', 'submit', 'reset', 'color', 'file']);

/** Whether `t` is a field the user is typing into (where every key belongs to it). */
export function isTyping(t: EventTarget | null): boolean {
  if (!(t instanceof HTMLElement)) return false;
  if (t.isContentEditable || t instanceof HTMLTextAreaElement || t instanceof HTMLSelectElement) return true;
  return t instanceof HTMLInputElement && !NATIVE_KEYS_INPUTS.has(t.type);
}

/** Whether `t` edits text, where Ctrl+Z is the field's own undo. */
export function isTextEntry(t: EventTarget | null): boolean {
  return isTyping(t) && !(t instanceof HTMLSelectElement);
}

/** Installs the shortcuts on `target` (the page, or a player's shadow root); returns the remover. */
export function installShortcuts(target: Document | ShadowRoot, a: ShortcutActions): () => void {
  const onKey = (e: KeyboardEvent) => {
    const mod = e.ctrlKey || e.metaKey;
    if (e.defaultPrevented || e.altKey || (mod ? isTextEntry(e.target) : isTyping(e.target))) return;
    const key = e.key.length === 1 ? e.key.toLowerCase() : e.key;
    if (mod && key === 'z') { e.preventDefault(); if (e.shiftKey) a.redo(); else a.undo(); return; }
    if (mod && key === 'y') { e.preventDefault(); a.redo(); return; }
    if (mod) return;
    const t = e.target as HTMLElement | null;
    const native = t instanceof HTMLButtonElement || t instanceof HTMLInputElement; // button, checkbox, range
    if (key === ' ' && !native) { e.preventDefault(); a.togglePlay(); return; }
    const slider = t instanceof HTMLInputElement && t.type === 'range';
    if (slider) return;
    if (key === 'ArrowLeft') { e.preventDefault(); a.step(-1); }
    else if (key === 'ArrowRight') { e.preventDefault(); a.step(1); }
    else if (key === 'Home') { e.preventDefault(); a.first(); }
    else if (key === 'End') { e.preventDefault(); a.last(); }
    else if (key === 'f' && a.toggleFollow && !e.shiftKey) { e.preventDefault(); a.toggleFollow(); }
  };
  target.addEventListener('keydown', onKey as EventListener);
  return () => target.removeEventListener('keydown', onKey as EventListener);
}
