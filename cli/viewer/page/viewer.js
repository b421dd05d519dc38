// The LongStream viewer page: asks the server (cli/viewer/viewer_server.hpp) for the scene,
// the points (a binary buffer) and the frame previews, draws them with three.js r111, and
// in a live run refreshes on each server-sent event. The numbers shown are also written to
// <body data-points data-frames data-cameras data-events> for scripts and tests.
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const body = document.body;

  const state = {
    scene: null,           // /api/scene
    loading: false,        // a refresh in flight
    again: false,          // another one wanted after it
    pointsKey: '',         // the query of the points on screen
    fitted: false,
    events: 0,
    ended: false,
  };

  // three.js: OpenCV camera axes (y down, z forward) turned so that y is up on screen.
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setClearColor(0x15171c);
  $('view').appendChild(renderer.domElement);
  const scene3 = new THREE.Scene();
  const world = new THREE.Group();
  world.rotation.x = Math.PI;
  scene3.add(world);
  const camera = new THREE.PerspectiveCamera(60, 1, 0.001, 1000);
  camera.position.set(0, 0, 3);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.addEventListener('change', render);

  const cloudMaterial = new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: THREE.VertexColors });
  const cloud = new THREE.Points(new THREE.BufferGeometry(), cloudMaterial);
  world.add(cloud);
  const frustums = new THREE.LineSegments(new THREE.BufferGeometry(),
                                          new THREE.LineBasicMaterial({ color: 0x4fa3ff }));
  const current = new THREE.LineSegments(new THREE.BufferGeometry(),
                                         new THREE.LineBasicMaterial({ color: 0xffb84f }));
  const trajectory = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x7bd88f }));
  world.add(frustums, current, trajectory);

  function render() { renderer.render(scene3, camera); }

  function resize() {
    const el = $('view');
    const w = Math.max(1, el.clientWidth), h = Math.max(1, el.clientHeight);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }
  window.addEventListener('resize', resize);

  function setStatus(text, error) {
    $('status').textContent = text;
    $('status').className = error ? 'error' : '';
    if (error) body.dataset.error = text;
    else delete body.dataset.error;
  }

  function query() {
    const oneFrame = $('one-frame').checked;
    const frames = state.scene ? state.scene.frames : [];
    const pick = frames.length ? frames[Math.min(frames.length - 1, +$('frame').value)] : null;
    return {
      branch: $('branch').value,
      frame: oneFrame && pick ? String(pick.index) : 'all',
      budget: Math.max(1, Math.min(10000000, Math.round(+$('budget').value) || 300000)),
      min_conf: Math.max(0, +$('min-conf').value || 0),
      pick: pick,
    };
  }

  async function fetchOk(url) {
    const res = await fetch(url, { cache: 'no-store' });
    if (!res.ok) throw new Error((await res.text()).trim() || (url + ': ' + res.status));
    return res;
  }

  // One refresh at a time: events that arrive meanwhile ask for one more afterwards, so a
  // slow page skips frames instead of queueing them.
  async function refresh(reloadScene) {
    if (state.loading) { state.again = true; return; }
    state.loading = true;
    try {
      if (reloadScene || !state.scene) {
        state.scene = await (await fetchOk('/api/scene')).json();
        showScene();
      }
      const q = query();
      const key = [q.branch, q.frame, q.budget, q.min_conf, state.scene.frames.length, state.events].join('/');
      if (key !== state.pointsKey) {
        const branch = state.scene.branches[q.branch];
        if (!branch || !branch.available) {
          setPoints(new Float32Array(0), new Uint8Array(0), 0);
          setStatus('no ' + q.branch + ' points in this run', false);
        } else {
          const url = '/api/points?branch=' + q.branch + '&frame=' + q.frame + '&budget=' + q.budget +
                      '&min_conf=' + q.min_conf;
          const buf = await (await fetchOk(url)).arrayBuffer();
          const view = new DataView(buf);
          if (buf.byteLength < 16 || String.fromCharCode(view.getUint8(0), view.getUint8(1), view.getUint8(2),
                                                         view.getUint8(3)) !== 'LSP1')
            throw new Error('bad points buffer');
          const n = view.getUint32(4, true), matched = view.getUint32(8, true);
          setPoints(new Float32Array(buf, 16, n * 3), new Uint8Array(buf, 16 + n * 12, n * 3), matched);
          setStatus(n.toLocaleString() + ' points shown' + (matched > n ? ' of ' + matched.toLocaleString() : ''),
                    false);
        }
        state.pointsKey = key;
      }
      showPreviews(q.pick);
      if (!state.fitted && cloud.geometry.attributes.position && cloud.geometry.attributes.position.count) {
        fit();
        state.fitted = true;
      }
      render();
      body.dataset.ready = '1';
    } catch (e) {
      setStatus(String(e.message || e), true);
      body.dataset.ready = '1';
    } finally {
      state.loading = false;
      if (state.again) { state.again = false; refresh(true); }
    }
  }

  function setPoints(xyz, rgb, matched) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
    g.setAttribute('color', new THREE.BufferAttribute(rgb, 3, true));
    cloud.geometry.dispose();
    cloud.geometry = g;
    body.dataset.points = String(xyz.length / 3);
    body.dataset.matched = String(matched);
  }

  // A robust size of the scene: the 2nd-98th percentile box of the points and cameras.
  function sceneBox() {
    const values = [[], [], []];
    const pos = cloud.geometry.attributes.position;
    if (pos) {
      const step = Math.max(1, Math.floor(pos.count / 20000));
      for (let i = 0; i < pos.count; i += step)
        for (let k = 0; k < 3; ++k) {
          const v = pos.array[3 * i + k];
          if (isFinite(v)) values[k].push(v);
        }
    }
    for (const f of state.scene ? state.scene.frames : [])
      for (let k = 0; k < 3; ++k) values[k].push(f.c2w[4 * k + 3]);
    const lo = [], hi = [];
    for (let k = 0; k < 3; ++k) {
      const s = values[k].sort((a, b) => a - b);
      if (!s.length) return null;
      lo.push(s[Math.floor(0.02 * (s.length - 1))]);
      hi.push(s[Math.ceil(0.98 * (s.length - 1))]);
    }
    return { lo: lo, hi: hi };
  }

  function sceneRadius() {
    const box = sceneBox();
    if (!box) return 1;
    const r = 0.5 * Math.hypot(box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]);
    return r > 1e-6 ? r : 1;
  }

  function fit() {
    const box = sceneBox();
    if (!box) return;
    const c = new THREE.Vector3((box.lo[0] + box.hi[0]) / 2, (box.lo[1] + box.hi[1]) / 2, (box.lo[2] + box.hi[2]) / 2);
    world.localToWorld(c);
    const r = sceneRadius();
    const d = r / Math.tan((camera.fov * Math.PI) / 360) * 1.1;
    camera.near = Math.max(1e-4, d / 1000);
    camera.far = d * 100;
    camera.updateProjectionMatrix();
    // From behind the first camera (looking along its forward axis, which points into the screen).
    camera.position.set(c.x, c.y + 0.25 * d, c.z + d);
    controls.target.copy(c);
    controls.update();
    render();
  }

  // Camera i's frustum as 8 line segments: centre to the 4 image corners at depth s, and the
  // image rectangle, in world coordinates.
  function frustumLines(f, s, out) {
    const w = state.scene.width || 2 * f.cx, h = state.scene.height || 2 * f.cy;
    const m = f.c2w;
    const toWorld = (x, y, z) => [m[0] * x + m[1] * y + m[2] * z + m[3], m[4] * x + m[5] * y + m[6] * z + m[7],
                                  m[8] * x + m[9] * y + m[10] * z + m[11]];
    const corner = (u, v) => toWorld((u - f.cx) / f.fx * s, (v - f.cy) / f.fy * s, s);
    const o = toWorld(0, 0, 0);
    const c = [corner(0, 0), corner(w, 0), corner(w, h), corner(0, h)];
    for (let i = 0; i < 4; ++i) out.push(...o, ...c[i], ...c[i], ...c[(i + 1) % 4]);
  }

  function drawCameras(pick) {
    const frames = state.scene.frames;
    const s = 0.1 * sceneRadius() * +$('frustum-size').value;
    const all = [], one = [];
    for (const f of frames) frustumLines(f, s, all);
    if (pick) frustumLines(pick, s * 1.05, one);
    frustums.geometry.dispose();
    frustums.geometry = new THREE.BufferGeometry();
    frustums.geometry.setAttribute('position', new THREE.Float32BufferAttribute(all, 3));
    current.geometry.dispose();
    current.geometry = new THREE.BufferGeometry();
    current.geometry.setAttribute('position', new THREE.Float32BufferAttribute(one, 3));
    const path = [];
    for (const f of frames) path.push(f.c2w[3], f.c2w[7], f.c2w[11]);
    trajectory.geometry.dispose();
    trajectory.geometry = new THREE.BufferGeometry();
    trajectory.geometry.setAttribute('position', new THREE.Float32BufferAttribute(path, 3));
    frustums.visible = current.visible = $('frustums').checked;
    trajectory.visible = $('trajectory').checked;
    body.dataset.cameras = String(frustums.visible ? frames.length : 0);
  }

  function showScene() {
    const s = state.scene;
    $('mode').textContent = s.mode === 'live' ? 'live' : 'run';
    $('name').textContent = s.name;
    const slider = $('frame');
    const atEnd = +slider.value >= +slider.max;
    slider.max = String(Math.max(0, s.frames.length - 1));
    if (s.mode === 'live' && atEnd) slider.value = slider.max;  // follow the newest frame
    body.dataset.frames = String(s.frames.length);
    for (const opt of $('branch').options) opt.disabled = !(s.branches[opt.value] && s.branches[opt.value].available);
    const b = s.branches[$('branch').value];
    $('min-conf').disabled = !(b && b.confidence);
    $('one-frame').disabled = !(b && b.per_frame);
    if ($('one-frame').disabled) $('all-frames').checked = true;
    const rows = [];
    const names = {
      frames: 'frames', fps: 'FPS', latency_ms: 'latency (ms)', latency_p50_ms: 'latency p50 (ms)',
      latency_p95_ms: 'latency p95 (ms)', latency_max_ms: 'latency max (ms)', frames_dropped: 'dropped',
      wall_s: 'wall time (s)', device: 'device', model: 'model', mode: 'mode', attention: 'attention',
      keyframe_stride: 'keyframe stride', refresh: 'refresh', point_head_full_points: 'point-head points',
      dpt_unproj_full_points: 'depth points', stop_reason: 'ended', interrupted: 'interrupted', input: 'input',
    };
    for (const [k, v] of Object.entries(s.summary || {})) {
      if (!(k in names)) continue;
      const text = typeof v === 'number' && !Number.isInteger(v) ? v.toFixed(2) : String(v);
      rows.push([names[k], text]);
    }
    const table = $('summary');
    table.textContent = '';
    for (const [k, v] of rows) {
      const tr = table.insertRow();
      tr.insertCell().textContent = k;
      tr.insertCell().textContent = v;
    }
    const list = $('unavailable');
    list.textContent = '';
    for (const text of s.unavailable || []) {
      const li = document.createElement('li');
      li.textContent = text;
      list.appendChild(li);
    }
  }

  function showPreviews(pick) {
    drawCameras($('one-frame').checked ? pick : null);
    const frames = state.scene.frames;
    // All frames: the newest frame's previews; one frame: that frame's.
    const f = $('one-frame').checked ? pick : frames[frames.length - 1];
    $('frame-label').textContent = pick ? String(pick.index) : '–';
    $('preview-frame').textContent = f ? String(f.index) : '–';
    const note = [];
    for (const [id, kind, has] of [['rgb', 'rgb', f && f.rgb], ['depth', 'depth', f && f.depth]]) {
      const img = $(id);
      const src = has ? '/api/frame/' + f.index + '/' + kind + '.png?v=' + state.events : '';
      if (img.dataset.src !== src) {
        img.dataset.src = src;
        if (src) img.src = src; else img.removeAttribute('src');
      }
      if (f && !has) note.push('no ' + (kind === 'rgb' ? 'RGB' : 'depth') + ' preview for this frame');
    }
    $('preview-note').textContent = note.join('; ');
  }

  for (const id of ['branch', 'all-frames', 'one-frame', 'frame', 'budget', 'min-conf'])
    $(id).addEventListener('change', () => {
      if (id === 'branch') showScene();
      refresh(false);
    });
  $('frame').addEventListener('input', () => refresh(false));
  $('point-size').addEventListener('input', () => { cloudMaterial.size = +$('point-size').value; render(); });
  $('opacity').addEventListener('input', () => {
    cloudMaterial.opacity = +$('opacity').value;
    cloudMaterial.transparent = cloudMaterial.opacity < 1;
    cloudMaterial.needsUpdate = true;
    render();
  });
  for (const id of ['frustums', 'trajectory', 'frustum-size'])
    $(id).addEventListener('input', () => { showPreviews(query().pick); render(); });
  $('fit').addEventListener('click', fit);

  // ?branch=dpt_unproj starts on the depth unprojection (links, captures).
  const params = new URLSearchParams(location.search);
  if (params.get('branch') === 'dpt_unproj') $('branch').value = 'dpt_unproj';
  resize();
  refresh(true).then(() => {
    if (!state.scene || state.scene.mode !== 'live') return;
    // ?events=N follows N frames and stops (a headless capture waits for open streams).
    const maxEvents = Math.max(0, Math.floor(+params.get('events') || 0));
    const source = new EventSource('/api/events' + (maxEvents ? '?max=' + maxEvents : ''));
    source.addEventListener('frame', (e) => {
      const ev = JSON.parse(e.data);
      state.events += 1;
      body.dataset.events = String(state.events);
      if (!('firstFrame' in body.dataset)) body.dataset.firstFrame = String(ev.frame);
      body.dataset.latestFrame = String(ev.frame);
      body.dataset.liveFrames = String(ev.frames);
      setStatus('frame ' + ev.frame + ' · ' + ev.fps.toFixed(2) + ' FPS · latency ' + ev.latency_ms.toFixed(0) +
                ' ms' + (ev.frames_dropped ? ' · ' + ev.frames_dropped + ' dropped' : ''), false);
      refresh(true);
    });
    source.addEventListener('end', () => {
      source.close();
      body.dataset.ended = '1';
      if (maxEvents && state.events >= maxEvents) {
        setStatus('stopped following after ' + state.events + ' frames (?events=' + maxEvents + ')', false);
      } else {
        state.ended = true;
        setStatus('the run has ended; `longstream view OUT` shows its outputs', false);
      }
      refresh(true);
    });
  });
})();
