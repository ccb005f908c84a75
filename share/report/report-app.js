// pdwcam report: draws the data pdwcam embedded in this page (script#pdw-data) with three.js
// (r111, embedded above). No network. ASCII only (non-ASCII characters as \u escapes): the
// build embeds this file in pieces.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('pdw-data').textContent);
  var api = { ready: false, errors: [] };
  window.pdwReport = api;

  function $(id) { return document.getElementById(id); }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function fixed(v, d) { return Number(v).toFixed(d); }
  function duration(s) {
    s = Math.round(s);
    var h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
    if (h > 0) return h + 'h ' + m + 'm ' + r + 's';
    if (m > 0) return m + 'm ' + r + 's';
    return r + 's';
  }
  function decode(b64, Type) {
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }
  // Perceptually ordered colour map (viridis, 5 stops) for displacement.
  var VIRIDIS = [[0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551],
                 [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];
  function viridis(t) {
    t = Math.min(1, Math.max(0, t)) * (VIRIDIS.length - 1);
    var i = Math.min(VIRIDIS.length - 2, Math.floor(t)), f = t - i, a = VIRIDIS[i], b = VIRIDIS[i + 1];
    return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
  }
  function cssColour(c) {
    return 'rgb(' + Math.round(255 * c[0]) + ',' + Math.round(255 * c[1]) + ',' + Math.round(255 * c[2]) + ')';
  }

  // A three.js view on a canvas, rendered on demand (no animation loop).
  function View(container, options) {
    var self = this;
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0xfbfbfc, 1);
    container.insertBefore(this.renderer.domElement, container.firstChild);
    this.scene = new THREE.Scene();
    this.root = new THREE.Group(); // z exaggeration scales this
    this.scene.add(this.root);
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.8));
    var sun = new THREE.DirectionalLight(0xffffff, 0.5);
    sun.position.set(1, -1, 2);
    this.scene.add(sun);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.1, 1e5);
    this.camera.up.set(0, 0, 1);
    this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
    this.controls.screenSpacePanning = true;
    this.controls.addEventListener('change', function () { self.render(); });
    window.addEventListener('resize', function () { self.resize(); });
    this.resize();
  }
  View.prototype.resize = function () {
    var w = this.container.clientWidth || 800, h = this.container.clientHeight || 560;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  };
  View.prototype.frame = function (box) { // box: [xmin, ymin, zmin, xmax, ymax, zmax]
    var cx = (box[0] + box[3]) / 2, cy = (box[1] + box[4]) / 2, cz = (box[2] + box[5]) / 2;
    var size = Math.max(box[3] - box[0], box[4] - box[1], 1);
    this.size = size;
    this.camera.near = size / 1000;
    this.camera.far = size * 100;
    this.camera.position.set(cx, cy - 1.1 * size, cz + 1.0 * size);
    this.camera.updateProjectionMatrix();
    this.controls.target.set(cx, cy, cz);
    this.controls.update();
    this.render();
  };
  View.prototype.render = function () { this.renderer.render(this.scene, this.camera); };
  // Pixels that differ from the background, counted on the drawn frame (tests use this).
  View.prototype.drawnPixels = function () {
    this.render();
    var gl = this.renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var n = 0;
    for (var i = 0; i < px.length; i += 4)
      if (Math.abs(px[i] - 0xfb) + Math.abs(px[i + 1] - 0xfb) + Math.abs(px[i + 2] - 0xfc) > 24) ++n;
    return { drawn: n, total: w * h };
  };
  View.prototype.screenOf = function (p) { // a point of root's local space -> client pixels
    var v = new THREE.Vector3(p[0], p[1], p[2]).applyMatrix4(this.root.matrixWorld).project(this.camera);
    var r = this.renderer.domElement.getBoundingClientRect();
    return { x: r.left + (v.x + 1) / 2 * r.width, y: r.top + (1 - v.y) / 2 * r.height };
  };
  function lineSegments(positions, colours, opacity) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    g.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    var m = new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors, transparent: opacity < 1, opacity: opacity });
    return new THREE.LineSegments(g, m);
  }
  function rect(x0, y0, x1, y1, z, colour) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(
      [x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z]), 3));
    return new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: colour }));
  }
  function points(xyz, colours, size) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(xyz), 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(colours), 3));
    return new THREE.Points(g, new THREE.PointsMaterial({ size: size, sizeAttenuation: false, vertexColors: THREE.VertexColors }));
  }
  function hexToRgb(h) {
    var v = parseInt(h.slice(1), 16);
    return [(v >> 16 & 255) / 255, (v >> 8 & 255) / 255, (v & 255) / 255];
  }

  // ---- the toolpath in 3D ----
  function toolpathView() {
    var tp = data.toolpath;
    var P = decode(tp.positions, Float32Array), R = decode(tp.roles, Uint8Array), T = decode(tp.times, Float32Array);
    var n = R.length, travel = tp.roles_named.indexOf('Travel');
    var roleRgb = tp.role_colours.map(hexToRgb);
    var view = new View($('tp-view'));
    api.toolpath = view;
    // Extrusion and travel as two line sets, each in print order; the scrubber shows the moves
    // before its position by each set's draw range.
    var count = [0, 0], order = [[], []];
    for (var i = 0; i < n; ++i) order[R[i] === travel ? 1 : 0].push(i);
    var sets = order.map(function (idx, which) {
      var pos = new Float32Array(6 * idx.length), col = new Float32Array(6 * idx.length);
      for (var k = 0; k < idx.length; ++k) {
        var m = idx[k], c = roleRgb[R[m]];
        for (var a = 0; a < 3; ++a) {
          pos[6 * k + a] = P[3 * m + a];
          pos[6 * k + 3 + a] = P[3 * (m + 1) + a];
          col[6 * k + a] = col[6 * k + 3 + a] = c[a];
        }
      }
      var ls = lineSegments(pos, col, which === 1 ? 0.45 : 1);
      view.root.add(ls);
      return ls;
    });
    var bed = tp.bed;
    view.root.add(rect(bed[0], bed[1], bed[2], bed[3], 0, 0x888888));
    var grid = [];
    for (var gx = Math.ceil(bed[0] / 10) * 10; gx <= bed[2]; gx += 10) grid.push(gx, bed[1], 0, gx, bed[3], 0);
    for (var gy = Math.ceil(bed[1] / 10) * 10; gy <= bed[3]; gy += 10) grid.push(bed[0], gy, 0, bed[2], gy, 0);
    var gg = new THREE.BufferGeometry();
    gg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(grid), 3));
    view.root.add(new THREE.LineSegments(gg, new THREE.LineBasicMaterial({ color: 0xe6e6e6 })));
    // The nozzle at the scrubber's position.
    var nozzle = new THREE.Mesh(new THREE.ConeBufferGeometry(0.6, 1.6, 16),
      new THREE.MeshLambertMaterial({ color: 0xd04040 }));
    nozzle.rotation.x = -Math.PI / 2;
    view.root.add(nozzle);
    // Crossings: points at the top of what is printed there; click for details.
    var xs = data.crossings, cxyz = [], ccol = [];
    xs.forEach(function (c) {
      cxyz.push(c.bed_mm[0], c.bed_mm[1], c.top_z_mm);
      var rgb = hexToRgb(c.type === 'fused' ? '#1f5fbf' : '#f08000');
      ccol.push(rgb[0], rgb[1], rgb[2]);
    });
    var marks = points(cxyz, ccol, 7);
    view.root.add(marks);
    var picked = new THREE.Mesh(new THREE.SphereBufferGeometry(0.7, 16, 12),
      new THREE.MeshLambertMaterial({ color: 0x000000, transparent: true, opacity: 0.35 }));
    picked.visible = false;
    view.root.add(picked);
    var b = tp.bounds;
    view.frame([b[0], b[1], 0, b[3], b[4], b[5]]);

    var scrub = $('tp-scrub'), label = $('tp-scrub-label'), showTravel = $('tp-travel'), zsel = $('tp-z');
    scrub.max = String(n);
    scrub.value = String(n);
    function lowerBound(arr, v) { var lo = 0, hi = arr.length; while (lo < hi) { var mid = (lo + hi) >> 1; if (arr[mid] < v) lo = mid + 1; else hi = mid; } return lo; }
    function pathAt(k) {
      var ps = tp.paths, lo = 0, hi = ps.length - 1, best = -1;
      while (lo <= hi) { var mid = (lo + hi) >> 1; if (ps[mid].first <= k) { best = mid; lo = mid + 1; } else hi = mid - 1; }
      return best >= 0 && k < ps[best].end ? ps[best] : null;
    }
    function update() {
      var k = Number(scrub.value);
      for (var w = 0; w < 2; ++w) {
        count[w] = lowerBound(order[w], k);
        sets[w].geometry.setDrawRange(0, 2 * count[w]);
      }
      sets[1].visible = showTravel.checked;
      var p = [P[3 * k], P[3 * k + 1], P[3 * k + 2]];
      nozzle.position.set(p[0], p[1], p[2] + 0.8 / view.root.scale.z);
      nozzle.scale.set(1, 1, 1 / view.root.scale.z);
      var t = k > 0 ? T[k - 1] : 0, total = n > 0 ? T[n - 1] : 0;
      var path = k > 0 ? pathAt(k - 1) : null;
      label.textContent = duration(t) + ' of ' + duration(total) + ' \u00b7 move ' + k + ' of ' + n +
        (k > 0 ? ' \u00b7 ' + tp.roles_named[R[k - 1]] : '') + (path ? ' (' + path.label + ')' : '');
      view.render();
    }
    scrub.addEventListener('input', update);
    showTravel.addEventListener('change', update);
    zsel.addEventListener('change', function () {
      view.root.scale.z = Number(zsel.value);
      view.root.updateMatrixWorld(true);
      if (picked.visible) picked.scale.set(1, 1, 1 / view.root.scale.z);
      update();
    });
    $('tp-fit').addEventListener('click', function () { view.frame([b[0], b[1], 0, b[3], b[4], b[5]]); });

    // Picking: a click (not a drag) selects the nearest crossing marker under the pointer.
    var info = $('tp-info'), down = null;
    view.renderer.domElement.addEventListener('pointerdown', function (e) { down = [e.clientX, e.clientY]; });
    view.renderer.domElement.addEventListener('pointerup', function (e) {
      if (!down || Math.abs(e.clientX - down[0]) + Math.abs(e.clientY - down[1]) > 4) return;
      var best = -1, bestD = 12; // pixels
      for (var i = 0; i < xs.length; ++i) {
        var s = view.screenOf(cxyz.slice(3 * i, 3 * i + 3));
        var d = Math.hypot(s.x - e.clientX, s.y - e.clientY);
        if (d < bestD) { bestD = d; best = i; }
      }
      if (best >= 0) select(xs[best].id); else { info.className = 'info'; picked.visible = false; view.render(); }
    });
    function select(id) {
      var i = -1;
      for (var k = 0; k < xs.length; ++k) if (xs[k].id === id) i = k;
      if (i < 0) return false;
      var c = xs[i];
      picked.position.set(cxyz[3 * i], cxyz[3 * i + 1], cxyz[3 * i + 2]);
      picked.scale.set(1, 1, 1 / view.root.scale.z);
      picked.visible = true;
      info.innerHTML = '';
      info.appendChild(el('h3', null, 'Crossing ' + c.id + ': ' + c.type));
      var t = el('table');
      function row(k, v) { var tr = el('tr'); tr.appendChild(el('td', null, k)); tr.appendChild(el('td', null, v)); t.appendChild(tr); }
      row('strands', c.strands.join(' \u00d7 '));
      row('angle', fixed(c.angle_deg, 1) + '\u00b0');
      row('at', '(' + fixed(c.at_mm[0], 3) + ', ' + fixed(c.at_mm[1], 3) + ') mm design, (' +
        fixed(c.bed_mm[0], 2) + ', ' + fixed(c.bed_mm[1], 2) + ') mm bed');
      if (c.type === 'sliding') {
        row('slider', c.slider + ' (slides through the channel)');
        row('carrier', c.bottom + ' (on the bed, carries the channel)');
      }
      if (c.lift) {
        row('lift-over', 'slider nozzle at z ' + fixed(c.lift.nozzle_z_mm, 3) + ' mm, ' +
          fixed(c.lift.gap_mm, 3) + ' mm gap over the carrier, plateau \u00b1' + fixed(c.lift.hold_half_mm, 2) + ' mm');
      }
      if (c.channel) {
        row('channel', 'clear height ' + fixed(c.channel.height_mm, 3) + ' mm, base ' +
          fixed(c.channel.first_half_mm, 2) + ' + ' + fixed(c.channel.second_half_mm, 2) + ' mm, apex z ' +
          fixed(c.channel.apex_z_mm, 3) + ' mm');
        if (c.channel.clearance_mm !== undefined)
          row('clearance', fixed(c.channel.clearance_mm, 3) + ' mm between the channel\'s underside and the slider (process: ' +
            fixed(data.process.channel_clearance_mm, 3) + ' mm)');
      }
      row('rule', c.rule);
      info.appendChild(t);
      info.className = 'info shown';
      view.render();
      return true;
    }
    api.selectCrossing = select;
    api.crossingScreen = function (id) {
      for (var k = 0; k < xs.length; ++k) if (xs[k].id === id) return view.screenOf(cxyz.slice(3 * k, 3 * k + 3));
      return null;
    };
    api.scrubLabel = function () { return label.textContent; };
    api.drawnSegments = function () { return count[0] + (showTravel.checked ? count[1] : 0); };
    update();
  }

  // ---- strand graph: the SVG pdwcam show draws, hover titles; click selects in 3D ----
  function graphView() {
    var box = $('graph-svg');
    box.innerHTML = data.graph_svg;
    box.addEventListener('click', function (e) {
      var g = e.target.closest('[data-crossing]');
      if (g && api.selectCrossing) {
        api.selectCrossing(Number(g.getAttribute('data-crossing')));
        $('toolpath').scrollIntoView();
      }
    });
  }

  // ---- stiffness ----
  function stiffnessView() {
    var s = data.stiffness, box = $('stiffness-body');
    if (!s || (!s.small && !s.finite)) {
      box.appendChild(el('p', { 'class': 'note' }, (s && s.note) || 'no stiffness predicted'));
      return;
    }
    var row = el('div', { 'class': 'row' });
    [['small', 'Small strain'], ['finite', 'Finite strain']].forEach(function (kv) {
      var r = s[kv[0]];
      if (!r) return;
      var d = el('div');
      d.appendChild(el('h3', null, kv[1] + (r.strain ? ' (' + fixed(100 * r.strain, 1) + ' %)' : '')));
      var sv = el('div', { 'class': 'svgbox' });
      sv.innerHTML = r.svg;
      d.appendChild(sv);
      d.appendChild(el('p', null, r.one_line));
      if (r.mechanisms_deg.length)
        d.appendChild(el('p', null, 'Zero-stiffness mechanisms at ' + r.mechanisms_deg.map(function (v) { return fixed(v, 1) + '\u00b0'; }).join(', ')));
      row.appendChild(d);
    });
    box.appendChild(row);
    if (s.note) box.appendChild(el('p', { 'class': 'note' }, s.note));
  }

  // ---- simulation ----
  function simulationView() {
    var s = data.simulation, box = $('simulation-body');
    if (!s || !s.rods) {
      box.appendChild(el('p', { 'class': 'note' }, (s && s.note) || 'the design has no simulation block'));
      return;
    }
    var holder = el('div', { 'class': 'view', id: 'sim-view' });
    holder.appendChild(el('div', { 'class': 'hint' }, 'drag to orbit, wheel to zoom, right-drag to pan'));
    box.appendChild(holder);
    var bar = el('div', { 'class': 'colourbar' });
    var stops = [];
    for (var i = 0; i <= 10; ++i) stops.push(cssColour(viridis(i / 10)) + ' ' + (10 * i) + '%');
    bar.appendChild(el('span', null, 'displacement 0'));
    var grad = el('span', { 'class': 'bar' });
    grad.style.background = 'linear-gradient(to right, ' + stops.join(', ') + ')';
    bar.appendChild(grad);
    bar.appendChild(el('span', null, fixed(s.max_displacement_mm, 3) + ' mm'));
    bar.appendChild(el('span', null, '\u00b7 rest grey \u00b7 supports \u25a0 black (pulled: purple) \u00b7 loads: red arrows'));
    box.appendChild(bar);
    box.appendChild(el('pre', { 'class': 'summary' }, s.summary));
    var view = new View(holder);
    api.simulation = view;
    var umax = Math.max(s.max_displacement_mm, 1e-12);
    var box3 = [1e30, 1e30, 1e30, -1e30, -1e30, -1e30];
    function grow(x, y, z) {
      box3[0] = Math.min(box3[0], x); box3[1] = Math.min(box3[1], y); box3[2] = Math.min(box3[2], z);
      box3[3] = Math.max(box3[3], x); box3[4] = Math.max(box3[4], y); box3[5] = Math.max(box3[5], z);
    }
    var rest = decode(s.rest, Float32Array), def = decode(s.deformed, Float32Array);
    var rp = [], rc = [], dp = [], dc = [];
    var start = 0;
    s.rods.forEach(function (len) {
      for (var k = start; k + 1 < start + len; ++k) {
        for (var e = 0; e < 2; ++e) {
          var q = k + e;
          rp.push(rest[3 * q], rest[3 * q + 1], rest[3 * q + 2]);
          rc.push(0.72, 0.72, 0.72);
          dp.push(def[3 * q], def[3 * q + 1], def[3 * q + 2]);
          var u = Math.hypot(def[3 * q] - rest[3 * q], def[3 * q + 1] - rest[3 * q + 1], def[3 * q + 2] - rest[3 * q + 2]);
          var c = viridis(u / umax);
          dc.push(c[0], c[1], c[2]);
          grow(rest[3 * q], rest[3 * q + 1], rest[3 * q + 2]);
          grow(def[3 * q], def[3 * q + 1], def[3 * q + 2]);
        }
      }
      start += len;
    });
    view.root.add(lineSegments(new Float32Array(rp), new Float32Array(rc), 0.6));
    view.root.add(lineSegments(new Float32Array(dp), new Float32Array(dc), 1));
    var sp = [], scol = [];
    s.supports.forEach(function (p) {
      sp.push(p.at[0], p.at[1], p.at[2]);
      var c = p.moved ? [0.5, 0.1, 0.6] : [0, 0, 0];
      scol.push(c[0], c[1], c[2]);
    });
    if (sp.length) view.root.add(points(sp, scol, 6));
    var size = Math.max(box3[3] - box3[0], box3[4] - box3[1], 1);
    var fmax = 0;
    s.loads.forEach(function (l) { fmax = Math.max(fmax, Math.hypot(l.force_N[0], l.force_N[1], l.force_N[2])); });
    s.loads.forEach(function (l) {
      var f = new THREE.Vector3(l.force_N[0], l.force_N[1], l.force_N[2]), mag = f.length();
      if (mag <= 0) return;
      var len = 0.08 * size * (0.5 + 0.5 * mag / fmax);
      var dir = f.clone().normalize();
      var from = new THREE.Vector3(l.at[0], l.at[1], l.at[2]).addScaledVector(dir, -len);
      view.root.add(new THREE.ArrowHelper(dir, from, len, 0xd02020, 0.3 * len, 0.15 * len));
    });
    view.frame(box3);
  }

  // ---- statistics and lint ----
  function statsView() {
    var st = data.stats, box = $('stats-body');
    var t = el('table', { 'class': 'data' });
    function row(k, v) { var tr = el('tr'); tr.appendChild(el('th', null, k)); tr.appendChild(el('td', null, v)); t.appendChild(tr); }
    row('print time', duration(st.motion_time_s) + ' (motion; heating and homing not included)');
    row('filament', fixed(st.filament_mm / 1000, 3) + ' m, ' + fixed(st.filament_g, 2) + ' g, ' + fixed(st.filament_cm3, 3) + ' cm\u00b3');
    row('strands / crossings', st.strands + ' / ' + st.crossings + ' (' + st.fused + ' fused, ' + st.sliding + ' sliding)');
    row('printed in', st.runs + ' runs, ' + st.channels + ' channels, ' + st.lifts + ' lift-overs');
    row('height', 'up to z ' + fixed(st.max_z_mm, 3) + ' mm while extruding');
    row('footprint', 'x ' + fixed(st.bounds_mm[0], 1) + ' .. ' + fixed(st.bounds_mm[2], 1) + ', y ' + fixed(st.bounds_mm[1], 1) + ' .. ' + fixed(st.bounds_mm[3], 1) + ' mm on the bed');
    if (st.channel_summary) row('channels', st.channel_summary);
    if (data.gcode_file) row('G-code', data.gcode_file + ' (' + st.lines + ' lines)');
    box.appendChild(t);
    var rt = el('table', { 'class': 'data' });
    var head = el('tr');
    ['role', 'time', 'share', 'filament', 'moves'].forEach(function (h, i) { head.appendChild(el('th', i ? { 'class': 'num' } : null, h)); });
    rt.appendChild(head);
    st.by_role.forEach(function (r) {
      var tr = el('tr');
      tr.appendChild(el('td', null, r.role));
      tr.appendChild(el('td', { 'class': 'num' }, duration(r.time_s)));
      tr.appendChild(el('td', { 'class': 'num' }, fixed(100 * r.time_s / Math.max(st.motion_time_s, 1e-9), 1) + ' %'));
      tr.appendChild(el('td', { 'class': 'num' }, fixed(r.filament_mm, 1) + ' mm'));
      tr.appendChild(el('td', { 'class': 'num' }, String(r.moves)));
      rt.appendChild(tr);
    });
    box.appendChild(el('h3', null, 'Time by role'));
    box.appendChild(rt);
    if (st.slider_drops.length) {
      box.appendChild(el('h3', null, 'Sliders that come down between their crossings'));
      var ul = el('ul');
      st.slider_drops.forEach(function (d) { ul.appendChild(el('li', null, d)); });
      box.appendChild(ul);
    }
    var lint = data.lint, lb = $('lint-body');
    lb.appendChild(el('p', null, lint.errors + ' errors, ' + lint.warnings + ' warnings (pdwcam lint, ' + lint.printer + ', ' + lint.material + ')'));
    if (lint.diagnostics.length) {
      var lt = el('table', { 'class': 'data' });
      var h = el('tr');
      ['line', 'rule', '', 'message'].forEach(function (x) { h.appendChild(el('th', null, x)); });
      lt.appendChild(h);
      lint.diagnostics.forEach(function (d) {
        var tr = el('tr');
        tr.appendChild(el('td', { 'class': 'num' }, String(d.line)));
        tr.appendChild(el('td', null, d.rule));
        tr.appendChild(el('td', { 'class': 'sev-' + d.severity }, d.severity));
        tr.appendChild(el('td', null, d.message));
        lt.appendChild(tr);
      });
      lb.appendChild(lt);
    }
  }

  function run(name, f) {
    try { f(); } catch (e) {
      api.errors.push(name + ': ' + e.message);
      console.error('pdwcam report, ' + name + ': ' + (e.stack || e));
    }
  }
  run('toolpath', toolpathView);
  run('graph', graphView);
  run('stiffness', stiffnessView);
  run('simulation', simulationView);
  run('statistics', statsView);
  api.ready = true;
  api.readyAt = performance.now();
})();
