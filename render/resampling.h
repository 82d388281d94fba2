// Resampling of a frame's lattice of ray samples to the full-resolution image (the splat
// processors' filters of VISTAnet section 3).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string_view>
#include <vector>

#include "core/image.h"
#include "render/sample_lattice.h"

namespace vista {

enum class ResamplingFilter : uint8_t {
  box,                  // nearest sample; reproduces constants
  bilinear,             // tent; interpolates, reproduces linear images
  biquadratic,          // quadratic B-spline; smooths (does not interpolate), reproduces linear
  piecewise_quadratic,  // Dodgson's interpolating quadratic; reproduces linear
  bicubic,              // Catmull-Rom; interpolates, reproduces quadratic images
};

// Parses "box", "bilinear", ...; throws InputError naming the choices otherwise.
ResamplingFilter parse_resampling_filter(std::string_view name);
const char* resampling_filter_name(ResamplingFilter f);

// Weight of a sample at signed distance d (in sample spacings) from the output position.
double resampling_weight(ResamplingFilter f, double d);

// Rebuilds image (sized to the lattice's image) from the lattice points at `spacing`, by a
// separable 4-tap convolution. Past the lattice's edge, samples are extended linearly, so the
// filters that reproduce linear images do so up to the border. At spacing 1 the image is the
// samples. `scratch` is reused between frames.
void resample(const SampleLattice& lattice, int spacing, ResamplingFilter filter, ColorImage& image,
              std::vector<glm::vec4>& scratch);

// Rows [y0, y1) of the image (clipped to it) from a lattice sampled at spacing 1: the samples
// themselves.
void copy_sample_rows(const SampleLattice& lattice, ColorImage& image, int y0, int y1);

// The same shared among workers: every part of pass 0, then every part of pass 1. The image
// must already have the lattice's image size, and scratch at least image width x lattice
// rows at `spacing`.
void resample_part(const SampleLattice& lattice, int spacing, ResamplingFilter filter,
                   ColorImage& image, std::vector<glm::vec4>& scratch, int pass, int part,
                   int parts);

}  // namespace vista
