// The camera of aer's web viewer: the same poses, orbits, clip planes and matrices as
// include/aer/camera.hpp (OpenGL conventions: right-handed view space looking down -z, clip depth
// in [-1, 1]) and the turntable controller of include/aer/camera_controller.hpp, so that a camera
// file of `aer render --save-camera` shows the same view here. Vectors are [x, y, z] arrays,
// matrices Float32Array(16) column-major. Angles in degrees at this interface.

export const vec = {
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  length: (a) => Math.hypot(a[0], a[1], a[2]),
  normalize: (a) => {
    const l = Math.hypot(a[0], a[1], a[2]);
    return [a[0] / l, a[1] / l, a[2] / l];
  },
};

const radians = (deg) => (deg * Math.PI) / 180;
const degrees = (rad) => (rad * 180) / Math.PI;
const finite3 = (v) => Array.isArray(v) && v.length === 3 && v.every((x) => Number.isFinite(x));

// camera.hpp orbitFrame: front from the model toward the camera at azimuth 0, side toward screen
// right (side = up x front).
export function orbitFrame(upIn) {
  const up = vec.normalize(upIn);
  const minusY = [0, -1, 0];
  let front = vec.sub(minusY, vec.scale(up, vec.dot(minusY, up)));
  if (vec.length(front) < 1e-3) {
    const z = [0, 0, 1];
    front = vec.sub(z, vec.scale(up, vec.dot(z, up)));
  }
  front = vec.normalize(front);
  return { up, front, side: vec.cross(up, front) };
}

// camera.hpp framingDistance: the whole bounding sphere in view with a 5% margin.
export function framingDistance(fovDeg, aspect) {
  const halfV = radians(fovDeg) / 2;
  const half = Math.min(halfV, Math.atan(Math.tan(halfV) * aspect));
  return 1.05 / Math.sin(half);
}

// camera.hpp orbitPose. params: {azimuth_deg, elevation_deg, distance (radii), fov_deg, up,
// projection ("perspective" | "ortho")}.
export function orbitPose(sphere, params) {
  const f = orbitFrame(params.up);
  const az = radians(params.azimuth_deg);
  const elevation = Math.min(Math.max(params.elevation_deg, -90), 90);
  const alongUp = Math.abs(elevation) === 90;  // straight down: north (-front) at the top
  const el = radians(elevation);
  const horizontal = vec.add(vec.scale(f.front, Math.cos(az)), vec.scale(f.side, Math.sin(az)));
  const dir = alongUp
    ? vec.scale(f.up, Math.sign(elevation))
    : vec.add(vec.scale(horizontal, Math.cos(el)), vec.scale(f.up, Math.sin(el)));
  const radius = sphere.radius > 0 ? sphere.radius : 1;
  const pose = {
    eye: vec.add(sphere.center, vec.scale(dir, params.distance * radius)),
    target: sphere.center.slice(),
    up: alongUp ? vec.scale(f.front, -1) : f.up,
    fov_deg: params.fov_deg,
    projection: params.projection === "ortho" ? "ortho" : "perspective",
  };
  if (pose.projection === "ortho")
    pose.ortho_height = 2 * params.distance * radius * Math.tan(radians(params.fov_deg) / 2);
  return pose;
}

// A camera file's JSON (camera.hpp CameraPose) as a pose; throws Error naming what is wrong.
export function poseFromJson(j) {
  if (typeof j !== "object" || j === null) throw new Error("a camera must be a JSON object");
  for (const key of ["eye", "target"])
    if (!finite3(j[key])) throw new Error(`camera "${key}" must be an array of three numbers`);
  const pose = {
    eye: j.eye.slice(),
    target: j.target.slice(),
    up: j.up === undefined ? [0, 0, 1] : j.up,
    fov_deg: j.fov_deg === undefined ? 40 : j.fov_deg,
    projection: j.projection === undefined ? "perspective" : j.projection,
  };
  if (!finite3(pose.up)) throw new Error('camera "up" must be an array of three numbers');
  if (!(pose.fov_deg > 0 && pose.fov_deg < 180))
    throw new Error('camera "fov_deg" must be between 0 and 180');
  if (pose.projection === "orthographic") pose.projection = "ortho";
  if (pose.projection !== "perspective" && pose.projection !== "ortho")
    throw new Error(`camera projection "${pose.projection}" is not perspective or ortho`);
  if (pose.projection === "ortho") {
    if (!(j.ortho_height > 0 && Number.isFinite(j.ortho_height)))
      throw new Error('an orthographic camera needs a positive "ortho_height"');
    pose.ortho_height = j.ortho_height;
    if (j.ortho_width !== undefined) {
      if (!(j.ortho_width > 0 && Number.isFinite(j.ortho_width)))
        throw new Error('camera "ortho_width" must be positive');
      pose.ortho_width = j.ortho_width;
    }
  }
  return pose;
}

export function poseToJson(pose) {
  const j = { eye: pose.eye, target: pose.target, up: pose.up, fov_deg: pose.fov_deg };
  if (pose.projection === "ortho") {
    j.projection = "ortho";
    j.ortho_height = pose.ortho_height;
    if (pose.ortho_width > 0) j.ortho_width = pose.ortho_width;
  }
  return j;
}

// camera.hpp makeCamera: the pose with near/far planes enclosing the sphere (2% margin).
export function makeCamera(pose, sphere) {
  const d = vec.sub(pose.target, pose.eye);
  if (vec.length(d) === 0) throw new Error("camera: eye and target are the same point");
  const fwd = vec.normalize(d);
  if (vec.length(vec.cross(fwd, vec.normalize(pose.up))) < 1e-4)
    throw new Error("camera: up must not be parallel to the view direction");
  const camera = { pose: { ...pose, up: vec.normalize(pose.up) }, forward: fwd };
  const radius = sphere.radius > 0 ? sphere.radius : 1;
  const centreDepth = vec.dot(vec.sub(sphere.center, pose.eye), fwd);
  const margin = 1.02 * radius;
  if (pose.projection === "ortho") {
    camera.near = centreDepth - margin;
    camera.far = centreDepth + margin;
    return camera;
  }
  camera.far = Math.max(centreDepth + margin, 2e-3 * radius);
  camera.near = Math.max(centreDepth - margin, 1e-3 * radius);
  camera.near = Math.max(camera.near, camera.far * 1e-5);
  return camera;
}

export const isOrtho = (camera) => camera.pose.projection === "ortho";

// glm::lookAt.
export function viewMatrix(camera) {
  const { eye, up } = camera.pose;
  const f = camera.forward;
  const s = vec.normalize(vec.cross(f, up));
  const u = vec.cross(s, f);
  const m = new Float32Array(16);
  m[0] = s[0]; m[4] = s[1]; m[8] = s[2];
  m[1] = u[0]; m[5] = u[1]; m[9] = u[2];
  m[2] = -f[0]; m[6] = -f[1]; m[10] = -f[2];
  m[12] = -vec.dot(s, eye);
  m[13] = -vec.dot(u, eye);
  m[14] = vec.dot(f, eye);
  m[15] = 1;
  return m;
}

// glm::perspective / glm::ortho (right-handed, depth -1..1).
export function projectionMatrix(camera, aspect) {
  const m = new Float32Array(16);
  const n = camera.near, f = camera.far;
  if (isOrtho(camera)) {
    const h = 0.5 * camera.pose.ortho_height;
    const w = camera.pose.ortho_width > 0 ? 0.5 * camera.pose.ortho_width : h * aspect;
    m[0] = 1 / w;
    m[5] = 1 / h;
    m[10] = -2 / (f - n);
    m[14] = -(f + n) / (f - n);
    m[15] = 1;
    return m;
  }
  const t = Math.tan(radians(camera.pose.fov_deg) / 2);
  m[0] = 1 / (aspect * t);
  m[5] = 1 / t;
  m[10] = -(f + n) / (f - n);
  m[11] = -1;
  m[14] = -(2 * f * n) / (f - n);
  return m;
}

export function multiply(a, b) {
  const m = new Float32Array(16);
  for (let c = 0; c < 4; ++c)
    for (let r = 0; r < 4; ++r) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      m[c * 4 + r] = s;
    }
  return m;
}

// Perspective: focal length in pixels; orthographic: pixels per model unit.
export function focalPixels(camera, viewportHeight) {
  if (isOrtho(camera)) return viewportHeight / camera.pose.ortho_height;
  return (0.5 * viewportHeight) / Math.tan(radians(camera.pose.fov_deg) / 2);
}

// (eye, 1) perspective, (unit direction toward the camera, 0) orthographic.
export function eyeHomogeneous(camera) {
  if (isOrtho(camera)) return [-camera.forward[0], -camera.forward[1], -camera.forward[2], 0];
  return [...camera.pose.eye, 1];
}

// camera.hpp Camera::projectedArea: pixels of a small element of vector area va at p.
export function projectedArea(camera, va, p, viewportHeight, viewportWidth = 0) {
  const f = focalPixels(camera, viewportHeight);
  if (isOrtho(camera)) {
    const fx = camera.pose.ortho_width > 0 && viewportWidth > 0 ? viewportWidth / camera.pose.ortho_width : f;
    return f * fx * -vec.dot(va, camera.forward);
  }
  const z = vec.dot(vec.sub(p, camera.pose.eye), camera.forward);
  if (!(z > 0)) return 0;
  return (f * f * vec.dot(va, vec.sub(camera.pose.eye, p))) / (z * z * z);
}

// Moves value by delta toward a limit without crossing it (camera_controller.cpp clampedStep).
function clampedStep(value, delta, lo, hi) {
  const next = value + delta;
  if (delta > 0) return Math.min(next, Math.max(value, hi));
  if (delta < 0) return Math.max(next, Math.min(value, lo));
  return value;
}

// camera_controller.hpp: orbit (left drag), pan (middle or shift+left drag), zoom (wheel), reset.
export class CameraController {
  constructor(sphere, homePose) {
    this.sphere = sphere;
    this.home = homePose;
    this.pose = { ...homePose };
    this.drag = null;
    this.params = { orbitDegPerPx: 0.3, zoomPerStep: 0.9, minDistance: 1e-3, maxDistance: 100,
                    minPoleDeg: 0.5 };
  }
  reset() {
    this.pose = { ...this.home };
    this.drag = null;
  }
  setHome(pose) {
    this.home = pose;
    this.reset();
  }
  distance() {
    return vec.length(vec.sub(this.pose.eye, this.pose.target));
  }
  orbit(azimuthDeg, elevationDeg) {
    if ((azimuthDeg === 0 && elevationDeg === 0) || !Number.isFinite(azimuthDeg + elevationDeg))
      return;
    const up = vec.normalize(this.pose.up);
    const offset = vec.sub(this.pose.eye, this.pose.target);
    const d = vec.length(offset);
    if (!(d > 0)) return;
    const el = degrees(Math.asin(Math.min(Math.max(vec.dot(offset, up) / d, -1), 1)));
    let h = vec.sub(offset, vec.scale(up, vec.dot(offset, up)));
    if (vec.length(h) < 1e-6 * d) return;
    h = vec.normalize(h);
    const az = radians(azimuthDeg);
    h = vec.normalize(vec.add(vec.scale(h, Math.cos(az)), vec.scale(vec.cross(up, h), Math.sin(az))));
    const limit = 90 - this.params.minPoleDeg;
    const newEl = radians(clampedStep(el, elevationDeg, -limit, limit));
    this.pose.eye = vec.add(this.pose.target,
                            vec.scale(vec.add(vec.scale(h, Math.cos(newEl)),
                                              vec.scale(up, Math.sin(newEl))), d));
  }
  pan(dx, dy, viewportHeight) {
    if ((dx === 0 && dy === 0) || !(viewportHeight > 0)) return;
    const offset = vec.sub(this.pose.target, this.pose.eye);
    const d = vec.length(offset);
    if (!(d > 0)) return;
    const forward = vec.scale(offset, 1 / d);
    const right = vec.normalize(vec.cross(forward, vec.normalize(this.pose.up)));
    const cameraUp = vec.cross(right, forward);
    const viewHeight = this.pose.projection === "ortho"
      ? this.pose.ortho_height
      : 2 * d * Math.tan(radians(this.pose.fov_deg) / 2);
    const s = viewHeight / viewportHeight;
    const delta = vec.add(vec.scale(right, -dx * s), vec.scale(cameraUp, dy * s));
    this.pose.eye = vec.add(this.pose.eye, delta);
    this.pose.target = vec.add(this.pose.target, delta);
  }
  zoom(steps) {
    if (steps === 0 || !Number.isFinite(steps)) return;
    const offset = vec.sub(this.pose.eye, this.pose.target);
    const d = vec.length(offset);
    if (!(d > 0)) return;
    const radius = this.sphere.radius > 0 ? this.sphere.radius : 1;
    const wanted = d * Math.pow(this.params.zoomPerStep, steps);
    const next = clampedStep(d, wanted - d, this.params.minDistance * radius,
                             this.params.maxDistance * radius);
    if (next === d) return;
    this.pose.eye = vec.add(this.pose.target, vec.scale(offset, next / d));
    if (this.pose.projection === "ortho") this.pose.ortho_height *= next / d;
  }
  // button: 0 left, 1 middle (DOM MouseEvent.button).
  pointerDown(button, shift, x, y) {
    if (this.drag) return;
    if (button === 0) this.drag = shift ? "pan" : "orbit";
    else if (button === 1) this.drag = "pan";
    else return;
    this.dragButton = button;
    this.lastX = x;
    this.lastY = y;
  }
  pointerMove(x, y, viewportHeight) {
    const dx = x - this.lastX, dy = y - this.lastY;
    this.lastX = x;
    this.lastY = y;
    if (this.drag === "orbit") this.orbit(-dx * this.params.orbitDegPerPx, dy * this.params.orbitDegPerPx);
    else if (this.drag === "pan") this.pan(dx, dy, viewportHeight);
  }
  pointerUp(button) {
    if (this.drag && button === this.dragButton) this.drag = null;
  }
}
