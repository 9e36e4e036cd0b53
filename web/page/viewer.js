// The EODM viewer (docs/viewer.md): the map drawn as `eodmc render` draws it (obstacles black,
// the exact distance as a colour ramp, the stored nodes outlined; 3D maps as a movable slice),
// or the signed distance (reds inside obstacles); a probe sphere placed with the mouse, or a
// motion dragged as a segment, answered by the runtime itself compiled to WebAssembly
// (web/src/eodm_wasm.cpp) on the same .eodm bytes the native library reads: a map, or an atlas
// (eodm::Atlas over its manifest and every tile, in the module's in-memory file system).
'use strict';

const kStatus = ['free', 'collision', 'outside'];
const kCanvas = 640;  // the longer side of the picture, pixels

let wasm = null;     // the emscripten module
let info = null;     // the open map's properties
let frame = null;    // the picture's plane (as render's Frame)
let base = null;     // the drawn map, without the sphere
let sliceImage = null;  // the same, as a canvas for the 3D view
let sphere = null;   // {centre: [x, y, z], radius, following}
let segment = null;  // {a, b, radius, status, t}: a sphere swept from a to b
let dragging = false;
let arm = null;      // the robot eodmc view --robot serves: {q, base, unitsPerMetre, dof, spheres, result}
let native = null;   // the native figures eodmc view measured, on the same points
let points = null;   // those points (Float64Array)

const $ = (id) => document.getElementById(id);
const canvas = $('map');
const ctx = canvas.getContext('2d');

// A perceptual ramp (viridis' anchors), t in [0, 1]: render's colours.
const kRamp = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
function ramp(t) {
  t = Math.min(1, Math.max(0, t)) * 4;
  const i = Math.min(3, Math.floor(t)), f = t - i;
  return kRamp[i].map((c, k) => c + f * (kRamp[i + 1][k] - c));
}

function insideColour(t) {
  t = Math.min(1, Math.max(0, t));
  return [90 + 165 * t, 20 + 60 * t, 30 + 40 * t];
}

// Scratch memory in the module for batches of doubles (the heap may move when it grows: views
// are taken after every allocation).
function doubles(n) { return wasm._malloc(8 * Math.max(1, n)); }
function heapF64(ptr, n) { return new Float64Array(wasm.HEAPU8.buffer, ptr, n); }

function showError(text) {
  $('error').hidden = false;
  $('error').textContent = text;
}

// Opens the bytes of a .eodm file; false (and the runtime's message shown) when they are not one.
function load(bytes, name) {
  const at = wasm._eodm_buffer(bytes.length);
  if (!at) {
    showError(`${name}: no memory for its ${bytes.length} bytes in this browser`);
    return false;
  }
  wasm.HEAPU8.set(bytes, at);
  if (wasm._eodm_open(bytes.length, 0) !== 0) {
    showError(wasm.UTF8ToString(wasm._eodm_error()));
    return false;
  }
  opened(name);
  return true;
}

// A string for the module, in its memory (freed by the caller).
function cString(text) {
  const n = wasm.lengthBytesUTF8(text) + 1, at = wasm._malloc(n);
  wasm.stringToUTF8(text, at, n);
  return at;
}

// Opens the atlas eodmc view serves (atlas/: its manifest and the tiles it names): the files are
// put in the module's in-memory file system in the atlas's layout, eodm::Atlas opens the manifest
// and then maps and checks every tile; the files are removed once mapped (the module keeps its
// own copy of each). False (and the message shown) when the runtime refuses a file.
let atlasCount = 0;
async function loadAtlas(name) {
  const fetchBytes = async (path) => {
    const r = await fetch(path);
    if (!r.ok) throw new Error(`${path}: ${r.status} ${r.statusText}`);
    return new Uint8Array(await r.arrayBuffer());
  };
  const dir = `/atlas-${++atlasCount}`;
  wasm.FS.mkdir(dir);
  wasm.FS.mkdir(`${dir}/tiles`);
  wasm.FS.writeFile(`${dir}/manifest.eodm-atlas`, await fetchBytes('atlas/manifest.eodm-atlas'), { canOwn: true });
  const at = cString(dir), status = wasm._eodm_atlas_open(at);
  wasm._free(at);
  if (status !== 0) {
    wasm.FS.unlink(`${dir}/manifest.eodm-atlas`);
    showError(wasm.UTF8ToString(wasm._eodm_error()));
    return false;
  }
  const files = new Set();
  for (let i = 0; i < wasm._eodm_atlas_tile_count(); ++i) files.add(wasm.UTF8ToString(wasm._eodm_atlas_tile_file(i)));
  let k = 0;
  for (const file of files) {
    $('memory').textContent = `loading tile file ${++k} of ${files.size}`;
    wasm.FS.writeFile(`${dir}/${file}`, await fetchBytes(`atlas/${file}`), { canOwn: true });
  }
  const mapped = wasm._eodm_atlas_map() === 0;
  for (const file of files) wasm.FS.unlink(`${dir}/${file}`);
  wasm.FS.unlink(`${dir}/manifest.eodm-atlas`);
  if (!mapped) {
    showError(wasm.UTF8ToString(wasm._eodm_error()));
    return false;
  }
  opened(name, files.size);
  return true;
}

// The open map's or atlas's properties, and the panel and the picture made anew for it.
function opened(name, tileFiles = 0) {
  $('error').hidden = true;
  const d = wasm._eodm_dimension();
  info = {
    name, d, levels: wasm._eodm_levels(), voxel: wasm._eodm_voxel_size(),
    lo: [0, 1, 2].map((a) => (a < d ? wasm._eodm_extent(a, 0) : 0)),
    hi: [0, 1, 2].map((a) => (a < d ? wasm._eodm_extent(a, 1) : 0)),
    leaves: wasm._eodm_leaf_count(), nodes: wasm._eodm_node_count(), bytes: wasm._eodm_byte_size(),
    rowsDown: wasm._eodm_rows_down() === 1,  // render's rule for which way the rows run
    tiles: wasm._eodm_tile_count(),  // 0 for a map
  };
  $('title').textContent = name;
  $('map-name').textContent = name;
  $('dimension').textContent = `${d}D, levels ${info.levels}, voxel ${info.voxel}`;
  $('leaves').textContent = info.leaves.toLocaleString('en');
  $('nodes').textContent = info.nodes.toLocaleString('en');
  $('memory').textContent = info.tiles ? `${(info.bytes / 1024).toFixed(1)} KiB (the tiles' maps, as the module holds them)`
                                        : `${(info.bytes / 1024).toFixed(1)} KiB (the file, read in place)`;
  $('tiles').hidden = $('tiles-label').hidden = !info.tiles;
  if (info.tiles)
    $('tiles').textContent = `${info.tiles} tiles (${tileFiles} files) of edge ${wasm._eodm_tile_edge()}, ` +
                             `halo ${wasm._eodm_tile_halo()}`;
  $('slice-controls').hidden = d !== 3;
  $('orbit').hidden = d !== 3;
  if (arm && d !== 3) {  // the arm stands in 3D maps only
    arm = null;
    $('robot').hidden = true;
  }
  if (d === 3) {
    const count = wasm._eodm_box_count(), at = doubles(6 * count);
    wasm._eodm_boxes(at);
    orbitSetup(heapF64(at, 6 * count).slice(), info.lo, info.hi);
    wasm._free(at);
  }
  sphere = null;
  segment = null;
  $('segment-radius').value = String(2 * info.voxel);
  setFrame();
}

// The plane: the extent's rectangle across u (columns) and v (rows: up, or down where the map's
// source draws its first row on top), at `at` along `normal`.
function setFrame() {
  const normal = info.d === 3 ? Number($('slice-axis').value) : 2;
  const u = normal === 0 ? 1 : 0, v = normal === 2 ? 1 : 2;
  const lo = info.lo, hi = info.hi;
  const t = Number($('slice-at').value) / 1000;
  const at = info.d === 3 ? lo[normal] + t * (hi[normal] - lo[normal]) : 0;
  const pixel = Math.max(hi[u] - lo[u], hi[v] - lo[v]) / kCanvas;
  frame = { normal, u, v, at, pixel, rowsDown: info.rowsDown, width: Math.max(1, Math.ceil((hi[u] - lo[u]) / pixel - 1e-9)),
            height: Math.max(1, Math.ceil((hi[v] - lo[v]) / pixel - 1e-9)) };
  if (info.d === 3) $('slice-value').textContent = `${'xyz'[normal]} = ${at.toFixed(3)}`;
  canvas.width = frame.width;
  canvas.height = frame.height;
  draw();
}

// World coordinates of a pixel's centre (or of any point of the canvas, in pixels).
function worldOf(col, row) {
  const p = [0, 0, 0];
  p[frame.normal] = frame.at;
  p[frame.u] = info.lo[frame.u] + col * frame.pixel;
  p[frame.v] = info.lo[frame.v] + (frame.rowsDown ? row : frame.height - row) * frame.pixel;
  return p.slice(0, info.d === 2 ? 2 : 3);
}
function pixelOf(p) {
  const fromLow = (p[frame.v] - info.lo[frame.v]) / frame.pixel;
  return [(p[frame.u] - info.lo[frame.u]) / frame.pixel, frame.rowsDown ? fromLow : frame.height - fromLow];
}

// The map: one distance and one node per pixel centre, in two batch calls.
function draw() {
  const n = frame.width * frame.height, d = info.d;
  const pts = doubles(n * d), dist = doubles(n), node = doubles(n);
  const p = heapF64(pts, n * d);
  for (let row = 0; row < frame.height; ++row)
    for (let col = 0; col < frame.width; ++col) p.set(worldOf(col + 0.5, row + 0.5), (row * frame.width + col) * d);
  const signed = Number($('field').value) === 1;
  if (signed) wasm._eodm_signed_distance_batch(pts, n, dist, Number($('metric').value));
  else wasm._eodm_distance_batch(pts, n, dist, Number($('metric').value));
  wasm._eodm_node_batch(pts, n, node);
  const ds = heapF64(dist, n).slice(), nodes = heapF64(node, n).slice();
  let tiles = null;  // an atlas's tile at each pixel, for its borders
  if (info.tiles) {
    wasm._eodm_tile_batch(pts, n, node);
    tiles = heapF64(node, n).slice();
  }
  [pts, dist, node].forEach((ptr) => wasm._free(ptr));
  let far = 0, deep = 0;
  for (const x of ds) if (isFinite(x)) far = Math.max(far, x), deep = Math.max(deep, -x);
  const image = ctx.createImageData(frame.width, frame.height);
  for (let i = 0; i < n; ++i) {
    const col = i % frame.width;
    // Inside (signed field): dark red at the surface to bright red at the deepest point.
    let c = ds[i] < 0 ? insideColour(deep > 0 ? -ds[i] / deep : 0)
          : ds[i] === 0 ? [0, 0, 0] : isNaN(ds[i]) ? [128, 128, 128] : ramp(far > 0 ? ds[i] / far : 0);
    // A node's outline: where the node holding the pixel differs from its right or lower neighbour.
    const edge = (col + 1 < frame.width && nodes[i + 1] !== nodes[i]) ||
                 (i + frame.width < n && nodes[i + frame.width] !== nodes[i]);
    if (edge && ds[i] !== 0) c = c.map((x) => x / 2 + 100);
    // An atlas's tile border, brighter than a node's outline (obstacles stay black).
    const border = tiles && ((col + 1 < frame.width && tiles[i + 1] !== tiles[i]) ||
                             (i + frame.width < n && tiles[i + frame.width] !== tiles[i]));
    if (border && ds[i] !== 0) c = c.map((x) => x / 4 + 190);
    image.data.set([c[0], c[1], c[2], 255], 4 * i);
  }
  base = image;
  // The same picture as an image the 3D view can draw onto the slice's plane.
  sliceImage = document.createElement('canvas');
  sliceImage.width = frame.width;
  sliceImage.height = frame.height;
  sliceImage.getContext('2d').putImageData(image, 0, 0);
  redraw();
}

// The probe sphere: the runtime's check() and closest() at its centre.
function probe() {
  const d = info.d, metric = Number($('metric').value);
  const c = doubles(3), out = doubles(11);
  heapF64(c, 3).set(sphere.centre.concat([0, 0, 0]).slice(0, 3));
  const status = wasm._eodm_probe(c, sphere.radius, metric, out);
  const r = heapF64(out, 11).slice();
  const code = wasm.UTF8ToString(wasm._eodm_probe_code());
  wasm._free(c);
  wasm._free(out);
  const fmt = (v) => v.slice(0, d).map((x) => x.toPrecision(10)).join(', ');
  $('centre').textContent = fmt(sphere.centre);
  $('radius').textContent = sphere.radius.toPrecision(10);
  $('status').textContent = kStatus[status];
  $('status').className = kStatus[status];
  $('distance').textContent = isNaN(r[0]) ? 'outside the map' : r[0] === Infinity ? 'no obstacle' : r[0].toPrecision(17);
  $('node').textContent = r[1] >= 0 ? `${code || '(root)'} (depth ${r[1]}), [${fmt(r.slice(5, 8))}] .. [${fmt(r.slice(8, 11))}]` : '-';
  $('point').textContent = r[1] >= 0 ? fmt(r.slice(2, 5)) : '-';
  const out1 = doubles(1), c1 = doubles(3);
  heapF64(c1, 3).set(sphere.centre.concat([0, 0, 0]).slice(0, 3));
  wasm._eodm_signed_distance_batch(c1, 1, out1, metric);
  const signed = heapF64(out1, 1)[0];
  [out1, c1].forEach((ptr) => wasm._free(ptr));
  $('signed').textContent = isNaN(signed) ? 'outside the map' : signed === Infinity ? 'no obstacle' : signed.toPrecision(17);
  return { status, distance: r[0], depth: r[1], point: r.slice(2, 2 + d), lo: r.slice(5, 5 + d), hi: r.slice(8, 8 + d) };
}

// The arm at its sliders' joint values: every sphere checked exactly (Euclidean), drawn where it
// cuts the slice, green when free and red when not; the first hit named.
function poseArm() {
  const q = doubles(arm.dof), b = doubles(6), out = doubles(5 * arm.spheres), codes = wasm._malloc(arm.spheres);
  heapF64(q, arm.dof).set(arm.q);
  heapF64(b, 6).set(arm.base);  // x, y, z, roll, pitch, yaw
  const first = wasm._eodm_robot_check(q, b, arm.unitsPerMetre, out, codes);
  if (first === -2) showError(wasm.UTF8ToString(wasm._eodm_error()));
  const spheres = heapF64(out, 5 * arm.spheres).slice();
  const status = Array.from(wasm.HEAPU8.subarray(codes, codes + arm.spheres));
  [q, b, out, codes].forEach((p) => wasm._free(p));
  arm.result = { first, status, spheres };
  const notFree = status.filter((s) => s !== 0).length;
  $('robot-summary').textContent = `${arm.spheres} spheres, ${notFree} not free`;
  $('robot-hit').textContent = first < 0 ? 'none: the arm is free'
      : `sphere ${first} (${wasm.UTF8ToString(wasm._eodm_robot_sphere_link(first))}), ${kStatus[status[first]]}, ` +
        `distance ${spheres[5 * first + 4].toPrecision(6)}`;
}

function drawArm() {
  for (let i = 0; i < arm.spheres; ++i) {
    const c = arm.result.spheres.slice(5 * i, 5 * i + 3), r = arm.result.spheres[5 * i + 3];
    const off = Math.abs(c[frame.normal] - frame.at);
    const [x, y] = pixelOf(c);
    ctx.beginPath();
    ctx.arc(x, y, r / frame.pixel, 0, 2 * Math.PI);
    const colour = arm.result.status[i] === 0 ? '91, 209, 106' : '255, 90, 79';
    ctx.strokeStyle = `rgba(${colour}, ${off < r ? 1 : 0.35})`;  // faint: above or below the slice
    ctx.lineWidth = i === arm.result.first ? 3 : 1;
    ctx.stroke();
  }
}

async function loadArm() {
  const spec = await fetch('robot.json').then((r) => (r.ok ? r.json() : null)).catch(() => null);
  if (!spec || info.d !== 3) return;
  const bytes = new Uint8Array(await (await fetch('robot.bin')).arrayBuffer());
  const at = wasm._malloc(bytes.length);
  wasm.HEAPU8.set(bytes, at);
  const ok = wasm._eodm_robot_load(at, bytes.length) === 0;
  wasm._free(at);
  if (!ok) { showError(wasm.UTF8ToString(wasm._eodm_error())); return; }
  const dof = wasm._eodm_robot_dof();
  arm = { dof, spheres: wasm._eodm_robot_sphere_count(), base: spec.base, unitsPerMetre: spec.units_per_metre,
          q: new Array(dof).fill(0) };
  $('robot').hidden = false;
  $('robot-base').textContent = spec.base.map((x) => x.toPrecision(6)).join(', ');
  for (let j = 0; j < dof; ++j) {
    const lo = wasm._eodm_robot_limit(j, 0), hi = wasm._eodm_robot_limit(j, 1);
    arm.q[j] = Math.min(hi, Math.max(lo, 0));
    const label = document.createElement('label');
    label.textContent = wasm.UTF8ToString(wasm._eodm_robot_joint_name(j)) + ' ';
    const slider = document.createElement('input');
    Object.assign(slider, { type: 'range', min: lo, max: hi, step: 'any', value: arm.q[j], id: `joint-${j}` });
    slider.addEventListener('input', () => { arm.q[j] = Number(slider.value); poseArm(); redraw(); });
    label.appendChild(slider);
    $('joints').appendChild(label);
  }
  poseArm();
  redraw();
}

// The 3D view, with what the map view shows.
function redrawOrbit(hit) {
  if (info.d !== 3) return;
  const armSpheres = [];
  if (arm && arm.result)
    for (let i = 0; i < arm.spheres; ++i)
      armSpheres.push({ centre: arm.result.spheres.slice(5 * i, 5 * i + 3), radius: arm.result.spheres[5 * i + 3],
                        free: arm.result.status[i] === 0 });
  const probe = sphere && hit ? { centre: sphere.centre, radius: sphere.radius, status: hit.status } : null;
  orbitDraw(frame.normal, frame.at, probe, armSpheres, sliceImage);
}

// The motion: firstContact() of the sphere swept from a to b, drawn as the segment's band in
// the plane (green when free, red up to the first contact), the sphere at the contact.
function checkSegment() {
  const d = info.d, metric = Number($('metric').value);
  const a = doubles(3), b = doubles(3), t = doubles(1);
  heapF64(a, 3).set(segment.a.concat([0, 0, 0]).slice(0, 3));
  heapF64(b, 3).set(segment.b.concat([0, 0, 0]).slice(0, 3));
  segment.status = wasm._eodm_first_contact(a, b, segment.radius, metric, t);
  segment.t = heapF64(t, 1)[0];
  [a, b, t].forEach((ptr) => wasm._free(ptr));
  const fmt = (v) => v.slice(0, d).map((x) => x.toPrecision(10)).join(', ');
  $('segment-from').textContent = fmt(segment.a);
  $('segment-to').textContent = fmt(segment.b);
  $('segment-status').textContent = kStatus[segment.status];
  $('segment-status').className = kStatus[segment.status];
  $('segment-contact').textContent = segment.status === 0 ? 'none: the motion is free'
      : `t = ${segment.t.toPrecision(12)} at ${fmt(segment.a.map((x, k) => x + segment.t * (segment.b[k] - x)))}`;
}

function drawSegment() {
  const [ax, ay] = pixelOf(segment.a), [bx, by] = pixelOf(segment.b);
  const hit = segment.status !== 0 ? segment.t : 1;
  const cx = ax + hit * (bx - ax), cy = ay + hit * (by - ay);
  ctx.lineCap = 'round';
  ctx.lineWidth = Math.max(1, 2 * segment.radius / frame.pixel);
  ctx.strokeStyle = segment.status === 0 ? 'rgba(91, 209, 106, 0.5)' : 'rgba(255, 90, 79, 0.5)';
  ctx.beginPath();
  ctx.moveTo(ax, ay);
  ctx.lineTo(cx, cy);
  ctx.stroke();
  ctx.lineWidth = 1;
  ctx.strokeStyle = '#ffffff';
  ctx.beginPath();
  ctx.moveTo(ax, ay);
  ctx.lineTo(bx, by);
  ctx.stroke();
  if (segment.status !== 0) {
    ctx.strokeStyle = ['#5bd16a', '#ff5a4f', '#f0b429'][segment.status];
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(cx, cy, segment.radius / frame.pixel, 0, 2 * Math.PI);
    ctx.stroke();
  }
}

function redraw() {
  ctx.putImageData(base, 0, 0);
  if (arm && arm.result) drawArm();
  if (segment) {
    checkSegment();
    drawSegment();
  }
  if (!sphere) return redrawOrbit(null);
  const hit = probe();
  const [cx, cy] = pixelOf(sphere.centre);
  const rp = sphere.radius / frame.pixel;
  ctx.lineWidth = 2;
  ctx.strokeStyle = ['#5bd16a', '#ff5a4f', '#f0b429'][hit.status];
  ctx.beginPath();
  if (Number($('metric').value) === 1) ctx.arc(cx, cy, rp, 0, 2 * Math.PI);
  else { ctx.moveTo(cx + rp, cy); ctx.lineTo(cx, cy - rp); ctx.lineTo(cx - rp, cy); ctx.lineTo(cx, cy + rp); ctx.closePath(); }
  ctx.stroke();
  if (hit.depth >= 0) {
    // The closest node's box and the line to the closest point, as they cross the picture's plane.
    const [x0, y0] = pixelOf(hit.lo), [x1, y1] = pixelOf(hit.hi);
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = 1;
    ctx.strokeRect(Math.min(x0, x1), Math.min(y0, y1), Math.abs(x1 - x0), Math.abs(y1 - y0));
    const [px, py] = pixelOf(hit.point);
    ctx.beginPath();
    ctx.moveTo(cx, cy);
    ctx.lineTo(px, py);
    ctx.stroke();
  }
  redrawOrbit(hit);
}

// Mouse: a click places the centre, a drag sets the radius (in the chosen metric, in the plane),
// and after the release the sphere follows the mouse until the next click.
function mouseWorld(e) {
  const r = canvas.getBoundingClientRect();
  return worldOf((e.clientX - r.left) * (canvas.width / r.width), (e.clientY - r.top) * (canvas.height / r.height));
}
function planeDistance(a, b) {
  const du = Math.abs(a[frame.u] - b[frame.u]), dv = Math.abs(a[frame.v] - b[frame.v]);
  return Number($('metric').value) === 1 ? Math.hypot(du, dv) : du + dv;
}
const segmentTool = () => Number($('tool').value) === 1;
canvas.addEventListener('mousedown', (e) => {
  if (!info) return;
  dragging = true;
  if (segmentTool()) {
    const p = mouseWorld(e);
    segment = { a: p, b: p.slice(), radius: Math.max(0, Number($('segment-radius').value) || 0) };
  } else {
    sphere = { centre: mouseWorld(e), radius: 0 };
  }
  redraw();
});
canvas.addEventListener('mousemove', (e) => {
  if (segmentTool()) {
    if (!segment || !dragging) return;
    segment.b = mouseWorld(e);
    return redraw();
  }
  if (!sphere) return;
  const p = mouseWorld(e);
  if (dragging) sphere.radius = planeDistance(sphere.centre, p);
  else sphere.centre = p;
  redraw();
});
window.addEventListener('mouseup', () => { dragging = false; });

$('metric').addEventListener('change', () => { if (info) { draw(); measure(); } });
$('field').addEventListener('change', () => info && draw());
$('tool').addEventListener('change', () => { $('motion').hidden = !segmentTool(); });
$('segment-radius').addEventListener('input', () => {
  if (!segment) return;
  segment.radius = Math.max(0, Number($('segment-radius').value) || 0);
  redraw();
});
$('slice-axis').addEventListener('change', () => info && setFrame());
$('slice-at').addEventListener('input', () => info && setFrame());

// Dropping a .eodm file opens it.
document.addEventListener('dragover', (e) => e.preventDefault());
document.addEventListener('drop', async (e) => {
  e.preventDefault();
  const file = e.dataTransfer.files[0];
  if (file && load(new Uint8Array(await file.arrayBuffer()), file.name)) measure();
});

// The distance query's time here, on the points eodmc view timed natively (for the served map).
function measure() {
  const d = info.d, metric = Number($('metric').value);
  let pts = points && native && native.map === info.name ? points : null;
  if (!pts) {  // a dropped map: uniform points in its extent
    pts = new Float64Array(100000 * d);
    for (let i = 0; i < pts.length; ++i) pts[i] = info.lo[i % d] + Math.random() * (info.hi[i % d] - info.lo[i % d]);
  }
  const n = pts.length / d, at = doubles(pts.length), out = doubles(n);
  heapF64(at, pts.length).set(pts);
  const times = [];
  for (let k = 0; k < 5; ++k) {
    const t = performance.now();
    wasm._eodm_distance_batch(at, n, out, metric);
    times.push((performance.now() - t) * 1e6 / n);
  }
  wasm._free(at);
  wasm._free(out);
  times.sort((a, b) => a - b);
  const here = times[2];
  const there = pts === points ? native[metric === 1 ? 'euclidean_ns' : 'l1_ns'] : null;
  $('speed').textContent = `${here.toFixed(0)} ns in the browser` +
      (there ? `, ${there.toFixed(0)} ns native (${(here / there).toFixed(2)}x)` : '') + `, ${n} points`;
}

// The module's answers at n spheres (points: n * d coordinates; radii: n), in one metric, as
// plain arrays: distance, signed distance and check's status (0 free, 1 collision, 2 outside).
function answers(points, radii, metric) {
  const n = radii.length, at = doubles(points.length), r = doubles(n), dist = doubles(n), signed = doubles(n);
  const codes = wasm._malloc(n);
  heapF64(at, points.length).set(points);
  heapF64(r, n).set(radii);
  wasm._eodm_distance_batch(at, n, dist, metric);
  wasm._eodm_signed_distance_batch(at, n, signed, metric);
  wasm._eodm_check_batch(at, r, n, codes, metric);
  const result = { distance: Array.from(heapF64(dist, n)), signed: Array.from(heapF64(signed, n)),
                   status: Array.from(wasm.HEAPU8.subarray(codes, codes + n)) };
  [at, r, dist, signed, codes].forEach((p) => wasm._free(p));
  return result;
}

orbitControls(() => info && redraw());

async function start() {
  wasm = await createEodmModule();
  native = await fetch('native.json').then((r) => (r.ok ? r.json() : null)).catch(() => null);
  if (native) points = new Float64Array(await (await fetch('points.bin')).arrayBuffer());
  let ok = false;
  if (native && native.atlas) {
    ok = await loadAtlas(native.map);
  } else {
    const r = await fetch('map.eodm');
    ok = r.ok && load(new Uint8Array(await r.arrayBuffer()), native ? native.map : 'map.eodm');
  }
  if (ok) {
    measure();
    await loadArm();
  }
  // For the test (tests/viewer/viewer_test.py): the sphere as the page holds it, in full
  // precision, and the module's answers at any points.
  window.eodmViewer = { info: () => info, sphere: () => sphere, segment: () => segment, arm: () => arm, pixelOf, worldOf,
                        answers, ready: true };
}
start().catch((e) => showError(String(e)));
