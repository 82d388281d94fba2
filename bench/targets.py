#!/usr/bin/env python3
"""Issue 17's table of frame targets, filled from what scripts/bench.sh measured in this run.

Reads the tables bench.sh wrote into DIR (docs/benchmarks): the orbit bench (24 peer views,
with the first frame after an edit), the CThead multimodal --table, the session bench, the
8x growth bench, a PNG-sink session and the load and memory of the 8x volume. Writes
DIR/targets.md and prints it. A target missed says, in the last column, where the time goes.
No figure is typed in here: a table that is missing leaves its rows "not measured".
"""
import re
import sys
from pathlib import Path


def rows(text):
    """The cells of every markdown table row in text, headers and rulers left out."""
    out = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("|") or set(line) <= set("|-: "):
            continue
        out.append([c.strip() for c in line.strip("|").split("|")])
    return out


def find(table, *keys):
    """The first row whose leading cells start with keys."""
    for r in table:
        if len(r) >= len(keys) and all(r[i].startswith(k) for i, k in enumerate(keys)):
            return r
    return None


def num(cell, index=0):
    """The index-th number in a cell ("14.9 / 20.1 / 27.1" -> 14.9, 20.1, 27.1)."""
    found = re.findall(r"-?\d+(?:\.\d+)?", cell)
    return float(found[index]) if len(found) > index else None


def read(d, name):
    p = d / name
    return p.read_text() if p.exists() else ""


def main():
    d = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/benchmarks")
    orbit = rows(read(d, "orbit_bench.md"))
    table = rows(read(d, "vista_bench.md"))
    session = rows(read(d, "session_bench.md"))
    growth = read(d, "orbit_growth.md")
    sink = read(d, "session_frames_dir.txt")
    memory = read(d, "memory_load.txt")

    out = []  # (frame, target text, measured text, met or None, why missed)

    def add(frame, target, value, ok, why, fmt="{:.1f} ms"):
        if value is None:
            out.append((frame, target, "not measured", None, "its bench did not run"))
        else:
            shown = fmt.format(*value) if isinstance(value, tuple) else fmt.format(value)
            out.append((frame, target, shown, ok, "" if ok else why))

    iso = find(orbit, "isosurface")
    dvr = find(orbit, "shaded DVR")
    mip = find(orbit, "MIP")
    walk = ("rays walked 16 at a time in SIMD lanes to their first cell that may hold a "
            "crossing, that cell's crossing solved in lanes (double, to the bit of the scalar "
            "solver; 95 % of them), its shading-table entries fetched ahead and the pixel "
            "stored without the scalar walk. From the profile (orbit, 1 thread, "
            "docs/performance.md), of a 20 ms frame: about 7 ms the lanes' walk (its gathers of "
            "mask words and corners wait on memory; lanes idle half the steps, waiting for the "
            "longest walk of their packet), 4.6 ms the rows' per-pixel bounds and the packets' "
            "bookkeeping, 1.3 ms making the rays, 1.3 ms the roots in lanes, 1.2 ms shading, "
            "2.3 ms the scalar walk for the 5 % of cells the lanes leave to it and rays that go "
            "on, 1.6 ms the frame's set-up and resampling. Refilling lanes as they finish, "
            "crossing 2^3 groups in one step and sorting rays by span were each slower (branches "
            "lane-refill, lane-groups): needs rows batched across a region so lanes stay full, "
            "and the per-pixel bounds in lanes")
    v = num(iso[1]) if iso else None
    add("bone isosurface, every pixel, 1 thread", "<= 10 ms", v, v is not None and v <= 10, walk)
    v = num(iso[2]) if iso else None
    add("bone isosurface, every pixel, 2 threads", "<= 5 ms", v, v is not None and v <= 5, walk)
    refined = find(table, "isosurface", "refined")
    v = num(refined[4]) if refined else None
    add("scenes/cthead.toml multimodal, fully refined, 2 threads", "<= 12 ms", v,
        v is not None and v <= 12,
        "the merged walk (each grid on its own walk): the translucent skin takes a refined ray "
        "through about 49 segments and 11 cubics of the scalar anatomy walk, the dose grid's "
        "walk about 15 % more; the isosurface lanes do not serve it yet (two anatomy surfaces, "
        "a visible structure read cell by cell, dose surfaces and polygons to merge before "
        "the cell they stop at)")
    v = num(dvr[2]) if dvr else None
    add("shaded DVR, every pixel, 2 threads", "<= 15 ms", v, v is not None and v <= 15,
        "2.5 M shaded samples a view at about 65 ns each; needs packets")
    v = num(mip[2]) if mip else None
    add("MIP, every pixel, 2 threads", "<= 15 ms", v, v is not None and v <= 15,
        "the scalar walk reads 6 M cells a view (26 a ray, in the 2 bricks of 15 whose columns "
        "along the ray reach its floor). Walked in lanes instead (branch mip-lanes: 4^3 boxes, "
        "then cells, floors from the pixel above, the scalar walk solving the 2 cells a ray the "
        "lanes cannot pass) it is only 5 % faster: a ray still reads 22 cells in 10 boxes, and "
        "the lanes' gathers of 16 rays' cells wait on memory where one ray's walk streams. "
        "Needs cells compacted into full vectors and box-level column bounds")
    coarse = find(table, "isosurface", "coarse")
    v = num(coarse[4]) if coarse else None
    add("coarse moving frame (16 -> 4), 2 threads, multimodal", "<= 2 ms", v,
        v is not None and v <= 2, "the merged walk, as for the refined frame: about 2 us a ray "
        "for the 5 000 rays refinement picks; the lines and the resolve take 0.3 and 0.2 ms of "
        "it on 2 threads")
    edits = [find(orbit, "isovalue"), find(orbit, "transfer function")]
    if all(edits):
        worst = max(num(e[4]) for e in edits)
        add("first frame after an isovalue or transfer-function edit", "<= 1 frame + 1 ms",
            (worst,), worst <= 1.0,
            "the masks' rebuild ({} ms isovalue, {} ms transfer function: the voxels of the "
            "bricks a surface or the transfer function's edges cross, read from memory after "
            "the frame and classified as whole numbers in SIMD lanes)".format(
                edits[0][2], edits[1][2]),
            "{:.1f} ms beyond a frame")
    else:
        add("first frame after an edit", "<= 1 frame + 1 ms", None, None, "")
    speedups = [num(r[3]) for r in (iso, dvr, mip) if r]
    if speedups:
        lo = min(speedups)
        add("1 -> 2 threads (orbit, every mode)", ">= 1.9", (lo, max(speedups)), lo >= 1.9,
            "the frame's set-up and resampling stay partly serial (on 2 threads 1.2 and 0.4 ms "
            "of an 18 ms isosurface frame); the workers cast their own rows' regions first, so "
            "casting itself now scales 1.97",
            "{:.2f}-{:.2f}")
    else:
        add("1 -> 2 threads", ">= 1.9", None, None, "")
    default = find(session, "screen, side by side")
    if default:
        p50, p99 = num(default[5], 0), num(default[5], 2)
        add("vista run default session, head motion-to-photon p50 / p99 (no sink)",
            "<= 8 / <= 16 ms", (p50, p99), p50 <= 8 and p99 <= 16,
            "each eye's moving frame (8 -> 2, 480 x 480, the head phantom with dose and beams) "
            "takes {} ms in the bare renderer, about two thirds of it the merged walk and its "
            "cubics, a tenth the adaptive refinement and resampling; needs faster rays "
            "(packets)".format(default[3]),
            "{:.1f} / {:.1f} ms")
    else:
        add("head motion-to-photon", "<= 8 / <= 16 ms", None, None, "")
    m = re.search(r"peak_kb (\d+) voxels (\d+) load_s ([\d.]+)", memory)
    if m:
        kb, voxels, load = int(m.group(1)), int(m.group(2)), float(m.group(3))
        per_voxel = kb * 1024.0 / voxels - 2.0  # beyond the 2-byte input
        add("memory, 8x CThead (upsampled 511 x 511 x 225), bytes a voxel beyond the input",
            "<= 4", (per_voxel, kb / 1024.0), per_voxel <= 4,
            "normal codes with their apron", "{:.2f} ({:.0f} MB peak)")
        add("load to first frame, the same volume", "<= 1.5 s", (load,), load <= 1.5,
            "normals on both threads", "{:.2f} s")
    else:
        add("memory for the 8x volume", "<= 4 bytes a voxel", None, None, "")
        add("load to first frame", "<= 1.5 s", None, None, "")
    sizes = re.findall(r"^\| isosurface \| ([\d.]+) \|", growth, re.M)
    if len(sizes) >= 2:
        g = float(sizes[1]) / float(sizes[0])
        add("cost growth 256x256x113 -> 8x voxels, iso every pixel, 1 thread", "<= 1.3x",
            (g, float(sizes[0]), float(sizes[1])), g <= 1.3,
            "the lanes walk cell by cell from the same per-pixel bounds, and the 8x grid's cells "
            "are half the size: twice the steps to the surface",
            "{:.2f}x ({:.1f} -> {:.1f} ms)")
    else:
        add("cost growth to 8x voxels", "<= 1.3x", None, None, "")
    m = re.search(r"head motion-to-photon\s+p50\s+([\d.]+)\s+p90\s+([\d.]+)\s+p99\s+([\d.]+)",
                  sink)
    if m:
        p50, p99 = float(m.group(1)), float(m.group(3))
        # The target: a sink never makes presentation wait, so the session keeps its bare
        # latency (the row above) within a frame.
        bare = find(session, "screen, side by side")
        bare50 = num(bare[5], 0) if bare else None
        ok = bare50 is not None and p50 <= bare50 + 5.0
        add("the same with --frames-dir (PNG), head motion-to-photon p50 / p99",
            "encoding off the display thread; within a frame of no sink", (p50, p99), ok,
            "PNG encoding competes with the renderer for the two cores", "{:.1f} / {:.1f} ms")
    else:
        add("the same with --frames-dir", "presentation never waits for a sink", None, None, "")

    lines = ["Issue 17's targets, measured by scripts/bench.sh in this run "
             "(docs/benchmarks/*, 640 x 512 unless said)", "",
             "| frame | target | measured | met | where the time goes, if missed |",
             "|---|---|---|---|---|"]
    for frame, target, shown, ok, why in out:
        mark = "n/a" if ok is None else ("yes" if ok else "no")
        lines.append(f"| {frame} | {target} | {shown} | {mark} | {why} |")
    text = "\n".join(lines) + "\n"
    (d / "targets.md").write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
