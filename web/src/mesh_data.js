// Meshes as cohandle writes them into pages (framework/include/cohandle/report/mesh_payload.h):
// { vertices, faces, positions: base64 float32 xyz, indices: base64 uint32, labels?, face_labels? }.

/** Bytes of a standard base64 string. */
export function base64Bytes(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

function littleEndian32(bytes, Type) {
  const count = bytes.length / 4;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const out = new Type(count);
  const float = Type === Float32Array;
  for (let i = 0; i < count; i++) out[i] = float ? view.getFloat32(4 * i, true) : view.getUint32(4 * i, true);
  return out;
}

/**
 * The typed arrays of a mesh payload: positions (Float32Array, 3 per vertex), indices
 * (Uint32Array, 3 per face), labels (array of names) and faceLabels (Uint32Array, per face an
 * index into labels, or null). Throws when the arrays do not match the counts.
 */
export function decodeMesh(payload) {
  const positions = littleEndian32(base64Bytes(payload.positions), Float32Array);
  const indices = littleEndian32(base64Bytes(payload.indices), Uint32Array);
  if (positions.length !== 3 * payload.vertices || indices.length !== 3 * payload.faces) {
    throw new Error(`mesh payload: ${positions.length / 3} vertices and ${indices.length / 3} faces, ` +
                    `expected ${payload.vertices} and ${payload.faces}`);
  }
  for (let i = 0; i < indices.length; i++) {
    if (indices[i] >= payload.vertices) throw new Error(`mesh payload: index ${indices[i]} out of range`);
  }
  const faceLabels = payload.face_labels ? littleEndian32(base64Bytes(payload.face_labels), Uint32Array) : null;
  return { positions, indices, labels: payload.labels || [], faceLabels };
}
