// Vista's PlusServer source against a stand-in built on libOpenIGTLink that streams a sweep as
// PlusServer does: IMAGE "Image_Reference" with ImageToReference embedded about the image centre
// (PLUS's igtlio conversion, spacing 1, the calibration's scale in the matrix), or IMAGEs and
// the tool TRANSFORMs of each tracked frame with one timestamp. The live reconstruction of what
// arrives ends as the offline reconstruction of the recording.
#include <gtest/gtest.h>

#include <igtlImageMessage.h>
#include <igtlServerSocket.h>
#include <igtlTransformMessage.h>

#include <cstring>
#include <thread>

#include "core/monotonic_clock.h"
#include "firmware-host/recon/live_reconstruction.h"
#include "firmware-host/recon/plus_server_client.h"
#include "recon/calibration_chain.h"
#include "tests/support/sweep_setup.h"
#include "tests/support/volume_difference.h"

namespace vista {
namespace {

uint16_t free_port() {
  net::Socket s = net::listen_tcp({"127.0.0.1", 0});
  return net::local_port(s);
}

::igtl::TimeStamp::Pointer stamp(double seconds) {
  ::igtl::TimeStamp::Pointer ts = ::igtl::TimeStamp::New();
  ts->SetTime(seconds);
  return ts;
}

void set_matrix(::igtl::Matrix4x4& out, const glm::dmat4& m) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[r][c] = float(m[c][r]);
}

// Sends frame k of the sweep as PlusServer would; `embedded`: the IMAGE carries
// ImageToReference, else an identity and the two tool TRANSFORMs follow it.
void send_frame(::igtl::ClientSocket* s, const PlusSequence& seq, const glm::dmat4& image_to_probe,
                size_t k, bool embedded) {
  const PlusFrame& f = seq.frames[k];
  const PlusTransform& probe = f.transforms.at("ProbeToTracker");
  const PlusTransform& reference = f.transforms.at("ReferenceToTracker");
  ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
  im->SetDimensions(seq.width, seq.height, 1);
  im->SetSpacing(1.0f, 1.0f, 1.0f);
  im->SetScalarType(::igtl::ImageMessage::TYPE_UINT8);
  im->SetEndian(::igtl::ImageMessage::ENDIAN_LITTLE);
  im->SetDeviceName("Image_Reference");
  // PLUS's corner-origin ImageToReference, moved to the centre as igtlio does: (size - 1) / 2
  // pixels along each column (the columns carry the pixel scale; the spacing sent is 1).
  glm::dmat4 m =
      embedded ? glm::inverse(reference.matrix) * probe.matrix * image_to_probe : glm::dmat4(1.0);
  m[3] += m[0] * (0.5 * (seq.width - 1)) + m[1] * (0.5 * (seq.height - 1));
  ::igtl::Matrix4x4 igm;
  set_matrix(igm, m);
  im->SetMatrix(igm);
  ::igtl::TimeStamp::Pointer ts = stamp(f.timestamp_s);
  im->SetTimeStamp(ts);
  im->AllocateScalars();
  const std::span<const uint8_t> px = seq.frame_pixels(k);
  std::memcpy(im->GetScalarPointer(), px.data(), px.size());
  im->Pack();
  s->Send(im->GetPackPointer(), im->GetPackSize());
  if (embedded) return;
  for (const auto& [name, sample] :
       {std::pair{"ProbeToTracker", probe}, std::pair{"ReferenceToTracker", reference}}) {
    ::igtl::TransformMessage::Pointer t = ::igtl::TransformMessage::New();
    t->SetDeviceName(name);
    set_matrix(igm, sample.matrix);
    t->SetMatrix(igm);
    t->SetTimeStamp(ts);
    t->Pack();
    s->Send(t->GetPackPointer(), t->GetPackSize());
  }
}

test::VolumeDifference stream_sweep(bool embedded) {
  const UltrasoundSetup recorded =
      test::sweep_setup(test::make_sweep(0.0, false, 41, 0.04), "vista_plus_server", "sweep");
  // The same grid and calibration, the frames from the network.
  const UltrasoundSetup live_setup = test::as_plus_source(recorded);

  const uint16_t port = free_port();
  ::igtl::ServerSocket::Pointer server = ::igtl::ServerSocket::New();
  EXPECT_GE(server->CreateServer(port), 0);
  const PlusSequence& seq = *recorded.sequence;
  std::thread peer([&] {
    ::igtl::ClientSocket::Pointer s = server->WaitForConnection(10000);
    if (!s) return;
    const int64_t t0 = monotonic_ns();
    for (size_t k = 0; k < seq.frames.size(); ++k) {
      const int64_t due =
          t0 + int64_t((seq.frames[k].timestamp_s - seq.frames[0].timestamp_s) * 1e9);
      while (monotonic_ns() < due) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      send_frame(s, seq, recorded.image_to_probe, k, embedded);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    s->CloseSocket();
  });
  PlusServerSettings ps;
  ps.server.port = port;
  ps.image_device = "Image_Reference";
  ps.embedded_pose = embedded;
  rt::PoseHistory probe_h(1024, {200'000'000, 0}), reference_h(1024, {200'000'000, 0});
  PlusServerClient client(ps, &probe_h, &reference_h);
  LiveReconstruction live(live_setup, client, probe_h, embedded ? nullptr : &reference_h, {}, true);
  client.start();
  live.start();
  const int64_t deadline = monotonic_ns() + 20'000'000'000;
  while (monotonic_ns() < deadline &&
         !(live.stats().frames.load() >= seq.frames.size() && live.idle()))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const UltrasoundGeneration* g = live.latest();
  live.stop();
  peer.join();
  client.stop();
  EXPECT_EQ(client.stats().images.load(), seq.frames.size());
  EXPECT_EQ(client.stats().transforms.load(), embedded ? 0u : 2 * seq.frames.size());
  EXPECT_EQ(client.stats().bad_messages.load(), 0u);
  EXPECT_EQ(live.stats().pasted.load(), seq.frames.size());
  if (!g) {
    ADD_FAILURE() << "nothing was published";
    return {};
  }
  EXPECT_EQ(g->frame_size, glm::ivec2(seq.width, seq.height));
  const std::unique_ptr<RenderVolume> offline = reconstruct_ultrasound(recorded);
  EXPECT_EQ(offline->geometry().dims, g->volume.geometry().dims);
  const test::VolumeDifference diff =
      test::volume_difference(*offline, g->volume, embedded ? "embedded pose" : "transforms");
  EXPECT_GT(diff.held, size_t(offline->geometry().voxel_count()) / 2);
  return diff;
}

// The wire carries float32 matrices: about 3e-5 mm at 300 mm from the tracker's origin, a
// hundredth of a grey level where the phantom changes 10 per mm.
TEST(PlusServerInterop, EmbeddedImageToReferenceReconstructsAsTheRecording) {
  const test::VolumeDifference d = stream_sweep(true);
  EXPECT_LT(d.worst, 2.0);
  EXPECT_LT(d.mean, 0.01);
  EXPECT_LT(d.one_only, 0.005);
}

TEST(PlusServerInterop, ToolTransformsReconstructAsTheRecording) {
  const test::VolumeDifference d = stream_sweep(false);
  EXPECT_LT(d.worst, 2.0);
  EXPECT_LT(d.mean, 0.01);
  EXPECT_LT(d.one_only, 0.005);
}

}  // namespace
}  // namespace vista
