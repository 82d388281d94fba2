#!/usr/bin/python3
"""VTK 9.1's vtkFixedPointVolumeRayCastMapper on the orbit views, volume, transfer functions and
image size that bench/vtk_comparison wrote (params.txt), every mode timed on 1 and 2 threads,
one frame per view as Vista's; PSNR of VTK's and Vista's images against Vista's supersampled
reference on every checked view. Prints the Markdown table. Run under Xvfb (xvfb-run)."""
import json
import math
import subprocess
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support


def read_params(path):
    p = {"view": [], "tf": []}
    with open(path) as f:
        for line in f:
            key, _, rest = line.strip().partition(" ")
            if key in ("view", "tf"):
                p[key].append([float(v) for v in rest.split()])
            elif key in ("scene", "machine", "raw"):
                p[key] = rest
            else:
                p[key] = [float(v) for v in rest.split()]
    return p


def read_png(path):
    r = vtk.vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    a = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return a.astype(np.float64)


def psnr(a, b):
    mse = np.mean((a - b) ** 2)
    return 99.0 if mse == 0 else 10 * math.log10(255.0 ** 2 / mse)


def volume_image(p):
    nx, ny, nz = (int(v) for v in p["dims"])
    direction = np.array([p["direction0"], p["direction1"], p["direction2"]])
    if np.abs(direction - np.eye(3)).max() > 1e-9:
        sys.exit("vtk_reference: the orbit volume must be axis-aligned with positive axes")
    vox = np.fromfile(p["raw"], dtype=np.uint16)
    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*p["spacing"])
    image.SetOrigin(*p["origin"])
    image.GetPointData().SetScalars(
        numpy_support.numpy_to_vtk(vox, deep=True, array_type=vtk.VTK_UNSIGNED_SHORT))
    return image


def volume_property(p, mode):
    prop = vtk.vtkVolumeProperty()
    prop.SetInterpolationTypeToLinear()
    color = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    ambient, diffuse, specular, power = p["lighting"]
    if mode == "iso":
        # The fixed-point mapper has no isosurface blend: an opacity step at the isovalue.
        iso, r, g, b = p["iso"]
        color.AddRGBPoint(0, r, g, b)
        color.AddRGBPoint(65535, r, g, b)
        opacity.AddPoint(0, 0.0)
        opacity.AddPoint(iso - 0.5, 0.0)
        opacity.AddPoint(iso, 1.0)
        opacity.AddPoint(65535, 1.0)
    elif mode == "dvr":
        for value, r, g, b, ext in p["tf"]:
            color.AddRGBPoint(value, r, g, b)
            # Vista: a step h has opacity 1 - exp(-ext h). VTK: opacity per unit distance 1 mm.
            opacity.AddPoint(value, 1.0 - math.exp(-ext))
    else:
        level, window = p["mip"]
        lo = level - 0.5 * window
        color.AddRGBPoint(lo, 0, 0, 0)
        color.AddRGBPoint(lo + window, 1, 1, 1)
        opacity.AddPoint(0, 1.0)
        opacity.AddPoint(65535, 1.0)
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(1.0)
    if mode == "mip":
        prop.ShadeOff()
    else:
        prop.ShadeOn()
        prop.SetAmbient(ambient)
        prop.SetDiffuse(diffuse)
        prop.SetSpecular(specular)
        prop.SetSpecularPower(power)
    return prop


def render_mode(p, image, mode, threads, folder):
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetSampleDistance(p["step_mm"][0])
    mapper.SetImageSampleDistance(1.0)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetNumberOfThreads(threads)
    if mode == "mip":
        mapper.SetBlendModeToMaximumIntensity()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(volume_property(p, mode))
    ren = vtk.vtkRenderer()
    ren.SetBackground(*p["background"])
    ren.AddVolume(volume)  # no lights added: VTK's headlight, as the scene's
    cam = ren.GetActiveCamera()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    w, h = (int(v) for v in p["size"])
    win.SetSize(w, h)
    win.AddRenderer(ren)
    cam.SetViewAngle(p["fov_deg"][0])
    win.Render()  # set-up, as Vista's first frame
    every = int(p["checked_every"][0])
    total = 0.0
    for v, view in enumerate(p["view"]):
        cam.SetPosition(*view[0:3])
        cam.SetFocalPoint(*view[3:6])
        cam.SetViewUp(*view[6:9])
        ren.ResetCameraClippingRange()
        t0 = time.perf_counter()
        win.Render()
        total += time.perf_counter() - t0
        if threads == 2 and v % every == 0:
            grab = vtk.vtkWindowToImageFilter()
            grab.SetInput(win)
            grab.ReadFrontBufferOff()
            grab.Update()
            writer = vtk.vtkPNGWriter()
            writer.SetFileName("%s/vtk_%s_%d.png" % (folder, mode, v))
            writer.SetInputConnection(grab.GetOutputPort())
            writer.Write()
    return 1e3 * total / len(p["view"])


def time_mode(folder, mode):
    """VTK's times for one mode, in a process of its own: in one process for all modes, the
    MIP views drawn after the isosurface's and DVR's windows came out 1.25 times too wide (the
    aspect of a square view) in some runs, so their PSNR said nothing about VTK's MIP."""
    out = subprocess.run([sys.executable, __file__, folder, "--mode", mode], check=True,
                         capture_output=True, text=True).stdout
    return {int(k): v for k, v in json.loads(out.strip().splitlines()[-1]).items()}


def main():
    folder = sys.argv[1]
    p = read_params(folder + "/params.txt")
    if len(sys.argv) == 4 and sys.argv[2] == "--mode":
        image = volume_image(p)
        print(json.dumps({t: render_mode(p, image, sys.argv[3], t, folder) for t in (1, 2)}))
        return
    views = len(p["view"])
    every = int(p["checked_every"][0])
    checked = list(range(0, views, every))
    names = {"iso": "bone isosurface", "dvr": "shaded DVR (1 mm)", "mip": "MIP"}
    print("Scene: %s, %d orbit views, 640 x 512, every pixel; machine: %s. Times are means per "
          "view, one frame per view; PSNR (dB) is the mean over views %s against Vista's 2 x 2 "
          "supersampled reference (DVR at 0.1 mm, no early termination).\n"
          % (p["scene"], views, p["machine"], ", ".join(str(v) for v in checked)))
    print("| mode | VTK 1 thread (ms) | VTK 2 threads (ms) | Vista 1 thread (ms) | "
          "Vista 2 threads (ms) | VTK time / Vista time (1, 2 threads) | PSNR VTK | PSNR Vista |")
    print("|---|---|---|---|---|---|---|---|")
    for mode in ("iso", "dvr", "mip"):
        vtk_ms = time_mode(folder, mode)
        vista_ms = {t: p["vista_ms_%s_%d" % (mode, t)][0] for t in (1, 2)}
        pv, pt = [], []
        for v in checked:
            ref = read_png("%s/reference_%s_%d.png" % (folder, mode, v))
            pt.append(psnr(read_png("%s/vtk_%s_%d.png" % (folder, mode, v)), ref))
            pv.append(psnr(read_png("%s/vista_%s_%d.png" % (folder, mode, v)), ref))
        print("| %s | %.1f | %.1f | %.1f | %.1f | %.2f, %.2f | %.2f | %.2f |" % (
            names[mode], vtk_ms[1], vtk_ms[2], vista_ms[1], vista_ms[2],
            vtk_ms[1] / vista_ms[1], vtk_ms[2] / vista_ms[2], np.mean(pt), np.mean(pv)))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
