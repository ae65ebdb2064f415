// What the report page (report.js) and the editor page (editor.js) share besides the 3D viewer:
// building DOM elements, formatting numbers, and the colours of handle roles.

// Handle roles of an edit plan (docs/propagation.md) in the colours of YK14 Fig. 10: the handle
// the user edits green, the anchor the system holds red, the handles the propagation sets blue.
export const ROLE_COLORS = { 'user-edited': 0x2ca02c, anchored: 0xd62728, 'system-set': 0x1f5fd6 };

/** A DOM element: el('p', { class: 'x', text: 'hello', 'data-k': 1 }, child, ...). */
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

/** A value as a reader wants it: integers as they are, others with 6 significant digits. */
export function fmt(v) {
  if (v === null || v === undefined) return '';
  if (typeof v === 'number') {
    if (Number.isInteger(v)) return String(v);
    const a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e6) ? v.toExponential(3) : String(Number(v.toPrecision(6)));
  }
  if (typeof v === 'object') {
    // A stage given whole ({ plugin, params }), as a sweep may vary it: "fem (material=homogeneous)".
    if (!Array.isArray(v) && typeof v.plugin === 'string') {
      const params = Object.entries(v.params || {}).map(([k, x]) => `${k}=${fmt(x)}`);
      return params.length ? `${v.plugin} (${params.join(', ')})` : v.plugin;
    }
    return JSON.stringify(v);
  }
  return String(v);
}
