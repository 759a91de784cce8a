#!/usr/bin/env python3
"""Writes small VTK PolyData (.vtp) meshes for sinew's VTP reader and 3-D view tests, named as
arm26's Geometry files so `sinew view --meshes` finds them:
  arm_r_humerus.vtp  ascii            a 12-sided tube along -y (0.29 m), polygons (quads + caps)
  arm_r_ulna.vtp     binary (base64)  a thinner tube, triangle strips, UInt32 header
  ground_ribs.vtp    appended base64  an octahedron-ish rib cage, UInt64 header, Int64 cells
  arm_r_radius.vtp   appended raw     a thin tube, Float64 points
plus expected.json (vertex and triangle counts, first/last vertex) that the Rust test checks.
Run: python3 scripts/make_view_test_meshes.py  (writes crates/sinew-model/tests/data/vtp/)."""
import base64, json, math, os, struct

OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "sinew-model", "tests", "data", "vtp")


def tube(n, radius, y0, y1, x=0.0, z=0.0):
    pts = []
    for y in (y0, y1):
        for k in range(n):
            a = 2 * math.pi * k / n
            pts.append((x + radius * math.cos(a), y, z + radius * math.sin(a)))
    return pts


def tube_polys(n):
    polys = [[k, (k + 1) % n, n + (k + 1) % n, n + k] for k in range(n)]
    polys.append(list(range(n)))                 # caps as n-gons (fanned by the reader)
    polys.append(list(range(2 * n - 1, n - 1, -1)))
    return polys


def tube_strip(n):
    s = []
    for k in range(n + 1):
        s += [k % n, n + k % n]
    return [s]


def tris_of(polys, strips):
    t = 0
    for p in polys:
        t += max(0, len(p) - 2)
    for s in strips:
        t += max(0, len(s) - 2)
    return t


def xml(npts, npolys, nstrips, points_xml, cells_xml, header="UInt32", appended=None):
    a = '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="%s">\n' % header
    a += '  <PolyData>\n    <Piece NumberOfPoints="%d" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="%d" NumberOfPolys="%d">\n' % (npts, nstrips, npolys)
    a += '      <PointData Normals="Normals"></PointData>\n'
    a += "      <Points>\n" + points_xml + "      </Points>\n" + cells_xml
    a += "    </Piece>\n  </PolyData>\n"
    if appended is not None:
        a = a.encode() + appended + b"\n</VTKFile>\n"
        return a
    return (a + "</VTKFile>\n").encode()


def block(fmt, values, header):
    data = struct.pack("<%d%s" % (len(values), fmt), *values)
    return struct.pack("<Q" if header == "UInt64" else "<I", len(data)) + data


def write(name, content, expected, pts, ntri):
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(content)
    expected[name] = {"vertices": len(pts), "triangles": ntri, "first": list(pts[0]), "last": list(pts[-1])}


def main():
    os.makedirs(OUT, exist_ok=True)
    expected = {}
    # ascii humerus with polygons
    n = 12
    pts = tube(n, 0.02, 0.0, -0.29)
    polys = tube_polys(n)
    conn = [i for p in polys for i in p]
    offs, o = [], 0
    for p in polys:
        o += len(p)
        offs.append(o)
    pxml = '        <DataArray type="Float32" NumberOfComponents="3" format="ascii">\n' + "\n".join("%.7g %.7g %.7g" % p for p in pts) + "\n        </DataArray>\n"
    cxml = '      <Polys>\n        <DataArray type="Int32" Name="connectivity" format="ascii">' + " ".join(map(str, conn)) + "</DataArray>\n"
    cxml += '        <DataArray type="Int32" Name="offsets" format="ascii">' + " ".join(map(str, offs)) + "</DataArray>\n      </Polys>\n"
    write("arm_r_humerus.vtp", xml(len(pts), len(polys), 0, pxml, cxml), expected, pts, tris_of(polys, []))

    # binary (inline base64) ulna with a strip; ulna frame: along -y from the elbow
    pts = tube(10, 0.012, -0.01, -0.24, x=0.01)
    strips = tube_strip(10)
    conn = strips[0]
    b64 = lambda b: base64.b64encode(b).decode()
    pxml = '        <DataArray type="Float32" NumberOfComponents="3" format="binary">' + b64(block("f", [c for p in pts for c in p], "UInt32")) + "</DataArray>\n"
    cxml = '      <Strips>\n        <DataArray type="Int32" Name="connectivity" format="binary">' + b64(block("i", conn, "UInt32")) + "</DataArray>\n"
    cxml += '        <DataArray type="Int32" Name="offsets" format="binary">' + b64(block("i", [len(conn)], "UInt32")) + "</DataArray>\n      </Strips>\n"
    write("arm_r_ulna.vtp", xml(len(pts), 0, 1, pxml, cxml), expected, pts, tris_of([], strips))

    # appended base64 rib cage (UInt64 header, Int64 cells)
    pts = [(-0.03, -0.10, 0.10), (0.08, -0.10, 0.10), (0.02, 0.0, 0.10), (0.02, -0.20, 0.10), (0.02, -0.10, 0.20), (0.02, -0.10, 0.0)]
    polys = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    conn = [i for p in polys for i in p]
    offs = [3 * (k + 1) for k in range(len(polys))]
    blocks = [block("f", [c for p in pts for c in p], "UInt64"), block("q", conn, "UInt64"), block("q", offs, "UInt64")]
    enc = [base64.b64encode(b).decode() for b in blocks]
    off = [0, len(enc[0]), len(enc[0]) + len(enc[1])]
    pxml = '        <DataArray type="Float32" NumberOfComponents="3" format="appended" offset="%d"/>\n' % off[0]
    cxml = '      <Polys>\n        <DataArray type="Int64" Name="connectivity" format="appended" offset="%d"/>\n' % off[1]
    cxml += '        <DataArray type="Int64" Name="offsets" format="appended" offset="%d"/>\n      </Polys>\n' % off[2]
    app = b'  <AppendedData encoding="base64">\n   _' + "".join(enc).encode() + b"\n  </AppendedData>"
    write("ground_ribs.vtp", xml(len(pts), len(polys), 0, pxml, cxml, header="UInt64", appended=app), expected, pts, tris_of(polys, []))

    # appended raw radius (Float64 points)
    pts = tube(8, 0.01, -0.01, -0.23, x=-0.01)
    polys = tube_polys(8)
    conn = [i for p in polys for i in p]
    offs, o = [], 0
    for p in polys:
        o += len(p)
        offs.append(o)
    blocks = [block("d", [c for p in pts for c in p], "UInt32"), block("i", conn, "UInt32"), block("i", offs, "UInt32")]
    off = [0, len(blocks[0]), len(blocks[0]) + len(blocks[1])]
    pxml = '        <DataArray type="Float64" NumberOfComponents="3" format="appended" offset="%d"/>\n' % off[0]
    cxml = '      <Polys>\n        <DataArray type="Int32" Name="connectivity" format="appended" offset="%d"/>\n' % off[1]
    cxml += '        <DataArray type="Int32" Name="offsets" format="appended" offset="%d"/>\n      </Polys>\n' % off[2]
    app = b'  <AppendedData encoding="raw">\n   _' + b"".join(blocks) + b"\n  </AppendedData>"
    write("arm_r_radius.vtp", xml(len(pts), len(polys), 0, pxml, cxml, appended=app), expected, pts, tris_of(polys, []))

    with open(os.path.join(OUT, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
