// The page of `cohandle serve` (docs/editor.md): the collection browser, the model with its
// handles drawn translucent, a manipulator on the picked handle that offers only the DOFs it may
// move (YK14 Fig. 9), the ±3σ range bar of the selected DOF, the gauges of the soft constraints
// the configuration violates, constraints off / on / ranges, undo and redo, the co-deformation
// of the whole collection, and export. Every change goes to the server's JSON API
// (framework/src/editor/editor_api.cpp); the page holds no model of its own.
import './editor.css';

import * as THREE from 'three';
import { TransformControls } from 'three/addons/controls/TransformControls.js';

import { base64Bytes, decodeMesh } from './mesh_data.js';
import { ROLE_COLORS, el, fmt } from './page.js';
import { createViewer, webglAvailable } from './viewer.js';

const AXES = ['x', 'y', 'z'];
const MODE_DOFS = { translate: ['tx', 'ty', 'tz'], rotate: ['rx', 'ry', 'rz'], scale: ['sx', 'sy', 'sz'] };
const HANDLE_COLOR = 0x8c96a8;

// Everything the page knows, also for the browser test (web/test/editor_test.mjs).
const state = {
  session: null,
  info: null,
  model: null,        // /api/open's "model": mesh, handles with DOFs and instances
  update: null,       // the last answer: positions, roles, targets, violations, undo/redo
  selected: -1,       // handle index
  selectedDof: null,  // the DOF of the range bar
  mode: 'translate',
  constraints: 'on',
  requests: 0,
  errors: [],
  lastServerMs: null,
  lastRoundTripMs: null,
  busy: false,
  ready: false,
};
window.cohandleEditor = state;

let viewer = null;
let modelMesh = null;
let handleObjects = [];  // { handle, key, mesh, base: Float32Array }
let gizmo = null;
let pivot = null;
let drag = null;  // while a manipulator drag lasts: the handle's values and the pivot at its start
let coViewers = [];

// ---- the API ---------------------------------------------------------------------------------------

class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

async function api(path, body) {
  state.requests++;
  const start = performance.now();
  const response = await fetch(path, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify(body === undefined ? {} : { session: state.session, ...body }),
  });
  const type = response.headers.get('Content-Type') || '';
  if (!type.startsWith('application/json')) {
    if (!response.ok) throw new ApiError(response.status, `HTTP ${response.status}`);
    return { blob: await response.blob(), ms: performance.now() - start };
  }
  const json = await response.json();
  if (!response.ok) throw new ApiError(response.status, json.error ? json.error.message : `HTTP ${response.status}`);
  state.lastRoundTripMs = performance.now() - start;
  return json;
}

function say(text, kind = 'info') {
  const box = document.getElementById('message');
  box.textContent = text;
  box.className = kind;
}

// One edit request in flight at a time; while it runs, only the newest waiting value is kept
// (a drag produces values faster than they are answered). A new undo step started by a value
// that is overtaken is kept by the value that overtakes it.
let inflight = false;
let pending = null;
function sendEdit(handle, values, newStep) {
  if (pending && pending.handle === handle) {
    pending = { handle, values: { ...pending.values, ...values }, new_step: pending.new_step || newStep };
  } else {
    pending = { handle, values, new_step: newStep };
  }
  if (!inflight) pump();
}

async function pump() {
  inflight = true;
  state.busy = true;
  while (pending) {
    const body = pending;
    pending = null;
    try {
      applyUpdate(await api('/api/edit', body));
      say(`${handleName(body.handle)}: ${Object.entries(body.values).map(([d, v]) => `${d} = ${fmt(v)}`).join(', ')}`);
    } catch (e) {
      say(e.message, 'error');
      refreshPanel();
      placePivot();
    }
  }
  inflight = false;
  state.busy = false;
}

async function command(path, body = {}) {
  state.busy = true;
  try {
    const answer = await api(path, body);
    applyUpdate(answer);
    return answer;
  } catch (e) {
    say(e.message, 'error');
    return null;
  } finally {
    state.busy = false;
  }
}

// ---- model and handles --------------------------------------------------------------------------

function handleOf(index) {
  return state.model ? state.model.handles.find((h) => h.index === index) : undefined;
}

function handleName(index) {
  const h = handleOf(index);
  return h ? h.name : `handle ${index}`;
}

// The handle's DOF values now: what the server set it to when it moved it, else its own.
function currentValues(handle) {
  const values = {};
  for (const d of handle.dofs) values[d.dof] = d.value;
  const planned = state.update && state.update.handles.find((h) => h.handle === handle.index);
  if (planned) Object.assign(values, planned.values);
  return values;
}

function roleOf(index) {
  const planned = state.update && state.update.handles.find((h) => h.handle === index);
  return planned ? planned.role : null;
}

// Locked: a fixed DOF with constraints on (YK14 §4.3); off and ranges leave every DOF free.
function locked(dof) {
  return state.constraints === 'on' && dof.state === 'fixed';
}

function meshObject(payload) {
  const mesh = decodeMesh(payload);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(mesh.positions, 3));
  geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
  geometry.computeVertexNormals();
  return geometry;
}

function buildScene() {
  const container = document.getElementById('view');
  container.textContent = '';
  if (viewer) viewer.dispose();
  viewer = createViewer(container, { height: Math.max(420, window.innerHeight - 190) });
  viewer.canvas.id = 'editor-canvas';
  modelMesh = viewer.addMesh(state.model.mesh, { color: 0xc9ccd2, name: 'model' });
  handleObjects = [];
  for (const handle of state.model.handles) {
    for (const instance of handle.instances) {
      const geometry = meshObject(instance.mesh);
      const material = new THREE.MeshStandardMaterial({
        color: HANDLE_COLOR, transparent: true, opacity: 0.28, depthWrite: false, side: THREE.DoubleSide,
        roughness: 0.6,
      });
      const mesh = new THREE.Mesh(geometry, material);
      mesh.renderOrder = 1;
      mesh.matrixAutoUpdate = false;
      mesh.userData.handle = handle.index;
      viewer.scene.add(mesh);
      handleObjects.push({ handle: handle.index, key: `${instance.segment_index}:${instance.surface}`, mesh });
    }
  }
  pivot = new THREE.Object3D();
  pivot.rotation.order = 'ZYX';  // R = Rz · Ry · Rx, as the deformation applies θ (deform/handle_transform.h)
  viewer.scene.add(pivot);
  gizmo = new TransformControls(viewer.camera, viewer.canvas);
  gizmo.setSize(0.8);
  gizmo.addEventListener('dragging-changed', (e) => {
    viewer.controls.enabled = !e.value;
  });
  gizmo.addEventListener('change', () => viewer.render());
  gizmo.addEventListener('mouseDown', startDrag);
  gizmo.addEventListener('objectChange', dragged);
  gizmo.addEventListener('mouseUp', () => {
    drag = null;
  });
  viewer.scene.add(gizmo.getHelper());
  gizmo.enabled = false;
  gizmo.getHelper().visible = false;
  // Framed on the model alone: the manipulator's helper holds a large invisible picking plane.
  viewer.frame(new THREE.Box3().setFromObject(modelMesh));
  pickOnClick();
}

// A click (not a drag) on a handle picks it; on nothing, drops the selection.
function pickOnClick() {
  let down = null;
  viewer.canvas.addEventListener('pointerdown', (e) => {
    down = { x: e.clientX, y: e.clientY };
  });
  viewer.canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4 || drag || gizmo.dragging) return;
    const rect = viewer.canvas.getBoundingClientRect();
    const pointer = new THREE.Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1,
                                      -((e.clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(pointer, viewer.camera);
    const hits = ray.intersectObjects(handleObjects.map((o) => o.mesh), false);
    if (hits.length) select(hits[0].object.userData.handle);
    else if (!gizmo.axis) select(-1);
  });
}

function applyTargets() {
  const matrices = new Map();
  for (const t of (state.update && state.update.targets) || []) matrices.set(`${t.segment_index}:${t.surface}`, t.matrix);
  for (const o of handleObjects) {
    const m = matrices.get(o.key);
    if (m) o.mesh.matrix.fromArray(m);
    else o.mesh.matrix.identity();
    o.mesh.matrixWorldNeedsUpdate = true;
    const role = o.handle === state.selected ? 'selected' : roleOf(o.handle);
    const colour = role === 'selected' ? ROLE_COLORS['user-edited'] : ROLE_COLORS[role] ?? HANDLE_COLOR;
    o.mesh.material.color.setHex(colour);
    o.mesh.material.opacity = role ? 0.45 : 0.22;
  }
}

function applyUpdate(answer) {
  if (!answer || answer.positions === undefined) return;
  state.update = answer;
  const positions = modelMesh.geometry.getAttribute('position');
  const bytes = base64Bytes(answer.positions);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (let i = 0; i < positions.array.length; i++) positions.array[i] = view.getFloat32(4 * i, true);
  positions.needsUpdate = true;
  modelMesh.geometry.computeVertexNormals();
  modelMesh.geometry.computeBoundingSphere();
  state.constraints = answer.constraints;
  state.lastServerMs = answer.seconds.total * 1000;
  document.getElementById('constraints').value = answer.constraints;
  document.getElementById('server-ms').textContent =
    `server ${fmt(Number((answer.seconds.total * 1000).toFixed(1)))} ms (propagate ${fmt(Number((answer.seconds.propagate * 1000).toFixed(1)))}, ` +
    `deform ${fmt(Number((answer.seconds.deform * 1000).toFixed(1)))})`;
  document.getElementById('roundtrip-ms').textContent =
    state.lastRoundTripMs === null ? '' : `round trip ${state.lastRoundTripMs.toFixed(1)} ms`;
  document.getElementById('undo').disabled = !answer.can_undo;
  document.getElementById('redo').disabled = !answer.can_redo;
  applyTargets();
  if (!drag) placePivot();
  refreshPanel();
  gauges();
  viewer.render();
}

// ---- the manipulator ------------------------------------------------------------------------------

// The pivot sits on the selected handle's surfaces where the last answer put them.
function placePivot() {
  if (!pivot) return;
  const handle = handleOf(state.selected);
  if (!handle) {
    gizmo.detach();
    gizmo.enabled = false;
    gizmo.getHelper().visible = false;
    viewer.render();
    return;
  }
  const centre = new THREE.Vector3();
  let n = 0;
  for (const instance of handle.instances) {
    const o = handleObjects.find((x) => x.key === `${instance.segment_index}:${instance.surface}`);
    const c = new THREE.Vector3(...instance.centroid);
    if (o) c.applyMatrix4(o.mesh.matrix);
    centre.add(c);
    n++;
  }
  if (n) centre.divideScalar(n);
  pivot.position.copy(centre);
  pivot.rotation.set(0, 0, 0);
  pivot.scale.set(1, 1, 1);
  pivot.updateMatrixWorld();
  gizmo.attach(pivot);
  configureGizmo();
}

// Only the DOFs the handle has and may move get an axis (YK14 Fig. 9, right).
function configureGizmo() {
  const handle = handleOf(state.selected);
  if (!handle || !gizmo) return;
  gizmo.setMode(state.mode);
  gizmo.setSpace('world');
  const free = movable(handle, state.mode);
  gizmo.showX = free.includes(0);
  gizmo.showY = free.includes(1);
  gizmo.showZ = free.includes(2);
  gizmo.enabled = free.length > 0;
  gizmo.getHelper().visible = true;
  for (const b of document.querySelectorAll('#modes button')) b.classList.toggle('on', b.dataset.mode === state.mode);
  viewer.render();
}

function movable(handle, mode) {
  const free = [];
  MODE_DOFS[mode].forEach((name, axis) => {
    const d = handle.dofs.find((x) => x.dof === name);
    if (d && !locked(d)) free.push(axis);
  });
  return free;
}

function startDrag() {
  const handle = handleOf(state.selected);
  if (!handle) return;
  drag = { handle: handle.index, values: currentValues(handle), first: true, mode: state.mode,
           start: pivot.position.clone() };
}

function dragged() {
  if (!drag) return;
  const handle = handleOf(drag.handle);
  const scale = state.model.shape_scale;
  const values = {};
  const has = (name) => handle.dofs.some((d) => d.dof === name && !locked(d));
  if (drag.mode === 'translate') {
    // Gizmo offsets are in the normalised frame; t is in the statistics frame (× shape_scale).
    const start = drag.start;
    AXES.forEach((a, i) => {
      const name = MODE_DOFS.translate[i];
      if (has(name)) values[name] = drag.values[name] + (pivot.position[a] - start[a]) * scale;
    });
  } else if (drag.mode === 'rotate') {
    AXES.forEach((a, i) => {
      const name = MODE_DOFS.rotate[i];
      if (has(name)) values[name] = drag.values[name] + THREE.MathUtils.radToDeg(pivot.rotation[a]);
    });
  } else {
    AXES.forEach((a, i) => {
      const name = MODE_DOFS.scale[i];
      if (has(name)) values[name] = drag.values[name] * Math.max(pivot.scale[a], 0.05);
    });
  }
  if (!Object.keys(values).length) return;
  sendEdit(drag.handle, values, drag.first);
  drag.first = false;
}

function setMode(mode) {
  state.mode = mode;
  configureGizmo();
}

function select(index) {
  state.selected = handleOf(index) ? index : -1;
  const handle = handleOf(state.selected);
  state.selectedDof = handle ? (handle.dofs.find((d) => !locked(d)) || handle.dofs[0] || {}).dof || null : null;
  for (const li of document.querySelectorAll('#handle-list li')) {
    li.classList.toggle('selected', Number(li.dataset.handle) === state.selected);
  }
  applyTargets();
  placePivot();
  refreshPanel();
  viewer.render();
}

// ---- the panel: DOFs, range bar, gauges ------------------------------------------------------------

// The panel of the picked handle. Built anew when the handle or the constraints mode changes;
// otherwise only its values move, so that a slider being dragged stays the same element.
function refreshPanel() {
  const box = document.getElementById('dofs');
  const handle = handleOf(state.selected);
  const key = handle ? `${state.model.shape}:${handle.index}:${state.constraints}` : '';
  if (handle && box.dataset.key === key) {
    const values = currentValues(handle);
    for (const row of box.querySelectorAll('.dof')) {
      const value = values[row.dataset.dof];
      row.querySelector('.value').textContent = fmt(Number(value.toPrecision(4)));
      const slider = row.querySelector('input');
      if (document.activeElement !== slider) slider.value = String(value);
      row.classList.toggle('current', row.dataset.dof === state.selectedDof);
    }
    document.getElementById('handle-role').textContent = roleText(handle);
    rangeBar(handle, handle.dofs.find((d) => d.dof === state.selectedDof));
    return;
  }
  box.textContent = '';
  box.dataset.key = key;
  document.getElementById('handle-title').textContent = handle ? handle.name : 'no handle picked';
  document.getElementById('handle-role').textContent = handle ? roleText(handle) : 'click a handle in the view or the list';
  if (!handle) {
    rangeBar(null, null);
    return;
  }
  const values = currentValues(handle);
  for (const d of handle.dofs) {
    const isLocked = locked(d);
    const span = Math.max(d.range_max - d.range_min, Math.abs(d.mean) * 0.5, 1e-3);
    const lo = Math.min(d.range_min - 0.5 * span, values[d.dof]);
    const hi = Math.max(d.range_max + 0.5 * span, values[d.dof]);
    const slider = el('input', { type: 'range', min: String(lo), max: String(hi), step: String((hi - lo) / 400),
                                 'data-dof': d.dof, 'aria-label': `${d.dof} of ${handle.name}` });
    slider.value = String(values[d.dof]);
    slider.disabled = isLocked;
    // One undo step per slider gesture: the first value of a press (or of a key press) starts it.
    let first = true;
    slider.addEventListener('pointerdown', () => {
      first = true;
    });
    slider.addEventListener('input', () => {
      state.selectedDof = d.dof;
      sendEdit(handle.index, { [d.dof]: Number(slider.value) }, first);
      first = false;
    });
    slider.addEventListener('change', () => {
      first = true;
    });
    const row = el('div', { class: `dof${isLocked ? ' locked' : ''}${state.selectedDof === d.dof ? ' current' : ''}`,
                            'data-dof': d.dof, 'data-state': d.state, 'data-locked': String(isLocked) },
                   el('span', { class: 'name', text: d.dof }),
                   el('span', { class: 'state', text: isLocked ? `${d.state} (locked)` : d.state }),
                   slider,
                   el('span', { class: 'value', text: fmt(Number(values[d.dof].toPrecision(4))) }));
    row.addEventListener('click', () => {
      state.selectedDof = d.dof;
      for (const r of box.querySelectorAll('.dof')) r.classList.toggle('current', r.dataset.dof === d.dof);
      rangeBar(handle, d);
    });
    box.appendChild(row);
  }
  rangeBar(handle, handle.dofs.find((d) => d.dof === state.selectedDof));
}

function roleText(handle) {
  return `${handle.family}; ${roleOf(handle.index) || 'untouched'}` +
    (handle.anchor >= 0 ? `; anchor: ${handleName(handle.anchor)}` : '');
}

// The selected DOF against the collection: its ±3σ range (mean ∓ range_sigmas std), the observed
// min and max, the mean, and where the current value is (YK14 Fig. 9, the range indicator).
function rangeBar(handle, dof) {
  const bar = document.getElementById('range-bar');
  const label = document.getElementById('range-label');
  bar.textContent = '';
  if (!handle || !dof) {
    label.textContent = '';
    bar.dataset.value = '';
    return;
  }
  const value = currentValues(handle)[dof.dof];
  const lo = Math.min(dof.range_min, dof.min, value);
  const hi = Math.max(dof.range_max, dof.max, value);
  const pad = Math.max((hi - lo) * 0.08, 1e-6);
  const at = (x) => `${(100 * (x - lo + pad)) / (hi - lo + 2 * pad)}%`;
  const band = el('div', { class: 'band' });
  band.style.left = at(dof.range_min);
  band.style.width = `calc(${at(dof.range_max)} - ${at(dof.range_min)})`;
  const observed = el('div', { class: 'observed' });
  observed.style.left = at(dof.min);
  observed.style.width = `calc(${at(dof.max)} - ${at(dof.min)})`;
  const mean = el('div', { class: 'mean' });
  mean.style.left = at(dof.mean);
  const inside = value >= dof.range_min - 1e-12 && value <= dof.range_max + 1e-12;
  const marker = el('div', { class: `marker${inside ? '' : ' outside'}` });
  marker.style.left = at(value);
  bar.append(band, observed, mean, marker);
  bar.dataset.dof = dof.dof;
  bar.dataset.value = String(value);
  bar.dataset.inside = String(inside);
  label.textContent = `${dof.dof} = ${fmt(Number(value.toPrecision(5)))}; ±3σ range [${fmt(Number(dof.range_min.toPrecision(4)))}, ` +
    `${fmt(Number(dof.range_max.toPrecision(4)))}], mean ${fmt(Number(dof.mean.toPrecision(4)))}` + (inside ? '' : ' — outside the range');
}

// The soft constraints (YK14 §4.4) the configuration violates: |z| above the threshold. Those
// with an untouched handle (one the propagation left to the deformation, which moves it with its
// segment) come after the others and are marked: the handle configuration violates them, the
// deformed shape may not.
function gauges() {
  const list = document.getElementById('gauges');
  list.textContent = '';
  const violations = (state.update && state.update.violations) || [];
  const constrained = violations.filter((v) => !v.untouched).length;
  document.getElementById('gauge-count').textContent =
    `${violations.length} violated (|z| > ${fmt(state.update ? state.update.soft_sigmas : 3)}), ` +
    `${constrained} between constrained handles`;
  const ordered = [...violations].sort((a, b) => a.untouched - b.untouched);
  for (const v of ordered.slice(0, 40)) {
    const width = Math.min(Math.abs(v.z) / 10, 1) * 100;
    const fill = el('div', { class: 'fill' });
    fill.style.width = `${width}%`;
    const z = Math.abs(v.z) >= 1000 ? v.z.toExponential(1) : v.z.toFixed(2);
    list.appendChild(el('li', { 'data-z': String(v.z), class: v.untouched ? 'untouched' : '',
                                title: v.untouched ? 'one of its handles is untouched: the deformation moves it with its segment' : '' },
                        el('span', { class: 'label', text: v.label }),
                        el('div', { class: 'gauge' }, fill), el('span', { class: 'z', text: `z = ${z}` })));
  }
}

// ---- collection browser, co-deformation, export, semantic sliders ---------------------------------

async function open(shape) {
  state.busy = true;
  say(`opening ${state.info.shapes[shape].id} (preparing its deformer) …`);
  try {
    const answer = await api('/api/open', { shape });
    state.model = answer.model;
    state.selected = -1;
    for (const b of document.querySelectorAll('#shapes button')) b.classList.toggle('on', Number(b.dataset.shape) === shape);
    buildScene();
    const list = document.getElementById('handle-list');
    list.textContent = '';
    for (const h of state.model.handles) {
      const li = el('li', { 'data-handle': String(h.index), text: h.name });
      li.addEventListener('click', () => select(h.index));
      list.appendChild(li);
    }
    applyUpdate(answer);
    say(`${state.model.id}: ${state.model.vertices} vertices, ${state.model.handles.length} handles`);
  } catch (e) {
    say(e.message, 'error');
  } finally {
    state.busy = false;
  }
}

async function coDeform() {
  state.busy = true;
  say('applying the edit to every model of the collection …');
  try {
    const answer = await api('/api/codeform', {});
    for (const v of coViewers) v.dispose();
    coViewers = [];
    const grid = document.getElementById('co-grid');
    grid.textContent = '';
    // Shown first: each viewer takes its width from its card.
    document.getElementById('co-section').hidden = false;
    for (const m of answer.models) {
      const card = el('div', { class: 'co-card', 'data-shape': String(m.shape), 'data-deformed': String(m.deformed) },
                      el('div', { class: 'co-title', text: m.id + (m.deformed ? '' : ' (unchanged)') }));
      grid.appendChild(card);
      const v = createViewer(card, { height: 200 });
      v.addMesh(m.mesh, { color: m.deformed ? 0x9fb7d6 : 0xc9ccd2 });
      v.frame();
      if (m.notes.length) card.title = m.notes.join('\n');
      if (coViewers.length) coViewers[0].link(v);
      coViewers.push(v);
    }
    say(`the edit drove ${answer.models.filter((m) => m.deformed).length} of ${answer.models.length} other models`);
  } catch (e) {
    say(e.message, 'error');
  } finally {
    state.busy = false;
  }
}

async function exportModel(format) {
  try {
    const answer = await api('/api/export', { format });
    const url = URL.createObjectURL(answer.blob);
    const a = el('a', { href: url, download: `${state.model.id}-edited.${format}` });
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
    say(`exported ${state.model.id} as ${format.toUpperCase()} (${answer.blob.size} bytes)`);
  } catch (e) {
    say(e.message, 'error');
  }
}

// HS19's semantic parameters, as the pipeline names them: a slider each, moving its handle's DOF.
async function semanticSliders() {
  const box = document.getElementById('semantic');
  box.textContent = '';
  const response = await fetch('/api/semantic');
  const json = await response.json();
  const parameters = json.parameters || [];
  if (!parameters.length) {
    box.appendChild(el('p', { class: 'muted', text: 'This pipeline defines no semantic parameters.' }));
    return;
  }
  for (const p of parameters) {
    const row = el('div', { class: 'semantic-row', 'data-name': p.name }, el('span', { text: p.name }));
    const input = el('input', { type: 'range', min: '-1', max: '1', step: '0.01', value: '0' });
    let first = true;
    input.addEventListener('input', () => {
      const handle = state.model && state.model.handles.find((h) => (p.handles || []).includes(h.index));
      const dof = handle && handle.dofs.find((d) => d.dof === p.dof);
      if (!handle || !dof) return;
      // -1 .. 1 spans the DOF's ±3σ range about its value on this model.
      const half = (dof.range_max - dof.range_min) / 2;
      sendEdit(handle.index, { [p.dof]: dof.value + Number(input.value) * half }, first);
      first = false;
    });
    input.addEventListener('change', () => {
      first = true;
    });
    row.appendChild(input);
    box.appendChild(row);
  }
}

function keys() {
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    const k = e.key.toLowerCase();
    if ((e.ctrlKey || e.metaKey) && k === 'z') {
      e.preventDefault();
      command(e.shiftKey ? '/api/redo' : '/api/undo');
    } else if ((e.ctrlKey || e.metaKey) && k === 'y') {
      e.preventDefault();
      command('/api/redo');
    } else if (k === 't' || k === 'w') setMode('translate');
    else if (k === 'r' || k === 'e') setMode('rotate');
    else if (k === 's') setMode('scale');
    else if (k === 'escape') select(-1);
    else if (k === 'f' && viewer) viewer.frame(new THREE.Box3().setFromObject(modelMesh));
  });
}

function layout() {
  const app = document.getElementById('app');
  const modes = el('span', { id: 'modes' },
                   ...['translate', 'rotate', 'scale'].map((m) => {
                     const b = el('button', { 'data-mode': m, title: `${m} (key ${m[0].toUpperCase()})`, text: `${m[0].toUpperCase()} ${m}` });
                     b.addEventListener('click', () => setMode(m));
                     return b;
                   }));
  const constraints = el('select', { id: 'constraints', title: 'YK14 §4.3: how the learned DOF states act' },
                         el('option', { value: 'on', text: 'constraints on' }),
                         el('option', { value: 'ranges', text: 'constraints: ranges' }),
                         el('option', { value: 'off', text: 'constraints off' }));
  constraints.addEventListener('change', async () => {
    const answer = await command('/api/constraints', { mode: constraints.value });
    if (!answer) constraints.value = state.constraints;
    select(state.selected);
  });
  const button = (id, text, title, action) => {
    const b = el('button', { id, text, title });
    b.addEventListener('click', action);
    return b;
  };
  const legend = el('div', { id: 'legend' },
                    ...Object.entries({ 'user-edited': 'edited', anchored: 'anchor', 'system-set': 'set by the system' })
                      .map(([role, text]) => {
                        const swatch = el('span', { class: 'swatch' });
                        swatch.style.background = `#${ROLE_COLORS[role].toString(16).padStart(6, '0')}`;
                        return el('span', { class: 'legend-item' }, swatch, text);
                      }));
  app.append(
    el('header', {},
       el('h1', { text: 'cohandle editor' }),
       el('span', { id: 'pipeline', class: 'muted' }),
       el('span', { id: 'server-ms', class: 'timing' }),
       el('span', { id: 'roundtrip-ms', class: 'timing' })),
    el('div', { id: 'columns' },
       el('aside', { id: 'browser' }, el('h2', { text: 'Collection' }), el('div', { id: 'shapes' }),
          el('h2', { text: 'Handles' }), el('ul', { id: 'handle-list' })),
       el('main', {},
          el('div', { id: 'toolbar' }, modes, constraints,
             button('undo', '↶ undo', 'undo (Ctrl+Z)', () => command('/api/undo')),
             button('redo', '↷ redo', 'redo (Ctrl+Y, Ctrl+Shift+Z)', () => command('/api/redo')),
             button('reset', 'reset', 'back to the model as it is, forgetting undo', () => command('/api/reset')),
             button('codeform', 'co-deform collection', 'apply this edit to every model of the collection', coDeform),
             button('export-obj', 'export OBJ', 'download the deformed model as OBJ', () => exportModel('obj')),
             button('export-glb', 'export GLB', 'download the deformed model as GLB', () => exportModel('glb')),
             legend),
          el('div', { id: 'view' }),
          el('div', { id: 'message' })),
       el('aside', { id: 'panel' },
          el('h2', { id: 'handle-title' }), el('p', { id: 'handle-role', class: 'muted' }),
          el('div', { id: 'dofs' }),
          el('h3', { text: 'Range' }), el('div', { id: 'range-bar' }), el('p', { id: 'range-label', class: 'muted' }),
          el('h3', { text: 'Soft constraints' }), el('p', { id: 'gauge-count', class: 'muted' }), el('ul', { id: 'gauges' }),
          el('h3', { text: 'Semantic parameters' }), el('div', { id: 'semantic' }))),
    el('section', { id: 'co-section', hidden: '' }, el('h2', { text: 'Co-deformation: the edit on every model' }),
       el('div', { id: 'co-grid' })));
}

async function start() {
  layout();
  keys();
  if (!webglAvailable()) {
    say('this browser gives no WebGL context: the editor needs one', 'error');
    return;
  }
  try {
    state.info = await api('/api/session');
    state.session = state.info.session;
    document.getElementById('pipeline').textContent =
      `${state.info.pipeline}: ${state.info.shapes.length} models; propagation ${state.info.propagate}, deformer ${state.info.deform}`;
    const shapes = document.getElementById('shapes');
    for (const s of state.info.shapes) {
      const b = el('button', { 'data-shape': String(s.index), text: s.id, title: `${s.vertices} vertices` });
      b.addEventListener('click', () => open(s.index));
      shapes.appendChild(b);
    }
    await semanticSliders();
    await open(0);
    state.ready = true;
  } catch (e) {
    state.errors.push(String(e));
    say(e.message, 'error');
  }
}

// What the browser test needs to aim at: where on the canvas a handle or a manipulator axis is.
state.screenPoint = (world) => {
  const rect = viewer.canvas.getBoundingClientRect();
  const p = new THREE.Vector3(...world).project(viewer.camera);
  return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
};
state.pivot = () => (pivot ? pivot.position.toArray() : null);
// A point on the manipulator's arrow along `axis` (0, 1, 2): TransformControls scales its gizmo
// by factor · size / 4 (factor from the camera distance and field of view) and its translate
// pickers span 0 .. 0.6 of that along each axis.
state.axisPoint = (axis) => {
  const distance = pivot.position.distanceTo(viewer.camera.position);
  const factor = distance * Math.min((1.9 * Math.tan((Math.PI * viewer.camera.fov) / 360)) / viewer.camera.zoom, 7);
  const offset = new THREE.Vector3().setComponent(axis, 0.4 * factor * gizmo.size / 4);
  return state.screenPoint(pivot.position.clone().add(offset).toArray());
};
state.gizmoAxes = () => (gizmo ? { x: gizmo.showX, y: gizmo.showY, z: gizmo.showZ, enabled: gizmo.enabled, mode: gizmo.mode } : null);
state.positions = () => Array.from(modelMesh.geometry.getAttribute('position').array);
// The matrix (16, column-major) that places handle `index`'s first surface where the last answer put it.
state.handleMatrix = (index) => {
  const o = handleObjects.find((x) => x.handle === index);
  return o ? o.mesh.matrix.toArray() : null;
};
state.select = select;
state.setMode = setMode;

start();
