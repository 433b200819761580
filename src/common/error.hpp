#pragma once
// Two error families, as in Simbody and CasADi: InputError for anything a user can get
// wrong (a file, a field, a value), with one message that names where and what was
// expected; internal bugs use assert()/LONGJUMP_ASSERT and are never caught.
#include <stdexcept>
#include <string>

namespace longjump {

/// A bad input: unknown subject, missing key, wrong type, non-physical value, NaN, ...
/// what() reads "<source>: <field>: <message>" (empty parts are left out).
class InputError : public std::runtime_error {
 public:
  InputError(std::string source, std::string field, std::string message);
  explicit InputError(std::string message) : InputError("", "", std::move(message)) {}

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }

 private:
  std::string source_;
  std::string field_;
};

/// A numerical failure a caller may recover from (integrator failure, singular KKT matrix).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "expected N, got M" size check, Pinocchio style.
void checkSize(const char* what, long expected, long got);

}  // namespace longjump

#define LONGJUMP_ASSERT(cond, msg)                                                         \
  do {                                                                                     \
    if (!(cond))                                                                           \
      throw std::logic_error(std::string("internal error: ") + (msg) + " [" __FILE__ ":" + \
                             std::to_string(__LINE__) + "]");                              \
  } while (0)
