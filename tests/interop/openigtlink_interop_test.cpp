// The NIU link against an independent OpenIGTLink implementation (Debian's libOpenIGTLink
// 1.11, header version 1): its client reads vista-dosed's dose slabs with its own CRC check
// and image decoding; its server sends images that Vista's link client assembles.
#include <gtest/gtest.h>

#include <igtlClientSocket.h>
#include <igtlImageMessage.h>
#include <igtlServerSocket.h>
#include <igtlStatusMessage.h>
#include <igtlTransformMessage.h>

#include <cstring>
#include <filesystem>
#include <thread>

#include "firmware-host/dose_link/dose_link_client.h"
#include "firmware-host/dose_link/dose_server.h"
#include "io/beam_model_file.h"
#include "io/niu/igtl_transform.h"
#include "sim/dose/photon_beam_model.h"

namespace vista {
namespace {

const std::filesystem::path kMachine =
    std::filesystem::path(VISTA_SOURCE_DIR) / "sim/dose/machines/elekta_6mv.toml";

ScalarVolume water(int n, double spacing) {
  ScalarVolume v;
  v.geometry.dims = glm::ivec3(n);
  v.geometry.spacing = glm::dvec3(spacing);
  v.geometry.origin = glm::dvec3(-0.5 * spacing * (n - 1));
  v.voxels = std::vector<float>(size_t(n) * n * n, 0.0f);
  return v;
}

GridGeometry dose_grid() {
  GridGeometry g;
  g.dims = {25, 21, 17};  // unequal, so an axis mix-up shows
  g.spacing = {8.0, 9.0, 10.0};
  g.origin = {-96.0, -90.0, -80.0};
  return g;
}

TEST(OpenIGTLinkInterop, ItsClientReadsOurDoseSlabs) {
  Beam b = square_field(80.0);
  b.weight = 100.0;
  DoseEngineSettings es;
  es.threads = 2;
  auto engine =
      std::make_unique<DoseEngine>(read_beam_model(kMachine), water(41, 6.0), dose_grid(), es);
  DoseServerSettings ss;
  ss.listen.port = 0;
  ss.slab_slices = 3;  // the last slab is short: 17 = 5 x 3 + 2
  DoseServer server(std::move(engine), {b}, ss);
  server.start();
  DoseEngine reference(read_beam_model(kMachine), water(41, 6.0), dose_grid(), es);
  reference.set_beams({b});
  const std::vector<float>& want = reference.total();

  ::igtl::ClientSocket::Pointer socket = ::igtl::ClientSocket::New();
  ASSERT_EQ(socket->ConnectToServer("127.0.0.1", server.port()), 0);
  ::igtl::StatusMessage::Pointer hello = ::igtl::StatusMessage::New();
  hello->SetDeviceName("igtl-client");
  hello->SetCode(::igtl::StatusMessage::STATUS_OK);
  hello->SetSubCode(0);
  hello->SetErrorName("HELLO");
  hello->SetStatusString("voxel=f32");
  hello->Pack();
  ASSERT_EQ(socket->Send(hello->GetPackPointer(), hello->GetPackSize()), 1);

  std::vector<float> got(want.size(), -1.0f);
  int images = 0, statuses = 0;
  bool ended = false;
  socket->SetReceiveTimeout(20000);
  while (!ended) {
    ::igtl::MessageHeader::Pointer h = ::igtl::MessageHeader::New();
    h->InitPack();
    ASSERT_EQ(socket->Receive(h->GetPackPointer(), h->GetPackSize()), h->GetPackSize());
    h->Unpack();
    if (std::strcmp(h->GetDeviceType(), "IMAGE") == 0) {
      ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
      im->SetMessageHeader(h);
      im->AllocatePack();
      ASSERT_EQ(socket->Receive(im->GetPackBodyPointer(), im->GetPackBodySize()),
                im->GetPackBodySize());
      // Unpack(1) checks the CRC-64 with libOpenIGTLink's own implementation.
      ASSERT_TRUE(im->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY) << "CRC or body refused";
      ++images;
      int size[3], offset[3], dims[3];
      im->GetDimensions(dims);
      im->GetSubVolume(size, offset);
      EXPECT_EQ(dims[0], 25);
      EXPECT_EQ(dims[1], 21);
      EXPECT_EQ(dims[2], 17);
      EXPECT_EQ(im->GetScalarType(), ::igtl::ImageMessage::TYPE_FLOAT32);
      EXPECT_EQ(im->GetCoordinateSystem(), 2);  // LPS
      float spacing[3];
      im->GetSpacing(spacing);
      EXPECT_FLOAT_EQ(spacing[0], 8.0f);
      EXPECT_FLOAT_EQ(spacing[1], 9.0f);
      EXPECT_FLOAT_EQ(spacing[2], 10.0f);
      ::igtl::Matrix4x4 m;
      im->GetMatrix(m);
      // Origin: the centre of the grid (OpenIGTLink's convention): -96 + 12 * 8 = 0, etc.
      EXPECT_NEAR(m[0][3], 0.0f, 1e-4);
      EXPECT_NEAR(m[1][3], 0.0f, 1e-4);
      EXPECT_NEAR(m[2][3], 0.0f, 1e-4);
      EXPECT_FLOAT_EQ(m[0][0], 1.0f);
      EXPECT_FLOAT_EQ(m[1][1], 1.0f);
      // libOpenIGTLink's scalars sit 130 bytes into its buffer: not float-aligned.
      const auto* v = static_cast<const unsigned char*>(im->GetScalarPointer());
      ASSERT_EQ(size[0], 25);
      ASSERT_EQ(size[1], 21);
      for (int k = 0; k < size[2]; ++k)
        std::memcpy(got.data() + size_t(offset[2] + k) * 525, v + size_t(k) * 525 * 4, 525 * 4);
    } else if (std::strcmp(h->GetDeviceType(), "STATUS") == 0) {
      ::igtl::StatusMessage::Pointer st = ::igtl::StatusMessage::New();
      st->SetMessageHeader(h);
      st->AllocatePack();
      ASSERT_EQ(socket->Receive(st->GetPackBodyPointer(), st->GetPackBodySize()),
                st->GetPackBodySize());
      ASSERT_TRUE(st->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY);
      ++statuses;
      EXPECT_EQ(st->GetSubCode(), 1);  // revision 1
      ended = std::strcmp(st->GetErrorName(), "DOSE_END") == 0;
      if (!ended) {
        EXPECT_STREQ(st->GetErrorName(), "DOSE_BEGIN");
      }
    } else {
      FAIL() << "unexpected message type " << h->GetDeviceType();
    }
  }
  socket->CloseSocket();
  EXPECT_EQ(images, 6);
  EXPECT_EQ(statuses, 2);
  EXPECT_EQ(got, want);
}

// A free loopback port for libOpenIGTLink's server (it cannot be asked to pick one).
uint16_t free_port() {
  net::Socket s = net::listen_tcp({"127.0.0.1", 0});
  return net::local_port(s);
}

TEST(OpenIGTLinkInterop, OurClientAssemblesItsImages) {
  const uint16_t port = free_port();
  ::igtl::ServerSocket::Pointer server = ::igtl::ServerSocket::New();
  ASSERT_GE(server->CreateServer(port), 0);
  const int nx = 6, ny = 5, nz = 4;
  auto value = [](int i, int j, int k) { return float(i + 10 * j + 100 * k) * 0.5f; };
  std::thread peer([&] {
    ::igtl::ClientSocket::Pointer s = server->WaitForConnection(10000);
    if (!s) return;
    // Two slabs of two slices, uint16, in RAS with a 0.5 Gy step.
    for (int k0 = 0; k0 < nz; k0 += 2) {
      ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
      im->SetDimensions(nx, ny, nz);
      im->SetSubVolume(nx, ny, 2, 0, 0, k0);
      im->SetSpacing(2.0f, 3.0f, 4.0f);
      im->SetScalarType(::igtl::ImageMessage::TYPE_UINT16);
      im->SetCoordinateSystem(1);  // RAS
      // libOpenIGTLink 1.11 flags scalars big-endian by default but sends them in host order;
      // a correct x86 sender says little-endian (the protocol's flag is what Vista follows).
      im->SetEndian(::igtl::ImageMessage::ENDIAN_LITTLE);
      im->SetDeviceName("igtl-server");
      ::igtl::Matrix4x4 m;
      ::igtl::IdentityMatrix(m);
      m[0][3] = 10.0f, m[1][3] = 20.0f, m[2][3] = 30.0f;  // centre, RAS
      im->SetMatrix(m);
      im->AllocateScalars();
      auto* v = static_cast<uint16_t*>(im->GetScalarPointer());
      for (int k = 0; k < 2; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) v[i + nx * (j + ny * k)] = uint16_t(2 * value(i, j, k0 + k));
      im->Pack();
      s->Send(im->GetPackPointer(), im->GetPackSize());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    s->CloseSocket();
  });
  DoseLinkSettings ls;
  ls.engine.port = port;
  ls.version = 1;
  DoseLinkClient client(ls);
  client.start();
  const bool arrived = client.wait_for_revisions(1, 10000);
  peer.join();
  ASSERT_TRUE(arrived);
  const DoseRevision* r = client.latest();
  ASSERT_NE(r, nullptr);
  const GridGeometry& g = r->volume->geometry();
  EXPECT_EQ(g.dims, glm::ivec3(nx, ny, nz));
  EXPECT_NEAR(g.spacing.y, 3.0, 1e-6);
  // RAS centre (10, 20, 30) is LPS (-10, -20, 30); the first voxel is (n-1)/2 steps back
  // along the LPS axes -x, -y, +z.
  EXPECT_NEAR(g.origin.x, -10.0 + 2.5 * 2.0, 1e-5);
  EXPECT_NEAR(g.origin.y, -20.0 + 2.0 * 3.0, 1e-5);
  EXPECT_NEAR(g.origin.z, 30.0 - 1.5 * 4.0, 1e-5);
  // Without DOSE_BEGIN there is no scale: integer voxels are taken as they are.
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) EXPECT_EQ(r->volume->at(i, j, k), 2 * value(i, j, k));
}

// PlusServer's tool poses: the library's TRANSFORM messages (its packing, its CRC, its
// timestamp) decoded by ours, and ours unpacked by it.
TEST(OpenIGTLinkInterop, TransformsBothWays) {
  ::igtl::TransformMessage::Pointer t = ::igtl::TransformMessage::New();
  t->SetDeviceName("ProbeToTracker");
  ::igtl::Matrix4x4 m = {{0.0f, -1.0f, 0.0f, 10.5f},
                         {1.0f, 0.0f, 0.0f, -20.25f},
                         {0.0f, 0.0f, 1.0f, 300.0f},
                         {0.0f, 0.0f, 0.0f, 1.0f}};  // row-major: a 90 degree turn about z
  t->SetMatrix(m);
  ::igtl::TimeStamp::Pointer ts = ::igtl::TimeStamp::New();
  ts->SetTime(uint32_t(1234), uint32_t(500000000));
  t->SetTimeStamp(ts);
  t->Pack();
  const auto* bytes = static_cast<const uint8_t*>(t->GetPackPointer());
  igtl::Message msg;
  ASSERT_EQ(igtl::open_message(std::span(bytes, size_t(t->GetPackSize())), &msg), igtl::Status::ok);
  EXPECT_TRUE(msg.is("TRANSFORM"));
  EXPECT_EQ(msg.header.device(), "ProbeToTracker");
  EXPECT_NEAR(igtl::timestamp_seconds(msg.header.timestamp), 1234.5, 1e-6);
  glm::dmat4 g;
  ASSERT_EQ(igtl::decode_transform(msg.content, &g), igtl::Status::ok);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(g[c][r], double(m[r][c])) << r << c;

  // Ours, version 1, through the library's unpacking and CRC check.
  std::vector<uint8_t> ours(igtl::message_size(1, igtl::kTransformContentSize));
  glm::dmat4 pose(1.0);
  pose[3] = glm::dvec4(-5.0, 6.5, 7.25, 1.0);
  pose[0] = glm::dvec4(0.0, 0.0, -1.0, 0.0);
  pose[2] = glm::dvec4(1.0, 0.0, 0.0, 0.0);
  igtl::encode_transform(pose, std::span(ours).subspan(igtl::content_offset(1)).first<48>());
  igtl::seal_message(ours, 1, "TRANSFORM", "ReferenceToTracker", 0, 0);
  ::igtl::MessageHeader::Pointer h = ::igtl::MessageHeader::New();
  h->InitPack();
  std::copy_n(ours.begin(), h->GetPackSize(), static_cast<uint8_t*>(h->GetPackPointer()));
  h->Unpack();
  ::igtl::TransformMessage::Pointer in = ::igtl::TransformMessage::New();
  in->SetMessageHeader(h);
  in->AllocatePack();
  std::copy(ours.begin() + std::ptrdiff_t(h->GetPackSize()), ours.end(),
            static_cast<uint8_t*>(in->GetPackBodyPointer()));
  ASSERT_TRUE(in->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY) << "its CRC check failed";
  ::igtl::Matrix4x4 back;
  in->GetMatrix(back);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(double(back[r][c]), pose[c][r]) << r << c;
}

}  // namespace
}  // namespace vista
