#!/usr/bin/env python3
"""Writes the hand-made seed corpora of fuzz/corpus/ (docs/fuzzing.md).

Small valid inputs for each reader plus a few malformed ones. Run from anywhere:
    python3 fuzz/make_seeds.py
It rewrites only the files it names; fuzz/corpus/image/*.jpg, *.tif, *.webp and
fuzz/corpus/range_image/*.tif were encoded once with OpenCV (cv::imencode) and are kept.
"""
import base64
import json
import os
import shutil
import struct
import zlib

ROOT = os.path.dirname(os.path.abspath(__file__))
PROJECT = os.path.dirname(ROOT)
CORPUS = os.path.join(ROOT, "corpus")


def put(harness, name, data):
    d = os.path.join(CORPUS, harness)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- meshes: a unit cube
CUBE_V = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
# Outward counter-clockwise quads, vertex index = 4x + 2y + z.
CUBE_Q = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
CUBE_T = [t for a, b, c, d in CUBE_Q for t in ((a, b, c), (a, c, d))]


def normal(t):
    a, b, c = (CUBE_V[i] for i in t)
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def obj():
    v = "".join("v %g %g %g\n" % p for p in CUBE_V)
    put("model_obj", "cube_tris.obj", "# unit cube\no cube\n" + v + "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in CUBE_T))
    quads = "".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in CUBE_Q)
    put("model_obj", "cube_quads.obj", v + quads)
    vt = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    vn = "vn 1 0 0\n"
    faces = "".join("f %d/1/1 %d/2/1 %d/3/1 %d/4/1\n" % tuple(i + 1 for i in q) for q in CUBE_Q)
    put("model_obj", "cube_groups.obj",
        "mtllib missing.mtl\n" + v + vt + vn + "g hull\nusemtl olive\n" + faces[: faces.index("\n", 40) + 1] +
        "g turret\nusemtl sand\n" + faces[faces.index("\n", 40) + 1:] + "l 1 2\np 3\n")
    put("model_obj", "negative_indices.obj", v + "f -8 -7 -5\nf -8 -5 -6\n")
    put("model_obj", "bad_index.obj", v + "f 1 2 99\n")
    put("model_obj", "degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    put("model_obj", "garbage.obj", "v 1 nan 2\nv inf 0 0\nv 0 1e308 0\nf 1 2 3\nf 1\n")


def ply():
    head = "ply\nformat %s 1.0\ncomment unit cube\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n" \
           "element face 12\nproperty list uchar int vertex_indices\nend_header\n"
    body = "".join("%g %g %g\n" % p for p in CUBE_V) + "".join("3 %d %d %d\n" % t for t in CUBE_T)
    put("model_ply", "cube_ascii.ply", head % "ascii" + body)
    b = b"".join(struct.pack("<fff", *p) for p in CUBE_V) + b"".join(struct.pack("<Biii", 3, *t) for t in CUBE_T)
    put("model_ply", "cube_binary_le.ply", (head % "binary_little_endian").encode() + b)
    bb = b"".join(struct.pack(">fff", *p) for p in CUBE_V) + b"".join(struct.pack(">Biii", 3, *t) for t in CUBE_T)
    put("model_ply", "cube_binary_be.ply", (head % "binary_big_endian").encode() + bb)
    quad_head = head.replace("element face 12", "element face 6") % "ascii"
    put("model_ply", "cube_quads_color.ply",
        quad_head.replace("property float z\n", "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n") +
        "".join("%g %g %g 200 100 50\n" % p for p in CUBE_V) + "".join("4 %d %d %d %d\n" % q for q in CUBE_Q))
    put("model_ply", "truncated_binary.ply", (head % "binary_little_endian").encode() + b[:40])
    put("model_ply", "face_count_too_big.ply", (head % "ascii").replace("element face 12", "element face 1000000") + body)
    put("model_ply", "bad_index.ply", (head % "ascii").replace("element face 12", "element face 1") +
        "".join("%g %g %g\n" % p for p in CUBE_V) + "3 0 1 4000000\n")


def stl():
    facets = "".join("  facet normal %g %g %g\n    outer loop\n" % normal(t) +
                     "".join("      vertex %g %g %g\n" % CUBE_V[i] for i in t) + "    endloop\n  endfacet\n" for t in CUBE_T)
    put("model_stl", "cube_ascii.stl", "solid cube\n" + facets + "endsolid cube\n")
    b = b"".join(struct.pack("<3f", *normal(t)) + b"".join(struct.pack("<3f", *CUBE_V[i]) for i in t) + b"\0\0" for t in CUBE_T)
    put("model_stl", "cube_binary.stl", b"binary cube".ljust(80, b" ") + struct.pack("<I", len(CUBE_T)) + b)
    put("model_stl", "binary_count_too_big.stl", b"x".ljust(80, b" ") + struct.pack("<I", 0xFFFFFFF) + b[:100])
    put("model_stl", "ascii_unterminated.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n")


def off():
    v = "".join("%g %g %g\n" % p for p in CUBE_V)
    put("model_off", "cube.off", "OFF\n# unit cube\n8 6 12\n" + v + "".join("4 %d %d %d %d\n" % q for q in CUBE_Q))
    put("model_off", "cube_tris.off", "OFF\n8 12 0\n" + v + "".join("3 %d %d %d\n" % t for t in CUBE_T))
    put("model_off", "cube_coff.off", "COFF\n8 6 0\n" + "".join("%g %g %g 255 0 0 255\n" % p for p in CUBE_V) +
        "".join("4 %d %d %d %d\n" % q for q in CUBE_Q))
    put("model_off", "bad_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    put("model_off", "counts_too_big.off", "OFF\n99999999 99999999 0\n0 0 0\n")
    put("model_off", "truncated.off", "OFF\n8 6 12\n" + v[:30])


def gltf():
    pos = b"".join(struct.pack("<3f", *p) for p in CUBE_V)
    idx = b"".join(struct.pack("<3H", *t) for t in CUBE_T)
    buf = pos + idx
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "cube", "mesh": 0, "translation": [0, 0.5, 0]}],
        "meshes": [{"name": "cube", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"name": "olive", "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.35, 0.2, 1]}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-0.5] * 3, "max": [0.5] * 3},
            {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos), "target": 34962},
            {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx), "target": 34963},
        ],
        "buffers": [{"byteLength": len(buf)}],
    }
    d = json.loads(json.dumps(doc))
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    put("model_gltf", "cube.gltf", json.dumps(d, indent=1))
    # Two nodes sharing the mesh, one mirrored.
    d2 = json.loads(json.dumps(d))
    d2["scenes"][0]["nodes"] = [0, 1]
    d2["nodes"].append({"name": "mirror", "mesh": 0, "scale": [-1, 1, 1], "translation": [2, 0, 0]})
    put("model_gltf", "cube_two_nodes.gltf", json.dumps(d2))
    d3 = json.loads(json.dumps(d))
    d3["accessors"][1]["count"] = 3600
    put("model_gltf", "accessor_past_buffer.gltf", json.dumps(d3))
    d4 = json.loads(json.dumps(d))
    d4["buffers"][0]["uri"] = "missing.bin"
    put("model_gltf", "missing_buffer.gltf", json.dumps(d4))
    d5 = json.loads(json.dumps(d))
    d5["nodes"][0]["children"] = [0]
    put("model_gltf", "node_cycle.gltf", json.dumps(d5))
    put("model_gltf", "truncated.gltf", json.dumps(d)[:300])

    # The same cube as a binary glTF: header, JSON chunk, BIN chunk (4-byte aligned).
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    b = buf + b"\0" * (-len(buf) % 4)
    glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(j) + 8 + len(b)) + \
        struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(b), 0x004E4942) + b
    put("model_glb", "cube.glb", glb)
    put("model_glb", "truncated.glb", glb[:200])
    bad_len = bytearray(glb)
    bad_len[12:16] = struct.pack("<I", 0x7FFFFFF0)
    put("model_glb", "chunk_length_too_big.glb", bytes(bad_len))


# ---------------------------------------------------------------- images
def png(width, height, color_type, bit_depth, rows, extra_chunks=b"", iend=True):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + r for r in rows)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0))
    out += extra_chunks + chunk(b"IDAT", zlib.compress(raw, 9))
    if iend:
        out += chunk(b"IEND", b"")
    return out


def images():
    w, h = 8, 6
    put("image", "gray8.png", png(w, h, 0, 8, [bytes((u * 30 + v * 7) & 255 for u in range(w)) for v in range(h)]))
    put("image", "rgb8.png", png(w, h, 2, 8, [bytes(c for u in range(w) for c in (u * 30, v * 40, 128)) for v in range(h)]))
    put("image", "rgba8.png", png(w, h, 6, 8, [bytes(c for u in range(w) for c in (u * 30, v * 40, 9, 200)) for v in range(h)]))
    put("image", "gray16.png", png(w, h, 0, 16, [b"".join(struct.pack(">H", u * 4000 + v) for u in range(w)) for v in range(h)]))
    put("image", "rgb16.png", png(w, h, 2, 16, [b"".join(struct.pack(">3H", u * 4000, v * 9000, 7) for u in range(w)) for v in range(h)]))
    put("image", "gray_alpha8.png", png(w, h, 4, 8, [bytes(c for u in range(w) for c in (u * 30, 255)) for v in range(h)]))
    plte = struct.pack(">I", 6) + b"PLTE" + b"\xff\0\0\0\0\xff"
    plte += struct.pack(">I", zlib.crc32(b"PLTE\xff\0\0\0\0\xff") & 0xFFFFFFFF)
    put("image", "palette1.png", png(w, h, 3, 1, [bytes([0b10101010]) for _ in range(h)], extra_chunks=plte))
    put("image", "gray8.pgm", b"P5\n# grey\n%d %d\n255\n" % (w, h) + bytes(range(w * h)))
    put("image", "gray16.pgm", b"P5\n%d %d\n65535\n" % (w, h) + b"".join(struct.pack(">H", i * 1000) for i in range(w * h)))
    put("image", "ascii.pgm", "P2\n3 2\n15\n0 5 10\n15 3 7\n")
    put("image", "rgb.ppm", b"P6\n%d %d\n255\n" % (w, h) + bytes(i % 256 for i in range(w * h * 3)))
    row = bytes(c for u in range(w) for c in (u * 30, 50, 200))  # BGR, 24 bytes: already 4-aligned
    put("image", "bgr24.bmp", b"BM" + struct.pack("<IHHI", 54 + len(row) * h, 0, 0, 54) +
        struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(row) * h, 2835, 2835, 0, 0) + row * h)
    good = png(w, h, 0, 8, [bytes(w) for _ in range(h)])
    put("image", "no_iend.png", png(w, h, 0, 8, [bytes(w) for _ in range(h)], iend=False))
    put("image", "truncated.png", good[:40])
    bad_crc = bytearray(good)
    bad_crc[29] ^= 0xFF
    put("image", "bad_crc.png", bytes(bad_crc))
    # A small file whose header claims 30000 x 30000 pixels (a decompression bomb, mild).
    put("image", "huge_header.png", png(30000, 30000, 0, 8, [bytes(64)]))
    put("image", "bit_depth_7.png", png(w, h, 0, 7, [bytes(w) for _ in range(h)]))
    put("image", "pgm_size_too_big.pgm", b"P5\n100000 100000\n255\n" + bytes(16))
    put("image", "empty.png", b"")

    # Range images: 16-bit single channel, 120 x 24 (the Fort Carson LADAR).
    rw, rh = 120, 24
    counts = [[(0 if (u + v) % 17 == 0 else 1000 + 20 * u + v) for u in range(rw)] for v in range(rh)]
    put("range_image", "ladar_raw.png", png(rw, rh, 0, 16, [b"".join(struct.pack(">H", c) for c in r) for r in counts]))
    put("range_image", "ladar_zero.png", png(rw, rh, 0, 16, [bytes(2 * rw) for _ in range(rh)]))
    put("range_image", "ladar_raw.pgm", b"P5\n%d %d\n65535\n" % (rw, rh) + b"".join(struct.pack(">H", c) for r in counts for c in r))
    over = [list(r) for r in counts]
    over[3][7] = 4200
    put("range_image", "count_above_max_raw.png", png(rw, rh, 0, 16, [b"".join(struct.pack(">H", c) for c in r) for r in over]))
    put("range_image", "eight_bit.png", png(rw, rh, 0, 8, [bytes(rw) for _ in range(rh)]))
    put("range_image", "wrong_size.png", png(rw, rh - 1, 0, 16, [bytes(2 * rw) for _ in range(rh - 1)]))
    put("range_image", "rgb16.png", png(4, 4, 2, 16, [bytes(24) for _ in range(4)]))
    put("range_image", "huge_header.png", png(40000, 40000, 0, 16, [bytes(64)]))


# ---------------------------------------------------------------- scenes
def scenes():
    os.makedirs(os.path.join(CORPUS, "scene"), exist_ok=True)
    src = os.path.join(PROJECT, "data", "scenes")
    for name in sorted(os.listdir(src)):
        if name.endswith(".yaml"):
            shutil.copyfile(os.path.join(src, name), os.path.join(CORPUS, "scene", name))
    q = "[-0.04213309278308512, 0.9650064789340802, -0.011289528185853222, 0.258572706721188]"
    put("scene", "full_rig_mesh.yaml", f"""modelview_scene: 1
rig:
  mode: full
  platform_from_world: {{translation: [1, -2, 50], rotation: {{heading_pitch_roll_deg: [30, -5, 2]}}}}
sensors:
  - name: cam
    kind: color
    intrinsics: {{su: 700, sv: 700, tu: 319.5, tv: 239.5, width: 640, height: 480,
                 distortion: {{k1: -0.1, k2: 0.01, p1: 0.001, p2: -0.001, k3: 0}}}}
    data: frames/0001.png
  - name: ir
    kind: thermal
    intrinsics: {{su: 400, sv: 400, tu: 159.5, tv: 119.5, width: 320, height: 240}}
    sensor_from_platform: {{translation: [0.1, 0, 0.05], rotation: {{heading_pitch_roll_deg: [1, 2, 3]}}}}
  - name: lidar
    kind: range
    intrinsics: {{su: 200, sv: 200, tu: 63.5, tv: 15.5, width: 128, height: 32}}
    sensor_from_platform: {{rotation: {{quaternion_wxyz: [1, 0, 0, 0]}}}}
    range_units: {{encoding: millimetres}}
models:
  - name: truck
    source: meshes/truck.obj
    up: "+z"
    forward: "-y"
    metres_per_unit: 0.0254
    merge_angle_deg: 2.5
    coplanar_tolerance_m: 0.002
    weld_tolerance_m: 0
    world_from_model: {{translation: [3, 0, 0]}}
  - name: tank
    source: builtin:tank
truth:
  platform_from_world: {{translation: [1, -2, 51]}}
  sensor_from_platform:
    ir: {{translation: [0.11, 0, 0.05]}}
  world_from_model:
    - {{}}
    - rotation: {{heading_pitch_roll_deg: [90, 0, 0]}}
""")
    put("scene", "minimal.yaml", """modelview_scene: 1
rig: {platform_from_world: {translation: [0, 0, 20]}}
sensors: [{name: c, kind: color, intrinsics: {su: 100, sv: 100, tu: 31.5, tv: 23.5, width: 64, height: 48}}]
""")
    put("scene", "range_units_m.yaml", f"""modelview_scene: 1
rig:
  mode: constrained
  platform_from_world:
    translation: [0, 0, 100]
    rotation: {{quaternion_wxyz: {q}}}
sensors:
  - {{name: ladar, kind: range, intrinsics: {{su: 440, sv: 400, tu: 59.5, tv: 11.5, width: 120, height: 24}},
     sensor_from_platform: {{translation: [0.2, 0.15, 0]}}, range_units: {{max_range_m: 300, max_raw: 65535}}}}
  - {{name: flir, kind: thermal, intrinsics: {{su: 580, sv: 630, tu: 127.5, tv: 127.5, width: 256, height: 256}}}}
models:
  - {{name: a, source: "builtin:apc"}}
  - {{name: b, source: "builtin:truck", world_from_model: {{translation: [10, 0, 0]}}}}
""")
    # Malformed: each should be an InputError.
    put("scene", "bad_syntax.yaml", "modelview_scene: 1\nrig: {platform_from_world: {translation: [0, 0\n")
    put("scene", "bad_type.yaml", "modelview_scene: 1\nrig: {platform_from_world: {translation: [0, 0, [1]]}}\nsensors: []\n")
    put("scene", "unknown_key.yaml", open(os.path.join(CORPUS, "scene", "minimal.yaml")).read() + "colour: 3\n")
    put("scene", "duplicate_sensor.yaml", """modelview_scene: 1
rig: {platform_from_world: {}}
sensors:
  - {name: c, kind: color, intrinsics: {su: 1, sv: 1, tu: 0, tv: 0, width: 1, height: 1}}
  - {name: c, kind: thermal, intrinsics: {su: 1, sv: 1, tu: 0, tv: 0, width: 1, height: 1}}
""")
    put("scene", "constrained_rotation.yaml", """modelview_scene: 1
rig: {mode: constrained, platform_from_world: {}}
sensors:
  - {name: c, kind: color, intrinsics: {su: 1, sv: 1, tu: 0, tv: 0, width: 1, height: 1},
     sensor_from_platform: {translation: [0, 0, 1], rotation: {heading_pitch_roll_deg: [10, 0, 0]}}}
""")
    put("scene", "huge_numbers.yaml", """modelview_scene: 1
rig: {platform_from_world: {translation: [1e308, -1e308, .inf]}}
sensors: [{name: c, kind: color, intrinsics: {su: 1e-320, sv: 1e300, tu: nan, tv: 0, width: 2147483648, height: -1}}]
""")
    put("scene", "anchors_aliases.yaml", """modelview_scene: 1
rig: &r {platform_from_world: &p {translation: [0.1, -0.2, 0]}}
sensors:
  - &s {name: a, kind: color, intrinsics: &i {su: 10, sv: 10, tu: 1, tv: 1, width: 3, height: 3}}
  - {name: b, kind: thermal, intrinsics: *i, sensor_from_platform: *p}
truth: {platform_from_world: *p, sensor_from_platform: {a: *p, b: {}}}
""")
    put("scene", "not_a_map.yaml", "- 1\n- 2\n")
    put("scene", "empty.yaml", "")
    put("scene", "version_2.yaml", "modelview_scene: 2\n")


# ---------------------------------------------------------------- palettes
def palettes():
    put("palette", "doc_example.txt", "# near: white, far: dark blue\n255 255 255\n128 160 255\n0 0 80\n")
    put("palette", "unit_range.txt", "0 0 0\n0.5 0.25 1\n1 1 1\n")
    put("palette", "comments_blank.txt", "\n# a palette\n\n  10 20 30   # near\n\t200 100 0\n\n# end\n")
    put("palette", "crlf.txt", "0 0 0\r\n255 0 0\r\n255 255 0\r\n255 255 255\r\n")
    put("palette", "one_color.txt", "1 2 3\n")
    put("palette", "out_of_range.txt", "0 0 0\n256 0 0\n")
    put("palette", "mixed_scales.txt", "0.5 0.5 0.5\n255 255 255\n")
    put("palette", "bad_line.txt", "0 0 0\n1 2\n3 4 5 6\nred green blue\n")
    put("palette", "nan.txt", "nan 0 0\ninf 1 1\n-0 -1 1e999\n")
    put("palette", "empty.txt", "")


# ---------------------------------------------------------------- trace lines
def traces():
    names = ["dx", "dy", "dz", "dheading", "dpitch", "droll", "flir_dx", "flir_dy", "ladar_dx", "ladar_dy",
             "color_su_scale", "color_sv_scale"]
    params = {n: 0.0 for n in names}
    steps = {n: (0.01 if "scale" in n else 0.05) for n in names}
    step = {
        "step": 0, "phase": "start", "evaluations": 1, "params": params, "steps": steps,
        "platform_from_world": {"q_wxyz": [-0.04213309278308512, 0.9650064789340802, -0.011289528185853222, 0.258572706721188],
                                "t_m": [0.0, 0.0, 100.0]},
        "flir_offset_m": [-0.25, 0.0], "ladar_offset_m": [0.2, 0.15],
        "offsets_px": {"flir": [1.5, -0.5], "ladar": None},
        "color_su": 978.0, "color_sv": 947.0,
        "terms": {"range": 0.25, "color": 0.5, "flir": None, "total": 0.75, "range_pixels": 120,
                  "range_unexplained": 3, "color_samples": 400, "flir_samples": 0},
        "matched": {"color": [{"edge": 2, "kind": "silhouette", "model": [328.2, 236.1, 319.1, 235.8],
                               "data": [328.1, 240.1, 318.9, 239.8], "score": 0.0995}],
                    "flir": [{"edge": 5, "kind": "internal", "model": [10, 20, 30, 40], "data": [11, 21, 31, 41], "score": 1}],
                    "range": [{"u": 3, "v": 4, "model_m": 99.5, "data_m": 99.7, "kind": "fit", "cost": 0.04},
                              {"u": 5, "v": 4, "model_m": None, "data_m": 101.0, "kind": "unexplained", "cost": 1},
                              {"u": 6, "v": 4, "model_m": 98.0, "data_m": None, "kind": "omission", "cost": 1},
                              {"u": 7, "v": 4, "model_m": 98.0, "data_m": 90.0, "kind": "occluded", "cost": 0.5}]},
    }
    put("trace", "start.json", json.dumps(step))
    s2 = json.loads(json.dumps(step))
    s2.update(step=7, phase="search", evaluations=121)
    s2["params"].update(dx=0.1, dheading=-0.02, flir_dx=0.01, color_su_scale=1.002)
    s2["matched"] = {"color": [], "flir": [], "range": []}
    s2["offsets_px"] = {"flir": None, "ladar": [0.25, 3.0]}
    put("trace", "search_step.json", json.dumps(s2, separators=(",", ":")))
    s3 = json.loads(json.dumps(s2))
    s3.update(phase="final", color_su=0, color_sv=0, flir_offset_m=None, ladar_offset_m=[None, None])
    s3["terms"].update(range=None, color=None)
    put("trace", "final_absent.json", json.dumps(s3))
    # Malformed: each should be an InputError.
    put("trace", "missing_key.json", json.dumps({k: v for k, v in step.items() if k != "terms"}))
    put("trace", "wrong_type.json", json.dumps(step).replace('"step": 0', '"step": "zero"'))
    put("trace", "bad_json.json", json.dumps(step)[:120])
    put("trace", "zero_quaternion.json", json.dumps(step).replace("[-0.04213309278308512, 0.9650064789340802, -0.011289528185853222, 0.258572706721188]", "[0, 0, 0, 0]"))
    put("trace", "huge_translation.json", json.dumps(step).replace('"t_m": [0.0, 0.0, 100.0]', '"t_m": [1e300, -1e300, 1e308]'))
    put("trace", "step_fraction.json", json.dumps(step).replace('"step": 0', '"step": 1.5'))
    put("trace", "not_object.json", "[1, 2, 3]")


# ---------------------------------------------------------------- BREP soups
def brep_input(positions, triangles, surfaces, n_surfaces, options=(2, 2, 2), raw=False):
    """Bytes that fuzz_brep.cc's FuzzedDataProvider decodes into this soup.

    Every value it reads is an integer in a range below 256 (one byte each, taken from
    the END of the input: value = min + byte % (max - min + 1)), so the bytes are the
    values in reading order, reversed. Positions are quarter units on the grid."""
    out = list(options) + [0 if raw else 1, n_surfaces, len(positions)]
    for p in positions:
        for c in p:
            out += [int(round(c * 4)) + 16, 1]  # the coordinate, then "no nudge"
    for t, s in zip(triangles, surfaces):
        out += [i + 1 for i in t] + [s + 1]
    return bytes(reversed(out))


def breps():
    put("brep", "cube_two_surfaces.bin", brep_input(CUBE_V, CUBE_T, [0] * 6 + [1] * 6, 2))
    tet = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    put("brep", "tetrahedron.bin", brep_input(tet, [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)], [0, 0, 0, 0], 1))
    fin = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)]
    put("brep", "fin_three_triangles.bin", brep_input(fin, [(0, 1, 2), (1, 0, 3), (0, 1, 4)], [0, 1, 2], 3))
    put("brep", "duplicate_triangles.bin", brep_input(tet[:3], [(0, 1, 2), (0, 1, 2), (0, 2, 1)], [0, 0, 0], 1))
    put("brep", "degenerate_only.bin", brep_input([(0, 0, 0), (1, 0, 0), (2, 0, 0)], [(0, 1, 2)], [0], 1))
    put("brep", "bad_indices.bin", brep_input(tet, [(0, 1, 4), (-1, 1, 2)], [0, -1], 1))
    put("brep", "cube_one_surface.bin", brep_input(CUBE_V, CUBE_T, [0] * 12, 1, options=(2, 2, 2)))
    # Quads split along both diagonals on a plane (coplanar merging across a 2x2 grid).
    grid = [(x * 0.5, 0, z * 0.5) for x in range(3) for z in range(3)]
    tris = []
    for x in range(2):
        for z in range(2):
            a, b, c, d = 3 * x + z, 3 * x + z + 1, 3 * (x + 1) + z + 1, 3 * (x + 1) + z
            tris += [(a, b, c), (a, c, d)]
    put("brep", "flat_grid.bin", brep_input(grid, tris, [0] * len(tris), 1))
    put("brep", "empty.bin", b"")


# ---------------------------------------------------------------- viewer scripts
def scripts():
    put("script", "doc_commands.txt", "az 30; run; wait; screenshot out.png; quit")
    put("script", "every_verb.txt", """# every verb of docs/viewer.md
az 30; el 10; dist 120; poi 0 1 2; orbit 5 -5; reset-camera
heading 15; pitch -2; roll 0.5; depth 101; offset flir 0.1 -0.2; intrinsics color 980 950 345 228; reset-rig
palette pseudo; palette my.pal; style outline; style filled; sensor-window 90 110; viewer-window 0 200; gamma 1.8
fusion-depth 100; fusion-depth auto; depth-mode per-pixel; depth-mode constant; hsv value; hsv saturation
init perturb; seed 7; run-paused; step; resume; pause; cancel; run; wait; scrub 3; scrub last; follow on; matched-edges off
open scene.yaml; save out.yaml; save out.yaml overwrite
show range; hide flir; pick color 0.5 0.25; screenshot a.png; screenshot-panel color b.png; frames 3; quit
""")
    put("script", "separators.txt", "az 30; run\n# a comment; quit\nwait ;; screenshot out.png # tail\r\nsave x.yaml overwrite")
    put("script", "numbers.txt", "az -1e2; el +.5; dist 1E-3; gamma 0x10; seed 18446744073709551616; frames -1")
    put("script", "unknown_verb.txt", "fly 3")
    put("script", "too_few.txt", "poi 1 2")
    put("script", "not_number.txt", "az thirty; el nan; dist inf")
    put("script", "too_many.txt", "quit now")


# ---------------------------------------------------------------- BRL-CAD .asc databases
def brlcad():
    """Both g2asc formats: v4 records (numbers as g2asc writes them, %.12e) and the v5
    Tcl script, each with every record kind the reader keeps, plus malformed ones."""
    def e(*v):
        return " ".join("%.12e" % x for x in v)
    ident = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"  # short: the seeds stay under 4 KB
    moved = "1 0 0 100 0 1 0 0 0 0 1 0 0 0 0 0.5"
    arb8 = e(0, 0, 0, 100, 0, 0, 100, 50, 0, 0, 50, 0, 0, 0, 30, 100, 0, 30, 100, 50, 30, 0, 50, 30)
    v4 = ("I 1 v4\nsmall v4 truck\n"
          "S 20 body 8 " + arb8 + "\n"
          "S 18 axle 18 " + e(10, -5, 5, 0, 60, 0, 8, 0, 0, 0, 0, 8, 8, 0, 0, 0, 0, 8, *[0] * 6) + "\n"
          "S 16 tyre 16 " + e(10, -5, 5, 0, 4, 0, 12, 0, 0, 0, 0, 12, *[0] * 12) + "\n"
          "S 19 lamp 19 " + e(100, 25, 20, 3, 0, 0, 0, 3, 0, 0, 0, 3, *[0] * 12) + "\n"
          "S 24 ground 24 " + e(0, 0, 1, 0, *[0] * 20) + "\n"
          "C Y hull 1001 0 3 0 7 100 1 120 130 80 1 1 0\nplastic\nsh=4 di=0.7 sp=0.3\n"
          "M u body " + ident + " 0\nM - lamp " + ident + " 0\nM + body " + moved + " 0\n"
          "M u axle " + ident + " 0\nM - tyre " + ident + " 0\n"
          "C Y wheel 1002 0 1 0 1 100 0 0 0 0 0 0 0\nM u tyre " + ident + " 0\n"
          "C N all 0 0 2 0 0 0 0 0 0 0\nM u hull " + ident + " 0\nM u wheel " + ident + " 0\n"
          "m 0 1000 1999 90 100 60\n"
          "w hose\n" + e(1, 2, 4, 0, 0, 0) + "\n" + e(1, 2, 4, 0, 0, 40) + "\n" + e(1, 2, 4, 30, 0, 40) + "\nEND_PIPE hose\n"
          "n slab 2\nn " + e(0, 0, 1, 5) + "\nn " + e(0, 0, -1, 0) + "\n")
    put("brlcad_asc", "v4_every_record.asc", v4)
    put("brlcad_asc", "v5_every_kind.asc", """title {small v5 jeep}
units {in}
put {body.s} arb8 V1 {0 0 0} V2 {100 0 0} V3 {100 50 0} V4 {0 50 0} V5 {0 0 30} V6 {100 0 30} V7 {100 50 30} V8 {0 50 30}
put {axle.s} tgc V {10 -5 5}  H {0 60 0}  A {8 0 0}  B {0 0 8}  C {8 0 0}  D {0 0 8}
put {can.s} rec V {0 0 0} H {0 0 9} A {2 0 0} B {0 2 0} C {2 0 0} D {0 2 0}
put {lamp.s} ell V {100 25 20} A {3 0 0} B {0 3 0} C {0 0 3}
put {ball.s} sph V {50 25 40} A {4 0 0} B {0 4 0} C {0 0 4}
put {tyre.s} tor V {10 -5 5}  H {0 1 0}  r_a 12 r_h 4
put {hose.s} pipe V0 { 0 0 0 } O0 2 I0 1 R0 4 V1 { 0 0 40 } O1 2 I1 1 R1 4 V2 { 30 0 40 } O2 2 I2 1 R2 4
put {slab.s} arbn N 2 P0 {0 0 1 5} P1 {0 0 -1 0}
put {ground.s} half N {0 0 1} d 0
put {hull.r} comb region yes tree {u {- {l body.s} {l lamp.s}} {n {l body.s {1 0 0 100  0 1 0 0  0 0 1 0  0 0 0 0.5}} {l ball.s}}}
attr set {hull.r} {region} {R} {rgb} {120/130/80} {oshader} {plastic {re .02 sp 0.9 di .1}} {region_id} {1001} {material_id} {7} {los} {100}
put {wheel.r} comb region yes tree {- {l tyre.s} {l axle.s}}
attr set {wheel.r} {region} {R} {region_id} {1002}
put {all} comb region no tree {u {u {l hull.r} {l wheel.r}} {+ {l hose.s} {l slab.s}}}; attr set {all} {color} {1/2/3}
color 1000 1999 90 100 60
attr set {_GLOBAL} {regionid_colortable} {{2000 2999 10 20 30}} {description} {a seed}
put {empty.c} comb region no tree {}
""")
    # Malformed: each exercises one of the reader's refusals.
    put("brlcad_asc", "v4_cycle.asc", "C N a 0 0 0 0 0 0 0 0 0 0\nM u b " + ident + " 0\n"
                                      "C N b 0 0 0 0 0 0 0 0 0 0\nM - a " + ident + " 0\n")
    put("brlcad_asc", "v4_bad_records.asc", "I 4 v4\nbad\nS 20 short 8 1 2 3\nS 26 rpc 0 " + e(*[0] * 24) + "\n"
                                            "C Y r 1 0 0 0 0 0 1 300 0 0\nM u nowhere " + ident + "\nt bot 1 1 0 3 1\n")
    # Form feed and vertical tab separate words in Tcl (a fuzzer found a hang on them).
    put("brlcad_asc", "v5_form_feed.asc", "title\f{x}\vput {a} ell\fV {0 0 0} A {1 0 0} B {0 1 0} C {0 0 1}\n")
    put("brlcad_asc", "v5_unbalanced.asc", "title {x}\nput {a} tor V {0 0 0 H {0 0 1} r_a 2 r_h 1\n")
    put("brlcad_asc", "v5_bad_values.asc", "put {a} tor V {0 0 0} H {0 0 0} r_a inf r_h 1\n"
                                           "put {b} comb region yes tree {u {l a} {l missing {1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 0}}}\n"
                                           "put {b} foo V {1}\nattr set {zz} {rgb} {red}\n")
    put("brlcad_asc", "v5_deep_tree.asc", "put {e} ell V {0 0 0} A {1 0 0} B {0 1 0} C {0 0 1}\n"
                                          "put {g} comb region no tree {" + "u {l e} {" * 300 + "l e" + "}" * 301 + "\n")


# ---------------------------------------------------------------- cached CSG regions
def csg_cache():
    """Entries as cad/csg_cache.cc writes them (native little-endian), under the key
    "fuzz": one with a tetrahedron region and an abandoned one, and an empty one."""
    import struct
    def s(text):
        b = text.encode()
        return struct.pack("<Q", len(b)) + b
    def region(name, path, failure, counts, positions, triangles):
        out = s(name) + s(path) + s(failure) + struct.pack("<5q", *counts)
        out += struct.pack("<QQ", len(positions), len(triangles))
        for p in positions:
            out += struct.pack("<3d", *p)
        for t in triangles:
            out += struct.pack("<3i", *t)
        return out
    def entry(regions, report, abandoned):
        out = b"MVCSG3\n" + s("fuzz") + struct.pack("<Q", len(regions)) + b"".join(regions)
        out += struct.pack("<10q", *report) + struct.pack("<Q", len(abandoned)) + b"".join(s(a) for a in abandoned)
        return out
    tetra = region("hull.r", "all/hull.r", "", (12, 2, 1, 0, 1),
                   [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])
    stuck = region("stuck.r", "all/stuck.r", "its booleans did not finish within 10 s", (8, 0, 0, 3, 0), [], [])
    put("csg_cache", "two_regions.mvcsg",
        entry([tetra, stuck], (2, 1, 3, 20, 2, 1, 3, 4, 1, 0), ["stuck.r: its booleans did not finish within 10 s"]))
    put("csg_cache", "empty.mvcsg", entry([], (0,) * 10, []))


def point_clouds():
    """The first byte picks the reader (0 PCD, 1 KITTI .bin, 2 nuScenes .pcd.bin), as
    fuzz_point_cloud.cc reads it: PCD in its three encodings, small sweeps."""
    import struct
    def pcd(fields, sizes, types, n, data):
        count = " ".join("1" for _ in fields.split())
        return ("# .PCD v0.7\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT 1\n"
                "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n" % (fields, sizes, types, count, n, n, data)).encode()
    put("point_cloud", "ascii.pcd", b"\x00" + pcd("x y z intensity", "4 4 4 4", "F F F F", 3, "ascii")
        + b"1 2 3 10\nnan nan nan 0\n-4 5.5 6 200\n")
    recs = [(1.0, 2.0, 3.0, 0, 0.5), (-4.0, 5.5, 6.0, 31, 1.25)]
    binary = b"".join(struct.pack("<fffHd", *r) for r in recs)
    put("point_cloud", "binary.pcd", b"\x00" + pcd("x y z ring timestamp", "4 4 4 2 8", "F F F U F", 2, "binary") + binary)
    # binary_compressed with an LZF stream of literal runs only (a valid LZF encoding:
    # control byte L < 32 copies L + 1 bytes), field after field.
    soa = (struct.pack("<ff", 1.0, -4.0) + struct.pack("<ff", 2.0, 5.5) + struct.pack("<ff", 3.0, 6.0)
           + struct.pack("<HH", 0, 31) + struct.pack("<dd", 0.5, 1.25))
    lzf = b"".join(bytes([len(soa[i:i + 32]) - 1]) + soa[i:i + 32] for i in range(0, len(soa), 32))
    put("point_cloud", "compressed.pcd", b"\x00" + pcd("x y z ring timestamp", "4 4 4 2 8", "F F F U F", 2,
        "binary_compressed") + struct.pack("<II", len(lzf), len(soa)) + lzf)
    put("point_cloud", "kitti.bin", b"\x01" + struct.pack("<8f", 10, 1, -1, 0.3, 20, -2, 0.5, 0.9))
    put("point_cloud", "nuscenes.pcd.bin", b"\x02" + struct.pack("<10f", 10, 1, -1, 30, 5, 20, -2, 0.5, 90, 31))
    put("point_cloud", "ascii.ply", b"\x03" + b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        b"property float z\nproperty uchar intensity\nend_header\n10 1 -1 40\n20 -2 0.5 200\n")
    put("point_cloud", "binary.ply", b"\x03" + b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
        b"property float y\nproperty float z\nproperty float intensity\nend_header\n"
        + struct.pack("<8f", 10, 1, -1, 0.3, 20, -2, 0.5, 0.9))


def kitti():
    """The first byte picks the reader (even: calibration, odd: labels)."""
    calib = ("P0: 7.2e+02 0 6.1e+02 0 0 7.2e+02 1.7e+02 0 0 0 1 0\n"
             "P1: 7.2e+02 0 6.1e+02 -3.9e+02 0 7.2e+02 1.7e+02 0 0 0 1 0\n"
             "P2: 7.2e+02 0 6.1e+02 4.5e+01 0 7.2e+02 1.7e+02 2.2e-01 0 0 1 2.7e-03\n"
             "P3: 7.2e+02 0 6.1e+02 -3.4e+02 0 7.2e+02 1.7e+02 2.2e+00 0 0 1 2.7e-03\n"
             "R0_rect: 1 0 0 0 1 0 0 0 1\n"
             "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 -0.27 1 0 0 -0.08\n"
             "Tr_imu_to_velo: 1 0 0 -0.81 0 1 0 0.32 0 0 1 -0.8\n")
    put("kitti", "calib.txt", b"\x00" + calib.encode())
    labels = ("Truck 0.00 0 -1.57 599.41 156.40 629.75 189.25 2.85 2.63 12.34 0.47 1.49 69.44 -1.56\n"
              "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57 0.93\n"
              "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n")
    put("kitti", "label.txt", b"\x01" + labels.encode())


def nuscenes():
    """An info file as fuzz_nuscenes.cc expects it: naming the harness's sweep.pcd.bin
    and cam.png, one camera, two boxes (a car and a pedestrian), and NaN as Python writes it."""
    ident = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"
    info = ('{"metainfo": {"categories": {"car": 0, "pedestrian": 7}},\n'
            ' "lidar_points": {"num_pts_feats": 5, "lidar_path": "sweep.pcd.bin",\n'
            '   "lidar2ego": [[0, 1, 0, 0.94], [-1, 0, 0, 0], [0, 0, 1, 1.84], [0, 0, 0, 1]]},\n'
            ' "images": {"CAM_FRONT": {"img_path": "cam.png", "cam2img": [[10, 0, 7.5], [0, 10, 3.5], [0, 0, 1]],\n'
            '   "cam2ego": [[0, 0, 1, 1.7], [-1, 0, 0, 0], [0, -1, 0, 1.5], [0, 0, 0, 1]], "lidar2cam": ' + ident + '}},\n'
            ' "instances": [{"bbox_3d": [5, 1, 0.5, 4.2, 1.8, 1.5, 0.3], "bbox_label_3d": 0, "num_lidar_pts": 1.0,\n'
            '   "velocity": [NaN, NaN]},\n'
            '  {"bbox_3d": [8, -2, 0.8, 0.6, 0.6, 1.7, 1.2], "bbox_label_3d": 7, "num_lidar_pts": 0.0}]}\n')
    put("nuscenes", "sample_info.json", info)


def opencalib():
    """The first byte picks the file the input stands for (0: intrinsics, 1: extrinsic),
    as fuzz_opencalib.cc reads it: OpenCalib's layout, as PJLab's files have it."""
    intr = ('{"center_camera-intrinsic": {"sensor_name": "center_camera", "param": {"img_dist_w": 16, "img_dist_h": 8,\n'
            ' "cam_K": {"rows": 3, "cols": 3, "type": 6, "continuous": true, "data": [[20, 0, 7.5], [0, 20, 3.5], [0, 0, 1]]},\n'
            ' "cam_dist": {"rows": 1, "cols": 5, "type": 6, "continuous": true, "data": [[-0.1, 0.01, 0.001, -0.002, 0.0]]}}}}\n')
    extr = ('{"top_center_lidar-to-center_camera-extrinsic": {"param": {"time_lag": 0, "sensor_calib": {"rows": 4, "cols": 4,\n'
            ' "type": 6, "continuous": true, "data": [[0.0126, -0.9999, -0.0071, -0.032], [0.0119, 0.0073, -0.9999, -0.352],\n'
            ' [0.9998, 0.0125, 0.0120, -0.574], [0, 0, 0, 1]]}}}}\n')
    put("opencalib", "intrinsics.json", b"\x00" + intr.encode())
    put("opencalib", "extrinsic.json", b"\x01" + extr.encode())


def ms2():
    """A calibration dump as NumPy prints calib.npy (fuzz_ms2.cc's images are 16 x 8 and 8 x 4)."""
    def mat(name, rows):
        return name + ":\n [" + "\n ".join("[" + " ".join(rows_i) + "]" for rows_i in rows) + "]\n"
    dump = (mat("K_rgbL", [["20.5", "0.", "7.5"], ["0.", "20.5", "3.5"], ["0.", "0.", "1."]])
            + mat("K_thrL", [["10.", "0.", "3.5"], ["0.", "10.", "1.5"], ["0.", "0.", "1."]])
            + mat("R_nir2rgb", [["0.999963", "-0.00479652", "0.00714131"], ["0.00473284", "0.99994913", "0.00890767"],
                                ["-0.00718367", "-0.00887354", "0.99993483"]])
            + mat("T_nir2rgb", [["53.8984183"], ["1.5663741"], ["22.51569933"]])
            + mat("R_nir2thr", [["0.99997306", "0.00532102", "0.0050567"], ["-0.00441541", "0.98632901", "-0.16472884"],
                                ["-0.0058641", "0.16470207", "0.98632593"]])
            + mat("T_nir2thr", [["65.32481066"], ["326.85614226"], ["590.69386997"]])
            + mat("T_thrL", [["0"], ["0"], ["0"]]))
    put("ms2", "calib.txt", dump)


if __name__ == "__main__":
    obj(); ply(); stl(); off(); gltf(); images(); scenes(); palettes(); traces(); breps(); scripts(); brlcad()
    csg_cache(); point_clouds(); kitti(); nuscenes(); opencalib(); ms2()
