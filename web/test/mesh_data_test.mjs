// decodeMesh on payloads made here the way cohandle writes them (mesh_payload.h): node --test.
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { base64Bytes, decodeMesh } from '../src/mesh_data.js';

function base64Of(typed) {
  return Buffer.from(typed.buffer, typed.byteOffset, typed.byteLength).toString('base64');
}

const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1.5, 0, 0, 0, -2.25]);
const indices = new Uint32Array([0, 2, 1, 0, 1, 3]);

test('base64 bytes', () => {
  assert.deepEqual([...base64Bytes('TWFu')], [77, 97, 110]);
  assert.deepEqual([...base64Bytes('TWE=')], [77, 97]);
});

test('a payload decodes to its arrays and labels', () => {
  const mesh = decodeMesh({
    vertices: 4, faces: 2, positions: base64Of(positions), indices: base64Of(indices),
    labels: ['a:+x', 'b:radial'], face_labels: base64Of(new Uint32Array([1, 0])),
  });
  assert.deepEqual([...mesh.positions], [...positions]);
  assert.deepEqual([...mesh.indices], [...indices]);
  assert.deepEqual(mesh.labels, ['a:+x', 'b:radial']);
  assert.deepEqual([...mesh.faceLabels], [1, 0]);
});

test('counts that do not match and indices out of range are errors', () => {
  const payload = { vertices: 4, faces: 2, positions: base64Of(positions), indices: base64Of(indices) };
  assert.throws(() => decodeMesh({ ...payload, vertices: 5 }), /vertices/);
  assert.throws(() => decodeMesh({ ...payload, faces: 3 }), /faces/);
  assert.throws(() => decodeMesh({ ...payload, indices: base64Of(new Uint32Array([0, 1, 4, 0, 1, 2])) }), /out of range/);
  assert.equal(decodeMesh(payload).faceLabels, null);
});
