// Image series: header checks, sorting along the slice normal, placement, pixel decoding.
#include "io/dicom/image_series.h"

#include <dcmtk/config/osconfig.h>  // must come first among DCMTK headers
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "io/dicom/dicom_item.h"

namespace vista {
namespace {

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g mm", v);
  return b;
}

glm::dvec3 unit_direction(const DicomItem& d, const DcmTagKey& tag, const std::vector<double>& v,
                          size_t first) {
  glm::dvec3 a(v[first], v[first + 1], v[first + 2]);
  const double len = glm::length(a);
  if (!(std::abs(len - 1.0) < 1e-2))
    d.fail(tag, "direction " + std::to_string(first / 3 + 1) + " has length " +
                    std::to_string(len) + "; a unit vector is needed");
  return a / len;
}

bool axis_aligned(const glm::dvec3& v) {
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}) > 1.0 - 1e-6;
}

bool nearly(double a, double b, double tol) {
  return std::abs(a - b) <= tol;
}

}  // namespace

ImageSliceHeader read_image_header(const DicomFile& file) {
  const DicomItem d = file.dataset();
  ImageSliceHeader h;
  h.path = file.path();
  h.modality = d.string(DCM_Modality).value_or("");
  h.sop_instance_uid = d.required_string(DCM_SOPInstanceUID);
  h.series_uid = d.required_string(DCM_SeriesInstanceUID);
  h.study_uid = d.string(DCM_StudyInstanceUID).value_or("");
  h.frame_of_reference_uid = d.string(DCM_FrameOfReferenceUID).value_or("");
  h.series_description = d.string(DCM_SeriesDescription).value_or("");
  h.series_number = int(d.number(DCM_SeriesNumber).value_or(0));
  h.instance_number = int(d.number(DCM_InstanceNumber).value_or(0));
  const auto ipp = d.required_numbers(DCM_ImagePositionPatient, 3);
  h.position = {ipp[0], ipp[1], ipp[2]};
  const auto iop = d.required_numbers(DCM_ImageOrientationPatient, 6);
  h.row_direction = unit_direction(d, DCM_ImageOrientationPatient, iop, 0);
  h.column_direction = unit_direction(d, DCM_ImageOrientationPatient, iop, 3);
  if (std::abs(glm::dot(h.row_direction, h.column_direction)) > 1e-3)
    d.fail(DCM_ImageOrientationPatient, "row and column directions are not perpendicular");
  h.rows = int(d.required_number(DCM_Rows));
  h.columns = int(d.required_number(DCM_Columns));
  if (h.rows < 1 || h.columns < 1) d.fail(DCM_Rows, "image has no pixels");
  const auto ps = d.required_numbers(DCM_PixelSpacing, 2);
  h.row_spacing = ps[0];
  h.column_spacing = ps[1];
  if (!(h.row_spacing > 0.0 && h.column_spacing > 0.0))
    d.fail(DCM_PixelSpacing, "spacing must be > 0");
  h.slice_thickness = d.number(DCM_SliceThickness).value_or(0.0);
  if (d.number(DCM_SamplesPerPixel).value_or(1) != 1)
    d.fail(DCM_SamplesPerPixel, "only greyscale images (one sample per pixel) are volumes");
  if (const auto pi = d.string(DCM_PhotometricInterpretation);
      pi && *pi != "MONOCHROME2" && *pi != "MONOCHROME1")
    d.fail(DCM_PhotometricInterpretation, "'" + *pi + "' is not a greyscale image");
  if (d.number(DCM_NumberOfFrames).value_or(1) > 1)
    d.fail(DCM_NumberOfFrames, "multi-frame (enhanced) image objects are not supported");
  h.bits_allocated = int(d.required_number(DCM_BitsAllocated));
  if (h.bits_allocated != 8 && h.bits_allocated != 16 && h.bits_allocated != 32)
    d.fail(DCM_BitsAllocated, std::to_string(h.bits_allocated) + " bits are not supported");
  h.bits_stored = int(d.number(DCM_BitsStored).value_or(h.bits_allocated));
  if (h.bits_stored < 1 || h.bits_stored > h.bits_allocated)
    d.fail(DCM_BitsStored, "must lie in 1 .. BitsAllocated");
  h.high_bit = int(d.number(DCM_HighBit).value_or(h.bits_stored - 1));
  if (h.high_bit != h.bits_stored - 1)
    d.fail(DCM_HighBit, "only HighBit = BitsStored - 1 is supported");
  h.is_signed = d.required_number(DCM_PixelRepresentation) != 0.0;
  h.rescale_slope = d.number(DCM_RescaleSlope).value_or(1.0);
  h.rescale_intercept = d.number(DCM_RescaleIntercept).value_or(0.0);
  if (h.rescale_slope == 0.0) d.fail(DCM_RescaleSlope, "is 0");
  h.rescale_type = d.string(DCM_RescaleType).value_or(h.modality == "CT" ? "HU" : "");
  h.gantry_tilt_deg = d.number(DCM_GantryDetectorTilt).value_or(0.0);
  return h;
}

ImageSeries arrange_series(std::vector<ImageSliceHeader> headers, UnevenSpacing uneven) {
  if (headers.empty()) throw InputError("", "an image series needs at least one slice");
  ImageSeries s;
  const ImageSliceHeader& ref = headers.front();
  s.series_uid = ref.series_uid;
  s.frame_of_reference_uid = ref.frame_of_reference_uid;
  s.modality = ref.modality;
  s.description = ref.series_description;
  const glm::dvec3 n = ref.normal();
  for (const ImageSliceHeader& h : headers) {
    const std::string where = h.path.string();
    if (h.series_uid != ref.series_uid)
      throw InputError(where, "belongs to series " + h.series_uid + ", not " + ref.series_uid +
                                  " (mixed series)");
    if (h.frame_of_reference_uid != ref.frame_of_reference_uid)
      throw InputError(where, "frame of reference differs from " + ref.path.filename().string());
    if (glm::length(h.row_direction - ref.row_direction) > 1e-4 ||
        glm::length(h.column_direction - ref.column_direction) > 1e-4)
      throw InputError(where + ": " + tag_name(DCM_ImageOrientationPatient),
                       "differs from " + ref.path.filename().string() + " in the same series");
    if (h.rows != ref.rows || h.columns != ref.columns)
      throw InputError(where + ": " + tag_name(DCM_Rows),
                       std::to_string(h.columns) + " x " + std::to_string(h.rows) +
                           " pixels, but " + ref.path.filename().string() + " has " +
                           std::to_string(ref.columns) + " x " + std::to_string(ref.rows));
    if (!nearly(h.row_spacing, ref.row_spacing, 1e-4 * ref.row_spacing) ||
        !nearly(h.column_spacing, ref.column_spacing, 1e-4 * ref.column_spacing))
      throw InputError(where + ": " + tag_name(DCM_PixelSpacing),
                       "differs from " + ref.path.filename().string());
  }
  std::stable_sort(headers.begin(), headers.end(),
                   [&](const ImageSliceHeader& a, const ImageSliceHeader& b) {
                     return glm::dot(a.position, n) < glm::dot(b.position, n);
                   });
  const size_t count = headers.size();
  std::vector<double> d(count);
  for (size_t k = 0; k < count; ++k) d[k] = glm::dot(headers[k].position - headers[0].position, n);
  for (size_t k = 1; k < count; ++k)
    if (d[k] - d[k - 1] < 1e-3)
      throw InputError(headers[k].path.string() + ": " + tag_name(DCM_ImagePositionPatient),
                       "at the same position as " + headers[k - 1].path.filename().string() +
                           " (duplicate slice, or two series with one UID)");

  // The stack's direction: the normal, or off it when slices step sideways (gantry tilt).
  glm::dvec3 stack = n;
  if (count >= 2) {
    const glm::dvec3 step = headers.back().position - headers.front().position;
    stack = glm::normalize(step);
    for (size_t k = 1; k + 1 < count; ++k) {
      // Every slice must lie on the line through the first and last.
      const glm::dvec3 off = headers[k].position - headers[0].position;
      if (glm::length(off - stack * glm::dot(off, stack)) > 0.01 + 1e-3 * glm::length(step))
        throw InputError(headers[k].path.string() + ": " + tag_name(DCM_ImagePositionPatient),
                         "does not lie on the line through the first and last slices");
    }
    const double cos_angle = glm::dot(stack, n);
    if (cos_angle < 0.5)
      throw InputError(ref.path.string(), "slices step more than 60 degrees off their normal");
    if (cos_angle < 1.0 - 1e-6) {
      s.sheared = true;
      char b[160];
      std::snprintf(b, sizeof b,
                    "slices step %.2f degrees off their normal (gantry tilt): kept as a sheared "
                    "grid",
                    std::acos(std::min(1.0, cos_angle)) * 180.0 / M_PI);
      s.notes.push_back(b);
    }
  }
  s.gantry_tilt_deg = ref.gantry_tilt_deg;
  if (ref.gantry_tilt_deg != 0.0)
    s.notes.push_back("gantry tilt " + std::to_string(ref.gantry_tilt_deg) + " degrees");
  s.oblique = !axis_aligned(ref.row_direction) || !axis_aligned(ref.column_direction);
  if (s.oblique) s.notes.push_back("oblique image orientation: kept as the grid's direction");

  // Offsets along the stack direction.
  const double along = glm::dot(stack, n);
  s.slice_offsets_mm.resize(count);
  for (size_t k = 0; k < count; ++k) s.slice_offsets_mm[k] = d[k] / along;

  GridGeometry& g = s.geometry;
  g.origin = headers.front().position;
  g.direction = glm::dmat3(ref.row_direction, ref.column_direction, stack);
  g.spacing = {ref.column_spacing, ref.row_spacing, 1.0};
  const StackSpacing even = stack_spacing(s.slice_offsets_mm, ref.slice_thickness);
  if (even.uneven) {
    if (uneven == UnevenSpacing::refuse)
      throw InputError(ref.path.parent_path().string(),
                       even.what + "; load with uneven spacing resampled to accept it");
    s.uneven = true;
    s.notes.push_back(even.what + "; resampled at " + mm(even.spacing) + " to " +
                      std::to_string(even.count) + " slices");
  }
  g.spacing.z = even.spacing;
  const int slices = even.count;
  g.dims = {ref.columns, ref.rows, slices};
  const uint64_t bytes = uint64_t(g.dims.x) * uint64_t(g.dims.y) * uint64_t(g.dims.z) * 4;
  if (bytes > kMaxVolumeBytes)
    throw InputError(ref.path.string(), "the series would need " + std::to_string(bytes >> 20) +
                                            " MiB, more than this loader allows");
  s.slices = std::move(headers);
  return s;
}

void decode_pixels(const uint8_t* bytes, size_t count, int bits_allocated, int bits_stored,
                   bool is_signed, double slope, double intercept, float* out) {
  const uint32_t mask = bits_stored >= 32 ? 0xffffffffu : ((1u << bits_stored) - 1u);
  const uint32_t sign_bit = 1u << (bits_stored - 1);
  const int bytes_per = bits_allocated / 8;
  for (size_t i = 0; i < count; ++i) {
    uint32_t raw = 0;
    for (int b = 0; b < bytes_per; ++b) raw |= uint32_t(bytes[i * bytes_per + b]) << (8 * b);
    raw &= mask;
    double v;
    if (is_signed && (raw & sign_bit))
      v = double(int64_t(raw) - (int64_t(1) << bits_stored));
    else
      v = double(raw);
    out[i] = float(v * slope + intercept);
  }
}

ScalarVolume load_series_voxels(const ImageSeries& s, const LoadProgress& progress) {
  const GridGeometry& g = s.geometry;
  const size_t plane = size_t(g.dims.x) * size_t(g.dims.y);
  const size_t n = s.slices.size();
  std::vector<float> acquired(plane * n);
  for (size_t k = 0; k < n; ++k) {
    const ImageSliceHeader& h = s.slices[k];
    const DicomFile f = DicomFile::open(h.path);
    f.decompress();
    const std::vector<uint8_t> bytes = f.pixel_bytes(plane * size_t(h.bits_allocated / 8));
    decode_pixels(bytes.data(), plane, h.bits_allocated, h.bits_stored, h.is_signed,
                  h.rescale_slope, h.rescale_intercept, acquired.data() + plane * k);
    if (progress) progress(int(k + 1), int(n));
  }
  ScalarVolume vol;
  vol.geometry = g;
  vol.voxels = resample_stack(std::move(acquired), plane, s.slice_offsets_mm,
                              {g.spacing.z, g.dims.z, s.uneven, ""});
  return vol;
}

StackSpacing stack_spacing(const std::vector<double>& offsets, double single_thickness) {
  StackSpacing out;
  const size_t n = offsets.size();
  if (n < 2) {
    out.spacing = single_thickness > 0.0 ? single_thickness : 1.0;
    return out;
  }
  double lo = INFINITY, hi = -INFINITY;
  size_t at = 0;
  for (size_t k = 0; k + 1 < n; ++k) {
    const double gap = offsets[k + 1] - offsets[k];
    lo = std::min(lo, gap);
    if (gap > hi) hi = gap, at = k;
  }
  const double mean = offsets.back() / double(n - 1);
  out.spacing = mean;
  out.count = int(n);
  // Scanners round positions to a few decimals; gaps within 1 % are one spacing.
  if (hi - lo > std::max(0.01, 0.01 * mean)) {
    out.uneven = true;
    out.spacing = lo;
    out.count = int(std::floor(offsets.back() / lo + 1e-6)) + 1;
    out.what = "gaps between planes are uneven: " + mm(lo) + " to " + mm(hi) +
               " (the largest after plane " + std::to_string(at + 1) + ")";
  }
  return out;
}

std::vector<float> resample_stack(std::vector<float> planes, size_t plane_size,
                                  const std::vector<double>& offsets, const StackSpacing& even) {
  if (!even.uneven) return planes;
  std::vector<float> out(plane_size * size_t(even.count));
  size_t below = 0;
  for (int k = 0; k < even.count; ++k) {
    const double z = k * even.spacing;
    while (below + 2 < offsets.size() && offsets[below + 1] <= z) ++below;
    const double z0 = offsets[below], z1 = offsets[below + 1];
    const float w = float(std::clamp((z - z0) / (z1 - z0), 0.0, 1.0));
    const float* a = planes.data() + plane_size * below;
    const float* b = a + plane_size;
    float* o = out.data() + plane_size * size_t(k);
    for (size_t i = 0; i < plane_size; ++i) o[i] = a[i] + w * (b[i] - a[i]);
  }
  return out;
}

}  // namespace vista
