/**
 * Autosave of the project to IndexedDB: database `poise`, object store `autosave`. Each save is a
 * new record `{seq, savedAt, text, checksum}`; the newest `keep` (3) are kept. A record is good
 * when its checksum matches its text and the text parses and validates as a project.
 *
 * `AutosaveStore` is the storage; `Debouncer` runs a save about a second after the last edit.
 */
import { parseProject, type Project, serialiseProject } from './Project';

/** A stored autosave record. */
export interface AutosaveRecord {
  /** Increasing sequence number (the key). */
  seq: number;
  /** When it was saved (ms since the Unix epoch). */
  savedAt: number;
  /** The project file text (`serialiseProject`). */
  text: string;
  /** `checksum(text)`. */
  checksum: string;
}

/** What `AutosaveStore.recover` found. */
export interface Recovery {
  /** The newest good record's project, if any. */
  project?: Project;
  /** When that record was saved (ms since epoch). */
  savedAt?: number;
  /** Whether the good record is the newest one (false: newer records were corrupt). */
  newest: boolean;
  /** Why each newer record was rejected, newest first. */
  rejected: string[];
}

/** FNV-1a 32-bit hash of the UTF-16 code units, as 8 hex digits. Detects corruption, not tampering. */
export function checksum(text: string): string {
  let h = 0x811c9dc5;
  for (let i = 0; i < text.length; i++) {
    h ^= text.charCodeAt(i);
    h = Math.imul(h, 0x01000193) >>> 0;
  }
  return h.toString(16).padStart(8, '0');
}

const DB_NAME = 'poise';
const STORE = 'autosave';

function request<T>(r: IDBRequest<T>): Promise<T> {
  return new Promise((resolve, reject) => {
    r.onsuccess = () => resolve(r.result);
    r.onerror = () => reject(r.error ?? new Error('IndexedDB request failed'));
  });
}

function done(tx: IDBTransaction): Promise<void> {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
  });
}

export class AutosaveStore {
  private db: Promise<IDBDatabase> | null = null;

  /** `factory`: the IndexedDB to use (the page's by default; `fake-indexeddb` in unit tests). */
  constructor(
    private readonly factory: IDBFactory = globalThis.indexedDB,
    private readonly keep = 3,
    private readonly knownScenarios?: readonly string[],
    private readonly now: () => number = Date.now,
  ) {}

  private open(): Promise<IDBDatabase> {
    this.db ??= new Promise((resolve, reject) => {
      const r = this.factory.open(DB_NAME, 1);
      r.onupgradeneeded = () => r.result.createObjectStore(STORE, { keyPath: 'seq' });
      r.onsuccess = () => resolve(r.result);
      r.onerror = () => reject(r.error ?? new Error('could not open IndexedDB'));
    });
    return this.db;
  }

  /** Every record, newest first. */
  async list(): Promise<AutosaveRecord[]> {
    const db = await this.open();
    const tx = db.transaction(STORE, 'readonly');
    const all = (await request(tx.objectStore(STORE).getAll())) as AutosaveRecord[];
    return all.sort((a, b) => b.seq - a.seq);
  }

  /** Saves a new version and drops all but the newest `keep`. Returns the record written. */
  async save(project: Project): Promise<AutosaveRecord> {
    const text = serialiseProject(project);
    const db = await this.open();
    const tx = db.transaction(STORE, 'readwrite');
    const os = tx.objectStore(STORE);
    const keys = ((await request(os.getAllKeys())) as number[]).sort((a, b) => a - b);
    const rec: AutosaveRecord = { seq: (keys.at(-1) ?? 0) + 1, savedAt: this.now(), text, checksum: checksum(text) };
    os.put(rec);
    const all = [...keys, rec.seq];
    for (const k of all.slice(0, Math.max(0, all.length - this.keep))) os.delete(k);
    await done(tx);
    return rec;
  }

  /** Why a record is not good, or null when it is. */
  check(rec: AutosaveRecord): string | null {
    if (typeof rec.text !== 'string') return 'no project text';
    if (checksum(rec.text) !== rec.checksum) return 'checksum mismatch (the record is corrupted)';
    try {
      parseProject(rec.text, this.knownScenarios);
      return null;
    } catch (e) {
      return e instanceof Error ? e.message : String(e);
    }
  }

  /** Finds the newest good record. */
  async recover(): Promise<Recovery> {
    const rejected: string[] = [];
    const recs = await this.list();
    for (let i = 0; i < recs.length; i++) {
      const why = this.check(recs[i]);
      if (why === null) {
        return { project: parseProject(recs[i].text, this.knownScenarios), savedAt: recs[i].savedAt, newest: i === 0, rejected };
      }
      rejected.push(`autosave ${recs[i].seq}: ${why}`);
    }
    return { newest: false, rejected };
  }

  /** Test and recovery hook: overwrites one record as it is (no checksum update). */
  async putRaw(rec: AutosaveRecord): Promise<void> {
    const db = await this.open();
    const tx = db.transaction(STORE, 'readwrite');
    tx.objectStore(STORE).put(rec);
    await done(tx);
  }

  /** Removes every record. */
  async clear(): Promise<void> {
    const db = await this.open();
    const tx = db.transaction(STORE, 'readwrite');
    tx.objectStore(STORE).clear();
    await done(tx);
  }

  close() {
    void this.db?.then((d) => d.close());
    this.db = null;
  }
}

/** Calls `fn` once, `delayMs` after the last `poke()`; `flush()` runs a pending call now. */
export class Debouncer {
  private timer: ReturnType<typeof setTimeout> | null = null;

  constructor(private readonly fn: () => void, private readonly delayMs = 1000) {}

  get pending(): boolean { return this.timer !== null; }

  poke() {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      this.timer = null;
      this.fn();
    }, this.delayMs);
  }

  flush() {
    if (this.timer === null) return;
    clearTimeout(this.timer);
    this.timer = null;
    this.fn();
  }

  cancel() {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
  }
}
