// The three.js renderer, camera, lights and orbit controls. Renders on demand (after a change),
// which is all a static scene needs and lets a headless browser's screenshot see a finished frame.
import * as THREE from 'three';
import {OrbitControls} from 'three/examples/jsm/controls/OrbitControls.js';

export function createViewport(container) {
  // preserveDrawingBuffer: screenshots (the browser's or a test's) read the last frame.
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xffffff, 1);
  container.appendChild(renderer.domElement);
  renderer.domElement.setAttribute('role', 'img');
  renderer.domElement.setAttribute('aria-label', '3-D view of the mesh and the grasp');

  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
  const key = new THREE.DirectionalLight(0xffffff, 1.4);
  camera.add(key);  // a head light: the side you look at is always lit
  key.position.set(0.5, 1, 0.2);
  scene.add(camera);

  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0, 0);
  controls.enableDamping = false;

  const view = {renderer, scene, camera, controls, pending: false};
  view.render = () => renderer.render(scene, camera);
  view.requestRender = () => {
    if (view.pending) return;
    view.pending = true;
    requestAnimationFrame(() => {
      view.pending = false;
      view.render();
    });
  };
  const resize = () => {
    const w = Math.max(1, container.clientWidth);
    const h = Math.max(1, container.clientHeight);
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = w + 'px';
    renderer.domElement.style.height = h + 'px';
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    view.render();
  };
  window.addEventListener('resize', resize);
  controls.addEventListener('change', view.requestRender);
  view.resize = resize;
  return view;
}

// Looks at the unit ball from the direction that shows the grasp best: of a fixed set of
// directions, the one where the contacts face the camera at about 60 degrees (head-on, the cones
// would hide the contacts; edge-on, the contacts would be hidden), slightly from above.
export function aimCamera(view, contacts, normals) {
  let best = new THREE.Vector3(0.4, 0.3, 1).normalize();
  let bestScore = -Infinity;
  const d = new THREE.Vector3();
  const N = 200;
  for (let i = 0; i < N; ++i) {
    // a Fibonacci sphere, deterministic
    const y = 1 - (2 * (i + 0.5)) / N;
    const r = Math.sqrt(1 - y * y);
    const phi = i * Math.PI * (3 - Math.sqrt(5));
    d.set(Math.cos(phi) * r, y, Math.sin(phi) * r);
    let score = 0;
    for (let c = 0; c < normals.length; ++c) {
      const n = normals[c];
      const facing = -(n[0] * d.x + n[1] * d.y + n[2] * d.z);  // outward normal . view
      score += facing > 0.15 ? 1 - Math.abs(facing - 0.5) : facing - 1;
    }
    score += 0.4 * d.y;  // prefer a view from above
    if (score > bestScore) {
      bestScore = score;
      best = d.clone();
    }
  }
  view.camera.position.copy(best.multiplyScalar(4.2));
  view.camera.up.set(0, 1, 0);
  view.camera.lookAt(0, 0, 0);
  view.controls.update();
}
