// The page of `cohandle report`: reads the JSON block the command embedded
// (#cohandle-report-data, framework/src/report/report.cpp; fields in docs/report.md) and builds
// the summary, the results table, the plots and the 3D views. Fetches nothing.
import './report.css';

import { conditionalChart, lineChart, stripChart } from './plots.js';
import { ROLE_COLORS, el, fmt } from './page.js';
import { color, colorForName, createViewer, segmentOfLabel, webglAvailable } from './viewer.js';

const state = { charts: [], viewers: [], ready: false, errors: [] };
window.cohandleReport = state;

function describeValues(values) {
  const parts = Object.entries(values || {}).map(([, v]) => fmt(v));
  return parts.join(', ');
}

function section(id, title) {
  const s = el('section', { id }, el('h2', { text: title }));
  document.getElementById('app').appendChild(s);
  return s;
}

function notApplicable(parent, what, why) {
  parent.appendChild(el('p', { class: 'na', text: `${what}: does not apply here: ${why}.` }));
}

// ---- summary and table -------------------------------------------------------------------------

function figures(run) {
  const f = { ...run.metrics };
  for (const [stage, s] of Object.entries(run.stages || {})) f[`seconds.${stage}`] = s;
  if (run.seconds !== null && run.seconds !== undefined) f.seconds = run.seconds;
  return f;
}

function summary(data) {
  const s = section('summary', 'Summary');
  const runs = data.results.runs;
  const ok = runs.filter((r) => r.status === 'ok').length;
  const items = [
    ['folder', data.dir],
    ['kind', data.kind === 'sweep' ? `sweep of ${runs.length} runs (${ok} ok)` : 'one run'],
  ];
  if (data.kind === 'sweep') {
    for (const key of data.results.keys) {
      const values = [...new Set(runs.map((r) => fmt(r.values[key])))];
      items.push([`swept ${key}`, values.join(', ')]);
    }
    if (data.results.repeat > 1) items.push(['repeats per point', data.results.repeat]);
  } else if (runs.length === 1) {
    const m = runs[0].metrics;
    for (const key of ['collection.shapes', 'learn.handles', 'learn.conditionals', 'cluster.accuracy', 'propagate.tasks',
                       'propagate.seconds_median', 'deform.seconds_median']) {
      if (key in m) items.push([key, fmt(m[key])]);
    }
    if (runs[0].seconds !== null) items.push(['seconds', fmt(runs[0].seconds)]);
  }
  items.push(['edits', data.edits.length], ['3D views', data.views.length], ['made by', data.generated_by]);
  const dl = el('dl');
  for (const [k, v] of items) dl.append(el('dt', { text: k }), el('dd', { text: String(v) }));
  s.appendChild(dl);
  if (data.notes.length) {
    const ul = el('ul', { class: 'notes' });
    for (const n of data.notes) ul.append(el('li', { text: n }));
    s.appendChild(ul);
  }
}

function sortableTable(columns, rows, numericColumns) {
  const table = el('table', { class: 'results' });
  const head = el('tr');
  const body = el('tbody');
  let sortColumn = -1, ascending = true;
  const fill = () => {
    body.replaceChildren();
    for (const row of rows) {
      const tr = el('tr');
      row.forEach((cell, i) => tr.append(el('td', { class: numericColumns[i] ? 'num' : '', text: fmt(cell) })));
      body.append(tr);
    }
  };
  columns.forEach((c, i) => {
    const th = el('th', { text: c, title: 'click to sort' });
    th.addEventListener('click', () => {
      ascending = sortColumn === i ? !ascending : true;
      sortColumn = i;
      rows.sort((a, b) => {
        const x = a[i], y = b[i];
        if (x === y) return 0;
        if (x === null || x === undefined || x === '') return 1;
        if (y === null || y === undefined || y === '') return -1;
        const r = typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y));
        return ascending ? r : -r;
      });
      for (const h of head.children) h.classList.remove('asc', 'desc');
      th.classList.add(ascending ? 'asc' : 'desc');
      fill();
    });
    head.append(th);
  });
  table.append(el('thead', {}, head), body);
  fill();
  return el('div', { class: 'table-wrap' }, table);
}

function resultsTable(data) {
  const s = section('results', 'Results');
  const runs = data.results.runs;
  if (data.kind === 'run' && runs.length === 1) {
    const f = figures(runs[0]);
    const rows = Object.keys(f).map((k) => [k, f[k]]);
    s.appendChild(el('p', { text: 'Every figure the run measured (results.json), and its stage timings.' }));
    s.appendChild(sortableTable(['figure', 'value'], rows, [false, true]));
    return;
  }
  const names = new Set();
  for (const r of runs) for (const k of Object.keys(figures(r))) names.add(k);
  const figureNames = [...names].sort();
  const repeated = data.results.repeat > 1;
  const columns = ['run', ...data.results.keys, ...(repeated ? ['seed'] : []), 'status', ...figureNames];
  const rows = runs.map((r) => {
    const f = figures(r);
    return [r.run, ...data.results.keys.map((k) => r.values[k] ?? null), ...(repeated ? [r.seed] : []), r.status,
            ...figureNames.map((n) => (n in f ? f[n] : null))];
  });
  const numeric = columns.map((_, i) => rows.some((row) => typeof row[i] === 'number'));
  s.appendChild(el('p', { text: 'One row per run (cohandle results); click a column to sort.' }));
  s.appendChild(sortableTable(columns, rows, numeric));
}

// ---- plots -------------------------------------------------------------------------------------

function fig6(parent, data) {
  const h = el('h3', { text: 'Clustering against collection size (YK14 Fig. 6)' });
  parent.appendChild(h);
  const keys = data.results.keys;
  const runs = data.results.runs.filter((r) => r.status === 'ok');
  const what = 'accuracy and time against collection size';
  if (!keys.includes('collection.count')) {
    notApplicable(parent, what, data.kind === 'run' ? 'a single run has one collection size'
                                                    : 'the sweep does not vary collection.count');
    return;
  }
  if (!runs.some((r) => 'cluster.accuracy' in r.metrics)) {
    notApplicable(parent, what, 'no run measured cluster.accuracy (a generated collection and a cluster stage give it)');
    return;
  }
  const others = keys.filter((k) => k !== 'collection.count');
  const series = new Map();
  for (const r of runs) {
    const name = others.map((k) => fmt(r.values[k])).join(', ') || 'all runs';
    if (!series.has(name)) series.set(name, new Map());
    const x = Number(r.values['collection.count']);
    if (!series.get(name).has(x)) series.get(name).set(x, []);
    series.get(name).get(x).push(r.metrics);
  }
  const line = (metric) => [...series.entries()].map(([name, byX]) => ({
    name,
    points: [...byX.entries()].sort((a, b) => a[0] - b[0]).map(([x, ms]) => {
      const v = ms.map((m) => m[metric]).filter((y) => typeof y === 'number');
      return { x, y: v.reduce((a, b) => a + b, 0) / Math.max(v.length, 1) };
    }).filter((p) => Number.isFinite(p.y)),
  }));
  const grid = el('div', { class: 'plots two' });
  parent.appendChild(grid);
  const mean = data.results.repeat > 1 ? ` (mean of ${data.results.repeat} seeds)` : '';
  state.charts.push(lineChart(grid, { title: `cluster.accuracy${mean}`, xLabel: 'collection.count', yLabel: 'accuracy',
                                      series: line('cluster.accuracy') }));
  state.charts.push(lineChart(grid, { title: `cluster.seconds${mean}`, xLabel: 'collection.count', yLabel: 'seconds',
                                      series: line('cluster.seconds'), log: true }));
}

function latency(parent, data) {
  parent.appendChild(el('h3', { text: 'Per edit: latency and objective' }));
  const edits = data.edits;
  if (!edits.length) {
    notApplicable(parent, 'latency distributions', 'no run has tasks (edit plans under edits/)');
    return;
  }
  const groupName = (e) => (data.kind === 'sweep' ? describeValues(e.values) || e.plugin : e.plugin);
  const groups = (get, scale = 1000) => {
    const m = new Map();
    for (const e of edits) {
      const v = get(e);
      if (typeof v !== 'number' || !(v > 0)) continue;
      const name = groupName(e);
      if (!m.has(name)) m.set(name, []);
      m.get(name).push(v * scale);
    }
    return [...m.entries()].map(([name, values]) => ({ name, values }));
  };
  const grid = el('div', { class: 'plots two' });
  parent.appendChild(grid);
  const propagate = groups((e) => e.propagate_seconds);
  if (propagate.length) {
    state.charts.push(stripChart(grid, { title: 'propagation per edit (edit_plan.json seconds)', yLabel: 'ms',
                                         groups: propagate }));
  } else {
    notApplicable(grid, 'propagation latency', 'no edit plan records its seconds');
  }
  const deform = groups((e) => e.deform && e.deform.solve_seconds);
  if (deform.length) {
    state.charts.push(stripChart(grid, { title: 'deformation per edit (deform.json solve_seconds)', yLabel: 'ms',
                                         groups: deform }));
  } else {
    notApplicable(grid, 'deformation latency', 'the pipeline has no deform stage');
  }
  // What the solvers reached, beside how long they took: the L1 objective after each solve.
  const objective = groups((e) => e.objective, 1);
  if (objective.length) {
    const outcome = el('div', { class: 'plots two' });
    parent.appendChild(outcome);
    state.charts.push(stripChart(outcome, { title: 'objective after the solve, per edit (edit_plan.json objective)',
                                            yLabel: 'objective', groups: objective }));
  }
}

function conditionals(parent, data) {
  parent.appendChild(el('h3', { text: 'The most significant conditionals (YK14 Fig. 14)' }));
  const c = data.conditionals;
  if (!c || !c.items.length) {
    notApplicable(parent, 'conditionals', c ? 'the learned model has no significant conditionals'
                                            : 'no run learned a handle model (handles.json)');
    return;
  }
  parent.appendChild(el('p', {
    text: `${c.items.length} strongest of ${c.significant} significant statistics (of ${c.conditionals} conditionals ` +
          `over ${c.handles} handles${c.run !== '.' ? `, run ${c.run}` : ''}). Red: the dependent DOF given its source ` +
          '(residual σ); dashed: the same DOF over the collection.',
  }));
  const grid = el('div', { class: 'plots three' });
  parent.appendChild(grid);
  for (const item of c.items) state.charts.push(conditionalChart(grid, item));
}

// ---- 3D views ----------------------------------------------------------------------------------

function userEditText(view, data) {
  const edit = data.edits.find((e) => e.run === view.run && e.folder === view.folder);
  if (!edit) return '';
  const edits = edit.user_values.map((u) => `${u.handle_name} ${u.dof} ${fmt(u.before)} → ${fmt(u.value)}` +
                                          (u.requested ? ` (${u.requested})` : ''));
  const deform = edit.deform ? `; ${edit.deformer || 'deformer'} ${fmt(edit.deform.solve_seconds * 1000)} ms` : '';
  return `${edit.kind} by ${edit.plugin}: ${edits.join('; ')}${deform}`;
}

function views(data) {
  const s = section('views', '3D views: before and after each edit');
  if (!data.views.length) {
    notApplicable(s, '3D views', data.edits.length ? 'no edit was deformed (the pipeline has no deform stage)'
                                                  : 'no run has tasks');
    return;
  }
  if (!webglAvailable()) {
    s.appendChild(el('p', { class: 'na', text: 'This browser gives no WebGL context, so the 3D views cannot be drawn.' }));
    console.error('cohandle report: no WebGL context');
    return;
  }
  s.appendChild(el('p', {
    text: 'Drag to turn, scroll to zoom, right-drag to pan; the two views turn together. The translucent ' +
          'volumes are the handles (the co-constrained abstraction) before the edit and where the edit puts them: ' +
          'green the handle edited, blue those the propagation set, red the anchors (YK14 Fig. 10); the untouched ones faint, ' +
          'coloured per segment.',
  }));
  for (const view of data.views) {
    const title = `task ${view.task}: ${view.shape}` + (data.kind === 'sweep' ? `, run ${view.run} (${describeValues(view.values)})` : '');
    const card = el('div', { class: 'view-card' }, el('h3', { text: title }), el('p', { class: 'edit', text: userEditText(view, data) }));
    const toggle = el('input', { type: 'checkbox', checked: '' });
    card.appendChild(el('label', { class: 'toggle' }, toggle, ' show handles'));
    const pair = el('div', { class: 'view-pair' });
    card.appendChild(pair);
    s.appendChild(card);
    const edit = data.edits.find((e) => e.run === view.run && e.folder === view.folder);
    const made = [];
    let toward = null;
    for (const [side, label] of [['before', 'before'], ['after', 'after']]) {
      const part = view[side];
      const box = el('div', { class: 'view' }, el('div', { class: 'view-label', text: label }));
      pair.appendChild(box);
      if (!part) {
        box.appendChild(el('p', { class: 'na', text: 'not in the run folder' }));
        continue;
      }
      const viewer = createViewer(box, { height: 380 });
      viewer.canvas.dataset.view = `${view.run}/${view.folder}/${side}`;
      viewer.addMesh(part.mesh, { color: side === 'after' ? 0x9fb7d6 : 0xc4c7cc, name: 'model' });
      if (part.handles) {
        // The handles the edit moved stand out; the others are faint, coloured per segment.
        const role = (label) => edit && edit.handle_roles ? edit.handle_roles[label] : undefined;
        viewer.addMesh(part.handles, { opacity: 0.14, name: 'handles',
                                       colorOf: (l) => (role(l) ? null : colorForName(segmentOfLabel(l))) });
        viewer.addMesh(part.handles, { opacity: 0.4, overlay: true, name: 'handles',
                                       colorOf: (l) => (ROLE_COLORS[role(l)] ? color(ROLE_COLORS[role(l)]) : null) });
        const edited = viewer.addMesh(part.handles, { opacity: 0.4, overlay: true, name: 'edited',
                                                      colorOf: (l) => (role(l) === 'user-edited' ? color(0) : null) });
        edited.visible = false;  // only to find where the edited handle is
        if (edited.geometry.getAttribute('position').count > 0) {
          edited.geometry.computeBoundingBox();
          toward = edited.geometry.boundingBox.getCenter(edited.position.clone());
        }
      }
      made.push(viewer);
      state.viewers.push(viewer);
    }
    // Both sides framed on the union, so that what moved shows against the same camera.
    if (made.length) {
      const box = made[0].bounds();
      for (const v of made.slice(1)) box.union(v.bounds());
      for (const v of made) v.frame(box, toward);
      if (made.length === 2) made[0].link(made[1]);
    }
    toggle.addEventListener('change', () => made.forEach((v) => v.setVisible('handles', toggle.checked)));
  }
}

// ---- the page ----------------------------------------------------------------------------------

function main() {
  const block = document.getElementById('cohandle-report-data');
  const app = document.getElementById('app');
  if (!block || !app) throw new Error('cohandle report: the page has no data block');
  const data = JSON.parse(block.textContent);
  document.title = `cohandle report: ${data.title}`;
  app.replaceChildren(el('header', {}, el('h1', { text: `cohandle report: ${data.title}` }),
                         el('p', { class: 'sub', text: `${data.kind === 'sweep' ? 'Sweep' : 'Run'} in ${data.dir}` })));
  const nav = el('nav');
  app.appendChild(nav);
  summary(data);
  resultsTable(data);
  const plots = section('plots', 'Plots');
  fig6(plots, data);
  latency(plots, data);
  conditionals(plots, data);
  views(data);
  for (const s of app.querySelectorAll('section')) {
    nav.append(el('a', { href: `#${s.id}`, text: s.querySelector('h2').textContent }));
  }
  state.ready = true;
}

try {
  main();
} catch (e) {
  state.errors.push(String(e && e.stack ? e.stack : e));
  const app = document.getElementById('app');
  if (app) app.prepend(el('pre', { class: 'error', text: `The report could not be drawn: ${e}` }));
  console.error(e);
}
