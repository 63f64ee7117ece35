// libFuzzer entry point: the INI config parser and its validation. Any input must either parse or be
// refused with InputError; a crash, a sanitizer report or another exception is a bug (make fuzz).
#include <cstddef>
#include <cstdint>
#include <string>

#include "config.hpp"
#include "input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    dem2d::parse_config_text(text);
  } catch (const dem2d::InputError&) {
  }
  return 0;
}
