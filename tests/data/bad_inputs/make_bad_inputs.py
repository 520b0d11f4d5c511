#!/usr/bin/env python3
"""Writes the hostile mesh files of tests/data/bad_inputs/ (run from anywhere; idempotent).

Not written here: off_fuzz_assimp_segv.off, ply_end_header_glued.ply, ply_bad_header_line.ply,
ply_end_header_glued_to_property.ply,
inputs tests/fuzz/mesh_upload_fuzzer found (they crashed or leaked inside assimp), kept as found.

cases.json says what the server must answer to each; tests/server/bad_input_corpus_test.cc
sends them to a real graspd. The files are small on purpose: sizes the limits must catch are
reached by the test repeating a file ("repeat" in cases.json) or by the server's flags.
"""
import gzip
import io
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

# A closed, consistently oriented octahedron (8 faces): the base of most broken variants.
OCTA_V = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
OCTA_F = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]


def write(name, data):
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def obj(vertices, faces, extra=""):
    lines = [f"v {x} {y} {z}" for x, y, z in vertices]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in faces]
    return "\n".join(lines) + "\n" + extra


def ply_header(fmt, nv, nf, length_type="uchar"):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {nf}\nproperty list {length_type} int vertex_indices\n"
            "end_header\n").encode()


def ply_binary(vertices, faces, nv=None, nf=None, corners=3, length_type="uchar"):
    body = b"".join(struct.pack("<3f", *v) for v in vertices)
    length_format = {"uchar": "<B", "uint": "<I"}[length_type]
    for face in faces:
        body += struct.pack(length_format, corners) + struct.pack(f"<{len(face)}i", *face)
    return ply_header("binary_little_endian", len(vertices) if nv is None else nv,
                      len(faces) if nf is None else nf, length_type) + body


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    w = [c[i] - a[i] for i in range(3)]
    n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
    length = math.sqrt(sum(x * x for x in n)) or 1.0
    return [x / length for x in n]


def stl_binary(triangles, count=None):
    out = b"binary stl written by make_bad_inputs.py".ljust(80, b" ")
    out += struct.pack("<I", len(triangles) if count is None else count)
    for a, b, c in triangles:
        out += struct.pack("<12fH", *normal(a, b, c), *a, *b, *c, 0)
    return out


def stl_ascii(triangles, name="octa"):
    out = [f"solid {name}"]
    for a, b, c in triangles:
        out.append("  facet normal {} {} {}".format(*normal(a, b, c)))
        out.append("    outer loop")
        for p in (a, b, c):
            out.append("      vertex {} {} {}".format(*p))
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def gltf_json(buffer_uri, byte_length, count=6, index_count=24, extra_accessor=None):
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3",
         "min": [-1, -1, -1], "max": [1, 1, 1]},
        {"bufferView": 1, "componentType": 5125, "count": index_count, "type": "SCALAR"},
    ]
    if extra_accessor:
        accessors[1].update(extra_accessor)
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "buffers": [{"byteLength": byte_length} | ({"uri": buffer_uri} if buffer_uri else {})],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 72},
                        {"buffer": 0, "byteOffset": 72, "byteLength": 96}],
        "accessors": accessors,
    }
    return json.dumps(doc, separators=(",", ":"))


def octa_buffer(indices=None):
    data = b"".join(struct.pack("<3f", *v) for v in OCTA_V)
    data += b"".join(struct.pack("<3I", *f) for f in (indices or OCTA_F))
    return data


def glb(json_text, binary, declared_length=None):
    j = json_text.encode()
    j += b" " * (-len(j) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(binary), 0x004E4942) + binary
    total = 12 + len(body)
    return struct.pack("<III", 0x46546C67, 2, total if declared_length is None else declared_length) + body


def main():
    octa_tris = [tuple(OCTA_V[i] for i in f) for f in OCTA_F]
    good_obj = obj(OCTA_V, OCTA_F)
    # --- OBJ -------------------------------------------------------------------------------
    write("obj_empty.obj", "")
    write("obj_comments_only.obj", "# nothing but a comment\n\n")
    write("obj_only_vertices.obj", obj(OCTA_V, []))
    write("obj_truncated.obj", good_obj[: good_obj.index("f ") + 4])  # "f 1 3" then EOF
    write("obj_garbage.obj", bytes((i * 197 + 13) % 256 for i in range(3000)))
    write("obj_index_out_of_range.obj", obj(OCTA_V, OCTA_F[:-1] + [(0, 3, 99)]))
    write("obj_negative_index_out_of_range.obj", obj(OCTA_V, OCTA_F) + "f -1 -2 -100\n")
    write("obj_nan.obj", obj(OCTA_V[:-1] + [("nan", 0, -1)], OCTA_F))
    write("obj_inf.obj", obj(OCTA_V[:-1] + [(0, 0, "1e400")], OCTA_F))
    write("obj_huge_coordinates.obj", obj([(x * 1e300, y * 1e300, z * 1e300) for x, y, z in OCTA_V], OCTA_F))
    write("obj_tiny_coordinates.obj", obj([(x * 1e-300, y * 1e-300, z * 1e-300) for x, y, z in OCTA_V], OCTA_F))
    write("obj_all_degenerate.obj", obj([(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)], [(0, 1, 2), (1, 2, 3), (0, 0, 0)]))
    write("obj_one_face.obj", obj([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)]))
    # Four triangles on one edge (0-1): two non-manifold "fins" on a closed octahedron.
    write("obj_non_manifold.obj", obj(OCTA_V + [(0.5, 0, 2), (0.5, 0, -2)], OCTA_F + [(0, 6, 2), (6, 0, 3)]))
    # The octahedron with three faces flipped: consistently orientable, so the loader repairs it.
    flipped = [tuple(reversed(f)) if i in (1, 4, 6) else f for i, f in enumerate(OCTA_F)]
    write("obj_inconsistent_orientation.obj", obj(OCTA_V, flipped))
    # A Moebius strip: no consistent orientation exists.
    n = 6
    strip_v = []
    for i in range(n):
        t = 2 * math.pi * i / n
        for s in (-0.3, 0.3):
            w = s * math.cos(t / 2)
            strip_v.append((round((1 + w) * math.cos(t), 6), round((1 + w) * math.sin(t), 6), round(s * math.sin(t / 2), 6)))
    strip_f = []
    for i in range(n):
        a, b = 2 * i, 2 * i + 1
        if i + 1 < n:
            c, d = 2 * i + 2, 2 * i + 3
        else:
            c, d = 1, 0  # the half twist
        strip_f += [(a, b, d), (a, d, c)]
    write("obj_moebius.obj", obj(strip_v, strip_f))
    # Closed, plus a vertex no face uses: CGAL's orientation read out of bounds (ASan) on it.
    write("obj_closed_with_unused_vertex.obj", "v 5 5 5\n" + obj(OCTA_V, [tuple(i + 1 for i in f) for f in OCTA_F]))
    write("obj_mtllib.obj", "mtllib /etc/passwd\nusemtl x\n" + good_obj)
    write("obj_vertex_line.obj", "v 0.5 0.25 0.125\n")  # repeated past the byte limit
    # gzip: a compressed OBJ loads as the plain one; a zip bomb (about 300 KB that inflate to
    # 300 MB, past the loader's 256 MiB limit on decompressed bytes) is refused while inflating.
    write("gzip_octahedron.obj.gz", gzip.compress(good_obj.encode(), mtime=0))
    bomb = io.BytesIO()
    with gzip.GzipFile(fileobj=bomb, mode="wb", mtime=0, compresslevel=9) as z:
        chunk = b"v 0 0 0\n" * (1 << 17)  # 1 MiB
        for _ in range(300):
            z.write(chunk)
    write("gzip_bomb.obj.gz", bomb.getvalue())
    # 1,200 faces, over the test server's --max_faces 1000.
    grid_v, grid_f = [], []
    k = 25
    for i in range(k + 1):
        for j in range(k + 1):
            grid_v.append((i, j, (i * j) % 3))
    for i in range(k):
        for j in range(k):
            a = i * (k + 1) + j
            grid_f += [(a, a + 1, a + k + 1), (a + 1, a + k + 2, a + k + 1)]
    write("obj_over_face_limit.obj", obj(grid_v, grid_f[:1200]))
    # --- PLY -------------------------------------------------------------------------------
    write("ply_garbage_header.ply", b"ply\nformat binary_little_endian 1.0\nelement \xff\xfe vertex\n" + bytes(200))
    write("ply_no_end_header.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n")
    ascii_body = "".join(f"{x} {y} {z}\n" for x, y, z in OCTA_V) + "".join(f"3 {a} {b} {c}\n" for a, b, c in OCTA_F)
    ascii_ply = ply_header("ascii", 6, 8).decode() + ascii_body
    write("ply_ascii_truncated.ply", ascii_ply[: len(ascii_ply) - 30])
    # A vertex value assimp cannot read: it threw and leaked its mesh (found by the fuzzer).
    write("ply_ascii_not_a_number.ply", ascii_ply.replace("0 1 0\n", "0 q 0\n", 1))
    write("ply_binary_truncated.ply", ply_binary(OCTA_V, OCTA_F)[:-20])
    write("ply_binary_lying_vertex_count.ply", ply_binary(OCTA_V, OCTA_F, nv=1_000_000_000))
    write("ply_binary_lying_face_count.ply", ply_binary(OCTA_V, OCTA_F, nf=2_000_000_000))
    write("ply_binary_index_out_of_range.ply", ply_binary(OCTA_V, OCTA_F[:-1] + [(0, 3, 1_000_000)]))
    write("ply_binary_negative_index.ply", ply_binary(OCTA_V, OCTA_F[:-1] + [(0, 3, -5)]))
    write("ply_binary_nan.ply", ply_binary(OCTA_V[:-1] + [(float("nan"), 0, -1)], OCTA_F))
    write("ply_binary_huge_list.ply", ply_binary(OCTA_V, [(0, 2, 4)], corners=255))
    # Found by the fuzzer: assimp allocated from the length it read (0x7fffffff corners: 32 GB)
    # and from the leading digits of a count ("200000000images0": 3.2 GB).
    write("ply_binary_list_length_lies.ply",
          ply_binary(OCTA_V, [(0, 2, 4)], corners=0x7FFFFFFF, length_type="uint"))
    write("ply_element_count_not_a_number.ply", ply_binary(OCTA_V, OCTA_F, nf="200000000images0"))
    # --- STL -------------------------------------------------------------------------------
    write("stl_binary_lying_count.stl", stl_binary(octa_tris, count=100_000_000))
    write("stl_binary_truncated.stl", stl_binary(octa_tris)[:-25])
    write("stl_binary_header_only.stl", stl_binary([])[:84])
    write("stl_binary_inf.stl", stl_binary(octa_tris[:-1] + [((float("inf"), 0, 0), (0, 1, 0), (0, 0, 1))]))
    write("stl_ascii_truncated.stl", stl_ascii(octa_tris)[:-120])
    write("stl_ascii_garbage.stl", "solid junk\n  facet normal 0 0 1\n    outer loop\n      vertex 1 2 banana\n")
    # Both end with `endsolid` and have as many `endfacet` as `facet`: assimp 5.2 still gives up
    # inside them and leaked the solid's aiMesh and aiNode (found by mesh_upload_fuzzer).
    good_stl = stl_ascii(octa_tris)
    write("stl_ascii_bad_number.stl", good_stl.replace("vertex 0 0 -1", "vertex 0 0 banana", 1))
    write("stl_ascii_facet_without_normal.stl", good_stl.replace("facet normal", "facet", 1))
    lines = good_stl.split("\n")
    del lines[lines.index("      vertex 0 0 1")]  # the first facet keeps 2 vertices
    write("stl_ascii_two_vertex_facet.stl", "\n".join(lines))
    # --- OFF -------------------------------------------------------------------------------
    off = "OFF\n6 8 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in OCTA_V) + "".join(f"3 {a} {b} {c}\n" for a, b, c in OCTA_F)
    write("off_truncated.off", off[: off.index("3 ") + 5])
    write("off_lying_counts.off", off.replace("6 8 0", "6 900000000 0", 1))
    write("off_index_out_of_range.off", off.replace("3 0 3 5", "3 0 3 77", 1))
    write("off_negative_counts.off", off.replace("6 8 0", "-6 -8 0", 1))
    # --- glTF / GLB ------------------------------------------------------------------------
    buf = octa_buffer()
    write("gltf_not_json.gltf", '{"asset": {"version": "2.0"}, "meshes": [ {')
    write("gltf_external_buffer.gltf", gltf_json("/etc/passwd", len(buf)))
    import base64
    data_uri = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    write("gltf_accessor_out_of_bounds.gltf", gltf_json(data_uri, len(buf), count=1_000_000))
    write("gltf_index_out_of_range.gltf", gltf_json(data_uri, len(buf)).replace(data_uri, "data:application/octet-stream;base64," + base64.b64encode(octa_buffer(OCTA_F[:-1] + [(0, 3, 4000)])).decode()))
    # A character outside base64 in the data URI: assimp's decoder threw and leaked its buffer.
    write("gltf_bad_base64.gltf", gltf_json(data_uri[:60] + "~" + data_uri[61:], len(buf)))
    # Found by probing assimp's glTF reader: a sparse accessor whose count exceeds its data
    # overflowed a heap buffer (ASan), and deep nesting overflows its recursive JSON parser's
    # stack (300,000 levels; the loader refuses more than 64, so 1,000 shows the refusal).
    sparse = {"sparse": {"count": 2_000_000_000, "indices": {"bufferView": 1, "componentType": 5125},
                         "values": {"bufferView": 0}}}
    write("gltf_sparse_accessor.gltf", gltf_json(data_uri, len(buf), extra_accessor=sparse))
    deep = gltf_json(data_uri, len(buf))
    write("gltf_nested_1000_deep.gltf", deep[:-1] + ',"extras":' + "[" * 1000 + "]" * 1000 + "}")
    # Nodes sharing children: assimp builds a node once per path to it (2^30 here, > 4 GB).
    dag = json.loads(gltf_json(data_uri, len(buf)))
    dag["nodes"] = [{"children": [i + 1, i + 1]} for i in range(30)] + [{"mesh": 0}]
    write("gltf_node_dag_bomb.gltf", json.dumps(dag, separators=(",", ":")))
    good_glb = glb(gltf_json(None, len(buf)), buf)
    write("glb_sparse_accessor.glb", glb(gltf_json(None, len(buf), extra_accessor=sparse), buf))
    write("glb_truncated.glb", good_glb[: len(good_glb) // 2])
    write("glb_lying_length.glb", glb(gltf_json(None, len(buf)), buf, declared_length=0x7FFFFFFF))
    write("glb_bad_magic.glb", b"glTX" + good_glb[4:])
    # --- no known format -------------------------------------------------------------------
    write("unknown_format.xyz", b"\x00\x01\x02 this is not any mesh format " * 10)
    # A 512-face sphere (the octahedron subdivided 3 times): big enough for a slow k-means start.
    sv, sf = [tuple(map(float, v)) for v in OCTA_V], list(OCTA_F)
    for _ in range(3):
        mid, nf = {}, []
        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = [(sv[a][i] + sv[b][i]) / 2 for i in range(3)]
                n = math.sqrt(sum(x * x for x in p))
                sv.append(tuple(x / n for x in p))
                mid[key] = len(sv) - 1
            return mid[key]
        for a, b, c in sf:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nf += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        sf = nf
    write("good_sphere_512.obj", obj([tuple(round(x, 6) for x in v) for v in sv], sf))
    # The valid mesh every case is followed by (upload + plan must work).
    write("good_octahedron.obj", good_obj)


if __name__ == "__main__":
    main()
