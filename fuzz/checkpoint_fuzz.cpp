// libFuzzer target: bytes as a bed checkpoint for both contact laws. Most mutations break the
// checksum, so each input is also tried with its checksum recomputed, which lets the fuzzer
// reach the parser and the consistency checks behind it. A damaged checkpoint may only end in
// an InputError.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/bed_checkpoint.hpp"

namespace {

template <class History>
void read(const std::string& bytes) {
  try {
    (void)intrude::read_bed_checkpoint_from_bytes<History>(bytes, "fuzz.checkpoint");
  } catch (const intrude::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  read<intrude::HertzHistoryLaw::History>(bytes);
  if (bytes.size() < sizeof(std::uint64_t)) return 0;
  const std::size_t body = bytes.size() - sizeof(std::uint64_t);
  const std::uint64_t checksum = intrude::bed_checkpoint_checksum(std::string_view(bytes).substr(0, body));
  std::memcpy(bytes.data() + body, &checksum, sizeof(checksum));
  read<intrude::HertzHistoryLaw::History>(bytes);
  read<intrude::HertzMindlinLaw::History>(bytes);
  return 0;
}
