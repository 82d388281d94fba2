// Whole OpenIGTLink messages: sealing and opening, STATUS and VISTA_BEAM bodies, stream
// reassembly at every split point, dose slabs in 8, 16 and 32 bits, ultrasound frames as a
// PlusServer sends them, revision text.
#include "io/niu/igtl_messages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "io/niu/dose_slab.h"
#include "io/niu/igtl_image.h"
#include "io/niu/igtl_stream.h"
#include "io/niu/igtl_transform.h"

namespace vista::igtl {
namespace {

std::vector<uint8_t> status_message(uint16_t version, std::string_view name, std::string_view text,
                                    uint32_t id = 0) {
  std::vector<uint8_t> m(message_size(version, status_content_size(text)));
  write_status_message(m, version, "test", kStatusOk, -5, name, text, id, 42);
  return m;
}

TEST(IgtlMessages, StatusRoundTripsInBothVersions) {
  for (uint16_t v : {uint16_t(1), uint16_t(2)}) {
    const auto m = status_message(v, "DOSE_BEGIN", "revision=3 voxel=u16", 3);
    EXPECT_EQ(m.size(), kHeaderSize + (v == 2 ? 12u : 0u) + 30 + 20 + 1);
    Message msg;
    ASSERT_EQ(open_message(m, &msg), Status::ok);
    EXPECT_TRUE(msg.is("STATUS"));
    EXPECT_EQ(msg.header.version, v);
    EXPECT_EQ(msg.extended.message_id, v == 2 ? 3u : 0u);
    StatusBody s;
    ASSERT_EQ(decode_status(msg.content, &s), Status::ok);
    EXPECT_EQ(s.code, kStatusOk);
    EXPECT_EQ(s.subcode, -5);
    EXPECT_EQ(s.name_text(), "DOSE_BEGIN");
    EXPECT_EQ(s.text, "revision=3 voxel=u16");
  }
}

TEST(IgtlMessages, OpeningRefusesACorruptedBody) {
  auto m = status_message(2, "HELLO", "voxel=f32");
  m.back() ^= 1;
  Message msg;
  EXPECT_EQ(open_message(m, &msg), Status::crc_mismatch);
  // A version 2 body whose extended header claims more than the body holds.
  m = status_message(2, "HELLO", "voxel=f32");
  m[kHeaderSize + 7] = 0xFF;  // metadata size
  Header h;
  decode_header(m, &h);
  h.crc = crc64(std::span(m).subspan(kHeaderSize));
  encode_header(h, std::span(m).first<kHeaderSize>());
  EXPECT_EQ(open_message(m, &msg), Status::bad_extended_header);
  StatusBody s;
  const uint8_t short_body[10] = {};
  EXPECT_EQ(decode_status(short_body, &s), Status::bad_content);
}

Beam mlc_beam() {
  Beam b;
  b.isocentre = {1.5, -2.25, 30.0};
  b.gantry_deg = 270.0, b.collimator_deg = 15.0, b.couch_deg = 90.0;
  b.x1_mm = -40, b.x2_mm = 35, b.y1_mm = -20, b.y2_mm = 60, b.weight = 123.5, b.energy_mv = 10;
  b.mlc.pairs = 3;
  b.mlc.moves_along_x = false;
  b.mlc.boundaries_mm = {-15, -5, 5, 15};
  b.mlc.bank_a_mm = {-10, -20, 0};
  b.mlc.bank_b_mm = {10, 25, 0};  // the last pair closed
  return b;
}

TEST(IgtlMessages, BeamEditRoundTripsEveryField) {
  BeamEdit e;
  e.edit_id = 77;
  e.beam_index = 2;
  e.beam = mlc_beam();
  std::vector<uint8_t> c(beam_edit_content_size(e.beam));
  EXPECT_EQ(c.size(), kBeamEditFixedSize + (3 * 3 + 1) * 8);
  encode_beam_edit(e, c);
  BeamEdit d;
  ASSERT_EQ(decode_beam_edit(c, &d), Status::ok);
  EXPECT_EQ(d.edit_id, 77u);
  EXPECT_EQ(d.beam_index, 2);
  const Beam& b = d.beam;
  EXPECT_EQ(b.isocentre, e.beam.isocentre);
  EXPECT_EQ(b.gantry_deg, 270.0);
  EXPECT_EQ(b.collimator_deg, 15.0);
  EXPECT_EQ(b.couch_deg, 90.0);
  EXPECT_EQ(b.x1_mm, -40);
  EXPECT_EQ(b.y2_mm, 60);
  EXPECT_EQ(b.weight, 123.5);
  EXPECT_EQ(b.energy_mv, 10);
  EXPECT_EQ(b.mlc.pairs, 3);
  EXPECT_FALSE(b.mlc.moves_along_x);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(b.mlc.bank_a_mm[k], e.beam.mlc.bank_a_mm[k]);
    EXPECT_EQ(b.mlc.bank_b_mm[k], e.beam.mlc.bank_b_mm[k]);
  }
  EXPECT_EQ(b.mlc.boundaries_mm[3], 15);
  // Without an MLC the body is the fixed part only.
  Beam open;
  EXPECT_EQ(beam_edit_content_size(open), kBeamEditFixedSize);
}

TEST(IgtlMessages, BeamEditRefusesWhatTheEngineCannotUse) {
  BeamEdit e;
  e.beam = mlc_beam();
  std::vector<uint8_t> good(beam_edit_content_size(e.beam));
  encode_beam_edit(e, good);
  BeamEdit d;
  auto refuses = [&](auto change) {
    BeamEdit x = e;
    change(x.beam);
    std::vector<uint8_t> c(beam_edit_content_size(x.beam));
    encode_beam_edit(x, c);
    return decode_beam_edit(c, &d) == Status::bad_content;
  };
  EXPECT_TRUE(refuses([](Beam& b) { b.gantry_deg = std::numeric_limits<double>::quiet_NaN(); }));
  EXPECT_TRUE(refuses([](Beam& b) { b.sad_mm = 0; }));
  EXPECT_TRUE(refuses([](Beam& b) { b.weight = -1; }));
  EXPECT_TRUE(refuses([](Beam& b) { b.x1_mm = 60; }));                 // crossed jaws
  EXPECT_TRUE(refuses([](Beam& b) { b.mlc.bank_a_mm[1] = 30; }));      // crossed leaves
  EXPECT_TRUE(refuses([](Beam& b) { b.mlc.boundaries_mm[2] = -5; }));  // not increasing
  EXPECT_TRUE(refuses([](Beam& b) { b.isocentre.z = std::numeric_limits<double>::infinity(); }));
  // Wrong sizes: one byte short, one byte over, a leaf count beyond the capacity.
  EXPECT_EQ(decode_beam_edit(std::span(good).first(good.size() - 1), &d), Status::bad_content);
  std::vector<uint8_t> longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_beam_edit(longer, &d), Status::bad_content);
  std::vector<uint8_t> many = good;
  many[6] = 0x01, many[7] = 0x00;  // 256 pairs
  EXPECT_EQ(decode_beam_edit(many, &d), Status::bad_content);
  // A zero-size (closed) aperture is legal: the dose is zero, not an error.
  EXPECT_FALSE(refuses([](Beam& b) { b.x1_mm = b.x2_mm = 0; }));
}

TEST(IgtlStream, ReassemblesMessagesSplitAtEveryByte) {
  std::vector<uint8_t> stream;
  for (int k = 0; k < 3; ++k) {
    const auto m = status_message(2, "DOSE_END", "revision=" + std::to_string(k), uint32_t(k));
    stream.insert(stream.end(), m.begin(), m.end());
  }
  for (size_t chunk : {size_t(1), size_t(7), size_t(58), size_t(1000)}) {
    MessageReader r(4096);
    std::vector<std::string> texts;
    for (size_t at = 0; at < stream.size(); at += chunk) {
      const size_t n = std::min(chunk, stream.size() - at);
      auto space = r.free_space();
      ASSERT_GE(space.size(), n);
      std::copy_n(stream.begin() + std::ptrdiff_t(at), n, space.begin());
      r.commit(n);
      Message m;
      Status s;
      while ((s = r.next(&m)) == Status::ok) {
        StatusBody b;
        ASSERT_EQ(decode_status(m.content, &b), Status::ok);
        texts.emplace_back(b.text);
        EXPECT_EQ(m.extended.message_id, texts.size() - 1);
      }
      ASSERT_EQ(s, Status::truncated);
    }
    ASSERT_EQ(texts.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(texts[2], "revision=2");
    EXPECT_EQ(r.buffered(), 0u);
  }
}

TEST(IgtlStream, RefusesMessagesOverItsCapacityAndBadHeaders) {
  const auto m = status_message(2, "HELLO", std::string(200, 'x'));
  MessageReader small(128);
  auto space = small.free_space();
  std::copy_n(m.begin(), std::min(space.size(), m.size()), space.begin());
  small.commit(std::min(space.size(), m.size()));
  Message msg;
  EXPECT_EQ(small.next(&msg), Status::too_large_for_link);
  MessageReader r(4096);
  std::vector<uint8_t> bad = m;
  bad[1] = 9;  // version 9
  space = r.free_space();
  std::copy(bad.begin(), bad.end(), space.begin());
  r.commit(bad.size());
  EXPECT_EQ(r.next(&msg), Status::bad_version);
}

GridGeometry oblique_grid() {
  GridGeometry g;
  g.dims = {5, 4, 3};
  g.spacing = {2.0, 2.5, 3.0};
  g.origin = {-10.0, 20.0, 5.0};
  const double c = std::cos(0.3), s = std::sin(0.3);
  g.direction = glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
  return g;
}

TEST(DoseSlab, GeometryAndFloatVoxelsRoundTripExactly) {
  const GridGeometry g = oblique_grid();
  std::vector<float> dose(size_t(g.voxel_count()));
  for (size_t n = 0; n < dose.size(); ++n) dose[n] = 0.37f * float(n);
  std::vector<uint8_t> c(dose_slab_content_size(g, 2, DoseVoxel::f32));
  encode_dose_slab(g, dose.data(), 1, 2, DoseVoxel::f32, 1.0f, c);
  DoseSlab s;
  ASSERT_EQ(decode_dose_slab(c, &s), Status::ok);
  EXPECT_EQ(s.image.subvolume_offset[2], 1);
  EXPECT_EQ(s.image.subvolume_size[2], 2);
  GridGeometry back;
  ASSERT_TRUE(slab_grid(s.image, &back));
  EXPECT_EQ(back.dims, g.dims);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(back.spacing[a], g.spacing[a], 1e-5);
    EXPECT_NEAR(back.origin[a], g.origin[a], 1e-4);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(back.direction[a][r], g.direction[a][r], 1e-6);
  }
  // The matrix's translation is the grid's centre, OpenIGTLink's convention.
  const glm::dvec3 centre = g.patient_from_index(glm::dvec3(2.0, 1.5, 1.0));
  EXPECT_NEAR(s.image.matrix[9], centre.x, 1e-4);
  EXPECT_NEAR(s.image.matrix[10], centre.y, 1e-4);
  std::vector<float> out(dose.size(), -1.0f);
  EXPECT_EQ(copy_slab_voxels(s, 1.0f, out.data()), 0u);
  const size_t plane = 20;
  for (size_t n = 0; n < out.size(); ++n)
    EXPECT_EQ(out[n], n >= plane && n < 3 * plane ? dose[n] : -1.0f) << n;
}

TEST(DoseSlab, IntegerVoxelsLoseAtMostHalfAStep) {
  const GridGeometry g = oblique_grid();
  std::vector<float> dose(size_t(g.voxel_count()));
  for (size_t n = 0; n < dose.size(); ++n) dose[n] = 2.0f * std::sin(0.1f * float(n)) + 2.0f;
  const float top = *std::max_element(dose.begin(), dose.end());
  for (DoseVoxel v : {DoseVoxel::u8, DoseVoxel::u16}) {
    const float scale = voxel_scale(v, top);
    EXPECT_FLOAT_EQ(scale * (v == DoseVoxel::u8 ? 255.0f : 65535.0f), top);
    std::vector<uint8_t> c(dose_slab_content_size(g, 3, v));
    EXPECT_EQ(c.size(), kImageHeaderSize + 60 * voxel_bytes(v));
    encode_dose_slab(g, dose.data(), 0, 3, v, scale, c);
    DoseSlab s;
    ASSERT_EQ(decode_dose_slab(c, &s), Status::ok);
    std::vector<float> out(dose.size());
    copy_slab_voxels(s, scale, out.data());
    // Half a step, plus the float rounding of code x scale near the maximum.
    const float bound = 0.5f * scale + 4.0f * std::numeric_limits<float>::epsilon() * top;
    for (size_t n = 0; n < out.size(); ++n) EXPECT_LE(std::abs(out[n] - dose[n]), bound);
  }
}

TEST(DoseSlab, BigEndianRasSendersAreConverted) {
  // Built by hand as a big-endian RAS uint16 sender would: 2 x 2 x 1, spacing 1, centre
  // (R=1, A=2, S=3) i.e. LPS (-1, -2, 3).
  ImageHeader h;
  h.scalar_type = 5, h.endian = 1, h.coordinate = 1;
  h.size = {2, 2, 1};
  h.matrix = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 2, 3};
  h.subvolume_size = {2, 2, 1};
  std::vector<uint8_t> c(kImageHeaderSize + 8);
  encode_image_header(h, std::span(c).first<kImageHeaderSize>());
  const uint8_t voxels[8] = {0x01, 0x00, 0x00, 0x02, 0x00, 0x03, 0xFF, 0xFF};
  std::copy(voxels, voxels + 8, c.begin() + kImageHeaderSize);
  DoseSlab s;
  ASSERT_EQ(decode_dose_slab(c, &s), Status::ok);
  std::vector<float> out(4);
  copy_slab_voxels(s, 0.5f, out.data());
  EXPECT_EQ(out, (std::vector<float>{128.0f, 1.0f, 1.5f, 32767.5f}));
  GridGeometry g;
  ASSERT_TRUE(slab_grid(s.image, &g));
  // RAS axes +x, +y become LPS -x, -y; the centre (-1, -2, 3) sits half a voxel from origin.
  EXPECT_EQ(g.direction[0], glm::dvec3(-1, 0, 0));
  EXPECT_EQ(g.origin, glm::dvec3(-0.5, -1.5, 3.0));
  // A header that promises more voxels than follow is refused.
  c.pop_back();
  EXPECT_EQ(decode_dose_slab(c, &s), Status::bad_content);
}

// A 4 x 3 grey frame whose columns carry a 0.2 mm pixel, a shear and a turn, as PlusServer's
// ImageToReference does; the centre (1.5, 1) pixels in.
std::vector<uint8_t> grey_frame(uint8_t scalar_type, uint16_t depth = 1, size_t extra = 0) {
  ImageHeader h;
  h.scalar_type = scalar_type, h.endian = 2, h.coordinate = 1;  // PLUS leaves RAS, the default
  h.size = {4, 3, depth};
  h.subvolume_size = h.size;
  const float cx = 10.0f + 0.2f * 1.5f + 0.01f * 1.0f, cy = 20.0f - 0.2f * 1.0f, cz = 30.0f;
  h.matrix = {0.2f, 0.0f, 0.0f, 0.01f, -0.2f, 0.0f, 0.0f, 0.0f, 1.0f, cx, cy, cz};
  std::vector<uint8_t> c(kImageHeaderSize + 12 * depth + extra);
  encode_image_header(h, std::span(c).first<kImageHeaderSize>());
  for (size_t k = kImageHeaderSize; k < c.size(); ++k) c[k] = uint8_t(k - kImageHeaderSize);
  return c;
}

TEST(GreyFrame, CentredMatrixMapsPixelsAsSentWithoutTheRasFlip) {
  const std::vector<uint8_t> c = grey_frame(3);
  GreyFrame f;
  ASSERT_EQ(decode_grey_frame(c, &f), Status::ok);
  EXPECT_EQ(f.width(), 4);
  EXPECT_EQ(f.height(), 3);
  EXPECT_EQ(f.pixels.size(), 12u);
  EXPECT_EQ(f.pixels[5], 5);  // row 1, column 1: rows in order, x fastest
  const glm::dmat4 T = image_to_frame(f.image);
  // Pixel (0, 0) is the corner the sender started from; (3, 2) lies along the scaled, sheared
  // columns; the frame's coordinates are taken as they are (no RAS -> LPS).
  const glm::dvec4 p0 = T * glm::dvec4(0, 0, 0, 1), p1 = T * glm::dvec4(3, 2, 0, 1);
  EXPECT_NEAR(p0.x, 10.0, 1e-5);
  EXPECT_NEAR(p0.y, 20.0, 1e-5);
  EXPECT_NEAR(p0.z, 30.0, 1e-5);
  EXPECT_NEAR(p1.x, 10.0 + 0.6 + 0.02, 1e-5);
  EXPECT_NEAR(p1.y, 20.0 - 0.4, 1e-5);
  EXPECT_NEAR(T[0][0], 0.2, 1e-7);  // the pixel scale stays in the matrix
}

TEST(GreyFrame, RefusesWhatIsNotOneSliceOfEightBitGrey) {
  GreyFrame f;
  EXPECT_EQ(decode_grey_frame(grey_frame(2), &f), Status::ok);  // int8 bytes are taken as grey
  std::vector<uint8_t> wide = grey_frame(5, 1, 12);             // uint16
  EXPECT_EQ(decode_grey_frame(wide, &f), Status::bad_image_header);
  EXPECT_EQ(decode_grey_frame(grey_frame(3, 2), &f), Status::bad_image_header);  // two slices
  std::vector<uint8_t> short_data = grey_frame(3);
  short_data.pop_back();
  EXPECT_EQ(decode_grey_frame(short_data, &f), Status::bad_content);
  std::vector<uint8_t> nan = grey_frame(3);
  ImageHeader h;
  ASSERT_EQ(decode_image_header(nan, &h), Status::ok);
  h.matrix[9] = std::numeric_limits<float>::quiet_NaN();
  encode_image_header(h, std::span(nan).first<kImageHeaderSize>());
  EXPECT_EQ(decode_grey_frame(nan, &f), Status::bad_content);
  // A sub-volume (part of a larger image) is not a frame.
  std::vector<uint8_t> part = grey_frame(3);
  ASSERT_EQ(decode_image_header(part, &h), Status::ok);
  h.subvolume_size = {2, 3, 1};
  encode_image_header(h, std::span(part).first<kImageHeaderSize>());
  part.resize(kImageHeaderSize + 6);
  EXPECT_EQ(decode_grey_frame(part, &f), Status::bad_image_header);
}

TEST(DoseSlab, NonFiniteFloatVoxelsAreZeroedAndCounted) {
  GridGeometry g;
  g.dims = {2, 1, 1};
  std::vector<float> dose = {std::numeric_limits<float>::quiet_NaN(), 3.0f};
  std::vector<uint8_t> c(dose_slab_content_size(g, 1, DoseVoxel::f32));
  encode_dose_slab(g, dose.data(), 0, 1, DoseVoxel::f32, 1.0f, c);
  DoseSlab s;
  ASSERT_EQ(decode_dose_slab(c, &s), Status::ok);
  std::vector<float> out(2);
  EXPECT_EQ(copy_slab_voxels(s, 1.0f, out.data()), 1u);
  EXPECT_EQ(out, (std::vector<float>{0.0f, 3.0f}));
}

TEST(RevisionText, RoundTripsAndRefusesBadValues) {
  RevisionInfo r;
  r.revision = 12, r.voxel = DoseVoxel::u8, r.scale = 0.0123f, r.slices = 81, r.edits = 9;
  r.compute_ms = 101.25, r.computed_ns = 123456789012345, r.coarse = true;
  RevisionInfo p;
  ASSERT_TRUE(parse_revision(format_revision(r), &p));
  EXPECT_EQ(p.revision, 12u);
  EXPECT_EQ(p.voxel, DoseVoxel::u8);
  EXPECT_FLOAT_EQ(p.scale, 0.0123f);
  EXPECT_EQ(p.slices, 81);
  EXPECT_EQ(p.edits, 9u);
  EXPECT_DOUBLE_EQ(p.compute_ms, 101.25);
  EXPECT_EQ(p.computed_ns, 123456789012345);
  EXPECT_TRUE(p.coarse);
  EXPECT_FALSE(parse_revision("pass=half", &p));
  EXPECT_TRUE(parse_revision("future_key=1 revision=3", &p));
  EXPECT_FALSE(parse_revision("revision=three", &p));
  EXPECT_FALSE(parse_revision("voxel=u12", &p));
  EXPECT_FALSE(parse_revision("scale=-1", &p));
}

TEST(IgtlTransform, LayoutIsColumnMajorBigEndianFloat) {
  glm::dmat4 m(1.0);
  m[3] = glm::dvec4(1.0, 2.0, 3.0, 1.0);
  m[1][0] = -2.0;  // row 0, column 1
  std::array<uint8_t, kTransformContentSize> b{};
  encode_transform(m, b);
  // R11 R21 R31 | R12 R22 R32 | R13 R23 R33 | TX TY TZ, each a big-endian IEEE float.
  const uint8_t one[4] = {0x3f, 0x80, 0, 0}, minus_two[4] = {0xc0, 0, 0, 0},
                two[4] = {0x40, 0, 0, 0}, three[4] = {0x40, 0x40, 0, 0};
  EXPECT_TRUE(std::equal(one, one + 4, b.begin() + 0));
  EXPECT_TRUE(std::equal(minus_two, minus_two + 4, b.begin() + 12));
  EXPECT_TRUE(std::equal(one, one + 4, b.begin() + 16));
  EXPECT_TRUE(std::equal(one, one + 4, b.begin() + 32));
  EXPECT_TRUE(std::equal(one, one + 4, b.begin() + 36));
  EXPECT_TRUE(std::equal(two, two + 4, b.begin() + 40));
  EXPECT_TRUE(std::equal(three, three + 4, b.begin() + 44));
  glm::dmat4 back;
  ASSERT_EQ(decode_transform(b, &back), Status::ok);
  EXPECT_EQ(back, m);
}

TEST(IgtlTransform, WrongSizesAndNonFiniteNumbersAreRefused) {
  std::array<uint8_t, kTransformContentSize> b{};
  encode_transform(glm::dmat4(1.0), b);
  glm::dmat4 m(2.0);
  EXPECT_EQ(decode_transform(std::span<const uint8_t>(b).first(47), &m), Status::bad_content);
  b[20] = 0x7f, b[21] = 0xc0, b[22] = 0, b[23] = 0;  // a NaN in R22's place
  EXPECT_EQ(decode_transform(b, &m), Status::bad_content);
  EXPECT_EQ(m, glm::dmat4(2.0));  // untouched
  EXPECT_DOUBLE_EQ(timestamp_seconds((uint64_t(12) << 32) | 0x80000000u), 12.5);
  EXPECT_EQ(timestamp_ns((uint64_t(12) << 32) | 0x80000000u), 12'500'000'000);
  // A frame time a PlusServer sends, there and back, within the 0.23 ns of its fraction.
  EXPECT_NEAR(double(timestamp_ns(timestamp_from_seconds(1000.0125))), 1000.0125e9, 1.0);
}

}  // namespace
}  // namespace vista::igtl
