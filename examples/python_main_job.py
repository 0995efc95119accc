#!/usr/bin/env python3
"""The README's main job (examples/run) in Python, with the geobound package:

    PYTHONPATH=build/python python3 examples/python_main_job.py [MESH] [--out out]

On the scan that ships (examples/data/demosthenes_photoscan_lowres.ply, a bust open at
its base) it prints the topology report, writes the geodesic distance field from vertex
0 on the scan (PLY and TSV), the scan with its hole filled (PLY and a PNG, patches in
another colour), the canonical form (500 samples), the estimated geodesic field from
vertex 0 with its bounds (a coloured PLY and a PNG, and a matplotlib figure where
matplotlib is installed), and prints estimates with bounds for pairs across the hole.
"""
import argparse
import pathlib
import sys
import time

import numpy as np

import geobound

ROOT = pathlib.Path(__file__).resolve().parents[1]


def report(mesh, path):
    print(f"{path}: {mesh.n_verts} vertices, {mesh.n_faces} faces, {mesh.n_edges} edges")
    print(f"  rim edges {mesh.n_rim_edges}, rim loops {mesh.n_rim_loops}, "
          f"components {mesh.n_components}, errors {mesh.n_errors}")
    for k, loop in enumerate(mesh.rim_loops):
        print(f"  rim loop {k}: {loop.n_edges} edges, length {loop.length:.4f}"
              f"{'' if loop.closed else ' (open)'}")
    for p in mesh.problems:
        print(f"  {'error' if p.is_error else 'warning'}: {p.message}")


def draw_field(mesh, values, path, title):
    """The field on the mesh from three sides, with matplotlib (if installed)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    except ImportError:
        print("  (matplotlib is not installed: no figure)")
        return
    V, F = mesh.vertices, mesh.faces.astype(np.intp)
    face_values = values[F].mean(axis=1)
    ok = np.isfinite(face_values)
    norm = matplotlib.colors.Normalize(0, np.nanmax(face_values[ok]))
    colours = matplotlib.colormaps["viridis"](norm(np.where(ok, face_values, 0)))
    colours[~ok] = (0.5, 0.5, 0.5, 1)
    up = int(np.argmax(np.ptp(V, axis=0)))  # the bust's long axis stands up
    order = [a for a in range(3) if a != up] + [up]
    P = V[:, order]
    fig = plt.figure(figsize=(12, 4.5))
    for k, azimuth in enumerate((0, 120, 240)):
        ax = fig.add_subplot(1, 3, k + 1, projection="3d")
        ax.add_collection3d(Poly3DCollection(P[F], facecolors=colours, linewidths=0))
        lo, hi = P.min(axis=0), P.max(axis=0)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
        ax.view_init(elev=10, azim=azimuth)
        ax.set_axis_off()
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=fig.axes,
                 shrink=0.6, label="estimated geodesic distance")
    fig.suptitle(title)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"wrote {path} (matplotlib)")


def main():
    ap = argparse.ArgumentParser(description="geobound's main job, in Python")
    ap.add_argument("mesh", nargs="?", type=pathlib.Path,
                    default=ROOT / "examples/data/demosthenes_photoscan_lowres.ply")
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out"))
    ap.add_argument("--samples", type=int, default=500)
    args = ap.parse_args()
    out, name = args.out, args.mesh.stem
    out.mkdir(parents=True, exist_ok=True)

    # the topology report (geobound info)
    try:
        mesh = geobound.read_mesh(args.mesh)
    except geobound.Error as e:
        sys.exit(f"{e.status_name}: {e.message}")
    report(mesh, args.mesh)

    # the distance field on the scan from vertex 0 (geobound distance --source 0)
    dist, m, m_h = mesh.distance(0, counts=True)
    finite = np.isfinite(dist)
    mesh.write_ply(out / f"{name}_distance.ply", scalars={"distance": dist},
                   rgb=geobound.colormap(dist, 0, dist[finite].max()))
    with open(out / f"{name}_distance.tsv", "w") as f:
        f.write("vertex\tdistance\tedges\trim_edges\n")
        for v in range(mesh.n_verts):
            d = "%.17g" % dist[v] if finite[v] else "inf"
            f.write(f"{v}\t{d}\t{m[v]}\t{m_h[v]}\n")
    print(f"wrote {out / f'{name}_distance.ply'}: up to {dist[finite].max():.4f}, "
          f"{np.count_nonzero(m_h)} paths along a rim")

    # the scan with its holes filled (geobound fill --png)
    t0 = time.perf_counter()
    fill = mesh.fill()
    print(f"fill: {fill.n_filled} of {len(fill.loops)} rim loops filled in "
          f"{time.perf_counter() - t0:.2f} s")
    for loop in fill.loops:
        print(f"  loop {loop.loop}: {loop.n_rim_edges} edges, " +
              (f"{loop.n_verts_added} vertices and {loop.n_faces_added} faces added"
               if loop.filled else f"left open: {loop.reason}"))
    rgb = np.where(fill.patch_verts[:, None], [[230, 120, 40]], [[200, 200, 200]]).astype(np.uint8)
    fill.mesh.write_ply(out / f"{name}_filled.ply", rgb=rgb)
    fill.mesh.render_png(out / f"{name}_filled.png", rgb, title=f"{name}: patches in orange")
    print(f"wrote {out / f'{name}_filled.ply'} and .png")

    # the canonical form (geobound build --samples 500)
    t0 = time.perf_counter()
    form = geobound.Form.build(mesh, samples=args.samples)
    form.save(out / f"{name}.form")
    print(f"form: {form.n_samples} samples in R^{form.dim}, normalized stress "
          f"{form.report['normalized_stress']:.4g}, {time.perf_counter() - t0:.1f} s; "
          f"wrote {out / f'{name}.form'}")

    # the estimated field from vertex 0 with its bounds (geobound field --source 0 --png)
    field = geobound.query_field(form, 0)
    ok = np.isfinite(field.estimate)
    hi = field.estimate[ok].max()
    colours = geobound.colormap(field.estimate, 0, hi)
    mesh.write_ply(out / f"{name}_field.ply", rgb=colours,
                   scalars={"estimate": field.estimate, "lower": field.lower,
                            "upper": field.upper})
    mesh.render_png(out / f"{name}_field.png", colours, title=f"{name}: geodesics from vertex 0",
                    bar_lo=0, bar_hi=float(hi), bar_label="estimated geodesic distance")
    print(f"wrote {out / f'{name}_field.ply'} and .png: estimate up to {hi:.4f}")
    draw_field(mesh, field.estimate, out / f"{name}_field_matplotlib.png",
               f"{name}: estimated geodesic distance from vertex 0")

    # estimates with bounds for the pairs examples/estimate_pairs picks about the first
    # hole: three across it (opposite vertices of its rim loop), one along it (a quarter
    # of the loop apart), one from the rim to the far side of the scan
    if mesh.n_rim_loops and len(mesh.rim_loops[0].verts) >= 8:
        loop = mesh.rim_loops[0].verts
        m = len(loop)
        k = np.arange(3) * m // 6
        pairs = np.stack([loop[k], loop[(k + m // 2) % m]], axis=1)
        pairs = np.vstack([pairs, [[loop[m // 8], loop[m // 8 + m // 4]],
                                   [loop[0], mesh.n_verts // 2]]])
        a = geobound.query_pairs(form, pairs)
        print(f"{'i':>6} {'j':>6}  {'estimate':>9} {'from':7} {'true geodesic within':21} "
              f"{'error':>6}  scan geodesic")
        for p in range(len(pairs)):
            bounds = f"[{a.lower[p]:.4f}, {a.upper[p]:.4f}]"
            print(f"{a.i[p]:6d} {a.j[p]:6d}  {a.estimate[p]:9.4f} "
                  f"{geobound.SOURCE_NAMES[a.source[p]]:7} {bounds:21} "
                  f"{100 * a.error_bound[p]:5.1f}%  {a.holed_geodesic[p]:.4f} "
                  f"({100 * (a.holed_geodesic[p] / a.estimate[p] - 1):+.1f}%)")


if __name__ == "__main__":
    main()
