// The report's plots, drawn by Chart.js on canvases: YK14 Fig. 6 (a figure against collection
// size, a line per series), per-edit latency strips, and conditionals as Gaussians (YK14 Fig. 14).
import Chart from 'chart.js/auto';

import { colorForName } from './viewer.js';

Chart.defaults.animation = false;  // drawn once, so a screenshot or a reader sees the final plot
Chart.defaults.font.family = 'system-ui, sans-serif';
Chart.defaults.maintainAspectRatio = false;

// Series colours in order (the Tableau 10 palette), so that neighbouring series differ; past ten,
// a colour from the series' name.
const PALETTE = ['#4e79a7', '#f28e2b', '#e15759', '#76b7b2', '#59a14f', '#edc948', '#b07aa1', '#ff9da7', '#9c755f',
                 '#bab0ac'];

function seriesColor(i, name) {
  return i < PALETTE.length ? PALETTE[i] : `#${colorForName(name).getHexString()}`;
}

function chartBox(parent, title, height = 280) {
  const box = document.createElement('div');
  box.className = 'plot';
  box.style.height = `${height}px`;
  const canvas = document.createElement('canvas');
  canvas.setAttribute('aria-label', title);
  box.appendChild(canvas);
  parent.appendChild(box);
  return canvas;
}

/**
 * Lines of `y` against `x`: series is [{ name, points: [{x, y}] }]. `log` puts y on a log scale.
 */
export function lineChart(parent, { title, xLabel, yLabel, series, log = false }) {
  const canvas = chartBox(parent, title);
  return new Chart(canvas, {
    type: 'line',
    data: {
      datasets: series.map((s, i) => ({
        label: s.name,
        data: s.points,
        borderColor: seriesColor(i, s.name),
        backgroundColor: seriesColor(i, s.name),
        pointRadius: 4,
        tension: 0,
      })),
    },
    options: {
      parsing: false,
      plugins: { title: { display: true, text: title }, legend: { position: 'bottom' } },
      scales: {
        x: { type: 'linear', title: { display: true, text: xLabel } },
        y: { type: log ? 'logarithmic' : 'linear', title: { display: true, text: yLabel } },
      },
    },
  });
}

/**
 * Per-edit values as a strip per group: groups is [{ name, values: [...] }], one column of dots
 * each (spread sideways so equal values stay visible) and a bar at the median.
 */
export function stripChart(parent, { title, yLabel, groups, log = true }) {
  const canvas = chartBox(parent, title, 300);
  const datasets = [];
  groups.forEach((g, i) => {
    const sorted = [...g.values].sort((a, b) => a - b);
    const n = sorted.length;
    const median = n === 0 ? NaN : n % 2 ? sorted[(n - 1) / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    datasets.push({
      type: 'scatter',
      label: `${g.name} (${n} edits)`,
      data: g.values.map((v, k) => ({ x: i + (n > 1 ? 0.5 * (k / (n - 1) - 0.5) : 0), y: v })),
      backgroundColor: `${seriesColor(i, g.name)}aa`,
      borderColor: seriesColor(i, g.name),
      pointRadius: 3.5,
    });
    if (n > 0) {
      datasets.push({
        type: 'line',
        label: `${g.name} median`,
        data: [{ x: i - 0.35, y: median }, { x: i + 0.35, y: median }],
        borderColor: '#222',
        borderWidth: 2,
        pointRadius: 0,
      });
    }
  });
  return new Chart(canvas, {
    type: 'scatter',
    data: { datasets },
    options: {
      parsing: false,
      plugins: {
        title: { display: true, text: title },
        legend: { display: false },  // the x axis names the groups
      },
      scales: {
        x: {
          type: 'linear',
          min: -0.6,
          max: groups.length - 0.4,
          ticks: {
            stepSize: 1,
            callback: (v) => (Number.isInteger(v) && groups[v] ? `${groups[v].name} (${groups[v].values.length})` : ''),
          },
          title: { display: true, text: 'edits per group in brackets; the bar is the median' },
        },
        y: { type: log ? 'logarithmic' : 'linear', title: { display: true, text: yLabel } },
      },
    },
  });
}

function gaussian(mean, sigma, x) {
  const z = (x - mean) / sigma;
  return Math.exp(-0.5 * z * z) / (sigma * Math.sqrt(2 * Math.PI));
}

/**
 * One conditional of the learned model as Gaussians (YK14 Fig. 14): the dependent DOF over the
 * collection, N(mean, std), and given its source, N(mean_dependent, residual_std).
 */
export function conditionalChart(parent, c) {
  const dep = `${c.dependent.name}:${c.dependent.dof}`;
  const src = `${c.source.name}:${c.source.dof}`;
  const title = `#${c.rank + 1}  ${dep} | ${src}`;
  const sigmaC = Math.max(c.residual_std, 1e-12);
  const marginal = c.dependent.std > 0 ? { mean: c.dependent.mean, sigma: c.dependent.std } : null;
  const spread = Math.max(marginal ? marginal.sigma : 0, sigmaC);
  const center = c.mean_dependent;
  const lo = center - 4 * spread, hi = center + 4 * spread;
  const samples = 161;
  const curve = (mean, sigma) => {
    const pts = [];
    for (let i = 0; i < samples; i++) {
      const x = lo + ((hi - lo) * i) / (samples - 1);
      pts.push({ x, y: gaussian(mean, sigma, x) });
    }
    return pts;
  };
  const datasets = [{
    label: `given ${src}: σ ${sigmaC.toPrecision(3)}`,
    data: curve(center, sigmaC),
    borderColor: '#c0392b',
    backgroundColor: '#c0392b33',
    fill: true,
    pointRadius: 0,
  }];
  if (marginal) {
    datasets.push({
      label: `over the collection: σ ${marginal.sigma.toPrecision(3)}`,
      data: curve(marginal.mean, marginal.sigma),
      borderColor: '#2c3e50',
      borderDash: [6, 4],
      pointRadius: 0,
    });
  }
  const canvas = chartBox(parent, title, 240);
  return new Chart(canvas, {
    type: 'line',
    data: { datasets },
    options: {
      parsing: false,
      plugins: {
        title: { display: true, text: [title, `ρ ${c.correlation.toFixed(3)}, slope ${c.slope.toPrecision(3)}, ${c.count} models`] },
        legend: { position: 'bottom' },
      },
      scales: {
        x: { type: 'linear', min: lo, max: hi, title: { display: true, text: dep }, ticks: { maxTicksLimit: 6 } },
        y: { title: { display: true, text: 'density' }, ticks: { maxTicksLimit: 5 } },
      },
    },
  });
}
