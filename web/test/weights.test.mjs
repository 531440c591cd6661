// The web viewer's weights, orbits, framing and controller against what the C++ computes for the
// same inputs (tests/data/weight_vectors.json, written and checked by tests/test_web.cpp).
// Run: node --test web/test/ (CTest web_js).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { fileURLToPath } from "node:url";
import { CameraController, framingDistance, makeCamera, orbitPose, poseFromJson } from "../src/camera.js";
import { viewFloorOrder } from "../src/render.js";
import { areaWeight, areaWeightLog, bandWeight, frameWeights } from "../src/weights.js";

const vectors = JSON.parse(readFileSync(fileURLToPath(
  new URL("../../tests/data/weight_vectors.json", import.meta.url)), "utf8"));

// The C++ works in single precision, this in double: 1e-5 relative (plus 1e-6) is far below
// anything a pixel shows, and far above the rounding of either.
function near(got, want, what) {
  if (Array.isArray(want)) {
    assert.equal(got.length, want.length, what);
    want.forEach((w, i) => near(got[i], w, `${what}[${i}]`));
  } else if (typeof want === "object" && want !== null) {
    for (const key of Object.keys(want)) near(got[key], want[key], `${what}.${key}`);
  } else if (typeof want === "number" && !Number.isInteger(want)) {
    assert.ok(Math.abs(got - want) <= 1e-6 + 1e-5 * Math.abs(want), `${what}: ${got} vs ${want}`);
  } else if (typeof want === "number") {
    assert.ok(Math.abs(got - want) <= 1e-6 + 1e-5 * Math.abs(want), `${what}: ${got} vs ${want}`);
  } else {
    assert.equal(got, want, what);
  }
}

const models = vectors.models.map((m) => ({
  ...m,
  parts: {
    ...m.parts,
    centroid: Float32Array.from(m.parts.centroid),
    vector_area: Float32Array.from(m.parts.vector_area),
    area: Float32Array.from(m.parts.area),
    face_count: Uint32Array.from(m.parts.face_count),
  },
}));

test("the weight curves' exact values", () => {
  assert.equal(areaWeight(1, 100), 0);
  assert.equal(areaWeight(100, 100), 0);
  assert.equal(areaWeight(50.5, 100), 1);
  assert.equal(areaWeight(0.5, 100), 0);
  assert.equal(areaWeightLog(10, 100), 1);
  assert.equal(bandWeight(8, 8, 0.8), 1);
  near(bandWeight(16, 8, 1), Math.exp(-0.5), "one octave at width 1");
  assert.equal(bandWeight(0, 8, 1), 0);
});

test(`frame weights of ${vectors.cases.length} cases equal the C++'s`, () => {
  let visible = 0, nothing = 0;
  for (const c of vectors.cases) {
    const model = models[c.model];
    const camera = makeCamera(poseFromJson(c.camera), model.sphere);
    const w = frameWeights(model, camera, c.width, c.height, c.params);
    near(w, c.expected, `${model.name} ${JSON.stringify(c.camera)} ${c.width}x${c.height} ${c.params.scale}`);
    if (c.expected.level_visible[0] > 0) ++visible;
    else ++nothing;
  }
  assert.ok(visible > 10 && nothing >= 2, "the cases see the model and also nothing");
});

test("orbit poses and framing distances equal the C++'s", () => {
  for (const o of vectors.orbits) near(orbitPose(o.sphere, o.params), o.pose, JSON.stringify(o.params));
  for (const f of vectors.framing)
    near(framingDistance(f.fov_deg, f.aspect), f.distance, `${f.fov_deg} ${f.aspect}`);
});

test("the controller moves as the C++'s", () => {
  const c = vectors.controller;
  const controller = new CameraController(c.sphere, poseFromJson(c.home));
  for (const step of c.steps) {
    if (step.down) {
      const [button, shift, x, y] = step.down;
      controller.pointerDown(button, shift, x, y);
      for (const [mx, my] of step.moves) controller.pointerMove(mx, my, c.viewport_height);
      controller.pointerUp(step.up);
    } else {
      controller.zoom(step.zoom);
    }
    near(controller.pose, step.pose, JSON.stringify(step));
  }
});

test("the faces drawn with the view light's floor are the C++'s", () => {
  const v = vectors.view_floor;
  const accessor = (values) => {
    const f = Float32Array.from(values);
    return { bytes: new Uint8Array(f.buffer), componentType: 5126, normalized: false,
      components: 3, count: values.length / 3, stride: 12 };
  };
  const indices = Uint32Array.from(v.indices);
  const half = 3 * Math.floor(indices.length / 6);  // two groups, as a textured model has
  const model = {
    aer: { smooth_normal_attribute: "_AER_SMOOTH_NORMAL" },
    attributes: { POSITION: accessor(v.positions), NORMAL: accessor(v.normals),
      _AER_SMOOTH_NORMAL: accessor(v.smooth_normals) },
    indices,
    groups: [{ first: 0, count: half, texture: -1 }, { first: half, count: indices.length - half, texture: 0 }],
  };
  const order = viewFloorOrder(model);
  const faces = (from, to) => [...Array((to - from) / 3).keys()].map((k) => from / 3 + k);
  for (const [g, group] of order.groups.entries()) {
    const source = model.groups[g];
    const own = faces(source.first, source.first + source.count);
    const want = [...own.filter((f) => v.floor[f] === 0), ...own.filter((f) => v.floor[f] === 1)];
    assert.equal(group.plain, 3 * own.filter((f) => v.floor[f] === 0).length, `group ${g}`);
    assert.deepEqual([...order.indices.subarray(group.first, group.first + group.count)],
      want.flatMap((f) => v.indices.slice(3 * f, 3 * f + 3)), `group ${g}`);
  }
});
