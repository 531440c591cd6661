// Reads the .glb of `aer export` (layout: docs/web.md, writer: src/io/gltf_write.cpp): its JSON,
// its buffer views (decoded with meshoptimizer's decoder where EXT_meshopt_compression holds
// them) and what the renderer and the weights need, as typed arrays over the decoded bytes.

const kComponentBytes = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const kComponents = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };

// bytes: Uint8Array of the whole file. decoder: meshoptimizer's MeshoptDecoder (only needed for
// compressed files). Throws Error naming what is wrong.
export async function readGlb(bytes, decoder) {
  if (bytes.byteLength < 20) throw new Error("the model is not a glTF binary (too short)");
  const data = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (data.getUint32(0, true) !== 0x46546c67 || data.getUint32(4, true) !== 2)
    throw new Error("the model is not a glTF 2.0 binary");
  let at = 12, json = null, bin = new Uint8Array(0);
  while (at + 8 <= bytes.byteLength) {
    const length = data.getUint32(at, true), type = data.getUint32(at + 4, true);
    const chunk = bytes.subarray(at + 8, at + 8 + length);
    if (type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(chunk));
    else if (type === 0x004e4942) bin = chunk;
    at += 8 + length;
  }
  if (!json) throw new Error("the model has no JSON chunk");
  const aer = json.meshes?.[0]?.extras?.aer;
  if (!aer) throw new Error("the model carries no aer bake (meshes[0].extras.aer)");
  if (aer.format !== 1) throw new Error(`aer model format ${aer.format} is not 1`);

  // The bytes of a buffer view, decoded when compressed: a fresh aligned copy either way.
  const viewBytes = async (index) => {
    const view = json.bufferViews[index];
    const ext = view.extensions?.EXT_meshopt_compression;
    if (ext) {
      if (!decoder) throw new Error("the model is compressed and no meshopt decoder is loaded");
      await decoder.ready;
      const out = new Uint8Array(ext.count * ext.byteStride);
      const source = bin.subarray(ext.byteOffset ?? 0, (ext.byteOffset ?? 0) + ext.byteLength);
      decoder.decodeGltfBuffer(out, ext.count, ext.byteStride, source, ext.mode, ext.filter ?? "NONE");
      return out;
    }
    if (view.buffer !== 0) throw new Error(`buffer view ${index} is in no data the file holds`);
    const from = view.byteOffset ?? 0;
    return bin.slice(from, from + view.byteLength);
  };
  const accessor = async (index) => {
    const a = json.accessors[index];
    const view = json.bufferViews[a.bufferView];
    const bytes = await viewBytes(a.bufferView);
    const size = kComponentBytes[a.componentType] * kComponents[a.type];
    const ext = view.extensions?.EXT_meshopt_compression;
    return {
      bytes: bytes.subarray(a.byteOffset ?? 0),
      componentType: a.componentType,
      normalized: !!a.normalized,
      components: kComponents[a.type],
      count: a.count,
      stride: view.byteStride ?? ext?.byteStride ?? size,
    };
  };
  const typed = (acc, Type) =>
    new Type(acc.bytes.buffer, acc.bytes.byteOffset, acc.count * acc.components);

  // Every primitive draws the same vertices (SPEC §11: one a texture group, each with its
  // material); their indices go into one buffer, a group a run of it.
  const primitives = json.meshes[0].primitives;
  const primitive = primitives[0];
  const attributes = {};
  for (const [name, index] of Object.entries(primitive.attributes))
    attributes[name] = await accessor(index);
  for (const name of ["POSITION", "NORMAL", aer.smooth_normal_attribute, ...aer.level_attributes])
    if (!attributes[name]) throw new Error(`the model lacks the attribute ${name}`);
  const runs = [];
  for (const prim of primitives) {
    if (prim.attributes.POSITION !== primitive.attributes.POSITION)
      throw new Error("the model's primitives do not share their vertices");
    const acc = await accessor(prim.indices);
    if (acc.componentType !== 5125) throw new Error("the model's indices are not 32-bit");
    runs.push({ indices: typed(acc, Uint32Array), material: json.materials?.[prim.material] });
  }
  const indexCount = runs.reduce((n, r) => n + r.indices.length, 0);
  const allIndices = new Uint32Array(indexCount);
  const groups = [];
  for (let at = 0, g = 0; g < runs.length; at += runs[g].indices.length, ++g) {
    allIndices.set(runs[g].indices, at);
    const info = runs[g].material?.pbrMetallicRoughness?.baseColorTexture;
    groups.push({ first: at, count: runs[g].indices.length, texture: info ? info.index : -1 });
  }
  // The base-colour textures: the image's bytes, its type and the sampler's wrap modes (decoded
  // into pixels by the page, render.js).
  const textures = [];
  for (const t of json.textures ?? []) {
    const image = json.images[t.source];
    const sampler = json.samplers?.[t.sampler] ?? {};
    textures.push({
      bytes: await viewBytes(image.bufferView), mime: image.mimeType,
      wrapS: sampler.wrapS ?? 10497, wrapT: sampler.wrapT ?? 10497,
    });
  }
  const node = json.nodes.find((n) => n.mesh === 0) ?? {};
  const p = aer.parts;
  const parts = {
    count: p.count,
    centroid: typed(await accessor(p.centroid), Float32Array),
    vector_area: typed(await accessor(p.vector_area), Float32Array),
    area: typed(await accessor(p.area), Float32Array),
    face_count: typed(await accessor(p.face_count), Uint32Array),
    level_area: p.level_area,
  };
  return {
    json,
    aer,
    name: json.meshes[0].name ?? "",
    attributes,
    indices: allIndices,
    groups,
    textures,
    // SPEC §11: whether the model carries colours (COLOR_0) or textures to multiply the shading by.
    coloured: !!attributes.COLOR_0 || groups.some((g) => g.texture >= 0),
    vertexCount: attributes.POSITION.count,
    faceCount: indexCount / 3,
    // Quantised positions: p = translation + scale * q (one scale for all axes).
    positionOffset: node.translation ?? [0, 0, 0],
    positionScale: node.scale ? node.scale[0] : 1,
    // What the weights read (weights.js frameWeights).
    parts,
    mean_face_area: aer.mean_face_area,
    sphere: aer.sphere,
  };
}
