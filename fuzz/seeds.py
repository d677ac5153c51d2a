#!/usr/bin/python3
"""Writes seed inputs for the fuzz targets (fuzz/README.md).

  fuzz/seeds.py gltf OUT_DIR [--scenes-dir DIR]   small .gltf/.glb files covering the loader's features
  fuzz/seeds.py rays OUT_DIR                      a few decoded scenes for fuzz_rays_hits
  fuzz/seeds.py config OUT_DIR                    configs and sweep specs for fuzz_config

The glTF seeds are tiny on purpose: libFuzzer mutates small inputs far faster, and
each one reaches a different part of the loader (indices of each width, strips and
fans, node matrices and TRS, mirrored transforms, cameras, lights, missing normals).
"""
import argparse
import base64
import json
import os
import shutil
import struct
import sys


def data_uri(b):
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


def positions(pts):
    return b"".join(struct.pack("<3f", *p) for p in pts)


def model(prims, nodes=None, extra=None):
    """prims: list of (positions, indices or None, index format, mode, normals?)."""
    buf = b""
    views, accs, gprims = [], [], []
    for pts, idx, fmt, mode, with_normals in prims:
        pos = positions(pts)
        attrs = {}
        views.append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(pos)})
        buf += pos
        lo = [min(p[k] for p in pts) for k in range(3)]
        hi = [max(p[k] for p in pts) for k in range(3)]
        accs.append({"bufferView": len(views) - 1, "componentType": 5126, "count": len(pts), "type": "VEC3",
                     "min": lo, "max": hi})
        attrs["POSITION"] = len(accs) - 1
        if with_normals:
            nb = positions([(0.0, 0.0, 1.0)] * len(pts))
            views.append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(nb)})
            buf += nb
            accs.append({"bufferView": len(views) - 1, "componentType": 5126, "count": len(pts), "type": "VEC3"})
            attrs["NORMAL"] = len(accs) - 1
        prim = {"attributes": attrs, "mode": mode, "material": 0}
        if idx is not None:
            code, ctype = {"B": (1, 5121), "H": (2, 5123), "I": (4, 5125)}[fmt]
            ib = struct.pack("<%d%s" % (len(idx), fmt), *idx)
            while len(buf) % 4:
                buf += b"\0"
            views.append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(ib)})
            buf += ib
            accs.append({"bufferView": len(views) - 1, "componentType": ctype, "count": len(idx), "type": "SCALAR"})
            prim["indices"] = len(accs) - 1
        while len(buf) % 4:
            buf += b"\0"
        gprims.append(prim)
    m = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes or [{"mesh": 0}],
        "meshes": [{"primitives": gprims}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}],
        "accessors": accs,
        "bufferViews": views,
        "buffers": [{"byteLength": len(buf), "uri": data_uri(buf)}],
    }
    if extra:
        m.update(extra)
    return m, buf


def glb(m, buf):
    m = json.loads(json.dumps(m))
    m["buffers"] = [{"byteLength": len(buf)}]
    js = json.dumps(m, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    bin_ = buf + b"\0" * (-len(buf) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def gltf_seeds(out, scenes_dir):
    tri = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
    quad = tri + [(1.0, 1.0, 0.0)]
    seeds = {
        "tri_noindex": model([(tri, None, None, 4, True)]),
        "quad_u8": model([(quad, [0, 1, 2, 2, 1, 3], "B", 4, True)]),
        "quad_u16_strip": model([(quad, [0, 1, 2, 3], "H", 5, False)]),
        "quad_u32_fan": model([(quad, [0, 1, 3, 2], "I", 6, True)]),
        "points_lines": model([(tri, None, None, 0, False), (tri, [0, 1, 1, 2], "H", 1, False),
                               (quad, [0, 1, 2, 3, 0], "H", 4, True)]),
        "nodes_trs_matrix": model([(tri, None, None, 4, True)], nodes=[
            {"children": [1, 2], "translation": [1, 2, 3], "rotation": [0, 0.7071068, 0, 0.7071068], "scale": [2, 2, 2]},
            {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 5, 0, 0, 1]},
            {"mesh": 0, "scale": [-1, 1, 1], "camera": 0},
        ], extra={"cameras": [{"type": "perspective", "name": "cam",
                               "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5}},
                              {"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}]}),
        "lights": model([(tri, None, None, 4, True)], nodes=[{"mesh": 0, "children": [1]},
                                                            {"extensions": {"KHR_lights_punctual": {"light": 0}}}],
                        extra={"extensionsUsed": ["KHR_lights_punctual"],
                               "extensions": {"KHR_lights_punctual": {"lights": [
                                   {"type": "spot", "color": [1, 1, 1], "intensity": 5, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.5}},
                                   {"type": "point", "range": 3}]}}}),
    }
    os.makedirs(out, exist_ok=True)
    for name, (m, buf) in seeds.items():
        with open(os.path.join(out, name + ".gltf"), "w") as f:
            json.dump(m, f, separators=(",", ":"))
        with open(os.path.join(out, name + ".glb"), "wb") as f:
            f.write(glb(m, buf))
    small = os.path.join(scenes_dir, "cornell_box.glb")
    if os.path.exists(small):
        shutil.copy(small, os.path.join(out, "cornell_box.glb"))


def rays_seeds(out):
    """Inputs in fuzz_rays_hits' byte format: a cube-ish scene on the palette, rays aimed at it."""
    os.makedirs(out, exist_ok=True)

    def coord(v):  # palette value v/8
        return bytes([0, v & 0xFF])

    for k, (log2, bits) in enumerate([(0, 24), (2, 10), (4, 24), (3, 32), (4, 8)]):
        b = bytearray([log2, bits - 8, 4 * k])
        pts = [(0, 0, 0), (8, 0, 0), (0, 8, 0), (8, 8, 0), (0, 0, 8), (8, 0, 8), (0, 8, 8), (8, 8, 8)]
        b.append(len(pts) - 3)
        for p in pts:
            for c in p:
                b += coord(c)
        faces = [(0, 1, 2), (1, 3, 2), (4, 6, 5), (5, 6, 7), (0, 4, 1), (1, 4, 5), (2, 3, 6), (3, 7, 6),
                 (0, 2, 4), (2, 6, 4), (1, 5, 3), (3, 5, 7)]
        b.append(len(faces) - 1)
        for f in faces:
            b += bytes(f)
        b.append(3)  # 4 rays
        for mode, target in [(0, 7), (2, 3), (6, 0), (0, 1)]:
            b.append(mode)
            b += coord(-4) + coord(3) + coord(20)
            if (mode >> 1) % 4 == 0:
                b.append(target)
            elif (mode >> 1) % 4 == 1:
                b += bytes([target, 1, 1])
            else:
                b += bytes([1, 0, 255])
        with open(os.path.join(out, "cube%d.bin" % k), "wb") as f:
            f.write(bytes(b))


CONFIG_SEEDS = {
    "include.toml": 'include = ["small.toml", "base.toml"]\n[run]\nmode = "lt"\n',
    "presets.toml": '[workload]\npreset = "paper-1080p"\n[dram]\npreset = "gddr6"\nt_rcd = 30\n',
    "import.toml": '[dram]\nimport = "d.ini"\nbank_groups = 4\n',
    "cross.toml": '[build.grug]\ngrid_cells = 1024\nfixed_bits = 10\n[trace]\nray_begin = 5\nray_end = 9\n',
    "zip.toml": 'base = "small.toml"\ncombine = "zip"\n[[axis]]\nkey = "core.count"\nvalues = [1, 2]\n'
                '[[axis]]\nkey = "lt.quantum_ns"\nrange = {from = 0.1, to = 0.2, step = 0.1}\n'
                '[constraints]\nrequire = ["log2(core.count) < lt.quantum_ns", "core.count >= 1"]\n'
                '[set]\n"run.mode" = "at"\n',
}


def config_seeds(out):
    """configs/*.toml and the sweep specs (their base renamed to the fuzzer's base.toml),
    plus a few small inputs for includes, presets, dram.import, cross-checks and zip sweeps."""
    os.makedirs(out, exist_ok=True)
    here = os.path.dirname(os.path.abspath(__file__))
    configs = os.path.join(here, "..", "configs")
    for folder, prefix in ((configs, "cfg-"), (os.path.join(configs, "sweeps"), "sweep-")):
        for name in sorted(os.listdir(folder)):
            if not name.endswith(".toml"):
                continue
            text = open(os.path.join(folder, name)).read()
            text = text.replace('include = "base.toml"', 'include = "small.toml"')
            text = "\n".join('base = "base.toml"' if l.startswith("base = ") else l for l in text.split("\n"))
            with open(os.path.join(out, prefix + name), "w") as f:
                f.write(text)
    for name, text in CONFIG_SEEDS.items():
        with open(os.path.join(out, name), "w") as f:
            f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=["gltf", "rays", "config"])
    ap.add_argument("out")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--scenes-dir", default=os.path.join(here, "..", "..", "shared", "scenes"))
    a = ap.parse_args()
    if a.kind == "gltf":
        gltf_seeds(a.out, a.scenes_dir)
    elif a.kind == "config":
        config_seeds(a.out)
    else:
        rays_seeds(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
