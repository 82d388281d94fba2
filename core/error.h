// Error type for bad input from files, sockets and devices: says what went wrong and where.
#pragma once

#include <stdexcept>
#include <string>

namespace vista {

// Thrown only at load and configuration boundaries; real-time paths return status values.
class InputError : public std::runtime_error {
 public:
  // where: "file:line:column", a device path or a message field; what: the problem.
  InputError(std::string where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what),
        where_(std::move(where)),
        message_(what) {}
  const std::string& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  std::string where_;
  std::string message_;
};

}  // namespace vista
