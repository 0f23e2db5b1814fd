import { afterEach, describe, expect, it, vi } from 'vitest';
import { plannerUnsupported } from './support';

describe('plannerUnsupported', () => {
  afterEach(() => vi.restoreAllMocks());

  it('is null where WebAssembly SIMD validates (Node 20 has it)', async () => {
    expect(await plannerUnsupported()).toBeNull();
  });

  it('names SIMD and the browsers that have it where a SIMD module does not validate', async () => {
    const validate = vi.spyOn(WebAssembly, 'validate').mockReturnValue(false);
    const why = await plannerUnsupported();
    expect(validate).toHaveBeenCalled();
    expect(why).toMatch(/WebAssembly SIMD/);
    expect(why).toMatch(/Safari 16\.4\+/);
  });
});
