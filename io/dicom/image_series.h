// DICOM image series (CT, MR, PET): slice headers, geometric sorting, and the voxel volume.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/grid_geometry.h"
#include "core/scalar_volume.h"
#include "io/sample_decoding.h"

namespace vista {

class DicomFile;

// What one image file says about its place and its pixels; no pixel data.
struct ImageSliceHeader {
  std::filesystem::path path;
  std::string modality, sop_instance_uid, series_uid, study_uid, frame_of_reference_uid;
  std::string series_description;
  int series_number = 0, instance_number = 0;
  glm::dvec3 position{0.0};              // ImagePositionPatient: centre of pixel (0,0)
  glm::dvec3 row_direction{1, 0, 0};     // increasing column index (i)
  glm::dvec3 column_direction{0, 1, 0};  // increasing row index (j)
  int rows = 0, columns = 0;
  double row_spacing = 0.0, column_spacing = 0.0;  // PixelSpacing: between rows, between columns
  double slice_thickness = 0.0;
  int bits_allocated = 0, bits_stored = 0, high_bit = 0;
  bool is_signed = false;
  double rescale_slope = 1.0, rescale_intercept = 0.0;
  double gantry_tilt_deg = 0.0;
  std::string rescale_type;

  glm::dvec3 normal() const { return glm::cross(row_direction, column_direction); }
};

// Reads and checks the header attributes an image series needs; InputError names the file
// and the attribute that is missing or wrong.
ImageSliceHeader read_image_header(const DicomFile& file);

enum class UnevenSpacing { refuse, resample };

struct ImageSeries {
  std::string series_uid, frame_of_reference_uid, modality, description;
  std::vector<ImageSliceHeader> slices;  // sorted along the slice normal
  std::vector<double> slice_offsets_mm;  // each slice's distance from the first, along the stack
  GridGeometry geometry;                 // the volume as loaded (after resampling, if any)
  bool uneven = false;                   // slice gaps differ; the volume is resampled
  bool oblique = false;                  // image axes not along patient axes
  bool sheared = false;                  // slices step off the normal (gantry tilt)
  double gantry_tilt_deg = 0.0;
  std::vector<std::string> notes;  // what a user should know (tilt, resampling, ...)
};

// Sorts the headers of one series along the slice normal (from ImagePositionPatient and
// ImageOrientationPatient, never by file name or instance number) and derives the volume's
// placement. Throws InputError for mixed series, differing orientation or size, duplicate
// positions, or uneven spacing when `uneven` is refuse.
ImageSeries arrange_series(std::vector<ImageSliceHeader> headers,
                           UnevenSpacing uneven = UnevenSpacing::refuse);

using LoadProgress = std::function<void(int done, int total)>;

// Reads every slice's pixels, rescaled (CT: to Hounsfield units), onto series.geometry;
// slices at uneven gaps are interpolated linearly along the stack.
ScalarVolume load_series_voxels(const ImageSeries& series, const LoadProgress& progress = {});

// Raw stored pixel values of one frame, decoded per bits allocated/stored and sign, then
// rescaled: value = raw * slope + intercept. Exposed for RT Dose, which stores frames alike.
void decode_pixels(const uint8_t* bytes, size_t count, int bits_allocated, int bits_stored,
                   bool is_signed, double slope, double intercept, float* out);

// The spacing of a stack of planes at `offsets` (ascending from 0, mm): even, or uneven and
// then to be resampled at the smallest gap so no acquired detail is lost. `what` says how
// uneven. A single plane gets `single_thickness`.
struct StackSpacing {
  double spacing = 1.0;
  int count = 1;  // planes after resampling
  bool uneven = false;
  std::string what;
};
StackSpacing stack_spacing(const std::vector<double>& offsets, double single_thickness);

// Planes at `offsets` interpolated linearly onto the even spacing; unchanged when even.
std::vector<float> resample_stack(std::vector<float> planes, size_t plane_size,
                                  const std::vector<double>& offsets, const StackSpacing& even);

}  // namespace vista
