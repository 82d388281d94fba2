// Starting or reaching the dose engine for a scene and taking its first complete revision.
#include "firmware-host/session/streamed_dose.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "firmware-host/dose_link/dose_link_client.h"
#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/session/dose_inputs.h"
#include "io/beam_model_file.h"

namespace vista {

std::unique_ptr<DoseServer> start_dose_engine(const DoseDescription& d, const RenderVolume* anatomy,
                                              double hu_offset, const std::vector<Beam>& beams,
                                              const std::function<void(const std::string&)>& say,
                                              uint16_t port) {
  try {
    if (!anatomy) throw InputError(d.where, "the dose engine needs an [anatomy] CT");
    if (beams.empty()) throw InputError(d.where, "the dose engine needs beams");
    ScalarVolume ct;
    ct.geometry = anatomy->geometry();
    std::vector<float> hu = anatomy->linear();
    for (float& v : hu) v -= float(hu_offset);
    ct.voxels = std::move(hu);
    DoseEngineSettings es;
    es.effects = {d.heterogeneity, d.scatter, d.inverse_square};
    const GridGeometry grid = dose_grid_over(ct.geometry, d.spacing_mm);
    say("dose: starting the dose engine on loopback (" + std::to_string(beams.size()) +
        " beams, grid " + std::to_string(grid.dims.x) + " x " + std::to_string(grid.dims.y) +
        " x " + std::to_string(grid.dims.z) + ")");
    DoseServerSettings ss;
    ss.listen = {"127.0.0.1", port};
    ss.log = [say](const std::string& m) { say("dose engine: " + m); };
    auto server = std::make_unique<DoseServer>(
        std::make_unique<DoseEngine>(
            read_beam_model(d.machine.empty() ? default_machine_path() : d.machine), ct, grid, es),
        beams, ss);
    server->start();
    return server;
  } catch (const InputError& e) {
    throw InputError(d.where, e.message());
  }
}

std::unique_ptr<RenderVolume> streamed_dose(const DoseDescription& d, const RenderVolume* anatomy,
                                            double hu_offset, const std::vector<Beam>& beams,
                                            const std::function<void(const std::string&)>& say,
                                            std::string* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<DoseServer> server;
  DoseLinkSettings link;
  link.voxel = *igtl::parse_voxel(d.voxel);
  link.log = [&](const std::string& m) { say("dose link: " + m); };
  if (d.source == DoseDescription::Source::engine) {
    server = start_dose_engine(d, anatomy, hu_offset, beams, say);
    link.engine = {"127.0.0.1", server->port()};
  } else {
    try {
      link.engine = net::parse_endpoint(d.address, d.where + ": address");
    } catch (const InputError& e) {
      throw InputError(d.where, e.message());
    }
  }
  DoseLinkClient client(link);
  client.start();
  if (!client.wait_for_revisions(1, int(d.wait_s * 1000)))
    throw InputError(d.where, "no complete dose revision from " + link.engine.text() + " within " +
                                  std::to_string(int(d.wait_s)) + " s");
  const DoseRevision* r = client.latest();
  auto out = std::make_unique<RenderVolume>(*r->volume);
  const DoseLinkStats& st = client.stats();
  char line[256];
  std::snprintf(
      line, sizeof line,
      "dose: revision %u streamed from %s as %s voxels: %llu slabs, %.2f MB, engine %.0f "
      "ms, %.0f ms in all",
      r->info.revision, link.engine.text().c_str(), igtl::voxel_name(r->info.voxel),
      static_cast<unsigned long long>(st.slabs.load()), double(st.bytes.load()) / 1e6,
      r->info.compute_ms,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  if (summary) *summary = line;
  client.stop();
  if (server) server->stop();
  return out;
}

}  // namespace vista
