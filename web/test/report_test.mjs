// Opens cohandle reports in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core; no browser download) and checks what a reader would see:
//   - no console errors and no uncaught exceptions;
//   - every plot canvas has drawn pixels, at least MIN_PLOTS of them;
//   - every 3D view canvas shows the model (pixels other than the background), at least MIN_VIEWS;
//   - a mouse drag on the first view turns it, and the view linked to it turns too;
// then saves a full-page screenshot.
//
//   node report_test.mjs [--node-modules DIR] [--chromium PATH] REPORT.html:SHOT.png:MIN_PLOTS:MIN_VIEWS ...
//
// Exit 0 when every report passes; prints one line per check and "N passed, N failed" last.
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import { check, finish, launch, parseArgs } from './harness.mjs';

const args = parseArgs('node report_test.mjs [--node-modules DIR] [--chromium PATH] REPORT.html:SHOT.png:MIN_PLOTS:MIN_VIEWS ...',
                       (rest) => rest.length > 0);
const reports = args.rest;

// Pixels of a canvas that differ from its background (the first pixel's colour for a WebGL view,
// transparent or white for a plot), counted in the page.
async function drawnPixels(page, selector, index) {
  return page.evaluate(async ({ selector, index }) => {
    const canvas = document.querySelectorAll(selector)[index];
    const image = new Image();
    image.src = canvas.toDataURL('image/png');
    await image.decode();
    const c = document.createElement('canvas');
    c.width = image.width;
    c.height = image.height;
    const g = c.getContext('2d');
    g.drawImage(image, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const webgl = canvas.closest('.view') !== null;
    const bg = webgl ? [d[0], d[1], d[2], d[3]] : null;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (webgl) {
        if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 24) n++;
      } else if (d[i + 3] > 0 && !(d[i] > 250 && d[i + 1] > 250 && d[i + 2] > 250)) {
        n++;
      }
    }
    return { drawn: n, total: d.length / 4, width: c.width, height: c.height };
  }, { selector, index });
}

const browser = await launch(args, { viewport: { width: 1280, height: 900 } });
const context = browser.context;
try {
  for (const spec of reports) {
    const [file, shot, minPlotsText, minViewsText] = spec.split(':');
    const minPlots = Number(minPlotsText || 0), minViews = Number(minViewsText || 0);
    const name = path.basename(path.dirname(path.resolve(file))) + '/' + path.basename(file);
    const page = await context.newPage();
    const errors = [];
    const requests = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) requests.push(r.url()); });
    await page.goto(pathToFileURL(path.resolve(file)).href);
    await page.waitForFunction(() => window.cohandleReport && (window.cohandleReport.ready || window.cohandleReport.errors.length),
                               null, { timeout: 30000 });
    const state = await page.evaluate(() => ({ ready: window.cohandleReport.ready, errors: window.cohandleReport.errors }));
    check(state.ready && state.errors.length === 0, `${name}: the page was built${state.errors.length ? ': ' + state.errors[0] : ''}`);
    check(requests.length === 0, `${name}: fetched nothing${requests.length ? ' (fetched ' + requests[0] + ')' : ''}`);

    const plots = await page.locator('.plot canvas').count();
    check(plots >= minPlots, `${name}: ${plots} plots (at least ${minPlots})`);
    for (let i = 0; i < plots; i++) {
      const p = await drawnPixels(page, '.plot canvas', i);
      const label = await page.locator('.plot canvas').nth(i).getAttribute('aria-label');
      check(p.drawn > 200, `${name}: plot "${label}" drew ${p.drawn} of ${p.total} pixels`);
    }
    // The sticky navigation bar would cover the element screenshots below.
    await page.addStyleTag({ content: 'nav { position: static !important; }' });
    const views = await page.locator('.view canvas').count();
    check(views >= minViews, `${name}: ${views} 3D views (at least ${minViews})`);
    for (let i = 0; i < views; i++) {
      const p = await drawnPixels(page, '.view canvas', i);
      const label = await page.locator('.view canvas').nth(i).getAttribute('data-view');
      check(p.drawn > 0.01 * p.total, `${name}: view ${label} shows the model on ${p.drawn} of ${p.total} pixels`);
    }
    if (views > 0) {
      // The first edit's views alone, as framed, large enough to judge by eye; then turned.
      const close = shot.replace(/\.png$/, '') + '-view.png';
      await page.locator('.view-card').first().screenshot({ path: close });
      console.log(`screenshot: ${path.resolve(close)}`);
      const view = page.locator('.view canvas').first();
      await view.scrollIntoViewIfNeeded();
      const before = await page.evaluate(() => window.cohandleReport.viewers.map((v) => v.camera.position.toArray()));
      const pixelsBefore = await page.evaluate(() => document.querySelector('.view canvas').toDataURL());
      const box = await view.boundingBox();
      await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
      await page.mouse.down();
      for (let k = 1; k <= 10; k++) await page.mouse.move(box.x + box.width * (0.5 + 0.03 * k), box.y + box.height * (0.5 + 0.01 * k));
      await page.mouse.up();
      const after = await page.evaluate(() => window.cohandleReport.viewers.map((v) => v.camera.position.toArray()));
      const pixelsAfter = await page.evaluate(() => document.querySelector('.view canvas').toDataURL());
      const moved = (a, b) => a.some((x, k) => Math.abs(x - b[k]) > 1e-6);
      check(moved(before[0], after[0]) && pixelsBefore !== pixelsAfter, `${name}: a mouse drag turned the first view`);
      if (views > 1) check(moved(before[1], after[1]), `${name}: the view linked to it turned with it`);
    }
    check(errors.length === 0, `${name}: no console errors${errors.length ? ': ' + errors.join(' | ') : ''}`);
    const plotShot = shot.replace(/\.png$/, '') + '-plots.png';
    await page.locator('#plots').screenshot({ path: plotShot });
    console.log(`screenshot: ${path.resolve(plotShot)}`);
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: shot, fullPage: true });
    console.log(`screenshot: ${path.resolve(shot)}`);

    await page.close();
  }
} finally {
  await browser.close();
}
finish();
