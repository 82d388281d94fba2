#!/usr/bin/python3
"""VTK 9.1's vtkFixedPointVolumeRayCastMapper on the volume, view, transfer function and image
size that bench/vtk_comparison wrote (params.txt), timed on 1 and 2 threads; PSNR of VTK's
and Vista's images against Vista's supersampled reference. Run under Xvfb (xvfb-run)."""
import math
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support


def read_params(path):
    p = {}
    with open(path) as f:
        for line in f:
            key, _, rest = line.strip().partition(" ")
            if key == "tf":
                p.setdefault("tf", []).append([float(v) for v in rest.split()])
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


def main():
    folder = sys.argv[1]
    p = read_params(folder + "/params.txt")
    nx, ny, nz = (int(v) for v in p["dims"])
    vox = np.fromfile(p["raw"], dtype=np.float32).reshape(nz, ny, nx)
    direction = np.array([p["direction0"], p["direction1"], p["direction2"]])
    origin = np.array(p["origin"])
    spacing = np.array(p["spacing"])
    # The mapper ignores image direction matrices: flip index axes that run against the
    # patient axes so the image is axis-aligned with positive spacing, same voxels in space.
    for axis, numpy_axis in ((0, 2), (1, 1), (2, 0)):
        col = direction[axis]
        if col[axis] < 0:
            vox = np.flip(vox, axis=numpy_axis)
            origin = origin + col * spacing[axis] * ((nx, ny, nz)[axis] - 1)
        if abs(abs(col[axis]) - 1) > 1e-9:
            sys.exit("vtk_reference: only axis-aligned volumes are supported")
    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    # Unsigned short, as CT is stored: the fixed-point mapper's native input.
    scalars = numpy_support.numpy_to_vtk(
        np.ascontiguousarray(vox).ravel().astype(np.uint16), deep=True,
        array_type=vtk.VTK_UNSIGNED_SHORT)
    image.GetPointData().SetScalars(scalars)

    color = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    for value, r, g, b, ext in p["tf"]:
        color.AddRGBPoint(value, r, g, b)
        # Vista: a step h has opacity 1 - exp(-ext h). VTK: opacity per unit distance 1 mm.
        opacity.AddPoint(value, 1.0 - math.exp(-ext))
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(1.0)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    w, h = (int(v) for v in p["size"])
    results = {}
    for threads in (1, 2):
        mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        mapper.SetInputData(image)
        mapper.SetSampleDistance(p["step_mm"][0])
        mapper.SetImageSampleDistance(1.0)
        mapper.AutoAdjustSampleDistancesOff()
        mapper.SetNumberOfThreads(threads)
        volume = vtk.vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        ren = vtk.vtkRenderer()
        ren.SetBackground(*p["background"])
        ren.AddVolume(volume)
        cam = ren.GetActiveCamera()
        cam.SetPosition(*p["eye"])
        cam.SetFocalPoint(*p["target"])
        cam.SetViewUp(*p["up"])
        cam.SetViewAngle(p["fov_deg"][0])
        ren.ResetCameraClippingRange()
        win = vtk.vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetSize(w, h)
        win.AddRenderer(ren)
        win.Render()
        times = []
        for i in range(5):
            cam.Azimuth(0.0)  # same view; forces a new ray cast
            volume.Modified()
            t0 = time.perf_counter()
            win.Render()
            times.append(time.perf_counter() - t0)
        results[threads] = sorted(times)[2] * 1e3
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.ReadFrontBufferOff()
        grab.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(folder + "/vtk_%d.png" % threads)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()

    ref = read_png(folder + "/reference.png")
    vtk_img = read_png(folder + "/vtk_2.png")
    print("scene: %s; machine: %s" % (p["scene"], p["machine"]))
    print("| renderer | 1 thread (ms) | 2 threads (ms) | PSNR vs reference (dB) | "
          "VTK time / Vista time (1, 2 threads) |")
    print("|---|---|---|---|---|")
    print("| VTK 9.1 vtkFixedPointVolumeRayCastMapper | %.1f | %.1f | %.2f | 1 |" %
          (results[1], results[2], psnr(vtk_img, ref)))
    for label in ("every_pixel", "adaptive"):
        v1, v2 = p["vista_ms_%s_1" % label][0], p["vista_ms_%s_2" % label][0]
        img = read_png(folder + "/vista_%s_2.png" % label)
        print("| Vista, %s | %.1f | %.1f | %.2f | %.2f, %.2f |" %
              (label.replace("_", " "), v1, v2, psnr(img, ref), results[1] / v1, results[2] / v2))


if __name__ == "__main__":
    main()
