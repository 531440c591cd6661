// One frame's weights, as src/render/weights.cpp computes them for the adaptive style's weight
// parts (SPEC §8.4, the magnification form of include/aer/weights.hpp WeightParts): each level's
// typical patch at the visible surface's mean magnification, the view light's face and object
// terms, the curve of the weight scale (resolve by default, SPEC §9: independent gains, the
// close-up factor and the exposure; band SPEC §8.4's; linear and log are eq. 2's), the
// normalisation and the view floor. tests/data/weight_vectors.json holds cases that both this
// file (web/test/weights.test.mjs) and the C++ (tests/test_web.cpp) must reproduce.
// One line: the page's bundler (src/io/web_viewer.cpp) drops import lines.
import { eyeHomogeneous, focalPixels, multiply, projectedArea, projectionMatrix, viewMatrix } from "./camera.js";

// SPEC §5 eq. 2 with the corrected a: 4 (s - 1)(S_c - s) / (S_c - 1)^2 on [1, S_c], else 0.
export function areaWeight(s, sc) {
  if (!(sc > 1) || !(s >= 1) || s > sc) return 0;
  return Math.min(Math.max((4 * (s - 1) * (sc - s)) / ((sc - 1) * (sc - 1)), 0), 1);
}

// The same parabola over log s.
export function areaWeightLog(s, sc) {
  if (!(sc > 1) || !(s >= 1) || s > sc) return 0;
  const t = Math.log(s), top = Math.log(sc);
  return Math.min(Math.max((4 * t * (top - t)) / (top * top), 0), 1);
}

// SPEC §8.4: exp(-(log2(d / d_star))^2 / (2 width^2)).
export function bandWeight(d, dStar, widthOctaves) {
  if (!(d > 0) || !(dStar > 0) || !(widthOctaves > 0)) return 0;
  const octaves = Math.log2(d / dStar);
  return Math.exp(-(octaves * octaves) / (2 * widthOctaves * widthOctaves));
}

// The six clip planes of the view-projection matrix m (column-major), with their normals'
// lengths (Gribb and Hartmann), once per frame.
function frustumPlanes(m) {
  const row = (i) => [m[i], m[4 + i], m[8 + i], m[12 + i]];
  const r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
  const planes = [];
  for (const q of [r0, r1, r2]) {
    planes.push(r3.map((v, k) => v + q[k]));
    planes.push(r3.map((v, k) => v - q[k]));
  }
  return planes.map((pl) => ({ pl, len: Math.hypot(pl[0], pl[1], pl[2]) }));
}

// Whether the sphere (p, r) reaches inside the frustum of those planes.
function sphereTouchesFrustum(planes, p, r) {
  for (const { pl, len } of planes) {
    if (!(len > 0)) continue;
    if ((pl[0] * p[0] + pl[1] * p[1] + pl[2] * p[2] + pl[3]) / len < -r) return false;
  }
  return true;
}

// SPEC §9 (weights.hpp resolveGain): smoothstep(low, high, d) (1 - smoothstep(0.6 H, 1.2 H, d)).
function smoothstep(lo, hi, x) {
  const t = Math.min(Math.max((x - lo) / (hi - lo), 0), 1);
  return t * t * (3 - 2 * t);
}
export function resolveGain(d, height, params) {
  if (!(d > 0)) return 0;
  return smoothstep(params.resolve_low, params.resolve_high, d) *
    (1 - smoothstep(0.6 * height, 1.2 * height, d));
}
// weights.hpp resolveLevelShare and kCloseUpFacePx.
export function resolveLevelShare(level) {
  if (level === 3) return 0.5; // weights.hpp kHaloLevel, kHaloLevelShare
  const share = Math.min(3, 0.7 * Math.pow(1.45, Math.max(level - 2, 0)));
  return level > 3 ? 1.3 * share : share; // weights.hpp kLargeLevelShare
}
const kCloseUpFacePx = 12;
// weights.hpp resolveShareScale: seven or eight levels' coarse ones share what six levels' give.
export function resolveShareScale(level, levels) {
  if (level < 3 || levels <= 6) return 1;
  let sum = 0, six = 0;
  for (let l = 3; l < levels; ++l) sum += resolveLevelShare(l);
  for (let l = 3; l < 6; ++l) six += resolveLevelShare(l);
  return six / sum;
}
// weights.hpp frameExposure: exposed down where the surface faces the view on the whole, toward
// a hillshade's flat ground, with the levels' bright side bounded below white.
const kHeadroom = 0.85, kFacingBase = 0.72, kFacingFull = 0.95;
export function frameExposure(meanView) {
  if (!(meanView > kHeadroom)) return { exposure: 1, bright_share: 0 };
  const t = Math.min(1, (meanView - kHeadroom) / (1 - kHeadroom));
  return {
    exposure: (kHeadroom + (kFacingBase - kHeadroom) * t) / meanView,
    bright_share: smoothstep(kHeadroom, kFacingFull, meanView),
  };
}
const kViewNormalMixTarget = 1.5;
// weights.hpp viewNormalMixTargetPx.
export function viewNormalMixTargetPx(params, height) {
  if (params.scale === "default" || params.scale === "resolve") return params.view_mix_px;
  return kViewNormalMixTarget * params.band_view_target * height;
}

// model: {parts: {count, centroid: Float32Array(3n), vector_area, area, face_count, level_area},
//         mean_face_area, sphere: {center, radius}}
// camera: makeCamera's; width, height: the viewport in pixels.
// params: {scale: "default" | "resolve" | "band" | "linear" | "log", view_floor, band_target,
//          band_view_target, band_width, resolve_low, resolve_high, resolve_contrast,
//          resolve_bound, view_mix_px}.
// Returns weights.hpp FrameWeights' fields: level_area, level_visible, level_weight, view_area,
// object_area, view_weight, level_blend, view_blend, all_zero, gains, bound, exposure,
// view_mix_px.
export function frameWeights(model, camera, width, height, params) {
  const parts = model.parts;
  const levels = parts.level_area.length;
  const n = parts.count;
  const sc = width * height;
  const scale = params.scale === "default" ? "resolve" : params.scale;
  const weightAt = (s, target) => {
    if (scale === "log") return areaWeightLog(s, sc);
    if (scale === "resolve") return resolveGain(2 * Math.sqrt(Math.max(s, 0) / Math.PI), height, params);
    if (scale === "band")
      return bandWeight(2 * Math.sqrt(Math.max(s, 0) / Math.PI), target * height, params.band_width);
    return areaWeight(s, sc);
  };
  const weight = (s) => weightAt(s, params.band_target);
  const planes = frustumPlanes(multiply(projectionMatrix(camera, width / height), viewMatrix(camera)));

  let viewAreaSum = 0, viewFaceSum = 0, worldAreaSum = 0, visibleParts = 0, viewLightSum = 0;
  const eyeH = eyeHomogeneous(camera);
  for (let p = 0; p < n; ++p) {
    const c = [parts.centroid[3 * p], parts.centroid[3 * p + 1], parts.centroid[3 * p + 2]];
    const va = [parts.vector_area[3 * p], parts.vector_area[3 * p + 1], parts.vector_area[3 * p + 2]];
    const a = projectedArea(camera, va, c, height, width);
    if (a > 0 && sphereTouchesFrustum(planes, c, Math.sqrt(parts.area[p] / Math.PI))) {
      const te = [eyeH[0] - c[0] * eyeH[3], eyeH[1] - c[1] * eyeH[3], eyeH[2] - c[2] * eyeH[3]];
      const tl = Math.hypot(te[0], te[1], te[2]);
      if (tl > 0) viewLightSum += Math.max(0, (va[0] * te[0] + va[1] * te[1] + va[2] * te[2]) / tl);
      viewAreaSum += a;
      viewFaceSum += parts.face_count[p];
      worldAreaSum += parts.area[p];
      ++visibleParts;
    }
  }
  const out = {
    level_area: [], level_visible: [], level_weight: [], level_blend: [],
    view_area: 0, object_area: 0, view_weight: 0, view_blend: 1, all_zero: true,
    gains: false, bound: 1, exposure: 1, bright_share: 0, view_mix_px: 0,
  };
  const magnification = worldAreaSum > 0 ? viewAreaSum / worldAreaSum : 0;
  for (let l = 0; l < levels; ++l) {
    out.level_visible.push(visibleParts);
    out.level_area.push(parts.level_area[l] * magnification);
    out.level_weight.push(visibleParts > 0 ? weight(out.level_area[l]) : 0);
    out.level_blend.push(0);
  }
  if (viewFaceSum > 0) {
    out.view_area = viewAreaSum / viewFaceSum;
  } else {
    const f = camera.forward;
    const va = [-model.mean_face_area * f[0], -model.mean_face_area * f[1], -model.mean_face_area * f[2]];
    out.view_area = Math.max(0, projectedArea(camera, va, model.sphere.center, height, width));
  }
  if (scale === "band") {
    const viewTarget = params.band_view_target * height;
    const faceDiameter = 2 * Math.sqrt(Math.max(out.view_area, 0) / Math.PI);
    out.view_weight = faceDiameter >= viewTarget
      ? Math.sqrt(faceDiameter / viewTarget)
      : weightAt(out.view_area, params.band_view_target);
    if (worldAreaSum > 0) {
      const r = model.sphere.radius;
      out.object_area = (Math.PI * r * r * viewAreaSum) / worldAreaSum;
      out.view_weight += weight(out.object_area);
    }
  } else if (scale !== "resolve") {
    out.view_weight = weight(out.view_area);
  }
  out.view_mix_px = viewNormalMixTargetPx(params, height);
  if (scale === "resolve") {
    // SPEC §9: independent gains; close up the view light takes over.
    out.gains = true;
    out.bound = params.resolve_bound;
    const meanView = worldAreaSum > 0 ? viewLightSum / worldAreaSum : 0;
    ({ exposure: out.exposure, bright_share: out.bright_share } = frameExposure(meanView));
    out.view_weight = 1;
    const facePx = 2 * Math.sqrt(Math.max(out.view_area, 0) / Math.PI);
    const closeUp = 1 / (1 + (facePx / kCloseUpFacePx) * (facePx / kCloseUpFacePx));
    for (let l = 0; l < levels; ++l) {
      out.level_weight[l] *= closeUp;
      out.level_blend[l] =
        resolveShareScale(l, levels) * resolveLevelShare(l) * params.resolve_contrast * out.level_weight[l];
      if (out.level_weight[l] > 0) out.all_zero = false;
    }
    return out;
  }
  let total = out.view_weight;
  for (const w of out.level_weight) total += w;
  out.all_zero = !(total > 0);
  if (out.all_zero) return out;
  for (let l = 0; l < levels; ++l) out.level_blend[l] = out.level_weight[l] / total;
  out.view_blend = out.view_weight / total;
  const floor = Math.min(Math.max(params.view_floor, 0), 1);
  if (out.view_blend < floor) {
    const down = (1 - floor) / (1 - out.view_blend);
    for (let l = 0; l < levels; ++l) out.level_blend[l] *= down;
    out.view_blend = floor;
  }
  return out;
}

// renderer.cpp's uniforms of the adaptive view light (aer.vert.glsl): the depth axis
// z = dot(p, xyz) + w, and the depth at which a typical face spans the view normal's mix
// target (viewNormalMixTargetPx).
export function viewLightUniforms(model, camera, height, params) {
  const target = viewNormalMixTargetPx(params, height);
  const faceWorld = 2 * Math.sqrt(model.mean_face_area / Math.PI);
  const faceDepth = (faceWorld * focalPixels(camera, height)) / target;
  const f = camera.forward;
  const e = camera.pose.eye;
  const axis = camera.pose.projection === "ortho"
    ? [0, 0, 0, 1]
    : [f[0], f[1], f[2], -(f[0] * e[0] + f[1] * e[1] + f[2] * e[2])];
  return { depthAxis: axis, faceDepth };
}
