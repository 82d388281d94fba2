// Scene choice, references, error measures and plots for the benchmarks.
#include "bench/bench_support.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "firmware-host/session/builtin_scenes.h"
#include "io/data_directory.h"
#include "io/scene_file.h"
#include "render/resolve.h"
#include "render/simd_minmax.h"

namespace vista::bench {

LoadedScene load_bench_scene(RenderMode mode, std::string* name) {
  SceneDescription d;
  const std::filesystem::path cthead =
      std::filesystem::path(VISTA_SOURCE_DIR) / "scenes/cthead.toml";
  const auto data = find_data_directory(VISTA_SOURCE_DIR);
  if (data && std::filesystem::exists(*data / "ct/cthead")) {
    d = read_scene_file(cthead);
    if (name) *name = "CThead 256x256x113";
  } else {
    d = parse_scene(builtin_scene("demo"), "demo.toml");
    if (name) *name = "built-in demo phantom (CThead data not found)";
  }
  d.mode = mode;
  if (mode == RenderMode::dvr || mode == RenderMode::dvr_shaded) d.cut_plane.reset();
  return load_scene(d);
}

ColorImage supersampled(const LoadedScene& scene, const Camera& camera, int factor,
                        FrameRenderer& renderer) {
  Camera fine = camera;
  fine.width = camera.width * factor;
  fine.height = camera.height * factor;
  Frame frame;
  renderer.render(scene.render, fine, FrameSettings::every_pixel(), frame);
  ColorImage out;
  out.resize(camera.width, camera.height);
  const float w = 1.0f / float(factor * factor);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      glm::vec4 sum(0.0f);
      for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i) sum += frame.image.at(x * factor + i, y * factor + j);
      out.at(x, y) = sum * w;
    }
  return out;
}

ImageError image_error(const ColorImage& image, const ColorImage& reference,
                       const glm::vec3& background) {
  const RgbImage a = resolve(image, background), b = resolve(reference, background);
  double se = 0.0, worst = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = double(a.rgb[i]) - double(b.rgb[i]);
    se += d * d;
    worst = std::max(worst, std::abs(d));
  }
  const double mse = se / double(a.rgb.size());
  return {mse == 0.0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse), worst};
}

void write_error_time_svg(const std::string& path, const std::string& title,
                          const std::vector<PlotSeries>& series) {
  const double W = 640, H = 400, L = 70, R = 20, T = 40, B = 50;
  double tmin = INFINITY, tmax = -INFINITY, pmin = INFINITY, pmax = -INFINITY;
  for (const auto& s : series)
    for (size_t i = 0; i < s.ms.size(); ++i) {
      tmin = std::min(tmin, s.ms[i]);
      tmax = std::max(tmax, s.ms[i]);
      pmin = std::min(pmin, s.psnr[i]);
      pmax = std::max(pmax, s.psnr[i]);
    }
  if (!(tmax > tmin)) tmax = tmin * 2.0 + 1.0;
  if (!(pmax > pmin)) pmax = pmin + 1.0;
  const double lt0 = std::log10(tmin) - 0.05, lt1 = std::log10(tmax) + 0.05;
  pmin = std::floor(pmin / 5.0) * 5.0;
  pmax = std::ceil(pmax / 5.0) * 5.0;
  auto X = [&](double ms) { return L + (std::log10(ms) - lt0) / (lt1 - lt0) * (W - L - R); };
  auto Y = [&](double p) { return T + (pmax - p) / (pmax - pmin) * (H - T - B); };
  static const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
       "fill='white'/>\n<text x='"
    << W / 2 << "' y='22' text-anchor='middle' font-size='15'>" << title << "</text>\n";
  o << "<line x1='" << L << "' y1='" << H - B << "' x2='" << W - R << "' y2='" << H - B
    << "' stroke='black'/>\n<line x1='" << L << "' y1='" << T << "' x2='" << L << "' y2='" << H - B
    << "' stroke='black'/>\n";
  for (double p = pmin; p <= pmax + 1e-9; p += 5.0)
    o << "<text x='" << L - 6 << "' y='" << Y(p) + 4 << "' text-anchor='end'>" << p
      << "</text><line x1='" << L << "' y1='" << Y(p) << "' x2='" << W - R << "' y2='" << Y(p)
      << "' stroke='#ddd'/>\n";
  for (int e = int(std::floor(lt0)); e <= int(std::ceil(lt1)); ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double ms = m * std::pow(10.0, e);
      if (std::log10(ms) < lt0 || std::log10(ms) > lt1) continue;
      o << "<text x='" << X(ms) << "' y='" << H - B + 16 << "' text-anchor='middle'>" << ms
        << "</text><line x1='" << X(ms) << "' y1='" << T << "' x2='" << X(ms) << "' y2='" << H - B
        << "' stroke='#eee'/>\n";
    }
  o << "<text x='" << (L + W - R) / 2 << "' y='" << H - 12
    << "' text-anchor='middle'>frame time (ms, log scale)</text>\n<text x='16' y='"
    << (T + H - B) / 2 << "' transform='rotate(-90 16 " << (T + H - B) / 2
    << ")' text-anchor='middle'>PSNR against the reference (dB)</text>\n";
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const char* c = kColours[k % 5];
    o << "<polyline fill='none' stroke='" << c << "' stroke-width='2' points='";
    for (size_t i = 0; i < s.ms.size(); ++i) o << X(s.ms[i]) << "," << Y(s.psnr[i]) << " ";
    o << "'/>\n";
    for (size_t i = 0; i < s.ms.size(); ++i) {
      o << "<circle cx='" << X(s.ms[i]) << "' cy='" << Y(s.psnr[i]) << "' r='4' fill='" << c
        << "'/>\n";
      if (i < s.point_labels.size())
        o << "<text x='" << X(s.ms[i]) + 6 << "' y='" << Y(s.psnr[i]) - 6 << "' fill='" << c << "'>"
          << s.point_labels[i] << "</text>\n";
    }
    o << "<text x='" << W - R - 4 << "' y='" << T + 16 + 16 * double(k)
      << "' text-anchor='end' fill='" << c << "'>" << s.label << "</text>\n";
  }
  o << "</svg>\n";
  std::ofstream(path) << o.str();
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::to_string(std::thread::hardware_concurrency()) + " hardware threads of " + cpu +
         ", SIMD dispatch " + simd_target();
}

}  // namespace vista::bench
