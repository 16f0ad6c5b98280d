"""One self-contained web page that plays a shot: the GLB embedded (base64) and a small three.js player.

The page has play / pause, a time scrubber, a choice of take (when there are several) and of
camera (the scene's own glTF camera, or an orbit camera to turn around the figure with the
mouse). Its URL fragment selects a state, so a link (or a test) can open it at a given time:
``shot.html#t=1.5`` (paused at 1.5 s), ``#t=1.5&camera=orbit&take=1``.

three.js (npm ``three``, pinned in ``package.json``) is *inlined* when it is installed
(``node_modules/three``, found as :func:`kinetoscope.export.validator.node_modules` finds it),
so the page works offline; otherwise the page loads it from :data:`DEFAULT_THREE_URL` or the
URL given (``--three-url``, a folder laid out like the npm package).
"""

from __future__ import annotations

import base64
import html as _html
import json
from pathlib import Path

from .validator import node_modules

__all__ = ["DEFAULT_THREE_URL", "THREE_VERSION", "player_html", "three_sources"]

THREE_VERSION = "0.170.0"
#: Where the page loads three.js from when it is not installed here (a copy of the npm package).
DEFAULT_THREE_URL = f"https://cdn.jsdelivr.net/npm/three@{THREE_VERSION}/"

_MODULES = {  # import-map name -> path inside the npm package
    "three": "build/three.module.min.js",
    "three/addons/loaders/GLTFLoader.js": "examples/jsm/loaders/GLTFLoader.js",
    "three/addons/utils/BufferGeometryUtils.js": "examples/jsm/utils/BufferGeometryUtils.js",
    "three/addons/controls/OrbitControls.js": "examples/jsm/controls/OrbitControls.js",
}


def three_sources(three_url: str | None = None) -> tuple[dict, str]:
    """The import map's entries and where they come from (``"inlined"`` or the URL).

    Inlined modules become ``data:`` URLs; the loader's one relative import is rewritten to the
    import-map name of its target so it resolves from a ``data:`` module too.
    """
    nm = None if three_url else node_modules()
    pkg = None if nm is None else nm / "three"
    if pkg is not None and all((pkg / p).is_file() for p in _MODULES.values()):
        out = {}
        for name, rel in _MODULES.items():
            src = (pkg / rel).read_text("utf-8")
            src = src.replace("'../utils/BufferGeometryUtils.js'",
                              "'three/addons/utils/BufferGeometryUtils.js'")
            out[name] = "data:text/javascript;base64," + base64.b64encode(src.encode()).decode()
        return out, "inlined"
    base = (three_url or DEFAULT_THREE_URL).rstrip("/") + "/"
    return {name: base + rel for name, rel in _MODULES.items()}, base


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="Kinetoscope (three.js: __SOURCE__)">
<title>__TITLE__</title>
<style>
 html, body { margin: 0; height: 100%; background: #fff; font: 13px system-ui, sans-serif; overflow: hidden; }
 canvas { display: block; }
 #bar { position: fixed; left: 0; right: 0; bottom: 0; display: flex; gap: 8px; align-items: center;
        padding: 6px 10px; background: rgba(245, 245, 245, 0.92); border-top: 1px solid #ddd; }
 #scrub { flex: 1; }
 #time { font-variant-numeric: tabular-nums; min-width: 7em; text-align: right; }
 #msg { position: fixed; top: 8px; left: 10px; color: #a00; }
</style>
<script type="importmap">__IMPORTMAP__</script>
</head><body>
<div id="msg"></div>
<div id="bar">
 <button id="play" title="play / pause (space)">pause</button>
 <input id="scrub" type="range" min="0" max="1" step="0.001" value="0" aria-label="time">
 <span id="time">0.00 s</span>
 <select id="take" aria-label="take"></select>
 <select id="camera" aria-label="camera"><option value="scene">scene camera</option><option value="orbit">orbit</option></select>
</div>
<script id="glb" type="application/octet-stream">__GLB__</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.hash.slice(1));
const state = { playing: !params.has('t'), time: parseFloat(params.get('t') || '0') || 0,
                take: parseInt(params.get('take') || '0', 10) || 0, camera: params.get('camera') || 'scene' };
window.kinetoscope = { ready: false, state };

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.prepend(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a80, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(3, 6, 4);
scene.add(sun);

const orbit = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, 0.05, 200);
const controls = new OrbitControls(orbit, renderer.domElement);
let sceneCamera = null, mixer = null, actions = [], clock = new THREE.Clock();

function bytes() {
  const bin = atob($('glb').textContent.trim());
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out.buffer;
}

function camera() { return state.camera === 'orbit' || !sceneCamera ? orbit : sceneCamera; }

function resize() {
  renderer.setSize(window.innerWidth, window.innerHeight);
  for (const c of [orbit, sceneCamera]) if (c) { c.aspect = window.innerWidth / window.innerHeight; c.updateProjectionMatrix(); }
}

function duration() { return actions.length ? actions[state.take].getClip().duration : 0; }

function show(t) {
  state.time = Math.min(Math.max(t, 0), duration());
  // a repeating action wraps t = duration to 0: show the last frame just before the end instead
  if (mixer) { mixer.setTime(Math.min(state.time, Math.max(duration() - 1e-4, 0))); }
  $('scrub').value = state.time;
  $('time').textContent = state.time.toFixed(2) + ' / ' + duration().toFixed(2) + ' s';
}

function selectTake(i) {
  state.take = Math.min(Math.max(i, 0), actions.length - 1);
  actions.forEach((a, k) => { a.stop(); if (k === state.take) a.play(); });
  $('scrub').max = duration();
  show(Math.min(state.time, duration()));
}

new GLTFLoader().parse(bytes(), '', (gltf) => {
  scene.add(gltf.scene);
  gltf.scene.traverse((o) => { if (o.isMesh) o.frustumCulled = false; });
  sceneCamera = gltf.cameras.length ? gltf.cameras[0] : null;
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const figure = gltf.scene.getObjectByName('skin') || gltf.scene.getObjectByName('face') || gltf.scene;
  const focus = new THREE.Box3().setFromObject(figure).getCenter(new THREE.Vector3());
  const size = new THREE.Box3().setFromObject(figure).getSize(new THREE.Vector3()).length();
  orbit.position.copy(focus).add(new THREE.Vector3(0.9, 0.35, 1.0).multiplyScalar(Math.max(size, 0.3) * 1.3));
  controls.target.copy(focus);
  controls.update();
  mixer = new THREE.AnimationMixer(gltf.scene);
  actions = gltf.animations.map((clip) => mixer.clipAction(clip));
  gltf.animations.forEach((clip, k) => $('take').add(new Option(clip.name || ('take ' + k), k)));
  $('take').hidden = gltf.animations.length < 2;
  $('camera').value = sceneCamera ? state.camera : 'orbit';
  $('camera').disabled = !sceneCamera;
  if (actions.length) selectTake(state.take);
  resize();
  $('play').textContent = state.playing ? 'pause' : 'play';
  renderer.render(scene, camera());
  window.kinetoscope.ready = true;
  dirty = true;
  document.title = document.title + ' (ready)';
}, (err) => { $('msg').textContent = 'cannot read the embedded GLB: ' + err; });

$('play').onclick = () => { state.playing = !state.playing; $('play').textContent = state.playing ? 'pause' : 'play'; };
$('scrub').oninput = (e) => { state.playing = false; $('play').textContent = 'play'; show(parseFloat(e.target.value)); };
$('take').onchange = (e) => { selectTake(parseInt(e.target.value, 10)); redraw(); };
$('camera').onchange = (e) => { state.camera = e.target.value; redraw(); };
window.addEventListener('keydown', (e) => { if (e.code === 'Space') { e.preventDefault(); $('play').click(); } });
window.addEventListener('resize', resize);

// draw only when something changed: a paused page costs nothing (and a headless screenshot
// of it does not wait on a software renderer drawing the same frame again and again)
let dirty = true;
const redraw = () => { dirty = true; };
controls.addEventListener('change', redraw);
for (const id of ['scrub', 'take', 'camera']) $(id).addEventListener('input', redraw);
window.addEventListener('resize', redraw);
renderer.setAnimationLoop(() => {
  const dt = clock.getDelta();
  if (mixer && state.playing && duration() > 0) { show((state.time + dt) % duration()); dirty = true; }
  if (dirty) { renderer.render(scene, camera()); dirty = false; }
});
</script>
</body></html>
"""


def player_html(glb: bytes, title: str = "Kinetoscope", three_url: str | None = None) -> str:
    """The page's text for a GLB.

    Parameters
    ----------
    glb : bytes
        The binary glTF to embed.
    title : str
    three_url : str, optional
        Load three.js from this URL (a folder laid out like the npm package) instead of
        inlining the installed copy.
    """
    imports, source = three_sources(three_url)
    imap = json.dumps({"imports": imports}).replace("</", "<\\/")
    page = _PAGE.replace("__IMPORTMAP__", imap)
    page = page.replace("__TITLE__", _html.escape(title)).replace("__SOURCE__", _html.escape(source))
    return page.replace("__GLB__", base64.b64encode(glb).decode("ascii"))


def write_html(shot, path, interpolation: str = "linear", three_url: str | None = None) -> Path:
    """Write the page for ``shot`` to ``path`` atomically (the embedded GLB is checked first)."""
    from .gltf import build_gltf, check_glb, glb_bytes, write_bytes_atomic
    doc, binary = build_gltf(shot, interpolation)
    glb = glb_bytes(doc, binary)
    check_glb(glb)
    text = player_html(glb, shot.name, three_url)

    def complete(data: bytes) -> None:
        if not data.rstrip().endswith(b"</html>"):
            from kinematics.errors import OutputError
            raise OutputError(f"{str(path)!r}: incomplete write")
    return write_bytes_atomic(path, text.encode("utf-8"), complete)
