// The editor page (cohandle serve) in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core): what a user does, and what the safety rules promise.
//   - the page loads, a model is picked in the collection browser, a handle is picked in 3D and
//     in the list;
//   - a mouse drag on the manipulator's arrow moves the handle: the vertices change, the range
//     bar and the gauges follow the server's answer, the server's time is shown;
//   - a locked DOF has no axis and a disabled slider, and the server refuses it (422, nothing
//     changes);
//   - undo restores the original vertices exactly; redo brings the edit back;
//   - the co-deformation view shows every other model; export downloads OBJ and GLB;
//   - malformed, oversized and foreign-session requests get 4xx JSON and change nothing;
//   - no console errors; screenshots into OUT.
//
//   node editor_test.mjs [--node-modules DIR] [--chromium PATH] URL OUT
import fs from 'node:fs';
import path from 'node:path';

import { check, finish, launch, parseArgs } from './harness.mjs';

const args = parseArgs('node editor_test.mjs [--node-modules DIR] [--chromium PATH] URL OUT', (rest) => rest.length === 2);
const [url, out] = args.rest;
fs.mkdirSync(out, { recursive: true });

const idle = (page) => page.waitForFunction(() => window.cohandleEditor && !window.cohandleEditor.busy, null, { timeout: 30000 });
const positions = (page) => page.evaluate(() => window.cohandleEditor.positions());
const same = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);
const differ = (a, b) => a.length === b.length && a.some((x, i) => Math.abs(x - b[i]) > 1e-7);

const browser = await launch(args, { acceptDownloads: true, viewport: { width: 1440, height: 900 } });
const context = browser.context;
try {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.cohandleEditor && (window.cohandleEditor.ready || window.cohandleEditor.errors.length),
                             null, { timeout: 60000 });
  await idle(page);
  const info = await page.evaluate(() => ({ shapes: window.cohandleEditor.info.shapes.length, errors: window.cohandleEditor.errors }));
  check(info.errors.length === 0 && info.shapes > 1, `the page started a session (${info.shapes} models)`);

  // The collection browser: open the second model.
  await page.click('#shapes button[data-shape="1"]');
  await page.waitForFunction(() => window.cohandleEditor.model && window.cohandleEditor.model.shape === 1 && !window.cohandleEditor.busy);
  const model = await page.evaluate(() => window.cohandleEditor.model);
  check(model.handles.length > 0, `model ${model.id} opened with ${model.handles.length} handles`);
  const original = await positions(page);
  check(original.length === 3 * model.vertices, `the page holds its ${model.vertices} vertices`);

  // A handle to drag: the first mode (translate, scale, rotate) in which one has a free DOF,
  // the front-left wheel first.
  const modes = { translate: ['tx', 'ty', 'tz'], scale: ['sx', 'sy', 'sz'], rotate: ['rx', 'ry', 'rz'] };
  const ordered = [...model.handles].sort((a, b) => (b.name === 'wheel-front-left:radial') - (a.name === 'wheel-front-left:radial'));
  let target = null, mode = null;
  for (const m of Object.keys(modes)) {
    target = ordered.find((h) => h.dofs.some((d) => modes[m].includes(d.dof) && d.state !== 'fixed'));
    if (target) {
      mode = m;
      break;
    }
  }
  check(!!target, `a handle with a free DOF to drag exists (${target ? target.name + ', ' + mode : 'none'})`);

  // A click in 3D on a handle picks it.
  const aim = await page.evaluate((c) => window.cohandleEditor.screenPoint(c), target.instances[0].centroid);
  await page.mouse.click(aim.x, aim.y);
  const picked = await page.evaluate(() => window.cohandleEditor.selected);
  check(picked >= 0, `a click in the view picked a handle (${picked >= 0 ? model.handles.find((h) => h.index === picked).name : 'none'})`);

  // The list picks the handle to drag; its manipulator shows only its movable axes.
  await page.click(`#handle-list li[data-handle="${target.index}"]`);
  await page.keyboard.press(mode[0]);
  const axes = await page.evaluate(() => window.cohandleEditor.gizmoAxes());
  const free = modes[mode].map((n) => target.dofs.some((d) => d.dof === n && d.state !== 'fixed'));
  check(axes.mode === mode && axes.x === free[0] && axes.y === free[1] && axes.z === free[2],
        `the ${mode} manipulator of ${target.name} offers x ${axes.x}, y ${axes.y}, z ${axes.z} (its free DOFs)`);
  const axis = free.indexOf(true);
  const dofName = modes[mode][axis];
  // The range bar shows the DOF being dragged.
  await page.click(`#dofs .dof[data-dof="${dofName}"] .name`);
  const barBefore = await page.getAttribute('#range-bar', 'data-value');
  const gaugesBefore = await page.evaluate(() => [...document.querySelectorAll('#gauges li')].map((li) => Number(li.dataset.z)));
  const updateBefore = await page.evaluate(() => window.cohandleEditor.requests);

  // Drag the arrow: press on it, move in steps, release.
  const from = await page.evaluate((a) => window.cohandleEditor.axisPoint(a), axis);
  const centre = await page.evaluate(() => window.cohandleEditor.screenPoint(window.cohandleEditor.pivot()));
  const dx = from.x - centre.x, dy = from.y - centre.y;
  const len = Math.max(Math.hypot(dx, dy), 1e-6);
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let k = 1; k <= 12; k++) {
    await page.mouse.move(from.x + (dx / len) * 3 * k, from.y + (dy / len) * 3 * k);
    await page.waitForTimeout(30);
  }
  await page.mouse.up();
  await idle(page);
  const dragged = await positions(page);
  const after = await page.evaluate(() => ({
    requests: window.cohandleEditor.requests,
    update: window.cohandleEditor.update,
    server: document.getElementById('server-ms').textContent,
    gauges: [...document.querySelectorAll('#gauges li')].map((li) => Number(li.dataset.z)),
    gaugeCount: document.getElementById('gauge-count').textContent,
  }));
  check(after.requests > updateBefore + 1, `the drag sent ${after.requests - updateBefore} edits to the server`);
  check(differ(original, dragged), 'the drag changed the vertices');
  const barAfter = await page.getAttribute('#range-bar', 'data-value');
  const userValue = after.update.values.find((v) => v.handle === target.index);
  check(barAfter !== barBefore && userValue && Math.abs(Number(barAfter) - userValue.values[dofName]) < 1e-9,
        `the range bar moved from ${Number(barBefore).toPrecision(4)} to ${Number(barAfter).toPrecision(4)} (${dofName}, the server's value)`);
  const expectedZ = [...after.update.violations].sort((a, b) => a.untouched - b.untouched).slice(0, 40).map((v) => v.z);
  check(same(after.gauges, expectedZ) && after.gaugeCount.startsWith(`${after.update.violations.length} violated`) &&
        !same(after.gauges, gaugesBefore),
        `the gauges changed (${gaugesBefore.length} before, ${after.gauges.length} after) to the server's ${after.update.violations.length} violated soft constraints`);
  const matrix = await page.evaluate((i) => window.cohandleEditor.handleMatrix(i), target.index);
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  check(matrix && matrix.some((x, i) => Math.abs(x - identity[i]) > 1e-6), `the translucent ${target.name} moved with the edit`);
  check(/server \d/.test(after.server), `the page shows the server's time (${after.server})`);
  await page.screenshot({ path: path.join(out, 'editor.png') });
  await page.locator('#view').screenshot({ path: path.join(out, 'editor-view.png') });
  console.log(`screenshot: ${path.resolve(out, 'editor.png')}`);

  // A DOF's slider (how a cylinder's r and l are set): one mouse drag, many edits, one slider.
  const sliderDof = target.dofs.find((d) => d.state !== 'fixed' && ['r', 'l'].includes(d.dof)) ||
                    target.dofs.find((d) => d.state !== 'fixed' && d.dof !== dofName);
  if (sliderDof) {
    const slider = page.locator(`#dofs .dof[data-dof="${sliderDof.dof}"] input`);
    await slider.evaluate((e) => { e.dataset.mark = 'same'; });
    const box = await slider.boundingBox();
    const geometry = await slider.evaluate((e) => ({ min: Number(e.min), max: Number(e.max), value: Number(e.value) }));
    const x0 = box.x + box.width * (geometry.value - geometry.min) / (geometry.max - geometry.min);
    const requestsBefore = await page.evaluate(() => window.cohandleEditor.requests);
    await page.mouse.move(x0, box.y + box.height / 2);
    await page.mouse.down();
    for (let k = 1; k <= 10; k++) {
      await page.mouse.move(x0 + 3 * k, box.y + box.height / 2);
      await page.waitForTimeout(30);
    }
    await page.mouse.up();
    await idle(page);
    const afterSlider = await page.evaluate((dof) => {
      const e = document.querySelector(`#dofs .dof[data-dof="${dof}"] input`);
      return { requests: window.cohandleEditor.requests, mark: e.dataset.mark, values: window.cohandleEditor.update.values };
    }, sliderDof.dof);
    const mine = afterSlider.values.find((v) => v.handle === target.index);
    // At least the first value and a later one (values that arrive while one is answered are merged).
    check(afterSlider.requests - requestsBefore >= 2 && afterSlider.mark === 'same' && mine &&
          mine.values[sliderDof.dof] > sliderDof.value,
          `dragging the ${sliderDof.dof} slider sent ${afterSlider.requests - requestsBefore} edits and set ${sliderDof.dof} ` +
          `from ${sliderDof.value.toPrecision(4)} to ${mine ? mine.values[sliderDof.dof].toPrecision(4) : '?'}`);
  }

  // A locked DOF: no axis, a disabled slider, and the server refuses it.
  const lockedHandle = model.handles.find((h) => h.dofs.some((d) => d.state === 'fixed'));
  check(!!lockedHandle, 'a handle with a fixed DOF exists');
  const lockedDof = lockedHandle.dofs.find((d) => d.state === 'fixed');
  await page.click(`#handle-list li[data-handle="${lockedHandle.index}"]`);
  const row = page.locator(`#dofs .dof[data-dof="${lockedDof.dof}"]`);
  check((await row.getAttribute('data-locked')) === 'true' && (await row.locator('input').isDisabled()),
        `${lockedHandle.name}: ${lockedDof.dof} is shown locked and its slider is disabled`);
  const lockedMode = { t: 'translate', r: 'rotate', s: 'scale' }[lockedDof.dof[0]];
  if (lockedMode && lockedDof.dof.length === 2) {
    await page.evaluate((m) => window.cohandleEditor.setMode(m), lockedMode);
    const a = await page.evaluate(() => window.cohandleEditor.gizmoAxes());
    check(a[lockedDof.dof[1]] === false, `the ${lockedMode} manipulator has no ${lockedDof.dof[1]} axis`);
  }
  const beforeLocked = await positions(page);
  const valuesBefore = JSON.stringify(await page.evaluate(() => window.cohandleEditor.update.values));
  const session = await page.evaluate(() => window.cohandleEditor.session);
  const refused = await page.request.post(new URL('/api/edit', url).href, {
    data: { session, handle: lockedHandle.index, values: { [lockedDof.dof]: lockedDof.value + 1 } },
  });
  const refusedBody = await refused.json();
  check(refused.status() === 422 && refusedBody.error && /fixed/.test(refusedBody.error.message),
        `the server refuses the locked DOF (${refused.status()}: ${refusedBody.error ? refusedBody.error.message.slice(0, 80) : ''})`);
  const stateAfterRefusal = await (await page.request.post(new URL('/api/state', url).href, { data: { session } })).json();
  await page.evaluate(() => window.cohandleEditor.setMode('translate'));
  check(JSON.stringify(stateAfterRefusal.values) === valuesBefore && same(beforeLocked, await positions(page)),
        'and nothing changed');

  // Constraints off: the same DOF is free to move; back on, locked again.
  await page.selectOption('#constraints', 'off');
  await idle(page);
  check((await row.getAttribute('data-locked')) === 'false' && !(await row.locator('input').isDisabled()),
        `with constraints off ${lockedDof.dof} of ${lockedHandle.name} is movable`);
  await page.selectOption('#constraints', 'on');
  await idle(page);
  check((await row.getAttribute('data-locked')) === 'true', 'with constraints on again it is locked');

  // Safety: malformed, oversized, foreign session, paths.
  const api = (p) => new URL(p, url).href;
  const bad = await page.request.post(api('/api/edit'), { data: '{oops', headers: { 'Content-Type': 'application/json' } });
  check(bad.status() === 400 && (await bad.json()).error, 'malformed JSON gets 400 with a JSON error');
  const big = await page.request.post(api('/api/edit'), { data: 'x'.repeat(2 << 20), headers: { 'Content-Type': 'application/json' } });
  check(big.status() === 413 && (await big.json()).error, 'a 2 MiB body gets 413 with a JSON error');
  const foreign = await page.request.post(api('/api/undo'), { data: { session: '0'.repeat(32) } });
  check(foreign.status() === 404 && (await foreign.json()).error, 'an unknown session gets 404');
  const range = await page.request.post(api('/api/edit'), { data: { session, handle: 99999, values: { tx: 0 } } });
  check(range.status() === 422, 'a handle out of range gets 422');
  const file = await page.request.get(api('/cohandle-editor.js/../../../../etc/passwd'));
  check(file.status() === 404, 'a path outside the page gets 404');
  const stateAfterSafety = await (await page.request.post(api('/api/state'), { data: { session } })).json();
  check(JSON.stringify(stateAfterSafety.values) === valuesBefore, 'none of them changed the session');

  // A semantic parameter of the pipeline (HS19): its slider edits the DOF it is bound to.
  const semantic = page.locator('#semantic .semantic-row[data-name="front-wheel.radius"] input');
  check((await semantic.count()) === 1, 'the pipeline\'s semantic parameter front-wheel.radius has a slider');
  if ((await semantic.count()) === 1) {
    const wheel = model.handles.find((h) => h.name === 'wheel-front-left:radial');
    const rBefore = wheel ? wheel.dofs.find((d) => d.dof === 'r').value : NaN;
    await semantic.evaluate((e) => {
      e.value = '0.5';
      e.dispatchEvent(new Event('input', { bubbles: true }));
      e.dispatchEvent(new Event('change', { bubbles: true }));
    });
    await idle(page);
    const set = await page.evaluate(() => window.cohandleEditor.update.values);
    const entry = wheel && set.find((v) => v.handle === wheel.index);
    check(!!entry && entry.values.r > rBefore,
          `moving the front-wheel.radius slider set wheel-front-left:radial r from ${rBefore.toPrecision(4)} to ` +
          `${entry ? entry.values.r.toPrecision(4) : '?'}`);
  }

  // Co-deformation: the edit drives every other model.
  await page.click('#codeform');
  await page.waitForFunction((n) => document.querySelectorAll('#co-grid .co-card').length === n && !window.cohandleEditor.busy,
                             info.shapes - 1, { timeout: 60000 });
  const deformedCards = await page.locator('#co-grid .co-card[data-deformed="true"]').count();
  check(deformedCards >= 1, `the co-deformation view shows ${info.shapes - 1} models, ${deformedCards} deformed`);
  await page.locator('#co-section').screenshot({ path: path.join(out, 'codeform.png') });
  console.log(`screenshot: ${path.resolve(out, 'codeform.png')}`);

  // Export.
  for (const format of ['obj', 'glb']) {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click(`#export-${format}`)]);
    const saved = path.join(out, download.suggestedFilename());
    await download.saveAs(saved);
    const bytes = fs.readFileSync(saved);
    const ok = format === 'obj' ? /\nv /.test(bytes.toString('utf8', 0, 4096)) : bytes.toString('latin1', 0, 4) === 'glTF';
    check(ok && download.suggestedFilename() === `${model.id}-edited.${format}`, `export ${format}: ${download.suggestedFilename()}, ${bytes.length} bytes`);
  }

  // Undo back to the start restores the original vertices exactly; redo brings the edit back.
  let undos = 0;
  while (await page.isEnabled('#undo') && undos < 50) {
    await page.click('#undo');
    await idle(page);
    undos++;
  }
  check(same(original, await positions(page)), `undo (${undos}x) restored the original vertices exactly`);
  await page.click('#redo');
  await idle(page);
  check(differ(original, await positions(page)), 'redo brought the edit back');
  await page.keyboard.press('Control+z');
  await idle(page);
  check(same(original, await positions(page)), 'Ctrl+Z undid it again');

  check(errors.length === 0, `no console errors${errors.length ? ': ' + errors.join(' | ') : ''}`);
  await page.close();
} finally {
  await browser.close();
}
finish();
