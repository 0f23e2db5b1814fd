import { describe, expect, it } from 'vitest';
import { newProject, type Project } from './Project';
import { MAX_SHARE_FRAGMENT, projectFragment, projectFromShared, ShareTooLargeError, shareLink, sharedData } from './share';

/** A project of `n` key poses with 42 joint values each, the way the planner writes them (full precision). */
function project(n: number, seed = 1): Project {
  let s = seed;
  const rnd = () => ((s = (s * 16807) % 2147483647) / 2147483647) * 2 - 1;
  return {
    ...newProject('climb'),
    keyPoses: Array.from({ length: n }, (_, i) => ({
      id: `k${i + 1}`,
      q: Array.from({ length: 42 }, rnd),
      contacts: [
        { limb: 'left_foot' as const, active: true, position: [rnd(), rnd(), rnd()] as [number, number, number] },
        { limb: 'right_hand' as const, active: false, detected: true },
      ],
      duration: 0.5 + i / 10,
    })),
    payloads: [{ name: 'suitcase', body: 'right_wrist', mass: 15, offset: [0, -0.1, -0.3] }],
  };
}

describe('share links', () => {
  it('round-trip a project exactly through the fragment', async () => {
    const p = project(22);
    const link = await shareLink(p, 'http://127.0.0.1:4173/index.html?x=1#old');
    const url = new URL(link);
    expect(url.pathname + url.search).toBe('/index.html?x=1');
    expect(url.hash).toMatch(/^#project=[A-Za-z0-9_-]+$/);
    const data = sharedData(url.hash)!;
    expect(await projectFromShared(data, ['climb', 'walk'])).toEqual(p);
    // compressed: far fewer characters than the JSON
    expect(url.hash.length).toBeLessThan(JSON.stringify(p).length * 0.6);
  });

  it('refuse a project above the limit, naming both sizes', async () => {
    const big = project(400);
    const err = await projectFragment(big).catch((e) => e);
    expect(err).toBeInstanceOf(ShareTooLargeError);
    expect(err.size).toBeGreaterThan(MAX_SHARE_FRAGMENT);
    expect(err.message).toMatch(/^the project needs \d+\.\d kB in a link, more than the 32\.0 kB a link may hold$/);
    // just under and just over a given limit
    const f = await projectFragment(project(3));
    await expect(projectFragment(project(3), f.length)).resolves.toBe(f);
    await expect(projectFragment(project(3), f.length - 1)).rejects.toBeInstanceOf(ShareTooLargeError);
  });

  it('find the data only in a #project= fragment', () => {
    expect(sharedData('#project=abc')).toBe('abc');
    expect(sharedData('project=abc')).toBe('abc');
    expect(sharedData('')).toBeNull();
    expect(sharedData('#other=abc')).toBeNull();
  });

  it('report damaged links and invalid projects', async () => {
    await expect(projectFromShared('a+b/')).rejects.toThrow('is damaged (characters that base64url does not use)');
    await expect(projectFromShared('AAAA_not-deflate')).rejects.toThrow(/^is damaged/);
    const data = sharedData(await projectFragment(project(2)))!;
    await expect(projectFromShared(data.slice(0, -8))).rejects.toThrow(/^is damaged/);
    const bad = { ...project(2), settings: { timeBudget: 0.1 } };
    await expect(projectFromShared(sharedData(await projectFragment(bad))!)).rejects.toThrow('settings.timeBudget must be between 0.5 and 600 s, got 0.1');
    await expect(projectFromShared(sharedData(await projectFragment(project(2)))!, ['walk'])).rejects.toThrow(/^scenario must be one of "walk", got "climb"$/);
  });

  it('stop unpacking a link that inflates past 4 MB', async () => {
    const bomb = new Blob([' '.repeat(5 * 1024 * 1024)]).stream().pipeThrough(new CompressionStream('deflate-raw'));
    const bytes = new Uint8Array(await new Response(bomb).arrayBuffer());
    const data = btoa(String.fromCharCode(...bytes)).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
    expect(data.length).toBeLessThan(MAX_SHARE_FRAGMENT);
    await expect(projectFromShared(data)).rejects.toThrow('unpacks to more than 4096.0 kB');
  });
});
