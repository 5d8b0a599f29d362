// The vmcs replay viewer: decodes the recording embedded in the page (docs/recording.md)
// and draws it with three.js. Bundled with three.js into one script at build time, so the
// page needs no network. Frame z is up (world frame of the run: x east, y north, z up, m).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

const FRAME_MAGIC = 0x52464d56;
const FLAG_CONNECTED = 1, FLAG_COLLISION = 2;
const GATEWAY = -1, NO_HOP = -2;
const CHECKPOINT_EVERY = 100;  // frames between stored copies of every target's remaining load

function b64(s) {
  const bin = atob(s);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function lerpColor(stops, t) {
  const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2);
  return new THREE.Color(stops[i]).lerp(new THREE.Color(stops[i + 1]), x - i);
}
const LOAD_STOPS = ['#1f4fd1', '#8a3fb0', '#d62020'];
const HEIGHT_STOPS = ['#ffffe5', '#fee391', '#fe9929', '#cc4c02', '#662506'];
const ROUTE_COLOR = 0x1f5fbf;  // planned routes (centralized-ompl)

/** Decodes the frames into flat typed arrays (the same layout the C++ writer uses). */
function decode(payload) {
  const h = payload.header;
  const n = h.num_uvs, nt = h.num_targets, nf = h.frames;
  const bytes = b64(payload.frames_b64);
  const dv = new DataView(bytes.buffer);
  const rec = {
    h, n, nt, nf,
    time: new Float64Array(nf), pos: new Float32Array(nf * n * 3), load: new Float32Array(nf * n),
    hops: new Int16Array(nf * n), trueHops: new Int16Array(nf * n), next: new Int16Array(nf * n * 2),
    flags: new Uint8Array(nf * n), collisions: new Uint32Array(nf),
    tPos: new Float32Array(nt * 3), tInit: new Float32Array(nt), tSpawn: new Int32Array(nt).fill(2147483647),
    updStart: new Uint32Array(nf + 1), updId: [], updVal: [], spawnStart: new Uint32Array(nf + 1), spawnId: [],
  };
  let at = 0;
  for (let f = 0; f < nf; f++) {
    if (dv.getUint32(at, true) !== FRAME_MAGIC) throw new Error('recording: bad frame ' + f);
    rec.time[f] = dv.getFloat64(at + 4, true);
    const ns = dv.getUint32(at + 12, true), nu = dv.getUint32(at + 16, true);
    rec.collisions[f] = dv.getUint32(at + 20, true);
    at += 28;
    rec.spawnStart[f] = rec.spawnId.length;
    for (let i = 0; i < n; i++, at += 28) {
      const k = f * n + i;
      rec.pos[3 * k] = dv.getFloat32(at, true);
      rec.pos[3 * k + 1] = dv.getFloat32(at + 4, true);
      rec.pos[3 * k + 2] = dv.getFloat32(at + 8, true);
      rec.load[k] = dv.getFloat32(at + 12, true);
      rec.hops[k] = dv.getInt16(at + 16, true);
      rec.trueHops[k] = dv.getInt16(at + 18, true);
      rec.next[2 * k] = dv.getInt16(at + 20, true);
      rec.next[2 * k + 1] = dv.getInt16(at + 22, true);
      rec.flags[k] = dv.getUint8(at + 24);
    }
    for (let s = 0; s < ns; s++, at += 24) {
      const id = dv.getUint32(at, true);
      rec.tPos[3 * id] = dv.getFloat32(at + 4, true);
      rec.tPos[3 * id + 1] = dv.getFloat32(at + 8, true);
      rec.tPos[3 * id + 2] = dv.getFloat32(at + 12, true);
      rec.tInit[id] = dv.getFloat32(at + 16, true);
      rec.tSpawn[id] = f;
      rec.spawnId.push(id);
    }
    rec.updStart[f] = rec.updId.length;
    for (let u = 0; u < nu; u++, at += 8) {
      rec.updId.push(dv.getUint32(at, true));
      rec.updVal.push(dv.getFloat32(at + 4, true));
    }
  }
  rec.updStart[nf] = rec.updId.length;
  rec.spawnStart[nf] = rec.spawnId.length;
  if (at !== bytes.length) throw new Error('recording: ' + (bytes.length - at) + ' trailing bytes');
  // Checkpoints of the remaining load (NaN = not spawned yet) for random access by the slider.
  rec.checkpoints = [];
  const r = new Float32Array(nt).fill(NaN);
  for (let f = 0; f < nf; f++) {
    applyFrameTargets(rec, r, f);
    if (f % CHECKPOINT_EVERY === 0) rec.checkpoints.push(r.slice());
  }
  const ob = b64(payload.obstacles_b64);
  const odv = new DataView(ob.buffer);
  rec.voxels = new Uint16Array(ob.length / 2);
  for (let i = 0; i < rec.voxels.length; i++) rec.voxels[i] = odv.getUint16(2 * i, true);
  // The station's sensed map (f32 x, y, z, time per cell), sorted by the time each cell was
  // learnt, so a frame shows a prefix of it.
  const sb = b64(payload.sensed_b64 || '');
  const sdv = new DataView(sb.buffer);
  const ns = sb.length / 16;
  const cells = [];
  for (let c = 0; c < ns; c++) {
    const at = (k) => sdv.getFloat32(16 * c + 4 * k, true);
    cells.push([at(0), at(1), at(2), at(3)]);
  }
  cells.sort((a, b) => a[3] - b[3]);
  rec.sensed = cells;
  return rec;
}

function applyFrameTargets(rec, r, f) {
  for (let s = rec.spawnStart[f]; s < rec.spawnStart[f + 1]; s++) r[rec.spawnId[s]] = rec.tInit[rec.spawnId[s]];
  for (let u = rec.updStart[f]; u < rec.updStart[f + 1]; u++) r[rec.updId[u]] = rec.updVal[u];
}

function remainingAt(rec, f) {
  const c = Math.floor(f / CHECKPOINT_EVERY);
  const r = rec.checkpoints[c].slice();
  for (let g = c * CHECKPOINT_EVERY + 1; g <= f; g++) applyFrameTargets(rec, r, g);
  return r;
}

function main() {
  const payload = JSON.parse(document.getElementById('vmcs-data').textContent);
  const rec = decode(payload);
  const h = rec.h;
  const lo = new THREE.Vector3(...h.world.min_m), hi = new THREE.Vector3(...h.world.max_m);
  const size = hi.clone().sub(lo), centre = lo.clone().add(hi).multiplyScalar(0.5);
  const diag = size.length();

  const container = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(container.clientWidth, container.clientHeight);
  renderer.setClearColor(0xf4f4f0);
  container.appendChild(renderer.domElement);
  const labelRenderer = new CSS2DRenderer();
  labelRenderer.setSize(container.clientWidth, container.clientHeight);
  labelRenderer.domElement.style.position = 'absolute';
  labelRenderer.domElement.style.top = '0';
  labelRenderer.domElement.style.pointerEvents = 'none';
  container.appendChild(labelRenderer.domElement);

  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(45, container.clientWidth / container.clientHeight, diag / 1000, diag * 10);
  camera.up.set(0, 0, 1);
  camera.position.set(centre.x - 0.55 * diag, centre.y - 0.75 * diag, centre.z + 0.55 * diag);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  scene.add(new THREE.AmbientLight(0xffffff, 0.75));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(0.3, -0.5, 1).multiplyScalar(diag);
  scene.add(sun);

  // World box and a 10 m (or suitable) floor grid.
  scene.add(new THREE.Box3Helper(new THREE.Box3(lo, hi), 0x999999));
  const step = Math.pow(10, Math.floor(Math.log10(Math.max(size.x, size.y) / 5)));
  const grid = new THREE.GridHelper(Math.max(size.x, size.y), Math.round(Math.max(size.x, size.y) / step), 0xbbbbbb, 0xdddddd);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(centre.x, centre.y, lo.z);
  scene.add(grid);
  document.getElementById('scale').textContent = 'grid: ' + step + ' m';

  // Obstacles: one instanced cube per recorded surface voxel, shaded by height.
  const res = h.obstacles.resolution_m, orig = h.obstacles.origin_m;
  const nvox = rec.voxels.length / 3;
  let obstacleMesh = null;
  if (nvox > 0) {
    obstacleMesh = new THREE.InstancedMesh(new THREE.BoxGeometry(res, res, res),
      new THREE.MeshLambertMaterial({ transparent: true, opacity: 0.8 }), nvox);
    const m = new THREE.Matrix4();
    let zmax = lo.z + 1e-6;
    for (let v = 0; v < nvox; v++) zmax = Math.max(zmax, orig[2] + (rec.voxels[3 * v + 2] + 1) * res);
    for (let v = 0; v < nvox; v++) {
      const z = orig[2] + (rec.voxels[3 * v + 2] + 0.5) * res;
      m.makeTranslation(orig[0] + (rec.voxels[3 * v] + 0.5) * res, orig[1] + (rec.voxels[3 * v + 1] + 0.5) * res, z);
      obstacleMesh.setMatrixAt(v, m);
      obstacleMesh.setColorAt(v, lerpColor(HEIGHT_STOPS, (z - lo.z) / (zmax - lo.z)));
    }
    scene.add(obstacleMesh);
  }

  // The station's sensed map (world.sensing_map): cyan cubes, those learnt by the frame's time.
  let sensedMesh = null;
  if (rec.sensed.length > 0) {
    const sres = (h.sensed && h.sensed.resolution_m) || res || 0.5;
    sensedMesh = new THREE.InstancedMesh(new THREE.BoxGeometry(0.8 * sres, 0.8 * sres, 0.8 * sres),
      new THREE.MeshLambertMaterial({ color: 0x0aa5c0, transparent: true, opacity: 0.7 }), rec.sensed.length);
    const sm = new THREE.Matrix4();
    rec.sensed.forEach((c, k) => { sm.makeTranslation(c[0], c[1], c[2]); sensedMesh.setMatrixAt(k, sm); });
    sensedMesh.count = 0;
    scene.add(sensedMesh);
  } else {
    document.getElementById('sensed-layer').style.display = 'none';
  }
  /** Cells of the sensed map learnt by time t (s): a prefix of the time-sorted list. */
  function sensedBy(t) {
    let a = 0, b = rec.sensed.length;
    const tol = 1e-6 + 1e-7 * Math.abs(t);  // the cell times are f32
    while (a < b) { const c = (a + b) >> 1; if (rec.sensed[c][3] <= t + tol) a = c + 1; else b = c; }
    return a;
  }

  // Gateway (black cone) and station (green cube).
  const mark = Math.max(diag * 0.008, 0.1);
  const gw = new THREE.Mesh(new THREE.ConeGeometry(mark * 1.2, mark * 3, 16), new THREE.MeshLambertMaterial({ color: 0x111111 }));
  gw.rotation.x = Math.PI / 2;
  gw.position.set(...h.gateway_m);
  scene.add(gw);
  const st = new THREE.Mesh(new THREE.BoxGeometry(mark * 1.6, mark * 1.6, mark * 1.6), new THREE.MeshLambertMaterial({ color: 0x2a9d2a }));
  st.position.set(h.station_m[0], h.station_m[1], h.station_m[2] - mark * 2);
  scene.add(st);

  // UVs: spheres of the body radius, enlarged to stay visible on large maps.
  const uvR = Math.max(h.body_radius_m, diag * 0.008);
  // Unlit, so a UV's colour on screen is exactly its load colour (legend and tests rely on it).
  const uvMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(uvR, 18, 12), new THREE.MeshBasicMaterial(), rec.n);
  scene.add(uvMesh);
  const hitMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(uvR * 1.9, 12, 8),
    new THREE.MeshBasicMaterial({ color: 0xff0000, wireframe: true }), rec.n);
  scene.add(hitMesh);
  const tMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 18, 12),
    new THREE.MeshLambertMaterial({ color: 0xf2b632, transparent: true, opacity: 0.6, depthWrite: false }), Math.max(rec.nt, 1));
  scene.add(tMesh);
  const lmax = Math.max(1, ...Array.from(rec.tInit));
  const tMaxR = Math.max(uvR * 3, diag * 0.012);

  const linkGeom = new THREE.BufferGeometry();
  linkGeom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(rec.n * 2 * 2 * 3), 3));
  const links = new THREE.LineSegments(linkGeom, new THREE.LineBasicMaterial({ color: 0x444444 }));
  scene.add(links);
  const trailFrames = Math.max(2, Math.round(10 / (h.frame_interval_s * Math.max(1, h.frames_recorded / h.frames))));
  const trailGeom = new THREE.BufferGeometry();
  trailGeom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(rec.n * trailFrames * 2 * 3), 3));
  const trails = new THREE.LineSegments(trailGeom, new THREE.LineBasicMaterial({ color: 0x5c7fa8, transparent: true, opacity: 0.75 }));
  scene.add(trails);

  // Planned routes (centralized-ompl): each UV's current route, the ones it replaced within
  // the trail window (faint), and a marker where each replan in that window started.
  const routes = (payload.routes || []).slice().sort((a, b) => a.time - b.time);
  let routeSegs = 0;
  for (const r of routes) routeSegs += Math.max(0, r.waypoints.length - 1);
  const routeBuffer = (n) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(Math.max(1, n) * 3), 3));
    g.setDrawRange(0, 0);
    return g;
  };
  const curGeom = routeBuffer(2 * routeSegs), pastGeom = routeBuffer(2 * routeSegs), replanGeom = routeBuffer(routes.length);
  const curRoutes = new THREE.LineSegments(curGeom, new THREE.LineBasicMaterial({ color: ROUTE_COLOR }));
  const pastRoutes = new THREE.LineSegments(pastGeom,
    new THREE.LineBasicMaterial({ color: ROUTE_COLOR, transparent: true, opacity: 0.25 }));
  const replans = new THREE.Points(replanGeom, new THREE.PointsMaterial({ color: ROUTE_COLOR, size: 6, sizeAttenuation: false }));
  scene.add(curRoutes, pastRoutes, replans);
  const routeWindow = 10;  // s, as the trails
  /** Draws the routes planned by time t; returns how many plans that is. */
  function showRoutes(t) {
    const cur = new Map(), past = [], starts = [];
    let made = 0;
    for (const r of routes) {
      if (r.time > t + 1e-9) break;
      made++;
      if (cur.has(r.uv) && r.time >= t - routeWindow) past.push(cur.get(r.uv));
      cur.set(r.uv, r);
      if (r.time >= t - routeWindow && r.waypoints.length) starts.push(r.waypoints[0]);
    }
    const fill = (geom, list) => {
      const a = geom.attributes.position.array;
      let e = 0;
      for (const r of list)
        for (let k = 0; k + 1 < r.waypoints.length; k++) { a.set(r.waypoints[k], 6 * e); a.set(r.waypoints[k + 1], 6 * e + 3); e++; }
      geom.setDrawRange(0, 2 * e);
      geom.attributes.position.needsUpdate = true;
    };
    fill(curGeom, Array.from(cur.values()));
    fill(pastGeom, past);
    const pa = replanGeom.attributes.position.array;
    starts.forEach((p, k) => pa.set(p, 3 * k));
    replanGeom.setDrawRange(0, starts.length);
    replanGeom.attributes.position.needsUpdate = true;
    const on = ui.routes.checked;
    curRoutes.visible = on; pastRoutes.visible = on; replans.visible = on;
    return made;
  }
  if (routes.length === 0) {
    document.getElementById('routes-layer').style.display = 'none';
    document.getElementById('routes-legend').style.display = 'none';
  }

  const labels = [];
  for (let i = 0; i < rec.n; i++) {
    const div = document.createElement('div');
    div.className = 'label';
    const obj = new CSS2DObject(div);
    obj.center.set(-0.15, 1.1);
    scene.add(obj);
    labels.push(obj);
  }

  const ui = {
    play: document.getElementById('play'), slider: document.getElementById('slider'), time: document.getElementById('time'),
    speed: document.getElementById('speed'), info: document.getElementById('info'),
    labels: document.getElementById('labels'), trails: document.getElementById('trails'),
    links: document.getElementById('links'), obstacles: document.getElementById('obstacles'),
    targets: document.getElementById('targets'), sensed: document.getElementById('sensed'),
    routes: document.getElementById('routes'),
  };
  ui.slider.max = String(rec.nf - 1);
  let frame = 0, playing = false, simTime = rec.time[0], lastWall = null;
  const m = new THREE.Matrix4(), q = new THREE.Quaternion(), one = new THREE.Vector3(1, 1, 1), zero = new THREE.Vector3(0, 0, 0);

  let dirty = true;
  function uvPos(f, i) { const k = 3 * (f * rec.n + i); return [rec.pos[k], rec.pos[k + 1], rec.pos[k + 2]]; }

  function show(f) {
    frame = f;
    dirty = true;
    ui.slider.value = String(f);
    const n = rec.n;
    let connected = 0;
    for (let i = 0; i < n; i++) {
      const k = f * n + i, p = uvPos(f, i);
      m.compose(new THREE.Vector3(...p), q, one);
      uvMesh.setMatrixAt(i, m);
      uvMesh.setColorAt(i, lerpColor(LOAD_STOPS, rec.load[k] / h.capacity));
      m.compose(new THREE.Vector3(...p), q, (rec.flags[k] & FLAG_COLLISION) ? one : zero);
      hitMesh.setMatrixAt(i, m);
      if (rec.flags[k] & FLAG_CONNECTED) connected++;
      labels[i].position.set(...p);
      labels[i].element.textContent = i + ':' + Math.round(rec.load[k]);
      labels[i].visible = ui.labels.checked;
    }
    uvMesh.instanceMatrix.needsUpdate = true;
    uvMesh.instanceColor.needsUpdate = true;
    hitMesh.instanceMatrix.needsUpdate = true;
    // Links to the next hops H.
    const lp = linkGeom.attributes.position.array;
    let e = 0;
    for (let i = 0; i < n; i++) {
      for (let s = 0; s < 2; s++) {
        const hop = rec.next[2 * (f * n + i) + s];
        if (hop === NO_HOP) continue;
        const a = uvPos(f, i), b = hop === GATEWAY ? h.gateway_m : uvPos(f, hop);
        lp.set(a, 6 * e); lp.set(b, 6 * e + 3); e++;
      }
    }
    linkGeom.setDrawRange(0, 2 * e);
    linkGeom.attributes.position.needsUpdate = true;
    links.visible = ui.links.checked;
    // Trails over the last ~10 s.
    const tp = trailGeom.attributes.position.array;
    let s = 0;
    const f0 = Math.max(0, f - trailFrames + 1);
    for (let i = 0; i < n; i++) {
      for (let g = f0; g < f; g++) { tp.set(uvPos(g, i), 6 * s); tp.set(uvPos(g + 1, i), 6 * s + 3); s++; }
    }
    trailGeom.setDrawRange(0, 2 * s);
    trailGeom.attributes.position.needsUpdate = true;
    trails.visible = ui.trails.checked;
    // Targets sized by remaining load (volume ~ load); empty and unspawned ones hidden.
    const r = remainingAt(rec, f);
    let K = 0, live = 0;
    for (let id = 0; id < rec.nt; id++) {
      const v = r[id];
      const ok = Number.isFinite(v) && v > 0;
      if (ok) { K += v; live++; }
      const rad = ok ? tMaxR * Math.cbrt(v / lmax) : 0;
      m.compose(new THREE.Vector3(rec.tPos[3 * id], rec.tPos[3 * id + 1], rec.tPos[3 * id + 2]), q, new THREE.Vector3(rad, rad, rad));
      tMesh.setMatrixAt(id, m);
    }
    tMesh.instanceMatrix.needsUpdate = true;
    tMesh.visible = ui.targets.checked;
    if (obstacleMesh) obstacleMesh.visible = ui.obstacles.checked;
    if (sensedMesh) {
      sensedMesh.count = sensedBy(rec.time[f]);
      sensedMesh.visible = ui.sensed.checked;
    }
    const planned = showRoutes(rec.time[f]);
    ui.time.textContent = rec.time[f].toFixed(1) + ' / ' + rec.time[rec.nf - 1].toFixed(1) + ' s';
    ui.info.innerHTML = '<b>' + payload.title.replace(/&/g, '&amp;').replace(/</g, '&lt;') + '</b><br>' +
      't = ' + rec.time[f].toFixed(1) + ' s &middot; remaining load K = ' + K.toFixed(0) + ' in ' + live +
      ' targets &middot; connected ' + (100 * connected / n).toFixed(0) + '% &middot; collisions ' + rec.collisions[f] +
      (sensedMesh ? ' &middot; station mapped ' + sensedMesh.count + ' occupied cells' : '') +
      (routes.length ? ' &middot; routes planned ' + planned : '') +
      '<br>' + n + ' UVs, capacity ' + h.capacity + ', comm range ' + h.comm_range_m + ' m &middot; ' + h.world.description;
  }

  function frameAt(t) {
    let a = 0, b = rec.nf - 1;
    if (t <= rec.time[0]) return 0;
    while (a < b) { const c = (a + b + 1) >> 1; if (rec.time[c] <= t + 1e-9) a = c; else b = c - 1; }
    return a;
  }

  ui.play.addEventListener('click', () => {
    playing = !playing;
    if (playing && frame >= rec.nf - 1) simTime = rec.time[0];
    ui.play.textContent = playing ? 'Pause' : 'Play';
    lastWall = null;
  });
  ui.slider.addEventListener('input', () => { show(Number(ui.slider.value)); simTime = rec.time[frame]; });
  for (const c of [ui.labels, ui.trails, ui.links, ui.obstacles, ui.targets, ui.sensed, ui.routes]) c.addEventListener('change', () => show(frame));
  window.addEventListener('resize', () => {
    camera.aspect = container.clientWidth / container.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(container.clientWidth, container.clientHeight);
    labelRenderer.setSize(container.clientWidth, container.clientHeight);
    dirty = true;
  });

  // Draw on demand (a new frame, a camera move, a resize): big maps are costly to draw.
  controls.addEventListener('change', () => { dirty = true; });
  function tick(now) {
    if (playing) {
      if (lastWall !== null) simTime += (now - lastWall) / 1000 * Number(ui.speed.value);
      lastWall = now;
      const f = frameAt(simTime);
      if (f !== frame) show(f);
      if (f >= rec.nf - 1) { playing = false; ui.play.textContent = 'Play'; }
    }
    controls.update();
    if (dirty) {
      renderer.render(scene, camera);
      labelRenderer.render(scene, camera);
      dirty = false;
    }
    requestAnimationFrame(tick);
  }
  show(0);
  requestAnimationFrame(tick);

  // Hooks for scripted use and tests (headless Chromium).
  window.vmcsReplay = {
    ready: true,
    numFrames: rec.nf,
    numUvs: rec.n,
    time: (f) => rec.time[f],
    frame: () => frame,
    setFrame: (f) => { show(Math.max(0, Math.min(rec.nf - 1, f | 0))); simTime = rec.time[frame]; renderer.render(scene, camera); labelRenderer.render(scene, camera); },
    /** Sensed-map cells drawn in the current frame (0 without world.sensing_map). */
    sensedShown: () => (sensedMesh && sensedMesh.visible ? sensedMesh.count : 0),
    sensedTotal: rec.sensed.length,
    /** Planned routes (centralized-ompl): plans in the recording, and route segments drawn now. */
    routesTotal: routes.length,
    routesShown: () => (curRoutes.visible ? curGeom.drawRange.count / 2 : 0),
    /** Shows or hides layers: {labels, trails, links, obstacles, targets, sensed, routes} booleans. */
    setLayers: (layers) => { for (const [k, v] of Object.entries(layers)) if (ui[k]) ui[k].checked = !!v; show(frame); renderer.render(scene, camera); labelRenderer.render(scene, camera); },
    play: () => { if (!playing) ui.play.click(); },
    pause: () => { if (playing) ui.play.click(); },
    /** CSS-pixel position of UV i in the current frame, or null when off screen. */
    uvScreen: (i) => {
      const v = new THREE.Vector3(...uvPos(frame, i)).project(camera);
      if (v.z < -1 || v.z > 1) return null;
      const rect = renderer.domElement.getBoundingClientRect();
      return [rect.left + (v.x + 1) / 2 * rect.width, rect.top + (1 - v.y) / 2 * rect.height];
    },
    uvColor: (i) => '#' + lerpColor(LOAD_STOPS, rec.load[frame * rec.n + i] / h.capacity).getHexString(),
    remainingLoad: () => Array.from(remainingAt(rec, frame)).reduce((s, v) => s + (v > 0 ? v : 0), 0),
  };
}

try {
  main();
} catch (e) {
  const el = document.getElementById('err');
  el.style.display = 'block';
  el.textContent = 'vmcs replay: ' + e.message;
  throw e;
}
