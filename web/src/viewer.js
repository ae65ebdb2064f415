// A 3D viewer of cohandle meshes that a reader can turn: three.js, orbit controls, rendered on
// demand (after each change, not in a loop). Used by the report (report.js) and meant for the
// interactive editor too, so it knows nothing about reports.
//
//   const viewer = createViewer(element, { height: 360 });
//   viewer.addMesh(payload, { color: 0xb8bcc4 });                  // the model
//   viewer.addMesh(handles, { opacity: 0.35, colorBy: 'segment' }); // translucent handles
//   viewer.frame();                                                // camera on what was added
//   viewer.link(otherViewer);                                      // turn both together
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

import { decodeMesh } from './mesh_data.js';

/** A THREE.Color from a hex number (0xd62728), for colorOf callbacks. */
export function color(hex) {
  return new THREE.Color(hex);
}

/** A stable, well spread colour for a name (golden-angle hues). */
export function colorForName(name) {
  let h = 2166136261;
  for (let i = 0; i < name.length; i++) {
    h ^= name.charCodeAt(i);
    h = Math.imul(h, 16777619) >>> 0;
  }
  const hue = ((h % 360) * 137.508) % 360;
  return new THREE.Color().setHSL(hue / 360, 0.65, 0.5);
}

/** The part of a face label that names its handle's segment: "wheel-front-left:radial" -> "wheel-front-left". */
export function segmentOfLabel(label) {
  const colon = label.indexOf(':');
  return colon < 0 ? label : label.slice(0, colon);
}

// The colour of a face label: by `colorOf(label)` (a THREE.Color, or null to leave the face
// out), else by its segment's or its own name.
function labelColors(mesh, colorBy, colorOf) {
  return mesh.labels.map((l) => {
    if (colorOf) return colorOf(l);
    return colorForName(colorBy === 'segment' ? segmentOfLabel(l) : l);
  });
}

function geometryOf(mesh, colorBy, colorOf) {
  const geometry = new THREE.BufferGeometry();
  if ((!colorBy && !colorOf) || !mesh.faceLabels) {
    geometry.setAttribute('position', new THREE.BufferAttribute(mesh.positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
    geometry.computeVertexNormals();
    return geometry;
  }
  // A colour per face: three corners of their own per face.
  const palette = labelColors(mesh, colorBy, colorOf);
  const faces = [];
  for (let f = 0; f < mesh.indices.length / 3; f++) {
    if (palette[mesh.faceLabels[f]]) faces.push(f);
  }
  const positions = new Float32Array(faces.length * 9);
  const colors = new Float32Array(faces.length * 9);
  faces.forEach((f, i) => {
    const c = palette[mesh.faceLabels[f]];
    for (let k = 0; k < 3; k++) {
      const v = mesh.indices[3 * f + k];
      for (let d = 0; d < 3; d++) positions[9 * i + 3 * k + d] = mesh.positions[3 * v + d];
      colors[9 * i + 3 * k] = c.r;
      colors[9 * i + 3 * k + 1] = c.g;
      colors[9 * i + 3 * k + 2] = c.b;
    }
  });
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  geometry.computeVertexNormals();
  return geometry;
}

let shared = null;

// The one WebGL renderer of the page, drawing off screen for every viewer in turn.
function sharedRenderer() {
  if (!shared) shared = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  return shared;
}

/** True when this browser can give a WebGL context. */
export function webglAvailable() {
  try {
    const canvas = document.createElement('canvas');
    return !!(canvas.getContext('webgl2') || canvas.getContext('webgl'));
  } catch (e) {
    return false;
  }
}

/**
 * A viewer in `container` (its width; `options.height` pixels high, default 360). Methods:
 * addMesh(payload, { color, opacity, colorBy: 'segment' | 'label', colorOf: label => THREE.Color | null,
 * overlay, name }) -> THREE.Mesh (colorOf colours faces by their label and leaves out those it gives null;
 * an overlay is drawn over everything else, seen through the model);
 * setVisible(name, visible); frame(box?, toward?) points the camera at the added meshes (or a
 * THREE.Box3), from the side of the point `toward` when given; link(other) turns two viewers together; render(); bounds(); dispose().
 * `canvas` is the viewer's own 2D canvas: every viewer of a page renders through one shared WebGL
 * renderer and copies the picture there, so a page can hold more views than the browser keeps
 * WebGL contexts.
 */
export function createViewer(container, options = {}) {
  const height = options.height || 360;
  const width = Math.max(container.clientWidth || options.width || 480, 160);
  const ratio = Math.min(window.devicePixelRatio || 1, 2);
  // What the reader sees and drags: a 2D canvas, which each render copies the shared WebGL
  // canvas into (a browser keeps only some WebGL contexts alive; a page may have many views).
  const canvas = document.createElement('canvas');
  canvas.width = Math.round(width * ratio);
  canvas.height = Math.round(height * ratio);
  canvas.style.width = `${width}px`;
  canvas.style.height = `${height}px`;
  canvas.style.touchAction = 'none';
  const context2d = canvas.getContext('2d');
  container.appendChild(canvas);
  const background = new THREE.Color(options.background ?? 0xf4f5f7);

  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.set(1, 2, 1.5);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(35, width / height, 0.001, 1000);
  camera.add(new THREE.DirectionalLight(0xffffff, 0.5));
  scene.add(camera);
  const controls = new OrbitControls(camera, canvas);
  controls.enableDamping = false;

  const named = new Map();
  const linked = new Set();
  let syncing = false;

  function render() {
    const renderer = sharedRenderer();
    renderer.setPixelRatio(ratio);
    renderer.setSize(width, height, false);
    renderer.setClearColor(background, 1);
    renderer.render(scene, camera);
    context2d.drawImage(renderer.domElement, 0, 0, canvas.width, canvas.height);
  }

  function follow(source) {
    camera.position.copy(source.camera.position);
    camera.quaternion.copy(source.camera.quaternion);
    controls.target.copy(source.controls.target);
    camera.updateMatrixWorld();
    render();
  }

  const viewer = {
    canvas,
    camera,
    controls,
    scene,
    addMesh(payload, meshOptions = {}) {
      const mesh = decodeMesh(payload);
      const geometry = geometryOf(mesh, meshOptions.colorBy, meshOptions.colorOf);
      const opacity = meshOptions.opacity ?? 1;
      const material = new THREE.MeshStandardMaterial({
        color: geometry.getAttribute('color') ? 0xffffff : meshOptions.color ?? 0xb8bcc4,
        vertexColors: !!geometry.getAttribute('color'),
        roughness: 0.75,
        metalness: 0.0,
        transparent: opacity < 1,
        opacity,
        depthWrite: opacity >= 1 && !meshOptions.overlay,
        depthTest: !meshOptions.overlay,
        side: opacity < 1 ? THREE.DoubleSide : THREE.FrontSide,
        flatShading: !!(meshOptions.colorBy || meshOptions.colorOf),
      });
      const object = new THREE.Mesh(geometry, material);
      object.renderOrder = meshOptions.overlay ? 2 : opacity < 1 ? 1 : 0;
      scene.add(object);
      if (meshOptions.name) {
        if (!named.has(meshOptions.name)) named.set(meshOptions.name, []);
        named.get(meshOptions.name).push(object);
      }
      return object;
    },
    setVisible(name, visible) {
      for (const object of named.get(name) || []) object.visible = visible;
      render();
    },
    bounds() {
      const box = new THREE.Box3();
      scene.traverse((o) => {
        if (o.isMesh) box.expandByObject(o);
      });
      return box;
    },
    frame(box, toward) {
      const b = box || viewer.bounds();
      if (b.isEmpty()) return;
      const center = b.getCenter(new THREE.Vector3());
      const radius = Math.max(b.getSize(new THREE.Vector3()).length() / 2, 1e-6);
      const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
      // A three-quarter view from a little above (models are y-up), from the side of `toward` (a
      // point to show, such as the edited handle) when given.
      const side = toward ? toward.clone().sub(center) : new THREE.Vector3(-1, 0, 1);
      const direction = new THREE.Vector3(side.x < 0 ? -1.0 : 1.0, 0.4, side.z < 0 ? -0.85 : 0.85).normalize();
      camera.position.copy(center).addScaledVector(direction, distance * 1.05);
      camera.near = distance / 100;
      camera.far = distance * 100;
      camera.updateProjectionMatrix();
      controls.target.copy(center);
      controls.update();
      render();
    },
    link(other) {
      linked.add(other);
      other.linkBack(viewer);
    },
    linkBack(other) {
      linked.add(other);
    },
    render,
    dispose() {
      controls.dispose();
      scene.traverse((o) => {
        if (o.isMesh) {
          o.geometry.dispose();
          o.material.dispose();
        }
      });
      canvas.remove();
    },
  };
  controls.addEventListener('change', () => {
    render();
    if (syncing) return;
    syncing = true;
    for (const other of linked) other.followFrom(viewer);
    syncing = false;
  });
  viewer.followFrom = (source) => follow(source);
  render();
  return viewer;
}
