/**
 * A glTF character's own skinned mesh, posed by a planned motion: the mesh the user imported,
 * drawn where the planner's capsules would be. The planner built its character from the file's
 * skin and reports, per skin joint, the body that drives it and a fixed offset
 * (`CharacterInfo.skin`): the bone's placement in planner coordinates is `world(body) · offset`.
 *
 * The meshes keep their vertices and the file's inverse bind matrices, and are bound to bones
 * that are not in the scene graph: `showFrame` writes each bone's world matrix (the viewport's
 * planner-to-three.js transform times the bone's planner placement) and three.js skins from those
 * when it draws. `object` goes into the viewport's scene itself, not its `world` group.
 */
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import type { CharacterInfo, Motion } from '../planner/motion';
import type { SkinnedGlbMesh, SkinnedGlbSource } from '../export/skinnedGlb';
import { skinBoneMatrix } from './skinPlacement';

export class SkinnedCharacter {
  readonly object = new THREE.Group();
  private readonly bones: THREE.Bone[];
  private readonly offsets: THREE.Matrix4[];
  /** Per skin joint (skin order) the index of its parent joint in the file, −1 for none. */
  private readonly parents: number[];
  /** The file's own colours of each tinted material, to restore (empty when not tinted). */
  private readonly untinted = new Map<THREE.Material, { color?: THREE.Color; emissive?: THREE.Color }>();

  private constructor(readonly character: CharacterInfo, meshes: THREE.SkinnedMesh[]) {
    const skin = character.skin ?? [];
    this.object.name = `skin-${character.name}`;
    // The file's hierarchy among the skin's joints (the export keeps it): a joint's nearest
    // ancestor that is a joint.
    const fileBones = meshes[0].skeleton.bones;
    this.parents = fileBones.map((b) => {
      let a = b.parent;
      while (a && !fileBones.includes(a as THREE.Bone)) a = a.parent;
      return a ? fileBones.indexOf(a as THREE.Bone) : -1;
    });
    this.offsets = skin.map((j) => new THREE.Matrix4().fromArray(j.offset));
    this.bones = skin.map((j) => {
      const b = new THREE.Bone();
      b.name = j.name;
      b.matrixAutoUpdate = false;
      b.matrixWorldAutoUpdate = false;
      return b;
    });
    for (const mesh of meshes) {
      const skeleton = new THREE.Skeleton(this.bones, mesh.skeleton.boneInverses.map((m) => m.clone()));
      mesh.removeFromParent();
      mesh.position.set(0, 0, 0);
      mesh.quaternion.identity();
      mesh.scale.set(1, 1, 1);
      mesh.bindMode = THREE.DetachedBindMode;
      mesh.bind(skeleton, new THREE.Matrix4());
      mesh.frustumCulled = false; // its bounds are the bind pose's
      mesh.castShadow = true;
      this.object.add(mesh);
    }
  }

  /**
   * Reads a GLB (or self-contained glTF) and keeps the skinned meshes whose skin is the one the
   * planner built `character` from (same joints, same order). Rejects when there is none.
   */
  static async fromFile(bytes: Uint8Array, file: string, character: CharacterInfo): Promise<SkinnedCharacter> {
    const skin = character.skin;
    if (!skin?.length) throw new Error(`${file}: the character has no skin to follow`);
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
    const gltf = await new GLTFLoader().parseAsync(buffer, '');
    // three.js names a bone after its node, sanitised, with "_1"… when another object took the
    // name first (RobotExpressive's hand meshes are named as its hand bones).
    const same = (bone: string, joint: string) => {
      const j = THREE.PropertyBinding.sanitizeNodeName(joint);
      return bone === j || bone.replace(/_\d+$/, '') === j;
    };
    const meshes: THREE.SkinnedMesh[] = [];
    gltf.scene.traverse((o) => {
      const m = o as THREE.SkinnedMesh;
      if (m.isSkinnedMesh && m.skeleton.bones.length === skin.length
        && m.skeleton.bones.every((b, i) => same(b.name, skin[i].name))) meshes.push(m);
    });
    if (meshes.length === 0) throw new Error(`${file}: no skinned mesh uses the skin of ${skin.length} joints the character was built from`);
    // Parts that hang rigidly from a bone (RobotExpressive's body) are not skinned: posing only
    // the skinned meshes would draw a body without them.
    const rigid: string[] = [];
    gltf.scene.traverse((o) => {
      const m = o as THREE.Mesh;
      if (!m.isMesh || (m as THREE.SkinnedMesh).isSkinnedMesh) return;
      let a = m.parent;
      while (a && !(a as THREE.Bone).isBone) a = a.parent;
      if (a) rigid.push(m.name || '(unnamed)');
    });
    if (rigid.length > 0) {
      throw new Error(`${file}: ${rigid.length} of its meshes (${rigid.slice(0, 3).join(', ')}${rigid.length > 3 ? ', …' : ''}) hang rigidly from bones instead of being skinned, which Poise does not pose`);
    }
    return new SkinnedCharacter(character, meshes);
  }

  /** The character's name for people and file names: without the `user:` of the project's files. */
  get label(): string { return this.character.name.replace(/^user:/, ''); }

  /** Whether this skin belongs to `c` (the character of a motion being shown). */
  fits(c: CharacterInfo): boolean {
    return c.name === this.character.name && c.nv === this.character.nv && c.skin?.length === this.bones.length;
  }

  /** Poses the bones for frame `f` of `m`; `world` maps planner coordinates into the scene. */
  showFrame(m: Motion, f: number, world: THREE.Matrix4) {
    const nv = this.character.nv;
    this.character.skin?.forEach((j, i) => {
      skinBoneMatrix(m, nv, f, j.joint, this.offsets[i], world, this.bones[i].matrixWorld);
    });
  }

  /** The box (scene coordinates) of the posed, skinned vertices. */
  box(): THREE.Box3 {
    const box = new THREE.Box3();
    this.object.traverse((o) => {
      const m = o as THREE.SkinnedMesh;
      if (!m.isSkinnedMesh) return;
      m.skeleton.update();
      m.computeBoundingBox(); // skins every vertex with the current bones
      if (m.boundingBox) box.union(m.boundingBox);
    });
    return box;
  }

  /**
   * Colours the whole mesh (red for a penetration, as the capsules are), or restores the file's
   * own colours (null). Lit materials glow with the colour over their own; unlit ones take it.
   */
  setTint(color: THREE.ColorRepresentation | null) {
    if (color === null) {
      for (const [mat, c] of this.untinted) {
        const m = mat as THREE.MeshStandardMaterial;
        if (c.color) m.color.copy(c.color);
        if (c.emissive) m.emissive.copy(c.emissive);
      }
      this.untinted.clear();
      return;
    }
    const tint = new THREE.Color(color);
    this.object.traverse((o) => {
      const mesh = o as THREE.Mesh;
      if (!mesh.isMesh) return;
      for (const mat of Array.isArray(mesh.material) ? mesh.material : [mesh.material]) {
        const m = mat as THREE.MeshStandardMaterial;
        if (!this.untinted.has(mat)) {
          this.untinted.set(mat, { color: m.color?.clone(), emissive: m.emissive?.clone() });
        }
        if (m.emissive) m.emissive.copy(tint).multiplyScalar(0.6);
        else m.color?.copy(tint);
      }
    });
  }

  get isTinted(): boolean { return this.untinted.size > 0; }

  /**
   * What the GLB export writes (`export/skinnedGlb.ts`): the skin's joints and the file's
   * hierarchy among them, and per skinned mesh its geometry (shared, not to be changed), copies
   * of its materials in the file's own colours (untinted) and the file's inverse bind matrices.
   */
  exportSource(): SkinnedGlbSource {
    const meshes: SkinnedGlbMesh[] = [];
    const untinted = (mat: THREE.Material) => {
      const copy = mat.clone() as THREE.MeshStandardMaterial;
      const c = this.untinted.get(mat);
      if (c?.color) copy.color.copy(c.color);
      if (c?.emissive) copy.emissive.copy(c.emissive);
      return copy;
    };
    this.object.traverse((o) => {
      const m = o as THREE.SkinnedMesh;
      if (!m.isSkinnedMesh) return;
      meshes.push({
        name: m.name,
        geometry: m.geometry,
        material: Array.isArray(m.material) ? m.material.map(untinted) : untinted(m.material),
        boneInverses: m.skeleton.boneInverses,
      });
    });
    return { name: this.label, nv: this.character.nv, skin: this.character.skin ?? [], parents: this.parents, meshes };
  }

  /** Frees the meshes' GPU buffers and materials. */
  dispose() {
    this.object.traverse((o) => {
      const m = o as THREE.Mesh;
      if (!m.isMesh) return;
      m.geometry.dispose();
      for (const mat of Array.isArray(m.material) ? m.material : [m.material]) mat.dispose();
    });
  }
}
