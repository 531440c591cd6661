// The page of `aer export -o view.html`: reads the model inlined in it, draws it with aer's
// shading, and lets one orbit (left drag, one finger), pan (middle or shift+left drag, two
// fingers), zoom (wheel, pinch), reset (R or the button), switch the method and save a screenshot
// or the camera.
//
// The contract for tests (and for links to a view): the URL fragment
//   #camera=<JSON of a camera file, URI-encoded>&size=WxH
//   [&method=aer|lambert|hillshade|hillshade-multi]
// draws at exactly W x H pixels with that camera (device pixel ratio 1, no panel, no margins);
// document.title becomes "aer: ready" once the first full frame is on screen, or
// "aer: error: <why>" when the page cannot draw (no WebGL2, a damaged model). window.aerViewer
// tells scripts and tests what is shown: frames (drawn so far), pose() (the camera, as a camera
// file holds it), weights (the last frame's blend).
import { CameraController, framingDistance, makeCamera, orbitPose, poseFromJson, poseToJson } from "./camera.js";
import { frameWeights } from "./weights.js";
import { readGlb } from "./glb.js";
import { Renderer } from "./render.js";

function fail(error) {
  const loading = document.getElementById("aer-loading");
  if (loading) loading.hidden = true;
  const why = String(error && error.message ? error.message : error).replace(/\s+/g, " ");
  document.title = "aer: error: " + why;
  const box = document.getElementById("aer-error");
  if (box) {
    box.textContent = "aer: " + why;
    box.hidden = false;
  }
}

// The fragment's keys; values are URI-decoded ("+" stays "+": camera JSON holds exponents).
function fragmentOptions() {
  const out = {};
  const text = location.hash.replace(/^#/, "");
  if (!text) return out;
  for (const item of text.split("&")) {
    const eq = item.indexOf("=");
    const key = eq < 0 ? item : item.slice(0, eq);
    out[key] = eq < 0 ? "" : decodeURIComponent(item.slice(eq + 1));
  }
  if (out.size !== undefined) {
    const m = /^(\d+)x(\d+)$/.exec(out.size);
    if (!m || +m[1] < 1 || +m[2] < 1) throw new Error(`size "${out.size}" is not WIDTHxHEIGHT`);
    out.width = +m[1];
    out.height = +m[2];
  }
  if (out.camera !== undefined) {
    let json;
    try {
      json = JSON.parse(out.camera);
    } catch (e) {
      throw new Error("camera: not valid JSON (" + e.message + ")");
    }
    out.pose = poseFromJson(json);
  }
  const methods = ["aer", "lambert", "hillshade", "hillshade-multi"];
  if (out.method !== undefined && !methods.includes(out.method))
    throw new Error(`method "${out.method}" is not aer, lambert, hillshade or hillshade-multi`);
  return out;
}

async function modelBytes() {
  const text = document.getElementById("aer-model").textContent.trim();
  try {
    const response = await fetch("data:application/octet-stream;base64," + text);
    return new Uint8Array(await response.arrayBuffer());
  } catch {
    const raw = atob(text);
    const bytes = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; ++i) bytes[i] = raw.charCodeAt(i);
    return bytes;
  }
}

function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function main() {
  const options = fragmentOptions();
  const fixed = options.width !== undefined;
  const canvas = document.getElementById("aer-canvas");
  const panel = document.getElementById("aer-panel");
  if (fixed || options.pose) document.body.classList.add("aer-fixed");
  if (fixed) panel.hidden = true;

  const model = await readGlb(await modelBytes(), typeof MeshoptDecoder === "undefined" ? null : MeshoptDecoder);
  const aer = model.aer;
  document.getElementById("aer-name").textContent =
    `${model.name}: ${model.faceCount.toLocaleString("en")} faces, ${aer.levels} levels`;
  // A file written before SPEC §9 has no resolve fields: weights.hpp's defaults.
  const params = {
    resolve_low: 1.5, resolve_high: 4, resolve_contrast: 0.09, resolve_bound: 1, view_mix_px: 2,
    ...aer.weights,
  };
  const sizeCanvas = () => {
    if (fixed) {
      canvas.width = options.width;
      canvas.height = options.height;
      canvas.style.width = options.width + "px";
      canvas.style.height = options.height + "px";
      return;
    }
    const ratio = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(canvas.clientWidth * ratio));
    canvas.height = Math.max(1, Math.round(canvas.clientHeight * ratio));
  };
  sizeCanvas();
  const renderer = new Renderer(canvas, model);
  await renderer.loadTextures();

  // Home: the fragment's camera, the export's camera, or the export's orbit framed at this aspect.
  const homePose = () => {
    if (options.pose) return options.pose;
    if (aer.camera) return poseFromJson(aer.camera);
    const h = aer.home;
    const distance = h.distance > 0 ? h.distance : framingDistance(h.fov_deg, canvas.width / canvas.height);
    return orbitPose(model.sphere, { ...h, distance, up: aer.up });
  };
  const controller = new CameraController(model.sphere, homePose());
  const state = { method: options.method ?? "aer", solo: -1 };

  const methodSelect = document.getElementById("aer-method");
  for (let l = 0; l < aer.levels; ++l) {
    const o = document.createElement("option");
    o.value = "level" + l;
    o.textContent = `aer, level ${l + 1} alone`;
    methodSelect.appendChild(o);
  }
  methodSelect.value = state.method;
  methodSelect.addEventListener("change", () => {
    const v = methodSelect.value;
    state.method = ["lambert", "hillshade", "hillshade-multi"].includes(v) ? v : "aer";
    state.solo = v.startsWith("level") ? +v.slice(5) : -1;
    redraw();
  });

  const bars = document.getElementById("aer-blend");
  const showBlend = (w) => {
    const rows = w.level_blend.map((b, l) => [`level ${l + 1}`, b]);
    rows.push(["view", w.view_blend]);
    bars.replaceChildren(...rows.map(([name, b]) => {
      const row = document.createElement("div");
      row.className = "aer-bar";
      const label = document.createElement("span");
      label.textContent = `${name} ${b.toFixed(2)}`;
      const bar = document.createElement("i");
      bar.style.width = (100 * b).toFixed(1) + "%";
      row.append(label, bar);
      return row;
    }));
  };

  let pending = false, firstFrame = true, captureNext = null;
  const status = { frames: 0, weights: null, pose: () => poseToJson(controller.pose) };
  window.aerViewer = status;
  const draw = () => {
    pending = false;
    const camera = makeCamera(controller.pose, model.sphere);
    const weights = frameWeights(model, camera, canvas.width, canvas.height, params);
    renderer.draw(camera, weights, {
      method: state.method, albedo: aer.albedo, background: aer.background, params, solo: state.solo,
    });
    if (!fixed) showBlend(weights);
    status.weights = weights;
    ++status.frames;
    if (captureNext) {
      canvas.toBlob((blob) => download("aer.png", blob), "image/png");
      captureNext = null;
    }
    if (firstFrame) {
      firstFrame = false;
      document.getElementById("aer-loading").hidden = true;
      renderer.gl.finish();
      // The frame drawn in this callback is on screen by the next one.
      requestAnimationFrame(() => { document.title = "aer: ready"; });
    }
  };
  const redraw = () => {
    if (!pending) {
      pending = true;
      requestAnimationFrame(draw);
    }
  };

  document.getElementById("aer-reset").addEventListener("click", () => { controller.reset(); redraw(); });
  document.getElementById("aer-screenshot").addEventListener("click", () => { captureNext = true; redraw(); });
  document.getElementById("aer-save-camera").addEventListener("click", () => {
    download("camera.json", new Blob([JSON.stringify(poseToJson(controller.pose), null, 2) + "\n"],
                                     { type: "application/json" }));
  });
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  // Mouse and one finger drive the controller; two fingers pinch to zoom and move to pan (the
  // distance between them scales the camera's, their midpoint's motion pans).
  const touches = new Map();
  let pinch = null;
  const midpoint = () => {
    const [a, b] = [...touches.values()];
    return { x: (a.x + b.x) / 2, y: (a.y + b.y) / 2, d: Math.hypot(a.x - b.x, a.y - b.y) };
  };
  canvas.addEventListener("pointerdown", (e) => {
    canvas.setPointerCapture(e.pointerId);
    e.preventDefault();
    if (e.pointerType === "touch") {
      touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (touches.size === 2) {
        controller.pointerUp(0);  // the first finger's orbit ends
        pinch = midpoint();
        return;
      }
      if (touches.size > 2) return;
    }
    controller.pointerDown(e.button, e.shiftKey, e.clientX, e.clientY);
  });
  canvas.addEventListener("pointermove", (e) => {
    if (e.pointerType === "touch" && touches.has(e.pointerId)) {
      touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (pinch && touches.size === 2) {
        const now = midpoint();
        if (pinch.d > 0 && now.d > 0) controller.zoom(Math.log(now.d / pinch.d) / -Math.log(controller.params.zoomPerStep));
        controller.pan(now.x - pinch.x, now.y - pinch.y, canvas.clientHeight);
        pinch = now;
        redraw();
        return;
      }
    }
    if (!controller.drag) return;
    controller.pointerMove(e.clientX, e.clientY, canvas.clientHeight);
    redraw();
  });
  const release = (e) => {
    if (e.pointerType === "touch") {
      touches.delete(e.pointerId);
      if (touches.size < 2) pinch = null;
    }
    controller.pointerUp(e.button);
  };
  canvas.addEventListener("pointerup", release);
  canvas.addEventListener("pointercancel", release);
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const lines = e.deltaMode === 1 ? e.deltaY / 3 : e.deltaMode === 2 ? e.deltaY * 10 : e.deltaY / 100;
    controller.zoom(-lines);
    redraw();
  }, { passive: false });
  window.addEventListener("keydown", (e) => {
    if (e.key === "r" || e.key === "R") { controller.reset(); redraw(); }
  });
  window.addEventListener("resize", () => {
    if (fixed) return;
    sizeCanvas();
    const pose = { ...controller.pose };
    controller.setHome(homePose());  // the framing distance follows the aspect
    controller.pose = pose;
    redraw();
  });
  redraw();
}

window.addEventListener("error", (e) => fail(e.error ?? e.message));
window.addEventListener("unhandledrejection", (e) => fail(e.reason));
main().catch(fail);
