/**
 * The 3D view: renderer, orbit camera, lights, shadows, ground grid, and the character.
 *
 * Frames: three.js is y-up; the planner's world is z-up (SI metres). `world` is a group that maps
 * planner coordinates into the three.js scene, (x, y, z)_planner -> (x, z, -y)_three, so planner
 * geometry is added to `world` as it is. glTF assets are y-up and go straight into `scene`.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { makePlannerWorldGroup, plannerToThree } from './frames';

/** Opacity of a see-through scene: the character inside stays readable, the walls still show. */
const SEE_THROUGH_OPACITY = 0.28;

/** A translucent scene neither writes depth (what is behind shows) nor casts shadows. */
function applySeeThrough(mesh: THREE.Mesh, v: boolean) {
  const m = mesh.material as THREE.MeshStandardMaterial;
  mesh.castShadow = !v;
  m.transparent = v;
  m.opacity = v ? SEE_THROUGH_OPACITY : 1;
  m.depthWrite = !v;
  m.needsUpdate = true;
}

export class Viewport {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly world = makePlannerWorldGroup();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  character: THREE.Object3D | null = null;
  /** The scenario's scene (in `world`, planner coordinates), if one is set. */
  sceneMesh: THREE.Mesh | null = null;
  /** The scene is drawn translucent (`setSceneSeeThrough`); kept across `setScene`. */
  sceneSeeThrough = false;
  private ground!: THREE.Mesh;
  private grid!: THREE.GridHelper;
  private sun!: THREE.DirectionalLight;
  private readonly resizeObserver: ResizeObserver;
  private frameRequested = false;
  private disposed = false;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.shadowMap.enabled = true;
    // PCF filtering (three.js r18x has dropped PCFSoftShadowMap and falls back to this with a
    // console warning).
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.renderer.domElement.setAttribute('aria-label', '3D view of the character and scene');
    this.renderer.domElement.setAttribute('role', 'img');
    container.appendChild(this.renderer.domElement);

    this.scene.background = new THREE.Color(0xdfe6ee);
    this.scene.fog = new THREE.Fog(0xdfe6ee, 18, 40);
    this.scene.add(this.world);

    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
    this.camera.position.set(2.8, 1.9, 3.6);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0.9, 0);
    this.controls.enableDamping = true;
    this.controls.addEventListener('change', () => this.requestRender());

    this.addLightsAndGround();
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  private addLightsAndGround() {
    this.scene.add(new THREE.HemisphereLight(0xf4f7ff, 0x8a8378, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    this.sun = sun;
    sun.position.set(4, 8, 5);
    sun.castShadow = true;
    sun.shadow.mapSize.set(2048, 2048);
    const s = sun.shadow.camera;
    s.left = -6; s.right = 6; s.top = 6; s.bottom = -6; s.near = 0.5; s.far = 30;
    sun.shadow.bias = -0.0005;
    this.scene.add(sun);

    const ground = new THREE.Mesh(
      new THREE.PlaneGeometry(60, 60),
      new THREE.MeshStandardMaterial({ color: 0xcfd4da, roughness: 0.95 }),
    );
    ground.rotation.x = -Math.PI / 2;
    ground.receiveShadow = true;
    ground.name = 'ground';
    this.ground = ground;
    this.scene.add(ground);
    const grid = new THREE.GridHelper(20, 20, 0x6d7885, 0xa4adb8);
    grid.position.y = 0.001;
    grid.name = 'grid';
    this.grid = grid;
    this.scene.add(grid);
    this.scene.add(sun.target);
  }

  /**
   * Shows a scenario's scene: triangles in planner coordinates (z-up, m) drawn in `world` with a
   * neutral material and shadows, and the ground (with its grid) at the scene's floor height
   * (`groundZ`, planner z; 0 when the scene has none). Replaces the previous scene.
   */
  setScene(positions: Float64Array, indices: Uint32Array, groundZ: number | null) {
    if (this.sceneMesh) {
      this.world.remove(this.sceneMesh);
      this.sceneMesh.geometry.dispose();
      (this.sceneMesh.material as THREE.Material).dispose();
      this.sceneMesh = null;
    }
    const z = groundZ ?? 0;
    this.ground.position.y = z;
    this.grid.position.y = z + 0.001;
    let box = new THREE.Box3(new THREE.Vector3(-2, -2, z), new THREE.Vector3(2, 2, z + 2));
    if (indices.length >= 3) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(positions), 3));
      g.setIndex(new THREE.BufferAttribute(new Uint32Array(indices), 1));
      const flat = g.toNonIndexed(); // one normal per face: the scenes are boxes and quads
      g.dispose();
      flat.computeVertexNormals();
      flat.computeBoundingBox();
      const mesh = new THREE.Mesh(flat, new THREE.MeshStandardMaterial({
        color: 0xb8b2a7, roughness: 0.85, metalness: 0, side: THREE.DoubleSide,
        polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      }));
      mesh.receiveShadow = true;
      mesh.name = 'scene';
      applySeeThrough(mesh, this.sceneSeeThrough);
      this.world.add(mesh);
      this.sceneMesh = mesh;
      box = box.union(flat.boundingBox!);
    }
    // Fit the sun's shadow camera to the scene (planner box → three.js: (x, z, −y)).
    const c = box.getCenter(new THREE.Vector3()), r = Math.max(3, 0.5 * box.getSize(new THREE.Vector3()).length());
    const target = new THREE.Vector3(c.x, c.z, -c.y);
    this.sun.target.position.copy(target);
    this.sun.position.copy(target).add(new THREE.Vector3(4, 8, 5).normalize().multiplyScalar(r * 2.5));
    const s = this.sun.shadow.camera;
    s.left = -r; s.right = r; s.top = r; s.bottom = -r; s.near = 0.1; s.far = r * 5;
    s.updateProjectionMatrix();
    this.requestRender();
  }

  /** Number of scene triangles drawn (0 without a scene mesh). */
  get sceneTriangles(): number {
    return this.sceneMesh ? this.sceneMesh.geometry.getAttribute('position').count / 3 : 0;
  }

  setSceneVisible(v: boolean) {
    if (this.sceneMesh) this.sceneMesh.visible = v;
    this.requestRender();
  }

  /** Draws the scene translucent (`v`), so that what is inside it shows, or opaque. */
  setSceneSeeThrough(v: boolean) {
    this.sceneSeeThrough = v;
    if (this.sceneMesh) applySeeThrough(this.sceneMesh, v);
    this.requestRender();
  }

  /** Loads a glTF/GLB character, scales it to `height` metres and stands it on the ground. */
  async loadCharacter(url: string, height = 1.75): Promise<THREE.Object3D> {
    const gltf = await new GLTFLoader().loadAsync(url);
    const root = gltf.scene;
    root.traverse((o) => {
      if ((o as THREE.Mesh).isMesh) {
        o.castShadow = true;
        o.receiveShadow = true;
      }
    });
    root.updateMatrixWorld(true);
    const box = new THREE.Box3().setFromObject(root);
    const size = box.getSize(new THREE.Vector3());
    const scale = size.y > 0 ? height / size.y : 1;
    root.scale.setScalar(scale);
    const center = box.getCenter(new THREE.Vector3());
    root.position.set(-center.x * scale, -box.min.y * scale, -center.z * scale);
    root.name = 'character';
    if (this.character) this.scene.remove(this.character);
    this.character = root;
    this.scene.add(root);
    this.requestRender();
    return root;
  }

  /** The character's (or `object`'s) bounding box on screen, in CSS pixels of the page. */
  characterScreenBox(object: THREE.Object3D | null = this.character): { x: number; y: number; width: number; height: number } | null {
    if (!object) return null;
    object.updateWorldMatrix(true, true);
    const box = new THREE.Box3().setFromObject(object);
    if (box.isEmpty()) return null;
    const rect = this.renderer.domElement.getBoundingClientRect();
    let minX = Infinity, minY = Infinity, maxX = -Infinity, maxY = -Infinity;
    for (let i = 0; i < 8; i++) {
      const p = new THREE.Vector3(
        i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z,
      ).project(this.camera);
      const x = ((p.x + 1) / 2) * rect.width, y = ((1 - p.y) / 2) * rect.height;
      minX = Math.min(minX, x); maxX = Math.max(maxX, x); minY = Math.min(minY, y); maxY = Math.max(maxY, y);
    }
    return { x: rect.left + minX, y: rect.top + minY, width: maxX - minX, height: maxY - minY };
  }

  /**
   * Aims the orbit camera at a sphere given in planner coordinates (centre and radius in m) so it
   * fills the view, keeping the direction the camera looks from.
   */
  frameSphere(x: number, y: number, z: number, radius: number) {
    const target = new THREE.Vector3(x, z, -y); // see frames.ts
    const dir = this.camera.position.clone().sub(this.controls.target).normalize();
    const halfFov = THREE.MathUtils.degToRad(this.camera.fov) / 2;
    const fit = Math.min(halfFov, Math.atan(Math.tan(halfFov) * this.camera.aspect));
    this.controls.target.copy(target);
    this.camera.position.copy(target).addScaledVector(dir, radius / Math.sin(fit));
    this.controls.update();
    this.requestRender();
  }

  /**
   * Moves the orbit target and the camera together so that the target is at (x, y, z) (planner
   * coordinates, m): the view looks at that point from the same direction and distance.
   */
  centreOn(x: number, y: number, z: number) {
    this.shift(plannerToThree(x, y, z).sub(this.controls.target));
  }

  /** Whether a screen box (`characterScreenBox`) lies wholly inside the view. */
  showsWhole(box: { x: number; y: number; width: number; height: number }): boolean {
    const r = this.renderer.domElement.getBoundingClientRect();
    return box.x >= r.left && box.y >= r.top && box.x + box.width <= r.right && box.y + box.height <= r.bottom;
  }

  /** Moves the orbit target and the camera together by (dx, dy, dz) (planner coordinates, m). */
  translateView(dx: number, dy: number, dz: number) {
    this.shift(plannerToThree(dx, dy, dz));
  }

  /** Moves the orbit target and the camera together by `d` (three.js frame, m). */
  private shift(d: THREE.Vector3) {
    this.controls.target.add(d);
    this.camera.position.add(d);
    this.controls.update();
    this.requestRender();
  }

  /**
   * Turns the camera about the orbit target so that it looks from direction (x, y, z) (planner
   * coordinates, any length), at the same distance. `frameSphere` keeps the direction.
   */
  setViewDirection(x: number, y: number, z: number) {
    const d = plannerToThree(x, y, z).normalize();
    const r = this.camera.position.distanceTo(this.controls.target);
    this.camera.position.copy(this.controls.target).addScaledVector(d, r);
    this.controls.update();
    this.requestRender();
  }

  /** The unit direction (planner coordinates) from the orbit target to the camera. */
  get viewDirection(): [number, number, number] {
    const d = this.camera.position.clone().sub(this.controls.target).normalize();
    return [d.x, -d.z, d.y]; // three.js (x, y, z) = planner (x, z, −y)
  }

  /** Puts the camera at a point in planner coordinates (m), looking at the orbit target. */
  lookFrom(x: number, y: number, z: number) {
    this.camera.position.copy(plannerToThree(x, y, z));
    this.controls.update();
    this.requestRender();
  }

  requestRender() {
    if (this.frameRequested || this.disposed) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      if (this.disposed) return;
      if (this.controls.update()) this.requestRender();
      this.renderer.render(this.scene, this.camera);
    });
  }

  private resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  /** Frees the GPU resources and the WebGL context and removes the canvas. */
  dispose() {
    this.disposed = true;
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.scene.traverse((o) => {
      const m = o as THREE.Mesh;
      m.geometry?.dispose();
      const mat = m.material;
      if (Array.isArray(mat)) mat.forEach((x) => x.dispose());
      else mat?.dispose();
    });
    this.renderer.dispose();
    this.renderer.forceContextLoss();
    this.renderer.domElement.remove();
  }
}
