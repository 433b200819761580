#pragma once
// The message of the InputError a call throws: bad-input tests assert on what the user reads.
#include <functional>
#include <string>

#include "common/error.hpp"

namespace longjump::test {

/// The InputError's message, or "(no InputError)" when `f` returns normally.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace longjump::test
