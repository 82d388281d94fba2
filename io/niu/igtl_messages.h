// Whole OpenIGTLink messages for the NIU link: sealing and opening (header, extended header,
// CRC), STATUS bodies, and Vista's VISTA_BEAM beam-edit body. Pure and allocation-free.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "core/beam_geometry.h"
#include "io/niu/igtl_codec.h"

namespace vista::igtl {

// A message as received: its header, its version 2 extended header (zero for version 1) and
// spans into the caller's bytes.
struct Message {
  Header header;
  ExtendedHeader extended{};
  std::span<const uint8_t> content;   // the type-specific part
  std::span<const uint8_t> metadata;  // version 2 only; Vista sends none
  bool is(std::string_view type) const { return header.type_name() == type; }
};

// `bytes` holds exactly one message, header and body. Checks the CRC and, for version 2, the
// extended header's sizes.
Status open_message(std::span<const uint8_t> bytes, Message* m);

// Where the content starts in a message of `version`, and the whole size for a content size.
inline constexpr size_t content_offset(uint16_t version) {
  return kHeaderSize + (version >= 2 ? kExtendedHeaderSize : 0);
}
inline constexpr size_t message_size(uint16_t version, size_t content_bytes) {
  return content_offset(version) + content_bytes;
}
// Writes the header (and for version 2 the extended header carrying `message_id`) in front
// of content the caller has already placed at content_offset(version), and the body's CRC.
// `message` spans exactly the whole message.
void seal_message(std::span<uint8_t> message, uint16_t version, std::string_view type,
                  std::string_view device, uint64_t timestamp, uint32_t message_id);

// OpenIGTLink's STATUS codes (the subset the link uses).
enum StatusCode : uint16_t {
  kStatusOk = 1,
  kStatusUnknownError = 2,
  kStatusChecksumError = 9,
  kStatusConfigurationError = 10,
  kStatusUnknownInstruction = 12,
  kStatusNotReady = 13,
  kStatusUnknownVersion = 17,
  kStatusShuttingDown = 19,
};

inline constexpr size_t kStatusFixedSize = 30;  // code, subcode, 20-byte name
struct StatusBody {
  uint16_t code = kStatusOk;
  int64_t subcode = 0;
  std::array<char, 20> name{};  // OpenIGTLink's "error name"; Vista: DOSE_BEGIN, DOSE_END, ...
  std::string_view text;        // the status string, without its terminating NUL
  std::string_view name_text() const;
};
inline constexpr size_t status_content_size(std::string_view text) {
  return kStatusFixedSize + text.size() + 1;
}
void encode_status(uint16_t code, int64_t subcode, std::string_view name, std::string_view text,
                   std::span<uint8_t> out);  // out: status_content_size(text) bytes
Status decode_status(std::span<const uint8_t> content, StatusBody* s);
// A whole STATUS message written to the front of `out` (which must hold
// message_size(version, status_content_size(text)) bytes); returns its size.
size_t write_status_message(std::span<uint8_t> out, uint16_t version, std::string_view device,
                            uint16_t code, int64_t subcode, std::string_view name,
                            std::string_view text, uint32_t message_id = 0, uint64_t timestamp = 0);

// VISTA_BEAM: the renderer's edit of one beam, the whole beam so the engine needs no state
// from earlier edits. Layout in docs/niu-protocol.md.
inline constexpr size_t kBeamEditFixedSize = 8 + 13 * 8 + 4;
struct BeamEdit {
  uint32_t edit_id = 0;  // increasing per sender; echoed in the DOSE_END that includes it
  uint16_t beam_index = 0;
  Beam beam;  // name not sent
};
size_t beam_edit_content_size(const Beam& beam);
inline constexpr size_t kMaxBeamEditSize = kBeamEditFixedSize + (3 * kMaxLeafPairs + 1) * 8;
void encode_beam_edit(const BeamEdit& e, std::span<uint8_t> out);  // beam_edit_content_size
// Refuses a wrong size, more than kMaxLeafPairs pairs, non-finite values, SAD <= 0, negative
// weight, jaws or leaves crossed, boundaries not increasing.
Status decode_beam_edit(std::span<const uint8_t> content, BeamEdit* e);

}  // namespace vista::igtl
