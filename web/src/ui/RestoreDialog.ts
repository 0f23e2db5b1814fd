/** The "Restore autosave from <time>?" dialog. Resolves true for Restore, false for Start fresh. */
import { byId } from './el';

export function askRestore(savedAt: number, detail: string): Promise<boolean> {
  const dialog = byId<HTMLDialogElement>('restore');
  byId('restore-title').textContent = `Restore autosave from ${new Date(savedAt).toLocaleString()}?`;
  byId('restore-detail').textContent = detail;
  return new Promise((resolve) => {
    const finish = (v: boolean) => {
      dialog.close();
      resolve(v);
    };
    byId<HTMLButtonElement>('restore-ok').onclick = () => finish(true);
    byId<HTMLButtonElement>('restore-fresh').onclick = () => finish(false);
    dialog.oncancel = (e) => { e.preventDefault(); finish(false); };
    dialog.showModal();
  });
}
