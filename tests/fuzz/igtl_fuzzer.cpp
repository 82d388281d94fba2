// libFuzzer target for the NIU link's OpenIGTLink decoding: any bytes, split into chunks as a
// socket might deliver them, through the stream reader and every body decoder the link uses
// (STATUS, VISTA_BEAM, TRANSFORM, IMAGE dose slabs into a grid, IMAGE ultrasound frames as a
// PlusServer sends them, revision text); nothing may crash, hang or read or write out of bounds.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "io/niu/dose_slab.h"
#include "io/niu/igtl_image.h"
#include "io/niu/igtl_messages.h"
#include "io/niu/igtl_stream.h"
#include "io/niu/igtl_transform.h"

namespace {
using namespace vista::igtl;

void decode(const Message& m) {
  if (m.is("STATUS")) {
    StatusBody s;
    if (decode_status(m.content, &s) == Status::ok) {
      RevisionInfo r;
      (void)parse_revision(s.text, &r);
    }
  } else if (m.is("VISTA_BEAM")) {
    BeamEdit e;
    (void)decode_beam_edit(m.content, &e);
  } else if (m.is("TRANSFORM")) {
    glm::dmat4 t;
    (void)decode_transform(m.content, &t);
  } else if (m.is("IMAGE")) {
    GreyFrame f;
    if (decode_grey_frame(m.content, &f) == Status::ok) {
      // What the ultrasound source does with a frame: copy its rows, place it.
      std::vector<uint8_t> copy(f.pixels.begin(), f.pixels.end());
      const glm::dmat4 T = image_to_frame(f.image);
      if (copy.size() != size_t(f.width()) * size_t(f.height()) || !(T[3][3] == 1.0))
        __builtin_trap();
    }
    DoseSlab slab;
    vista::GridGeometry g;
    if (decode_dose_slab(m.content, &slab) != Status::ok || !slab_grid(slab.image, &g)) return;
    if (g.voxel_count() > (int64_t(1) << 20)) return;  // the link's own capacity bounds it
    std::vector<float> grid(size_t(g.voxel_count()));
    (void)copy_slab_voxels(slab, 0.5f, grid.data());
  }
}

// Feeds `bytes` to a stream reader in chunks of `chunk` bytes.
void stream(std::span<const uint8_t> bytes, size_t chunk) {
  const uint8_t* data = bytes.data();
  const size_t size = bytes.size();
  Message m;
  MessageReader reader(1 << 16);
  for (size_t at = 0; at < size;) {
    const auto space = reader.free_space();
    const size_t n = std::min({chunk, size - at, space.size()});
    if (n == 0) break;
    std::copy_n(data + at, n, space.begin());
    reader.commit(n);
    at += n;
    Status s;
    while ((s = reader.next(&m)) == Status::ok) decode(m);
    if (s != Status::truncated) break;  // the link drops the connection here
  }
}

// Random bytes almost never carry a matching CRC-64, which would stop the fuzzer at the first
// check: a second pass rewrites each message's CRC so the body decoders are reached too.
std::vector<uint8_t> with_valid_crcs(std::span<const uint8_t> in) {
  std::vector<uint8_t> out(in.begin(), in.end());
  for (size_t at = 0; at + kHeaderSize <= out.size();) {
    Header h;
    if (decode_header(std::span(out).subspan(at), &h) != Status::ok) break;
    if (h.body_size > out.size() - at - kHeaderSize) break;
    h.crc = crc64(std::span(out).subspan(at + kHeaderSize, size_t(h.body_size)));
    encode_header(h, std::span(out).subspan(at).first<kHeaderSize>());
    at += kHeaderSize + size_t(h.body_size);
  }
  return out;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> in(data, size);
  const size_t chunk = size > 0 ? size_t(data[0]) + 1 : 1;
  const std::vector<uint8_t> fixed = with_valid_crcs(in);
  for (std::span<const uint8_t> bytes : {in, std::span<const uint8_t>(fixed)}) {
    Message m;
    if (open_message(bytes, &m) == Status::ok) decode(m);
    stream(bytes, chunk);
  }
  return 0;
}
