// The ftnav episode replay viewer. Reads the replay file embedded in the page
// (#ftnav-replay-data), inflates one episode at a time with the browser's
// DecompressionStream and draws it into #rp-svg in world coordinates (metres, y up).
// No libraries, no network.
(function () {
  'use strict';
  var root = document.getElementById('ftnav-replay');
  var source = document.getElementById('ftnav-replay-data');
  if (!root || !source) { return; }
  // The SVG namespace, taken from the page's own <svg> (no URL literal in the page).
  var SVGNS = document.getElementById('rp-svg').namespaceURI;
  var data = JSON.parse(source.textContent);
  var $ = function (id) { return document.getElementById(id); };
  var ui = {
    policy: $('rp-policy'), fault: $('rp-fault'), episode: $('rp-episode'),
    prev: $('rp-prev'), play: $('rp-play'), next: $('rp-next'),
    slider: $('rp-slider'), speed: $('rp-speed'), svg: $('rp-svg'),
    world: $('rp-world'), grid: $('rp-grid'), walls: $('rp-walls'),
    trail: $('rp-trail'), cones: $('rp-cones'), robot: $('rp-robot'),
    body: $('rp-body'), heading: $('rp-heading'), contact: $('rp-contact'),
    status: $('rp-status'), readings: $('rp-readings')
  };
  var SENSOR_NAMES = ['right', 'front', 'left'];
  var KIND_NAMES = ['start', 'perception', 'movement'];
  var DEAD_CONE_LENGTH = 0.35;
  var robot = data.robot;
  var state = { group: -1, episode: -1, ep: null, time: 0, playing: false, last: 0, token: 0 };

  function el(name, attrs, parent) {
    var e = document.createElementNS(SVGNS, name);
    for (var k in attrs) { if (Object.prototype.hasOwnProperty.call(attrs, k)) { e.setAttribute(k, attrs[k]); } }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function option(select, value, text) {
    var o = document.createElement('option');
    o.value = String(value);
    o.textContent = text;
    select.appendChild(o);
  }
  function unique(xs) {
    var out = [];
    xs.forEach(function (x) { if (out.indexOf(x) < 0) { out.push(x); } });
    return out;
  }

  // ---- decoding (see codec.rs for the layout) ----
  function inflate(b64) {
    var bin = atob(b64);
    var bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
    return new Response(stream).arrayBuffer();
  }
  var MAGIC = 0x52504c31;
  var MOVE_COLUMNS = 13;
  function decode(buffer) {
    var view = new DataView(buffer);
    var n = buffer.byteLength >> 2;
    var w = function (i) { return view.getInt32(4 * i, true); };
    if (n < 4 || w(0) !== MAGIC) { throw new Error('replay: bad episode header'); }
    var s = w(1), m = w(2), c = w(3);
    if (n !== 4 + 3 * s + MOVE_COLUMNS * m + c) { throw new Error('replay: bad episode length'); }
    var xs = new Float64Array(s), ys = new Float64Array(s), ts = new Float64Array(s);
    var x = 0, y = 0, t = 0, i;
    for (i = 0; i < s; i++) {
      x += w(4 + 2 * i); y += w(5 + 2 * i); t += w(4 + 2 * s + i);
      xs[i] = x * 1e-3; ys[i] = y * 1e-3; ts[i] = t * 1e-4;
    }
    var base = 4 + 3 * s;
    var col = function (k, j) { return w(base + k * m + j); };
    var moves = [];
    var end = 0;
    for (i = 0; i < m; i++) {
      var flags = col(3, i);
      var mv = {
        end: col(0, i), command: [col(1, i), col(2, i)], kind: flags & 3,
        collided: (flags & 4) !== 0,
        working: [(flags & 8) !== 0, (flags & 16) !== 0, (flags & 32) !== 0],
        trueWorking: [(flags & 64) !== 0, (flags & 128) !== 0, (flags & 256) !== 0],
        seconds: col(4, i) * 1e-3, reward: col(5, i) * 1e-3, cells: col(6, i),
        readings: [col(7, i) * 1e-3, col(8, i) * 1e-3, col(9, i) * 1e-3],
        truth: [col(10, i) * 1e-3, col(11, i) * 1e-3, col(12, i) * 1e-3]
      };
      end += mv.seconds;
      mv.until = end;
      moves.push(mv);
    }
    var first = [];
    for (i = 0; i < c; i++) { first.push(w(base + MOVE_COLUMNS * m + i)); }
    // Policy step of each move and the return so far.
    var step = 0, ret = 0;
    moves.forEach(function (mv) {
      if (mv.kind === 2) { step += 1; }
      ret += mv.reward;
      mv.step = step;
      mv.ret = ret;
    });
    return { xs: xs, ys: ys, ts: ts, moves: moves, first: first };
  }

  // ---- the pose at a time ----
  function moveAt(ep, time) {
    // The last move that has finished at `time`.
    var lo = 0, hi = ep.moves.length - 1;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (ep.moves[mid].until <= time + 1e-9) { lo = mid; } else { hi = mid - 1; }
    }
    return lo;
  }
  function poseAt(ep, time) {
    var k = moveAt(ep, time);
    var mv = ep.moves[k];
    var last = mv.end - 1;
    if (k + 1 >= ep.moves.length || time <= mv.until + 1e-9) {
      return [ep.xs[last], ep.ys[last], ep.ts[last], last];
    }
    var next = ep.moves[k + 1];
    var tau = time - mv.until;
    var first = mv.end, stop = next.end - 1;
    var dt = data.sample_seconds;
    var j = Math.min(Math.floor(tau / dt), stop - first);
    var t0 = j * dt;
    var i0 = j === 0 ? last : first + j - 1;
    var i1 = first + j;
    var t1 = i1 === stop ? next.seconds : (j + 1) * dt;
    var f = t1 > t0 ? Math.min(1, Math.max(0, (tau - t0) / (t1 - t0))) : 1;
    return [
      ep.xs[i0] + f * (ep.xs[i1] - ep.xs[i0]),
      ep.ys[i0] + f * (ep.ys[i1] - ep.ys[i0]),
      ep.ts[i0] + f * (ep.ts[i1] - ep.ts[i0]),
      i0
    ];
  }

  // ---- the world ----
  function drawWorld(world) {
    var b = world.bounds, pad = 0.15;
    var w = b[2] - b[0] + 2 * pad, h = b[3] - b[1] + 2 * pad;
    ui.svg.setAttribute('viewBox', (b[0] - pad) + ' ' + (-b[3] - pad) + ' ' + w + ' ' + h);
    ui.world.setAttribute('transform', 'scale(1,-1)');
    ui.walls.textContent = '';
    ui.grid.textContent = '';
    world.walls.forEach(function (s) {
      el('line', { x1: s[0], y1: s[1], x2: s[2], y2: s[3], 'stroke-width': 0.03 }, ui.walls);
    });
    var cols = world.grid[0], rows = world.grid[1];
    var cw = (b[2] - b[0]) / cols, ch = (b[3] - b[1]) / rows;
    for (var r = 0; r < rows; r++) {
      for (var c = 0; c < cols; c++) {
        el('rect', { x: b[0] + c * cw, y: b[1] + r * ch, width: cw, height: ch, 'stroke-width': 0.006 }, ui.grid);
      }
    }
    ui.svg.setAttribute('data-world', world.name);
  }

  function wedge(cx, cy, dir, half, radius) {
    var pts = [cx.toFixed(4) + ',' + cy.toFixed(4)];
    for (var i = 0; i <= 8; i++) {
      var a = dir - half + (2 * half * i) / 8;
      pts.push((cx + radius * Math.cos(a)).toFixed(4) + ',' + (cy + radius * Math.sin(a)).toFixed(4));
    }
    return pts.join(' ');
  }
  function arc(cx, cy, dir, half, radius) {
    var pts = [];
    for (var i = 0; i <= 8; i++) {
      var a = dir - half + (2 * half * i) / 8;
      pts.push((cx + radius * Math.cos(a)).toFixed(4) + ',' + (cy + radius * Math.sin(a)).toFixed(4));
    }
    return pts.join(' ');
  }

  // ---- drawing one instant ----
  function render() {
    var ep = state.ep;
    if (!ep) { return; }
    var k = moveAt(ep, state.time);
    var mv = ep.moves[k];
    var p = poseAt(ep, state.time);
    var x = p[0], y = p[1], th = p[2];
    ui.robot.setAttribute('transform', 'translate(' + x.toFixed(4) + ' ' + y.toFixed(4) + ') rotate(' + (th * 180 / Math.PI).toFixed(3) + ')');
    // Trail: every sample up to the current one, then the current pose.
    var pts = [];
    for (var i = 0; i <= p[3]; i++) { pts.push(ep.xs[i].toFixed(3) + ',' + ep.ys[i].toFixed(3)); }
    pts.push(x.toFixed(3) + ',' + y.toFixed(3));
    ui.trail.setAttribute('points', pts.join(' '));
    // Cones at the pose of the last reading, with its readings.
    var rp = ep.moves[k].end - 1;
    var rx = ep.xs[rp], ry = ep.ys[rp], rt = ep.ts[rp];
    ui.cones.textContent = '';
    for (var s = 0; s < 3; s++) {
      var dir = rt + robot.bearings[s];
      var ax = rx + robot.sensor_mount * Math.cos(dir), ay = ry + robot.sensor_mount * Math.sin(dir);
      var working = mv.working[s];
      var reading = Math.min(mv.readings[s], robot.max_range), truth = Math.min(mv.truth[s], robot.max_range);
      var cls = 'rp-cone';
      var faulty = !mv.trueWorking[s];
      if (!working) { cls += ' dead'; } else if (faulty) { cls += ' missed'; } else if (Math.abs(reading - truth) > 0.02) { cls += ' noisy'; }
      if (working !== !faulty) { cls += ' disagree'; }
      // A dead sensor reads the maximum range: drawn as a short dashed outline instead.
      var shown = working ? reading : Math.min(DEAD_CONE_LENGTH, robot.max_range);
      el('polygon', { 'class': cls, points: wedge(ax, ay, dir, robot.half_angle, shown), 'stroke-width': 0.008, 'data-sensor': SENSOR_NAMES[s] }, ui.cones);
      if (working) {
        el('polyline', { 'class': 'rp-true', points: arc(ax, ay, dir, robot.half_angle, truth), 'stroke-width': 0.014 }, ui.cones);
      }
      if (!working) {
        var d = 0.05;
        el('path', { 'class': 'rp-dead-mark', d: 'M' + (ax - d) + ' ' + (ay - d) + 'L' + (ax + d) + ' ' + (ay + d) + 'M' + (ax - d) + ' ' + (ay + d) + 'L' + (ax + d) + ' ' + (ay - d), 'stroke-width': 0.02 }, ui.cones);
      }
    }
    // Reward grid.
    var cells = ui.grid.children;
    for (var c = 0; c < cells.length; c++) {
      var f = ep.first[c];
      cells[c].setAttribute('class', f >= 0 && f <= k ? 'visited' : '');
    }
    // Collision.
    var collided = mv.collided;
    ui.contact.setAttribute('visibility', collided ? 'visible' : 'hidden');
    if (collided) {
      ui.contact.setAttribute('cx', x.toFixed(4));
      ui.contact.setAttribute('cy', y.toFixed(4));
    }
    root.setAttribute('data-move', String(k));
    root.setAttribute('data-collision', collided ? 'true' : 'false');
    ui.slider.value = String(k);
    // Text.
    var g = data.groups[state.group];
    var kind = KIND_NAMES[mv.kind];
    var steps = ep.moves[ep.moves.length - 1].step;
    var head = 'move ' + k + ' of ' + (ep.moves.length - 1) + ' · policy step ' + mv.step + ' of ' + steps +
      ' · ' + kind + ' · t = ' + state.time.toFixed(1) + ' s';
    ui.status.textContent = '';
    var line = document.createElement('span');
    line.textContent = head + ' · command (' + mv.command[0] + ', ' + mv.command[1] + ') · reward ' +
      mv.reward.toFixed(2) + ' · return ' + mv.ret.toFixed(2) + ' · Σλ ' + mv.cells + ' · ' + g.policy + ' / ' + g.fault + ' ';
    ui.status.appendChild(line);
    if (collided) {
      var badge = document.createElement('span');
      badge.className = 'collision';
      badge.id = 'rp-collision';
      badge.textContent = 'collision';
      ui.status.appendChild(badge);
    }
    ui.readings.textContent = SENSOR_NAMES.map(function (name, i) {
      var flag = mv.working[i] ? '' : 'not trusted, ';
      var fault = mv.trueWorking[i] ? (mv.working[i] ? '' : 'healthy in truth, ') : (mv.working[i] ? 'faulty in truth (not flagged), ' : 'faulty in truth, ');
      return name + ': ' + flag + fault + 'reads ' + mv.readings[i].toFixed(2) + ' m (true ' + mv.truth[i].toFixed(2) + ' m)';
    }).join(' · ');
  }

  // ---- selection ----
  function groupsOf(policy) {
    var out = [];
    data.groups.forEach(function (g, i) { if (g.policy === policy) { out.push(i); } });
    return out;
  }
  function fillFaults() {
    var policy = ui.policy.value;
    var keep = state.group >= 0 ? data.groups[state.group].fault : null;
    ui.fault.textContent = '';
    groupsOf(policy).forEach(function (i) { option(ui.fault, i, data.groups[i].fault); });
    var match = groupsOf(policy).filter(function (i) { return data.groups[i].fault === keep; });
    if (match.length) { ui.fault.value = String(match[0]); }
  }
  function fillEpisodes() {
    var g = data.groups[Number(ui.fault.value)];
    ui.episode.textContent = '';
    g.episodes.forEach(function (e, i) {
      option(ui.episode, i, 'episode ' + e.index + (e.collided ? ' (collided)' : ''));
    });
  }
  function load() {
    var gi = Number(ui.fault.value), ei = Number(ui.episode.value);
    var g = data.groups[gi];
    var e = g.episodes[ei];
    var token = ++state.token;
    root.setAttribute('data-state', 'loading');
    pause();
    return inflate(e.data).then(function (buffer) {
      if (token !== state.token) { return; }
      var ep = decode(buffer);
      state.group = gi;
      state.episode = ei;
      state.ep = ep;
      state.time = 0;
      drawWorld(data.worlds[g.world]);
      ui.slider.max = String(ep.moves.length - 1);
      root.setAttribute('data-policy', g.policy);
      root.setAttribute('data-fault', g.fault);
      root.setAttribute('data-episode', String(e.index));
      render();
      root.setAttribute('data-state', 'ready');
    }).catch(function (err) {
      root.setAttribute('data-state', 'error');
      ui.status.textContent = 'cannot read this episode: ' + err.message;
      throw err;
    });
  }

  // ---- time ----
  function seekMove(k) {
    var ep = state.ep;
    if (!ep) { return; }
    k = Math.max(0, Math.min(ep.moves.length - 1, k));
    state.time = ep.moves[k].until;
    render();
  }
  function frame(now) {
    if (!state.playing) { return; }
    var ep = state.ep;
    var end = ep.moves[ep.moves.length - 1].until;
    state.time = Math.min(end, state.time + ((now - state.last) / 1000) * Number(ui.speed.value));
    state.last = now;
    render();
    if (state.time >= end) { pause(); return; }
    window.requestAnimationFrame(frame);
  }
  function play() {
    var ep = state.ep;
    if (!ep || state.playing) { return; }
    if (state.time >= ep.moves[ep.moves.length - 1].until) { state.time = 0; }
    state.playing = true;
    ui.play.textContent = 'pause';
    state.last = performance.now();
    window.requestAnimationFrame(frame);
  }
  function pause() {
    state.playing = false;
    ui.play.textContent = 'play';
  }

  // ---- wiring ----
  unique(data.groups.map(function (g) { return g.policy; })).forEach(function (p) { option(ui.policy, p, p); });
  ui.body.setAttribute('r', robot.radius);
  ui.body.setAttribute('stroke-width', 0.01);
  ui.heading.setAttribute('x2', robot.radius);
  ui.heading.setAttribute('stroke-width', 0.018);
  ui.contact.setAttribute('r', robot.radius + 0.05);
  ui.contact.setAttribute('stroke-width', 0.025);
  ui.trail.setAttribute('stroke-width', 0.015);
  ui.policy.addEventListener('change', function () { fillFaults(); fillEpisodes(); load(); });
  ui.fault.addEventListener('change', function () { fillEpisodes(); load(); });
  ui.episode.addEventListener('change', function () { load(); });
  ui.slider.addEventListener('input', function () { pause(); seekMove(Number(ui.slider.value)); });
  ui.prev.addEventListener('click', function () { if (state.ep) { pause(); seekMove(moveAt(state.ep, state.time - 1e-6)); } });
  ui.next.addEventListener('click', function () { if (state.ep) { pause(); seekMove(moveAt(state.ep, state.time) + 1); } });
  ui.play.addEventListener('click', function () { if (state.playing) { pause(); } else { play(); } });
  root.addEventListener('keydown', function (ev) {
    // The pickers and the slider handle their own keys.
    if (!state.ep || ev.target.tagName === 'SELECT' || ev.target.tagName === 'INPUT') { return; }
    var k = moveAt(state.ep, state.time);
    if (ev.key === 'ArrowRight') { pause(); seekMove(k + 1); } else if (ev.key === 'ArrowLeft') { pause(); seekMove(state.time > state.ep.moves[k].until + 1e-9 ? k : k - 1); } else if (ev.key === ' ') { if (state.playing) { pause(); } else { play(); } } else if (ev.key === 'Home') { pause(); seekMove(0); } else if (ev.key === 'End') { pause(); seekMove(state.ep.moves.length - 1); } else { return; }
    ev.preventDefault();
  });
  // Links elsewhere in the page (a.replay-link, with data-replay-policy, -fault and
  // -episode: the episode's position in its group) open that episode here.
  function show(policy, fault, episode) {
    var gi = -1;
    data.groups.forEach(function (g, i) { if (g.policy === policy && g.fault === fault) { gi = i; } });
    if (gi < 0 || !data.groups[gi].episodes[episode]) { return false; }
    ui.policy.value = policy;
    fillFaults();
    ui.fault.value = String(gi);
    fillEpisodes();
    ui.episode.value = String(episode);
    load();
    return true;
  }
  document.addEventListener('click', function (ev) {
    var a = ev.target && ev.target.closest ? ev.target.closest('a.replay-link') : null;
    if (!a) { return; }
    if (show(a.getAttribute('data-replay-policy'), a.getAttribute('data-replay-fault'),
      Number(a.getAttribute('data-replay-episode')))) {
      ev.preventDefault();
      root.scrollIntoView({ block: 'start' });
      root.focus({ preventScroll: true });
    }
  });
  if (!data.groups.length) {
    ui.status.textContent = 'no recorded episodes';
    root.setAttribute('data-state', 'empty');
    return;
  }
  fillFaults();
  fillEpisodes();
  load();
}());
