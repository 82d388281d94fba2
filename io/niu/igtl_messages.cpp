// Sealing and opening whole OpenIGTLink messages; STATUS and VISTA_BEAM bodies.
#include "io/niu/igtl_messages.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "io/niu/big_endian.h"

namespace vista::igtl {

Status open_message(std::span<const uint8_t> bytes, Message* m) {
  Status s = decode_header(bytes, &m->header);
  if (s != Status::ok) return s;
  const auto body = bytes.subspan(kHeaderSize);
  if ((s = check_body(m->header, body)) != Status::ok) return s;
  const auto b = body.first(size_t(m->header.body_size));
  m->extended = {};
  m->metadata = {};
  if (m->header.version == 1) {
    m->content = b;
    return Status::ok;
  }
  if ((s = decode_extended(b, &m->extended)) != Status::ok) return s;
  const size_t meta = size_t(m->extended.metadata_header_size) + m->extended.metadata_size;
  m->content = b.subspan(m->extended.size, b.size() - m->extended.size - meta);
  m->metadata = b.last(meta);
  return Status::ok;
}

void seal_message(std::span<uint8_t> message, uint16_t version, std::string_view type,
                  std::string_view device, uint64_t timestamp, uint32_t message_id) {
  Header h;
  h.version = version;
  set_text(h.type, type);
  set_text(h.device_name, device);
  h.timestamp = timestamp;
  h.body_size = message.size() - kHeaderSize;
  if (version >= 2) {
    ExtendedHeader e;
    e.message_id = message_id;
    encode_extended(e, message.subspan<kHeaderSize, kExtendedHeaderSize>());
  }
  h.crc = crc64(message.subspan(kHeaderSize));
  encode_header(h, message.first<kHeaderSize>());
}

std::string_view StatusBody::name_text() const {
  return {name.data(), size_t(std::find(name.begin(), name.end(), '\0') - name.begin())};
}

void encode_status(uint16_t code, int64_t subcode, std::string_view name, std::string_view text,
                   std::span<uint8_t> out) {
  uint8_t* p = out.data();
  put_be<uint16_t>(p, code);
  put_be<uint64_t>(p + 2, uint64_t(subcode));
  std::array<char, 20> n;
  set_text(n, name);
  std::memcpy(p + 10, n.data(), 20);
  std::memcpy(p + kStatusFixedSize, text.data(), text.size());
  p[kStatusFixedSize + text.size()] = 0;
}

Status decode_status(std::span<const uint8_t> content, StatusBody* s) {
  if (content.size() < kStatusFixedSize) return Status::bad_content;
  const uint8_t* p = content.data();
  s->code = get_be<uint16_t>(p);
  s->subcode = int64_t(get_be<uint64_t>(p + 2));
  std::memcpy(s->name.data(), p + 10, 20);
  const char* t = reinterpret_cast<const char*>(p + kStatusFixedSize);
  const size_t n = content.size() - kStatusFixedSize;
  s->text = {t, size_t(std::find(t, t + n, '\0') - t)};
  return Status::ok;
}

size_t write_status_message(std::span<uint8_t> out, uint16_t version, std::string_view device,
                            uint16_t code, int64_t subcode, std::string_view name,
                            std::string_view text, uint32_t message_id, uint64_t timestamp) {
  const std::span<uint8_t> m = out.first(message_size(version, status_content_size(text)));
  encode_status(code, subcode, name, text, m.subspan(content_offset(version)));
  seal_message(m, version, "STATUS", device, timestamp, message_id);
  return m.size();
}

size_t beam_edit_content_size(const Beam& beam) {
  const size_t pairs = size_t(std::clamp(beam.mlc.pairs, 0, kMaxLeafPairs));
  return kBeamEditFixedSize + (pairs > 0 ? (3 * pairs + 1) * 8 : 0);
}

namespace {
// The thirteen scalars of a beam in wire order.
constexpr int kScalars = 13;
void beam_scalars(const Beam& b, double* v) {
  const double s[kScalars] = {b.isocentre.x,    b.isocentre.y, b.isocentre.z, b.gantry_deg,
                              b.collimator_deg, b.couch_deg,   b.sad_mm,      b.x1_mm,
                              b.x2_mm,          b.y1_mm,       b.y2_mm,       b.weight,
                              b.energy_mv};
  std::copy(s, s + kScalars, v);
}
}  // namespace

void encode_beam_edit(const BeamEdit& e, std::span<uint8_t> out) {
  uint8_t* p = out.data();
  const int pairs = std::clamp(e.beam.mlc.pairs, 0, kMaxLeafPairs);
  put_be<uint32_t>(p, e.edit_id);
  put_be<uint16_t>(p + 4, e.beam_index);
  put_be<uint16_t>(p + 6, uint16_t(pairs));
  double v[kScalars];
  beam_scalars(e.beam, v);
  for (int k = 0; k < kScalars; ++k) put_be_double(p + 8 + 8 * k, v[k]);
  p += 8 + 8 * kScalars;
  p[0] = e.beam.mlc.moves_along_x ? 1 : 0;
  p[1] = p[2] = p[3] = 0;
  p += 4;
  if (pairs == 0) return;
  const auto& m = e.beam.mlc;
  for (int k = 0; k <= pairs; ++k, p += 8) put_be_double(p, m.boundaries_mm[size_t(k)]);
  for (int k = 0; k < pairs; ++k, p += 8) put_be_double(p, m.bank_a_mm[size_t(k)]);
  for (int k = 0; k < pairs; ++k, p += 8) put_be_double(p, m.bank_b_mm[size_t(k)]);
}

Status decode_beam_edit(std::span<const uint8_t> content, BeamEdit* e) {
  if (content.size() < kBeamEditFixedSize) return Status::bad_content;
  const uint8_t* p = content.data();
  const int pairs = get_be<uint16_t>(p + 6);
  if (pairs > kMaxLeafPairs) return Status::bad_content;
  if (content.size() != kBeamEditFixedSize + (pairs > 0 ? (3 * size_t(pairs) + 1) * 8 : 0))
    return Status::bad_content;
  double v[kScalars];
  for (int k = 0; k < kScalars; ++k) {
    v[k] = get_be_double(p + 8 + 8 * k);
    if (!std::isfinite(v[k])) return Status::bad_content;
  }
  Beam b;
  b.isocentre = {v[0], v[1], v[2]};
  b.gantry_deg = v[3], b.collimator_deg = v[4], b.couch_deg = v[5], b.sad_mm = v[6];
  b.x1_mm = v[7], b.x2_mm = v[8], b.y1_mm = v[9], b.y2_mm = v[10];
  b.weight = v[11], b.energy_mv = v[12];
  if (b.sad_mm <= 0 || b.weight < 0 || b.energy_mv <= 0 || b.x1_mm > b.x2_mm || b.y1_mm > b.y2_mm)
    return Status::bad_content;
  const uint8_t* q = p + 8 + 8 * kScalars;
  if (q[0] > 1) return Status::bad_content;
  b.mlc.moves_along_x = q[0] == 1;
  b.mlc.pairs = pairs;
  q += 4;
  auto& m = b.mlc;
  for (int k = 0; k <= pairs && pairs > 0; ++k, q += 8)
    m.boundaries_mm[size_t(k)] = get_be_double(q);
  for (int k = 0; k < pairs; ++k, q += 8) m.bank_a_mm[size_t(k)] = get_be_double(q);
  for (int k = 0; k < pairs; ++k, q += 8) m.bank_b_mm[size_t(k)] = get_be_double(q);
  for (int k = 0; k < pairs; ++k) {
    const size_t i = size_t(k);
    if (!std::isfinite(m.boundaries_mm[i]) || !std::isfinite(m.boundaries_mm[i + 1]) ||
        !std::isfinite(m.bank_a_mm[i]) || !std::isfinite(m.bank_b_mm[i]) ||
        !(m.boundaries_mm[i] < m.boundaries_mm[i + 1]) || m.bank_a_mm[i] > m.bank_b_mm[i])
      return Status::bad_content;
  }
  e->edit_id = get_be<uint32_t>(p);
  e->beam_index = get_be<uint16_t>(p + 4);
  e->beam = b;
  return Status::ok;
}

}  // namespace vista::igtl
