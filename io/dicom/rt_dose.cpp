// RT Dose decoding: frame offsets, scaling, units and placement.
#include "io/dicom/rt_dose.h"

#include <dcmtk/config/osconfig.h>  // must come first among DCMTK headers
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/dicom/dicom_item.h"

namespace vista {

RtDose read_rt_dose(const DicomFile& file, UnevenSpacing uneven) {
  const DicomItem d = file.dataset();
  d.require_modality("RTDOSE");
  RtDose out;
  out.sop_instance_uid = d.required_string(DCM_SOPInstanceUID);
  out.frame_of_reference_uid = d.required_string(DCM_FrameOfReferenceUID);
  out.units = d.required_string(DCM_DoseUnits);
  if (out.units != "GY" && out.units != "RELATIVE")
    d.fail(DCM_DoseUnits, "'" + out.units + "' is neither GY nor RELATIVE");
  out.dose_type = d.string(DCM_DoseType).value_or("");
  out.summation_type = d.required_string(DCM_DoseSummationType);
  for (const DicomItem& r : d.items(DCM_ReferencedRTPlanSequence))
    if (auto uid = r.string(DCM_ReferencedSOPInstanceUID)) out.referenced_plan_uid = *uid;

  // The frame header is read as an image slice's, then the frames are stacked by offset.
  ImageSliceHeader h;
  {
    const auto ipp = d.required_numbers(DCM_ImagePositionPatient, 3);
    h.position = {ipp[0], ipp[1], ipp[2]};
    const auto iop = d.required_numbers(DCM_ImageOrientationPatient, 6);
    h.row_direction = glm::normalize(glm::dvec3(iop[0], iop[1], iop[2]));
    h.column_direction = glm::normalize(glm::dvec3(iop[3], iop[4], iop[5]));
    if (!std::isfinite(h.row_direction.x) || !std::isfinite(h.column_direction.x) ||
        std::abs(glm::dot(h.row_direction, h.column_direction)) > 1e-3)
      d.fail(DCM_ImageOrientationPatient, "is not a pair of perpendicular directions");
    h.rows = int(d.required_number(DCM_Rows));
    h.columns = int(d.required_number(DCM_Columns));
    const auto ps = d.required_numbers(DCM_PixelSpacing, 2);
    h.row_spacing = ps[0];
    h.column_spacing = ps[1];
    if (!(ps[0] > 0.0 && ps[1] > 0.0)) d.fail(DCM_PixelSpacing, "spacing must be > 0");
    h.bits_allocated = int(d.required_number(DCM_BitsAllocated));
    if (h.bits_allocated != 16 && h.bits_allocated != 32)
      d.fail(DCM_BitsAllocated,
             "RT Dose stores 16 or 32 bits, not " + std::to_string(h.bits_allocated));
    h.bits_stored = int(d.number(DCM_BitsStored).value_or(h.bits_allocated));
    if (h.bits_stored < 1 || h.bits_stored > h.bits_allocated)
      d.fail(DCM_BitsStored, "must lie in 1 .. BitsAllocated");
    h.is_signed = d.required_number(DCM_PixelRepresentation) != 0.0;
  }
  if (h.rows < 1 || h.columns < 1) d.fail(DCM_Rows, "the dose grid has no pixels");
  const double frames_d = d.number(DCM_NumberOfFrames).value_or(1.0);
  if (!(frames_d >= 1.0 && frames_d <= 1e6)) d.fail(DCM_NumberOfFrames, "is out of range");
  const size_t frames = size_t(frames_d);
  out.grid_scaling = d.required_number(DCM_DoseGridScaling);
  if (!(out.grid_scaling > 0.0)) d.fail(DCM_DoseGridScaling, "must be > 0");

  const uint64_t plane = uint64_t(h.rows) * uint64_t(h.columns);
  if (plane * frames * 4 > kMaxVolumeBytes)
    d.fail(DCM_NumberOfFrames, std::to_string(frames) + " frames of " + std::to_string(h.columns) +
                                   " x " + std::to_string(h.rows) +
                                   " need more memory than this loader allows");
  // Offsets relative to the first frame either way: it lies at ImagePositionPatient.
  std::vector<double> offsets(frames, 0.0);
  bool reversed = false;
  if (frames > 1) {
    offsets = d.required_numbers(DCM_GridFrameOffsetVector, frames);
    const double first = offsets[0];
    for (double& o : offsets) o -= first;
    // Frames stacked against the normal: the grid's k axis points along -normal instead.
    reversed = offsets.back() < 0.0;
    if (reversed)
      for (double& o : offsets) o = -o;
    for (size_t k = 1; k < frames; ++k)
      if (!(offsets[k] - offsets[k - 1] > 1e-3))
        d.fail(DCM_GridFrameOffsetVector,
               "offsets are not strictly monotonic at frame " + std::to_string(k + 1));
  }
  const StackSpacing even = stack_spacing(offsets, 1.0);
  if (even.uneven) {
    if (uneven == UnevenSpacing::refuse)
      d.fail(DCM_GridFrameOffsetVector,
             even.what + "; load with uneven spacing resampled to accept it");
    out.uneven = true;
    out.notes.push_back(even.what + "; resampled");
  }
  if (frames == 1) out.notes.push_back("a single dose plane");

  GridGeometry g;
  g.origin = h.position;
  g.direction =
      glm::dmat3(h.row_direction, h.column_direction,
                 glm::cross(h.row_direction, h.column_direction) * (reversed ? -1.0 : 1.0));
  g.spacing = {h.column_spacing, h.row_spacing, even.spacing};
  g.dims = {h.columns, h.rows, even.count};

  file.decompress();
  const size_t bytes_per = size_t(h.bits_allocated / 8);
  const std::vector<uint8_t> bytes = file.pixel_bytes(plane * frames * bytes_per);
  std::vector<float> acquired(plane * frames);
  decode_pixels(bytes.data(), plane * frames, h.bits_allocated, h.bits_stored, h.is_signed,
                out.grid_scaling, 0.0, acquired.data());
  acquired = resample_stack(std::move(acquired), plane, offsets, even);
  out.dose.geometry = g;
  out.dose.voxels = std::move(acquired);
  return out;
}

}  // namespace vista
