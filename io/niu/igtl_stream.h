// Reassembles OpenIGTLink messages from a byte stream in one fixed buffer, so a link reads
// straight from its socket into place and never allocates after construction.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "io/niu/igtl_messages.h"

namespace vista::igtl {

class MessageReader {
 public:
  explicit MessageReader(size_t capacity);  // the largest message this link accepts

  // Where the next bytes from the stream go; then commit how many arrived.
  std::span<uint8_t> free_space();
  void commit(size_t n);

  // ok: *m is the next complete message, its spans valid until the next call; truncated:
  // more bytes are needed; anything else: the stream cannot be trusted any more (bad header,
  // CRC, a message over the capacity) and the link should be dropped.
  Status next(Message* m);
  void reset();
  size_t buffered() const { return end_ - begin_; }
  size_t capacity() const { return buffer_.size(); }

 private:
  void compact();
  std::vector<uint8_t> buffer_;
  size_t begin_ = 0, end_ = 0, consumed_ = 0;  // consumed_: the message handed out last
};

}  // namespace vista::igtl
