#!/usr/bin/env python3
# Peer adapter (issue 7): gmsh's quad recombination on one triangle mesh (gmsh 4.8 command line).
# Usage: gmsh_quads.py INPUT.obj OUTPUT.obj FACES [--gmsh PATH] [--no-subdivide]
# (--no-subdivide: Blossom recombination only; a few triangles may remain where a patch has an odd count)
# The input is written as STL; a .geo script reparametrizes it (ClassifySurfaces with
# forReparametrization, then CreateGeometry, as in gmsh tutorial t13), remeshes every patch with
# the Frontal-Delaunay algorithm (Mesh.Algorithm 6; 8, "Frontal-Delaunay for quads", crashes on
# these discrete surfaces in gmsh 4.8), recombines with Blossom (Mesh.RecombineAll) and splits
# every face once (Mesh.SubdivisionAlgorithm 1: quads into 4, left-over triangles into 3 quads), so
# the result is a pure quad mesh; hence the size h = 2 sqrt(area / FACES). One correction pass
# rescales h by sqrt(quads / FACES) when the count is off by more than 10%. Output: OBJ.
import math
import os
import subprocess
import sys
import tempfile


def read_obj(path):
    vs, fs = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                vs.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                idx = [int(x.split("/")[0]) for x in t[1:]]
                idx = [i - 1 if i > 0 else len(vs) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    fs.append((idx[0], idx[k], idx[k + 1]))
    return vs, fs


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def write_stl(path, vs, fs):
    with open(path, "w") as f:
        f.write("solid input\n")
        for a, b, c in fs:
            n = cross(sub(vs[b], vs[a]), sub(vs[c], vs[a]))
            f.write("facet normal %.9g %.9g %.9g\nouter loop\n" % n)
            for i in (a, b, c):
                f.write("vertex %.17g %.17g %.17g\n" % vs[i])
            f.write("endloop\nendfacet\n")
        f.write("endsolid input\n")


def read_medit(path):
    """Vertices, Triangles and Quadrilaterals of a Medit .mesh file."""
    with open(path) as f:
        tok = f.read().split()
    i, vs, faces = 0, [], []
    while i < len(tok):
        key = tok[i]
        if key in ("Vertices", "Triangles", "Quadrilaterals", "Edges", "Tetrahedra", "Corners",
                   "RequiredVertices", "Ridges", "Hexahedra"):
            n = int(tok[i + 1])
            i += 2
            per = {"Vertices": 4, "Triangles": 4, "Quadrilaterals": 5, "Edges": 3, "Tetrahedra": 5,
                   "Corners": 1, "RequiredVertices": 1, "Ridges": 1, "Hexahedra": 9}[key]
            for k in range(n):
                rec = tok[i + k * per: i + (k + 1) * per]
                if key == "Vertices":
                    vs.append(tuple(float(x) for x in rec[:3]))
                elif key in ("Triangles", "Quadrilaterals"):
                    faces.append([int(x) for x in rec[:-1]])
            i += n * per
        else:
            i += 1
    return vs, faces


def run_gmsh(gmsh, stl, out_mesh, h, workdir, subdivide=True):
    geo = os.path.join(workdir, "remesh.geo")
    with open(geo, "w") as f:
        f.write('Merge "%s";\n' % stl)
        f.write("ClassifySurfaces{40 * Pi / 180, 1, 1, 180 * Pi / 180};\n")
        f.write("CreateGeometry;\n")
        f.write("Mesh.CharacteristicLengthMin = %.9g;\n" % (0.9 * h))
        f.write("Mesh.CharacteristicLengthMax = %.9g;\n" % h)
        f.write("Mesh.CharacteristicLengthFromPoints = 0;\n")
        f.write("Mesh.Algorithm = 6;\n")               # Frontal-Delaunay
        f.write("Mesh.RecombineAll = 1;\n")
        f.write("Mesh.RecombinationAlgorithm = 1;\n")  # Blossom
        if subdivide:
            f.write("Mesh.SubdivisionAlgorithm = 1;\n")    # all quads
        f.write("Mesh.Smoothing = 5;\n")
    r = subprocess.run([gmsh, geo, "-2", "-format", "mesh", "-o", out_mesh, "-nt", "1"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    sys.stderr.write(r.stdout[-3000:])
    if r.returncode != 0 or not os.path.exists(out_mesh):
        raise SystemExit("gmsh_quads: gmsh failed (exit %d)" % r.returncode)
    return read_medit(out_mesh)


def main():
    args = sys.argv[1:]
    gmsh = "gmsh"
    subdivide = "--no-subdivide" not in args
    args = [a for a in args if a != "--no-subdivide"]
    if "--gmsh" in args:
        k = args.index("--gmsh")
        gmsh = args[k + 1]
        del args[k:k + 2]
    if len(args) != 3:
        print(__doc__ or "usage: gmsh_quads.py INPUT.obj OUTPUT.obj FACES", file=sys.stderr)
        return 64
    src, dst, target = args[0], args[1], int(args[2])
    vs, fs = read_obj(src)
    area = sum(0.5 * math.sqrt(sum(x * x for x in cross(sub(vs[b], vs[a]), sub(vs[c], vs[a]))))
               for a, b, c in fs)
    h = (2.0 if subdivide else 1.0) * math.sqrt(area / target)
    with tempfile.TemporaryDirectory() as work:
        stl = os.path.join(work, "input.stl")
        write_stl(stl, vs, fs)
        out_mesh = os.path.join(work, "out.mesh")
        mv, mf = run_gmsh(gmsh, stl, out_mesh, h, work, subdivide)
        nq = sum(1 for f in mf if len(f) == 4)
        if nq > 0 and abs(nq / target - 1) > 0.1:
            h *= math.sqrt(nq / target)
            sys.stderr.write("gmsh_quads: %d quads for %d, rerun with h = %.6g\n" % (nq, target, h))
            mv, mf = run_gmsh(gmsh, stl, out_mesh, h, work, subdivide)
    used = sorted({i for f in mf for i in f})
    remap = {old: new + 1 for new, old in enumerate(used)}
    with open(dst, "w") as f:
        f.write("# gmsh recombination, target %d faces, h = %.6g\n" % (target, h))
        for i in used:
            f.write("v %.17g %.17g %.17g\n" % mv[i - 1])
        for face in mf:
            f.write("f " + " ".join(str(remap[i]) for i in face) + "\n")
    nq = sum(1 for f in mf if len(f) == 4)
    sys.stderr.write("gmsh_quads: %d faces, %d quads\n" % (len(mf), nq))
    return 0 if nq > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
