// `vista-dosed`: the steerable dose engine as a server on the NIU link (OpenIGTLink over TCP).
#include <CLI/CLI.hpp>

#include <signal.h>

#include <cstdio>

#include "core/error.h"
#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/session/dose_inputs.h"
#include "io/beam_model_file.h"

int main(int argc, char** argv) {
  using namespace vista;
  CLI::App app{"vista-dosed: the dose engine serving dose slices over the NIU link"};
  std::string listen = "127.0.0.1:18944";
  std::vector<std::string> machine_files;
  DoseInputRequest request;
  request.every_control_point = false;
  double spacing = 3.0;
  int threads = 0, slab = 1;
  bool no_heterogeneity = false, no_scatter = false, no_inverse_square = false,
       coarse_first = false;
  app.add_option("--listen", listen,
                 "ADDR:PORT to listen on (default 127.0.0.1:18944; port 0 picks a free one). "
                 "An address other than loopback must be given here explicitly");
  app.add_option("--ct", request.ct, "DICOM CT series directory (default: the demo phantom)");
  app.add_option("--plan", request.plan,
                 "RT Plan: its beams at their first control points (default with --ct: three "
                 "10 x 10 cm fields at the CT centre)");
  app.add_option("--scene", request.scene, "a scene file: its anatomy and beams");
  app.add_option("--machine", machine_files,
                 "machine file, one per energy, repeatable (default: the commissioned 6 MV)");
  app.add_option("--spacing", spacing, "dose grid spacing, mm")->check(CLI::Range(0.5, 20.0));
  app.add_option("--threads", threads, "engine threads (0: all cores)")->check(CLI::Range(0, 256));
  app.add_option("--slab", slab, "slices per IMAGE message")->check(CLI::Range(1, 4096));
  app.add_flag("--no-heterogeneity", no_heterogeneity, "water everywhere (no CT density tracing)");
  app.add_flag("--no-scatter", no_scatter, "primary dose only");
  app.add_flag("--no-inverse-square", no_inverse_square, "no inverse-square falloff");
  app.add_flag("--coarse-first", coarse_first,
               "publish each edit first on a grid of twice the spacing, then the full grid");
  CLI11_PARSE(app, argc, argv);
  try {
    DoseServerSettings s;
    s.listen = net::parse_endpoint(listen, "--listen");
    s.allow_remote = app.count("--listen") > 0;  // asked for explicitly
    s.slab_slices = slab;
    s.log = stderr_log("vista-dosed");
    DoseInputs in = load_dose_inputs(request);
    const GridGeometry grid = dose_grid_over(in.ct.geometry, spacing);
    DoseEngineSettings es;
    es.threads = threads;
    es.effects.heterogeneity = !no_heterogeneity;
    es.effects.scatter = !no_scatter;
    es.effects.inverse_square = !no_inverse_square;
    std::fprintf(stderr, "vista-dosed: %s; %zu beams; dose grid %d x %d x %d at %.3g mm\n",
                 in.description.c_str(), in.beams.size(), grid.dims.x, grid.dims.y, grid.dims.z,
                 spacing);
    std::vector<Beam> beams;
    for (auto& b : in.beams) {
      b.beam.weight = b.mu;
      beams.push_back(b.beam);
    }
    // Signals are taken by sigwait below, not by whichever thread they land on.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    const std::vector<PhotonBeamParameters> model = read_machines(machine_files);
    std::unique_ptr<DoseEngine> coarse;
    if (coarse_first) {
      DoseEngineSettings cs = es;
      cs.bev_ray_spacing_mm = 2 * es.bev_ray_spacing_mm;
      cs.bev_step_mm = 2 * es.bev_step_mm;
      coarse = std::make_unique<DoseEngine>(model, in.ct,
                                            dose_grid_over(in.ct.geometry, 2 * spacing), cs);
    }
    DoseServer server(std::make_unique<DoseEngine>(model, in.ct, grid, es), beams, std::move(s),
                      std::move(coarse));
    server.start();
    std::printf("vista-dosed: listening on %s:%u, revision %u ready\n",
                net::parse_endpoint(listen, "--listen").host.c_str(), server.port(),
                server.stats().revision.load());
    std::fflush(stdout);
    int sig = 0;
    sigwait(&stop_signals, &sig);
    server.stop();
    const DoseServerStats& st = server.stats();
    std::printf(
        "vista-dosed: stopped; %u revisions, %llu edits applied, %llu refused, %llu peers\n",
        st.revision.load(), static_cast<unsigned long long>(st.edits_applied.load()),
        static_cast<unsigned long long>(st.edits_refused.load()),
        static_cast<unsigned long long>(st.clients_accepted.load()));
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "vista-dosed: %s\n", e.what());
    return 1;
  }
}
