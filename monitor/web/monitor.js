// forge-monitor's page: reads the server-sent events of /events (monitor/monitor_view.hpp: SI
// units, keys named with them) and draws them. Loads in kN, strokes in mm, temperatures in C.
'use strict';

const KELVIN_OFFSET = 273.15;

// What the page holds; an update replaces or extends it (window.forgeMonitor for debugging).
const view = {
  current: { serial: -1, stroke: 0, points: [] },
  previous: { serial: -1, stroke: 0, points: [] },
  prediction: null,
  field: null,
  status: null,
  timing: null,
  health: null,
  alarms: [],
  updates: 0,
  streamOpen: false,
};
window.forgeMonitor = view;

const $ = (id) => document.getElementById(id);
const finite = (x) => typeof x === 'number' && Number.isFinite(x);
const fixed = (x, digits) => (finite(x) ? x.toFixed(digits) : '\u2013');
// Loads to 10 N; a load that rounds to zero shows as 0.00, not -0.00.
const kN = (newtons) => (finite(newtons) ? `${(Math.round(newtons / 10) / 100 + 0).toFixed(2)} kN`
  : '\u2013');

// ---- load chart ----------------------------------------------------------------------------

const COLOURS = { measured: '#1f5fa8', predicted: '#c62828', residual: '#2e7d32' };

function makeLoadChart() {
  const line = (label, colour, extra) => Object.assign({
    label, data: [], borderColor: colour, backgroundColor: colour, showLine: true,
    pointRadius: 0, borderWidth: 2.5, spanGaps: false,
  }, extra);
  // The previous stroke wide and pale behind this one, so that it shows where they coincide.
  const previous = { borderWidth: 7, order: 1 };
  return new Chart($('load-chart'), {
    type: 'scatter',
    data: {
      datasets: [
        line('measured, this stroke', COLOURS.measured),
        line('predicted, this stroke', COLOURS.predicted),
        line('measured, previous stroke', 'rgba(31, 95, 168, 0.22)', previous),
        line('predicted, previous stroke', 'rgba(198, 40, 40, 0.22)', previous),
        line('residual (measured \u2212 predicted), this stroke', COLOURS.residual,
             { yAxisID: 'residual', borderWidth: 1.5 }),
      ],
    },
    options: {
      animation: false,
      parsing: false,
      normalized: true,
      responsive: true,
      maintainAspectRatio: false,
      scales: {
        x: { type: 'linear', title: { display: true, text: 'stroke [mm]' } },
        y: { title: { display: true, text: 'load [kN]' }, beginAtZero: true },
        residual: {
          position: 'right',
          title: { display: true, text: 'residual [kN]', color: COLOURS.residual },
          grid: { drawOnChartArea: false },
          ticks: { color: COLOURS.residual },
        },
      },
      plugins: { legend: { position: 'bottom', labels: { boxWidth: 24 } } },
    },
  });
}

const loadChart = makeLoadChart();

const toXY = (points, column) =>
  points.map((p) => ({ x: p[0] * 1000, y: finite(p[column]) ? p[column] / 1000 : NaN }));

function setSeries(datasetIndices, points) {
  const [measured, predicted, residual] = datasetIndices;
  const sets = loadChart.data.datasets;
  sets[measured].data = toXY(points, 1);
  sets[predicted].data = toXY(points, 2);
  if (residual !== undefined) sets[residual].data = toXY(points, 3);
}

function appendSeries(points) {
  const sets = loadChart.data.datasets;
  for (const [index, column] of [[0, 1], [1, 2], [4, 3]]) {
    for (const p of toXY(points, column)) sets[index].data.push(p);
  }
}

// The residual axis symmetric about zero (a residual reads as above or below the model).
function centreResidualAxis() {
  let largest = 0;
  for (const p of view.current.points) {
    if (finite(p[3])) largest = Math.max(largest, Math.abs(p[3]) / 1000);
  }
  const half = largest > 0 ? 1.1 * largest : 1;
  loadChart.options.scales.residual.min = -half;
  loadChart.options.scales.residual.max = half;
}

// ---- colour maps ---------------------------------------------------------------------------

// Perceptually uniform palettes (viridis for strain, inferno for temperature), ten stops each.
const VIRIDIS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779',
  '#6ece58', '#b5de2b', '#fde725'];
const INFERNO = ['#000004', '#1b0c41', '#4a0c6b', '#781c6d', '#a52c60', '#cf4446', '#ed6925',
  '#fb9b06', '#f7d13d', '#fcffa4'];

const rgb = (hex) => [1, 3, 5].map((k) => parseInt(hex.slice(k, k + 2), 16));
const PALETTES = { strain: VIRIDIS.map(rgb), temperature: INFERNO.map(rgb) };

function colourAt(palette, t) {
  const u = Math.min(Math.max(t, 0), 1) * (palette.length - 1);
  const k = Math.min(Math.floor(u), palette.length - 2);
  const f = u - k;
  return palette[k].map((c, i) => Math.round(c + f * (palette[k + 1][i] - c)));
}

// The range of the finite values; a flat field gets +-0.5 around its value.
function rangeOf(values, floorAtZero) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (!finite(v)) continue;
    lo = Math.min(lo, v);
    hi = Math.max(hi, v);
  }
  if (!finite(lo)) return null;
  if (floorAtZero) lo = Math.min(lo, 0);
  if (hi - lo < 1e-9) return [lo - 0.5, hi + 0.5];
  return [lo, hi];
}

// Draws the billet's section mirrored about the axis: grid point [i][j] (value i * nz + j) is
// a cell of dr x dz around (r_i, z_j); points outside the billet (null: NaN) stay blank.
function drawMap(canvas, field, values, palette, range) {
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const { nr, nz } = field;
  const columns = 2 * nr - 1;
  const image = new ImageData(columns, nz);
  for (let c = 0; c < columns; c++) {
    const i = Math.abs(c - (nr - 1));
    for (let j = 0; j < nz; j++) {
      const v = values[i * nz + j];
      if (!finite(v)) continue;
      const [r, g, b] = colourAt(palette, (v - range[0]) / (range[1] - range[0]));
      const k = 4 * ((nz - 1 - j) * columns + c);
      image.data.set([r, g, b, 255], k);
    }
  }
  const grid = new OffscreenCanvas(columns, nz);
  grid.getContext('2d').putImageData(image, 0, 0);
  const margin = 28;
  const widthM = columns * field.dr_m;
  const heightM = nz * field.dz_m;
  const scale = Math.min((canvas.width - margin) / widthM, (canvas.height - margin) / heightM);
  const w = widthM * scale;
  const h = heightM * scale;
  const x0 = (canvas.width - w) / 2;
  const y0 = canvas.height - margin - h;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(grid, x0, y0, w, h);
  ctx.strokeStyle = '#9aa3ab';
  ctx.strokeRect(x0, y0, w, h);
  ctx.setLineDash([4, 4]);
  ctx.beginPath();
  ctx.moveTo(x0 + w / 2, y0);
  ctx.lineTo(x0 + w / 2, y0 + h);
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.fillStyle = '#444';
  ctx.font = '12px sans-serif';
  const rMax = (nr - 1) * field.dr_m * 1000;
  ctx.textAlign = 'left';
  ctx.fillText(`\u2212${rMax.toFixed(1)}`, x0, y0 + h + 14);
  ctx.textAlign = 'right';
  ctx.fillText(`${rMax.toFixed(1)} r [mm]`, x0 + w, y0 + h + 14);
  ctx.textAlign = 'center';
  ctx.fillText('axis', x0 + w / 2, y0 + h + 14);
  ctx.textAlign = 'left';
  ctx.fillText(`z ${((nz - 1) * field.dz_m * 1000).toFixed(1)} mm`, x0 + 3, y0 - 4);
}

function drawBar(canvas, palette, range, digits, unit) {
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const top = 12;
  const bottom = canvas.height - 28;
  for (let y = top; y <= bottom; y++) {
    const [r, g, b] = colourAt(palette, (bottom - y) / (bottom - top));
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(0, y, 14, 1);
  }
  ctx.fillStyle = '#333';
  ctx.font = '12px sans-serif';
  ctx.textAlign = 'left';
  for (const f of [0, 0.5, 1]) {
    const y = bottom - f * (bottom - top);
    ctx.fillText((range[0] + f * (range[1] - range[0])).toFixed(digits), 18, y + 4);
  }
  ctx.fillText(unit, 18, bottom + 20);
}

function renderField() {
  const f = view.field;
  if (!f) return;
  const strainRange = rangeOf(f.plastic_strain, true);
  const temperatureC = f.temperature_K.map((t) => (finite(t) ? t - KELVIN_OFFSET : t));
  const temperatureRange = rangeOf(temperatureC, false);
  if (strainRange) {
    drawMap($('strain-map'), f, f.plastic_strain, PALETTES.strain, strainRange);
    drawBar($('strain-bar'), PALETTES.strain, strainRange, 3, '[\u2013]');
  }
  if (temperatureRange) {
    drawMap($('temperature-map'), f, temperatureC, PALETTES.temperature, temperatureRange);
    drawBar($('temperature-bar'), PALETTES.temperature, temperatureRange, 1, '[\u00b0C]');
  }
  $('field-time').textContent = `stroke ${f.stroke}, press time ${(f.utime * 1e-6).toFixed(2)} s`;
}

// ---- readouts, health, alarms --------------------------------------------------------------

function setText(id, text, bad) {
  const el = $(id);
  el.textContent = text;
  if (bad !== undefined) el.classList.toggle('bad', bad);
}

function renderPrediction() {
  const p = view.prediction;
  if (!p) return;
  const load = $('predicted-load');
  load.textContent = kN(p.predicted_load_N);
  // The exact value (the shortest decimal that reads back as the same double) for machines.
  load.dataset.loadN = String(p.predicted_load_N);
  setText('measured-load', kN(p.measured_load_N));
  setText('load-residual', kN(p.load_residual_N));
  setText('stroke-mm', finite(p.stroke_m) ? `${(p.stroke_m * 1000).toFixed(2)} mm` : '\u2013');
  setText('press-time', `${(p.utime * 1e-6).toFixed(2)} s`);
  setText('solver-status', p.solver_status, p.solver_status !== 'OK');
  setText('lag', `${fixed(p.lag_s, 3)} s`, p.solver_status === 'BEHIND');
  const t = p.predicted_billet_temperature_K;
  setText('billet-temperature', finite(t) ? `${(t - KELVIN_OFFSET).toFixed(1)} \u00b0C` : '\u2013');
  setText('strains', `${fixed(p.true_strain, 3)} / ${fixed(p.mean_plastic_strain, 3)} / ` +
    `${fixed(p.max_plastic_strain, 3)}`);
}

const STATE_CLASS = {
  FORMING: 'ok', CONTACT: 'ok', APPROACH: 'ok', RETRACTION: 'ok', WAITING: '',
  STARTING: '', STALE: 'alarm', STOPPED: 'alarm',
};

function renderStatus() {
  const s = view.status;
  if (!s) return;
  const badge = $('twin-state');
  badge.textContent = s.state;
  badge.className = `badge ${STATE_CLASS[s.state] || 'warn'}`;
  setText('stroke-number', String(s.stroke));
  setText('accepted', `${s.received} / ${s.accepted}`);
  for (const [reason, count] of Object.entries(s.rejected)) {
    setText(`rejected-${reason}`, String(count), count > 0);
  }
  for (const [reason, count] of Object.entries(s.dropped)) {
    setText(`dropped-${reason}`, String(count), count > 0);
  }
  setText('gaps', `${s.sequence_gaps} / ${s.stale_events}`);
  setText('last-error', s.last_error || '\u2013');
}

function renderTiming() {
  const t = view.timing;
  if (!t) return;
  const rtf = t.real_time_factor;
  setText('real-time-factor',
          rtf > 0 ? `${rtf.toFixed(1)}\u00d7 faster than the press` : 'idle', rtf > 0 && rtf < 1);
  setText('max-cycle', `${(t.max_cycle_s * 1000).toFixed(2)} ms (${t.cycles} cycles)`);
  setText('measurements-lost', String(t.measurements_lost), t.measurements_lost > 0);
}

function renderHealth() {
  const h = view.health;
  if (!h) return;
  const since = h.since_last_message_s;
  setText('last-message', since === null ? 'none yet' : `${since.toFixed(1)} s ago`,
          !h.connected);
  setText('restarts', String(h.restarts));
  const connection = $('connection');
  const banner = $('banner');
  if (!view.streamOpen) {
    connection.textContent = 'monitor unreachable, retrying';
    connection.className = 'badge alarm';
  } else if (h.connected) {
    connection.textContent = 'live';
    connection.className = 'badge ok';
  } else {
    connection.textContent = since === null ? 'waiting for the twin' : 'no messages';
    connection.className = since === null ? 'badge warn' : 'badge alarm';
  }
  const stopped = view.streamOpen && since !== null && !h.connected;
  banner.hidden = !stopped;
  if (stopped) {
    banner.textContent = `No message from the twin for ${since.toFixed(0)} s: it has stopped or ` +
      'the network is down. The values shown are the last ones received.';
  }
}

function renderAlarms() {
  const list = $('alarms');
  list.replaceChildren(...view.alarms.map((a) => {
    const li = document.createElement('li');
    li.className = a.level;
    li.textContent = a.text;
    return li;
  }));
}

// ---- the event stream ----------------------------------------------------------------------

function apply(u) {
  let chartChanged = false;
  if (u.current) {
    if (u.current.reset) {
      view.current = u.current;
      setSeries([0, 1, 4], u.current.points);
    } else {
      for (const p of u.current.points) view.current.points.push(p);
      appendSeries(u.current.points);
    }
    chartChanged = true;
  }
  if (u.previous) {
    view.previous = u.previous;
    setSeries([2, 3], u.previous.points);
    chartChanged = true;
  }
  if (chartChanged) {
    centreResidualAxis();
    loadChart.update('none');
  }
  if (u.prediction) { view.prediction = u.prediction; renderPrediction(); }
  if (u.status) { view.status = u.status; renderStatus(); }
  if (u.timing) { view.timing = u.timing; renderTiming(); }
  if (u.field) { view.field = u.field; renderField(); }
  view.health = u.health;
  view.alarms = u.alarms;
  renderHealth();
  renderAlarms();
  view.updates += 1;
  $('update-count').textContent = String(view.updates);
}

function connect() {
  const events = new EventSource('/events');
  events.onopen = () => { view.streamOpen = true; };
  events.addEventListener('update', (e) => {
    view.streamOpen = true;
    apply(JSON.parse(e.data));
  });
  // EventSource reconnects by itself; the first update after that holds everything again.
  events.onerror = () => {
    view.streamOpen = false;
    renderHealth();
  };
}

connect();
