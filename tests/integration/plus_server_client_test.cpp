// The PlusServer source against Vista's own replay of a recording (the path `vista plus-replay`
// and a scene with a plus source take): a sweep stored upside down and mirrored (UN) is sent as
// MF frames, with the pose embedded or as tool TRANSFORMs, and reconstructs as the recording does
// offline; a stream that turns to garbage is dropped, what arrived before stays, and the client
// reconnects.
#include <gtest/gtest.h>

#include <thread>

#include "core/monotonic_clock.h"
#include "firmware-host/recon/live_reconstruction.h"
#include "firmware-host/recon/plus_replay_server.h"
#include "firmware-host/recon/plus_server_client.h"
#include "io/niu/igtl_image.h"
#include "io/niu/igtl_messages.h"
#include "tests/support/sweep_setup.h"
#include "tests/support/volume_difference.h"

namespace vista {
namespace {

// The synthetic sweep stored as a UN probe writes it: each frame turned half round.
test::Sweep upside_down_sweep() {
  test::Sweep w = test::make_sweep(0.0, false, 41, 0.04);
  PlusSequence& s = w.sequence;
  const size_t n = size_t(s.width) * size_t(s.height);
  for (size_t k = 0; k < s.frames.size(); ++k)
    std::reverse(s.pixels.begin() + std::ptrdiff_t(k * n),
                 s.pixels.begin() + std::ptrdiff_t((k + 1) * n));
  s.image_orientation = "UN";
  return w;
}

bool wait_for(const std::function<bool()>& done, int timeout_ms) {
  const int64_t end = monotonic_ns() + int64_t(timeout_ms) * 1'000'000;
  while (monotonic_ns() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

void replay_reconstructs_as_recorded(bool embedded) {
  const UltrasoundSetup recorded =
      test::sweep_setup(upside_down_sweep(), "vista_plus_replay", "upside_down");
  const UltrasoundSetup from_network = test::as_plus_source(recorded);

  PlusReplaySettings rs;
  rs.listen.port = 0;
  rs.embedded_pose = embedded;
  rs.version = embedded ? 1 : 2;  // both header versions
  PlusReplayServer server(recorded, rs);
  PlusServerSettings cs;
  cs.server.port = server.port();
  cs.embedded_pose = embedded;
  rt::PoseHistory probe(1024, {200'000'000, 0}), reference(1024, {200'000'000, 0});
  PlusServerClient client(cs, &probe, &reference);
  LiveReconstruction live(from_network, client, probe, embedded ? nullptr : &reference, {}, true);
  server.start();
  client.start();
  live.start();
  const size_t n = recorded.sequence->frames.size();
  EXPECT_TRUE(wait_for([&] { return live.stats().frames.load() >= n && live.idle(); }, 20000));
  const UltrasoundGeneration* g = live.latest();
  live.stop();
  client.stop();
  server.stop();
  EXPECT_EQ(server.frames_sent(), n);
  EXPECT_EQ(client.stats().images.load(), n);
  EXPECT_EQ(client.stats().transforms.load(), embedded ? 0u : 2 * n);
  EXPECT_EQ(live.stats().pasted.load(), n);
  ASSERT_NE(g, nullptr);
  const std::unique_ptr<RenderVolume> offline = reconstruct_ultrasound(recorded);
  ASSERT_EQ(offline->geometry().dims, g->volume.geometry().dims);
  const test::VolumeDifference diff =
      test::volume_difference(*offline, g->volume, embedded ? "replay, embedded" : "replay, tools");
  EXPECT_GT(diff.held, size_t(offline->geometry().voxel_count()) / 2);
  // float32 on the wire; a mirrored frame would differ by tens of grey levels everywhere.
  EXPECT_LT(diff.mean, 0.01);
  EXPECT_LT(diff.worst, 2.0);
  EXPECT_LT(diff.one_only, 0.005);
}

TEST(PlusServerClient, ReplayWithEmbeddedPosesReconstructsAsTheRecording) {
  replay_reconstructs_as_recorded(true);
}

TEST(PlusServerClient, ReplayWithToolTransformsReconstructsAsTheRecording) {
  replay_reconstructs_as_recorded(false);
}

// One 3 x 2 grey IMAGE with its pose embedded, as a header version 1 message.
std::vector<uint8_t> small_image_message() {
  std::vector<uint8_t> image(igtl::message_size(1, igtl::kImageHeaderSize + 6));
  igtl::ImageHeader h;
  h.scalar_type = 3;
  h.size = h.subvolume_size = {3, 2, 1};
  igtl::set_image_to_frame(&h, glm::dmat4(1.0));
  igtl::encode_image_header(h, std::span(image).subspan(igtl::content_offset(1)).first<72>());
  igtl::seal_message(image, 1, "IMAGE", "Image_Reference", 0, 0);
  return image;
}

// Accepts one connection on `listener`, writes all of `bytes` and keeps it open `hold_ms`.
void serve_once(net::Socket& listener, std::span<const uint8_t> bytes, int hold_ms) {
  net::Socket c;
  for (int t = 0; t < 2000 && !c.valid(); ++t) {
    std::string who;
    c = net::accept_tcp(listener, &who);
    if (!c.valid()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!c.valid()) return;
  while (!bytes.empty()) {
    const net::IoResult w = net::write_some(c, bytes);
    if (w.status == net::Io::ok) bytes = bytes.subspan(w.bytes);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(hold_ms));
}

// A server that sends two good frames, then bytes that are no OpenIGTLink header.
TEST(PlusServerClient, GarbageDropsTheLinkKeepsTheFramesAndReconnects) {
  net::Socket listener = net::listen_tcp({"127.0.0.1", 0});
  const std::vector<uint8_t> image = small_image_message();
  std::thread peer([&] {
    for (int round = 0; round < 2; ++round) {
      std::vector<uint8_t> bytes = image;
      bytes.insert(bytes.end(), image.begin(), image.end());
      const char junk[] = "GET / HTTP/1.1\r\nHost: x\r\n\r\n this is no OpenIGTLink header";
      if (round == 0) bytes.insert(bytes.end(), junk, junk + sizeof junk);
      serve_once(listener, bytes, round == 0 ? 300 : 100);
    }
  });
  PlusServerSettings cs;
  cs.server.port = net::local_port(listener);
  cs.reconnect_ms = 20;
  rt::PoseHistory probe, reference;
  PlusServerClient client(cs, &probe, &reference);
  client.start();
  UltrasoundFrame f;
  std::vector<UltrasoundFrame> got;
  EXPECT_TRUE(wait_for(
      [&] {
        while (client.next(&f)) got.push_back(f);
        return got.size() >= 4;
      },
      10000));
  peer.join();
  client.stop();
  // Garbage after the second frame dropped the link; both frames were kept, and the two of the
  // next connection arrived.
  EXPECT_EQ(got.size(), 4u);
  EXPECT_EQ(client.stats().bad_messages.load(), 1u);
  EXPECT_GE(client.stats().dropped_connections.load(), 1u);  // and the peer's close at the end
  EXPECT_GE(client.stats().connects.load(), 2u);
  for (const UltrasoundFrame& u : got) {
    EXPECT_EQ(u.width, 3);
    EXPECT_EQ(u.height, 2);
    EXPECT_TRUE(u.has_pose);
    client.release(u);
  }
}

// A consumer that takes nothing: the client keeps what its slots hold and counts the rest as
// dropped, and every IMAGE that came counts as arrived, as a grabber counts its frames, so that
// arrived = taken + dropped.
TEST(PlusServerClient, ASlowConsumerLosesFramesThatAreCountedArrivedAndDropped) {
  net::Socket listener = net::listen_tcp({"127.0.0.1", 0});
  const std::vector<uint8_t> image = small_image_message();
  constexpr size_t kSent = 20;
  std::vector<uint8_t> bytes;
  for (size_t k = 0; k < kSent; ++k) bytes.insert(bytes.end(), image.begin(), image.end());
  std::thread peer([&] { serve_once(listener, bytes, 300); });
  PlusServerSettings cs;
  cs.server.port = net::local_port(listener);
  rt::PoseHistory probe, reference;
  PlusServerClient client(cs, &probe, &reference);
  client.start();
  EXPECT_TRUE(wait_for([&] { return client.frames() >= kSent; }, 10000));
  std::vector<UltrasoundFrame> got;
  UltrasoundFrame f;
  while (client.next(&f)) got.push_back(f);
  peer.join();
  client.stop();
  EXPECT_EQ(client.frames(), kSent);
  EXPECT_GT(client.dropped(), 0u);
  EXPECT_LT(got.size(), kSent);
  EXPECT_EQ(got.size() + client.dropped(), kSent);
  for (const UltrasoundFrame& u : got) client.release(u);
}

}  // namespace
}  // namespace vista
