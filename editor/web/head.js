// The 3D preview: the take's glb (the demo head, or the user's --rig) with its morph targets
// driven from the keys (NAME.keys.json's form) at the playhead's time.
import * as THREE from './vendor/three.module.js';
import { GLTFLoader } from './vendor/jsm/loaders/GLTFLoader.js';

/** Weight of one target's keys at `frame`: linear keys, or Hermite with the keys' slopes
 *  (weight per frame) where both ends are smooth keys ([frame, value, inSlope, outSlope]). */
export function keyValue(keys, frame) {
  if (!keys.length) return 0;
  if (frame <= keys[0][0]) return keys[0][1];
  const last = keys[keys.length - 1];
  if (frame >= last[0]) return last[1];
  let lo = 0, hi = keys.length - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (keys[mid][0] <= frame) lo = mid; else hi = mid; }
  const a = keys[lo], b = keys[hi];
  const span = b[0] - a[0], t = (frame - a[0]) / span;
  if (a.length < 4 || b.length < 4) return a[1] + (b[1] - a[1]) * t;
  const t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * a[1] + (t3 - 2 * t2 + t) * span * a[3] +
         (-2 * t3 + 3 * t2) * b[1] + (t3 - t2) * span * b[2];
}

export class HeadView {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true, alpha: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(28, 1, 0.01, 100);
    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x2a2320, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 2.2);
    key.position.set(0.6, 0.8, 1.2);
    this.scene.add(key);
    const rim = new THREE.DirectionalLight(0x9fc4ff, 1.0);
    rim.position.set(-1, 0.4, -0.8);
    this.scene.add(rim);
    this.meshes = [];
    this.keys = null;
    this.time = 0;
    this.resize();
    new ResizeObserver(() => { this.resize(); this.render(); }).observe(canvas);
  }

  resize() {
    const w = this.canvas.clientWidth || 300, h = this.canvas.clientHeight || 260;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  /** Loads a glb (ArrayBuffer); resolves when it is in the scene. */
  load(buffer) {
    return new Promise((resolve, reject) => {
      new GLTFLoader().parse(buffer, '', (gltf) => {
        if (this.root) this.scene.remove(this.root);
        this.root = gltf.scene;
        this.scene.add(this.root);
        this.meshes = [];
        this.root.traverse((o) => { if (o.isMesh && o.morphTargetDictionary) this.meshes.push(o); });
        // Frame the head: the camera in front of it (+Z is out of the face), a little above.
        const box = new THREE.Box3().setFromObject(this.root);
        const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
        const dist = 1.25 * Math.max(size.y, size.x) / Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2)) / 2;
        this.camera.position.set(centre.x + dist * 0.28, centre.y + size.y * 0.08, centre.z + dist);
        this.camera.lookAt(centre.x, centre.y - size.y * 0.05, centre.z);
        this.camera.near = dist / 50; this.camera.far = dist * 10;
        this.camera.updateProjectionMatrix();
        this.render();
        resolve(this.meshes.length);
      }, reject);
    });
  }

  /** keys: the parsed keys JSON ({fps, targets: {name: [[frame, value, ...]]}, expressions: {...}}). */
  setKeys(keys) { this.keys = keys; this.setTime(this.time); }

  setTime(sec) {
    this.time = sec;
    if (this.keys) {
      const frame = sec * this.keys.fps;
      for (const mesh of this.meshes) {
        const dict = mesh.morphTargetDictionary, inf = mesh.morphTargetInfluences;
        // The visemes ("targets") and the expression layer: emotions, blinks, the question cue.
        for (const group of [this.keys.targets, this.keys.expressions || {}]) {
          for (const [name, keys] of Object.entries(group)) {
            const i = dict[name];
            if (i !== undefined) inf[i] = keyValue(keys, frame);
          }
        }
      }
    }
    this.render();
  }

  render() { this.renderer.render(this.scene, this.camera); }
}
