// The 3D view of a 3D map (docs/viewer.md): the obstacle boxes in perspective, orbited by
// dragging and zoomed by scrolling, with the slice plane of the map view, the probe sphere and
// the arm's spheres. Plain canvas 2D: every visible box face filled, far faces first.
'use strict';

const orbit = {
  canvas: document.getElementById('orbit'),
  boxes: null,          // Float64Array, lo[3] hi[3] per box, world units
  yaw: -0.7, pitch: 0.55, zoom: 1,
  centre: [0, 0, 0], radius: 1,
};

// The six faces of a box: which corners (bit a of a corner index: hi along axis a), and the
// outward normal.
const kFaces = [
  [[0, 2, 6, 4], [-1, 0, 0]], [[1, 5, 7, 3], [1, 0, 0]],
  [[0, 4, 5, 1], [0, -1, 0]], [[2, 3, 7, 6], [0, 1, 0]],
  [[0, 1, 3, 2], [0, 0, -1]], [[4, 6, 7, 5], [0, 0, 1]],
];

function orbitSetup(boxes, lo, hi) {
  orbit.boxes = boxes;
  orbit.centre = [0, 1, 2].map((a) => (lo[a] + hi[a]) / 2);
  orbit.radius = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2;
  orbit.lo = lo;
  orbit.hi = hi;
  orbit.canvas.hidden = false;
}

// Camera space: z away from the viewer; then perspective onto the canvas.
function orbitCamera() {
  const cy = Math.cos(orbit.yaw), sy = Math.sin(orbit.yaw), cp = Math.cos(orbit.pitch), sp = Math.sin(orbit.pitch);
  const distance = 1.9 * orbit.radius / orbit.zoom;
  const w = orbit.canvas.width, h = orbit.canvas.height, f = 0.9 * Math.min(w, h);
  const view = (p) => {
    const x = p[0] - orbit.centre[0], y = p[1] - orbit.centre[1], z = p[2] - orbit.centre[2];
    const x1 = cy * x + sy * y, y1 = -sy * x + cy * y;             // yaw about z
    const y2 = cp * y1 - sp * z, z2 = sp * y1 + cp * z;           // pitch about x
    return [x1, -z2, y2 + distance];                               // camera: right, down, depth
  };
  const project = (c) => [w / 2 + (f * c[0]) / c[2], h / 2 + (f * c[1]) / c[2]];
  return { view, project, focal: f };
}

// Draws `image` (w x h) onto the screen triangle (p0, p1, p2), whose image corners are (t0, t1,
// t2): the affine map between the two, clipped to the triangle. Two such triangles draw the
// slice's picture on its plane (close to the perspective at this view's distance).
function drawTriangle(ctx, image, t, p) {
  const [[u0, v0], [u1, v1], [u2, v2]] = t, [[x0, y0], [x1, y1], [x2, y2]] = p;
  const det = (u1 - u0) * (v2 - v0) - (u2 - u0) * (v1 - v0);
  if (Math.abs(det) < 1e-12) return;
  const a = ((x1 - x0) * (v2 - v0) - (x2 - x0) * (v1 - v0)) / det;
  const b = ((x2 - x0) * (u1 - u0) - (x1 - x0) * (u2 - u0)) / det;
  const c = ((y1 - y0) * (v2 - v0) - (y2 - y0) * (v1 - v0)) / det;
  const d = ((y2 - y0) * (u1 - u0) - (y1 - y0) * (u2 - u0)) / det;
  ctx.save();
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1, y1);
  ctx.lineTo(x2, y2);
  ctx.closePath();
  ctx.clip();
  ctx.setTransform(a, c, b, d, x0 - a * u0 - b * v0, y0 - c * u0 - d * v0);
  ctx.drawImage(image, 0, 0);
  ctx.restore();
}

function orbitDraw(sliceAxis, sliceAt, probe, armSpheres, sliceImage) {
  const ctx = orbit.canvas.getContext('2d');
  const { view, project, focal } = orbitCamera();
  const origin = view(orbit.centre);
  // A world direction in camera space: the difference of two viewed points.
  const turned = (d) => {
    const c = view([orbit.centre[0] + d[0], orbit.centre[1] + d[1], orbit.centre[2] + d[2]]);
    return [c[0] - origin[0], c[1] - origin[1], c[2] - origin[2]];
  };
  const normals = kFaces.map(([, n]) => turned(n));
  ctx.fillStyle = '#101216';
  ctx.fillRect(0, 0, orbit.canvas.width, orbit.canvas.height);
  const faces = [];
  const n = orbit.boxes.length / 6;
  for (let i = 0; i < n; ++i) {
    const b = orbit.boxes.subarray(6 * i, 6 * i + 6);
    const corners = [];
    for (let k = 0; k < 8; ++k) corners.push(view([k & 1 ? b[3] : b[0], k & 2 ? b[4] : b[1], k & 4 ? b[5] : b[2]]));
    kFaces.forEach(([idx, normal], k) => {
      const q = idx.map((c) => corners[c]);
      if (q.some((c) => c[2] <= 0)) return;  // behind the camera
      // Facing the camera (at the origin of camera space): the normal points back towards it.
      const m = normals[k], centre = [0, 1, 2].map((a) => (q[0][a] + q[2][a]) / 2);
      if (m[0] * centre[0] + m[1] * centre[1] + m[2] * centre[2] >= 0) return;
      const depth = centre[2];
      const light = 0.55 + 0.25 * normal[2] + 0.12 * normal[0] + 0.06 * normal[1];
      faces.push({ depth, p: q.map(project), light });
    });
  }
  faces.sort((a, b) => b.depth - a.depth);
  for (const face of faces) {
    const g = Math.round(255 * face.light);
    ctx.fillStyle = `rgb(${g}, ${g}, ${Math.round(g * 0.95)})`;
    ctx.beginPath();
    face.p.forEach(([x, y], k) => (k ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    ctx.closePath();
    ctx.fill();
  }
  // The slice plane of the map view, outlined.
  const u = sliceAxis === 0 ? 1 : 0, v = sliceAxis === 2 ? 1 : 2;
  const rect = [[0, 0], [1, 0], [1, 1], [0, 1]].map(([a, b]) => {
    const p = [0, 0, 0];
    p[sliceAxis] = sliceAt;
    p[u] = a ? orbit.hi[u] : orbit.lo[u];
    p[v] = b ? orbit.hi[v] : orbit.lo[v];
    return project(view(p));
  });
  if (sliceImage) {
    // The slice's picture: its column 0 at the low u edge, its row 0 at the high v edge.
    const w = sliceImage.width, h = sliceImage.height;
    const corner = [[0, h], [w, h], [w, 0], [0, 0]];  // image points of rect's corners
    ctx.globalAlpha = 0.75;
    drawTriangle(ctx, sliceImage, [corner[0], corner[1], corner[2]], [rect[0], rect[1], rect[2]]);
    drawTriangle(ctx, sliceImage, [corner[0], corner[2], corner[3]], [rect[0], rect[2], rect[3]]);
    ctx.globalAlpha = 1;
  }
  ctx.strokeStyle = 'rgba(80, 170, 255, 0.9)';
  ctx.beginPath();
  rect.forEach(([x, y], k) => (k ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  ctx.closePath();
  ctx.stroke();
  const dot = (p, r, colour) => {
    const c = view(p);
    if (c[2] <= 0) return;
    const [x, y] = project(c);
    ctx.beginPath();
    ctx.arc(x, y, Math.max(2, (focal * r) / c[2]), 0, 2 * Math.PI);
    ctx.strokeStyle = colour;
    ctx.stroke();
  };
  for (const s of armSpheres) dot(s.centre, s.radius, s.free ? '#5bd16a' : '#ff5a4f');
  if (probe) dot(probe.centre, probe.radius, ['#5bd16a', '#ff5a4f', '#f0b429'][probe.status]);
}

// Orbit by dragging, zoom by scrolling; `redraw` draws again.
function orbitControls(redraw) {
  let last = null;
  orbit.canvas.addEventListener('mousedown', (e) => { last = [e.clientX, e.clientY]; });
  window.addEventListener('mouseup', () => { last = null; });
  orbit.canvas.addEventListener('mousemove', (e) => {
    if (!last) return;
    orbit.yaw += (e.clientX - last[0]) * 0.01;
    orbit.pitch = Math.max(-1.5, Math.min(1.5, orbit.pitch + (e.clientY - last[1]) * 0.01));
    last = [e.clientX, e.clientY];
    redraw();
  });
  orbit.canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    orbit.zoom = Math.max(0.3, Math.min(20, orbit.zoom * Math.exp(-e.deltaY * 0.001)));
    redraw();
  }, { passive: false });
}
