/** Error messages as dismissable toasts with role "alert" (announced at once by screen readers). */
import { byId, el } from './el';

/** How long a report ("info") stays up unless the pointer or focus is on it (ms). */
export const INFO_TOAST_MS = 15_000;

export class Alerts {
  private readonly box = byId<HTMLDivElement>('alerts');

  /**
   * Shows a message. An error stays until dismissed; a report (`kind` "info", e.g. what an
   * import mapped) goes by itself after `INFO_TOAST_MS` unless the pointer or focus is on it,
   * so it does not keep covering the plan card. Returns the toast element.
   */
  show(title: string, detail: string, kind: 'error' | 'info' = 'error'): HTMLElement {
    const close = el('button', { type: 'button', class: 'toast-close', 'aria-label': 'Dismiss', title: 'Dismiss this message' }, '×');
    const toast = el('div', { role: 'alert', class: 'toast', 'data-kind': kind },
      el('div', { class: 'toast-text' }, el('strong', {}, title), el('p', {}, detail)), close);
    close.onclick = () => toast.remove();
    this.box.append(toast);
    if (kind === 'info') {
      const expire = () => {
        if (toast.matches(':hover') || toast.contains(document.activeElement)) setTimeout(expire, 2000);
        else toast.remove();
      };
      setTimeout(expire, INFO_TOAST_MS);
    }
    return toast;
  }

  clear() {
    this.box.replaceChildren();
  }
}
