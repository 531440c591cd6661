#!/usr/bin/env python3
"""Writes the odd-but-legal mesh files of tests/data/odd/ and their EXPECTED counts.

Each file holds a tetrahedron (4 vertices, 4 faces) or a cube (8 vertices, 12 triangles from 6
quads) the way some real writer stores it: banners without `comment`, obj_info, CRLF line ends,
extra vertex and face properties, other index types, big-endian, quads, triangle strips,
texture coordinates and normals, relative OBJ indices, OFF variants, an STL whose binary header
starts with "solid", glTF with a node transform. tests/test_io.cpp (IoCorpus) loads every one.
Rerun: python3 tests/data/odd/make-odd.py (deterministic).
"""
import base64, json, os, struct

here = os.path.dirname(os.path.abspath(__file__))
T_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
T_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
C_V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
C_Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
expected = []


def put(name, data, vertices, faces):
    mode = 'wb' if isinstance(data, bytes) else 'w'
    with open(os.path.join(here, name), mode, newline='' if mode == 'w' else None) as f:
        f.write(data)
    expected.append((name, vertices, faces))


def ply_ascii(header_extra, vertices, faces, crlf=False, vprops="", fprops="", vextra=lambda i: "", fextra=lambda i: ""):
    nl = "\r\n" if crlf else "\n"
    lines = ["ply", "format ascii 1.0"] + header_extra + [f"element vertex {len(vertices)}",
             "property float x", "property float y", "property float z"] + ([vprops] if vprops else []) + \
            [f"element face {len(faces)}", "property list uchar int vertex_indices"] + ([fprops] if fprops else []) + ["end_header"]
    body = [" ".join(str(c) for c in v) + vextra(i) for i, v in enumerate(vertices)]
    body += [f"{len(f)} " + " ".join(map(str, f)) + fextra(i) for i, f in enumerate(faces)]
    return nl.join(lines + body) + nl


put("blender247_banner.ply", ply_ascii(["Created by Blender3D 247 - www.blender.org, source file: 'tetra.blend'"], T_V, T_F), 4, 4)
put("comments_obj_info_crlf.ply", ply_ascii(["comment made by hand", "obj_info scanner 3.1", "comment"], T_V, T_F, crlf=True), 4, 4)
put("quads.ply", ply_ascii([], C_V, C_Q, vprops="property uchar red\nproperty uchar green\nproperty uchar blue",
                           vextra=lambda i: " 200 100 50"), 8, 12)


def ply_binary(fmt, endian, vertices, faces, coord="float", count="uchar", index="int", extra=True, list_name="vertex_indices"):
    e = '<' if endian == 'little' else '>'
    cf = {'float': 'f', 'double': 'd'}[coord]
    tf = {'uchar': 'B', 'ushort': 'H', 'short': 'h', 'int': 'i', 'uint': 'I', 'char': 'b'}
    header = ["ply", f"format binary_{endian}_endian 1.0", "comment binary with extra properties",
              f"element vertex {len(vertices)}", f"property {coord} x", f"property {coord} y", f"property {coord} z"]
    if extra:
        header += ["property float nx", "property float ny", "property float nz", "property float s", "property float t"]
    header += [f"element face {len(faces)}", f"property list {count} {index} {list_name}"]
    if extra:
        header += ["property uchar flags", "property float quality"]
    header += ["element material 1", "property uchar ambient_red", "end_header"]
    out = bytearray(("\n".join(header) + "\n").encode())
    for v in vertices:
        out += struct.pack(e + cf * 3, *v)
        if extra:
            out += struct.pack(e + 'fffff', 0, 0, 1, 0.5, 0.5)
    for f in faces:
        out += struct.pack(e + tf[count], len(f)) + struct.pack(e + tf[index] * len(f), *f)
        if extra:
            out += struct.pack(e + 'Bf', 7, 0.25)
    out += bytes([9])  # the material
    return bytes(out)


put("binary_extra_properties.ply", ply_binary('', 'little', T_V, T_F), 4, 4)
put("index_uint.ply", ply_binary('', 'little', T_V, T_F, index="uint", extra=False), 4, 4)
put("index_short_count_ushort.ply", ply_binary('', 'little', C_V, C_Q, count="ushort", index="short", extra=False), 8, 12)
put("big_endian_double.ply", ply_binary('', 'big', T_V, T_F, coord="double"), 4, 4)
put("vertex_index_name.ply", ply_binary('', 'little', T_V, T_F, list_name="vertex_index", extra=False), 4, 4)
strip = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n" \
        "element tristrips 1\nproperty list int int vertex_indices\nend_header\n" + \
        "".join(f"{x} {y} {z}\n" for x, y, z in T_V) + "9 0 2 1 3 -1 0 3 2 -1\n"
put("tristrips.ply", strip, 4, 3)

obj = ["# cube with texture coordinates and normals, CRLF", "mtllib missing.mtl", "o cube", "g side"]
obj += [f"v {x} {y} {z}" for x, y, z in C_V] + ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1", "vn 0 0 1", "usemtl nothing", "s off"]
obj += ["f " + " ".join(f"{i + 1}/{k + 1}/1" for k, i in enumerate(q)) for q in C_Q]
put("quads_uv_normals_crlf.obj", "\r\n".join(obj) + "\r\n", 8, 12)
rel = ["v %g %g %g" % v for v in T_V] + ["f -4 -2 -3", "f -4 -3 -1", "f -4 -1 -2", "f -3 -2 -1"]
put("relative_indices.obj", "\n".join(rel) + "\n", 4, 4)
put("comments_colours.off", "OFF\n# a comment\n4 4 6\n\n" + "".join("%g %g %g\n" % v for v in T_V) +
    "".join("3 %d %d %d 255 0 0\n" % f for f in T_F), 4, 4)
put("vertex_colours_coff.off", "COFF\n4 4 0\n" + "".join("%g %g %g 255 255 255 255\n" % v for v in T_V) +
    "".join("3 %d %d %d\n" % f for f in T_F), 4, 4)


def tri_normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]; w = [c[i] - a[i] for i in range(3)]
    return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])


tris = [(q[0], q[1], q[2]) for q in C_Q] + [(q[0], q[2], q[3]) for q in C_Q]
stl = ["solid  cube exported"]
for t in tris:
    a, b, c = (C_V[i] for i in t)
    stl += ["  facet normal %g %g %g" % tri_normal(a, b, c), "    outer   loop"]
    stl += ["\tvertex %g %g %g" % v for v in (a, b, c)] + ["    endloop", "  endfacet"]
put("ascii_odd_spacing.stl", "\n".join(stl + ["endsolid cube exported"]) + "\n", 8, 12)
binary = bytearray(b"solid binary file whose header starts like an ascii one".ljust(80, b" "))
binary += struct.pack('<I', len(tris))
for t in tris:
    a, b, c = (C_V[i] for i in t)
    binary += struct.pack('<12fH', *tri_normal(a, b, c), *a, *b, *c, 0)
put("binary_header_says_solid.stl", bytes(binary), 8, 12)

positions = b"".join(struct.pack('<3f', *v) for v in T_V)
indices = b"".join(struct.pack('<3H', *f) for f in T_F) + b"\0\0"
buf = positions + indices
gltf = {"asset": {"version": "2.0", "generator": "tests/data/odd/make-odd.py"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"children": [1], "scale": [2, 2, 2]}, {"mesh": 0, "translation": [1, 0, 0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(buf), "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
                        {"buffer": 0, "byteOffset": len(positions), "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
                      {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]}
put("node_transforms.gltf", json.dumps(gltf, indent=1) + "\n", 4, 4)

with open(os.path.join(here, "EXPECTED"), "w") as f:
    f.write("# file vertices faces (after loading: welded, triangulated); written by make-odd.py\n")
    for name, v, fc in expected:
        f.write(f"{name} {v} {fc}\n")
