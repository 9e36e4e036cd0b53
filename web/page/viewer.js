// The EODM viewer (docs/viewer.md): the map drawn as `eodmc render` draws it (obstacles black,
// the exact distance as a colour ramp, the stored nodes outlined; 3D maps as a movable slice),
// or the signed distance (reds inside obstacles); a probe sphere placed with the mouse, or a
// motion dragged as a segment, answered by the runtime itself compiled to WebAssembly
// (web/src/eodm_wasm.cpp) on the same .eodm bytes the native library reads: a map, or an atlas
// (eodm::Atlas over its manifest and the tiles its queries need, fetched when first needed).
// The view is a box of the map, zoomed with the wheel and moved by dragging with the pan tool.
'use strict';

const kStatus = ['free', 'collision', 'outside'];
const kCanvas = 640;  // the longer side of the picture, pixels
const kError = -2, kMissingTile = -3;  // the module's answers besides its own (eodm_wasm.cpp)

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
let view = null;     // the box shown: {lo: [3], hi: [3]}, world units, within the extent
let atlasDir = null;      // the open atlas's directory in the module's file system
let pageMemory = 0;       // the most bytes of tiles the module holds at once (eodmc view --max-page-memory)
let panFrom = null;       // the world point where a pan began
let busy = 0;             // tasks queued or running (the test waits for none)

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
async function load(bytes, name) {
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
  atlasDir = null;
  await opened(name);
  return true;
}

// A string for the module, in its memory (freed by the caller).
function cString(text) {
  const n = wasm.lengthBytesUTF8(text) + 1, at = wasm._malloc(n);
  wasm.stringToUTF8(text, at, n);
  return at;
}

const fetchBytes = async (path) => {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${path}: ${r.status} ${r.statusText}`);
  return new Uint8Array(await r.arrayBuffer());
};
const byteText = (bytes) => (bytes < 1048576 ? `${(bytes / 1024).toFixed(1)} KiB` : `${(bytes / 1048576).toFixed(1)} MiB`);

// Opens the atlas eodmc view serves (atlas/: its manifest and the tiles it names): the manifest
// is put in the module's in-memory file system in the atlas's layout and eodm::Atlas opens it,
// holding at most pageMemory bytes of tiles at once; the tiles come when a query first needs
// them (withTiles). False (and the message shown) when the runtime refuses the manifest.
let atlasCount = 0;
async function loadAtlas(name) {
  const dir = `/atlas-${++atlasCount}`;
  wasm.FS.mkdir(dir);
  wasm.FS.mkdir(`${dir}/tiles`);
  wasm.FS.writeFile(`${dir}/manifest.eodm-atlas`, await fetchBytes('atlas/manifest.eodm-atlas'), { canOwn: true });
  const at = cString(dir), status = wasm._eodm_atlas_open(at, pageMemory);
  wasm._free(at);
  wasm.FS.unlink(`${dir}/manifest.eodm-atlas`);  // the module's atlas holds its own copy
  if (status !== 0) {
    showError(wasm.UTF8ToString(wasm._eodm_error()));
    return false;
  }
  atlasDir = dir;
  await opened(name, native.view);
  return true;
}

// Tile i's file from eodmc view into the atlas's directory, where the module maps it from; its path.
async function fetchTile(tile) {
  const file = wasm.UTF8ToString(wasm._eodm_tile_file(tile));
  const bytes = await fetchBytes(`atlas/${file}`);
  wasm.FS.writeFile(`${atlasDir}/${file}`, bytes, { canOwn: true });
  return `${atlasDir}/${file}`;
}
function removeTileFile(path) {
  try { wasm.FS.unlink(path); } catch (e) { /* two records of one file: removed already */ }
}

// What a call that needs more tiles at once than the page may hold throws.
class TooManyTiles extends Error {}

// Runs `call` (a module call, eodm_wasm.cpp) until it answers, fetching each atlas tile it finds
// missing and calling it again: its answer. A tile's file is removed once a later call got past
// it, mapped (the module read it into its memory). A tile missed twice in one run was unloaded
// by the cap in between: the call needs more tiles at once than the page may hold.
async function withTiles(call) {
  const fetched = new Set(), written = [];
  try {
    for (;;) {
      const answer = call();
      if (answer === kError) throw new Error(wasm.UTF8ToString(wasm._eodm_error()));
      if (answer !== kMissingTile) return answer;
      written.splice(0).forEach(removeTileFile);
      const tile = wasm._eodm_missing_tile();
      if (fetched.has(tile))
        throw new TooManyTiles(`this needs more tiles at once than the page may hold (${byteText(pageMemory)}, eodmc view ` +
                               '--max-page-memory)');
      fetched.add(tile);
      written.push(await fetchTile(tile));
    }
  } finally {
    written.forEach(removeTileFile);
  }
}

// Runs task() with the tiles whose cubes meet `box` ({lo, hi}) fetched first, several at a time,
// those not held yet, up to half of what the page may hold: the calls it makes then find most
// of the tiles they need (each tile found missing costs a round trip and the queries of a part
// again, inParts). Their files are removed once it has ended.
async function withTilesMeeting(box, task) {
  if (!atlasDir) return task();
  const d = info.d, room = 1 << 16, lo = doubles(d), hi = doubles(d), ids = wasm._malloc(4 * room);
  heapF64(lo, d).set(box.lo.slice(0, d));
  heapF64(hi, d).set(box.hi.slice(0, d));
  const count = Math.min(room, wasm._eodm_tiles_meeting(lo, hi, ids, room));
  const wanted = Array.from(new Int32Array(wasm.HEAPU8.buffer, ids, count));
  [lo, hi, ids].forEach((p) => wasm._free(p));
  const files = new Map();  // file -> a tile of it (records may share a file)
  let bytes = 0;
  for (const tile of wanted) {
    if (wasm._eodm_tile_mapped(tile) || (bytes += wasm._eodm_tile_bytes(tile)) > pageMemory / 2) continue;
    files.set(wasm.UTF8ToString(wasm._eodm_tile_file(tile)), tile);
  }
  const queue = Array.from(files.values()), written = [];
  const fetcher = async () => { while (queue.length) written.push(await fetchTile(queue.pop())); };
  try {
    await Promise.all(Array.from({ length: 8 }, fetcher));
    return await task();
  } finally {
    written.forEach(removeTileFile);
  }
}

// A batch call over `count` points, as withTiles runs a call: call(first, n) asks for points
// [first, first + n). It is asked in parts of kPart points, so that a tile found missing costs
// the queries of one part again, not of the whole batch. Where a part needs more tiles at once
// than the page may hold, its halves are asked one after the other, down to single points: a
// batch fails only where one query does.
const kPart = 256;
async function inParts(count, call, first = 0) {
  if (count > kPart) {
    for (let k = 0; k < count; k += kPart) await inParts(Math.min(kPart, count - k), call, first + k);
    return;
  }
  try {
    await withTiles(() => call(first, count));
  } catch (e) {
    if (!(e instanceof TooManyTiles) || count <= 1) throw e;
    const half = Math.floor(count / 2);
    await inParts(half, call, first);
    await inParts(count - half, call, first + half);
  }
}

// The page's work, one task at a time, in order (a draw may wait for tiles while the mouse moves
// on); an error is shown. A redraw asked for while one waits to run is that one.
let work = Promise.resolve();
function queued(task) {
  ++busy;
  work = work.then(task).catch((e) => showError(String(e.message || e))).finally(() => --busy);
  return work;
}
let redrawWaiting = false;
function requestRedraw() {
  if (redrawWaiting) return work;
  redrawWaiting = true;
  return queued(async () => {
    redrawWaiting = false;
    await redraw();
  });
}

// The open map's or atlas's properties, and the panel and the picture made anew for it, showing
// `box` (lo[d], hi[d]; the whole extent by default).
async function opened(name, box = null) {
  $('error').hidden = true;
  const d = wasm._eodm_dimension();
  info = {
    name, d, levels: wasm._eodm_levels(), voxel: wasm._eodm_voxel_size(),
    lo: [0, 1, 2].map((a) => (a < d ? wasm._eodm_extent(a, 0) : 0)),
    hi: [0, 1, 2].map((a) => (a < d ? wasm._eodm_extent(a, 1) : 0)),
    rowsDown: (await withTiles(() => wasm._eodm_rows_down())) === 1,  // render's rule for which way the rows run
    tiles: wasm._eodm_tile_count(),  // 0 for a map
  };
  view = box ? { lo: [0, 1, 2].map((a) => (a < d ? box[a] : 0)), hi: [0, 1, 2].map((a) => (a < d ? box[d + a] : 0)) }
             : { lo: info.lo.slice(), hi: info.hi.slice() };
  $('title').textContent = name;
  $('map-name').textContent = name;
  $('dimension').textContent = `${d}D, levels ${info.levels}, voxel ${info.voxel}`;
  $('tiles').hidden = $('tiles-label').hidden = !info.tiles;
  if (info.tiles)
    $('tiles').textContent = `${info.tiles} tiles of edge ${wasm._eodm_tile_edge()}, halo ${wasm._eodm_tile_halo()}; ` +
                             `at most ${byteText(pageMemory)} of them held at once`;
  $('slice-controls').hidden = d !== 3;
  $('orbit').hidden = d !== 3;
  if (arm && d !== 3) {  // the arm stands in 3D maps only
    arm = null;
    $('robot').hidden = true;
  }
  sphere = null;
  segment = null;
  $('segment-radius').value = String(2 * info.voxel);
  await setFrame();
}

// What the module holds: a map's leaves, nodes and bytes, or those of the tiles it has now; the
// 3D view's boxes of them, within the view.
let shownHeld = '';  // what showHeld() last showed
function showHeld() {
  const key = `${wasm._eodm_held_changes()} ${view.lo} ${view.hi}`;
  if (key === shownHeld) return;
  shownHeld = key;
  $('leaves').textContent = wasm._eodm_leaf_count().toLocaleString('en');
  $('nodes').textContent = wasm._eodm_node_count().toLocaleString('en');
  const bytes = wasm._eodm_byte_size();
  $('memory').textContent = info.tiles ? `${(bytes / 1024).toFixed(1)} KiB (the tiles held now, as the module holds them)`
                                        : `${(bytes / 1024).toFixed(1)} KiB (the file, read in place)`;
  if (info.d !== 3) return;
  const count = wasm._eodm_box_count(), at = doubles(6 * count), all = heapF64(at, 6 * count), kept = [];
  wasm._eodm_boxes(at);
  for (let i = 0; i < count; ++i) {
    const lo = [0, 1, 2].map((a) => Math.max(all[6 * i + a], view.lo[a]));
    const hi = [0, 1, 2].map((a) => Math.min(all[6 * i + 3 + a], view.hi[a]));
    if (lo.every((x, a) => x < hi[a])) kept.push(...lo, ...hi);
  }
  wasm._free(at);
  orbitSetup(Float64Array.from(kept), view.lo, view.hi);
}

// The plane: the view's rectangle across u (columns) and v (rows: up, or down where the map's
// source draws its first row on top), at `at` along `normal`.
async function setFrame() {
  const normal = info.d === 3 ? Number($('slice-axis').value) : 2;
  const u = normal === 0 ? 1 : 0, v = normal === 2 ? 1 : 2;
  const lo = view.lo, hi = view.hi;
  const t = Number($('slice-at').value) / 1000;
  const at = info.d === 3 ? lo[normal] + t * (hi[normal] - lo[normal]) : 0;
  const pixel = Math.max(hi[u] - lo[u], hi[v] - lo[v]) / kCanvas;
  frame = { normal, u, v, at, pixel, rowsDown: info.rowsDown, width: Math.max(1, Math.ceil((hi[u] - lo[u]) / pixel - 1e-9)),
            height: Math.max(1, Math.ceil((hi[v] - lo[v]) / pixel - 1e-9)) };
  if (info.d === 3) $('slice-value').textContent = `${'xyz'[normal]} = ${at.toFixed(3)}`;
  $('view-box').textContent = [0, 1, 2].slice(0, info.d).map((a) => `${+view.lo[a].toPrecision(6)}..${+view.hi[a].toPrecision(6)}`)
                                                    .join(' × ');
  canvas.width = frame.width;
  canvas.height = frame.height;
  await draw();
}

// Shows `box` ({lo, hi}, clipped to the extent); when it needs more tiles at once than the page
// may hold, the box shown before comes back, with the message.
async function showView(box) {
  const before = view;
  view = { lo: box.lo.map((x, a) => Math.max(info.lo[a], x)), hi: box.hi.map((x, a) => Math.min(info.hi[a], x)) };
  try {
    await setFrame();
    $('error').hidden = true;
  } catch (e) {
    view = before;
    await setFrame();
    throw e;
  }
}

// The view zoomed by `factor` about the world point p (across the picture's plane), or moved
// by `shift`; it stays within the extent and at least 4 voxels across.
function zoomedView(p, factor) {
  const box = { lo: view.lo.slice(), hi: view.hi.slice() };
  for (const a of [frame.u, frame.v]) {
    const size = Math.min(info.hi[a] - info.lo[a], Math.max(4 * info.voxel, (view.hi[a] - view.lo[a]) * factor));
    const lo = Math.min(info.hi[a] - size, Math.max(info.lo[a], p[a] - (p[a] - view.lo[a]) * size / (view.hi[a] - view.lo[a])));
    box.lo[a] = lo;
    box.hi[a] = lo + size;
  }
  return box;
}
function movedView(shift) {
  const box = { lo: view.lo.slice(), hi: view.hi.slice() };
  for (const a of [frame.u, frame.v]) {
    const s = Math.min(info.hi[a] - view.hi[a], Math.max(info.lo[a] - view.lo[a], shift[a]));
    box.lo[a] += s;
    box.hi[a] += s;
  }
  return box;
}

// World coordinates of a pixel's centre (or of any point of the canvas, in pixels).
function worldOf(col, row) {
  const p = [0, 0, 0];
  p[frame.normal] = frame.at;
  p[frame.u] = view.lo[frame.u] + col * frame.pixel;
  p[frame.v] = view.lo[frame.v] + (frame.rowsDown ? row : frame.height - row) * frame.pixel;
  return p.slice(0, info.d === 2 ? 2 : 3);
}
function pixelOf(p) {
  const fromLow = (p[frame.v] - view.lo[frame.v]) / frame.pixel;
  return [(p[frame.u] - view.lo[frame.u]) / frame.pixel, frame.rowsDown ? fromLow : frame.height - fromLow];
}

// The map: one distance and one node per pixel centre, in batch calls a row at a time (an
// atlas's tiles come as the rows need them).
async function draw() {
  const n = frame.width * frame.height, d = info.d, w = frame.width;
  const pts = doubles(w * d), dist = doubles(w), node = doubles(w);
  const ds = new Float64Array(n), nodes = new Float64Array(n);
  const tiles = info.tiles ? new Float64Array(n) : null;  // an atlas's tile at each pixel, for its borders
  const signed = Number($('field').value) === 1, metric = Number($('metric').value);
  const plane = { lo: view.lo.slice(), hi: view.hi.slice() };  // the view's rectangle at the slice
  plane.lo[frame.normal] = plane.hi[frame.normal] = frame.at;
  try {
    await withTilesMeeting(plane, async () => { for (let row = 0; row < frame.height; ++row) {
      const p = heapF64(pts, w * d);
      for (let col = 0; col < w; ++col) p.set(worldOf(col + 0.5, row + 0.5), col * d);
      await inParts(w, (k, n) => (signed ? wasm._eodm_signed_distance_batch(pts + 8 * d * k, n, dist + 8 * k, metric)
                                         : wasm._eodm_distance_batch(pts + 8 * d * k, n, dist + 8 * k, metric)));
      await inParts(w, (k, n) => wasm._eodm_node_batch(pts + 8 * d * k, n, node + 8 * k));
      ds.set(heapF64(dist, w), row * w);
      nodes.set(heapF64(node, w), row * w);
      if (tiles) {
        wasm._eodm_tile_batch(pts, w, node);
        tiles.set(heapF64(node, w), row * w);
      }
    } });
  } finally {
    [pts, dist, node].forEach((ptr) => wasm._free(ptr));
  }
  showHeld();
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
  await redraw();
}

// The probe sphere: the runtime's check() and closest() at its centre.
async function probe() {
  const d = info.d, metric = Number($('metric').value);
  const c = doubles(3), out = doubles(11), out1 = doubles(1);
  heapF64(c, 3).set(sphere.centre.concat([0, 0, 0]).slice(0, 3));
  let status, r, code, signed;
  try {
    status = await withTiles(() => wasm._eodm_probe(c, sphere.radius, metric, out));
    r = heapF64(out, 11).slice();
    code = wasm.UTF8ToString(wasm._eodm_probe_code());
    await withTiles(() => wasm._eodm_signed_distance_batch(c, 1, out1, metric));
    signed = heapF64(out1, 1)[0];
  } finally {
    [c, out, out1].forEach((ptr) => wasm._free(ptr));
  }
  const fmt = (v) => v.slice(0, d).map((x) => x.toPrecision(10)).join(', ');
  $('centre').textContent = fmt(sphere.centre);
  $('radius').textContent = sphere.radius.toPrecision(10);
  $('status').textContent = kStatus[status];
  $('status').className = kStatus[status];
  $('distance').textContent = isNaN(r[0]) ? 'outside the map' : r[0] === Infinity ? 'no obstacle' : r[0].toPrecision(17);
  $('node').textContent = r[1] >= 0 ? `${code || '(root)'} (depth ${r[1]}), [${fmt(r.slice(5, 8))}] .. [${fmt(r.slice(8, 11))}]` : '-';
  $('point').textContent = r[1] >= 0 ? fmt(r.slice(2, 5)) : '-';
  $('signed').textContent = isNaN(signed) ? 'outside the map' : signed === Infinity ? 'no obstacle' : signed.toPrecision(17);
  return { status, distance: r[0], depth: r[1], point: r.slice(2, 2 + d), lo: r.slice(5, 5 + d), hi: r.slice(8, 8 + d) };
}

// The arm at its sliders' joint values: every sphere checked exactly (Euclidean), drawn where it
// cuts the slice, green when free and red when not; the first hit named.
async function poseArm() {
  const q = doubles(arm.dof), b = doubles(6), out = doubles(5 * arm.spheres), codes = wasm._malloc(arm.spheres);
  let first, spheres, status;
  try {
    heapF64(q, arm.dof).set(arm.q);
    heapF64(b, 6).set(arm.base);  // x, y, z, roll, pitch, yaw
    first = await withTiles(() => wasm._eodm_robot_check(q, b, arm.unitsPerMetre, out, codes));
    spheres = heapF64(out, 5 * arm.spheres).slice();
    status = Array.from(wasm.HEAPU8.subarray(codes, codes + arm.spheres));
  } finally {
    [q, b, out, codes].forEach((p) => wasm._free(p));
  }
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
    slider.addEventListener('input', () => { arm.q[j] = Number(slider.value); arm.moved = true; requestRedraw(); });
    label.appendChild(slider);
    $('joints').appendChild(label);
  }
  arm.moved = true;
  await redraw();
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
async function checkSegment() {
  const d = info.d, metric = Number($('metric').value);
  const a = doubles(3), b = doubles(3), t = doubles(1);
  try {
    heapF64(a, 3).set(segment.a.concat([0, 0, 0]).slice(0, 3));
    heapF64(b, 3).set(segment.b.concat([0, 0, 0]).slice(0, 3));
    segment.status = await withTiles(() => wasm._eodm_first_contact(a, b, segment.radius, metric, t));
    segment.t = heapF64(t, 1)[0];
  } finally {
    [a, b, t].forEach((ptr) => wasm._free(ptr));
  }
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

async function redraw() {
  if (arm && arm.moved) {
    arm.moved = false;
    await poseArm();
  }
  if (segment) await checkSegment();
  const hit = sphere ? await probe() : null;
  // Drawn once every answer is in: the picture never shows a half-updated state.
  ctx.putImageData(base, 0, 0);
  if (arm && arm.result) drawArm();
  if (segment) drawSegment();
  showHeld();
  if (!sphere) return redrawOrbit(null);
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
const kTools = { sphere: 0, segment: 1, pan: 2 };  // the mouse's tools, as the page's select numbers them
const tool = () => Number($('tool').value);
canvas.addEventListener('mousedown', (e) => {
  if (!info) return;
  dragging = true;
  const p = mouseWorld(e);
  if (tool() === kTools.pan) {
    panFrom = p;
    return;
  }
  if (tool() === kTools.segment) segment = { a: p, b: p.slice(), radius: Math.max(0, Number($('segment-radius').value) || 0) };
  else sphere = { centre: p, radius: 0 };
  requestRedraw();
});
canvas.addEventListener('mousemove', (e) => {
  if (!info || tool() === kTools.pan) return;
  if (tool() === kTools.segment) {
    if (!segment || !dragging) return;
    segment.b = mouseWorld(e);
    return requestRedraw();
  }
  if (!sphere) return;
  const p = mouseWorld(e);
  if (dragging) sphere.radius = planeDistance(sphere.centre, p);
  else sphere.centre = p;
  requestRedraw();
});
// A pan moves the view by the drag once the button is let go: the picture is drawn then.
window.addEventListener('mouseup', (e) => {
  dragging = false;
  if (!panFrom) return;
  const to = mouseWorld(e), shift = panFrom.map((x, a) => x - to[a]);
  panFrom = null;
  queued(() => showView(movedView(shift.concat([0, 0, 0]))));
});
canvas.addEventListener('wheel', (e) => {
  if (!info) return;
  e.preventDefault();
  const p = mouseWorld(e).concat([0, 0, 0]);
  queued(() => showView(zoomedView(p, e.deltaY > 0 ? 1.25 : 0.8)));
}, { passive: false });
$('view-all').addEventListener('click', () => info && queued(() => showView({ lo: info.lo, hi: info.hi })));

$('metric').addEventListener('change', () => info && queued(async () => { await draw(); await measure(); }));
$('field').addEventListener('change', () => info && queued(draw));
$('tool').addEventListener('change', () => { $('motion').hidden = tool() !== kTools.segment; });
$('segment-radius').addEventListener('input', () => {
  if (!segment) return;
  segment.radius = Math.max(0, Number($('segment-radius').value) || 0);
  requestRedraw();
});
$('slice-axis').addEventListener('change', () => info && queued(setFrame));
$('slice-at').addEventListener('input', () => info && queued(setFrame));

// Dropping a .eodm file opens it.
document.addEventListener('dragover', (e) => e.preventDefault());
document.addEventListener('drop', (e) => {
  e.preventDefault();
  const file = e.dataTransfer.files[0];
  if (file) queued(async () => { if (await load(new Uint8Array(await file.arrayBuffer()), file.name)) await measure(); });
});

// The distance query's time here, on the points eodmc view timed natively (for the served map:
// uniform in the box it showed first), once a first pass has brought the tiles they need.
async function measure() {
  const d = info.d, metric = Number($('metric').value);
  let pts = points && native && native.map === info.name ? points : null;
  if (!pts) {  // a dropped map: uniform points in its extent
    pts = new Float64Array(100000 * d);
    for (let i = 0; i < pts.length; ++i) pts[i] = info.lo[i % d] + Math.random() * (info.hi[i % d] - info.lo[i % d]);
  }
  const n = pts.length / d, at = doubles(pts.length), out = doubles(n);
  const times = [];
  try {
    heapF64(at, pts.length).set(pts);
    const box = native && native.view && pts === points ? { lo: native.view.slice(0, d), hi: native.view.slice(d) } : view;
    await withTilesMeeting(box, () => inParts(n, (k, m) => wasm._eodm_distance_batch(at + 8 * d * k, m, out + 8 * k, metric)));
    for (let k = 0; k < 5; ++k) {
      const t = performance.now();
      if (wasm._eodm_distance_batch(at, n, out, metric) !== 0) break;  // a tile unloaded meanwhile: not timed
      times.push((performance.now() - t) * 1e6 / n);
    }
  } finally {
    wasm._free(at);
    wasm._free(out);
  }
  if (times.length < 5) {
    $('speed').textContent = `not timed: its ${n} points need more tiles than the page may hold at once`;
    return;
  }
  times.sort((a, b) => a - b);
  const here = times[2];
  const there = pts === points ? native[metric === 1 ? 'euclidean_ns' : 'l1_ns'] : null;
  $('speed').textContent = `${here.toFixed(0)} ns in the browser` +
      (there ? `, ${there.toFixed(0)} ns native (${(here / there).toFixed(2)}x)` : '') + `, ${n} points`;
}

// The module's answers at n spheres (points: n * d coordinates; radii: n), in one metric, as
// plain arrays: distance, signed distance and check's status (0 free, 1 collision, 2 outside).
async function answers(points, radii, metric) {
  const n = radii.length, at = doubles(points.length), r = doubles(n), dist = doubles(n), signed = doubles(n);
  const codes = wasm._malloc(n);
  try {
    heapF64(at, points.length).set(points);
    heapF64(r, n).set(radii);
    const d = points.length / n;
    await inParts(n, (k, m) => wasm._eodm_distance_batch(at + 8 * d * k, m, dist + 8 * k, metric));
    await inParts(n, (k, m) => wasm._eodm_signed_distance_batch(at + 8 * d * k, m, signed + 8 * k, metric));
    await inParts(n, (k, m) => wasm._eodm_check_batch(at + 8 * d * k, r + 8 * k, m, codes + k, metric));
    return { distance: Array.from(heapF64(dist, n)), signed: Array.from(heapF64(signed, n)),
             status: Array.from(wasm.HEAPU8.subarray(codes, codes + n)) };
  } finally {
    [at, r, dist, signed, codes].forEach((p) => wasm._free(p));
  }
}

orbitControls(() => info && requestRedraw());

async function start() {
  wasm = await createEodmModule();
  native = await fetch('native.json').then((r) => (r.ok ? r.json() : null)).catch(() => null);
  if (native) points = new Float64Array(await (await fetch('points.bin')).arrayBuffer());
  try {
    let ok = false;
    if (native && native.atlas) {
      pageMemory = native.page_memory;
      ok = await loadAtlas(native.map);
    } else {
      const r = await fetch('map.eodm');
      ok = r.ok && await load(new Uint8Array(await r.arrayBuffer()), native ? native.map : 'map.eodm');
    }
    if (ok) {
      await measure();
      await loadArm();
    }
  } catch (e) {  // a tile the first view needs is refused: nothing is shown
    info = null;
    showError(String(e.message || e));
  }
  // For the test (tests/viewer/viewer_test.py): the sphere as the page holds it, in full
  // precision, the view, whether work is under way, and the module's answers at any points
  // (a promise), with the bytes of tiles it holds.
  window.eodmViewer = { info: () => info, sphere: () => sphere, segment: () => segment, arm: () => arm, pixelOf, worldOf,
                        view: () => view, busy: () => busy > 0, heldBytes: () => wasm._eodm_mapped_bytes(),
                        answers: (p, r, m) => {
                          let result = null;
                          return queued(async () => { result = await answers(p, r, m); }).then(() => result);
                        },
                        ready: true };
}
start().catch((e) => showError(String(e.message || e)));
