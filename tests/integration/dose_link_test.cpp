// The NIU dose link end to end over loopback TCP: vista-dosed's server and the renderer's
// link client, revisions complete and exact, edits recomputed, bad peers dropped without
// harming good ones, the last good dose kept across an engine restart.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <chrono>
#include <filesystem>
#include <limits>
#include <thread>

#include "core/error.h"
#include "firmware-host/dose_link/dose_link_client.h"
#include "firmware-host/dose_link/dose_server.h"
#include "io/beam_model_file.h"
#include "io/niu/igtl_messages.h"
#include "sim/dose/photon_beam_model.h"

namespace vista {
namespace {

const std::filesystem::path kMachine =
    std::filesystem::path(VISTA_SOURCE_DIR) / "sim/dose/machines/elekta_6mv.toml";

// A 24 cm water cube in air on a 6 mm CT; the dose on an 8 mm grid: 31^3 voxels.
ScalarVolume water_cube() {
  ScalarVolume v;
  const int n = 51;
  v.geometry.dims = glm::ivec3(n);
  v.geometry.spacing = glm::dvec3(6.0);
  v.geometry.origin = glm::dvec3(-150.0);
  std::vector<float> f(size_t(n) * n * n);
  size_t k = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const glm::dvec3 p = v.geometry.patient_from_index({x, y, z});
        f[k++] = glm::all(glm::lessThan(glm::abs(p), glm::dvec3(120.0))) ? 0.0f : -1000.0f;
      }
  v.voxels = std::move(f);
  return v;
}

GridGeometry dose_grid() {
  GridGeometry g;
  g.dims = glm::ivec3(31);
  g.spacing = glm::dvec3(8.0);
  g.origin = glm::dvec3(-120.0);
  return g;
}

std::vector<Beam> two_beams() {
  Beam a = square_field(100.0), b = square_field(60.0);
  a.gantry_deg = 0.0, a.weight = 100.0;
  b.gantry_deg = 90.0, b.weight = 50.0;
  return {a, b};
}

DoseEngineSettings engine_settings() {
  DoseEngineSettings s;
  s.threads = 2;
  return s;
}

std::unique_ptr<DoseEngine> make_engine() {
  return std::make_unique<DoseEngine>(read_beam_model(kMachine), water_cube(), dose_grid(),
                                      engine_settings());
}

DoseServerSettings server_settings(uint16_t port = 0) {
  DoseServerSettings s;
  s.listen.port = port;
  s.slab_slices = 2;
  return s;
}

DoseLinkSettings link_to(uint16_t port, igtl::DoseVoxel voxel = igtl::DoseVoxel::f32,
                         uint16_t version = 2) {
  DoseLinkSettings s;
  s.engine.port = port;
  s.voxel = voxel;
  s.version = version;
  s.reconnect_ms = 50;
  return s;
}

// The same dose computed by an engine of our own, for comparison.
std::vector<float> reference_dose(const std::vector<Beam>& beams) {
  DoseEngine e(read_beam_model(kMachine), water_cube(), dose_grid(), engine_settings());
  e.set_beams(beams);
  return e.total();
}

float max_difference(const RenderVolume& v, const std::vector<float>& ref) {
  float worst = 0.0f;
  const std::vector<float> got = v.linear();
  for (size_t n = 0; n < ref.size(); ++n) worst = std::max(worst, std::abs(got[n] - ref[n]));
  return worst;
}

template <typename Pred>
bool eventually(Pred p, int timeout_ms = 10000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < end) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return p();
}

TEST(DoseLink, ARevisionArrivesCompleteAndExactInFloat) {
  DoseServer server(make_engine(), two_beams(), server_settings());
  server.start();
  DoseLinkClient client(link_to(server.port()));
  client.start();
  ASSERT_TRUE(client.wait_for_revisions(1, 20000));
  const DoseRevision* r = client.latest();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->info.revision, 1u);
  EXPECT_EQ(r->info.slices, 31);
  const GridGeometry& g = r->volume->geometry();
  EXPECT_EQ(g.dims, dose_grid().dims);
  EXPECT_NEAR(g.origin.x, -120.0, 1e-4);
  EXPECT_NEAR(g.spacing.z, 8.0, 1e-5);
  const std::vector<float> ref = reference_dose(two_beams());
  EXPECT_EQ(max_difference(*r->volume, ref), 0.0f);
  // The bricks were refreshed slab by slab: they equal a build over the whole grid.
  const BrickGrid whole = BrickGrid::build(ref.data(), g.dims);
  EXPECT_EQ(r->volume->bricks().lo, whole.lo);
  EXPECT_EQ(r->volume->bricks().hi, whole.hi);
  EXPECT_EQ(r->volume->max_value(), *std::max_element(ref.begin(), ref.end()));
  EXPECT_EQ(client.stats().bad_messages, 0u);
}

TEST(DoseLink, IntegerVoxelsStayWithinHalfAStepInBothProtocolVersions) {
  DoseServer server(make_engine(), two_beams(), server_settings());
  server.start();
  const std::vector<float> ref = reference_dose(two_beams());
  const float top = *std::max_element(ref.begin(), ref.end());
  for (uint16_t version : {uint16_t(1), uint16_t(2)})
    for (igtl::DoseVoxel v : {igtl::DoseVoxel::u8, igtl::DoseVoxel::u16}) {
      DoseLinkClient client(link_to(server.port(), v, version));
      client.start();
      ASSERT_TRUE(client.wait_for_revisions(1, 20000));
      const DoseRevision* r = client.latest();
      ASSERT_NE(r, nullptr);
      EXPECT_EQ(r->info.voxel, v);
      const float step = igtl::voxel_scale(v, top);
      EXPECT_FLOAT_EQ(r->info.scale, step);
      // Half a step, plus the float rounding of code x scale near the maximum.
      EXPECT_LE(max_difference(*r->volume, ref),
                0.5f * step + 4.0f * std::numeric_limits<float>::epsilon() * top)
          << igtl::voxel_name(v) << " version " << version;
      EXPECT_GT(max_difference(*r->volume, ref), 0.0f);  // quantised, not float in disguise
    }
}

TEST(DoseLink, ABeamEditComesBackAsTheRecomputedDose) {
  DoseServer server(make_engine(), two_beams(), server_settings());
  server.start();
  DoseLinkClient client(link_to(server.port()));
  client.start();
  ASSERT_TRUE(client.wait_for_revisions(1, 20000));
  std::vector<Beam> edited = two_beams();
  edited[1].gantry_deg = 270.0;
  edited[1].x2_mm = 80.0;
  igtl::BeamEdit e;
  e.edit_id = 5;
  e.beam_index = 1;
  e.beam = edited[1];
  ASSERT_TRUE(client.send_edit(e));
  ASSERT_TRUE(client.wait_for_revisions(2, 20000));
  const DoseRevision* r = client.latest();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->info.revision, 2u);
  EXPECT_EQ(r->info.edits, 5u);
  const std::vector<float> ref = reference_dose(edited);
  EXPECT_LE(max_difference(*r->volume, ref), 1e-5f * *std::max_element(ref.begin(), ref.end()));
  EXPECT_EQ(server.stats().edits_applied, 1u);
  // An edit of a beam the plan does not have is refused with a STATUS and changes nothing.
  e.beam_index = 7;
  e.edit_id = 6;
  ASSERT_TRUE(client.send_edit(e));
  EXPECT_TRUE(eventually([&] { return client.stats().edits_refused_by_engine == 1; }));
  EXPECT_EQ(server.stats().edits_refused, 1u);
  EXPECT_EQ(server.stats().revision, 2u);
}

net::Socket raw_peer(uint16_t port) {
  std::string why;
  net::Socket s = net::connect_tcp({"127.0.0.1", port}, 1000, &why);
  EXPECT_TRUE(s.valid()) << why;
  return s;
}

void send_all(const net::Socket& s, std::span<const uint8_t> bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const net::IoResult r = net::write_some(s, bytes.subspan(sent));
    if (r.status == net::Io::ok)
      sent += r.bytes;
    else if (r.status == net::Io::would_block)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    else
      return;
  }
}

// A version 2 HELLO asking for float voxels, as a raw peer sends it.
std::vector<uint8_t> hello_message(std::string_view device) {
  const std::string text = "voxel=f32";
  std::vector<uint8_t> m(igtl::message_size(2, igtl::status_content_size(text)));
  igtl::write_status_message(m, 2, device, igtl::kStatusOk, 0, "HELLO", text);
  return m;
}

bool peer_closed(const net::Socket& s, int timeout_ms) {
  pollfd p{s.fd(), POLLIN, 0};
  uint8_t sink[65536];
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < end) {
    if (poll(&p, 1, 50) > 0) {
      const net::IoResult r = net::read_some(s, sink);
      if (r.status == net::Io::closed || r.status == net::Io::error) return true;
    }
  }
  return false;
}

// Partial publication: the test is the engine, sending one slice at a time and waiting for the
// client to publish each; every partial revision must be the previous revision with this one's
// slices so far, and the complete one this revision exactly.
TEST(DoseLink, PartialRevisionsShowSlicesAsTheyArriveOverThePreviousDose) {
  net::Socket listener = net::listen_tcp({"127.0.0.1", 0});
  const uint16_t port = net::local_port(listener);
  DoseLinkSettings ls = link_to(port);
  ls.publish_partial = true;
  ls.partial_interval_ms = 0;  // after every slab
  DoseLinkClient client(ls);
  client.start();
  net::Socket peer;
  ASSERT_TRUE(eventually([&] {
    std::string who;
    peer = net::accept_tcp(listener, &who);
    return peer.valid();
  }));
  const GridGeometry g = dose_grid();
  const size_t plane = size_t(g.dims.x) * size_t(g.dims.y), n = plane * size_t(g.dims.z);
  std::vector<float> first(n), second(n);
  for (size_t i = 0; i < n; ++i) first[i] = float(i % 97), second[i] = float(1000 + i % 89);
  uint64_t seen = 0;
  int partials = 0, wrong = 0;
  auto send = [&](std::string_view type, uint32_t id, size_t content, auto fill) {
    std::vector<uint8_t> m(igtl::message_size(2, content));
    fill(std::span<uint8_t>(m).subspan(igtl::content_offset(2)));
    igtl::seal_message(m, 2, type, "test-engine", 0, id);
    send_all(peer, m);
  };
  auto revision = [&](uint32_t id, const std::vector<float>& dose,
                      const std::vector<float>& before) {
    igtl::RevisionInfo info;
    info.revision = id;
    info.slices = g.dims.z;
    const std::string text = igtl::format_revision(info);
    send("STATUS", id, igtl::status_content_size(text), [&](std::span<uint8_t> c) {
      igtl::encode_status(igtl::kStatusOk, id, "DOSE_BEGIN", text, c);
    });
    for (int k = 0; k < g.dims.z; ++k) {
      send("IMAGE", id, igtl::dose_slab_content_size(g, 1, igtl::DoseVoxel::f32),
           [&](std::span<uint8_t> c) {
             igtl::encode_dose_slab(g, dose.data(), k, 1, igtl::DoseVoxel::f32, 1.0f, c);
           });
      const DoseRevision* r = nullptr;
      ASSERT_TRUE(eventually([&] {
        r = client.latest();
        return r && r->publication > seen;
      })) << "slice "
          << k << " of revision " << id << " was not published";
      seen = r->publication;
      EXPECT_EQ(r->info.revision, id);
      EXPECT_EQ(r->slices_received, k + 1);
      EXPECT_EQ(r->partial, k + 1 < g.dims.z);
      const std::vector<float> v = r->volume->linear();
      const size_t split = size_t(k + 1) * plane;
      for (size_t i = 0; i < n; ++i) wrong += v[i] != (i < split ? dose[i] : before[i]);
      partials += r->partial;
    }
  };
  revision(1, first, std::vector<float>(n, 0.0f));
  revision(2, second, first);
  EXPECT_EQ(partials, 2 * (g.dims.z - 1));
  EXPECT_EQ(wrong, 0) << "partial revisions mixed in the wrong slices";
  // The count follows the publication (the back slot is carried forward in between), so wait.
  EXPECT_TRUE(client.wait_for_revisions(2, 5000));
  EXPECT_EQ(client.stats().revisions, 2u);
  const DoseRevision* r = client.latest();
  ASSERT_NE(r, nullptr);
  // The bricks of what is shown were refreshed with the slices: they match a fresh build.
  const BrickGrid whole = BrickGrid::build(second.data(), g.dims);
  EXPECT_EQ(r->volume->bricks().hi, whole.hi);
  EXPECT_EQ(r->volume->max_value(), 1088.0f);
}

TEST(DoseLink, CoarseFirstPublishesAQuickLookThenTheFullDose) {
  GridGeometry coarse_grid = dose_grid();
  coarse_grid.dims = glm::ivec3(16);
  coarse_grid.spacing = glm::dvec3(16.0);
  DoseEngineSettings cs = engine_settings();
  cs.bev_ray_spacing_mm = 4.4;
  DoseServer server(
      make_engine(), two_beams(), server_settings(),
      std::make_unique<DoseEngine>(read_beam_model(kMachine), water_cube(), coarse_grid, cs));
  server.start();
  DoseLinkClient client(link_to(server.port()));
  client.start();
  ASSERT_TRUE(client.wait_for_revisions(1, 20000));
  EXPECT_FALSE(client.latest()->info.coarse);  // revision 1 is the full dose
  std::vector<Beam> edited = two_beams();
  edited[0].gantry_deg = 20.0;
  igtl::BeamEdit e;
  e.edit_id = 3;
  e.beam = edited[0];
  ASSERT_TRUE(client.send_edit(e));
  // Both passes arrive, coarse (revision 2, the 16^3 grid) before full (revision 3).
  ASSERT_TRUE(client.wait_for_revisions(3, 20000));
  const DoseRevision* r = client.latest();
  EXPECT_EQ(r->info.revision, 3u);
  EXPECT_FALSE(r->info.coarse);
  EXPECT_EQ(r->volume->geometry().dims, glm::ivec3(31));
  EXPECT_EQ(max_difference(*r->volume, reference_dose(edited)), 0.0f);
  EXPECT_EQ(server.stats().revision, 3u);
}

TEST(DoseLink, MalformedPeersAreDroppedAndGoodOnesServed) {
  DoseServer server(make_engine(), two_beams(), server_settings());
  server.start();
  DoseLinkClient good(link_to(server.port()));
  good.start();
  ASSERT_TRUE(good.wait_for_revisions(1, 20000));

  // Garbage where a header should be: bad version.
  net::Socket junk = raw_peer(server.port());
  std::vector<uint8_t> garbage(200, 0xAB);
  send_all(junk, garbage);
  EXPECT_TRUE(peer_closed(junk, 5000));
  // A good header over a corrupted body: CRC mismatch.
  net::Socket corrupt = raw_peer(server.port());
  std::vector<uint8_t> m = hello_message("bad");
  m.back() ^= 0x40;
  send_all(corrupt, m);
  EXPECT_TRUE(peer_closed(corrupt, 5000));
  // A header announcing a body far beyond what the engine accepts from a peer.
  net::Socket huge = raw_peer(server.port());
  igtl::Header h;
  igtl::set_text(h.type, "VISTA_BEAM");
  h.body_size = 100 << 20;
  std::array<uint8_t, igtl::kHeaderSize> hb;
  igtl::encode_header(h, hb);
  send_all(huge, hb);
  EXPECT_TRUE(peer_closed(huge, 5000));
  EXPECT_TRUE(eventually([&] { return server.stats().bad_messages >= 3; }));

  // The good client was not disturbed: an edit still comes back.
  igtl::BeamEdit e;
  e.edit_id = 1;
  e.beam = two_beams()[0];
  e.beam.weight = 200.0;  // a weight change: a new sum, no beam recomputed
  ASSERT_TRUE(good.send_edit(e));
  ASSERT_TRUE(good.wait_for_revisions(2, 20000));
  EXPECT_EQ(good.stats().dropped_connections, 0u);
}

TEST(DoseLink, ASlowReaderSkipsRevisionsAndNeverStallsOthers) {
  DoseServerSettings s = server_settings();
  s.stall_timeout_ms = 500;
  s.send_buffer_bytes = 16384;
  DoseServer server(make_engine(), two_beams(), s);
  server.start();
  // A peer with a tiny receive window that says hello and then reads nothing.
  net::Socket slow(socket(AF_INET, SOCK_STREAM, 0));
  const int small = 4096;
  setsockopt(slow.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(server.port());
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(slow.fd(), reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  send_all(slow, hello_message("slow"));

  DoseLinkClient fast(link_to(server.port()));
  fast.start();
  for (uint32_t k = 1; k <= 4; ++k) {
    ASSERT_TRUE(fast.wait_for_revisions(k, 20000)) << k;
    igtl::BeamEdit e;
    e.edit_id = k;
    e.beam = two_beams()[0];
    e.beam.x2_mm = 50.0 + 5.0 * k;
    ASSERT_TRUE(fast.send_edit(e));
  }
  ASSERT_TRUE(fast.wait_for_revisions(5, 20000));
  // The slow peer is dropped once it has taken nothing for the stall timeout.
  EXPECT_TRUE(eventually([&] { return server.stats().clients_dropped >= 1; }));
}

TEST(DoseLink, ASlowWriterIsDroppedMidMessage) {
  DoseServerSettings s = server_settings();
  s.stall_timeout_ms = 300;
  DoseServer server(make_engine(), two_beams(), s);
  server.start();
  // A valid header announcing a 1000-byte body, then 10 bytes of it, then silence.
  net::Socket slow = raw_peer(server.port());
  igtl::Header h;
  igtl::set_text(h.type, "VISTA_BEAM");
  h.body_size = 1000;
  std::vector<uint8_t> bytes(igtl::kHeaderSize + 10, 0);
  igtl::encode_header(h, std::span(bytes).first<igtl::kHeaderSize>());
  send_all(slow, bytes);
  EXPECT_TRUE(peer_closed(slow, 5000));
  EXPECT_EQ(server.stats().clients_dropped, 1u);
  EXPECT_EQ(server.stats().bad_messages, 1u);
}

TEST(DoseLink, TheLastGoodDoseSurvivesAnEngineRestart) {
  auto server = std::make_unique<DoseServer>(make_engine(), two_beams(), server_settings());
  const uint16_t port = server->port();
  server->start();
  DoseLinkClient client(link_to(port));
  client.start();
  ASSERT_TRUE(client.wait_for_revisions(1, 20000));
  const float before = client.latest()->volume->max_value();
  server.reset();  // the engine goes away
  EXPECT_TRUE(eventually([&] { return !client.stats().connected; }));
  const DoseRevision* kept = client.latest();
  ASSERT_NE(kept, nullptr);
  EXPECT_EQ(kept->volume->max_value(), before);
  // It comes back on the same port with another plan; the client reconnects by itself.
  std::vector<Beam> other = two_beams();
  other[0].weight = 300.0;
  server = std::make_unique<DoseServer>(make_engine(), other, server_settings(port));
  server->start();
  ASSERT_TRUE(client.wait_for_revisions(2, 20000));
  EXPECT_GE(client.stats().connects, 2u);
  EXPECT_EQ(max_difference(*client.latest()->volume, reference_dose(other)), 0.0f);
}

TEST(DoseLink, ListeningBeyondLoopbackMustBeAskedFor) {
  DoseServerSettings s = server_settings();
  s.listen.host = "0.0.0.0";
  EXPECT_THROW(DoseServer(make_engine(), two_beams(), s), InputError);
  s.allow_remote = true;
  EXPECT_NO_THROW(DoseServer(make_engine(), two_beams(), s));
}

}  // namespace
}  // namespace vista
