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
import { makePlannerWorldGroup } from './frames';

export class Viewport {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly world = makePlannerWorldGroup();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  character: THREE.Object3D | null = null;
  private readonly resizeObserver: ResizeObserver;
  private frameRequested = false;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFSoftShadowMap;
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
    this.scene.add(ground);
    const grid = new THREE.GridHelper(20, 20, 0x6d7885, 0xa4adb8);
    grid.position.y = 0.001;
    grid.name = 'grid';
    this.scene.add(grid);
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

  /** The character's bounding box on screen, in CSS pixels relative to the canvas. */
  characterScreenBox(): { x: number; y: number; width: number; height: number } | null {
    if (!this.character) return null;
    const box = new THREE.Box3().setFromObject(this.character);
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

  requestRender() {
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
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

  dispose() {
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
  }
}
