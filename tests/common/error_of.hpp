#pragma once
// The message of the exception of type E that a callable throws, for tests of error texts.
#include <gtest/gtest.h>

#include <string>

namespace kerf::testing {

/// What the E that `fn` throws says; a test failure (and "") when it throws none.
template <class E, class Fn>
std::string errorOf(Fn&& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return {};
}

}  // namespace kerf::testing
