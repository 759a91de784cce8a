// sinew 3-D viewer: a small hand-written WebGL renderer of the engine's view frames
// (view_frames_<motion>.bin, format in sinew-design/src/view_frames.rs) and meshes.
// Lines (bones, muscles, device paths), points (mass centres, attachments), flat-shaded
// triangles (meshes), translucent wrap surfaces; mouse orbit/pan/zoom; time slider with
// play/pause; scenes (no device / best design) toggled. No network, no libraries.
(function () {
  "use strict";

  function b64bytes(s) {
    s = s.trim();
    if (typeof Uint8Array.fromBase64 === "function") return Uint8Array.fromBase64(s);
    var bin = atob(s);
    var n = bin.length, out = new Uint8Array(n);
    for (var i = 0; i < n; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  function readBlob(bytes, magic) {
    var m = String.fromCharCode.apply(null, bytes.subarray(0, 8));
    if (m !== magic) throw new Error("sinew viewer: data is not " + magic + " (" + m + ")");
    var dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    var h = dv.getUint32(8, true);
    var header = JSON.parse(new TextDecoder().decode(bytes.subarray(12, 12 + h)));
    var start = bytes.byteOffset + 12 + h;
    var copy = bytes.buffer.slice(start, bytes.byteOffset + bytes.byteLength);
    return { header: header, buffer: copy };
  }

  // ---- small matrix helpers (column-major 4x4) ----
  function mat4() { var m = new Float32Array(16); m[0] = m[5] = m[10] = m[15] = 1; return m; }
  function mul(a, b) {
    var o = new Float32Array(16);
    for (var c = 0; c < 4; c++) for (var r = 0; r < 4; r++) {
      var s = 0; for (var k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      o[c * 4 + r] = s;
    }
    return o;
  }
  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), m = new Float32Array(16);
    m[0] = f / aspect; m[5] = f; m[10] = (far + near) / (near - far); m[11] = -1; m[14] = 2 * far * near / (near - far);
    return m;
  }
  function lookAt(eye, at, up) {
    var z = norm(sub(eye, at)), x = norm(cross(up, z)), y = cross(z, x), m = new Float32Array(16);
    m[0] = x[0]; m[4] = x[1]; m[8] = x[2]; m[12] = -dot(x, eye);
    m[1] = y[0]; m[5] = y[1]; m[9] = y[2]; m[13] = -dot(y, eye);
    m[2] = z[0]; m[6] = z[1]; m[10] = z[2]; m[14] = -dot(z, eye);
    m[15] = 1;
    return m;
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
  // 9 rotation (column-major) + 3 translation -> 4x4
  function poseMat(p, o) {
    var m = new Float32Array(16);
    m[0] = p[o]; m[1] = p[o + 1]; m[2] = p[o + 2];
    m[4] = p[o + 3]; m[5] = p[o + 4]; m[6] = p[o + 5];
    m[8] = p[o + 6]; m[9] = p[o + 7]; m[10] = p[o + 8];
    m[12] = p[o + 9]; m[13] = p[o + 10]; m[14] = p[o + 11]; m[15] = 1;
    return m;
  }
  function scaleMat(sx, sy, sz) { var m = mat4(); m[0] = sx; m[5] = sy; m[10] = sz; return m; }
  function apply(m, p) {
    return [m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13], m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]];
  }

  // ---- unit shapes for wrap surfaces (triangles, local frame) ----
  function sphereTris(nu, nv) {
    var out = [];
    function pt(i, j) { var th = Math.PI * i / nv, ph = 2 * Math.PI * j / nu; return [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)]; }
    for (var i = 0; i < nv; i++) for (var j = 0; j < nu; j++) {
      var a = pt(i, j), b = pt(i + 1, j), c = pt(i + 1, j + 1), d = pt(i, j + 1);
      out.push(a, b, c, a, c, d);
    }
    return out;
  }
  function cylinderTris(n) { // radius 1, z in [-0.5, 0.5]
    var out = [];
    for (var j = 0; j < n; j++) {
      var p0 = 2 * Math.PI * j / n, p1 = 2 * Math.PI * (j + 1) / n;
      var a = [Math.cos(p0), Math.sin(p0), -0.5], b = [Math.cos(p1), Math.sin(p1), -0.5], c = [Math.cos(p1), Math.sin(p1), 0.5], d = [Math.cos(p0), Math.sin(p0), 0.5];
      out.push(a, b, c, a, c, d, [0, 0, 0.5], d, c, [0, 0, -0.5], b, a);
    }
    return out;
  }
  function torusTris(r, R, nu, nv) {
    var out = [];
    function pt(i, j) { var u = 2 * Math.PI * i / nu, v = 2 * Math.PI * j / nv; return [(R + r * Math.cos(v)) * Math.cos(u), (R + r * Math.cos(v)) * Math.sin(u), r * Math.sin(v)]; }
    for (var i = 0; i < nu; i++) for (var j = 0; j < nv; j++) {
      var a = pt(i, j), b = pt(i + 1, j), c = pt(i + 1, j + 1), d = pt(i, j + 1);
      out.push(a, b, c, a, c, d);
    }
    return out;
  }
  function flatten(tris) { // positions + face normals, non-indexed
    var pos = new Float32Array(tris.length * 3), nrm = new Float32Array(tris.length * 3);
    for (var t = 0; t < tris.length; t += 3) {
      var n = norm(cross(sub(tris[t + 1], tris[t]), sub(tris[t + 2], tris[t])));
      for (var k = 0; k < 3; k++) { pos.set(tris[t + k], 3 * (t + k)); nrm.set(n, 3 * (t + k)); }
    }
    return { pos: pos, nrm: nrm, count: tris.length };
  }

  var LINE_VS = "attribute vec3 p; attribute vec3 c; uniform mat4 mvp; uniform float ps; varying vec3 vc;" +
    "void main(){ gl_Position = mvp * vec4(p,1.0); gl_PointSize = ps; vc = c; }";
  var LINE_FS = "precision mediump float; varying vec3 vc; uniform float round;" +
    "void main(){ if (round > 0.5) { vec2 d = gl_PointCoord - vec2(0.5); if (dot(d,d) > 0.25) discard; } gl_FragColor = vec4(vc,1.0); }";
  var TRI_VS = "attribute vec3 p; attribute vec3 n; uniform mat4 mvp; uniform mat4 model; varying vec3 vn;" +
    "void main(){ gl_Position = mvp * vec4(p,1.0); vn = mat3(model) * n; }";
  var TRI_FS = "precision mediump float; varying vec3 vn; uniform vec4 col;" +
    "void main(){ vec3 n = normalize(vn); float l = 0.35 + 0.65*abs(dot(n, normalize(vec3(0.4,0.8,0.5)))); gl_FragColor = vec4(col.rgb*l, col.a); }";

  function compile(gl, vs, fs) {
    function sh(type, src) {
      var s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("shader: " + gl.getShaderInfoLog(s));
      return s;
    }
    var p = gl.createProgram();
    gl.attachShader(p, sh(gl.VERTEX_SHADER, vs)); gl.attachShader(p, sh(gl.FRAGMENT_SHADER, fs)); gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(p));
    return p;
  }

  var BG = [0.965, 0.969, 0.976];
  var ATTACH = [0.0, 0.85, 0.85];   // attachment points of device paths
  var BONE = [0.35, 0.35, 0.40], COM = [0.10, 0.10, 0.10], MESH = [0.92, 0.86, 0.70, 1];

  function activationColour(a) {
    if (a < 0) return [0.75, 0.30, 0.30];
    a = Math.max(0, Math.min(1, a));
    return [0.15 + 0.85 * a, 0.25 * (1 - a) + 0.1, 0.85 * (1 - a) + 0.1];
  }
  function tensionColour(t, tmax) {
    var s = tmax > 0 ? Math.max(0, Math.min(1, t / tmax)) : 0;
    return [0.95, 0.85 - 0.75 * s, 0.10 + 0.75 * s]; // yellow (slack) -> magenta (peak)
  }

  function Viewer(root, frameBytes, meshBytes) {
    var self = this;
    var f = readBlob(frameBytes, "SNWVIEW1");
    this.header = f.header; this.data = new Float32Array(f.buffer);
    var H = this.header, D = this.data;
    this.nf = H.frames; this.nb = H.bodies.length;
    this.frame = 0; this.scene = H.scenes.length > 1 ? 1 : 0;
    this.root = root;
    var canvas = root.querySelector("canvas");
    this.canvas = canvas;
    var gl = canvas.getContext("webgl", { antialias: false, preserveDrawingBuffer: true }) || canvas.getContext("experimental-webgl", { antialias: false, preserveDrawingBuffer: true });
    if (!gl) { root.querySelector(".sv-status").textContent = "WebGL is not available in this browser: the 3-D view cannot be drawn."; this.gl = null; return; }
    this.gl = gl;
    this.lineProg = compile(gl, LINE_VS, LINE_FS);
    this.triProg = compile(gl, TRI_VS, TRI_FS);
    this.lineBuf = gl.createBuffer(); this.colBuf = gl.createBuffer();
    // Wrap surfaces.
    var unit = { sphere: flatten(sphereTris(24, 12)), cylinder: flatten(cylinderTris(24)) };
    this.wraps = H.wraps.filter(function (w) { return w.active !== false; }).map(function (w) {
      var g, sc;
      if (w.shape === "sphere") { g = unit.sphere; sc = scaleMat(w.dims[0], w.dims[0], w.dims[0]); }
      else if (w.shape === "ellipsoid") { g = unit.sphere; sc = scaleMat(w.dims[0], w.dims[1], w.dims[2]); }
      else if (w.shape === "cylinder") { g = unit.cylinder; sc = scaleMat(w.dims[0], w.dims[0], w.dims[1]); }
      else { g = flatten(torusTris(w.dims[0], w.dims[1], 24, 10)); sc = mat4(); }
      return { body: w.body, local: mul(poseMat(w.frame, 0), sc), geom: self.upload(g), name: w.name };
    });
    // Meshes.
    this.meshes = [];
    if (meshBytes) {
      var mb = readBlob(meshBytes, "SNWMESH1");
      var mf = new Float32Array(mb.buffer, 0, mb.header.float_count);
      var mi = new Uint32Array(mb.buffer, 4 * mb.header.float_count);
      mb.header.meshes.forEach(function (m) {
        var tris = [];
        for (var t = 0; t < m.triangle_count; t++) for (var k = 0; k < 3; k++) {
          var v = m.vertex_offset + 3 * mi[m.triangle_offset + 3 * t + k];
          tris.push([mf[v], mf[v + 1], mf[v + 2]]);
        }
        if (tris.length) self.meshes.push({ body: m.body, geom: self.upload(flatten(tris)), file: m.file });
      });
    }
    this.meshBodies = {};
    this.meshes.forEach(function (m) { self.meshBodies[m.body] = true; });
    // Peak tension per scene device (colour scale).
    H.scenes.forEach(function (sc) {
      sc.devices.forEach(function (d) {
        var mx = 0; for (var i = 0; i < self.nf; i++) mx = Math.max(mx, Math.abs(D[d.data + i * d.stride]));
        d.peak = mx;
      });
    });
    // Camera from the bounds of frame 0.
    var lo = [1e9, 1e9, 1e9], hi = [-1e9, -1e9, -1e9];
    for (var fb = 0; fb < this.nf * this.nb; fb++) {
      if (H.bodies[fb % this.nb].parent < 0) continue;
      var o = H.sections.poses + 12 * fb, c = apply(poseMat(D, o), H.bodies[fb % this.nb].com);
      for (var k = 0; k < 3; k++) {
        lo[k] = Math.min(lo[k], D[o + 9 + k], c[k]); hi[k] = Math.max(hi[k], D[o + 9 + k], c[k]);
      }
    }
    // Muscle and device path points of frame 0 too (bodies' origins may all sit at one joint).
    var po = H.sections.paths;
    H.paths.forEach(function (pa) {
      for (var q = 0; q < D[po]; q++) for (var k = 0; k < 3; k++) { var v = D[po + 1 + 3 * q + k]; lo[k] = Math.min(lo[k], v); hi[k] = Math.max(hi[k], v); }
      po += 1 + 3 * pa.capacity;
    });
    this.devicePaths(this.scene, 0).forEach(function (d) {
      d.points.forEach(function (p) { for (var k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); } });
    });
    var ext = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.1);
    this.floorY = lo[1] - 0.02 * ext;
    this.gridStep = Math.pow(10, Math.round(Math.log10(ext / 5)));
    this.cam = { target: [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2], dist: 1.6 * ext, yaw: 0.9, pitch: 0.2 };
    this.bindUi();
    this.draw();
  }

  Viewer.prototype.upload = function (g) {
    var gl = this.gl, pb = gl.createBuffer(), nb = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, pb); gl.bufferData(gl.ARRAY_BUFFER, g.pos, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, nb); gl.bufferData(gl.ARRAY_BUFFER, g.nrm, gl.STATIC_DRAW);
    return { pos: pb, nrm: nb, count: g.count };
  };

  Viewer.prototype.viewProj = function () {
    var c = this.cam, cp = Math.cos(c.pitch);
    var eye = [c.target[0] + c.dist * cp * Math.sin(c.yaw), c.target[1] + c.dist * Math.sin(c.pitch), c.target[2] + c.dist * cp * Math.cos(c.yaw)];
    var w = this.canvas.width, h = this.canvas.height;
    return mul(perspective(0.75, w / h, c.dist * 0.02, c.dist * 20), lookAt(eye, c.target, [0, 1, 0]));
  };

  // Pixel coordinates (CSS pixels from the canvas' top-left) of a ground point with this camera.
  Viewer.prototype.project = function (p) {
    var m = this.viewProj();
    var x = m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], y = m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13], w = m[3] * p[0] + m[7] * p[1] + m[11] * p[2] + m[15];
    var r = this.canvas.getBoundingClientRect();
    return [(x / w * 0.5 + 0.5) * r.width, (1 - (y / w * 0.5 + 0.5)) * r.height];
  };

  Viewer.prototype.pose = function (b) { return poseMat(this.data, this.header.sections.poses + (this.frame * this.nb + b) * 12); };

  // Device path points (ground) and tension at the current frame, per device of the scene.
  Viewer.prototype.devicePaths = function (sceneIndex, frame) {
    var H = this.header, D = this.data, out = [];
    var sc = H.scenes[sceneIndex === undefined ? this.scene : sceneIndex];
    var fi = frame === undefined ? this.frame : frame;
    sc.devices.forEach(function (d) {
      var o = d.data + fi * d.stride, n = D[o + 1], pts = [], att = [], forces = [];
      for (var i = 0; i < n; i++) pts.push([D[o + 2 + 3 * i], D[o + 3 + 3 * i], D[o + 4 + 3 * i]]);
      var oa = o + 2 + 3 * d.capacity;
      for (var k = 0; k < d.attachments; k++) att.push([D[oa + 3 * k], D[oa + 3 * k + 1], D[oa + 3 * k + 2]]);
      var of = oa + 3 * d.attachments;
      for (var s = 0; s < d.slots.length; s++) forces.push([D[of + 3 * s], D[of + 3 * s + 1], D[of + 3 * s + 2]]);
      out.push({ name: d.name, tension: D[o], peak: d.peak, points: pts, attachments: att, forces: forces, slots: d.slots });
    });
    return out;
  };

  Viewer.prototype.buildLines = function () {
    var H = this.header, D = this.data, self = this;
    var lines = [], lcol = [], pts = [], pcol = [], att = [];
    function seg(a, b, c) { lines.push(a[0], a[1], a[2], b[0], b[1], b[2]); lcol.push(c[0], c[1], c[2], c[0], c[1], c[2]); }
    // Bones between joint frames, mass centres.
    for (var b = 0; b < this.nb; b++) {
      var body = H.bodies[b];
      if (body.parent < 0) continue;
      var m = this.pose(b), j = body.joints.map(function (p) { return apply(m, p); }), com = apply(m, body.com);
      var colour = this.meshBodies[b] ? [0.2, 0.2, 0.25] : BONE;
      if (j.length >= 2) for (var k = 1; k < j.length; k++) seg(j[0], j[k], colour);
      else if (j.length === 1) seg(j[0], com, colour);
      pts.push(com[0], com[1], com[2]); pcol.push(COM[0], COM[1], COM[2]);
    }
    // Floor grid.
    var g = this.gridStep, nG = 8, y = this.floorY, cx = Math.round(this.cam.target[0] / g) * g, cz = Math.round(this.cam.target[2] / g) * g;
    for (var i = -nG; i <= nG; i++) {
      seg([cx + i * g, y, cz - nG * g], [cx + i * g, y, cz + nG * g], [0.86, 0.87, 0.89]);
      seg([cx - nG * g, y, cz + i * g], [cx + nG * g, y, cz + i * g], [0.86, 0.87, 0.89]);
    }
    // Muscle paths coloured by activation.
    var sc = H.scenes[this.scene], np = H.paths.length, off = H.sections.paths + this.frame * H.path_stride;
    for (var p = 0; p < np; p++) {
      var cap = H.paths[p].capacity, n = D[off];
      var a = sc.activation === null || sc.activation === undefined ? -1 : D[sc.activation + this.frame * np + p];
      var c = activationColour(a);
      for (var q = 0; q + 1 < n; q++) {
        var o = off + 1 + 3 * q;
        seg([D[o], D[o + 1], D[o + 2]], [D[o + 3], D[o + 4], D[o + 5]], c);
      }
      off += 1 + 3 * cap;
    }
    // Devices: path by tension, interface force arrows (1 mm per N... scaled to 0.15 m at peak).
    var devs = this.devicePaths();
    var dlines = [], dcol = [];
    devs.forEach(function (d) {
      var c = tensionColour(Math.abs(d.tension), d.peak);
      for (var i = 0; i + 1 < d.points.length; i++) {
        var a = d.points[i], b = d.points[i + 1];
        dlines.push(a[0], a[1], a[2], b[0], b[1], b[2]); dcol.push(c[0], c[1], c[2], c[0], c[1], c[2]);
      }
      d.attachments.forEach(function (p) { att.push(p[0], p[1], p[2]); });
      var s = d.peak > 0 ? 0.15 / d.peak : 0;
      d.forces.forEach(function (fv, k) {
        var slot = d.slots[k], at = null;
        if (slot.anchor === "point") at = d.attachments[slot.index];
        else if (slot.index >= 0) { var w = H.wraps[slot.index]; at = apply(mul(self.pose(w.body), poseMat(w.frame, 0)), [0, 0, 0]); }
        if (!at || !(Math.hypot(fv[0], fv[1], fv[2]) > 0)) return;
        var tip = [at[0] + s * fv[0], at[1] + s * fv[1], at[2] + s * fv[2]];
        seg(at, tip, [0.1, 0.6, 0.1]);
        pts.push(tip[0], tip[1], tip[2]); pcol.push(0.1, 0.6, 0.1);
      });
    });
    return { lines: lines, lcol: lcol, pts: pts, pcol: pcol, dlines: dlines, dcol: dcol, att: att };
  };

  Viewer.prototype.drawArrays = function (mvp, pos, col, mode, size, round) {
    if (!pos.length) return;
    var gl = this.gl, pr = this.lineProg;
    gl.useProgram(pr);
    gl.uniformMatrix4fv(gl.getUniformLocation(pr, "mvp"), false, mvp);
    gl.uniform1f(gl.getUniformLocation(pr, "ps"), size);
    gl.uniform1f(gl.getUniformLocation(pr, "round"), round ? 1 : 0);
    var lp = gl.getAttribLocation(pr, "p"), lc = gl.getAttribLocation(pr, "c");
    gl.bindBuffer(gl.ARRAY_BUFFER, this.lineBuf); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(pos), gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(lp); gl.vertexAttribPointer(lp, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.colBuf); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(col), gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(lc); gl.vertexAttribPointer(lc, 3, gl.FLOAT, false, 0, 0);
    gl.drawArrays(mode, 0, pos.length / 3);
  };

  Viewer.prototype.drawTris = function (vp, model, g, col) {
    var gl = this.gl, pr = this.triProg;
    gl.useProgram(pr);
    gl.uniformMatrix4fv(gl.getUniformLocation(pr, "mvp"), false, mul(vp, model));
    gl.uniformMatrix4fv(gl.getUniformLocation(pr, "model"), false, model);
    gl.uniform4fv(gl.getUniformLocation(pr, "col"), col);
    var lp = gl.getAttribLocation(pr, "p"), ln = gl.getAttribLocation(pr, "n");
    gl.bindBuffer(gl.ARRAY_BUFFER, g.pos); gl.enableVertexAttribArray(lp); gl.vertexAttribPointer(lp, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, g.nrm); gl.enableVertexAttribArray(ln); gl.vertexAttribPointer(ln, 3, gl.FLOAT, false, 0, 0);
    gl.drawArrays(gl.TRIANGLES, 0, g.count);
    gl.disableVertexAttribArray(ln);
  };

  Viewer.prototype.draw = function () {
    var gl = this.gl;
    if (!gl) return;
    var self = this, cv = this.canvas, dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.round(cv.clientWidth * dpr)), h = Math.max(1, Math.round(cv.clientHeight * dpr));
    if (cv.width !== w || cv.height !== h) { cv.width = w; cv.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(BG[0], BG[1], BG[2], 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST); gl.disable(gl.BLEND); gl.depthMask(true);
    var vp = this.viewProj();
    this.meshes.forEach(function (m) { self.drawTris(vp, self.pose(m.body), m.geom, MESH); });
    var L = this.buildLines();
    this.drawArrays(vp, L.lines, L.lcol, gl.LINES, 1, false);
    this.drawArrays(vp, L.dlines, L.dcol, gl.LINES, 1, false);
    this.drawArrays(vp, L.pts, L.pcol, gl.POINTS, 5 * dpr, true);
    // Translucent wrap surfaces.
    gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); gl.depthMask(false);
    this.wraps.forEach(function (wr) { self.drawTris(vp, mul(self.pose(wr.body), wr.local), wr.geom, [0.25, 0.45, 0.90, 0.30]); });
    gl.depthMask(true); gl.disable(gl.BLEND);
    // Device paths and attachments on top (always visible).
    gl.disable(gl.DEPTH_TEST);
    this.drawArrays(vp, L.dlines, L.dcol, gl.LINES, 1, false);
    this.drawArrays(vp, L.att, L.att.map(function (_, i) { return ATTACH[i % 3]; }), gl.POINTS, 9 * dpr, false);
    gl.enable(gl.DEPTH_TEST);
    this.updateHud();
  };

  Viewer.prototype.updateHud = function () {
    var H = this.header, D = this.data, t = D[H.sections.time + this.frame];
    var s = "t = " + t.toFixed(3) + " s (frame " + (this.frame + 1) + "/" + this.nf + ") · " + H.scenes[this.scene].name;
    this.devicePaths().forEach(function (d) { s += " · " + d.name + " " + d.tension.toFixed(1) + " N"; });
    this.root.querySelector(".sv-status").textContent = s;
    var sl = this.root.querySelector(".sv-slider");
    if (sl && +sl.value !== this.frame) sl.value = this.frame;
  };

  Viewer.prototype.setFrame = function (i) { this.frame = Math.max(0, Math.min(this.nf - 1, i | 0)); this.draw(); };
  Viewer.prototype.setScene = function (i) { this.scene = Math.max(0, Math.min(this.header.scenes.length - 1, i | 0)); this.draw(); };

  Viewer.prototype.bindUi = function () {
    var self = this, root = this.root, cv = this.canvas;
    var sl = root.querySelector(".sv-slider");
    sl.max = this.nf - 1; sl.value = 0;
    sl.addEventListener("input", function () { self.setFrame(+sl.value); });
    var play = root.querySelector(".sv-play"), timer = null;
    play.addEventListener("click", function () {
      if (timer) { clearInterval(timer); timer = null; play.textContent = "Play"; return; }
      play.textContent = "Pause";
      var D = self.data, t0 = self.header.sections.time, dt = self.nf > 1 ? Math.max(0.005, D[t0 + 1] - D[t0]) : 0.04;
      timer = setInterval(function () { self.setFrame((self.frame + 1) % self.nf); }, Math.max(16, 1000 * dt));
    });
    var sel = root.querySelector(".sv-scene");
    this.header.scenes.forEach(function (s, i) { var o = document.createElement("option"); o.value = i; o.textContent = s.name; sel.appendChild(o); });
    sel.value = this.scene;
    sel.addEventListener("change", function () { self.setScene(+sel.value); });
    var drag = null;
    cv.addEventListener("contextmenu", function (e) { e.preventDefault(); });
    cv.addEventListener("mousedown", function (e) { drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey }; e.preventDefault(); });
    window.addEventListener("mouseup", function () { drag = null; });
    window.addEventListener("mousemove", function (e) {
      if (!drag) return;
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y, c = self.cam;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        var s = c.dist * 0.0015, right = [Math.cos(c.yaw), 0, -Math.sin(c.yaw)];
        c.target = [c.target[0] - s * dx * right[0], c.target[1] + s * dy, c.target[2] - s * dx * right[2]];
      } else {
        c.yaw -= dx * 0.01; c.pitch = Math.max(-1.5, Math.min(1.5, c.pitch + dy * 0.01));
      }
      self.draw();
    });
    cv.addEventListener("wheel", function (e) { e.preventDefault(); self.cam.dist *= Math.exp(0.001 * e.deltaY); self.draw(); }, { passive: false });
    window.addEventListener("resize", function () { self.draw(); });
  };

  function start() {
    var t0 = performance.now();
    window.sinewViewers = [];
    var roots = document.querySelectorAll(".sinew-viewer");
    for (var i = 0; i < roots.length; i++) {
      var root = roots[i];
      var fd = root.querySelector("script.sv-frames"), md = root.querySelector("script.sv-meshes");
      var t1 = performance.now();
      var fb = b64bytes(fd.textContent), mbytes = md ? b64bytes(md.textContent) : null;
      var t2 = performance.now();
      var v = new Viewer(root, fb, mbytes);
      v.timing = { decode_ms: t2 - t1, build_ms: performance.now() - t2 };
      window.sinewViewers.push(v);
    }
    window.sinewViewer = window.sinewViewers[0];
    window.sinewViewerTiming = { start_ms: t0, ready_ms: performance.now() };
    window.sinewViewerReady = true;
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start); else start();
})();
