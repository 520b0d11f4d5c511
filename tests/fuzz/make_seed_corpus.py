#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/ (idempotent; run from anywhere).

mesh_upload_fuzzer: a format byte (index into auto, obj, ply, stl, off, gltf, glb) + a small
valid mesh in every format, and a few hostile files of tests/data/bad_inputs/.
{obj,ply,stl,off}_reader_fuzzer: the small valid meshes of that format, every file of that
format in tests/data/bad_inputs/ (up to 16 KiB), and the mesh_upload_fuzzer regressions hinted
with that format, without the format byte.
request_fuzzer: a selector byte (0 PlanRequest, 1 EvaluateGraspRequest, 2 UploadMeshRequest) +
the request's protobuf wire form, hand-encoded here (no generated Python code needed).
"""
import base64
import importlib.util
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
BAD = os.path.join(HERE, "..", "data", "bad_inputs")
spec = importlib.util.spec_from_file_location("bad", os.path.join(BAD, "make_bad_inputs.py"))
bad = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bad)

FORMAT = {"auto": 0, "obj": 1, "ply": 2, "stl": 3, "off": 4, "gltf": 5, "glb": 6}


def write(fuzzer, name, data):
    folder = os.path.join(HERE, "corpus", fuzzer)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


# --- protobuf wire format -------------------------------------------------------------------
def varint(n):
    n &= (1 << 64) - 1
    out = b""
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out += bytes([b | 0x80])
        else:
            return out + bytes([b])


def f_varint(field, n):
    return varint(field << 3) + varint(n)


def f_double(field, x):
    return varint(field << 3 | 1) + struct.pack("<d", x)


def f_bytes(field, data):
    data = data.encode() if isinstance(data, str) else data
    return varint(field << 3 | 2) + varint(len(data)) + data


def f_packed(field, values):
    return f_bytes(field, b"".join(varint(v) for v in values))


def vec3(x, y, z):
    return f_double(1, x) + f_double(2, y) + f_double(3, z)


def main():
    v, f = bad.OCTA_V, bad.OCTA_F
    tris = [tuple(v[i] for i in face) for face in f]
    buf = bad.octa_buffer()
    data_uri = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    ascii_body = "".join(f"{x} {y} {z}\n" for x, y, z in v) + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    meshes = {
        "octa.obj": ("obj", bad.obj(v, f)),
        "octa_quads.obj": ("auto", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                   "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"),
        "octa_ascii.ply": ("ply", bad.ply_header("ascii", 6, 8).decode() + ascii_body),
        "octa_binary.ply": ("ply", bad.ply_binary(v, f)),
        "octa_ascii.stl": ("stl", bad.stl_ascii(tris)),
        "octa_binary.stl": ("stl", bad.stl_binary(tris)),
        "octa.off": ("off", "OFF\n6 8 0\n" + ascii_body),
        "octa.gltf": ("gltf", bad.gltf_json(data_uri, len(buf))),
        "octa.glb": ("glb", bad.glb(bad.gltf_json(None, len(buf)), buf)),
    }
    for name, (fmt, data) in meshes.items():
        data = data.encode() if isinstance(data, str) else data
        write("mesh_upload_fuzzer", name, bytes([FORMAT[fmt]]) + data)
    for name, fmt in [("obj_non_manifold.obj", "obj"), ("obj_inconsistent_orientation.obj", "obj"),
                      ("obj_moebius.obj", "obj"), ("ply_binary_lying_face_count.ply", "ply"),
                      ("stl_binary_lying_count.stl", "stl"), ("glb_lying_length.glb", "glb"),
                      ("gltf_accessor_out_of_bounds.gltf", "gltf"), ("obj_one_face.obj", "obj")]:
        with open(os.path.join(BAD, name), "rb") as src:
            write("mesh_upload_fuzzer", "bad_" + name, bytes([FORMAT[fmt]]) + src.read())

    # The reader fuzzers: the files of their format among the meshes above, the hostile corpus
    # and the mesh_upload regressions hinted with that format (all without the format byte).
    extension = {"obj": ".obj", "ply": ".ply", "stl": ".stl", "off": ".off"}
    for fmt, ext in extension.items():
        fuzzer = fmt + "_reader_fuzzer"
        for name, (hint, data) in meshes.items():
            if name.endswith(ext):
                write(fuzzer, name, data.encode() if isinstance(data, str) else data)
        for name in sorted(os.listdir(BAD)):
            path = os.path.join(BAD, name)
            if name.endswith(ext) and os.path.getsize(path) <= 16384:
                with open(path, "rb") as src:
                    write(fuzzer, "bad_" + name, src.read())
        upload = os.path.join(HERE, "corpus", "mesh_upload_fuzzer")
        for name in sorted(os.listdir(upload)):
            with open(os.path.join(upload, name), "rb") as src:
                data = src.read()
            if name.startswith("regression_") and data and data[0] % 7 == FORMAT[fmt]:
                write(fuzzer, name, data[1:])

    mesh_id = "ab" * 32
    params = (f_varint(1, 3) + f_double(2, 0.5) + f_varint(3, 8) + f_bytes(4, vec3(0.1, 0, 0)) +
              f_double(5, 1.0) + f_double(6, 4.0) + f_double(7, 0.5) + f_varint(8, 2) +
              f_varint(9, 20) + f_varint(10, 1) + f_varint(11, 1))
    plans = {
        "plan_default": f_bytes(1, mesh_id),
        "plan_params": f_bytes(1, mesh_id) + f_bytes(3, params) + f_varint(6, 2) + f_varint(7, 42),
        "plan_kmeans": f_bytes(1, mesh_id) + f_varint(4, 2) + f_bytes(3, f_varint(1, 4)),
        "plan_given": f_bytes(1, mesh_id) + f_varint(4, 3) + f_packed(5, [0, 50, 100]),
        "plan_given_out_of_range": f_bytes(1, mesh_id) + f_packed(5, [0, 5, 1 << 30]),
        "plan_inline": f_bytes(2, f_bytes(1, bad.obj(v, f)) + f_varint(2, 1) + f_bytes(3, "m.obj")) +
                       f_bytes(3, f_varint(10, 2) + f_varint(11, 0)),
        "plan_bad_params": f_bytes(1, mesh_id) + f_bytes(3, f_varint(1, 0) + f_double(2, -1.0)) +
                           f_varint(6, 10 ** 9),
    }
    for name, wire in plans.items():
        write("request_fuzzer", name, b"\x00" + wire)
    evals = {
        "evaluate_faces": f_bytes(1, f_bytes(1, mesh_id) + f_packed(2, [1, 2, 3])),
        "evaluate_points": f_bytes(2, f_bytes(1, vec3(1, 0, 0)) + f_bytes(1, vec3(-1, 0, 0)) +
                                   f_bytes(1, vec3(0, 1, 0)) + f_bytes(2, vec3(-1, 0, 0)) +
                                   f_bytes(2, vec3(1, 0, 0)) + f_bytes(2, vec3(0, -1, 0))) +
                           f_bytes(3, f_double(1, 0.5) + f_varint(2, 6) + f_double(6, 0.4)),
    }
    for name, wire in evals.items():
        write("request_fuzzer", name, b"\x01" + wire)
    uploads = {
        "upload_metadata": f_bytes(1, f_varint(1, 2) + f_varint(2, 1234) + f_bytes(3, "mesh.ply")),
        "upload_chunk": f_bytes(2, "v 0 0 0\n"),
    }
    for name, wire in uploads.items():
        write("request_fuzzer", name, b"\x02" + wire)


if __name__ == "__main__":
    main()
