#pragma once
// Mid-run checkpoints (docs/checkpoints.md): the whole engine state between two steps (every
// grain array, forces included, the active contact histories by grain ids, the bodies with
// their kinematics, the step counter) and an opaque payload in which the stage loop keeps its
// own state and its probes' accumulators. Header: magic, format version, the history layout,
// the stage; an FNV-1a checksum over everything before it closes the file.
//
// PATH is replaced atomically and its predecessor kept as PATH.previous until the new file is
// complete, so a kill at any moment leaves at least one whole checkpoint.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "core/saved_contacts.hpp"
#include "geometry/body.hpp"

namespace intrude {

enum class RunStage : std::uint32_t { prepare = 1, intrusion = 2 };

template <class History>
struct RunCheckpoint {
  RunStage stage = RunStage::prepare;
  std::string fingerprint;  // the scenario keys that shape this stage's trajectory
  double v0_m_s = 0.0;      // intrusion: the speed
  std::uint64_t step = 0;
  Particles particles;
  SavedContacts<History> contacts;
  std::vector<Body> bodies;
  std::string payload;      // the stage loop's and the probes' state, in the loop's own encoding
};

// Moves an existing PATH to PATH.previous, then writes PATH atomically (RunError on failure).
template <class History>
void write_run_checkpoint(const std::string& path, const RunCheckpoint<History>& checkpoint);

// Throws InputError (key = the name) for a truncated, altered, foreign or inconsistent file.
template <class History>
RunCheckpoint<History> read_run_checkpoint_from_bytes(const std::string& bytes, const std::string& name);
template <class History>
RunCheckpoint<History> read_run_checkpoint(const std::string& path);

// The newest usable checkpoint of PATH and PATH.previous, or nullopt if neither exists.
// `belongs` throws InputError for a well-formed checkpoint of another scenario or stage. If PATH
// is unusable and PATH.previous is, PATH is renamed PATH.damaged (so that the next checkpoint
// does not push the good one out) and `note` says so. If neither is usable, the InputError of
// the newest is thrown.
template <class History>
std::optional<RunCheckpoint<History>> read_newest_run_checkpoint(
    const std::string& path, const std::function<void(const RunCheckpoint<History>&)>& belongs, std::string* note);

// Removes PATH, PATH.previous and leftover temporaries (once the stage's outputs are written).
void remove_run_checkpoints(const std::string& path);

}  // namespace intrude
