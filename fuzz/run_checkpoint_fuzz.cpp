// libFuzzer target: bytes as a mid-run checkpoint (preparation or intrusion) for both contact
// laws, as given and with the checksum recomputed so that mutations reach the parser and its
// consistency checks. A damaged checkpoint may only end in an InputError.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/run_checkpoint.hpp"

namespace {

template <class History>
void read(const std::string& bytes) {
  try {
    (void)intrude::read_run_checkpoint_from_bytes<History>(bytes, "fuzz.checkpoint");
  } catch (const intrude::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  read<intrude::HertzHistoryLaw::History>(bytes);
  if (bytes.size() < sizeof(std::uint64_t)) return 0;
  // Run and bed checkpoints close with the same FNV-1a checksum over all the bytes before it.
  const std::size_t body = bytes.size() - sizeof(std::uint64_t);
  const std::uint64_t checksum = intrude::bed_checkpoint_checksum(std::string_view(bytes).substr(0, body));
  std::memcpy(bytes.data() + body, &checksum, sizeof(checksum));
  read<intrude::HertzHistoryLaw::History>(bytes);
  read<intrude::HertzMindlinLaw::History>(bytes);
  return 0;
}
