// Stream reassembly for OpenIGTLink messages in a fixed buffer.
#include "io/niu/igtl_stream.h"

#include <cstring>

namespace vista::igtl {

MessageReader::MessageReader(size_t capacity) : buffer_(std::max(capacity, kHeaderSize)) {}

void MessageReader::compact() {
  begin_ += consumed_;
  consumed_ = 0;
  if (begin_ == 0) return;
  std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

std::span<uint8_t> MessageReader::free_space() {
  compact();
  return std::span<uint8_t>(buffer_).subspan(end_);
}

void MessageReader::commit(size_t n) {
  end_ = std::min(end_ + n, buffer_.size());
}

void MessageReader::reset() {
  begin_ = end_ = consumed_ = 0;
}

Status MessageReader::next(Message* m) {
  begin_ += consumed_;
  consumed_ = 0;
  const std::span<const uint8_t> pending(buffer_.data() + begin_, end_ - begin_);
  Header h;
  Status s = decode_header(pending, &h);
  if (s != Status::ok) return s;  // truncated while the header is incomplete
  const uint64_t total = kHeaderSize + h.body_size;
  if (total > buffer_.size()) return Status::too_large_for_link;
  if (pending.size() < total) return Status::truncated;
  if ((s = open_message(pending.first(size_t(total)), m)) != Status::ok) return s;
  consumed_ = size_t(total);
  return Status::ok;
}

}  // namespace vista::igtl
