// Machine file reading and writing with toml++.
#include "io/beam_model_file.h"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace vista {

PhotonBeamParameters read_beam_model(const std::filesystem::path& path) {
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(path.string() + ":" + std::to_string(e.source().begin.line),
                     std::string(e.description()));
  }
  PhotonBeamParameters m;
  auto number = [&](const char* key) {
    const toml::node* n = t.get(key);
    if (!n) throw InputError(path.string(), "machine file lacks '" + std::string(key) + "'");
    const auto v = n->value<double>();
    if (!v || !std::isfinite(*v))
      throw InputError(path.string() + ":" + std::to_string(n->source().begin.line),
                       "'" + std::string(key) + "' must be a finite number");
    return *v;
  };
  for (const auto& f : PhotonBeamParameters::kFields) m.*(f.member) = number(f.name);
  if (const auto s = t["commissioned_from"].value<std::string>()) m.commissioned_from = *s;
  if (!(m.gy_per_mu > 0.0) || !(m.buildup_mm > 0.0) || !(m.scatter_buildup_mm > 0.0) ||
      !(m.scatter_sigma_near_mm > 0.0) || !(m.scatter_sigma_far_mm > 0.0))
    throw InputError(path.string(), "machine file has non-positive widths or calibration");
  return m;
}

void write_beam_model(const std::filesystem::path& path, const PhotonBeamParameters& m) {
  std::ostringstream o;
  o.precision(10);
  o << "# Photon beam model parameters (sim/dose/photon_beam_model.h), written by commissioning.\n";
  o << "commissioned_from = \"" << m.commissioned_from << "\"\n";
  for (const auto& f : PhotonBeamParameters::kFields) o << f.name << " = " << m.*(f.member) << "\n";
  std::ofstream f(path);
  if (!f) throw InputError(path.string(), "cannot write the machine file");
  f << o.str();
}

}  // namespace vista
