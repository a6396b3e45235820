// slipstep view: draws the slipstep.view/1 document embedded in this page (id slipstep-data).
// Plain script, no libraries, nothing fetched: the page works opened from a file.
//
// Coordinates: the scene's <g id="world"> holds lines in metres, y up, under the transform
// (x, y) -> (x, -k y) (k = 1, or the height exaggeration); the viewBox is in those transformed
// units, so pan and zoom only change the viewBox. Markers and labels (<g id="labels">) are
// drawn untransformed at (x, -k y) so that they keep their size in pixels.
//
// For tests: window.slipstepView exposes the controls (setFrame, stepTo, play, pause,
// setExaggeration) and drawn(), which reads what is drawn back out of the DOM, in metres.
(function () {
  'use strict';
  const SVG = 'http://www.w3.org/2000/svg';
  const D = JSON.parse(document.getElementById('slipstep-data').textContent);
  const F = D.frames;
  const N = F.t.length;
  const isExecution = D.kind === 'execution';
  const l0 = D.slip.l0;

  const $ = (id) => document.getElementById(id);
  const scene = $('scene'), world = $('world'), labels = $('labels');
  const el = (tag, attrs, parent) => {
    const e = document.createElementNS(SVG, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  };
  const fmt = (v, d) => (v === null || v === undefined || !isFinite(v) ? '-' : Number(v).toFixed(d));
  const pct = (v) => (v === null ? '-' : fmt(100 * v, 2));
  const pathD = (pts) => pts.map((p, i) => (i ? 'L' : 'M') + p[0] + ' ' + p[1]).join('');

  // ---- extents and the height exaggeration --------------------------------------------------
  const box = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
  const grow = (x, y) => {
    if (!isFinite(x) || !isFinite(y)) return;
    box.x0 = Math.min(box.x0, x); box.x1 = Math.max(box.x1, x);
    box.y0 = Math.min(box.y0, y); box.y1 = Math.max(box.y1, y);
  };
  D.terrain.profile.forEach((p) => grow(p[0], p[1]));
  D.plan.com.forEach((p) => grow(p[0], p[1]));
  F.links.forEach((ls) => ls.forEach((s) => { grow(s[0], s[1]); grow(s[2], s[3]); }));
  if (!(box.x1 > box.x0)) { box.x1 = box.x0 + 1; }
  if (!(box.y1 > box.y0)) { box.y1 = box.y0 + 1; }
  // Heights stretched so the drawing is at least a fifth as tall as it is wide.
  const exaggerationFactor = (() => {
    const need = 0.2 * (box.x1 - box.x0) / (box.y1 - box.y0);
    for (const f of [2, 3, 5, 10, 20, 50, 100]) if (f >= need) return f;
    return 100;
  })();
  $('exaggeration-factor').textContent = String(exaggerationFactor);
  let k = 1;

  // ---- the view rectangle (in world x and transformed y) -------------------------------------
  let view = null;  // {x, y, w, h} in the scene's user units
  const setView = (v) => {
    view = v;
    scene.setAttribute('viewBox', [v.x, v.y, v.w, v.h].join(' '));
    restyle();
  };
  const fitView = () => {
    const pad = 0.05 * (box.x1 - box.x0);
    const yTop = -k * box.y1, yBot = -k * box.y0;
    const padY = Math.max(0.08 * (yBot - yTop), 0.05 * l0);
    setView({ x: box.x0 - pad, y: yTop - padY, w: box.x1 - box.x0 + 2 * pad, h: yBot - yTop + 2 * padY });
  };
  // Units per screen pixel (preserveAspectRatio meet: the larger of the two ratios).
  const unitsPerPx = () => {
    const r = scene.getBoundingClientRect();
    if (!view || r.width <= 0 || r.height <= 0) return 1;
    return Math.max(view.w / r.width, view.h / r.height);
  };
  const restyle = () => {
    const u = unitsPerPx();
    labels.style.fontSize = (11 * u) + 'px';
    labels.querySelectorAll('circle[data-px]').forEach((c) => c.setAttribute('r', Number(c.dataset.px) * u));
    labels.querySelectorAll('path[data-px]').forEach((p) => {
      const s = Number(p.dataset.px) * u, x = Number(p.dataset.x), y = Number(p.dataset.y);
      p.setAttribute('d', `M${x - s} ${y - s}L${x + s} ${y + s}M${x - s} ${y + s}L${x + s} ${y - s}`);
    });
    labels.querySelectorAll('text[data-dy]').forEach((t) => t.setAttribute('y', Number(t.dataset.y) + Number(t.dataset.dy) * u));
    // Step numbers: each at least 18 px from the last one shown, so none overprints another.
    let last = -Infinity;
    labels.querySelectorAll('text.step-label').forEach((t) => {
      const x = Number(t.getAttribute('x'));
      const show = (x - last) / u >= 18;
      t.style.display = show ? '' : 'none';
      if (show) last = x;
    });
  };
  const marker = (x, y, px, cls) => el('circle', { cx: x, cy: -k * y, r: px, 'data-px': px, class: cls + ' nonscaling' }, labels);
  const cross = (x, y, px, cls) => el('path', { 'data-x': x, 'data-y': -k * y, 'data-px': px, class: cls + ' nonscaling' }, labels);
  const label = (x, y, dyPx, text, cls) => {
    const t = el('text', { x: x, y: -k * y, 'data-y': -k * y, 'data-dy': dyPx, class: cls }, labels);
    t.textContent = text;
    return t;
  };

  // ---- the static drawing: terrain, plan, achieved footholds ---------------------------------
  const profile = D.terrain.profile;
  // The ground between x = a and x = b, as points (vertical steps kept).
  const groundBetween = (a, b) => {
    const pts = [];
    const yAt = (x) => {
      for (let i = 0; i + 1 < profile.length; ++i) {
        const p = profile[i], q = profile[i + 1];
        if (x >= p[0] && x <= q[0] && q[0] > p[0]) return p[1] + (q[1] - p[1]) * (x - p[0]) / (q[0] - p[0]);
      }
      return x <= profile[0][0] ? profile[0][1] : profile[profile.length - 1][1];
    };
    pts.push([a, yAt(a)]);
    for (const p of profile) if (p[0] > a && p[0] < b) pts.push(p);
    pts.push([b, yAt(b)]);
    return pts;
  };
  const drawStatic = () => {
    for (const g of ['terrain', 'plan', 'trail', 'achieved']) $(g).replaceChildren();
    labels.replaceChildren();
    world.setAttribute('transform', `matrix(1 0 0 ${-k} 0 0)`);
    const T = $('terrain');
    if (profile.length >= 2) {
      const bottom = box.y0 - 0.5 * (box.y1 - box.y0) - l0;
      const fill = profile.concat([[profile[profile.length - 1][0], bottom], [profile[0][0], bottom]]);
      el('path', { d: pathD(fill) + 'Z', class: 'ground-fill' }, T);
    }
    for (const poly of D.terrain.obstacles) el('path', { d: pathD(poly) + 'Z', class: 'obstacle nonscaling' }, T);
    for (const a of D.terrain.allowed) el('path', { d: pathD(groundBetween(a[0], a[1])), class: 'stretch allowed nonscaling' }, T);
    for (const f of D.terrain.forbidden)
      el('path', { d: pathD(groundBetween(f.from, f.to)), class: `stretch forbidden forbidden-${f.reason} nonscaling`, 'data-reason': f.reason }, T);
    el('path', { d: pathD(profile), class: 'ground nonscaling' }, T);
    for (const s of D.terrain.labels) {
      const x = 0.5 * (s.from + s.to);
      label(x, groundBetween(x, x)[0][1], -8, s.label, 'stretch-label');
    }
    const P = $('plan');
    if (D.plan.com.length >= 2) el('path', { d: pathD(D.plan.com), class: 'plan-com nonscaling' }, P);
    D.plan.steps.forEach((s, i) => {
      marker(s.foothold[0], s.foothold[1], 3.5, 'foothold').dataset.step = i;
      marker(s.apex[0], s.apex[1], 2.5, 'apex');
      label(s.foothold[0], s.foothold[1], 6, String(i), 'step-label');
    });
    if (isExecution) {
      if (N >= 2) el('path', { d: pathD(F.com), class: 'trail nonscaling' }, $('trail'));
      for (const s of D.execution.steps) {
        if (!s.foothold_achieved) continue;  // the run failed before this step's touch-down
        const bad = !s.within_tolerance || s.forbidden;
        cross(s.foothold_achieved[0], s.foothold_achieved[1], bad ? 6 : 4, 'achieved-foothold' + (bad ? ' bad' : ''))
          .dataset.step = s.index;
      }
    }
    buildRobot();
    restyle();
  };

  // ---- the robot, one frame ------------------------------------------------------------------
  let linkEls = [], soleEls = [], comEl = null;
  const buildRobot = () => {
    const R = $('robot');
    R.replaceChildren();
    const roles = isExecution ? D.robot.links.map((l) => l.role) : ['leg'];
    const n = N ? F.links[0].length : 0;
    linkEls = [];
    for (let i = 0; i < n; ++i) {
      const role = roles[i] || 'body';
      const cls = role === 'left' ? 'link link-left' : role === 'right' ? 'link link-right' : role === 'leg' ? 'link link-leg' : 'link';
      linkEls.push(el('line', { class: cls + ' nonscaling', 'data-role': role }, R));
    }
    soleEls = [];
    for (let i = 0; i < (F.soles.length ? F.soles[0].length : 0); ++i) soleEls.push(el('line', { class: 'sole nonscaling' }, R));
    comEl = el('circle', { id: 'robot-com', 'data-px': 4.5, class: 'nonscaling' }, labels);
    if (frame >= 0) drawFrame(frame);
  };
  const setLine = (e, s) => {
    e.setAttribute('x1', s[0]); e.setAttribute('y1', s[1]);
    e.setAttribute('x2', s[2]); e.setAttribute('y2', s[3]);
  };
  let frame = -1, currentStep = -1;
  const drawFrame = (i) => {
    F.links[i].forEach((s, j) => setLine(linkEls[j], s));
    (F.soles[i] || []).forEach((s, j) => setLine(soleEls[j], s));
    comEl.setAttribute('cx', F.com[i][0]);
    comEl.setAttribute('cy', -k * F.com[i][1]);
    comEl.dataset.y = F.com[i][1];
  };
  const setFrame = (i) => {
    if (!N) return;
    i = Math.max(0, Math.min(N - 1, Math.round(i)));
    frame = i;
    drawFrame(i);
    $('slider').value = String(i);
    $('clock').textContent = `t = ${fmt(F.t[i], 3)} s, step ${F.step[i]}, ${F.phase[i]}`;
    setCurrentStep(F.step[i]);
    if ($('follow').checked && view) {
      const cx = F.com[i][0];
      if (cx < view.x + 0.2 * view.w || cx > view.x + 0.8 * view.w) setView({ x: cx - 0.5 * view.w, y: view.y, w: view.w, h: view.h });
    }
  };

  // ---- playback ------------------------------------------------------------------------------
  let playing = false, wallStart = 0, tStart = 0, raf = 0;
  const frameAtTime = (t) => {  // last frame at or before t
    let lo = 0, hi = N - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (F.t[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  };
  const tick = (now) => {
    if (!playing) return;
    const t = tStart + (now - wallStart) / 1000 * Number($('speed').value);
    const i = frameAtTime(t);
    setFrame(i);
    if (i >= N - 1) { pause(); return; }
    raf = requestAnimationFrame(tick);
  };
  const play = () => {
    if (playing || N < 2) return;
    if (frame >= N - 1) setFrame(0);
    playing = true;
    wallStart = performance.now();
    tStart = F.t[Math.max(frame, 0)];
    $('play').textContent = 'Pause';
    raf = requestAnimationFrame(tick);
  };
  const pause = () => {
    playing = false;
    cancelAnimationFrame(raf);
    $('play').textContent = 'Play';
  };
  const firstFrameOfStep = (s) => {
    for (let i = 0; i < N; ++i) if (F.step[i] >= s) return i;
    return N - 1;
  };
  const stepTo = (s) => {
    pause();
    const last = N ? F.step[N - 1] : 0;
    setFrame(firstFrameOfStep(Math.max(0, Math.min(last, s))));
  };

  // ---- the table and the error plots ---------------------------------------------------------
  const rows = [];
  const buildTable = () => {
    const head = $('steps').tHead, body = $('steps').tBodies[0];
    const cols = isExecution
      ? ['step', 'foothold plan [m]', 'achieved [m]', 'error [% l0]', 'apex plan [m]', 'achieved [m]', 'height err [%]',
         'speed err [%]', 'peak torque', 'note']
      : ['step', 'apex x [m]', 'apex y [m]', 'vx [m/s]', 'foothold x [m]', 'foothold y [m]', 'touch-down [deg]',
         'take-off [deg]', 'l_to [m]', 'stance [s]'];
    const tr = document.createElement('tr');
    for (const c of cols) { const th = document.createElement('th'); th.textContent = c; tr.appendChild(th); }
    head.appendChild(tr);
    const n = isExecution ? D.execution.steps.length : D.plan.steps.length;
    for (let i = 0; i < n; ++i) {
      let cells, cls = '';
      if (isExecution) {
        const s = D.execution.steps[i];
        const tq = s.torque;
        const tqText = !tq ? '-' : tq.limit === null ? `${tq.joint} ${fmt(tq.peak, 1)} N m`
          : `${tq.joint} ${fmt(tq.peak, 1)}/${fmt(tq.limit, 1)} N m (${fmt(100 * tq.ratio, 0)}%)`;
        cells = [String(i), fmt(s.foothold_planned[0], 4), s.foothold_achieved ? fmt(s.foothold_achieved[0], 4) : '-', pct(s.foothold_error_rel_l0),
                 fmt(s.apex_planned[1], 4), s.apex_achieved ? fmt(s.apex_achieved[1], 4) : '-', pct(s.height_error_rel), pct(s.speed_error_rel), tqText,
                 s.forbidden ? 'on forbidden ground' + (s.note ? '; ' + s.note : '') : s.note];
        if (!s.within_tolerance || s.forbidden) cls = 'bad';
        // A failed run stops inside its last step: that step is where it failed.
        if (D.execution.status === 'failed' && i === n - 1) {
          cls += ' bad failed';
          cells[cells.length - 1] = (cells[cells.length - 1] ? cells[cells.length - 1] + '; ' : '') + 'failed: ' + D.execution.message;
        }
        if (D.execution.first_bad_step === i) cls += ' first-bad';
        if (tq && tq.ratio !== null && tq.ratio > 1) cls += ' over-limit';
      } else {
        const s = D.plan.steps[i];
        const deg = (r) => fmt(r * 180 / Math.PI, 2);
        cells = [String(i), fmt(s.apex[0], 4), fmt(s.apex[1], 4), fmt(s.apex[2], 3), fmt(s.foothold[0], 4), fmt(s.foothold[1], 4),
                 deg(s.alpha_td), deg(s.alpha_to), fmt(s.l_to, 4), fmt(s.t_stance, 4)];
      }
      const r = document.createElement('tr');
      r.className = cls.trim();
      r.dataset.step = i;
      cells.forEach((c, j) => {
        const td = document.createElement('td');
        td.textContent = c;
        if (isExecution && j === cells.length - 1) td.className = 'note';
        r.appendChild(td);
      });
      r.addEventListener('click', () => stepTo(i));
      body.appendChild(r);
      rows.push(r);
    }
  };
  let cursorEl = null, errX = null;
  const buildErrors = () => {
    const S = $('errors');
    if (!isExecution) { S.style.display = 'none'; return; }
    const steps = D.execution.steps, tol = D.execution.tolerance;
    const W = 420, H = 220, L = 48, Rm = 10;
    S.setAttribute('viewBox', `0 0 ${W} ${H}`);
    const n = Math.max(steps.length, 1);
    errX = (i) => L + (W - L - Rm) * (n === 1 ? 0.5 : i / (n - 1));
    const panel = (top, height, title, values, limit, cls) => {
      const lim = Math.max(limit * 1.5, ...values.filter((v) => v !== null).map((v) => Math.abs(v)).filter(isFinite));
      const y = (v) => top + height / 2 - (v / lim) * (height / 2);
      el('text', { x: L, y: top - 4, class: 'panel-title' }, S).textContent = title;
      el('line', { x1: L, x2: W - Rm, y1: y(0), y2: y(0), class: 'axis' }, S);
      el('line', { x1: L, x2: L, y1: top, y2: top + height, class: 'axis' }, S);
      for (const v of [limit, -limit]) {
        el('line', { x1: L, x2: W - Rm, y1: y(v), y2: y(v), class: 'tol', 'data-tolerance': v }, S);
        el('text', { x: L - 4, y: y(v) + 3, class: 'tick', 'text-anchor': 'end' }, S).textContent = `${fmt(100 * v, 1)}%`;
      }
      el('path', { d: pathD(values.map((v, i) => [i, v]).filter((p) => p[1] !== null).map((p) => [errX(p[0]), y(p[1])])),
                   class: 'err-line ' + cls }, S);
      values.forEach((v, i) => {
        if (v === null) return;  // not reached
        const bad = !steps[i].within_tolerance || steps[i].forbidden || Math.abs(v) > limit;
        el('circle', { cx: errX(i), cy: y(v), r: bad ? 3.5 : 2.5, class: cls + (bad ? ' err-bad' : ''), 'data-step': i, 'data-value': v }, S);
      });
    };
    panel(18, 80, 'foothold error / l0 (tolerance dashed)', steps.map((s) => s.foothold_error_rel_l0), tol.foothold_rel_l0, 'err-foothold');
    panel(124, 80, 'apex height error (relative)', steps.map((s) => s.height_error_rel), tol.apex_height_rel, 'err-height');
    for (let i = 0; i < steps.length; i += Math.max(1, Math.ceil(steps.length / 12)))
      el('text', { x: errX(i), y: H - 4, class: 'tick', 'text-anchor': 'middle' }, S).textContent = String(i);
    cursorEl = el('line', { x1: 0, x2: 0, y1: 10, y2: H - 14, class: 'cursor' }, S);
  };
  const setCurrentStep = (s) => {
    if (s === currentStep) return;
    currentStep = s;
    rows.forEach((r, i) => r.classList.toggle('current', i === s));
    if (cursorEl && errX) {
      const x = errX(Math.min(s, D.execution.steps.length - 1));
      cursorEl.setAttribute('x1', x); cursorEl.setAttribute('x2', x);
    }
  };

  // ---- legend, header ------------------------------------------------------------------------
  const buildLegend = () => {
    const items = [['allowed footholds', 'var(--allowed)'], ['forbidden', 'var(--forbidden)'], ['planned CoM path', 'var(--plan)']];
    if (isExecution) {
      items.push(['robot CoM path', '#d62728']);
      const roles = new Set(D.robot.links.map((l) => l.role));
      if (roles.has('left')) items.push(['left leg', 'var(--left)']);
      if (roles.has('right')) items.push(['right leg', 'var(--right)']);
      items.push(['achieved foothold (red: out of tolerance or forbidden)', '#202020']);
    } else {
      items.push(['SLIP leg', '#444']);
    }
    for (const [text, colour] of items) {
      const li = document.createElement('li');
      const sw = document.createElement('i');
      sw.style.background = colour;
      li.appendChild(sw);
      li.appendChild(document.createTextNode(text));
      $('legend').appendChild(li);
    }
  };
  $('title').textContent = D.title;
  document.title = D.title;
  if (isExecution) {
    const e = D.execution;
    $('status').textContent = `${e.status} (${e.engine || 'engine ?'}): ${e.message}` +
      (e.first_bad_step !== null ? `; first step out of tolerance: ${e.first_bad_step}` : '');
    $('status').className = e.status;
  } else {
    $('status').textContent = `plan ${D.plan.status}: ${D.plan.steps.length} steps on ${D.terrain.name}`;
  }

  // ---- input ---------------------------------------------------------------------------------
  $('slider').max = String(Math.max(0, N - 1));
  $('slider').addEventListener('input', (ev) => { pause(); setFrame(Number(ev.target.value)); });
  $('play').addEventListener('click', () => (playing ? pause() : play()));
  $('prev-step').addEventListener('click', () => stepTo(F.step[Math.max(frame, 0)] - (frame > firstFrameOfStep(F.step[frame]) ? 0 : 1)));
  $('next-step').addEventListener('click', () => stepTo(F.step[Math.max(frame, 0)] + 1));
  $('fit').addEventListener('click', fitView);
  const setExaggeration = (on) => {
    $('exaggerate').checked = on;
    const centre = view ? { x: view.x + view.w / 2, y: -(view.y + view.h / 2) / k } : null;
    const w = view ? view.w : 0;
    k = on ? exaggerationFactor : 1;
    drawStatic();
    fitView();
    if (centre && w < view.w) setView({ x: centre.x - w / 2, y: -k * centre.y - view.h * w / view.w / 2, w: w, h: view.h * w / view.w });
  };
  $('exaggerate').addEventListener('change', (ev) => setExaggeration(ev.target.checked));
  scene.addEventListener('wheel', (ev) => {
    ev.preventDefault();
    const r = scene.getBoundingClientRect(), u = unitsPerPx();
    // The point under the cursor stays put (meet centres the view box in the element).
    const px = view.x + view.w / 2 + (ev.clientX - r.left - r.width / 2) * u;
    const py = view.y + view.h / 2 + (ev.clientY - r.top - r.height / 2) * u;
    const f = Math.pow(1.0015, ev.deltaY);
    setView({ x: px - (px - view.x) * f, y: py - (py - view.y) * f, w: view.w * f, h: view.h * f });
  }, { passive: false });
  let drag = null;
  scene.addEventListener('pointerdown', (ev) => {
    drag = { x: ev.clientX, y: ev.clientY, view: Object.assign({}, view), u: unitsPerPx() };
    scene.setPointerCapture(ev.pointerId);
    scene.classList.add('dragging');
  });
  scene.addEventListener('pointermove', (ev) => {
    if (!drag) return;
    setView({ x: drag.view.x - (ev.clientX - drag.x) * drag.u, y: drag.view.y - (ev.clientY - drag.y) * drag.u, w: drag.view.w, h: drag.view.h });
  });
  const endDrag = () => { drag = null; scene.classList.remove('dragging'); };
  scene.addEventListener('pointerup', endDrag);
  scene.addEventListener('pointercancel', endDrag);
  document.addEventListener('keydown', (ev) => {
    if (ev.target && ev.target.tagName === 'INPUT' && ev.target.type === 'range' && ev.key.startsWith('Arrow')) return;
    if (ev.key === ' ') { ev.preventDefault(); playing ? pause() : play(); }
    else if (ev.key === 'ArrowRight') $('next-step').click();
    else if (ev.key === 'ArrowLeft') $('prev-step').click();
    else if (ev.key === '0') fitView();
  });
  window.addEventListener('resize', restyle);

  // ---- start ---------------------------------------------------------------------------------
  buildLegend();
  buildTable();
  buildErrors();
  drawStatic();
  fitView();
  setFrame(0);

  const num = (e, a) => Number(e.getAttribute(a));
  window.slipstepView = {
    ready: true,
    kind: D.kind,
    frames: N,
    setFrame: (i) => { pause(); setFrame(i); },
    stepTo: stepTo,
    play: play,
    pause: pause,
    setExaggeration: setExaggeration,
    // What is drawn, read back from the DOM, in metres (y up).
    drawn: () => ({
      frame: frame,
      t: F.t[frame],
      step: F.step[frame],
      playing: playing,
      exaggeration: k,
      view: view ? [view.x, view.y, view.w, view.h] : null,
      com: [num(comEl, 'cx'), -num(comEl, 'cy') / k],
      links: linkEls.map((e) => [num(e, 'x1'), num(e, 'y1'), num(e, 'x2'), num(e, 'y2')]),
      soles: soleEls.map((e) => [num(e, 'x1'), num(e, 'y1'), num(e, 'x2'), num(e, 'y2')]),
      transform: world.getAttribute('transform'),
      currentRow: rows.findIndex((r) => r.classList.contains('current')),
      firstBadRow: rows.findIndex((r) => r.classList.contains('first-bad')),
    }),
  };
})();
